/* The two-at-a-time (trot-walk) gait planned by ZMP preview control (Ha &
 * Byl sec. II.B, eqs. (1)-(2), Fig. 4; sec. III.A).
 *
 * Footholds (world frame: ground z = 0, x forward). Pair A = (FR, RL) and
 * pair B = (FL, RR) swing in turn (rsp_zmp_reference.h). A pair whose
 * diagonal midpoint is at x = p has its front foot at (p + X_n, +-|y_s|) and
 * its rear foot at (p - X_n, -+|y_s|), so its midpoint lies on the x axis.
 * At the start pair B stands around p = 0 and pair A around p = -L/2; every
 * swing moves a pair's midpoint by L (its feet by L), so the ZMP reference
 * (the stance pair's midpoint, moved to the next one during the four-foot
 * transfer) advances L/2 per motion.
 *
 * Timeline: a standing start of t_start (four feet down, reference at 0),
 * `cycles` cycles of swing A, transfer, swing B, transfer (phase times from
 * the timing rule, rsp_zmp_timing.h), and a standing stop of t_stop with the
 * reference held. A swing foot rises vertically by H over t_lift, moves L
 * forward at height H, and comes down vertically over t_lift; each part is
 * a minimum-jerk profile (zero velocity and acceleration at its ends, so the
 * joint velocities are continuous). With swing_overlap o > 0 the forward
 * motion starts after (1 - o) of the lift and ends (1 - o) of the lower
 * before touchdown, so the foot rounds the corners of its path (still at
 * rest on the ground at liftoff and touchdown); the foot leaves the
 * standoff height H only where it lifts or lowers.
 *
 * COM: preview control of the cart-table model (rsp_preview.h) on the x
 * reference; the y reference is 0 throughout (the diagonal midpoints of a
 * symmetric stance), so the COM stays on the x axis.
 *
 * COB from COM: "joint trajectories for a nominal double support motion ...
 * in terms of the COB coordinate ... record corresponding COM location ...
 * This monotonic function (from COB to COM) is then inverted" (sec. II.B).
 * Our nominal motion, over one cycle of body positions b (relative to B's
 * midpoint, b in [-L/4, 3L/4)): the stance pair's feet at their footholds,
 * the swing pair's feet at the mirror image of the stance feet about the
 * body's y-z plane (a swing foot's x relative to the body is minus that of
 * the stance foot on its side), lifted by H cos^2(2 pi u / L), u = b - p,
 * so the nominal motion is continuous where the support changes
 * (u = +-L/4). COM_x(b) = b + off_x(b) is sampled (RSP_ZMP_MAP_SAMPLES),
 * checked to be strictly increasing (the plan is rejected, saying so, if it
 * is not), and inverted by bisection on its piecewise-linear interpolation;
 * the COB's y is -off_y(b), its z fixed, its yaw 0. The real plan differs
 * from the nominal motion (the swing feet lift and lower vertically), which
 * is why its true ZMP is checked. Beyond the paper, com_iterations fixed-
 * point corrections then move the COB by the difference between the preview
 * COM and the plan's own whole-body COM (rsp_model_com) at every sample, so
 * the plan's COM follows the preview's (the map's error is reported before
 * and after).
 *
 * Legs: every foot's link-6 yaw follows the IK table's yaw law at its J7
 * position (rsp_yaw_law_eval_limb), pitch and roll 0 (the foot stays
 * perpendicular to the ground, sec. II intro), and its sole heading is
 * fixed (the yaw law's value at the nominal stance, so q7 is about 0 there);
 * all joints come from the IK table (rsp_ik_table_lookup, exact to 1e-10).
 *
 * Checks over every sample of the plan: the IK exists in the table's family,
 * joint limits, capsule clearance > coll_margin, each leg's joint path
 * smooth (rsp_check_joint_path), and the true ZMP of the 198 point masses
 * (eq. (2), rsp_true_zmp.h) inside the support: while a pair swings, the
 * segment between the two stance soles widened by the foot radius (5.5 cm);
 * with four feet down, the hull of the four sole discs. The largest joint
 * speed (finite differences of the dt samples) is reported for the whole
 * plan and for the steady cycle (the middle one, cycles / 2); the plan is
 * within the limit when the whole-plan peak is at most legs.v_max.
 *
 * The OPTIMAL timing rule (rsp_zmp_timing.h): the plan built as above from
 * the rule's nominal phase times is a geometric path; the geometric checks
 * (IK, limits, clearance, smoothness) hold for it whatever its timing, and
 * the time scaling (rsp_time_scaling.h) then re-times the whole plan, rest
 * to rest, at legs.v_max and legs.a_max with the true ZMP inside the support
 * (ts_zmp_margin), the normal force and friction (mu). The re-timed plan is
 * re-checked at 1 ms (rsp_timed_check) and sampled from the timed path
 * (rsp_timed_path.h, one sample every two of the nominal plan's). The speed
 * is the step length over the re-timed steady cycle; limit_use is the share
 * of that cycle with some joint at >= 0.9 v_max (for every rule). */
#ifndef RSP_ZMP_GAIT_H
#define RSP_ZMP_GAIT_H

#include "rsp/rsp_ik_table.h"
#include "rsp/rsp_preview.h"
#include "rsp/rsp_swing.h"
#include "rsp/rsp_time_scaling.h"
#include "rsp/rsp_timed_path.h"
#include "rsp/rsp_zmp_timing.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RSP_ZMP_MAP_SAMPLES 256 /* nominal-motion samples over one cycle */
enum { RSP_ZMP_PHASE_STAND = 4 }; /* after RSP_ZMP_PHASE_SWING_A .. TRANSFER_2 */

typedef struct rsp_zmp_gait_params {
    rsp_swing_params_t legs;      /* family (must be the table's), v_max, step_height H,
                                     ground_z, coll_margin, smooth; the rest unused */
    double step_length;           /* L, m (0 < L <= 1) */
    double stance_x;              /* X_n: FR-equivalent x of a stance foot over its pair's
                                     midpoint, m (default 0.60) */
    double stance_y;              /* y of the FR foot, m (< 0; default -0.45) */
    rsp_zmp_timing_t timing;      /* timing.step_height must equal legs.step_height */
    rsp_preview_params_t preview; /* z_c NAN (default): the nominal motion's mean COM height */
    int cycles;                   /* 1..10000 (default 4) */
    double t_start, t_stop;       /* standing before and after, s (default 1.6 each) */
    double zmp_margin;            /* true ZMP at least this inside the support, m (default 0) */
    double swing_overlap;         /* share of the lift and of the lower during which the swing
                                     foot already (still) moves forward, 0..1 (default 0: straight
                                     up, forward, straight down) */
    double ts_zmp_margin;         /* OPTIMAL: the timing's true-ZMP margin, m (default
                                     RSP_TS_ZMP_MARGIN_DEFAULT) */
    double mu;                    /* OPTIMAL: friction coefficient (default RSP_TS_MU_DEFAULT) */
    int steady_only;              /* 1: legs, checks and (OPTIMAL) the periodic timing of the steady
                                     cycle alone, no 1 ms check; for searches: the report holds
                                     the cycle's figures, the plan cannot be sampled (default 0) */
    int com_iterations;           /* COB corrections by the plan's own COM, 0..10 (default 0:
                                     the paper's nominal map alone; 2 brings the ZMP bias
                                     under 1 mm but the need up by ~20 %, docs/zmp.md) */
} rsp_zmp_gait_params_t;

/* Defaults as above: family RSP_IK_PAPER_3RD_FAMILY (our family 6, the one
 * holding the nominal stance N1, whose table and yaw law are the "in-house
 * IK table" the paper's stance legs come from; family 3's yaw law reaches
 * only x in [0.48, 0.66] at y -0.45, z -0.70, too little for a trot), H 0.06,
 * ground_z -0.70, v_max 1, L 0.1, timing RSP_ZMP_TIMING_SQRT
 * (rsp_zmp_timing_default). */
void rsp_zmp_gait_params_default(rsp_zmp_gait_params_t *p);

typedef struct rsp_zmp_gait_report {
    int feasible;                 /* IK, limits, clearance, smoothness, true ZMP support */
    int within_limit;             /* feasible and peak_joint_speed <= legs.v_max */
    char reason[240];             /* why not feasible / not within the limit; "" if both */
    double step_length;           /* m */
    rsp_zmp_phases_t phases;      /* T_s, T_d, t_lift, cycle, speed (m/s) */
    double speed_mps, speed_ftmin;
    double z_c;                   /* COM height used by the preview, m */
    double duration;              /* whole plan, s */
    int samples, steady_first, steady_last; /* sample indices of the steady cycle */
    double peak_joint_speed;      /* whole plan, rad/s */
    double peak_joint_speed_steady; /* steady cycle, rad/s (the gait's need) */
    int peak_joint;               /* 0..27 (limb-major) of the steady peak */
    double peak_time;             /* plan time of the steady peak, s */
    double map_min_slope;         /* min dCOM_x/dCOB_x of the nominal map (> 0: monotonic) */
    double map_off_min, map_off_max; /* COM_x - COB_x over the nominal motion, m */
    double com_map_error_nominal; /* max |COM - preview COM| (x) with the nominal map alone, m */
    double com_map_error;         /* the same after the corrections, m */
    double preview_error;         /* max |cart-table ZMP - reference| during swings, m */
    double zmp_bias[2], zmp_std[2]; /* true - cart-table ZMP over the steady cycle (x, y), m */
    double zmp_err_max;           /* max |true - cart-table| (x, y) over the plan, m */
    double min_zmp_margin;        /* true ZMP to the support edge over the plan, m */
    double min_zmp_margin_steady; /* the same over the steady cycle */
    double min_clearance;         /* capsules over the plan, m */
    double periodicity;           /* max joint difference between the steady cycle's ends, rad */
    double body_speed_max;        /* max COB x speed, m/s */
    double plan_seconds;          /* wall time of the build */
    double limit_use;             /* steady cycle: share with a joint at >= 0.9 legs.v_max */
    /* OPTIMAL only: */
    int timed;                    /* re-timed by the time scaling */
    rsp_zmp_phases_t phases_nominal; /* the nominal path's phase times (phases: as timed) */
    double peak_joint_accel;      /* whole plan at the 1 ms check, rad/s^2 */
    double min_zmp_margin_timed;  /* whole plan at the 1 ms check, m */
    rsp_ts_result_t timing;       /* the time scaling's result */
} rsp_zmp_gait_report_t;

typedef struct rsp_zmp_plan rsp_zmp_plan_t;

/* capacity: samples of the plan (at the preview's dt; e.g. 20000 = 100 s at
 * 5 ms). The model and table must outlive the plan. All per-sample storage
 * is allocated here. */
int rsp_zmp_plan_create(const rsp_model_t *model, const rsp_ik_table_t *table, int capacity,
                        rsp_zmp_plan_t **out, rsp_err_t *err);
void rsp_zmp_plan_destroy(rsp_zmp_plan_t *plan);

/* Plan and check. Returns 0 when it ran (verdict in report: an infeasible
 * plan cannot be sampled), RSP_EINVAL for bad parameters (named in err),
 * RSP_ERANGE when the capacity is too small, RSP_ENOMEM, RSP_ENOCONVERGE
 * (preview gains). Building allocates the preview controller and its
 * reference buffer (planning runs off any real-time thread); sampling
 * allocates nothing. */
int rsp_zmp_plan_build(rsp_zmp_plan_t *plan, const rsp_zmp_gait_params_t *params,
                       rsp_zmp_gait_report_t *report, rsp_err_t *err);

/* Called by rsp_zmp_plan_build once a path is built and passes its checks,
 * before it is timed: its first configuration (body x, y, z, yaw), which
 * the timing keeps (a caller may start moving there). A nonzero return
 * ends the build with that code (a negative one; RSP_EINVAL otherwise).
 * Not called for a steady-only evaluation. */
typedef int (*rsp_zmp_path_fn)(void *ctx, const double q0[RSP_NUM_JOINTS], const double body0[4]);
/* Sets the plan's hook (NULL: none) for the builds that follow. */
void rsp_zmp_plan_on_path(rsp_zmp_plan_t *plan, rsp_zmp_path_fn fn, void *ctx);

/* A built, feasible plan at time t in [0, duration] (t = 0: the start of the
 * standing start). Joints and body linear between samples. body = (x, y, z,
 * yaw) of the COB in the world. phase: RSP_ZMP_PHASE_*; stance_mask: bit
 * limb set when that foot is on the ground. Returns 0, RSP_EINVAL (no
 * feasible plan, t outside the plan or not finite). No allocation. */
int rsp_zmp_plan_sample(const rsp_zmp_plan_t *plan, double t, double q[RSP_NUM_JOINTS], double body[4],
                        int *phase, unsigned *stance_mask);
double rsp_zmp_plan_duration(const rsp_zmp_plan_t *plan); /* NAN if not feasible */

/* Dense samples (every dt) of the last build, feasible or not (up to the
 * sample where it stopped): times, COB (x, y), joints, phase, preview COM x,
 * cart-table ZMP x, reference x, true ZMP (x, y; NAN at the ends). Returns
 * the count. Any pointer may be NULL. */
typedef struct rsp_zmp_dense {
    const double *t, (*body)[2], (*q)[RSP_NUM_JOINTS];
    const int *phase;
    const double *com_x, *zmp_pm, *zmp_ref, (*zmp_true)[2];
} rsp_zmp_dense_t;
int rsp_zmp_plan_dense(const rsp_zmp_plan_t *plan, rsp_zmp_dense_t *out);

/* The OPTIMAL rule's timed path as the last build left it (the whole plan,
 * or with steady_only the steady cycle), for re-timing studies and
 * benchmarks; re-solving it changes the plan. */
rsp_timed_path_t *rsp_zmp_plan_path(rsp_zmp_plan_t *plan);
const rsp_timed_path_t *rsp_zmp_plan_timed_path(const rsp_zmp_plan_t *plan);

/* The nominal COB-to-COM map of the last build: n samples of b (COB x
 * relative to B's first midpoint) and COM - COB (x, y, z). Returns n (0
 * before a build). */
int rsp_zmp_plan_map(const rsp_zmp_plan_t *plan, const double **b, const double (**off)[3]);

#ifdef __cplusplus
}
#endif
#endif
