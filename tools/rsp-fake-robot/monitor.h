/* The fake robot's judge of the setpoint stream (rsp-fake-robot): it
 * integrates the body's progress from the stance feet, measures the speed over
 * whole gait cycles and counts what a real robot would not survive. Pure
 * computation on joint_setpoint_t messages (no LCM, no clock), so it can be
 * fed from memq:// or a log.
 *
 * Per setpoint k (in arrival order; "consecutive" = seq(k) = seq(k-1) + 1):
 *  - joint_limit: any limb outside rsp_within_limits, or a non-finite value
 *    (such a setpoint is otherwise ignored);
 *  - velocity: |q_k - q_{k-1}| / dt > v (1 + 1e-3) + 1e-9 for any joint, with
 *    v the robot's joint-speed limit (joint_speed_limit), or the setpoint's
 *    vmax_k when that is lower (a setpoint's own vmax is not trusted to raise
 *    the robot's limit); dt from the utimes (a valid bound across gaps too);
 *  - accel: |q_{k+1} - 2 q_k + q_{k-1}| / dt^2 > a (1 + 1e-2) for any joint
 *    over a consecutive, evenly spaced triple (within 1 us), with a the
 *    robot's joint-acceleration limit (joint_accel_limit) or the setpoint's
 *    amax when lower, as for the speed. The 1 % covers a motion checked by
 *    central differences at 1 ms and sampled here at the stream's own
 *    instants. A triple with two consecutive holding setpoints (request_id
 *    0) is not judged: the hold moves only by a resync, to where the robot
 *    is (a plan starts and ends at rest, so nothing else is left out);
 *  - slip: a limb on the ground in both of two consecutive setpoints whose
 *    sole's world position (setpoint body pose x, y, z, yaw + limb FK) moves
 *    by more than slip_tol;
 *  - support: the true ZMP (rsp_true_zmp over k-1, k, k+1 when they are
 *    consecutive and evenly spaced in time, within 1 us) or, when no such
 *    triple exists (the first and last setpoint, around gaps), the COM, must
 *    have a signed distance to the convex hull of the stance soles (a segment
 *    for 2 feet) + foot_radius >= zmp_margin; 0 or 1 stance foot is a
 *    violation;
 *  - gaps: a seq jump, a utime that does not increase, or (while a plan runs,
 *    request_id != 0 in both) a utime step above 3 setpoint periods (the
 *    period is the median of the last 63 steps between consecutive seqs).
 *
 * Progress: for two consecutive setpoints the body displacement is minus the
 * mean change of the world-oriented sole positions relative to the body
 * (R(yaw) FK) over the limbs on the ground in both; without such a limb, or
 * across a seq gap, the planned body displacement is taken instead. The
 * integrated body starts at the first setpoint's body position. distance and
 * duration sum the steps between two setpoints that both belong to a plan
 * (request_id != 0).
 *
 * Cycles: a cycle starts at a setpoint with phase 0 (request_id != 0) whose
 * predecessor had another phase or another request; it is complete at the
 * next cycle start of the same request, or when the plan leaves the gait's
 * phases (phase -1 or 4, request change) after reaching its last phase (7 for
 * the crawl, 3 for two-at-a-time). Its speed is the integrated body x
 * advance over the cycle divided by its duration. */
#ifndef RSP_FAKE_ROBOT_MONITOR_H
#define RSP_FAKE_ROBOT_MONITOR_H

#include <stdint.h>
#include <stdio.h>

#include "json_out.h"
#include "rsp/rsp_model.h"
#include "rsp/rsp_true_zmp.h"
#include "rsp_joint_setpoint_t.h"
#include "rsp_plan_status_t.h"

#define FR_PERIOD_WINDOW 63

enum { FR_V_VELOCITY, FR_V_JOINT_LIMIT, FR_V_SLIP, FR_V_SUPPORT, FR_V_GAPS, FR_V_ACCEL, FR_V_COUNT };

typedef struct fr_params {
    double slip_tol;   /* m */
    double zmp_margin; /* m */
    double max_gap_s;  /* a time gap counts above this; 0: above 3 setpoint periods */
    double joint_speed_limit; /* rad/s, the robot's; 0: the model's v_max */
    double joint_accel_limit; /* rad/s^2, the robot's; 0: RSP_AMAX_DEFAULT */
    int report_max;    /* violations described per kind (stderr) */
    FILE *report;      /* where to describe them; NULL = silent */
} fr_params_t;

typedef struct fr_monitor {
    const rsp_model_t *model;
    rsp_data_t *data;
    rsp_zmp_work_t *zw;
    fr_params_t p;

    /* The last three accepted setpoints (hist[2] newest) and, per entry, the
     * sole positions relative to the body in world orientation. */
    int n_hist;
    rsp_joint_setpoint_t hist[3];
    double rel[3][RSP_NUM_LIMBS][3];
    int support_pending; /* hist[2] still awaits its support check */

    long long setpoints;
    long long setpoints_other; /* addressed to another robot, ignored */
    long long violations[FR_V_COUNT];
    double peak_accel; /* rad/s^2, the largest judged joint acceleration */
    /* The last FR_PERIOD_WINDOW utime steps between consecutive seqs. */
    int64_t steps_us[FR_PERIOD_WINDOW];
    long long n_steps;

    double body[3];    /* integrated body position (world) */
    double distance;   /* body x advance over steps into setpoints of a plan */
    double duration;   /* s, the same steps' time */

    /* The open cycle. */
    int cycle_open;
    int64_t cycle_request;
    int cycle_gait, cycle_max_phase;
    int64_t cycle_t0;
    double cycle_x0;
    double *cycle_speeds;
    int n_cycles, cap_cycles;

    int have_predicted;
    double predicted_speed;
} fr_monitor_t;

int fr_monitor_init(fr_monitor_t *m, const rsp_model_t *model, const fr_params_t *p, rsp_err_t *err);
void fr_monitor_free(fr_monitor_t *m);
void fr_monitor_add(fr_monitor_t *m, const rsp_joint_setpoint_t *sp);
/* A setpoint as a robot of identity own_id receives it: judged (fr_monitor_add)
 * and 1 when addressed to it; counted as another robot's stream and 0
 * otherwise (the robot then ignores it). */
int fr_monitor_take(fr_monitor_t *m, const rsp_joint_setpoint_t *sp, int64_t own_id);
/* A plan's status: its predicted speed when it carries one (positive and
 * finite; rejections and stop requests carry none). */
void fr_monitor_add_status(fr_monitor_t *m, const rsp_plan_status_t *msg);
/* Runs the checks still pending on the last setpoint (call once at the end). */
void fr_monitor_finish(fr_monitor_t *m);
/* Median of the complete cycles' speeds; NAN when none. */
double fr_monitor_measured_speed(const fr_monitor_t *m);
/* The summary object (see rsp-fake-robot --help), and its fields alone for
 * a summary that adds its own (rsp-sim-robot). */
void fr_monitor_write_summary(const fr_monitor_t *m, json_t *w);
void fr_monitor_write_fields(const fr_monitor_t *m, json_t *w);

/* Signed distance of z to the convex hull of the n points (n >= 2; a segment
 * or a point when they are collinear or coincide): > 0 inside, < 0 outside. */
double fr_hull_signed_distance(const double (*pts)[2], int n, const double z[2]);

#endif
