/* Smoothness check of a sampled joint path of one limb, the test every IK
 * trajectory needs before use. Ha & Byl sec. I.B: "to achieve smooth limb
 * trajectories, the robot must either remain within a particular kinematic
 * family or intentionally pass through a singularity, and even when
 * remaining in a particular family, it is possible for discrete jumps in
 * joint angles, so testing of IK trajectories for smoothness is always a
 * necessity"; docs/model.md sec. 6 (singular cases).
 *
 * Three defects are flagged:
 *  - a jump: between samples i-1 and i the joints move too far, either for
 *    the end effector's motion (the IK map jumped, e.g. onto another root of
 *    the family, while the EE path is smooth) or at all (a sample step too
 *    coarse to tell a jump from motion; a spike in one joint drags the EE
 *    along, so only this bound can catch it);
 *  - a singularity: rsp_limb_sigma_min(q[i]) < min_sigma;
 *  - a family change: family[i] != family[i-1] (optional array, see below).
 *
 * End-effector step between consecutive samples (FK of both):
 *     s = |dJ7| + RSP_SMOOTH_ROT_LENGTH * max(theta6, theta7)
 * with dJ7 the J7 displacement (m) and theta6, theta7 the rotation angles
 * (rad) between the two link-6 resp. link-7 (foot) orientations. Link 6 is
 * the planners' pose; link 7 adds the foot spin, so a q7 step shows up as an
 * EE step of its own, but a 2 pi wrap of q7 (same pose) does not. Then
 *     dq = max_j |q[i][j] - q[i-1][j]|  over all 7 joints (not wrapped: a
 *          2 pi jump is a real jump for the motor),
 * and the step is a jump when
 *     dq > max_joint_step, or
 *     s >= min_step_for_ratio  and  dq > max_joint_step_ratio * s, or
 *     s <  min_step_for_ratio  and  dq > max_abs_joint_step
 * (tiny or zero EE steps, e.g. a pause or IK round-off, are judged
 * absolutely because the ratio is meaningless there). With the defaults the
 * allowed step is dq <= min(0.2, max(0.05, 20 s)).
 *
 * Reading the ratio: dq / s is the fastest joint's speed (rad/s) per EE
 * speed (m/s), so a bound of 20 rejects a step on which the EE would move
 * slower than v_max / 20 (5 cm/s at 1 rad/s) with the fastest joint at
 * v_max (the paper's timing rule). A smooth path tends to dq / s = the local
 * inverse-Jacobian gain, which grows like 1 / sigma_min: over 2000 random
 * configurations with sigma_min >= 0.1 (the nominal stance has 0.14) the
 * worst of 200 sampled twist directions gave at most 17.4; with
 * 0.03 <= sigma_min < 0.1 up to 66. So with the defaults a smooth path is reported as a jump where it runs
 * close to a singularity (too slow for a fast gait anyway); raise
 * max_joint_step_ratio to accept such paths. A genuine jump of size J seen
 * at EE step s gives J / s, i.e. 0.1 rad at 2.5 mm is 40.
 *
 * Sampling: the check is only as fine as the samples. max_joint_step = 0.2
 * rad allows EE steps of about 5 cm near the nominal stance (gain ~3.7
 * rad/m there); spline a coarse path densely before checking it. */
#ifndef RSP_SMOOTHNESS_H
#define RSP_SMOOTHNESS_H

#include "rsp/rsp_kinematics.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Metres of EE travel one radian of foot rotation counts as: about the
 * link-6 lever |W - J7| = 0.225 m, so a rotation weighs like the wrist
 * displacement it causes. */
#define RSP_SMOOTH_ROT_LENGTH 0.2

typedef struct rsp_smoothness_params {
    double max_joint_step_ratio; /* largest dq (rad) per EE step s (m), default 20 */
    double min_sigma;            /* singularity bound on sigma_min, default 1e-3 */
    double min_step_for_ratio;   /* EE steps s below this (m) are judged by
                                    max_abs_joint_step; default 0.0025 =
                                    0.05 / 20, so the two tests meet
                                    continuously: dq <= max(0.05, 20 s) */
    double max_abs_joint_step;   /* rad, default 0.05 */
    double max_joint_step;       /* rad per sample whatever the EE does,
                                    default 0.2; INFINITY = no bound */
} rsp_smoothness_params_t;

void rsp_smoothness_params_default(rsp_smoothness_params_t *params);

typedef struct rsp_smoothness_report {
    int ok;              /* 1: no defect found */
    int first_bad_index; /* earliest sample with a defect (for a jump the
                            later sample of the pair, for a family change the
                            first sample of the new family); -1 if ok */
    double worst_ratio;  /* max over steps of dq / max(s, min_step_for_ratio) */
    double worst_sigma;  /* min over samples of sigma_min */
    int family_changed;  /* 1 if family[] was given and changed anywhere */
    char reason[128];    /* the defect at first_bad_index, "" if ok */
} rsp_smoothness_report_t;

/* Check q[0..n-1] (joints of `limb`). family: NULL, or n family numbers
 * (e.g. from rsp_ik_family) compared between consecutive samples. params:
 * NULL for the defaults. The whole path is always scanned, so worst_ratio and
 * worst_sigma cover every sample. Returns 0 when the check ran (the verdict
 * is report->ok), RSP_EINVAL for NULL model/q/report, a bad limb, n < 2, a
 * non-finite joint, or params that are NaN, infinite (except
 * max_joint_step = +INFINITY), not positive (max_joint_step_ratio,
 * max_abs_joint_step, max_joint_step) or negative (min_sigma,
 * min_step_for_ratio). */
int rsp_check_joint_path(const rsp_model_t *model, rsp_limb_t limb,
                         const double (*q)[RSP_LIMB_JOINTS], int n, const int *family,
                         const rsp_smoothness_params_t *params,
                         rsp_smoothness_report_t *report);

#ifdef __cplusplus
}
#endif
#endif
