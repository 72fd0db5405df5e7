/* Path IK by continuation: the solution of one family nearest a seed, for
 * dense samples along a trajectory (Ha & Byl sec. I.B: a smooth limb path
 * stays within one family; sec. II.C: swing paths are sequences of EE poses
 * of one family).
 *
 * Newton on q1..q6 from the seed (library FK and the 6x6 link-6 Jacobian) to
 * the pose within 1e-10 m / 1e-10 rad; the answer is accepted when its
 * family (rsp_ik_family) is the requested one and no joint moved more than
 * RSP_IK_TRACK_MAX_STEP. Otherwise the full solver (rsp_ik_solve_raw) is
 * asked and the family's solution nearest the seed (wrapped joint distance)
 * is taken. Every joint of the answer is then unwrapped to lie within pi of
 * the seed, so a continuous path gives continuous joints (a motor does not
 * wrap; the joint-limit check sees the real angle). q7 = yaw - foot_yaw
 * (rsp_ik.h), unwrapped the same way. */
#ifndef RSP_IK_TRACK_H
#define RSP_IK_TRACK_H

#include "rsp/rsp_kinematics.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Largest joint change (rad) Newton may make before the full solver is
 * asked: a bigger move means the seed was not close (or the family branch
 * jumped), and only the full solver can tell which solution is nearest. */
#define RSP_IK_TRACK_MAX_STEP 0.3

/* q_out: joints of `limb` for `pose` in `family` (1..8), nearest q_seed.
 * foot_yaw: the sole heading (NAN: q7 = 0). Returns 0; RSP_EUNREACHABLE when
 * the family has no solution at the pose; RSP_EINVAL for bad arguments
 * (NULL, non-finite, family out of range). q_out may alias q_seed. */
int rsp_ik_track(const rsp_model_t *model, rsp_limb_t limb, const rsp_foot_pose_t *pose,
                 int family, const double q_seed[RSP_LIMB_JOINTS], double foot_yaw,
                 double q_out[RSP_LIMB_JOINTS]);

#ifdef __cplusplus
}
#endif
#endif
