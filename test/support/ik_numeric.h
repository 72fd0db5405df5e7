/* Independent reference IK for the tests only: multi-start damped
 * least-squares (Levenberg-Marquardt) on joints 1-6 against the link-6 pose.
 * Slow and simple on purpose; it shares nothing with the geometric solver
 * except forward kinematics. */
#ifndef RSP_TEST_IK_NUMERIC_H
#define RSP_TEST_IK_NUMERIC_H

#include "rsp/rsp_kinematics.h"

#define IKN_MAX 64

typedef struct ikn_result {
    int count;
    double q[IKN_MAX][7];
} ikn_result_t;

/* Solve from `starts` pseudo-random starting points (seeded); keeps the
 * distinct solutions whose pose residual is below 1e-10. */
void ikn_solve(const rsp_model_t *m, rsp_limb_t limb, const rsp_foot_pose_t *pose, int starts,
               unsigned long long seed, ikn_result_t *out);

/* Max |q_a - q_b| over joints 1-6, angles compared modulo 2 pi. */
double ikn_joint_distance(const double a[7], const double b[7]);

/* Pose residual of q: max of J7 position error (m) and link-6 rotation error (rad). */
double ikn_pose_residual(const rsp_model_t *m, rsp_limb_t limb, const double q[7],
                         const rsp_foot_pose_t *pose);

#endif
