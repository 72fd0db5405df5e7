/* Joint-speed analysis of one limb: the joint rates an end-effector motion
 * needs, the fastest end-effector speed the joint speed limit allows, and the
 * singularity measure. Ha & Byl sec. II.C ("calculating required joint
 * velocities for end effector motions in the reachable workspace, i.e. by
 * calculating the Jacobian across the workspace"; time is measured by
 * saturating the currently fastest joint at the limit) and sec. I.B.
 *
 * The Jacobian used throughout is the 6x6 one of joints 1-6 for the link-6
 * twist: rows 0-2 the linear velocity of J7 in B, rows 3-5 the angular
 * velocity of link 6 in B, i.e. the first six columns of
 * rsp_limb_jacobian(..., RSP_POINT_J7, ...). Joint 7 only spins the foot
 * about its own axis (through J7), so it is left out: it moves neither J7
 * nor link 6. */
#ifndef RSP_JOINT_SPEED_H
#define RSP_JOINT_SPEED_H

#include "rsp/rsp_kinematics.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Relative singularity bound of rsp_joint_rates: the 6x6 Jacobian counts as
 * singular when sigma_min / sigma_max < this. */
#define RSP_JOINT_RATES_RCOND 1e-9

/* Joint rates for a link-6 twist ee_twist = (v_J7[3], omega[3]) in B.
 * qdot[0..5] solve J6 qdot = twist exactly; qdot[6] = 0, so the foot spins
 * with link 6 (a caller that wants the sole heading foot_yaw = yaw - q7 held
 * fixed adds the yaw rate to qdot[6] itself). Returns 0, RSP_EINVAL for NULL
 * or non-finite input, RSP_EUNREACHABLE when J6 is singular (qdot then all
 * zero). */
int rsp_joint_rates(const rsp_model_t *model, rsp_limb_t limb, const double q[RSP_LIMB_JOINTS],
                    const double ee_twist[6], double qdot[RSP_LIMB_JOINTS]);

/* The paper's speed measure: the fastest translation speed of J7 along the
 * direction dir (normalised here; orientation held fixed) when the fastest of
 * joints 1-6 runs at params->v_max, i.e. v_max / max_i |qdot_i| for the
 * unit-speed twist (dir, 0). m/s. 0 at a singularity (as above); NAN for NULL
 * or non-finite input or a zero dir. */
double rsp_ee_speed_limit(const rsp_model_t *model, rsp_limb_t limb,
                          const double q[RSP_LIMB_JOINTS], const double dir[3]);

/* Smallest singular value of the 6x6 link-6 Jacobian (m/rad and
 * dimensionless rows mixed as they stand): the singularity measure, 0 at the
 * stretched limb q = 0. NAN for NULL or non-finite input. */
double rsp_limb_sigma_min(const rsp_model_t *model, rsp_limb_t limb,
                          const double q[RSP_LIMB_JOINTS]);

#ifdef __cplusplus
}
#endif
#endif
