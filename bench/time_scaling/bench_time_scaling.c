/* Time-scaling benchmark (`make bench`): the reachability analysis of one
 * crawl cycle and of one steady two-at-a-time cycle (target <= 5 ms each),
 * a whole optimal two-at-a-time plan at 1.62 rad/s (its shape from the
 * shape table, the plan re-timed and 1 ms-checked; target <= 100 ms; and
 * the same with the shape searched, as one table point costs), and the speeds of
 * both gaits planned at 1.0, 1.62, 2.5, 3.62 and 5 rad/s with the default
 * acceleration limit (the points of Fig. 12 that docs/time_scaling.md
 * quotes; `rsp-figures compare` draws the whole curve). Uses the default
 * tables (tables/default, `make tables`); without them the two-at-a-time
 * parts use the tests' reduced IK table and the crawl sweep is skipped.
 * Prints figures; asserts nothing. */
#include "rsp/rsp_crawl_planner.h"
#include "rsp/rsp_clock.h"
#include "rsp/rsp_ik.h"
#include "rsp/rsp_zmp_optimal.h"
#include "rsp/rsp_zmp_shape_table.h"
#include "support/crawl_paths.h"
#include "support/gait_table.h"

#include "bench_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define FTMIN (60.0 / 0.3048)

/* Median wall time of n solves of a timed path, s. */
static double median_solve(rsp_timed_path_t *tp, const rsp_ts_limits_t *L, rsp_ts_boundary_t bc, double adv,
                           rsp_ts_result_t *res, int n)
{
    double t[64];
    rsp_err_t err;
    for (int i = 0; i < n; i++) {
        const double t0 = rsp_clock_s();
        if (rsp_timed_path_solve(tp, L, bc, 1, adv, res, &err)) {
            fprintf(stderr, "bench_time_scaling: %s\n", err.message);
            return NAN;
        }
        t[i] = rsp_clock_s() - t0;
    }
    qsort(t, (size_t)n, sizeof t[0], bench_cmp_double);
    return t[n / 2];
}

static void crawl_cycle(const rsp_model_t *m)
{
    rsp_crawl_params_t P;
    rsp_crawl_params_default(&P);
    P.swing.family = 3;
    rsp_crawl_plan_t *plan = NULL;
    rsp_err_t err;
    rsp_swing_path_t path;
    test_vi_path_056(&path);
    rsp_crawl_report_t r;
    if (rsp_crawl_plan_create(m, 1 << 15, &plan, &err) || rsp_crawl_plan_build(m, &P, &path, NULL, plan, &r, &err) ||
        !r.feasible) {
        fprintf(stderr, "bench_time_scaling: crawl: %s\n", r.reason);
        rsp_crawl_plan_destroy(plan);
        return;
    }
    rsp_ts_limits_t L;
    rsp_ts_limits_default(&L);
    L.v_max = P.swing.v_max;
    L.a_max = P.swing.a_max;
    rsp_ts_result_t res;
    const double t = median_solve(rsp_crawl_plan_path(plan), &L, RSP_TS_REST_TO_REST, 0.0, &res, 61);
    printf("%-52s %8.2f ms  (target <= 5 ms; %d grid points, cycle %.3f s)\n",
           "time scaling, one crawl cycle (VI path L 0.56 m)", 1e3 * t, res.points, res.duration);
    rsp_crawl_plan_destroy(plan);
}

/* The whole optimal plan at 1.62 rad/s: the shape from the shape table
 * (when tables/default has it) and the plan built and 1 ms-checked, median
 * of 5; then the search that the table saves (one table point's cost). */
static void trot(const rsp_model_t *m, const rsp_ik_table_t *T, const rsp_zmp_shape_table_t *shapes)
{
    rsp_err_t err;
    rsp_zmp_plan_t *search = NULL, *plan = NULL;
    if (rsp_zmp_plan_create(m, T, 20000, &search, &err) || rsp_zmp_plan_create(m, T, 20000, &plan, &err)) {
        fprintf(stderr, "bench_time_scaling: %s\n", err.message);
        return;
    }
    rsp_zmp_gait_params_t P;
    rsp_zmp_gait_params_default(&P);
    P.legs.v_max = 1.62;
    rsp_zmp_optimal_params_t o;
    rsp_zmp_optimal_params_default(&o);
    rsp_zmp_optimal_result_t res;
    rsp_zmp_gait_report_t r;
    double t0 = rsp_clock_s();
    if (rsp_zmp_optimal_search(search, &P, &o, &res, &err) || !res.found) {
        fprintf(stderr, "bench_time_scaling: search: %s %s\n", err.message, res.reason);
        goto out;
    }
    const double t_search = rsp_clock_s() - t0;
    if (shapes) {
        double t[5], gv = 0, ga = 0;
        for (int i = 0; i < 5; i++) {
            t0 = rsp_clock_s();
            rsp_zmp_optimal_result_t tr;
            rsp_zmp_gait_params_t Q = P;
            if (rsp_zmp_shape_table_lookup(shapes, &Q, &tr, &gv, &ga, &err) || !tr.found) {
                fprintf(stderr, "bench_time_scaling: shape table: %s\n", err.message);
                goto out;
            }
            rsp_zmp_optimal_apply(&tr, &o, &Q);
            if (rsp_zmp_plan_build(plan, &Q, &r, &err) || !r.feasible) {
                fprintf(stderr, "bench_time_scaling: plan: %s %s\n", err.message, r.reason);
                goto out;
            }
            t[i] = rsp_clock_s() - t0;
        }
        qsort(t, 5, sizeof t[0], bench_cmp_double);
        printf("%-52s %8.1f ms  (target <= 100 ms: shape of %.3g rad/s, %.3g rad/s^2 from the shape table; "
               "%.2f ft/min, %.2f s of walking, 1 ms-checked)\n",
               "optimal two-at-a-time plan at 1.62 rad/s", 1e3 * t[2], gv, ga, r.speed_ftmin,
               rsp_zmp_plan_duration(plan));
    } else {
        printf("(no tables/default/zmp_shapes_family6_h060.rspt: `make tables` builds it; the plan below searches)\n");
    }
    t0 = rsp_clock_s();
    rsp_zmp_gait_params_t Q = P;
    rsp_zmp_optimal_apply(&res, &o, &Q);
    if (rsp_zmp_plan_build(plan, &Q, &r, &err) || !r.feasible) {
        fprintf(stderr, "bench_time_scaling: plan: %s %s\n", err.message, r.reason);
        goto out;
    }
    const double t_plan = rsp_clock_s() - t0;
    printf("%-52s %8.1f ms  (search %.1f ms, %d candidates, %.2f ft/min; plan %.1f ms)\n",
           "  the same, shape searched (one shape-table point)", 1e3 * (t_search + t_plan), 1e3 * t_search, res.evals,
           r.speed_ftmin, 1e3 * t_plan);
    /* One steady cycle, periodic: the search's evaluation of the best shape. */
    Q.steady_only = 1;
    if (rsp_zmp_plan_build(search, &Q, &r, &err) || !r.feasible) {
        fprintf(stderr, "bench_time_scaling: steady cycle: %s %s\n", err.message, r.reason);
        goto out;
    }
    rsp_ts_limits_t L;
    rsp_ts_limits_default(&L);
    L.v_max = Q.legs.v_max;
    L.a_max = Q.legs.a_max;
    L.zmp_margin = Q.ts_zmp_margin;
    rsp_ts_result_t tr;
    const double ts = median_solve(rsp_zmp_plan_path(search), &L, RSP_TS_PERIODIC, r.step_length, &tr, 61);
    printf("%-52s %8.2f ms  (target <= 5 ms; %d grid points, cycle %.3f s)\n",
           "time scaling, one two-at-a-time cycle (periodic)", 1e3 * ts, tr.points, tr.duration);
out:
    rsp_zmp_plan_destroy(search);
    rsp_zmp_plan_destroy(plan);
}

/* Both gaits planned at each limit (default a_max). */
static void sweep(const rsp_model_t *m, const rsp_ik_table_t *T, const rsp_vi_table_t *vi)
{
    static const double V[5] = {1.0, 1.62, 2.5, 3.62, 5.0};
    rsp_err_t err;
    rsp_crawl_planner_t *cp = NULL;
    rsp_zmp_plan_t *search = NULL, *plan = NULL;
    if (rsp_crawl_planner_create(m, 1 << 16, &cp, &err) || rsp_zmp_plan_create(m, T, 20000, &search, &err) ||
        rsp_zmp_plan_create(m, T, 40000, &plan, &err)) {
        fprintf(stderr, "bench_time_scaling: %s\n", err.message);
        goto out;
    }
    printf("Fig. 12 points, a_max %.0f rad/s^2 (crawl vi-polish, two-at-a-time optimal):\n", RSP_AMAX_DEFAULT);
    printf("  %-8s %-22s %-22s %-10s %s\n", "V rad/s", "crawl ft/min (m/s)", "2-at-a-time ft/min", "faster",
           "plan s (crawl, 2-at-a-time)");
    for (int i = 0; i < 5; i++) {
        rsp_crawl_params_t base;
        rsp_crawl_params_default(&base);
        base.swing.family = rsp_vi_table_family(vi);
        base.swing.step_height = rsp_vi_table_step_height(vi);
        base.swing.ground_z = rsp_vi_table_ground_z(vi);
        rsp_crawl_request_t rq;
        rsp_crawl_request_default(&rq);
        rq.method = RSP_CRAWL_VI_POLISH;
        rq.v_max = V[i];
        rsp_crawl_result_t cr;
        double t0 = rsp_clock_s();
        const double crawl = rsp_crawl_planner_run(cp, vi, &base, &rq, &cr, &err) ? 0.0 : cr.report.speed_mps;
        const double tc = rsp_clock_s() - t0;
        rsp_zmp_gait_params_t P;
        rsp_zmp_gait_params_default(&P);
        P.legs.v_max = V[i];
        rsp_zmp_optimal_params_t o;
        rsp_zmp_optimal_params_default(&o);
        rsp_zmp_optimal_result_t res;
        rsp_zmp_gait_report_t r;
        double trot = 0.0;
        t0 = rsp_clock_s();
        if (!rsp_zmp_optimal_search(search, &P, &o, &res, &err) && res.found) {
            rsp_zmp_optimal_apply(&res, &o, &P);
            if (!rsp_zmp_plan_build(plan, &P, &r, &err) && r.feasible && r.within_limit)
                trot = r.speed_mps;
        }
        const double tt = rsp_clock_s() - t0;
        printf("  %-8.2f %6.2f (%.4f)        %6.2f (%.4f)        %-10s %.1f, %.1f\n", V[i], crawl * FTMIN, crawl,
               trot * FTMIN, trot, trot > crawl ? "2-at-a-time" : "crawl", tc, tt);
    }
out:
    rsp_crawl_planner_destroy(cp);
    rsp_zmp_plan_destroy(search);
    rsp_zmp_plan_destroy(plan);
}

int main(void)
{
    rsp_model_params_t mp;
    rsp_model_params_default(&mp);
    rsp_model_t *m;
    rsp_err_t err;
    if (rsp_model_create(&mp, &m, &err)) {
        fprintf(stderr, "bench_time_scaling: %s\n", err.message);
        return 1;
    }
    printf("bench_time_scaling: reachability-analysis timing (v_max 1.62 rad/s unless said, a_max %.0f rad/s^2)\n",
           RSP_AMAX_DEFAULT);
    crawl_cycle(m);
    rsp_ik_table_t *T = NULL;
    test_gait_fixture_t fx;
    memset(&fx, 0, sizeof fx);
    if (rsp_ik_table_open(m, "tables/default/ik_family6.rspt", &T, &err)) {
        printf("(no tables/default/ik_family6.rspt: the tests' reduced table)\n");
        if (test_gait_fixture_open(&fx))
            return 1;
        T = fx.table;
    }
    rsp_zmp_shape_table_t *shapes = NULL;
    if (!fx.table && rsp_zmp_shape_table_open(m, T, "tables/default/zmp_shapes_family6_h060.rspt", &shapes, &err))
        shapes = NULL;
    trot(m, T, shapes);
    rsp_zmp_shape_table_close(shapes);
    rsp_vi_table_t *vi = NULL;
    if (rsp_vi_table_open(m, "tables/default/vi_family3_h060.value.rspt", "tables/default/vi_family3_h060.policy.rspt",
                          &vi, &err) == 0)
        sweep(m, T, vi);
    else
        printf("(no crawl VI tables in tables/default: the Fig. 12 points are skipped)\n");
    rsp_vi_table_close(vi);
    if (fx.table)
        test_gait_fixture_close(&fx);
    else
        rsp_ik_table_close(T);
    rsp_model_destroy(m);
    return 0;
}
