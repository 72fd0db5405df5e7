/* Limb kinematics: forward kinematics of every link frame, J7 and the sole
 * centre F, the geometric Jacobian, the foot-pose angle convention and the
 * mirror rule between limbs. Model doc sec. 1-2; Ha & Byl sec. I.B, Fig. 5.
 *
 * Foot pose convention (yaw zero documented here, the paper's is unknown):
 * the foot frame G of link 6 has x = -y6 (the heading of the green L's arm,
 * docs/model.md sec. 4), z = -x6 (up along the foot axis, away from the sole) and
 * y = z cross x. (yaw, pitch, roll) are the Z-Y-X Euler angles of G in B:
 * G = Rz(yaw) Ry(pitch) Rx(roll). So yaw = 0 points the L's arm along +x_B;
 * at the nominal FR stance yaw = -pi/2 (arm pointing outward, -y_B); pitch
 * tilts the foot axis within the L's plane, roll across it; with pitch = roll
 * = 0 the foot axis x7 = -z_B (vertical foot). */
#ifndef RSP_KINEMATICS_H
#define RSP_KINEMATICS_H

#include "rsp/rsp_model.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct rsp_limb_frames {
    double R[RSP_LIMB_JOINTS][9]; /* link k+1 frame rotation in B (row-major) */
    double p[RSP_LIMB_JOINTS][3]; /* link k+1 frame origin in B */
    double shoulder[3];           /* S (= p[0]) */
    double elbow[3];              /* E (= p[2]) */
    double wrist[3];              /* W (= p[4]) */
    double j7[3];                 /* joint-7 centre (= p[6]) */
    double sole[3];               /* F = J7 + d_f x7 */
} rsp_limb_frames_t;

/* Pose of link 6 as the planners see it: J7 in B plus foot angles. */
typedef struct rsp_foot_pose {
    double j7[3];
    double yaw, pitch, roll;
} rsp_foot_pose_t;

enum { RSP_POINT_J7 = 0, RSP_POINT_SOLE = 1 };

void rsp_limb_fk(const rsp_model_t *model, rsp_limb_t limb, const double q[RSP_LIMB_JOINTS],
                 rsp_limb_frames_t *out);

/* Geometric Jacobian (row-major 6x7): rows 0-2 the linear velocity of the
 * point (J7 or sole) in B, rows 3-5 the angular velocity of link 7 in B. */
void rsp_limb_jacobian(const rsp_model_t *model, rsp_limb_t limb, const double q[RSP_LIMB_JOINTS],
                       int point, double J[6 * RSP_LIMB_JOINTS]);
/* The same from the limb's FK frames. */
void rsp_limb_jacobian_frames(const rsp_limb_frames_t *frames, int point, double J[6 * RSP_LIMB_JOINTS]);

/* Link-6 rotation from foot angles and back (convention above). */
void rsp_link6_rotation(double yaw, double pitch, double roll, double R6[9]);
void rsp_link6_angles(const double R6[9], double *yaw, double *pitch, double *roll);

/* FK as a foot pose, plus the foot's own heading foot_yaw = yaw - q7 (the
 * heading the round sole keeps on the ground; exact for a vertical foot). */
void rsp_limb_fk_pose(const rsp_model_t *model, rsp_limb_t limb, const double q[RSP_LIMB_JOINTS],
                      rsp_foot_pose_t *pose, double *foot_yaw);

/* Mirror rule (docs/model.md sec. 1): FL mirrors FR across the x-z plane with
 * q -> -q; RR mirrors across the y-z plane with q -> -q; RL is FR turned by pi
 * about z with q unchanged. Maps FR joints to `limb`'s (an involution). */
void rsp_mirror_joints(rsp_limb_t limb, const double q_in[RSP_LIMB_JOINTS],
                       double q_out[RSP_LIMB_JOINTS]);
/* Maps an FR foot pose to the corresponding pose of `limb` (an involution). */
void rsp_mirror_pose(rsp_limb_t limb, const rsp_foot_pose_t *in, rsp_foot_pose_t *out);
/* Mirror a foot heading the same way (for foot_yaw). */
double rsp_mirror_yaw(rsp_limb_t limb, double yaw);

#ifdef __cplusplus
}
#endif
#endif
