/* The one-at-a-time crawl gait built from one front-right swing (Ha & Byl
 * sec. II intro, sec. III intro: eq. (4) and Fig. 6).
 *
 * Cycle (body frame B = COB, x forward; all positions relative to it):
 *   shift 0, swing FR, shift 1, swing RL, shift 2, swing FL, shift 3, swing RR.
 * Each shift moves the body forward by L/4 with all four feet fixed on the
 * ground; each swing moves one foot by L with the body still. So the body
 * advances L per cycle and "repositions before each footstep, so that the
 * total swing leg motion can use the same relative path with respect to the
 * COB" (Fig. 6): every front swing runs the FR path from x_s to x_e (the FL
 * one mirrored in y), every rear swing the mirror image in x run backwards
 * in time, from -x_e to -x_s (the paper's "mirrored in space and/or time").
 * In front-right terms (FR-equivalent X: x for front legs, -x for rear legs)
 * every foot lives on the segment [x_s, x_e] at y = y_s.
 *
 * Gait speed, eq. (4): v = L / (4 T_swing + T_shift), T_shift the sum of the
 * four shift times; reported in m/s and ft/min (50 ft/min = 0.254 m/s).
 *
 * The moving-body cycle (params swing_advance = b > 0, beyond the paper):
 * the body also moves forward by b during the free part of each swing, in
 * step with the swing foot (its share of b is the foot's travel in x so far
 * over the free part's whole; the lift and the lowering keep the body
 * still, so the foot leaves and meets the ground vertically), with the
 * stance feet fixed in the world; each shift then moves it by
 * s = (D - 3 b) / 4, D = x_e - x_s the swing's span in the body frame. A
 * foot still lives on [x_s, x_e] in the body frame, and the body and each
 * foot advance the stride L = D + b = 4 (s + b) per cycle; eq. (4) runs over
 * the stride. The swing is the same FR path; the stance legs now move
 * while a leg swings, and the time scaling times all 28 joints and the body
 * together, so what the shifts cost in the paper's cycle runs alongside the
 * swing. The true ZMP must then stay in the three-foot triangle as the
 * body moves; the planner's moving cycle keeps s >= 1 mm (a four-foot
 * support between a touchdown and the next liftoff) and a wider ZMP margin
 * (rsp_crawl_planner.h).
 *
 * Timing: the dense samples of the cycle are one geometric path, timed by
 * the time scaling (rsp_time_scaling.h) under the joint speed limit v_max,
 * the acceleration limit a_max and, with balance, the true ZMP of the 198
 * point masses inside the support of the feet down (the triangle of the
 * three stance sole discs during a swing, the four discs' hull during a
 * shift), the normal force and friction. Every phase boundary and every
 * corner of a swing (lift to free, free to lower) is a corner of the path,
 * where the robot comes to rest: the paper's gait stops the body for each
 * swing, and a swing foot cannot turn from straight up to forward at
 * speed. With a_max = INFINITY and balance 0 the timing is the paper's
 * saturation rule (the fastest joint always at v_max, velocity changing
 * instantly). The timed cycle is re-checked at 1 ms (rsp_timed_check):
 * speed, acceleration, true ZMP, normal force and friction.
 *
 * Stance legs: the foot is fixed on the ground (J7 at ground_z, foot
 * vertical) with a fixed heading (q7 = yaw - foot_yaw), and the L's yaw
 * follows the rule "x vs yaw from the optimized swing leg trajectory"
 * (sec. III intro), here linear in the FR-equivalent X between the swing's
 * ends: psi(X) = psi_s + (psi_e - psi_s) (X - x_s) / (x_e - x_s). This is
 * continuous at liftoff and touchdown by construction. (The stance yaw law
 * of the IK tables, rsp_ik_table.h, is what the planners use to choose
 * psi_s and psi_e.) Shift times saturate the fastest of the 28 joints, like
 * swings.
 *
 * A periodic gait needs the foot to land at the y it lifted from (the body
 * moves in x only), so the swing path must start and end at the same y; the
 * paper's "start and end y coordinates need not match exactly" is read as:
 * the common stance y may move by a few mm (the gradient search does that).
 *
 * Checks over the whole cycle (every dense sample): joint limits of all
 * legs; capsule clearance limb-limb, limb-body and within each limb above the
 * swing's coll_margin; during each swing the whole-body COM (198 point
 * masses' parent bodies, rsp_model_com) projected on the ground inside the
 * support polygon by com_margin, the polygon being the convex hull of the
 * stance feet's sole discs (the triangle of the three stance sole centres
 * widened by the foot radius, 5.5 cm; the same widening the two-at-a-time
 * gait's support uses), and during shifts inside the four feet's hull; each leg's joint path smooth (rsp_check_joint_path);
 * joints continuous at phase boundaries. */
#ifndef RSP_CRAWL_H
#define RSP_CRAWL_H

#include "rsp/rsp_swing.h"
#include "rsp/rsp_time_scaling.h"
#include "rsp/rsp_timed_path.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RSP_FTMIN_PER_MPS (60.0 / 0.3048)

#define RSP_CRAWL_MAX_BOXES 8

typedef struct rsp_crawl_params {
    rsp_swing_params_t swing; /* family, v_max, a_max, H, ground_z, margins, smoothness */
    double com_margin;        /* static COM margin, m (default 0.02) */
    double shift_step;        /* initial body sample spacing in a shift, m (default 0.005) */
    int balance;              /* 1 (default): the timing keeps the true ZMP in the support */
    double zmp_margin;        /* m (default RSP_TS_ZMP_MARGIN_DEFAULT) */
    double mu;                /* friction coefficient (default RSP_TS_MU_DEFAULT) */
    int timed_check;          /* 1 (default): re-check the timed cycle at 1 ms; the searches
                                 that build many candidate cycles turn it off */
    /* Boxes the whole robot clears by swing.coll_margin at every sample of
     * every cycle (a first step to rough terrain, the paper's future work):
     * world frame, the ground at z = 0, the body at x = 0 where the first
     * cycle starts, walking +x with zero yaw; axis-aligned, centre and half
     * sizes; checked over box_cycles cycles (default 1), each L further. */
    int n_boxes;
    double box_center[RSP_CRAWL_MAX_BOXES][3], box_half[RSP_CRAWL_MAX_BOXES][3];
    int box_cycles;
    /* The cycle structure. 0 (default): the paper's, the body still through
     * every swing. b > 0: the body also moves forward by b during the free
     * part of each swing (in step with the swing foot), and each shift by
     * (D - 3 b) / 4 (D = x_e - x_s, the swing's span), 0 <= b <= D / 3: a
     * stride of L = D + b per cycle (the moving-body cycle, see above). */
    double swing_advance;
    /* The body's pacing in the moving cycle: its fraction of b through the
     * free part is the swing foot's fraction of its x travel raised to this
     * power (default 1: in step; below 1 the body leads, above it lags).
     * RSP_CRAWL_PACE_MIN..MAX. The whole-cycle polish searches it. */
    double swing_pace;
} rsp_crawl_params_t;

#define RSP_CRAWL_PACE_MIN 0.25
#define RSP_CRAWL_PACE_MAX 4.0

void rsp_crawl_params_default(rsp_crawl_params_t *p);
/* The paper's timing on p: no acceleration limit, no balance constraint in
 * the timing (the saturation rule; the static COM margin still holds). The
 * value-iteration tables are built with it, so they stay the paper's. */
void rsp_crawl_params_saturation(rsp_crawl_params_t *p);

enum { RSP_CRAWL_PHASES = 8 }; /* shift 0, swing FR, shift 1, swing RL, ... */
/* The leg of swing k = 0..3 (phase 2 k + 1): FR, RL, FL, RR. */
rsp_limb_t rsp_crawl_swing_leg(int k);

typedef struct rsp_crawl_report {
    int feasible;
    char reason[200];
    double step_length;                  /* D = x_e - x_s, the swing's span in the body frame, m */
    double swing_advance;                /* b, the body's advance during each swing, m */
    double swing_pace;                   /* the body's pacing exponent in the swings (rsp_crawl_params_t) */
    double stride;                       /* L = D + b, the body's and each foot's advance per cycle, m */
    double t_swing, t_lift, t_free, t_lower; /* the FR swing, s */
    double t_swing_leg[4];               /* the swings in cycle order (FR, RL, FL, RR), s */
    double t_shift[4], t_shift_total;    /* s */
    double cycle_time;                   /* 4 t_swing + t_shift_total */
    double speed_mps, speed_ftmin;       /* eq. (4): stride / cycle_time */
    double min_com_margin;               /* over the swings, m (negative: outside) */
    double min_clearance;                /* capsules over the cycle, m */
    double psi_s, psi_e;                 /* stance yaw rule ends (FR), rad */
    int samples;                         /* dense samples of the cycle */
    double v_max, a_max;                 /* the limits the cycle is timed at */
    double zmp_margin;                   /* the true ZMP's margin it is timed with, m (balance) */
    rsp_ts_result_t timing;              /* the time scaling's result */
    int timed_checked;                   /* the 1 ms check ran (and passed, if feasible) */
    double limit_use;                    /* share of the cycle with a joint at >= 0.9 v_max */
    double peak_speed, peak_accel;       /* at the 1 ms check, rad/s and rad/s^2 */
    double min_zmp_margin;               /* true ZMP inside the support, m (1 ms check) */
    double max_friction;                 /* |F_xy| / F_z (1 ms check) */
} rsp_crawl_report_t;

typedef struct rsp_crawl_plan rsp_crawl_plan_t;

/* capacity: dense samples of one cycle (e.g. 20000). All scratch is
 * allocated here; building and sampling allocate nothing. The model must
 * outlive the plan. */
int rsp_crawl_plan_create(const rsp_model_t *model, int capacity, rsp_crawl_plan_t **out,
                          rsp_err_t *err);
void rsp_crawl_plan_destroy(rsp_crawl_plan_t *plan);

/* Build and check the cycle for an FR swing path (rsp_swing.h). Returns 0
 * when it ran (verdict in report->feasible; an infeasible plan cannot be
 * sampled), RSP_EINVAL for bad input (named in err), RSP_ERANGE when the
 * capacity is too small. */
int rsp_crawl_plan_build(const rsp_model_t *model, const rsp_crawl_params_t *params,
                         const rsp_swing_path_t *path, const double *q_hint,
                         rsp_crawl_plan_t *plan, rsp_crawl_report_t *report, rsp_err_t *err);

/* The same for a swing given as dense FR joint samples (e.g. polished,
 * rsp_swing_polish.h) with their parts (0 lift, 1 free, 2 lower): they are
 * checked by rsp_swing_verify_samples (times by the saturation rule) and
 * must start and end at the footholds and yaws of `ends` (its first and last
 * waypoints; its foot_yaw is the sole heading). Copied into the plan. */
/* The crawl's boxes (params) as the FR swing sees them in plan's cycle: for
 * each swing of the cycle and each checked cycle, the boxes in the body
 * frame of that swing, mirrored into the FR leg's frame (the other legs'
 * swings are FR's mirrored), appended to obs->box_*; in the moving-body
 * cycle each box swept back over the body's advance b in that swing. The
 * body's poses at each swing's start and end do not depend on the swing's
 * shape, so a cycle built from any swing of the same footholds gives them. 0, RSP_EINVAL (plan not built) or
 * RSP_ERANGE (more than RSP_SWING_MAX_BOXES). */
int rsp_crawl_fr_boxes(const rsp_crawl_plan_t *plan, const rsp_crawl_params_t *params, rsp_swing_obstacles_t *obs,
                       rsp_err_t *err);

int rsp_crawl_plan_build_samples(const rsp_model_t *model, const rsp_crawl_params_t *params,
                                 const rsp_swing_path_t *ends, int n,
                                 const double (*q)[RSP_LIMB_JOINTS], const int *part,
                                 rsp_crawl_plan_t *plan, rsp_crawl_report_t *report, rsp_err_t *err);

/* A built, feasible plan at time t >= 0 (periodic: cycle c = floor(t / T)
 * adds c L to the body x, L the stride). The timed path (rsp_timed_path.h) between the
 * dense samples: cubic Hermite in the path parameter, so the speed and
 * acceleration are those the 1 ms check saw (stance feet are exact at the
 * dense samples and move by microns in between). body = (x, y, z, yaw) of B in the world
 * (ground at z = 0, start of the cycle at x = 0). phase: 0..7 as above;
 * stance_mask: bit limb set when that foot is on the ground. No allocation.
 * Returns 0, RSP_EINVAL (no feasible plan, t < 0 or not finite). */
int rsp_crawl_plan_sample(const rsp_crawl_plan_t *plan, double t, double q[RSP_NUM_JOINTS],
                          double body[4], int *phase, unsigned *stance_mask);
double rsp_crawl_plan_cycle_time(const rsp_crawl_plan_t *plan);
double rsp_crawl_plan_step_length(const rsp_crawl_plan_t *plan); /* the stride L = D + b */
/* The cycle's timed path (rsp_timed_path.h) as the last build left it, for
 * re-timing studies and benchmarks; re-solving it changes the plan. */
rsp_timed_path_t *rsp_crawl_plan_path(rsp_crawl_plan_t *plan);
const rsp_timed_path_t *rsp_crawl_plan_timed_path(const rsp_crawl_plan_t *plan);
/* Dense samples (times, body x, joints) of the cycle for checks and export;
 * the times are the timed cycle's. */
int rsp_crawl_plan_dense(const rsp_crawl_plan_t *plan, const double **t, const double **body_x,
                         const double (**q)[RSP_NUM_JOINTS], const int **phase);

#ifdef __cplusplus
}
#endif
#endif
