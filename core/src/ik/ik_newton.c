/* Newton on the link-6 pose in joint space (ik_newton.h). */
#include "ik_newton.h"

#include "rsp/rsp_ik.h"
#include "rsp_math.h"

/* Solve the 6x6 system A x = b in place (Gaussian elimination with partial
 * pivoting). Returns 0, or -1 when a pivot is below tiny (singular). */
static int solve6(double A[36], double b[6])
{
    for (int c = 0; c < 6; c++) {
        int p = c;
        for (int r = c + 1; r < 6; r++)
            if (fabs(A[6 * r + c]) > fabs(A[6 * p + c]))
                p = r;
        if (!(fabs(A[6 * p + c]) > 1e-12))
            return -1;
        if (p != c) {
            for (int k = 0; k < 6; k++) {
                const double t = A[6 * c + k];
                A[6 * c + k] = A[6 * p + k];
                A[6 * p + k] = t;
            }
            const double t = b[c];
            b[c] = b[p];
            b[p] = t;
        }
        for (int r = c + 1; r < 6; r++) {
            const double f = A[6 * r + c] / A[6 * c + c];
            for (int k = c; k < 6; k++)
                A[6 * r + k] -= f * A[6 * c + k];
            b[r] -= f * b[c];
        }
    }
    for (int c = 5; c >= 0; c--) {
        double s = b[c];
        for (int k = c + 1; k < 6; k++)
            s -= A[6 * c + k] * b[k];
        b[c] = s / A[6 * c + c];
    }
    return 0;
}

/* Pose error (dJ7, rotation vector of R* R^T to first order) at q. */
static void pose_error(const rsp_model_t *m, rsp_limb_t limb, const double q[7], const double pt[3],
                       const double Rt[9], double e[6])
{
    rsp_limb_frames_t f;
    rsp_limb_fk(m, limb, q, &f);
    double RT[9], M[9];
    m3_transpose(RT, f.R[5]);
    m3_mul(M, Rt, RT); /* R* R^T = exp([w]x) for the rotation w still to go, in B */
    v3_sub(e, pt, f.j7);
    e[3] = 0.5 * (M[7] - M[5]);
    e[4] = 0.5 * (M[2] - M[6]);
    e[5] = 0.5 * (M[3] - M[1]);
}

int ik_newton_pose(const rsp_model_t *m, rsp_limb_t limb, const rsp_foot_pose_t *pose, double q[7], int max_it)
{
    double Rt[9];
    rsp_link6_rotation(pose->yaw, pose->pitch, pose->roll, Rt);
    for (int it = 0; it <= max_it; it++) {
        double e[6];
        pose_error(m, limb, q, pose->j7, Rt, e);
        if (fabs(e[0]) < IK_NEWTON_TOL && fabs(e[1]) < IK_NEWTON_TOL && fabs(e[2]) < IK_NEWTON_TOL &&
            fabs(e[3]) < IK_NEWTON_TOL && fabs(e[4]) < IK_NEWTON_TOL && fabs(e[5]) < IK_NEWTON_TOL)
            return 0;
        if (it == max_it)
            break;
        double J[6 * 7], A[36];
        rsp_limb_jacobian(m, limb, q, RSP_POINT_J7, J);
        for (int r = 0; r < 6; r++)
            for (int c = 0; c < 6; c++)
                A[6 * r + c] = J[7 * r + c];
        if (solve6(A, e) != 0)
            return -1;
        for (int k = 0; k < 6; k++) {
            if (!(fabs(e[k]) < 1.0))
                return -1; /* a wild step: far from the seed's basin */
            q[k] += e[k];
        }
    }
    return -1;
}

