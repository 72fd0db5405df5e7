/* Joint-speed analysis (Ha & Byl sec. II.C): joint rates reproduce the twist
 * through the Jacobian, the speed limit is linear in v_max and agrees with
 * finite differences of FK, and the stretched limb is singular. */
#include <string.h>

#include "rsp/rsp_joint_speed.h"
#include "rsp_test.h"

static double urand(unsigned *s)
{
    *s = *s * 1664525u + 1013904223u;
    return (double)(*s >> 8) / 16777216.0;
}

/* A random configuration away from singularities (sigma_min >= 0.05). */
static void random_regular_q(const rsp_model_t *m, rsp_limb_t limb, unsigned *s, double q[7])
{
    do {
        for (int j = 0; j < 7; j++)
            q[j] = (2.0 * urand(s) - 1.0) * 3.0;
    } while (!(rsp_limb_sigma_min(m, limb, q) >= 0.05));
}

/* Rotation vector of R1 R0^T (small angles): the angular displacement in B. */
static void rot_delta(const double R0[9], const double R1[9], double w[3])
{
    double D[9];
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) {
            double s = 0;
            for (int k = 0; k < 3; k++)
                s += R1[3 * r + k] * R0[3 * c + k];
            D[3 * r + c] = s;
        }
    w[0] = 0.5 * (D[7] - D[5]);
    w[1] = 0.5 * (D[2] - D[6]);
    w[2] = 0.5 * (D[3] - D[1]);
}

int main(void)
{
    rsp_model_params_t p;
    rsp_model_params_default(&p);
    rsp_model_t *m = NULL, *m2 = NULL;
    rsp_err_t err;
    CHECK_EQ_INT(rsp_model_create(&p, &m, &err), 0);
    p.v_max = 2.0;
    CHECK_EQ_INT(rsp_model_create(&p, &m2, &err), 0);
    if (!m || !m2)
        return rsp_test_finish("test_joint_speed");

    unsigned seed = 4242u;
    for (int trial = 0; trial < 100; trial++) {
        const rsp_limb_t limb = (rsp_limb_t)(trial % 4);
        double q[7];
        random_regular_q(m, limb, &seed, q);

        /* J qdot = twist (full 6x7 J: qdot[6] = 0 by contract). */
        double tw[6], qd[7], J[42];
        for (int i = 0; i < 6; i++)
            tw[i] = 2.0 * urand(&seed) - 1.0;
        CHECK_EQ_INT(rsp_joint_rates(m, limb, q, tw, qd), 0);
        CHECK_NEAR(qd[6], 0.0, 0.0);
        rsp_limb_jacobian(m, limb, q, RSP_POINT_J7, J);
        for (int r = 0; r < 6; r++) {
            double s = 0;
            for (int c = 0; c < 7; c++)
                s += J[r * 7 + c] * qd[c];
            CHECK_NEAR(s, tw[r], 1e-9);
        }

        /* Speed limit: definition, and linear in v_max. */
        double dir[3] = {2.0 * urand(&seed) - 1.0, 2.0 * urand(&seed) - 1.0,
                         2.0 * urand(&seed) - 1.0};
        const double nd = sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
        for (int i = 0; i < 3; i++)
            dir[i] /= nd;
        const double v1 = rsp_ee_speed_limit(m, limb, q, dir);
        const double v2 = rsp_ee_speed_limit(m2, limb, q, dir);
        CHECK(v1 > 0.0);
        CHECK_NEAR(v2, 2.0 * v1, 1e-12 * v1);
        double unit[6] = {dir[0], dir[1], dir[2], 0, 0, 0};
        CHECK_EQ_INT(rsp_joint_rates(m, limb, q, unit, qd), 0);
        double peak = 0;
        for (int j = 0; j < 7; j++)
            peak = fmax(peak, fabs(qd[j]));
        CHECK_NEAR(v1 * peak, 1.0, 1e-12);
        /* dir need not be unit: it is normalised. */
        double dir3[3] = {3 * dir[0], 3 * dir[1], 3 * dir[2]};
        CHECK_NEAR(rsp_ee_speed_limit(m, limb, q, dir3), v1, 1e-12 * v1);

        /* Finite differences: q +- qdot dt moves J7 by dir dt and keeps the
         * orientation (central differences, so the error is O(dt^2)). */
        const double dt = 1e-5;
        double qp[7], qm[7];
        for (int j = 0; j < 7; j++) {
            qp[j] = q[j] + qd[j] * dt;
            qm[j] = q[j] - qd[j] * dt;
        }
        rsp_limb_frames_t fp, fm;
        rsp_limb_fk(m, limb, qp, &fp);
        rsp_limb_fk(m, limb, qm, &fm);
        double w[3];
        rot_delta(fm.R[5], fp.R[5], w);
        for (int i = 0; i < 3; i++) {
            CHECK_NEAR((fp.j7[i] - fm.j7[i]) / (2 * dt), dir[i], 1e-6);
            CHECK_NEAR(w[i] / (2 * dt), 0.0, 1e-6);
        }
        /* Same for an angular twist about a random axis (J7 fixed). */
        double ang[6] = {0, 0, 0, dir[1], dir[2], dir[0]};
        CHECK_EQ_INT(rsp_joint_rates(m, limb, q, ang, qd), 0);
        for (int j = 0; j < 7; j++) {
            qp[j] = q[j] + qd[j] * dt;
            qm[j] = q[j] - qd[j] * dt;
        }
        rsp_limb_fk(m, limb, qp, &fp);
        rsp_limb_fk(m, limb, qm, &fm);
        rot_delta(fm.R[5], fp.R[5], w);
        for (int i = 0; i < 3; i++) {
            CHECK_NEAR((fp.j7[i] - fm.j7[i]) / (2 * dt), 0.0, 1e-6);
            CHECK_NEAR(w[i] / (2 * dt), ang[3 + i], 1e-6);
        }
        /* Mirror rule: the mirrored limb has the same sigma_min. */
        double qfr[7];
        rsp_mirror_joints(limb, q, qfr);
        CHECK_NEAR(rsp_limb_sigma_min(m, RSP_LIMB_FR, qfr), rsp_limb_sigma_min(m, limb, q), 1e-12);
    }

    /* Nominal stance N1: regular, a few tenths of m/s at 1 rad/s. */
    const double qn1[7] = {0.0569, 1.8833, 0.0060, -1.9106, 0.2068, 0.0279, 0};
    const double sn = rsp_limb_sigma_min(m, RSP_LIMB_FR, qn1);
    CHECK_MSG(sn > 0.05, "sigma_min(N1) = %g", sn);
    const double up[3] = {0, 0, 1};
    const double vup = rsp_ee_speed_limit(m, RSP_LIMB_FR, qn1, up);
    CHECK_MSG(vup > 0.1 && vup < 1.0, "speed limit up at N1 = %g m/s", vup);

    /* Stretched limb q = 0 (docs/model.md sec. 2): singular. */
    for (int limb = 0; limb < 4; limb++) {
        const double q0[7] = {0};
        CHECK_NEAR(rsp_limb_sigma_min(m, (rsp_limb_t)limb, q0), 0.0, 1e-12);
        const double dirs[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
        for (int k = 0; k < 3; k++)
            CHECK_NEAR(rsp_ee_speed_limit(m, (rsp_limb_t)limb, q0, dirs[k]), 0.0, 0.0);
        const double tw[6] = {0, 0, 0.1, 0, 0, 0};
        double qd[7] = {1, 1, 1, 1, 1, 1, 1};
        CHECK_EQ_INT(rsp_joint_rates(m, (rsp_limb_t)limb, q0, tw, qd), RSP_EUNREACHABLE);
        for (int j = 0; j < 7; j++)
            CHECK_NEAR(qd[j], 0.0, 0.0);
    }

    /* Bad input. */
    double qd[7];
    const double tw[6] = {0.1, 0, 0, 0, 0, 0};
    double qbad[7] = {0.0569, NAN, 0.0060, -1.9106, 0.2068, 0.0279, 0};
    CHECK_EQ_INT(rsp_joint_rates(m, RSP_LIMB_FR, qbad, tw, qd), RSP_EINVAL);
    CHECK_EQ_INT(rsp_joint_rates(NULL, RSP_LIMB_FR, qn1, tw, qd), RSP_EINVAL);
    CHECK_EQ_INT(rsp_joint_rates(m, RSP_LIMB_FR, qn1, NULL, qd), RSP_EINVAL);
    CHECK_EQ_INT(rsp_joint_rates(m, (rsp_limb_t)7, qn1, tw, qd), RSP_EINVAL);
    const double twbad[6] = {INFINITY, 0, 0, 0, 0, 0};
    CHECK_EQ_INT(rsp_joint_rates(m, RSP_LIMB_FR, qn1, twbad, qd), RSP_EINVAL);
    const double zero[3] = {0, 0, 0};
    CHECK(isnan(rsp_ee_speed_limit(m, RSP_LIMB_FR, qn1, zero)));
    CHECK(isnan(rsp_ee_speed_limit(m, RSP_LIMB_FR, qbad, up)));
    CHECK(isnan(rsp_limb_sigma_min(m, RSP_LIMB_FR, qbad)));
    CHECK(isnan(rsp_limb_sigma_min(NULL, RSP_LIMB_FR, qn1)));

    rsp_model_destroy(m);
    rsp_model_destroy(m2);
    return rsp_test_finish("test_joint_speed");
}
