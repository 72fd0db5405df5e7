/* IK trajectory smoothness check (Ha & Byl sec. I.B): a smooth path passes;
 * a joint jump, a q7 wrap, a singular (stretched) limb and a family change are
 * flagged at the right sample; bad input is rejected. */
#include <string.h>

#include "rsp/rsp_joint_speed.h"
#include "rsp/rsp_smoothness.h"
#include "rsp_test.h"
#include "support/default_model.h"

#define N 101

static const double QA[7] = {0.0569, 1.8833, 0.0060, -1.9106, 0.2068, 0.0279, 0}; /* N1 */
static const double QB[7] = {0.3, 1.5, 0.2, -1.6, 0.5, 0.3, 0.4};

static void interpolate(const double a[7], const double b[7], int n, double (*q)[7])
{
    for (int i = 0; i < n; i++)
        for (int j = 0; j < 7; j++)
            q[i][j] = a[j] + (b[j] - a[j]) * (double)i / (n - 1);
}

/* Family bits of rsp_ik.h, evaluated here from the FR-equivalent joints so
 * the test does not depend on the IK module. */
static int family_of(rsp_limb_t limb, const double q[7])
{
    double f[7];
    rsp_mirror_joints(limb, q, f);
    return 1 + 4 * (sin(f[1]) < 0) + 2 * (sin(f[3]) < 0) + (sin(f[4]) < 0);
}

int main(void)
{
    rsp_model_t *m = test_default_model();
    CHECK(m != NULL);
    if (!m)
        return rsp_test_finish("test_smoothness");

    rsp_smoothness_params_t sp;
    rsp_smoothness_params_default(&sp);
    CHECK_NEAR(sp.max_joint_step_ratio, 20.0, 0.0);
    CHECK_NEAR(sp.min_sigma, 1e-3, 0.0);
    CHECK_NEAR(sp.max_abs_joint_step, 0.05, 0.0);
    CHECK_NEAR(sp.min_step_for_ratio, 0.0025, 1e-15);
    CHECK_NEAR(sp.max_joint_step, 0.2, 0.0);

    static double q[N][7];
    int fam[N];
    rsp_smoothness_report_t r;

    /* 1. Smooth path between two regular configurations, on every limb. */
    for (int limb = 0; limb < 4; limb++) {
        double a[7], b[7];
        rsp_mirror_joints((rsp_limb_t)limb, QA, a);
        rsp_mirror_joints((rsp_limb_t)limb, QB, b);
        interpolate(a, b, N, q);
        for (int i = 0; i < N; i++)
            fam[i] = family_of((rsp_limb_t)limb, q[i]);
        CHECK_EQ_INT(rsp_check_joint_path(m, (rsp_limb_t)limb, (const double (*)[7])q, N, fam,
                                          &sp, &r), 0);
        CHECK_MSG(r.ok, "limb %d: %s (worst ratio %g, worst sigma %g)", limb, r.reason,
                  r.worst_ratio, r.worst_sigma);
        CHECK_EQ_INT(r.first_bad_index, -1);
        CHECK_EQ_INT(r.family_changed, 0);
        CHECK(r.reason[0] == '\0');
        CHECK(r.worst_ratio > 0.0 && r.worst_ratio < sp.max_joint_step_ratio);
        CHECK(r.worst_sigma >= 0.05);
        /* sigma_min certified between computations: worst_sigma is the
         * least of computing it at every sample */
        double least = INFINITY;
        for (int i = 0; i < N; i++)
            least = fmin(least, rsp_limb_sigma_min(m, (rsp_limb_t)limb, q[i]));
        CHECK_MSG(r.worst_sigma == least, "limb %d: %.17g against %.17g", limb, r.worst_sigma, least);
    }
    /* NULL params = defaults, NULL family = not checked. */
    interpolate(QA, QB, N, q);
    CHECK_EQ_INT(rsp_check_joint_path(m, RSP_LIMB_FR, (const double (*)[7])q, N, NULL, NULL, &r), 0);
    CHECK(r.ok);
    const double ratio_smooth = r.worst_ratio;
    /* A pause (repeated samples, zero EE step) is fine. */
    memcpy(q[51], q[50], sizeof q[50]);
    memcpy(q[52], q[50], sizeof q[50]);
    CHECK_EQ_INT(rsp_check_joint_path(m, RSP_LIMB_FR, (const double (*)[7])q, N, NULL, NULL, &r), 0);
    CHECK_MSG(r.ok, "%s", r.reason);

    /* 2. A 0.5 rad jump in one joint at one sample. */
    for (int j = 0; j < 7; j++) {
        const int k = 37;
        interpolate(QA, QB, N, q);
        q[k][j] += 0.5;
        CHECK_EQ_INT(rsp_check_joint_path(m, RSP_LIMB_FR, (const double (*)[7])q, N, NULL, &sp,
                                          &r), 0);
        CHECK_MSG(!r.ok, "joint %d", j + 1);
        CHECK_EQ_INT(r.first_bad_index, k);
        CHECK_MSG(strstr(r.reason, "joint") != NULL, "%s", r.reason);
    }
    /* A step change (the path continues from the jumped value) too. */
    interpolate(QA, QB, N, q);
    for (int i = 60; i < N; i++)
        q[i][2] += 0.5;
    CHECK_EQ_INT(rsp_check_joint_path(m, RSP_LIMB_FR, (const double (*)[7])q, N, NULL, &sp, &r), 0);
    CHECK(!r.ok);
    CHECK_EQ_INT(r.first_bad_index, 60);
    /* A 2 pi wrap of q7 leaves every pose unchanged but is a motor jump. */
    interpolate(QA, QB, N, q);
    for (int i = 80; i < N; i++)
        q[i][6] -= 2.0 * M_PI;
    CHECK_EQ_INT(rsp_check_joint_path(m, RSP_LIMB_FR, (const double (*)[7])q, N, NULL, &sp, &r), 0);
    CHECK(!r.ok);
    CHECK_EQ_INT(r.first_bad_index, 80);
    CHECK(strstr(r.reason, "joint 7") != NULL);
    /* The ratio bound: the same smooth path fails a bound below its own
     * worst ratio, at the step that has it. */
    interpolate(QA, QB, N, q);
    rsp_smoothness_params_t tight = sp;
    tight.max_joint_step_ratio = 0.9 * ratio_smooth;
    tight.min_step_for_ratio = 0.0;
    CHECK_EQ_INT(rsp_check_joint_path(m, RSP_LIMB_FR, (const double (*)[7])q, N, NULL, &tight,
                                      &r), 0);
    CHECK(!r.ok);
    CHECK(strstr(r.reason, "for an EE step") != NULL);
    CHECK_NEAR(r.worst_ratio, ratio_smooth, 1e-12);
    /* Below min_step_for_ratio the joint step is judged absolutely (here
     * every step, with a 1 m threshold). */
    rsp_smoothness_params_t abs_p = sp;
    abs_p.min_step_for_ratio = 1.0;
    interpolate(QA, QB, N, q);
    q[20][1] += 0.04; /* within 0.05 rad per step: accepted */
    CHECK_EQ_INT(rsp_check_joint_path(m, RSP_LIMB_FR, (const double (*)[7])q, N, NULL, &abs_p,
                                      &r), 0);
    CHECK_MSG(r.ok, "%s", r.reason);
    q[40][1] += 0.06; /* beyond: a jump */
    CHECK_EQ_INT(rsp_check_joint_path(m, RSP_LIMB_FR, (const double (*)[7])q, N, NULL, &abs_p,
                                      &r), 0);
    CHECK(!r.ok);
    CHECK_EQ_INT(r.first_bad_index, 40);

    /* 3. Stretched limb (docs/model.md sec. 2): sweeping q2 keeps the limb
     * straight, singular at every sample, while the motion itself is smooth. */
    for (int i = 0; i < N; i++) {
        memset(q[i], 0, sizeof q[i]);
        q[i][1] = -0.3 + 0.6 * i / (N - 1);
    }
    CHECK_EQ_INT(rsp_check_joint_path(m, RSP_LIMB_FR, (const double (*)[7])q, N, NULL, &sp, &r), 0);
    CHECK(!r.ok);
    CHECK_EQ_INT(r.first_bad_index, 0);
    CHECK(strstr(r.reason, "singular") != NULL);
    CHECK(r.worst_sigma < 1e-9);
    CHECK(r.worst_ratio < sp.max_joint_step_ratio);
    /* Bending through q = 0 (pitch joints 2, 4, 6 from + to -): the middle
     * sample is the stretched singular limb. */
    const double bend[7] = {0, 0.6, 0, -1.2, 0, 0.6, 0};
    const double nbend[7] = {0, -0.6, 0, 1.2, 0, -0.6, 0};
    interpolate(bend, nbend, N, q);
    CHECK_EQ_INT(rsp_check_joint_path(m, RSP_LIMB_FR, (const double (*)[7])q, N, NULL, &sp, &r), 0);
    CHECK(!r.ok);
    CHECK(r.first_bad_index > 0 && r.first_bad_index <= N / 2);
    CHECK(r.worst_sigma < 1e-9);
    CHECK_NEAR(rsp_limb_sigma_min(m, RSP_LIMB_FR, q[N / 2]), 0.0, 1e-12);

    /* 4. Family change. Given family numbers: flagged where they change. */
    interpolate(QA, QB, N, q);
    for (int i = 0; i < N; i++)
        fam[i] = i < 70 ? 3 : 8;
    CHECK_EQ_INT(rsp_check_joint_path(m, RSP_LIMB_FR, (const double (*)[7])q, N, fam, &sp, &r), 0);
    CHECK(!r.ok);
    CHECK_EQ_INT(r.family_changed, 1);
    CHECK_EQ_INT(r.first_bad_index, 70);
    CHECK(strstr(r.reason, "family") != NULL);
    /* A real one: q5 through 0 flips the wrist bit (family 1 + 4s + 2e + w). */
    double wa[7], wb[7];
    memcpy(wa, QA, sizeof wa);
    memcpy(wb, QA, sizeof wb);
    wa[4] = 0.3;
    wb[4] = -0.3;
    interpolate(wa, wb, N, q);
    int change_at = -1;
    for (int i = 0; i < N; i++) {
        fam[i] = family_of(RSP_LIMB_FR, q[i]);
        if (i > 0 && change_at < 0 && fam[i] != fam[i - 1])
            change_at = i;
    }
    CHECK(change_at > 0);
    CHECK_EQ_INT(rsp_check_joint_path(m, RSP_LIMB_FR, (const double (*)[7])q, N, fam, &sp, &r), 0);
    CHECK(!r.ok);
    CHECK_EQ_INT(r.family_changed, 1);
    CHECK(r.first_bad_index > 0 && r.first_bad_index <= change_at);

    /* 5. Bad input. */
    interpolate(QA, QB, N, q);
    CHECK_EQ_INT(rsp_check_joint_path(m, RSP_LIMB_FR, (const double (*)[7])q, 1, NULL, &sp, &r),
                 RSP_EINVAL);
    CHECK_EQ_INT(rsp_check_joint_path(NULL, RSP_LIMB_FR, (const double (*)[7])q, N, NULL, &sp, &r),
                 RSP_EINVAL);
    CHECK_EQ_INT(rsp_check_joint_path(m, RSP_LIMB_FR, NULL, N, NULL, &sp, &r), RSP_EINVAL);
    CHECK_EQ_INT(rsp_check_joint_path(m, RSP_LIMB_FR, (const double (*)[7])q, N, NULL, &sp, NULL),
                 RSP_EINVAL);
    CHECK_EQ_INT(rsp_check_joint_path(m, (rsp_limb_t)4, (const double (*)[7])q, N, NULL, &sp, &r),
                 RSP_EINVAL);
    q[10][3] = NAN;
    CHECK_EQ_INT(rsp_check_joint_path(m, RSP_LIMB_FR, (const double (*)[7])q, N, NULL, &sp, &r),
                 RSP_EINVAL);
    q[10][3] = INFINITY;
    CHECK_EQ_INT(rsp_check_joint_path(m, RSP_LIMB_FR, (const double (*)[7])q, N, NULL, &sp, &r),
                 RSP_EINVAL);
    interpolate(QA, QB, N, q);
    rsp_smoothness_params_t bad;
    double *fields[5] = {&bad.max_joint_step_ratio, &bad.min_sigma, &bad.min_step_for_ratio,
                         &bad.max_abs_joint_step, &bad.max_joint_step};
    const double bad_values[3] = {-1.0, NAN, INFINITY};
    for (int f = 0; f < 5; f++)
        for (int v = 0; v < (f == 4 ? 2 : 3); v++) {
            bad = sp;
            *fields[f] = bad_values[v];
            CHECK_EQ_INT(rsp_check_joint_path(m, RSP_LIMB_FR, (const double (*)[7])q, N, NULL,
                                              &bad, &r), RSP_EINVAL);
        }
    bad = sp;
    bad.max_joint_step_ratio = 0.0;
    CHECK_EQ_INT(rsp_check_joint_path(m, RSP_LIMB_FR, (const double (*)[7])q, N, NULL, &bad, &r),
                 RSP_EINVAL);
    bad = sp;
    bad.min_sigma = 0.0; /* allowed: singularity check off */
    bad.min_step_for_ratio = 0.0;
    bad.max_joint_step = INFINITY; /* allowed: no per-sample bound */
    CHECK_EQ_INT(rsp_check_joint_path(m, RSP_LIMB_FR, (const double (*)[7])q, N, NULL, &bad, &r), 0);
    CHECK(r.ok);

    rsp_model_destroy(m);
    return rsp_test_finish("test_smoothness");
}
