/* What the URDF and MJCF writers share: the joint frames of the chain
 * (docs/model.md sec. 2) and each link's shape in its own frame (the capsules
 * of rsp_collision.h), so the two descriptions cannot drift apart. */
#ifndef RSP_ROBOT_DESCRIPTION_H
#define RSP_ROBOT_DESCRIPTION_H

#include "model_internal.h"

/* Origin and rotation of joint k (0..6) of a limb in its parent's frame
 * (the chassis for k = 0, link k otherwise). */
void rd_joint_origin(const rsp_model_t *m, int limb, int k, double xyz[3], double R[9]);
/* 1 for the pitch joints 2, 4, 6 (k odd): about -y; roll joints about +x. */
int rd_joint_is_pitch(int k);
/* Capsule centre lines of link k (0..6 = links 1..7) in its frame: the
 * L-shaped roll links 2, 4, 6 have two legs, the pitch links 1, 3, 5 none and
 * link 7 the foot (J7 to the sole centre F). Returns the count (0..2) and the
 * radius. */
int rd_link_segments(const rsp_model_t *m, int k, double a[2][3], double b[2][3], double *radius);
/* Snapshot colours (rsp_render) of link k, RGB in [0, 1]. */
void rd_link_rgb(int k, double rgb[3]);

#endif
