/* Swing-leg path of the one-at-a-time crawl gait and its time (Ha & Byl
 * sec. II.C and III.B-C; Figs. 9-11).
 *
 * A swing moves the FRONT-RIGHT foot (the other legs use mirrored copies,
 * rsp_crawl.h) in three parts, all in the body frame B with the body still:
 *   lift:  J7 straight up from (x0, y0, ground_z) by the step height H, foot
 *          vertical, yaw fixed (the paper: "lift the limb straight up solely
 *          in the z-direction either 10 cm or 6 cm");
 *   free:  a shape-preserving cubic spline (monotone piecewise cubic
 *          Hermite, Fritsch-Carlson) through waypoints w_0..w_{n-1} in 5-D
 *          (x, y, z of J7, yaw, pitch; roll 0), uniform knots u = 0..n-1,
 *          from the top of the lift (w_0, z = ground_z + H, pitch 0) to the
 *          top of the lower (w_{n-1}, likewise);
 *   lower: straight down by H onto the ground.
 * ground_z is the height of J7 when the foot stands on the ground (sole
 * centre F = J7 - foot_length z_B for a vertical foot), so the ground plane
 * is z = ground_z - foot_length in B.
 *
 * Time (the paper's rule): the currently fastest joint always runs at v_max,
 *     T = integral over the path of max_i |dq_i/ds| / v_max ds,
 * over all 7 joints (q7 keeps the sole's heading foot_yaw fixed, so it turns
 * with the yaw). It is evaluated on dense samples as the sum of
 * max_i |dq_i| / v_max, a polygonal sum that converges from below; the
 * sampling is doubled until two successive sums agree to time_rel_tol
 * (default 1e-3, the 0.1 % of the spec), then the finer sum is reported.
 *
 * Feasibility, checked at every sample of the final sampling:
 *  - the IK of the family exists (rsp_ik_track: continuation from the
 *    previous sample, so the family is kept), within joint limits;
 *  - self-collision free: the limb against itself and the chassis with
 *    distance > coll_margin, and against the given other limbs (the stance
 *    legs) if any;
 *  - in the free part, the lowest point of the sole disc (radius
 *    foot_radius, normal the foot axis) stays at or above ground + H
 *    (standoff_tol absorbs rounding at w_0 and w_{n-1}, which sit exactly
 *    there);
 *  - the whole sampled joint path passes rsp_check_joint_path (no jump, no
 *    singularity, no family change).
 * The first failure found is named in the report. */
#ifndef RSP_SWING_H
#define RSP_SWING_H

#include "rsp/rsp_collision.h"
#include "rsp/rsp_error.h"
#include "rsp/rsp_kinematics.h"
#include "rsp/rsp_smoothness.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RSP_SWING_DIM 5               /* x, y, z, yaw, pitch */
#define RSP_SWING_MAX_WAYPOINTS 32

typedef struct rsp_swing_path {
    int n;                                        /* waypoints, 2..RSP_SWING_MAX_WAYPOINTS */
    double w[RSP_SWING_MAX_WAYPOINTS][RSP_SWING_DIM];
    double foot_yaw;                              /* sole heading, rad (q7 = yaw - foot_yaw) */
} rsp_swing_path_t;

typedef struct rsp_swing_params {
    int family;              /* IK family 1..8 */
    double v_max;            /* joint speed limit, rad/s */
    double a_max;            /* joint acceleration limit, rad/s^2 (INFINITY: none; the gaits' timing,
                                rsp_time_scaling.h; the swing's own times use the saturation rule) */
    double step_height;      /* H, m (the paper: 0.06 or 0.10) */
    double ground_z;         /* J7 height in B with the foot on the ground, m */
    double coll_margin;      /* clearance required by the capsule check, m (default 0.01) */
    double standoff_tol;     /* allowed dip below ground + H, m (default 1e-6) */
    double time_rel_tol;     /* relative accuracy of the time, default 1e-3 */
    double sample_step;      /* initial EE sample spacing, m (default 0.01) */
    rsp_smoothness_params_t smooth;
} rsp_swing_params_t;

/* Defaults: family RSP_IK_PAPER_8TH_FAMILY, v_max 1, a_max RSP_AMAX_DEFAULT, H 0.06, ground_z -0.70
 * (the speed map's best height, docs/workspace.md), margins as above. */
void rsp_swing_params_default(rsp_swing_params_t *p);

#define RSP_SWING_MAX_BOXES 64

/* What the swing must clear besides itself and the chassis: stance legs
 * (their capsules in B, fixed during the swing; n = 0 for none; the crawl
 * planner also puts the other swings' stance legs here, mirrored into the
 * swing's frame) and boxes (axis-aligned in B, centre and half sizes; every
 * capsule of the limb clears each by more than coll_margin). */
#define RSP_SWING_MAX_NEIGHBOURS 24
typedef struct rsp_swing_obstacles {
    int n;
    rsp_limb_capsules_t limb[RSP_SWING_MAX_NEIGHBOURS];
    int n_boxes;
    double box_center[RSP_SWING_MAX_BOXES][3], box_half[RSP_SWING_MAX_BOXES][3];
} rsp_swing_obstacles_t;

/* 0, or RSP_EINVAL naming `who` when obs (NULL: none) holds more limbs or
 * boxes than it can. */
int rsp_swing_obstacles_check(const rsp_swing_obstacles_t *obs, const char *who, rsp_err_t *err);

typedef struct rsp_swing_report {
    int feasible;
    char reason[160];        /* first failure, "" when feasible */
    double t_lift, t_free, t_lower, t_total; /* s */
    double min_standoff;     /* min over the free part of lowest sole point - (ground + H), m */
    double min_clearance;    /* min capsule distance seen (self, body, others), m */
    double worst_ratio;      /* rsp_check_joint_path's worst dq / ds */
    int samples;             /* samples of the final sampling (all three parts) */
    int refinements;         /* doublings of the sampling */
    double q_start[RSP_LIMB_JOINTS], q_end[RSP_LIMB_JOINTS]; /* on the ground */
} rsp_swing_report_t;

/* Scratch for the dense samples (preallocated, reused across calls). */
typedef struct rsp_swing_work rsp_swing_work_t;
/* capacity: samples per evaluation (e.g. 4096); evaluations needing more
 * report RSP_ERANGE. */
int rsp_swing_work_create(int capacity, rsp_swing_work_t **out, rsp_err_t *err);
void rsp_swing_work_destroy(rsp_swing_work_t *work);

/* Evaluate a path. q_hint: NULL, or joints near the wanted liftoff
 * configuration (the family's IK solution at the liftoff pose nearest to it
 * is taken; with NULL the first). Returns 0 when the evaluation ran (verdict
 * in report->feasible), RSP_EINVAL for bad arguments or a path whose ends
 * are not at ground_z + H with pitch 0, RSP_ERANGE when the work capacity
 * is too small; err (may be NULL) says why. */
int rsp_swing_evaluate(const rsp_model_t *model, const rsp_swing_params_t *params,
                       const rsp_swing_path_t *path, const double *q_hint,
                       const rsp_swing_obstacles_t *obstacles, rsp_swing_work_t *work,
                       rsp_swing_report_t *report, rsp_err_t *err);

/* The samples of the last successful evaluation: count, and pointers into
 * the work (valid until the next call): joints, the time at each sample
 * under the saturation rule (t[0] = 0), the part (0 lift, 1 free, 2 lower)
 * and the pose (x, y, z, yaw, pitch) of J7. */
int rsp_swing_samples(const rsp_swing_work_t *work, const double (**q)[RSP_LIMB_JOINTS],
                      const double **t, const int **part, const double (**pose)[RSP_SWING_DIM]);

/* The feasibility checks above on swing samples made elsewhere (e.g. the
 * Ipopt polish, rsp_swing_polish.h): n samples of FR joints with their
 * parts (0 lift, 1 free, 2 lower, in that order). Also checked, since the
 * samples were not built from a path here: every sample in params->family
 * (rsp_ik_family), the lift and lower on the vertical line above their
 * footholds with the foot flat and the yaw fixed (1e-6 m / rad), the first
 * and last samples flat on the ground. t (n, caller's) receives the times by
 * the saturation rule; report->t_* and the verdict as for rsp_swing_evaluate
 * (refinements 0). Returns 0, RSP_EINVAL. */
int rsp_swing_verify_samples(const rsp_model_t *model, const rsp_swing_params_t *params,
                             const rsp_swing_obstacles_t *obstacles, int n,
                             const double (*q)[RSP_LIMB_JOINTS], const int *part, double *t,
                             rsp_swing_report_t *report, rsp_err_t *err);

/* The lift of a swing on its own (which 0: straight up from the foothold of
 * ends' first waypoint, sampled as rsp_swing_evaluate samples it) or its
 * lower (which 1: straight down onto the last waypoint's foothold), for a
 * planner that makes the free part itself: the joints of its samples in the
 * order the swing runs them into q (cap rows). Returns the count (> 1), 0
 * with the reason in why (n bytes) when the family has no continuous IK
 * there, or a negative error for bad input or too small a cap. */
int rsp_swing_vertical(const rsp_model_t *model, const rsp_swing_params_t *params, const rsp_swing_path_t *ends,
                       const double *q_hint, int which, int cap, double (*q)[RSP_LIMB_JOINTS], char *why, size_t n);

/* The FR limb's clearance at q (surface distance, m) to itself, the
 * chassis and what obstacles holds (stance legs, boxes; may be NULL), the
 * one every swing check compares with coll_margin; *what (may be NULL)
 * names the nearest. */
double rsp_swing_clearance(const rsp_model_t *model, const rsp_swing_obstacles_t *obstacles,
                           const double q[RSP_LIMB_JOINTS], const char **what);

/* One configuration of the free part (e.g. a sampling-based planner's
 * state, rsp_swing_rrt.h), judged as the samples above are: 1 when q is
 * within the joint limits, in params->family, at least smooth.min_sigma
 * from a singularity, clear of itself, the chassis and obstacles by more
 * than coll_margin, and its sole at or above the standoff height (within
 * standoff_tol); else 0 with the first failure in why (n bytes; why may be
 * NULL). */
int rsp_swing_free_state_ok(const rsp_model_t *model, const rsp_swing_params_t *params,
                            const rsp_swing_obstacles_t *obstacles, const double q[RSP_LIMB_JOINTS], char *why,
                            size_t n);

/* Shape-preserving cubic through the path's waypoints (uniform knots): per
 * coordinate, between two knots it stays within their values, so a path
 * whose waypoints keep the standoff height never dips below it in between
 * (a natural spline would undershoot next to the low ends); C1. */
typedef struct rsp_swing_spline {
    int n;
    double y[RSP_SWING_MAX_WAYPOINTS][RSP_SWING_DIM];
    double d[RSP_SWING_MAX_WAYPOINTS][RSP_SWING_DIM]; /* slopes dy/du at the knots */
} rsp_swing_spline_t;
/* Returns 0 or RSP_EINVAL (n out of range, non-finite waypoint). */
int rsp_swing_spline_init(rsp_swing_spline_t *s, const rsp_swing_path_t *path);
/* Point at u in [0, n-1] (clamped there) and, if d is not NULL, d/du. */
void rsp_swing_spline_eval(const rsp_swing_spline_t *s, double u, double out[RSP_SWING_DIM],
                           double d[RSP_SWING_DIM]);

#ifdef __cplusplus
}
#endif
#endif
