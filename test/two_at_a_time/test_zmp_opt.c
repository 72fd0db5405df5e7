/* Finite-horizon ZMP optimisation with CHOLMOD: exact KKT solution, the
 * cart-table dynamics, and agreement with preview control for a long
 * preview horizon (issue 4 sec. 1 and 3). */
#include "rsp/rsp_preview.h"
#include "rsp/rsp_zmp_opt.h"
#include "rsp_test.h"

#include <string.h>

static double ref_at(double t) { return t < 1 ? 0.0 : t < 3 ? 0.12 : t < 4.5 ? 0.30 : t < 6 ? 0.42 : 0.5; }

int main(void)
{
    rsp_err_t err;
    rsp_preview_params_t p;
    rsp_preview_params_default(&p);
    const int n = (int)(12.0 / p.dt);
    double *ref = malloc(sizeof(double) * (size_t)n), (*x)[3] = malloc(sizeof(double[3]) * (size_t)n),
           *zmp = malloc(sizeof(double) * (size_t)n);
    for (int k = 0; k < n; k++)
        ref[k] = ref_at(k * p.dt);
    rsp_zmp_opt_info_t info;
    CHECK_EQ_INT(rsp_zmp_optimize(&p, n, ref, 0.0, x, zmp, &info, &err), 0);
    printf("zmp opt: %d unknowns, nnz KKT %ld, nnz L %ld, %d refinements, KKT residual %.2g, cost %.6g, %.1f ms\n",
           info.unknowns, info.nnz_kkt, info.nnz_factor, info.refinements, info.kkt_residual, info.cost,
           info.seconds * 1e3);
    CHECK(info.kkt_residual < 1e-10);
    CHECK_EQ_INT(info.unknowns, 7 * n);
    CHECK(info.nnz_factor < 60L * n); /* banded: the factor stays linear in n */
    /* The answer obeys the cart-table dynamics and starts at rest. */
    {
        rsp_preview_t *pc = NULL;
        CHECK_EQ_INT(rsp_preview_create(&p, &pc, &err), 0);
        double A[9], B[3], C[3];
        rsp_preview_model(pc, A, B, C);
        CHECK_NEAR(x[0][0], 0.0, 1e-12);
        CHECK_NEAR(x[0][1], 0.0, 1e-12);
        /* x_{k+1} - A x_k is along B for every k (a jerk input). */
        double worst = 0.0;
        for (int k = 0; k + 1 < n; k++) {
            double d[3];
            for (int i = 0; i < 3; i++)
                d[i] = x[k + 1][i] - (A[3 * i] * x[k][0] + A[3 * i + 1] * x[k][1] + A[3 * i + 2] * x[k][2]);
            const double u = d[2] / B[2];
            worst = fmax(worst, fmax(fabs(d[0] - B[0] * u), fabs(d[1] - B[1] * u)));
            CHECK_NEAR(zmp[k], C[0] * x[k][0] + C[1] * x[k][1] + C[2] * x[k][2], 1e-14);
        }
        CHECK(worst < 1e-12);
        /* Preview control on the same reference (last value held) agrees. */
        rsp_preview_info_t I;
        rsp_preview_get_info(pc, &I);
        double *ext = malloc(sizeof(double) * (size_t)(n + I.n_preview + 1));
        for (int k = 0; k < n + I.n_preview + 1; k++)
            ext[k] = ref[k < n ? k : n - 1];
        rsp_preview_state_t s;
        rsp_preview_reset(pc, &s, 0.0, ext);
        double dmax = 0.0, zmax = 0.0;
        const int end = n - (int)(2.0 / p.dt); /* away from the finite horizon's end */
        for (int k = 0; k < end; k++) {
            double z;
            const double xp = s.x[0];
            rsp_preview_step(pc, &s, &ext[k], &z);
            dmax = fmax(dmax, fabs(xp - x[k][0]));
            zmax = fmax(zmax, fabs(z - zmp[k]));
        }
        printf("preview vs finite-horizon optimum: COM %.3g m, ZMP %.3g m (max over %.1f s)\n", dmax, zmax,
               end * p.dt);
        CHECK(dmax < 5e-4);
        CHECK(zmax < 2e-3);
        /* A shorter horizon agrees less well: the comparison has teeth. */
        rsp_preview_params_t q = p;
        q.horizon = 0.3;
        rsp_preview_t *ps = NULL;
        CHECK_EQ_INT(rsp_preview_create(&q, &ps, &err), 0);
        rsp_preview_reset(ps, &s, 0.0, ext);
        double dshort = 0.0;
        for (int k = 0; k < end; k++) {
            const double xp = s.x[0];
            rsp_preview_step(ps, &s, &ext[k], NULL);
            dshort = fmax(dshort, fabs(xp - x[k][0]));
        }
        printf("with a 0.3 s preview: COM %.3g m\n", dshort);
        CHECK(dshort > 5.0 * dmax);
        rsp_preview_destroy(ps);
        /* With a 4 s preview the gains have decayed to 1e-7 and preview
         * control is the finite-horizon optimum to rounding. */
        q = p;
        q.horizon = 4.0;
        CHECK_EQ_INT(rsp_preview_create(&q, &ps, &err), 0);
        rsp_preview_info_t I4;
        rsp_preview_get_info(ps, &I4);
        double *ext4 = malloc(sizeof(double) * (size_t)(n + I4.n_preview + 1));
        for (int k = 0; k < n + I4.n_preview + 1; k++)
            ext4[k] = ref[k < n ? k : n - 1];
        rsp_preview_reset(ps, &s, 0.0, ext4);
        double dlong = 0.0;
        for (int k = 0; k < end; k++) {
            const double xp = s.x[0];
            rsp_preview_step(ps, &s, &ext4[k], NULL);
            dlong = fmax(dlong, fabs(xp - x[k][0]));
        }
        printf("with a 4 s preview: COM %.3g m\n", dlong);
        CHECK(dlong < 1e-8);
        free(ext4);
        rsp_preview_destroy(ps);
        free(ext);
        rsp_preview_destroy(pc);
    }
    /* Bad input. */
    CHECK_EQ_INT(rsp_zmp_optimize(&p, 1, ref, 0.0, NULL, NULL, NULL, &err), RSP_EINVAL);
    ref[5] = NAN;
    CHECK_EQ_INT(rsp_zmp_optimize(&p, n, ref, 0.0, NULL, NULL, NULL, &err), RSP_EINVAL);
    rsp_preview_params_t q = p;
    q.r = 0;
    ref[5] = 0;
    CHECK_EQ_INT(rsp_zmp_optimize(&q, n, ref, 0.0, NULL, NULL, NULL, &err), RSP_EINVAL);
    free(ref);
    free(x);
    free(zmp);
    return rsp_test_finish("test_zmp_opt");
}
