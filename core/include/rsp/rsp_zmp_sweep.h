/* Joint-speed need and speed of the two-at-a-time gait over step lengths,
 * and the comparison with the crawl (Ha & Byl sec. III.A, Fig. 7; sec. III.D,
 * Fig. 12).
 *
 * Need: for each step length L the plan (rsp_zmp_gait.h) is built with
 * enough cycles that its middle one is a steady cycle, at least one preview
 * horizon away from both the standing start and the stop
 * (2 ceil(horizon / T) + 3 cycles), and the need is that cycle's largest
 * joint speed. The gait's speed at a joint-velocity limit V is that of the
 * fastest feasible step length whose need is at most V (the timing rule
 * fixed, as in Fig. 12); the crawl's is linear in V (the paper's
 * assumption), from its best plan at 1 rad/s. */
#ifndef RSP_ZMP_SWEEP_H
#define RSP_ZMP_SWEEP_H

#include "rsp/rsp_zmp_gait.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct rsp_zmp_sweep_point {
    double step_length;      /* m */
    int feasible;            /* the plan passed every check (rsp_zmp_gait.h) */
    double need;             /* steady-cycle peak joint speed, rad/s (NAN if not feasible) */
    double need_whole;       /* whole-plan peak, start and stop included */
    double speed_mps;        /* L / cycle */
    rsp_zmp_phases_t phases;
    double zmp_bias_x, zmp_std_x, min_zmp_margin; /* steady cycle, m */
    char reason[160];        /* why not feasible */
} rsp_zmp_sweep_point_t;

/* Cycles that give a steady middle cycle for step length L (above). */
int rsp_zmp_steady_cycles(const rsp_zmp_gait_params_t *base, double L, int *cycles, rsp_err_t *err);

/* One point per L[i] (n >= 1) with base's other parameters (its cycles are
 * replaced as above). Returns 0, or the first build's error (bad
 * parameters, capacity). */
int rsp_zmp_need_sweep(rsp_zmp_plan_t *plan, const rsp_zmp_gait_params_t *base, const double *L, int n,
                       rsp_zmp_sweep_point_t *out, rsp_err_t *err);

/* Index of the fastest feasible point with need <= v_limit, or -1 when no
 * step length is feasible at that limit. */
int rsp_zmp_best_at_limit(const rsp_zmp_sweep_point_t *pts, int n, double v_limit);

/* Index of the feasible point with the smallest need, or -1. */
int rsp_zmp_min_need(const rsp_zmp_sweep_point_t *pts, int n);

/* Calibrate the SQRT rule's time constant c (base->timing.rule must be
 * RSP_ZMP_TIMING_SQRT) so that the sweep's minimum need equals target
 * (bisection on c in [c_lo, c_hi]: the need falls as c grows), to rel_tol
 * in c. out (n points) receives the final sweep. Returns 0, RSP_EINVAL,
 * RSP_ENOCONVERGE when target is not bracketed. */
int rsp_zmp_calibrate_sqrt(rsp_zmp_plan_t *plan, const rsp_zmp_gait_params_t *base, const double *L, int n,
                           double target, double c_lo, double c_hi, double rel_tol, double *c_out,
                           rsp_zmp_sweep_point_t *out, rsp_err_t *err);

/* The comparison of Fig. 12 on a grid of limits V[0..m-1]: the
 * two-at-a-time speed (0 where no step length is feasible) and the crawl's
 * crawl_mps_per_rad_s * V. Windows: maximal runs of grid limits where the
 * two-at-a-time gait is faster, as [lo, hi] pairs with the crossings
 * interpolated linearly between grid points; at most max_windows, the count
 * returned. */
int rsp_zmp_compare(const rsp_zmp_sweep_point_t *pts, int n, double crawl_mps_per_rad_s, const double *V, int m,
                    double *zmp_mps, double *crawl_mps, double (*windows)[2], int max_windows);

#ifdef __cplusplus
}
#endif
#endif
