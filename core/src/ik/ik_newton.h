/* Newton's method on joints 1-6 for a link-6 pose (J7 position and the
 * link-6 rotation), with the library FK and the 6x6 J7 Jacobian: used by the
 * path IK (ik_track.c) and to polish analytic solutions next to a wrist or
 * shoulder singularity (ik_geometric.c), where computing the joints from the
 * elbow angle loses digits (Ha & Byl sec. I.B: the IK must be exact). */
#ifndef RSP_IK_NEWTON_H
#define RSP_IK_NEWTON_H

#include "rsp/rsp_kinematics.h"

#define IK_NEWTON_TOL 1e-10 /* m and rad, below the 1e-9 exactness of rsp_ik.h */

/* q (limb joints, q7 untouched) refined in place until every pose error
 * component is below IK_NEWTON_TOL. Returns 0, or -1 (no convergence in
 * max_it steps, a singular system or a step over 1 rad; q then holds the
 * last iterate). */
int ik_newton_pose(const rsp_model_t *m, rsp_limb_t limb, const rsp_foot_pose_t *pose, double q[7], int max_it);

#endif
