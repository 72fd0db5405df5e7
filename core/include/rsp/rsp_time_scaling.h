/* Time-optimal parameterization of a geometric path under the robot's joint
 * speed and acceleration limits and dynamic balance, by reachability analysis
 * (Pham & Pham, "A New Approach to Time-Optimal Path Parameterization Based
 * on Reachability Analysis", IEEE T-RO 2018; constraint forms as in toppra).
 *
 * The path is a sequence of grid points s_0 <= ... <= s_{N-1} carrying the
 * whole-robot configuration c(s) (body pose and 28 joints) and its first and
 * second derivatives in s. Along a timing s(t), with u = s'' and x = s'^2,
 *   joint speed         dq/dt   = q'(s) s'          -> |q'_j| sqrt(x) <= V
 *   joint acceleration  d2q/dt2 = q'(s) u + q''(s) x -> |q'_j u + q''_j x| <= A
 * and every point mass p_k (198, eq. (2) of Ha & Byl) accelerates by
 * p_k' u + p_k'' x, so the true ZMP, the normal force and the friction force
 * are ratios and sums that are linear in (u, x) after clearing the positive
 * denominator (the total normal force):
 *   ZMP inside the support  (the hull of the stance sole discs shrunk by
 *                           zmp_margin, with 16-gons inscribed in the discs:
 *                           conservative by < 1 mm);
 *   normal force            F_z >= 0.05 M g (the feet push on the ground);
 *   friction                the octagonal pyramid inscribed in the cone
 *                           |F_xy| <= mu F_z (faces at mu cos(pi/8) F_z:
 *                           conservative by 7.6 %).
 * At a grid point the support is that of the feet down on both grid
 * intervals that meet there, so at a contact switch the constraints of both
 * sides hold.
 *
 * Grid: u_i is constant on [s_i, s_{i+1}] and x_{i+1} = x_i + 2 (s_{i+1} -
 * s_i) u_i. Every interval is constrained at both ends, (u_i, x_i) with
 * point i's rows and (u_i, x_{i+1}) with point i + 1's (toppra's first-order
 * interpolation scheme). Inside an interval the limits can still be exceeded
 * by an amount that shrinks with the grid spacing; the solver therefore
 * imposes V (1 - v_margin) and A (1 - a_margin), and every gait re-checks
 * its timed result at 1 ms (rsp_timed_check) against V and A themselves.
 *
 * Solve: backward, the controllable sets K_i (the x_i from which the end is
 * reachable within the constraints), each by two 2-variable LPs (Seidel's
 * incremental algorithm in a fixed order: deterministic, no allocation);
 * forward, the greedy choice of the largest admissible u_i. The result is
 * the time-optimal timing for the discretised problem.
 *
 * Boundary conditions:
 *   REST_TO_REST  s' = 0 at both ends;
 *   PERIODIC      the same s' at both ends (a steady cycle), found by the
 *                 fixed-point iteration x_0 <- x_{N-1} from the largest
 *                 admissible x_0 (monotone, it converges in a few passes
 *                 once the profile meets a limit inside the cycle).
 * A break (the path's tangent is discontinuous, e.g. a swing foot's lift
 * turning into its forward motion) is two consecutive grid points at the same
 * s, the first with the incoming derivatives and the second with the
 * outgoing ones: s' = 0 there, since a corner taken at speed needs infinite
 * acceleration.
 *
 * Without an acceleration limit and without the balance constraints no
 * constraint involves u: velocity may change instantly (the paper's
 * saturation rule, "the currently fastest joint always runs at v_max"), so
 * the boundary conditions and corners do not constrain s', and each grid
 * interval takes max_j |q_j(s_{i+1}) - q_j(s_i)| / V, the rule's polygonal
 * sum on the grid (s linear in t within an interval). This reproduces the
 * rule's times on the same samples.
 *
 * Units SI: s is dimensionless, s' in 1/s, u in 1/s^2. */
#ifndef RSP_TIME_SCALING_H
#define RSP_TIME_SCALING_H

#include "rsp/rsp_model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The robot's joint acceleration limit, rad/s^2: see docs/time_scaling.md
 * for where the number comes from. */
#define RSP_AMAX_DEFAULT 20.0
/* The acceleration limits the tools accept (besides inf: none), rad/s^2. */
#define RSP_AMAX_MIN 0.1
#define RSP_AMAX_MAX 1000.0
/* The true ZMP's distance inside the support's edge, m (issue default). */
#define RSP_TS_ZMP_MARGIN_DEFAULT 0.01
/* Coulomb friction between the rubber soles and the floor (docs/time_scaling.md). */
#define RSP_TS_MU_DEFAULT 0.6
/* Relative margins the solver keeps from V and A between grid points. */
#define RSP_TS_V_MARGIN_DEFAULT 5e-4
#define RSP_TS_A_MARGIN_DEFAULT 0.02

typedef struct rsp_ts_limits {
    double v_max;      /* joint speed limit, rad/s (> 0) */
    double a_max;      /* joint acceleration limit, rad/s^2 (> 0; INFINITY: none) */
    int balance;       /* 1: true ZMP in the support, normal force and friction */
    double zmp_margin; /* m, >= 0 and below the foot radius */
    double mu;         /* friction coefficient (> 0; INFINITY: no friction limit) */
    double v_margin, a_margin; /* relative, in [0, 0.2) */
    double sd_max;     /* largest s' allowed, 1/s (> 0, INFINITY: none); bounds the
                          timing where the path barely moves */
    double clearance;  /* rsp_timed_check only: capsule clearance required, m (default
                          0.01, the gaits' coll_margin; NAN: not checked) */
    double zmp_check_margin; /* rsp_timed_check only: the true ZMP's distance inside the
                          support it requires, m (default 0: inside; the solver aims at
                          zmp_margin, and between grid points may come closer) */
} rsp_ts_limits_t;

/* Defaults: v_max 1, a_max RSP_AMAX_DEFAULT, balance on, the margins and mu
 * above, sd_max INFINITY. */
void rsp_ts_limits_default(rsp_ts_limits_t *l);
/* 0 or RSP_EINVAL with the bad field named. */
int rsp_ts_limits_check(const rsp_ts_limits_t *l, rsp_err_t *err);

typedef enum rsp_ts_boundary { RSP_TS_REST_TO_REST = 0, RSP_TS_PERIODIC = 1 } rsp_ts_boundary_t;

/* One grid point: s, the body pose (x, y, z, yaw of B in the world, ground
 * at z = 0) and the 28 joints with their first and second s-derivatives,
 * and the feet down (bit per limb). */
typedef struct rsp_ts_point {
    double s;
    double body[4], dbody[4], ddbody[4];
    double q[RSP_NUM_JOINTS], dq[RSP_NUM_JOINTS], ddq[RSP_NUM_JOINTS];
    unsigned stance;
} rsp_ts_point_t;

/* Which constraint holds the profile at a grid point. */
enum {
    RSP_TS_BIND_NONE = 0,   /* the bound on s' (sd_max) or a boundary condition */
    RSP_TS_BIND_SPEED = 1,
    RSP_TS_BIND_ACCEL = 2,
    RSP_TS_BIND_ZMP = 3,
    RSP_TS_BIND_FRICTION = 4,
    RSP_TS_BIND_NORMAL = 5
};

typedef struct rsp_ts_result {
    double duration;        /* s */
    double sd_start, sd_end; /* s' at the ends, 1/s */
    int points;             /* grid points */
    int passes;             /* backward/forward passes (periodic: > 1) */
    int bind_count[6];      /* grid points held by each RSP_TS_BIND_* */
} rsp_ts_result_t;

typedef struct rsp_time_scaling rsp_time_scaling_t;

/* capacity: grid points (2..1000000). All scratch is allocated here; solving
 * allocates nothing. The model must outlive the object. */
int rsp_time_scaling_create(const rsp_model_t *model, int capacity, rsp_time_scaling_t **out, rsp_err_t *err);
void rsp_time_scaling_destroy(rsp_time_scaling_t *ts);

/* Solve for n grid points. Returns 0 with the profile, RSP_EINVAL for bad
 * input (non-finite values, s decreasing, n outside 2..capacity, bad limits),
 * RSP_EUNREACHABLE when no timing satisfies the constraints (err names the
 * grid point, its s and the constraint set that is empty there). */
int rsp_time_scaling_solve(rsp_time_scaling_t *ts, const rsp_ts_point_t *pts, int n,
                           const rsp_ts_limits_t *limits, rsp_ts_boundary_t bc, rsp_ts_result_t *result,
                           rsp_err_t *err);

/* A stop along the path: from s'^2 = x_start at the first grid point to
 * rest at the last, time-optimal within the same limits (the braking of a
 * running plan: rsp_timed_path_stop). An x_start up to 1e-3 (relative)
 * outside what the first point admits starts at its bound. Returns 0 with the profile,
 * RSP_EUNREACHABLE when the path cannot be brought to rest by its end from
 * that speed (err says how fast it could be), RSP_EINVAL (also without an
 * acceleration limit and balance rows: braking is then instant). */
int rsp_time_scaling_solve_stop(rsp_time_scaling_t *ts, const rsp_ts_point_t *pts, int n, const rsp_ts_limits_t *limits,
                                double x_start, rsp_ts_result_t *result, rsp_err_t *err);

/* The last solution: n grid points with s_i, x_i = s'^2, u_i (on [s_i,
 * s_{i+1}]; u_{n-1} = 0), the time t_i at s_i and the constraint that binds
 * (RSP_TS_BIND_*). Pointers into ts, valid until the next solve. Returns n
 * (0 without a solution). */
int rsp_time_scaling_profile(const rsp_time_scaling_t *ts, const double **s, const double **x, const double **u,
                             const double **t, const int **bind);

/* s, s' and s'' at time t in [0, duration] of the last solution (clamped to
 * it). Returns 0, RSP_EINVAL (no solution, t not finite). No allocation. */
int rsp_time_scaling_eval(const rsp_time_scaling_t *ts, double t, double *s, double *sd, double *sdd);

/* The time at which the last solution reaches s (clamped to the path), the
 * inverse of rsp_time_scaling_eval. NAN without a solution. */
double rsp_time_scaling_time_at(const rsp_time_scaling_t *ts, double s);

/* ---- the 1 ms re-check of a timed motion ---------------------------------- */

/* A timed motion: the configuration and the feet down at time t. */
typedef int (*rsp_timed_sampler_fn)(void *ctx, double t, rsp_config_t *config, unsigned *stance);

typedef struct rsp_timed_check_report {
    int ok;                  /* every limit held at every sample */
    char reason[200];        /* the first violation, "" if ok */
    int samples;
    double peak_speed;       /* max |dq/dt| over joints and samples, rad/s */
    double peak_accel;       /* max |d2q/dt2|, rad/s^2 */
    int peak_speed_joint, peak_accel_joint;
    double peak_speed_time, peak_accel_time;
    double min_zmp_margin;   /* true ZMP to the edge of the hull of the stance sole discs, m */
    double min_zmp_time;     /* where, s */
    double max_friction;     /* max |F_xy| / F_z */
    double max_friction_time;
    double min_normal;       /* min F_z / (M g) */
    double limit_use;        /* share of the samples with some joint at >= 0.9 V */
    double min_clearance;    /* capsules, m (INFINITY when not checked) */
    int marks;               /* times of violations (at most one per 10 ms), for refinement */
    double mark_time[256];
} rsp_timed_check_report_t;

/* Sample the motion every h seconds over [t0, t1] (h in [1e-4, 0.1]) and
 * check, by finite differences of the samples alone (central differences;
 * the ends of a rest-to-rest motion are at rest outside [t0, t1]): the joint
 * limits and the capsule clearance at every sample (so between the gait's
 * dense samples too), joint speed <= v_max, acceleration <= a_max, and with
 * balance the true ZMP of the 198 point masses at least zmp_check_margin
 * inside the hull of the stance sole discs, F_z > 0 and |F_xy| <= mu F_z
 * (the cone itself). The
 * sampler is called for t in [t0 - h, t1 + h]: a periodic motion must wrap,
 * a rest-to-rest one clamp. Returns 0 (verdict in report), RSP_EINVAL for
 * bad arguments or a sampler error (named in err). */
int rsp_timed_check(const rsp_model_t *model, rsp_timed_sampler_fn sampler, void *ctx, double t0, double t1,
                    double h, const rsp_ts_limits_t *limits, rsp_timed_check_report_t *report, rsp_err_t *err);

#ifdef __cplusplus
}
#endif
#endif
