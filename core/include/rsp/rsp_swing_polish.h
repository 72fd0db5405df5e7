/* Ipopt-polished swing (beyond the paper; Ha & Byl sec. II.C timing rule):
 * the free part of a feasible swing, re-shaped in joint space and re-timed
 * as one NLP, solved with Ipopt 3.11 (C++ TNLP interface, MUMPS).
 *
 * NLP. The free part (top of the lift to top of the lower, both ends fixed
 * at their IK configurations, so the lift and lower stay exactly vertical)
 * is a clamped uniform cubic B-spline q(u), u in [0, M], with control points
 * P_0..P_{M+2} in joint space (7 joints; P_0, P_{M+2} fixed) and one duration
 * h_k per knot span (t advances h_k over span k). Variables: P_1..P_{M+1} and
 * h_0..h_{M-1}. Minimise the swing time sum h_k subject to
 *   |Q_j,i| <= v_max h_k for the three control points Q_j of dq/du active
 *     on span k (dq/du is a quadratic B-spline inside their convex hull, so
 *     |dq_i/dt| <= v_max holds everywhere; linear);
 *   joint limits                          (bounds on the control points: the
 *                                          curve stays in their convex hull)
 * and, at C collocation points per span (interior of the free part):
 *   lowest sole point >= ground + H + 0.2 mm, as the smooth conservative
 *     F_z - r sqrt(1 - x7_z^2 + eps^2) + r eps, eps = 2 mm (the exact lowest
 *     point has a kink at a vertical foot);
 *   capsule clearance (self, chassis, the given stance legs and boxes,
 *     rsp_swing_clearance) >= margin;
 *   the family kept: the signs of sin q2, sin q5 and det J6 (the family's
 *     three bits can only flip where one of them vanishes, rsp_ik.h) stay
 *     those of the start, with |sin q2|, |sin q5| >= 0.02 and |det J6| >=
 *     min(1e-4, half the smallest |det J6| of the start).
 * Between collocation points the dense re-check below decides.
 * Derivatives: exact for the objective, the velocity constraints (linear),
 * the standoff (the J7/sole Jacobian and d x7 = a_k x x7), sin q2, sin q5
 * and det J6 (d det = det tr(J^-1 dJ), dJ from the geometric Jacobian's
 * analytic derivatives); forward differences (1e-7 rad) for the clearance,
 * a minimum over capsule pairs whose active pair switches. Hessian:
 * Ipopt's limited-memory quasi-Newton (hessian_approximation
 * limited-memory), since the clearance has no second derivatives.
 * Options set on every solve: print_level 0, sb yes, max_iter, max_cpu_time,
 * tol 1e-6, acceptable_tol 1e-4, mu_strategy adaptive, linear_solver mumps.
 * max_cpu_time also bounds the solve's wall time (checked after every
 * iteration; Ipopt 3.11 has no wall-time option and counts process CPU time),
 * so a solve ends within about one iteration past its budget, and the
 * unpolished swing is kept ("polish budget ... used up").
 * Size with the defaults (M = 10, C = 2): 87 variables, 420 linear and 95
 * nonlinear constraints; 70-90 ms and 10-17 iterations a swing here
 * (bench/bench_crawl.c), about 80 % of it inside MUMPS and BLAS.
 *
 * Start: the unpolished free part fitted by least squares (u proportional to
 * its saturation time), h_k = its time / M.
 *
 * Result. The polished spline is sampled (densified until its saturation
 * time converges to time_rel_tol), put between the original lift and lower
 * samples, and re-verified by rsp_swing_verify_samples (the independent
 * checks of rsp_swing.h: IK family at every sample, limits, clearance,
 * standoff, smoothness, vertical lift/lower), with the time re-computed by
 * the saturation rule. The polish is used only when Ipopt converged (or
 * reached an acceptable point), the result verifies and it is faster;
 * otherwise the unpolished, feasible swing is returned and the report says
 * why. Never an infeasible one. */
#ifndef RSP_SWING_POLISH_H
#define RSP_SWING_POLISH_H

#include "rsp/rsp_swing.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct rsp_polish_params {
    int spans;              /* M, knot spans of the B-spline (default 10) */
    int colloc;             /* C, collocation intervals per span (default 2) */
    int max_iter;           /* Ipopt max_iter (default 300) */
    double max_cpu_time;    /* Ipopt max_cpu_time and wall-time budget of the solve, s (default 1.0) */
    double tol;             /* Ipopt tol (default 1e-6) */
    /* Optional cancellation, polled after every Ipopt iteration (NULL: none):
     * a nonzero return ends the solve as a used-up budget does. Lets a
     * daemon end a long solve when it is told to stop. */
    int (*cancel)(void *ctx);
    void *cancel_ctx;
} rsp_polish_params_t;

void rsp_polish_params_default(rsp_polish_params_t *p);

typedef struct rsp_polish_report {
    int polished;           /* 1: the returned swing is the polished one */
    int ipopt_status;       /* Ipopt ApplicationReturnStatus (0 solved, 1 acceptable, ...) */
    int iterations;         /* Ipopt iterations */
    double solve_seconds;   /* wall time of the solve (Ipopt only) */
    double total_seconds;   /* wall time of rsp_swing_polish */
    double t_before, t_after; /* swing time (lift + free + lower) unpolished and returned, s */
    double nlp_objective;   /* sum h_k at the end, s (free part; >= its saturation time) */
    int variables, constraints;
    char message[200];      /* why the polish was not used, or "polished" */
    rsp_swing_report_t verified; /* the returned swing's checks (always feasible) */
} rsp_polish_report_t;

/* Scratch and result storage (samples of the returned swing). */
typedef struct rsp_polish_work rsp_polish_work_t;
int rsp_polish_work_create(int capacity, rsp_polish_work_t **out, rsp_err_t *err);
void rsp_polish_work_destroy(rsp_polish_work_t *work);

/* Polish a feasible swing path. obstacles: stance legs (may be NULL).
 * Returns 0 with the returned swing's samples in the work (rsp_polish_samples)
 * and the report; RSP_EINVAL for bad input or an infeasible start path (the
 * polish needs a feasible swing to fall back to); RSP_ERANGE if the work
 * capacity is too small. */
int rsp_swing_polish(const rsp_model_t *model, const rsp_swing_params_t *swing,
                     const rsp_swing_path_t *path, const double *q_hint,
                     const rsp_swing_obstacles_t *obstacles, const rsp_polish_params_t *params,
                     rsp_polish_work_t *work, rsp_polish_report_t *report, rsp_err_t *err);

/* The returned swing: count, FR joints, parts (0 lift, 1 free, 2 lower) and
 * times (saturation rule), valid until the next polish with this work. */
int rsp_polish_samples(const rsp_polish_work_t *work, const double (**q)[RSP_LIMB_JOINTS],
                       const int **part, const double **t);

#ifdef __cplusplus
}
#endif
#endif
