/* FK against docs/model.md's test vectors, Jacobian against finite
 * differences, foot-angle round trip and the mirror rule. */
#include "rsp/rsp_kinematics.h"
#include "rsp_test.h"
#include "support/default_model.h"

static double wrap_angle_diff(double a, double b) { return remainder(a - b, 2.0 * M_PI); }

#include <string.h>

static double urand(unsigned *s)
{
    *s = *s * 1664525u + 1013904223u;
    return (double)(*s >> 8) / 16777216.0;
}

static void random_q(unsigned *s, double q[7])
{
    for (int j = 0; j < 7; j++)
        q[j] = (2.0 * urand(s) - 1.0) * 3.0;
}

int main(void)
{
    rsp_model_t *m = test_default_model();
    CHECK(m != NULL);
    if (!m)
        return rsp_test_finish("test_kinematics");

    /* Model doc sec. 2 test vectors (FR). */
    rsp_limb_frames_t f;
    double q0[7] = {0};
    rsp_limb_fk(m, RSP_LIMB_FR, q0, &f);
    CHECK_NEAR(f.j7[0], 0.38410, 1e-5);
    CHECK_NEAR(f.j7[1], -0.54844, 1e-5);
    CHECK_NEAR(f.j7[2], -0.97403, 1e-5);
    const double d = M_PI / 180.0;
    double qc[7] = {15 * d, 90 * d, -30 * d, -90 * d, 90 * d, -30 * d, 90 * d};
    rsp_limb_fk(m, RSP_LIMB_FR, qc, &f);
    CHECK_NEAR(f.j7[0], 0.46276, 1e-5);
    CHECK_NEAR(f.j7[1], -0.57098, 1e-5);
    CHECK_NEAR(f.j7[2], -0.59065, 1e-5);
    CHECK_NEAR(f.R[6][0], 0.0, 1e-12);
    CHECK_NEAR(f.R[6][3], 0.0, 1e-12);
    CHECK_NEAR(f.R[6][6], -1.0, 1e-12);
    double qs[7] = {0.2025, 0.1225, -0.4444, 2.1405, 0.0676, -2.2501, 0.5533};
    rsp_limb_fk(m, RSP_LIMB_FR, qs, &f);
    CHECK_NEAR(f.j7[0], 0.6425, 2e-4);
    CHECK_NEAR(f.j7[1], -0.4115, 2e-4);
    CHECK_NEAR(f.j7[2], -0.4993, 2e-4);
    double qn1[7] = {0.0569, 1.8833, 0.0060, -1.9106, 0.2068, 0.0279, 0};
    rsp_foot_pose_t pose;
    rsp_limb_fk_pose(m, RSP_LIMB_FR, qn1, &pose, NULL);
    CHECK_NEAR(pose.j7[0], 0.60, 3e-4);
    CHECK_NEAR(pose.j7[1], -0.50, 3e-4);
    CHECK_NEAR(pose.j7[2], -0.60, 3e-4);
    CHECK_NEAR(pose.yaw, -M_PI / 2, 1e-3);
    CHECK_NEAR(pose.pitch, 0.0, 1e-3);
    CHECK_NEAR(pose.roll, 0.0, 1e-3);
    rsp_limb_fk(m, RSP_LIMB_FR, qn1, &f);
    CHECK_NEAR(f.elbow[0], 0.584, 1e-3);
    CHECK_NEAR(f.elbow[1], -0.2685, 1e-3);
    CHECK_NEAR(f.elbow[2], -0.120, 1e-3);
    CHECK_NEAR(f.wrist[0], 0.600, 1e-3);
    CHECK_NEAR(f.wrist[1], -0.383, 1e-3);
    CHECK_NEAR(f.wrist[2], -0.408, 1e-3);
    CHECK_NEAR(f.sole[2], -0.75, 3e-4);

    unsigned seed = 12345u;
    for (int trial = 0; trial < 200; trial++) {
        double q[7];
        random_q(&seed, q);
        for (int limb = 0; limb < 4; limb++) {
            for (int point = 0; point < 2; point++) {
                /* Jacobian vs central differences (position and rotation). */
                double J[42];
                rsp_limb_jacobian(m, (rsp_limb_t)limb, q, point, J);
                rsp_limb_frames_t fp, fm;
                const double h = 1e-6;
                for (int k = 0; k < 7; k++) {
                    double qp[7], qm[7];
                    memcpy(qp, q, sizeof qp);
                    memcpy(qm, q, sizeof qm);
                    qp[k] += h;
                    qm[k] -= h;
                    rsp_limb_fk(m, (rsp_limb_t)limb, qp, &fp);
                    rsp_limb_fk(m, (rsp_limb_t)limb, qm, &fm);
                    const double *a = point ? fp.sole : fp.j7, *b = point ? fm.sole : fm.j7;
                    for (int i = 0; i < 3; i++)
                        CHECK_NEAR(J[i * 7 + k], (a[i] - b[i]) / (2 * h), 1e-7);
                    /* angular: (R+ - R-)/2h R^T is skew(omega) */
                    rsp_limb_frames_t f0;
                    rsp_limb_fk(m, (rsp_limb_t)limb, q, &f0);
                    double W[9];
                    for (int r = 0; r < 3; r++)
                        for (int c = 0; c < 3; c++) {
                            double s = 0;
                            for (int t = 0; t < 3; t++)
                                s += (fp.R[6][3 * r + t] - fm.R[6][3 * r + t]) / (2 * h) *
                                     f0.R[6][3 * c + t];
                            W[3 * r + c] = s;
                        }
                    CHECK_NEAR(J[3 * 7 + k], W[7], 1e-7);
                    CHECK_NEAR(J[4 * 7 + k], W[2], 1e-7);
                    CHECK_NEAR(J[5 * 7 + k], W[3], 1e-7);
                }
            }
        }
        /* Foot angles round trip. */
        rsp_limb_fk(m, RSP_LIMB_FR, q, &f);
        double y, pt, r, R6[9];
        rsp_link6_angles(f.R[5], &y, &pt, &r);
        rsp_link6_rotation(y, pt, r, R6);
        for (int i = 0; i < 9; i++)
            CHECK_NEAR(R6[i], f.R[5][i], 1e-12);
        /* Mirror rule: FK of the mirrored joints is the mirrored pose. */
        rsp_foot_pose_t pf, pl, pm;
        double fy, fyl;
        rsp_limb_fk_pose(m, RSP_LIMB_FR, q, &pf, &fy);
        for (int limb = 1; limb < 4; limb++) {
            double ql[7];
            rsp_mirror_joints((rsp_limb_t)limb, q, ql);
            rsp_limb_fk_pose(m, (rsp_limb_t)limb, ql, &pl, &fyl);
            rsp_mirror_pose((rsp_limb_t)limb, &pf, &pm);
            for (int i = 0; i < 3; i++)
                CHECK_NEAR(pl.j7[i], pm.j7[i], 1e-12);
            CHECK_NEAR(wrap_angle_diff(pl.yaw, pm.yaw), 0.0, 1e-9);
            CHECK_NEAR(pl.pitch, pm.pitch, 1e-9);
            CHECK_NEAR(wrap_angle_diff(pl.roll, pm.roll), 0.0, 1e-9);
            CHECK_NEAR(wrap_angle_diff(fyl, rsp_mirror_yaw((rsp_limb_t)limb, fy)), 0.0, 1e-9);
        }
    }
    rsp_model_destroy(m);
    return rsp_test_finish("test_kinematics");
}
