/* Whole-plan time of the two-at-a-time gait (rsp_zmp_gait.h): timing,
 * reference, preview control, the COB from the COM, 28 joints from the IK
 * table and every check (true ZMP included), at the calibrated default
 * (L 0.11 m, 4 cycles), and one need sweep over 0.02..0.34 m (Fig. 7).
 * The gains and one preview step are timed by bench_preview. */
#include "rsp/rsp_zmp_sweep.h"
#include "rsp/rsp_clock.h"
#include "support/gait_table.h"

#include "bench_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

int main(void)
{
    test_gait_fixture_t fx;
    if (test_gait_fixture_open(&fx))
        return 1;
    rsp_model_t *m = fx.model;
    rsp_ik_table_t *T = fx.table;
    rsp_err_t err;
    rsp_zmp_plan_t *p = NULL;
    if (rsp_zmp_plan_create(m, T, 40000, &p, &err)) {
        fprintf(stderr, "bench_zmp: %s\n", err.message);
        return 1;
    }
    rsp_zmp_gait_params_t P;
    rsp_zmp_gait_params_default(&P);
    P.step_length = 0.11;
    P.legs.v_max = 1.2;
    enum { RUNS = 9 };
    double t[RUNS];
    rsp_zmp_gait_report_t r;
    for (int i = 0; i < RUNS; i++) {
        const double t0 = rsp_clock_s();
        if (rsp_zmp_plan_build(p, &P, &r, &err) || !r.feasible) {
            fprintf(stderr, "bench_zmp: %s%s\n", err.message, r.reason);
            return 1;
        }
        t[i] = rsp_clock_s() - t0;
    }
    qsort(t, RUNS, sizeof t[0], bench_cmp_double);
    printf("bench_zmp: whole plan (L %.2f m, %d cycles, %.1f s, %d samples at %.0f ms) %.1f ms median, %.1f ms max "
           "(%.1f us per sample); need %.3f rad/s, speed %.2f ft/min (%.4f m/s)\n",
           P.step_length, P.cycles, r.duration, r.samples, 1e3 * P.preview.dt, 1e3 * t[RUNS / 2],
           1e3 * t[RUNS - 1], 1e6 * t[RUNS / 2] / r.samples, r.peak_joint_speed_steady, r.speed_ftmin, r.speed_mps);
    P.com_iterations = 2;
    double tc = rsp_clock_s();
    if (rsp_zmp_plan_build(p, &P, &r, &err))
        return 1;
    tc = rsp_clock_s() - tc;
    printf("bench_zmp: whole plan with 2 COB corrections %.1f ms\n", 1e3 * tc);
    P.com_iterations = 0;
    double L[33];
    int n = 0;
    for (int i = 2; i <= 34; i++)
        L[n++] = 0.01 * i;
    rsp_zmp_sweep_point_t s[33];
    const double ts0 = rsp_clock_s();
    if (rsp_zmp_need_sweep(p, &P, L, n, s, &err)) {
        fprintf(stderr, "bench_zmp: %s\n", err.message);
        return 1;
    }
    const double ts = rsp_clock_s() - ts0;
    const int k = rsp_zmp_min_need(s, n);
    printf("bench_zmp: need sweep of %d step lengths %.2f s; minimum need %.3f rad/s at L %.2f m\n", n, ts,
           k >= 0 ? s[k].need : NAN, k >= 0 ? s[k].step_length : NAN);
    rsp_zmp_plan_destroy(p);
    test_gait_fixture_close(&fx);
    return 0;
}
