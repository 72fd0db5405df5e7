/* Need sweep, limit choice, calibration and the gait comparison
 * (rsp_zmp_sweep.h; Ha & Byl Figs. 7 and 12): the need has its minimum
 * near L = 0.1 m and rises on both sides (lift and lower at small steps,
 * the stride at large ones), too long a step is infeasible, the fastest
 * step within a limit is chosen, the calibrated SQRT constant reproduces
 * the paper's 1.1 rad/s, and the crossover windows are found exactly. */
#include "rsp/rsp_zmp_sweep.h"
#include "rsp_test.h"
#include "support/gait_table.h"

#include <stdio.h>
#include <string.h>

static void windows_logic(void)
{
    /* Two-at-a-time speed 0.1 m/s from V = 1 (need 1), 0.3 m/s from V = 2
     * (need 2); crawl 0.08 V: faster on [1, 1.25), slower on [1.25, 2),
     * faster on [2, 3.75), slower beyond. */
    rsp_zmp_sweep_point_t pts[3];
    memset(pts, 0, sizeof pts);
    pts[0] = (rsp_zmp_sweep_point_t){.step_length = 0.1, .feasible = 1, .need = 1.0, .speed_mps = 0.1};
    pts[1] = (rsp_zmp_sweep_point_t){.step_length = 0.3, .feasible = 1, .need = 2.0, .speed_mps = 0.3};
    pts[2] = (rsp_zmp_sweep_point_t){.step_length = 0.5, .feasible = 0, .need = NAN, .speed_mps = 0.9};
    CHECK_EQ_INT(rsp_zmp_best_at_limit(pts, 3, 0.99), -1);
    CHECK_EQ_INT(rsp_zmp_best_at_limit(pts, 3, 1.0), 0);
    CHECK_EQ_INT(rsp_zmp_best_at_limit(pts, 3, 9.0), 1);
    CHECK_EQ_INT(rsp_zmp_min_need(pts, 3), 0);
    double V[801], z[801], c[801], w[4][2];
    for (int i = 0; i <= 800; i++)
        V[i] = 0.5 + 0.005 * i;
    const int nw = rsp_zmp_compare(pts, 3, 0.08, V, 801, z, c, w, 4);
    CHECK_EQ_INT(nw, 2);
    CHECK_NEAR(w[0][0], 1.0, 0.005);
    CHECK_NEAR(w[0][1], 1.25, 0.005);
    CHECK_NEAR(w[1][0], 2.0, 0.005);
    CHECK_NEAR(w[1][1], 3.75, 1e-9); /* linear crossing, interpolated exactly */
    CHECK_NEAR(c[100], 0.08 * V[100], 1e-15);
    CHECK_NEAR(z[0], 0.0, 0.0);
    /* never faster: no window */
    CHECK_EQ_INT(rsp_zmp_compare(pts, 3, 0.5, V, 801, z, c, w, 4), 0);
}

int main(void)
{
    windows_logic();
    test_gait_fixture_t fx;
    CHECK(test_gait_fixture_open(&fx) == 0);
    if (!fx.table)
        return rsp_test_finish("test_zmp_sweep");
    rsp_model_t *m = fx.model;
    rsp_ik_table_t *T = fx.table;
    rsp_err_t err;
    rsp_zmp_plan_t *p = NULL;
    CHECK_EQ_INT(rsp_zmp_plan_create(m, T, 40000, &p, &err), 0);
    rsp_zmp_gait_params_t P;
    rsp_zmp_gait_params_default(&P);
    int cyc = 0;
    CHECK_EQ_INT(rsp_zmp_steady_cycles(&P, 0.11, &cyc, &err), 0);
    CHECK_EQ_INT(cyc, 5); /* cycle 3.68 s: 2 ceil(1.6 / 3.68) + 3 */

    /* (few plans: the unit tests also run under ASan in a -O0 build) */
    const double L[4] = {0.04, 0.11, 0.20, 0.40};
    rsp_zmp_sweep_point_t s[4];
    CHECK_EQ_INT(rsp_zmp_need_sweep(p, &P, L, 4, s, &err), 0);
    for (int i = 0; i < 3; i++)
        CHECK_MSG(s[i].feasible, "L %.2f: %s", L[i], s[i].reason);
    CHECK(!s[3].feasible && strstr(s[3].reason, "reach") != NULL && isnan(s[3].need));
    /* Fig. 7's shape: the minimum inside, the need rising on both sides */
    CHECK(s[0].need > s[1].need + 0.3);
    CHECK(s[2].need > s[1].need + 0.2);
    CHECK_NEAR(s[1].need, 1.10, 0.01);
    CHECK_EQ_INT(rsp_zmp_min_need(s, 4), 1);
    for (int i = 0; i < 3; i++) {
        CHECK(s[i].need_whole >= s[i].need - 1e-12);
        CHECK_NEAR(s[i].speed_mps, L[i] / s[i].phases.cycle, 1e-12);
        CHECK(s[i].min_zmp_margin > 0.0);
        CHECK(fabs(s[i].zmp_bias_x) < 0.01 && s[i].zmp_std_x < 0.03);
    }
    /* speed grows with L (sqrt rule: v = sqrt(L) / (2 (1 + k) c)) */
    CHECK(s[2].speed_mps > s[1].speed_mps && s[1].speed_mps > s[0].speed_mps);
    CHECK_NEAR(s[1].speed_mps, sqrt(0.11) / (3.0 * RSP_ZMP_SQRT_C_DEFAULT), 1e-12);
    /* the fastest step within a limit */
    CHECK_EQ_INT(rsp_zmp_best_at_limit(s, 4, 1.05), -1);
    CHECK_EQ_INT(rsp_zmp_best_at_limit(s, 4, s[1].need), 1);
    CHECK_EQ_INT(rsp_zmp_best_at_limit(s, 4, 10.0), 2); /* 0.40 m is not feasible */

    /* Calibration recovers the default constant (target 1.1 rad/s on a grid
     * around the minimum). */
    const double Lc[2] = {0.10, 0.11};
    rsp_zmp_sweep_point_t sc[2];
    double c = 0.0;
    CHECK_EQ_INT(rsp_zmp_calibrate_sqrt(p, &P, Lc, 2, 1.1, 3.62, 3.78, 4e-3, &c, sc, &err), 0);
    CHECK_NEAR(c, RSP_ZMP_SQRT_C_DEFAULT, 0.01);
    CHECK_NEAR(sc[rsp_zmp_min_need(sc, 2)].need, 1.1, 0.006);
    CHECK_EQ_INT(rsp_zmp_calibrate_sqrt(p, &P, Lc, 2, 0.5, 3.62, 3.78, 4e-3, &c, sc, &err), RSP_ENOCONVERGE);
    rsp_zmp_gait_params_t F = P;
    rsp_zmp_timing_default(&F.timing, RSP_ZMP_TIMING_FIXED);
    CHECK_EQ_INT(rsp_zmp_calibrate_sqrt(p, &F, Lc, 2, 1.1, 3.62, 3.78, 4e-3, &c, sc, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_zmp_need_sweep(p, &P, L, 0, s, &err), RSP_EINVAL);

    rsp_zmp_plan_destroy(p);
    test_gait_fixture_close(&fx);
    return rsp_test_finish("test_zmp_sweep");
}
