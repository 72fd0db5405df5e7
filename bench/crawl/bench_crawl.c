/* Crawl planning benchmark (`make bench`): Ipopt polish time per swing
 * (target <= 100 ms median), value-iteration mesh and solve times, one
 * crawl-cycle evaluation, one gradient-search iteration. The swings are the
 * VI policy paths of the default tables (tables/default, `make tables`) for
 * every feasible step length at both step heights; without the tables a
 * small VI mesh is built here. Prints figures; asserts nothing. */
#include "rsp/rsp_crawl_planner.h"
#include "rsp/rsp_clock.h"

#include "bench_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

int main(void)
{
    rsp_model_params_t mp;
    rsp_model_params_default(&mp);
    rsp_model_t *m;
    rsp_err_t err;
    if (rsp_model_create(&mp, &m, &err)) {
        fprintf(stderr, "bench_crawl: %s\n", err.message);
        return 1;
    }
    printf("bench_crawl: crawl planning (family 3, v_max 1 rad/s)\n");
    /* VI mesh and one solve on the default mesh. */
    rsp_vi_params_t vp;
    rsp_vi_params_default(&vp);
    vp.family = 3;
    double t0 = rsp_clock_s();
    rsp_vi_mesh_t *mesh = NULL;
    if (rsp_vi_mesh_build(m, &vp, &mesh, &err)) {
        fprintf(stderr, "bench_crawl: %s\n", err.message);
        return 1;
    }
    const double t_mesh = rsp_clock_s() - t0;
    rsp_vi_solution_t *sol = NULL;
    rsp_vi_solution_create(mesh, &sol, &err);
    const int goal = rsp_vi_nearest_state(mesh, 0.68, -0.45, vp.z.min, 60.0 * M_PI / 180.0);
    t0 = rsp_clock_s();
    const int rc = rsp_vi_solve(mesh, goal, 100000, sol, &err);
    const double t_vi = rsp_clock_s() - t0;
    printf("%-44s %8.3f s  (%d states, %d valid, %llu edges, 2 threads)\n", "VI mesh build", t_mesh,
           rsp_vi_state_count(mesh), rsp_vi_valid_count(mesh), (unsigned long long)rsp_vi_edge_count(mesh));
    printf("%-44s %8.3f s  (%d sweeps, %d states reach the goal)%s\n", "VI solve, one goal", t_vi, sol->iterations,
           sol->reachable, rc ? " FAILED" : "");
    rsp_vi_solution_destroy(sol);
    rsp_vi_mesh_destroy(mesh);

    /* The swings: default tables, else a small mesh here. */
    enum { MAXS = 128 };
    static rsp_swing_path_t paths[MAXS];
    static rsp_crawl_params_t cps[MAXS];
    int ns = 0;
    for (int h = 0; h < 2; h++) {
        char vpath[128], ppath[128];
        snprintf(vpath, sizeof vpath, "tables/default/vi_family3_h%s.value.rspt", h ? "100" : "060");
        snprintf(ppath, sizeof ppath, "tables/default/vi_family3_h%s.policy.rspt", h ? "100" : "060");
        rsp_vi_table_t *T = NULL;
        if (rsp_vi_table_open(m, vpath, ppath, &T, &err))
            continue;
        for (int k = 0; k < rsp_vi_table_length_count(T) && ns < MAXS; k++)
            if (rsp_vi_table_has_path(T, k) && rsp_vi_table_swing(T, k, 1.0, &paths[ns], NULL) == 0) {
                rsp_crawl_params_default(&cps[ns]);
                cps[ns].swing.family = 3;
                cps[ns].swing.step_height = rsp_vi_table_step_height(T);
                ns++;
            }
        rsp_vi_table_close(T);
    }
    rsp_crawl_plan_t *plan = NULL;
    rsp_crawl_plan_create(m, 1 << 16, &plan, &err);
    const char *source = "tables/default";
    if (ns == 0) {
        source = "a small mesh (no tables/default: run make tables)";
        rsp_vi_params_default(&vp);
        vp.family = 3;
        rsp_crawl_vi_params_t sp;
        rsp_crawl_vi_params_default(&sp);
        rsp_crawl_vi_params_quick(&vp, &sp);
        rsp_crawl_params_t cp;
        rsp_crawl_params_default(&cp);
        cp.swing.family = 3;
        rsp_crawl_vi_entry_t e[3];
        if (!rsp_vi_mesh_build(m, &vp, &mesh, &err) && !rsp_crawl_vi_search(m, &cp, mesh, &sp, plan, e, &err))
            for (int k = 0; k < 3; k++)
                if (e[k].found) {
                    paths[ns] = e[k].path;
                    cps[ns++] = cp;
                }
        rsp_vi_mesh_destroy(mesh);
    }
    /* One crawl-cycle evaluation and one gradient iteration. */
    if (ns > 0) {
        rsp_crawl_report_t r;
        t0 = rsp_clock_s();
        for (int i = 0; i < 10; i++)
            rsp_crawl_plan_build(m, &cps[0], &paths[0], NULL, plan, &r, &err);
        printf("%-44s %8.2f ms (%d dense samples)\n", "crawl cycle build + checks", (rsp_clock_s() - t0) / 10 * 1e3, r.samples);
        rsp_gradient_params_t g;
        rsp_gradient_params_default(&g);
        g.iterations = 30;
        rsp_swing_path_t best;
        rsp_gradient_report_t gr;
        t0 = rsp_clock_s();
        rsp_gradient_search(m, &cps[0], &paths[0], &g, plan, &best, &gr, &err);
        printf("%-44s %8.2f ms per iteration\n", "gradient search", (rsp_clock_s() - t0) / 31 * 1e3);
    }
    /* Polish time per swing. */
    rsp_polish_work_t *w = NULL;
    rsp_polish_work_create(1 << 16, &w, &err);
    rsp_polish_params_t pp;
    rsp_polish_params_default(&pp);
    static double solve[MAXS], total[MAXS];
    int np = 0, polished = 0, iters = 0;
    double gain = 0.0;
    for (int i = 0; i < ns; i++) {
        rsp_polish_report_t R;
        if (rsp_swing_polish(m, &cps[i].swing, &paths[i], NULL, NULL, &pp, w, &R, &err))
            continue;
        solve[np] = R.solve_seconds * 1e3;
        total[np] = R.total_seconds * 1e3;
        np++;
        polished += R.polished;
        iters += R.iterations;
        gain += 1.0 - R.t_after / R.t_before;
    }
    if (np > 0) {
        qsort(solve, (size_t)np, sizeof solve[0], bench_cmp_double);
        qsort(total, (size_t)np, sizeof total[0], bench_cmp_double);
        printf("%-44s median %7.1f ms  max %7.1f ms  (target <= 100 ms; %d swings from %s)\n",
               "polish, Ipopt solve per swing", solve[np / 2], solve[np - 1], np, source);
        printf("%-44s median %7.1f ms  (with the unpolished evaluation and the dense re-check)\n",
               "polish, whole call per swing", total[np / 2]);
        printf("%-44s %d of %d polished, %.1f Ipopt iterations, swing time -%.1f %% on average\n", "polish, outcome",
               polished, np, (double)iters / np, 100.0 * gain / np);
    } else {
        printf("polish: no swings to polish\n");
    }
    rsp_polish_work_destroy(w);
    rsp_crawl_plan_destroy(plan);
    rsp_model_destroy(m);
    return 0;
}
