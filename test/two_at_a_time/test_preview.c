/* ZMP preview control (rsp_preview.h): the Riccati residual, stable
 * closed-loop poles, Gp(1) = -Gi, tracking of a step sequence below 1e-5 m
 * once settled, rest stays rest, the cart-table relation, bad parameters. */
#include "rsp/rsp_preview.h"
#include "rsp_test.h"

#include <string.h>

/* A step sequence with dwells longer than the preview horizon. */
static double step_ref(double t) { return t < 2 ? 0.0 : t < 6 ? 0.1 : t < 10 ? 0.35 : 0.2; }

int main(void)
{
    rsp_err_t err;
    rsp_preview_params_t p;
    rsp_preview_params_default(&p);
    rsp_preview_t *pc = NULL;
    CHECK_EQ_INT(rsp_preview_create(&p, &pc, &err), 0);
    if (!pc)
        return rsp_test_finish("test_preview");
    rsp_preview_info_t I;
    rsp_preview_get_info(pc, &I);
    printf("preview: N %d, %d doubling steps, residual %.2g, max |pole| %.6f, Gi %.4f, Gx %.4f %.4f %.4f\n",
           I.n_preview, I.riccati_iterations, I.riccati_residual, I.max_pole_abs, I.gi, I.gx[0], I.gx[1], I.gx[2]);
    CHECK_EQ_INT(I.n_preview, 320);
    CHECK(I.riccati_residual < 1e-10);
    CHECK(I.max_pole_abs < 1.0 && I.max_pole_abs > 0.5);
    const double *gp = rsp_preview_gains(pc);
    CHECK(gp[0] == -I.gi);
    CHECK(I.gi > 0.0);
    /* The preview gains decay: the far future matters less. */
    CHECK(fabs(gp[I.n_preview - 1]) < 0.01 * fabs(gp[1]));

    /* Step tracking. */
    const int N = I.n_preview, T = (int)(14.0 / p.dt);
    double *ref = malloc(sizeof(double) * (size_t)(T + N + 1));
    for (int k = 0; k < T + N + 1; k++)
        ref[k] = step_ref(k * p.dt);
    double A[9], B[3], C[3];
    rsp_preview_model(pc, A, B, C);
    CHECK_NEAR(C[2], -p.z_c / p.g, 1e-15);
    rsp_preview_state_t s;
    rsp_preview_reset(pc, &s, 0.0, ref);
    double worst = 0.0, worst_com = 0.0, zmp_pred_err = 0.0;
    for (int k = 0; k < T; k++) {
        double z;
        const double x0 = s.x[0], x1 = s.x[1], x2 = s.x[2];
        const double u = rsp_preview_step(pc, &s, &ref[k], &z);
        zmp_pred_err = fmax(zmp_pred_err, fabs(z - (C[0] * x0 + C[1] * x1 + C[2] * x2)));
        /* the state update is the cart-table model */
        CHECK_NEAR(s.x[0], A[0] * x0 + A[1] * x1 + A[2] * x2 + B[0] * u, 1e-12);
        const double t = k * p.dt;
        /* settled: > 2 s after a step and more than the horizon before the next */
        const int settled = (t > 4.0 && t < 6.0 - p.horizon - 0.05) || (t > 8.0 && t < 10.0 - p.horizon - 0.05) ||
                            t > 12.0;
        if (settled) {
            worst = fmax(worst, fabs(z - ref[k]));
            worst_com = fmax(worst_com, fabs(x0 - ref[k]));
        }
    }
    printf("settled tracking error: ZMP %.3g m, COM %.3g m\n", worst, worst_com);
    CHECK(worst < 1e-5);
    /* The COM settles onto the ZMP (eq. (1) at rest) with the slowest pole
     * (|0.979| per 5 ms, 0.24 s), so 2 s after a step it is within 1e-4. */
    CHECK(worst_com < 1e-4);
    CHECK(zmp_pred_err < 1e-15);
    /* The ZMP anticipates a step: it moves before the reference does. */
    {
        rsp_preview_reset(pc, &s, 0.0, ref);
        double z = 0.0, before = 0.0;
        for (int k = 0; k < (int)(2.0 / p.dt); k++) {
            rsp_preview_step(pc, &s, &ref[k], &z);
            if (k * p.dt > 1.5)
                before = fmax(before, fabs(s.x[0]));
        }
        CHECK(before > 1e-3);
    }
    /* Rest stays rest, at any position. */
    {
        for (int k = 0; k < T + N + 1; k++)
            ref[k] = 0.42;
        rsp_preview_reset(pc, &s, 0.42, NULL);
        double drift = 0.0;
        for (int k = 0; k < 2000; k++) {
            const double u = rsp_preview_step(pc, &s, &ref[k], NULL);
            drift = fmax(drift, fmax(fabs(u), fabs(s.x[0] - 0.42)));
        }
        CHECK_MSG(drift < 1e-9, "drift %.3g", drift);
    }
    free(ref);
    rsp_preview_destroy(pc);

    /* Another horizon / weight gives another N and still a stable loop. */
    rsp_preview_params_t q = p;
    q.horizon = 0.8;
    q.dt = 0.01;
    q.r = 1e-5;
    CHECK_EQ_INT(rsp_preview_create(&q, &pc, &err), 0);
    rsp_preview_get_info(pc, &I);
    CHECK_EQ_INT(I.n_preview, 80);
    CHECK(I.max_pole_abs < 1.0 && I.riccati_residual < 1e-10);
    rsp_preview_destroy(pc);
    /* Bad parameters. */
    q = p;
    q.dt = 0;
    CHECK_EQ_INT(rsp_preview_create(&q, &pc, &err), RSP_EINVAL);
    CHECK(strstr(err.message, "dt") != NULL);
    q = p;
    q.z_c = NAN;
    CHECK_EQ_INT(rsp_preview_create(&q, &pc, &err), RSP_EINVAL);
    q = p;
    q.r = -1;
    CHECK_EQ_INT(rsp_preview_create(&q, &pc, &err), RSP_EINVAL);
    q = p;
    q.horizon = 1e9;
    CHECK_EQ_INT(rsp_preview_create(&q, &pc, &err), RSP_EINVAL);
    return rsp_test_finish("test_preview");
}
