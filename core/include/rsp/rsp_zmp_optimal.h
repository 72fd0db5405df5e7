/* The fastest two-at-a-time gait at a joint speed and acceleration limit:
 * a search over the shape of the geometric path that the OPTIMAL timing rule
 * re-times (rsp_zmp_timing.h, rsp_zmp_gait.h; Ha & Byl sec. II.B and III.A
 * give the path's parts, not its timing).
 *
 * Shape parameters, each a property of the path alone once it is re-timed:
 *   L    step length;
 *   T_s  the nominal swing time, which sets how far the body travels (by
 *        preview control) while a pair swings, relative to the feet;
 *   k    the nominal transfer time over T_s: the body's travel with four
 *        feet down against with two;
 *   f    the nominal lift share of T_s: how much of the body's travel falls
 *        in the lift and the lower.
 * The swing foot's path rounds its corners (swing_overlap, default 1): on
 * our model that is faster at every limit tried (docs/time_scaling.md).
 * Each candidate is built over the base plan's parameters with only its
 * steady cycle evaluated and timed periodically (steady_only); the
 * objective is that cycle's speed. The search is a compass search: a
 * coarse scan of L with the start timing, then for each parameter in turn a
 * step up and down, keeping any improvement, halving all steps when none
 * helps, until max_evals candidates or the smallest steps. Deterministic.
 * The nominal T_s and k T_s are rounded to whole preview time steps, so the
 * steady cycle is a whole number of samples and its timing closes on
 * itself. */
#ifndef RSP_ZMP_OPTIMAL_H
#define RSP_ZMP_OPTIMAL_H

#include "rsp/rsp_zmp_gait.h"

#ifdef __cplusplus
extern "C" {
#endif

enum { RSP_ZMP_SHAPE_L = 0, RSP_ZMP_SHAPE_TS = 1, RSP_ZMP_SHAPE_K = 2, RSP_ZMP_SHAPE_F = 3, RSP_ZMP_SHAPES = 4 };

typedef struct rsp_zmp_optimal_params {
    double lo[RSP_ZMP_SHAPES], hi[RSP_ZMP_SHAPES]; /* bounds (default L 0.06..0.34 m, T_s 0.3..3 s,
                                                     k 0.1..1.5, f 0.1..0.45) */
    double start[RSP_ZMP_SHAPES];                 /* default L from the scan, T_s 0.7 s x 1.62 / v_max,
                                                     k 0.4, f 0.3 */
    double step[RSP_ZMP_SHAPES];                  /* first steps (default 0.04 m, 0.2 s, 0.15, 0.05) */
    double min_step_share;                        /* stop when every step is below this share of its
                                                     first one (default 0.2) */
    int scan_points;                              /* L values of the first scan (default 5) */
    double swing_overlap;                         /* default 1 */
    int cycles;                                   /* of each candidate plan (default 3) */
    int max_evals;                                /* default 40 */
} rsp_zmp_optimal_params_t;

void rsp_zmp_optimal_params_default(rsp_zmp_optimal_params_t *p);

typedef struct rsp_zmp_optimal_result {
    int found;                                    /* some candidate was feasible */
    double shape[RSP_ZMP_SHAPES];                 /* the fastest: L, T_s, k, f */
    double speed_mps, cycle, limit_use;           /* its steady cycle, re-timed */
    rsp_zmp_timing_t timing;                      /* OPTIMAL with the nominal phases of the fastest */
    double step_length;
    int evals, feasible_evals;
    char reason[200];                             /* why nothing was found */
    double seconds;                               /* wall time */
} rsp_zmp_optimal_result_t;

/* Search at base's legs.v_max and legs.a_max (its timing rule, step length
 * and cycles are replaced). plan: a scratch plan of the same model and
 * table. Returns 0 (result->found says whether a feasible shape exists),
 * RSP_EINVAL for bad parameters, or the first build's error. */
int rsp_zmp_optimal_search(rsp_zmp_plan_t *plan, const rsp_zmp_gait_params_t *base,
                           const rsp_zmp_optimal_params_t *params, rsp_zmp_optimal_result_t *result,
                           rsp_err_t *err);

/* The gait parameters of a shape (L, T_s, k, f) as the search builds them:
 * the OPTIMAL rule with T_s and k T_s rounded to whole preview steps dt, the
 * lift share f at P's step height, step length L, swing overlap. */
void rsp_zmp_optimal_shape(const double shape[RSP_ZMP_SHAPES], double dt, double swing_overlap,
                           rsp_zmp_gait_params_t *P);

/* The gait parameters of a search result: base with the OPTIMAL rule at the
 * result's nominal phases, its step length and overlap (cycles kept). */
void rsp_zmp_optimal_apply(const rsp_zmp_optimal_result_t *result, const rsp_zmp_optimal_params_t *params,
                           rsp_zmp_gait_params_t *base);

#ifdef __cplusplus
}
#endif
#endif
