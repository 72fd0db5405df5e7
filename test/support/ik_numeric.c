/* Multi-start Levenberg-Marquardt reference IK (tests only), see ik_numeric.h. */
#include "ik_numeric.h"

#include <math.h>
#include <string.h>

static double urand(unsigned long long *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) / 9007199254740992.0;
}

double ikn_joint_distance(const double a[7], const double b[7])
{
    double d = 0.0;
    for (int j = 0; j < 6; j++)
        d = fmax(d, fabs(remainder(a[j] - b[j], 2.0 * M_PI)));
    return d;
}

/* 6-vector error: J7 position error and the rotation vector of R^T R_target
 * expressed in B (small-angle accurate, exact direction). */
static void pose_error(const rsp_model_t *m, rsp_limb_t limb, const double q[7],
                       const double p_t[3], const double R_t[9], double err[6])
{
    rsp_limb_frames_t f;
    rsp_limb_fk(m, limb, q, &f);
    const double *R = f.R[5];
    for (int i = 0; i < 3; i++)
        err[i] = p_t[i] - f.j7[i];
    /* E = R_t R^T; axis-angle from its skew part. */
    double E[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            E[3 * i + j] = R_t[3 * i] * R[3 * j] + R_t[3 * i + 1] * R[3 * j + 1] +
                           R_t[3 * i + 2] * R[3 * j + 2];
    double w[3] = {0.5 * (E[7] - E[5]), 0.5 * (E[2] - E[6]), 0.5 * (E[3] - E[1])};
    const double s = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    const double c = 0.5 * (E[0] + E[4] + E[8] - 1.0);
    const double ang = atan2(s, c);
    const double k = s > 1e-14 ? ang / s : 1.0;
    for (int i = 0; i < 3; i++)
        err[3 + i] = k * w[i];
}

double ikn_pose_residual(const rsp_model_t *m, rsp_limb_t limb, const double q[7],
                         const rsp_foot_pose_t *pose)
{
    double R_t[9], err[6];
    rsp_link6_rotation(pose->yaw, pose->pitch, pose->roll, R_t);
    pose_error(m, limb, q, pose->j7, R_t, err);
    double r = 0.0;
    for (int i = 0; i < 6; i++)
        r = fmax(r, fabs(err[i]));
    return r;
}

/* Solve the 6x6 system A x = b by Gaussian elimination with partial pivoting. */
static int solve6(double A[36], double b[6], double x[6])
{
    for (int c = 0; c < 6; c++) {
        int p = c;
        for (int r = c + 1; r < 6; r++)
            if (fabs(A[6 * r + c]) > fabs(A[6 * p + c]))
                p = r;
        if (fabs(A[6 * p + c]) < 1e-300)
            return -1;
        if (p != c) {
            for (int k = 0; k < 6; k++) {
                double t = A[6 * c + k];
                A[6 * c + k] = A[6 * p + k];
                A[6 * p + k] = t;
            }
            double t = b[c];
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
    for (int r = 5; r >= 0; r--) {
        double s = b[r];
        for (int k = r + 1; k < 6; k++)
            s -= A[6 * r + k] * x[k];
        x[r] = s / A[6 * r + r];
    }
    return 0;
}

void ikn_solve(const rsp_model_t *m, rsp_limb_t limb, const rsp_foot_pose_t *pose, int starts,
               unsigned long long seed, ikn_result_t *out)
{
    double R_t[9];
    rsp_link6_rotation(pose->yaw, pose->pitch, pose->roll, R_t);
    out->count = 0;
    for (int st = 0; st < starts; st++) {
        double q[7] = {0};
        for (int j = 0; j < 6; j++)
            q[j] = (2.0 * urand(&seed) - 1.0) * M_PI;
        double lambda = 1e-2, err[6];
        pose_error(m, limb, q, pose->j7, R_t, err);
        double cost = 0.0;
        for (int i = 0; i < 6; i++)
            cost += err[i] * err[i];
        for (int it = 0; it < 200 && cost > 1e-26; it++) {
            double J[42], JtJ[36] = {0}, Jte[6] = {0}, dq[6];
            rsp_limb_jacobian(m, limb, q, RSP_POINT_J7, J);
            for (int a = 0; a < 6; a++) {
                for (int b = 0; b < 6; b++)
                    for (int i = 0; i < 6; i++)
                        JtJ[6 * a + b] += J[7 * i + a] * J[7 * i + b];
                for (int i = 0; i < 6; i++)
                    Jte[a] += J[7 * i + a] * err[i];
            }
            for (int a = 0; a < 6; a++)
                JtJ[7 * a] *= 1.0 + lambda;
            for (int a = 0; a < 6; a++)
                JtJ[7 * a] += 1e-12;
            if (solve6(JtJ, Jte, dq))
                break;
            double qn[7];
            memcpy(qn, q, sizeof qn);
            for (int j = 0; j < 6; j++)
                qn[j] += dq[j];
            double en[6], cn = 0.0;
            pose_error(m, limb, qn, pose->j7, R_t, en);
            for (int i = 0; i < 6; i++)
                cn += en[i] * en[i];
            if (cn < cost) {
                memcpy(q, qn, sizeof q);
                memcpy(err, en, sizeof err);
                cost = cn;
                lambda = fmax(lambda * 0.2, 1e-12);
            } else {
                lambda *= 10.0;
                if (lambda > 1e8)
                    break;
            }
        }
        if (!(ikn_pose_residual(m, limb, q, pose) < 1e-10))
            continue;
        for (int j = 0; j < 6; j++)
            q[j] = remainder(q[j], 2.0 * M_PI);
        int dup = 0;
        for (int i = 0; i < out->count && !dup; i++)
            dup = ikn_joint_distance(out->q[i], q) < 1e-6;
        if (!dup && out->count < IKN_MAX)
            memcpy(out->q[out->count++], q, sizeof q);
    }
}
