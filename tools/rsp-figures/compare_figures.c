/* rsp-figures compare: the paper's Fig. 12 (gait speed vs joint-speed limit,
 * the two-at-a-time gait against the crawl; Ha & Byl sec. III.D) on our
 * model, as a table, CSV and a PNG drawn by gnuplot.
 *
 * The paper scales its best crawl at 1 rad/s linearly with the limit: under
 * its timing (the fastest joint always at the limit, velocity changing
 * instantly) every duration is inversely proportional to V. Our gaits are
 * timed under the joint acceleration limit and the true ZMP as well
 * (rsp_time_scaling.h), which do not scale with V, so every gait is planned
 * at each limit of the grid instead:
 *   crawl            rsp_crawl_planner_run at V (vi-polish by default) on the
 *                    VI table of family 3, H 6 cm, its fastest length at V;
 *   optimal trot     rsp_zmp_optimal_search at V, then the full plan
 *                    re-checked at 1 ms (optimal_trot.h: the search is
 *                    local, so it runs from its own start and from the next
 *                    lower limit's best shape, and the curve never falls);
 *   sqrt trot        the paper-style timing rule T_s = c sqrt(L), whose
 *                    durations do not depend on V: its speed at V is that of
 *                    the fastest step length whose need is at most V;
 *   paper's crawl    15.04 ft/min per rad/s x V, for reference.
 * The windows where a two-at-a-time gait is faster are compared with the
 * paper's 1.62-3.62 rad/s. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli_args.h"
#include "rsp/rsp_clock.h"
#include "commands.h"
#include "compare.h"
#include "plot.h"
#include "rsp/rsp_crawl_planner.h"
#include "rsp/rsp_ik.h"
#include "vi_paths.h"
#include "zmp_common.h"

static const char *PROG = "rsp-figures compare";

#define CRAWL_H 0.06
#define EVALS_QUICK 16

static void usage(FILE *o)
{
    fprintf(o,
            "usage: rsp-figures compare --out DIR [--tables DIR] [--quick] [--crawl-method M] [--amax A|inf]\n"
            "                           [--cycle moving|paper]\n"
            "  Fig. 12 (Ha and Byl sec. III.D): gait speed vs joint-speed limit V, every gait\n"
            "  planned at each V = 0.5..5.0 rad/s step 0.25 and 1.62, 3.62 (--quick: 1.0,\n"
            "  1.62, 2.5, 3.62, 5.0), since under the acceleration limit and the true ZMP\n"
            "  no speed scales linearly with V:\n"
            "   crawl          method M at V (default vi-polish; --quick: vi), family %d,\n"
            "                  H %.2f m, the VI table's fastest step length at V, from\n"
            "                  DIR/vi_family3_h060.* of --tables (default $RSP_TABLES, else the build tree's or the installed tables);\n"
            "                  gradient methods: 300 iterations (--quick 10), seed 1;\n"
            "                  --cycle: the moving-body cycle (default) or the paper's\n"
            "                  (the body still in every swing, Fig. 6);\n"
            "   optimal trot   the shape search of rsp-zmp --timing optimal at V (40\n"
            "                  candidates, --quick %d), from its own start and from the\n"
            "                  next lower V's best shape, each followed by the full plan\n"
            "                  checked at 1 ms: the fastest one feasible and within V\n"
            "                  (else 0), never below the next lower V's plan;\n"
            "   sqrt trot      the sqrt timing rule (fitted to the paper's Fig. 7): the\n"
            "                  fastest L = 0.02..0.34 m (step 0.01 m, --quick 0.04 m)\n"
            "                  whose need is <= V;\n"
            "   paper's crawl  %.2f ft/min per rad/s x V (its robot, linear).\n"
            "  --amax: the joint acceleration limit of the crawl and the optimal trot\n"
            "  (rad/s^2, %g..%g or inf; default %g). The IK table is DIR/ik_family6.rspt.\n"
            "  Prints a row per V, the windows of V where each trot is faster than our\n"
            "  crawl (crossings interpolated between grid points where both are feasible)\n"
            "  and each gait's feasibility threshold (its first feasible grid V), next to\n"
            "  the paper's %.2f-%.2f rad/s. Writes DIR/fig12_speed_vs_limit.{csv,png}.\n"
            "  Exit status: 0 ok, 1 failure, 2 bad arguments.\n",
            RSP_IK_PAPER_8TH_FAMILY, CRAWL_H, EVALS_QUICK, PAPER_CRAWL_FTMIN, RSP_AMAX_MIN, RSP_AMAX_MAX,
            RSP_AMAX_DEFAULT, PAPER_WIN_LO, PAPER_WIN_HI);
}

typedef struct opts {
    const char *out, *tables;
    int quick;
    rsp_crawl_method_t method;
    rsp_crawl_cycle_t cycle;
    double a_max;
} opts_t;

/* The limits: sorted, the paper's window ends included. */
static int v_grid(int quick, double *V)
{
    static const double q[] = {1.0, 1.62, 2.5, 3.62, 5.0};
    if (quick) {
        memcpy(V, q, sizeof q);
        return 5;
    }
    int n = 0;
    for (int i = 0; i <= 18; i++, n++) {
        V[n] = 0.5 + 0.25 * i;
        if (V[n] < PAPER_WIN_LO && V[n] + 0.25 > PAPER_WIN_LO)
            V[++n] = PAPER_WIN_LO;
        else if (V[n] < PAPER_WIN_HI && V[n] + 0.25 > PAPER_WIN_HI)
            V[++n] = PAPER_WIN_HI;
    }
    return n;
}

static int parse(int argc, char **argv, opts_t *o)
{
    int took, have_method = 0;
    for (int i = 1; i < argc;) {
        const char *a = argv[i], *v;
        if (cli_is_flag(a, "--help") || cli_is_flag(a, "-h")) {
            usage(stdout);
            return -1;
        } else if ((took = figures_take_dir(PROG, argc, argv, &i, &o->out, &o->tables)) != 0) {
            if (took < 0)
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--crawl-method")) {
            if (cli_take_string(PROG, argc, argv, &i, &v))
                return CLI_EXIT_USAGE;
            if (rsp_crawl_method_from_name(v, &o->method)) {
                cli_error(PROG, "--crawl-method expects vi, gradient-vi, gradient-heuristic, polish or vi-polish, "
                                "got '%s'", v);
                return CLI_EXIT_USAGE;
            }
            have_method = 1;
        } else if (cli_is_flag(a, "--cycle")) {
            if (cli_take_string(PROG, argc, argv, &i, &v))
                return CLI_EXIT_USAGE;
            if (rsp_crawl_cycle_from_name(v, &o->cycle)) {
                cli_error(PROG, "--cycle expects moving or paper, got '%s'", v);
                return CLI_EXIT_USAGE;
            }
        } else if (cli_is_flag(a, "--amax")) {
            if (cli_take_limit_or_inf(PROG, argc, argv, &i, &o->a_max, RSP_AMAX_MIN, RSP_AMAX_MAX))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--quick")) {
            o->quick = 1;
            i++;
        } else {
            cli_error(PROG, "unknown argument '%s' (see --help)", a);
            return CLI_EXIT_USAGE;
        }
    }
    if (!have_method)
        o->method = o->quick ? RSP_CRAWL_VI : RSP_CRAWL_VI_POLISH;
    return 0;
}

typedef struct crawl_ctx {
    rsp_vi_table_t *T;
    rsp_crawl_planner_t *P;
    rsp_crawl_params_t cp;
    rsp_crawl_request_t rq;
} crawl_ctx_t;

/* The VI table and the planner; -1 after printing. */
static int crawl_open(const rsp_model_t *m, const opts_t *o, crawl_ctx_t *c)
{
    char prefix[4096], v[4200], p[4200];
    if (cli_vi_prefix(prefix, sizeof prefix, o->tables, RSP_IK_PAPER_8TH_FAMILY, CRAWL_H)) {
        cli_error(PROG, "--tables: path too long");
        return -1;
    }
    snprintf(v, sizeof v, "%s.value.rspt", prefix);
    snprintf(p, sizeof p, "%s.policy.rspt", prefix);
    rsp_err_t err;
    if (rsp_vi_table_open(m, v, p, &c->T, &err)) {
        cli_error(PROG, "%s\n  (build the tables with `make tables`)", err.message);
        return -1;
    }
    rsp_crawl_params_default(&c->cp);
    c->cp.swing.family = rsp_vi_table_family(c->T);
    c->cp.swing.step_height = rsp_vi_table_step_height(c->T);
    c->cp.swing.ground_z = rsp_vi_table_ground_z(c->T);
    rsp_crawl_request_default(&c->rq);
    c->rq.method = o->method;
    c->rq.cycle = o->cycle;
    c->rq.a_max = o->a_max;
    c->rq.step_length = NAN;
    c->rq.gradient.iterations = o->quick ? 10 : 300;
    c->rq.gradient.seed = 1;
    if (rsp_crawl_planner_create(m, 1 << 16, &c->P, &err)) {
        cli_error(PROG, "%s", err.message);
        return -1;
    }
    return 0;
}

/* The crawl at the row's limit (0 when no feasible cycle); -1 after printing. */
static int crawl_at(crawl_ctx_t *c, row_t *r)
{
    rsp_err_t err;
    rsp_crawl_result_t res;
    c->rq.v_max = r->v;
    const int rc = rsp_crawl_planner_run(c->P, c->T, &c->cp, &c->rq, &res, &err);
    r->crawl_mps = rc ? 0.0 : res.report.speed_mps;
    r->crawl_L = rc ? NAN : res.report.step_length;
    if (rc == RSP_EUNREACHABLE)
        fprintf(stderr, "%s: no crawl at %.2f rad/s: %s\n", PROG, r->v, err.message);
    else if (rc) {
        cli_error(PROG, "crawl at %.2f rad/s: %s", r->v, err.message);
        return -1;
    }
    return 0;
}

static int write_csv(const char *path, const row_t *R, int n)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return -1;
    fprintf(f, "v_limit_rad_s,crawl_speed_mps,crawl_speed_ftmin,crawl_step_length_m,optimal_speed_mps,"
               "optimal_speed_ftmin,optimal_step_length_m,optimal_nominal_t_swing_s,optimal_nominal_t_transfer_s,"
               "optimal_lift_share,optimal_timed_at_rad_s,sqrt_speed_mps,sqrt_speed_ftmin,sqrt_step_length_m,"
               "paper_crawl_speed_mps,paper_crawl_speed_ftmin\n");
    for (int i = 0; i < n; i++) {
        const row_t *r = &R[i];
        const optimal_point_t *p = &r->opt;
        fprintf(f, "%.2f,%.8f,%.6f,", r->v, r->crawl_mps, r->crawl_mps * RSP_FTMIN_PER_MPS);
        if (r->crawl_mps > 0)
            fprintf(f, "%.3f", r->crawl_L);
        fprintf(f, ",%.8f,%.6f,", p->speed_mps, p->speed_mps * RSP_FTMIN_PER_MPS);
        if (p->ok)
            fprintf(f, "%.3f,%.3f,%.3f,%.3f,%.2f", p->step_length, p->timing.t_swing, p->timing.t_transfer,
                    p->timing.lift_share, p->v_timed);
        else
            fputs(",,,,", f);
        fprintf(f, ",%.8f,%.6f,", r->sqrt_mps, r->sqrt_mps * RSP_FTMIN_PER_MPS);
        if (r->sqrt_mps > 0)
            fprintf(f, "%.3f", r->sqrt_L);
        const double pc = PAPER_CRAWL_FTMIN * r->v;
        fprintf(f, ",%.8f,%.6f\n", pc / RSP_FTMIN_PER_MPS, pc);
    }
    return fclose(f) != 0 ? -1 : 0;
}

static int write_png(const char *out, const char *csv, const double (*win)[2], int nw, double a_max)
{
    char png[4200], gp[4200], amax[64] = "no acceleration limit";
    if (isfinite(a_max))
        snprintf(amax, sizeof amax, "acceleration limit %g rad/s^2", a_max);
    snprintf(png, sizeof png, "%s/fig12_speed_vs_limit.png", out);
    snprintf(gp, sizeof gp, "%s/fig12_speed_vs_limit.gp", out);
    FILE *f = fopen(gp, "w");
    if (!f)
        return -1;
    fprintf(f,
            "set terminal pngcairo size 1000,650 font 'Sans,11'\nset output '%s'\nset datafile separator ','\n"
            "set title 'Gait speed vs joint speed limit, each gait planned at each limit, %s "
            "(Ha and Byl Fig. 12, our model)'\n"
            "set xlabel 'joint speed limit V (rad/s)'\nset ylabel 'gait speed (ft/min)'\n"
            "set y2label 'gait speed (m/s)'\nset y2tics 0.05 format '%%.2f'\nset ytics nomirror\n"
            "set link y2 via y*0.3048/60 inverse y*60/0.3048\n"
            "set grid\nset key outside below\nset yrange [0:*]\n",
            png, amax);
    for (int w = 0; w < nw; w++)
        fprintf(f, "set object %d rect from %.4f, graph 0 to %.4f, graph 1 behind fc rgb '#a8dba8' fs solid 0.5 "
                   "noborder\n",
                w + 1, win[w][0], win[w][1]);
    fprintf(f,
            "set arrow 1 from %.2f, graph 0 to %.2f, graph 1 nohead dt 2 lw 2 lc rgb 'gray30'\n"
            "set arrow 2 from %.2f, graph 0 to %.2f, graph 1 nohead dt 2 lw 2 lc rgb 'gray30'\n"
            "set label 1 \"paper's window\\n%.2f-%.2f rad/s\" at %.3f, graph 0.93 center textcolor rgb 'gray30'\n",
            PAPER_WIN_LO, PAPER_WIN_LO, PAPER_WIN_HI, PAPER_WIN_HI, PAPER_WIN_LO, PAPER_WIN_HI,
            0.5 * (PAPER_WIN_LO + PAPER_WIN_HI));
    fprintf(f,
            "plot '%s' using 1:($2 > 0 ? $3 : 1/0) with linespoints lw 3 pt 7 lc rgb 'navy' title "
            "'crawl, planned at each limit', \\\n"
            "     '' using 1:($5 > 0 ? $6 : 1/0) with linespoints lw 3 pt 5 lc rgb 'dark-red' title "
            "'two-at-a-time, optimal timing (shape searched at each limit)', \\\n"
            "     '' using 1:($12 > 0 ? $13 : 1/0) with linespoints lw 2 pt 9 dt 4 lc rgb 'orange-red' title "
            "'two-at-a-time, sqrt timing rule (the paper-style timing)', \\\n"
            "     '' using 1:16 with lines lw 2 dt 2 lc rgb 'gray50' title \"paper's crawl, %.2f ft/min per rad/s "
            "(linear)\", \\\n"
            "     NaN with lines dt 2 lw 2 lc rgb 'gray30' title \"paper's window (%.2f-%.2f rad/s)\"%s\n",
            csv, PAPER_CRAWL_FTMIN, PAPER_WIN_LO, PAPER_WIN_HI,
            nw > 0 ? ", \\\n     NaN with filledcurves y1=0 fc rgb '#a8dba8' fs solid 0.5 title "
                     "'ours: the optimal two-at-a-time gait faster than our crawl'"
                   : "");
    if (fclose(f) != 0)
        return -1;
    return plot_run_gnuplot(PROG, gp);
}

/* The sqrt rule's sweep of the step lengths sq->L (into sq->pts). */
typedef struct sqrt_sweep {
    rsp_zmp_plan_t *plan;
    const rsp_zmp_gait_params_t *P;
    const double *L;
    int n;
    rsp_zmp_sweep_point_t *pts;
} sqrt_sweep_t;

/* Every gait at every limit (the VI table opened first: a missing one fails
 * before any planning); -1 after printing. */
static int plan_rows(const rsp_model_t *m, const rsp_ik_table_t *T, const opts_t *o, row_t *R, int n,
                     const sqrt_sweep_t *sq)
{
    crawl_ctx_t c;
    memset(&c, 0, sizeof c);
    optimal_trot_t ot;
    memset(&ot, 0, sizeof ot);
    rsp_err_t err;
    int status = crawl_open(m, o, &c);
    if (!status && optimal_trot_create(m, T, o->a_max, o->quick ? EVALS_QUICK : 40, &ot, &err)) {
        cli_error(PROG, "%s", err.message);
        status = -1;
    }
    if (!status)
        status = zmp_sweep(PROG, sq->plan, sq->P, sq->L, sq->n, sq->pts);
    for (int i = 0; i < n && !status; i++) {
        const double t0 = rsp_clock_s();
        if ((status = crawl_at(&c, &R[i])))
            break;
        const double t1 = rsp_clock_s();
        if (optimal_trot_at(&ot, R[i].v, i ? &R[i - 1].opt : NULL, &R[i].opt, &err)) {
            cli_error(PROG, "optimal two-at-a-time gait at %.2f rad/s: %s", R[i].v, err.message);
            status = -1;
        }
        const int b = rsp_zmp_best_at_limit(sq->pts, sq->n, R[i].v);
        R[i].sqrt_mps = b < 0 ? 0.0 : sq->pts[b].speed_mps;
        R[i].sqrt_L = b < 0 ? NAN : sq->pts[b].step_length;
        fprintf(stderr, "%s: V %.2f rad/s: crawl %.2f ft/min (%.1f s), optimal trot %.2f ft/min (%d candidates, "
                        "%.1f s)%s%s\n",
                PROG, R[i].v, R[i].crawl_mps * RSP_FTMIN_PER_MPS, t1 - t0, R[i].opt.speed_mps * RSP_FTMIN_PER_MPS,
                R[i].opt.evals, rsp_clock_s() - t1, R[i].opt.ok ? "" : ": ", R[i].opt.reason);
    }
    optimal_trot_destroy(&ot);
    rsp_crawl_planner_destroy(c.P);
    rsp_vi_table_close(c.T);
    return status;
}

static void print_header(const opts_t *o, const rsp_zmp_gait_params_t *P, const double *L, int np, double step)
{
    char desc[256], amax[64] = "no acceleration limit (a_max inf)";
    rsp_zmp_timing_describe(&P->timing, desc, sizeof desc);
    if (isfinite(o->a_max))
        snprintf(amax, sizeof amax, "a_max %g rad/s^2", o->a_max);
    printf("Fig. 12 on our model (Ha and Byl sec. III.D): gait speed vs joint speed limit, every gait planned at "
           "each limit; %s\n",
           amax);
    printf("crawl: %s, family %d, H %.2f m, %s cycle, the VI table's fastest step length, timed at V and a_max "
           "with the true ZMP\n",
           rsp_crawl_method_name(o->method), RSP_IK_PAPER_8TH_FAMILY, CRAWL_H,
           o->cycle == RSP_CRAWL_CYCLE_MOVING ? "the moving-body" : "the paper's");
    printf("optimal trot: shape searches of %d candidates at most (from their start, and from the next lower limit's "
           "best), each shape's full plan checked at 1 ms, family %d\n",
           o->quick ? EVALS_QUICK : 40, P->legs.family);
    printf("sqrt trot: %s; L %.2f..%.2f m step %.2f m, the fastest with need <= V\n", desc, L[0], L[np - 1], step);
    printf("paper's crawl: %.2f ft/min per rad/s x V (its robot, linear in V)\n", PAPER_CRAWL_FTMIN);
}

int figures_compare(int argc, char **argv)
{
    opts_t o = {NULL, NULL, 0, RSP_CRAWL_VI_POLISH, RSP_CRAWL_CYCLE_MOVING, RSP_AMAX_DEFAULT};
    int rc = parse(argc, argv, &o);
    if (rc)
        return rc < 0 ? 0 : rc;
    if ((rc = figures_out_ready(PROG, o.out)) != 0)
        return rc;
    char tdir[4096];
    o.tables = cli_tables_dir(o.tables, tdir, sizeof tdir);
    const double t0 = rsp_clock_s();
    double L[ZMP_GRID_MAX], step;
    const int np = zmp_grid(o.quick, L, &step);
    rsp_zmp_gait_params_t P;
    zmp_base_params(&P, RSP_ZMP_TIMING_SQRT);
    rsp_err_t err;
    int cap = 0;
    if (zmp_capacity(&P, L, np, &cap, &err)) {
        cli_error(PROG, "%s", err.message);
        return 1;
    }
    rsp_model_t *m = cli_default_model(PROG);
    if (!m)
        return 1;
    rsp_ik_table_t *T = zmp_open_table(PROG, m, o.tables, P.legs.family);
    rsp_zmp_plan_t *plan = NULL;
    int status = T ? 0 : 1;
    if (!status && rsp_zmp_plan_create(m, T, cap, &plan, &err)) {
        cli_error(PROG, "%s", err.message);
        status = 1;
    }
    static rsp_zmp_sweep_point_t pts[ZMP_GRID_MAX];
    static row_t R[NV_MAX];
    double V[NV_MAX], wo[MAX_WIN][2], ws[MAX_WIN][2];
    const int n = v_grid(o.quick, V);
    for (int i = 0; i < n; i++)
        R[i].v = V[i];
    const sqrt_sweep_t sq = {plan, &P, L, np, pts};
    if (!status && plan_rows(m, T, &o, R, n, &sq))
        status = 1;
    char csv[4200];
    snprintf(csv, sizeof csv, "%s/fig12_speed_vs_limit.csv", o.out);
    const int nwo = status ? 0 : compare_windows(R, n, 0, wo),
              nws = status ? 0 : compare_windows(R, n, 1, ws);
    if (!status && write_csv(csv, R, n)) {
        cli_error(PROG, "cannot write %s", csv);
        status = 1;
    }
    if (!status && write_png(o.out, csv, (const double(*)[2])wo, nwo, o.a_max))
        status = 1;
    if (!status) {
        print_header(&o, &P, L, np, step);
        compare_print(R, n, pts, np, (const double(*)[2])wo, nwo, (const double(*)[2])ws, nws);
        printf("wrote %s/fig12_speed_vs_limit.{csv,png} in %.1f s\n", o.out, rsp_clock_s() - t0);
    }
    rsp_zmp_plan_destroy(plan);
    rsp_ik_table_close(T);
    rsp_model_destroy(m);
    return status;
}
