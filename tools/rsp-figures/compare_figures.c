/* rsp-figures compare: the paper's Fig. 12 (gait speed vs joint-velocity
 * limit, the two-at-a-time gait against the crawl, Ha & Byl sec. III.D) on
 * our model, as CSV and a PNG drawn by gnuplot.
 *
 * Two-at-a-time: the sqrt-rule need sweep of `rsp-figures zmp`; at a limit V
 * its speed is that of the fastest feasible step length whose need is at most
 * V (rsp_zmp_best_at_limit). Crawl: linear in V (the paper's assumption),
 * from our best crawl at 1 rad/s (the polish method at L 0.52 m, family 3,
 * H 6 cm, 300 gradient iterations, seed 1: docs/crawl.md's 15.69 ft/min), or
 * a given slope. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli_args.h"
#include "commands.h"
#include "plot.h"
#include "rsp/rsp_crawl_planner.h"
#include "rsp/rsp_ik.h"
#include "vi_paths.h"
#include "zmp_common.h"

static const char *PROG = "rsp-figures compare";

#define V_LO 0.5
#define V_HI 8.0
#define V_STEP 0.01
#define V_MAX_N 1024
#define MAX_WINDOWS 64
#define PAPER_WIN_LO 1.62 /* rad/s, sec. III.D */
#define PAPER_WIN_HI 3.62
#define PAPER_CRAWL_FTMIN 15.04 /* the paper's best crawl at 1 rad/s, its robot */
/* The re-timed two-at-a-time curve: the SQRT rule's time constant c is not a
 * property of the robot, so at each limit the fastest (L, c) pair whose need
 * is within it is taken, c from this list and the calibrated default. */
static const double RETIME_C[] = {0.5, 0.75, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0};
#define RETIME_NC ((int)(sizeof RETIME_C / sizeof RETIME_C[0]))
#define RETIME_MAX (ZMP_GRID_MAX * (RETIME_NC + 1))
#define CRAWL_L 0.52            /* m, our fastest polished crawl (docs/crawl.md) */
#define CRAWL_H 0.06

static void usage(FILE *o)
{
    fprintf(o,
            "usage: rsp-figures compare --out DIR [--tables DIR] [--quick]\n"
            "                           [--crawl-ftmin-per-rad-s S | --crawl-method M] [--no-retime]\n"
            "  Fig. 12: gait speed vs joint-velocity limit V = %.1f..%.1f rad/s (step %.2f)\n"
            "  for the two-at-a-time gait (sqrt timing rule, the fastest feasible step\n"
            "  length L = 0.02..0.34 m, step 0.01 m, --quick 0.04 m, whose need is <= V)\n"
            "  and the crawl, linear in V (the paper's assumption). The crawl's slope is\n"
            "  our best crawl at 1 rad/s, planned here: method M (polish, default, or\n"
            "  vi-polish) at L %.2f m, family %d, H %.2f m from DIR/vi_family3_h060.* of\n"
            "  --tables (default tables/default; the IK table ik_family6.rspt comes from\n"
            "  there too), 300 gradient iterations (--quick: 10), seed 1; or S ft/min per\n"
            "  rad/s given with --crawl-ftmin-per-rad-s (no crawl planning). Prints the\n"
            "  two-at-a-time feasibility threshold and the windows of V where it is faster,\n"
            "  next to the paper's %.2f-%.2f rad/s. Also a re-timed two-at-a-time curve\n"
            "  (--no-retime skips it): at each V the fastest pair of L (every other grid\n"
            "  length) and time constant c in 0.5..3 s/sqrt(m) or the default whose need\n"
            "  is <= V, since c is a choice, not a property of the robot.\n"
            "  Writes DIR/fig12_speed_vs_limit.{csv,png}.\n"
            "  Exit status: 0 ok, 1 failure, 2 bad arguments.\n",
            V_LO, V_HI, V_STEP, CRAWL_L, RSP_IK_PAPER_8TH_FAMILY, CRAWL_H, PAPER_WIN_LO, PAPER_WIN_HI);
}

/* Our best crawl at 1 rad/s (m/s), its report in *rep; -1 after printing. */
static int crawl_at_1(const rsp_model_t *m, const char *tables, rsp_crawl_method_t method, int iterations,
                      rsp_crawl_report_t *rep, double *seconds)
{
    char prefix[4096], v[4200], p[4200];
    if (cli_vi_prefix(prefix, sizeof prefix, tables, RSP_IK_PAPER_8TH_FAMILY, CRAWL_H)) {
        cli_error(PROG, "--tables: path too long");
        return -1;
    }
    snprintf(v, sizeof v, "%s.value.rspt", prefix);
    snprintf(p, sizeof p, "%s.policy.rspt", prefix);
    rsp_err_t err;
    rsp_vi_table_t *T = NULL;
    if (rsp_vi_table_open(m, v, p, &T, &err)) {
        cli_error(PROG, "%s\n  (build the tables with `make tables`, or give the crawl's slope with "
                        "--crawl-ftmin-per-rad-s)",
                  err.message);
        return -1;
    }
    rsp_crawl_params_t cp;
    rsp_crawl_params_default(&cp);
    cp.swing.family = rsp_vi_table_family(T);
    cp.swing.step_height = rsp_vi_table_step_height(T);
    cp.swing.ground_z = rsp_vi_table_ground_z(T);
    rsp_crawl_request_t rq;
    rsp_crawl_request_default(&rq);
    rq.method = method;
    rq.v_max = 1.0;
    rq.step_length = CRAWL_L;
    rq.gradient.iterations = iterations;
    rq.gradient.seed = 1;
    rsp_crawl_planner_t *P = NULL;
    rsp_crawl_result_t res;
    int rc = rsp_crawl_planner_create(m, 1 << 16, &P, &err);
    if (!rc)
        rc = rsp_crawl_planner_run(P, T, &cp, &rq, &res, &err);
    if (rc)
        cli_error(PROG, "crawl (%s at L %.2f m, 1 rad/s): %s", rsp_crawl_method_name(method), CRAWL_L, err.message);
    else {
        *rep = res.report;
        *seconds = res.seconds;
    }
    rsp_crawl_planner_destroy(P);
    rsp_vi_table_close(T);
    return rc ? -1 : 0;
}

static int write_csv(const char *path, const double *V, int m, const double *zmp, const int *best,
                     const rsp_zmp_sweep_point_t *pts, const double *crawl, const double *re, const int *rbest,
                     const rsp_zmp_sweep_point_t *rpts, const double *rc)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return -1;
    fprintf(f, "v_limit_rad_s,zmp_speed_mps,zmp_speed_ftmin,zmp_step_length_m,crawl_speed_mps,crawl_speed_ftmin,"
               "zmp_retimed_speed_mps,zmp_retimed_speed_ftmin,zmp_retimed_step_length_m,zmp_retimed_c\n");
    for (int i = 0; i < m; i++) {
        fprintf(f, "%.2f,%.10f,%.8f,", V[i], zmp[i], zmp[i] * RSP_FTMIN_PER_MPS);
        if (best[i] >= 0)
            fprintf(f, "%.3f", pts[best[i]].step_length);
        fprintf(f, ",%.12f,%.10f,", crawl[i], crawl[i] * RSP_FTMIN_PER_MPS);
        if (re) {
            fprintf(f, "%.10f,%.8f,", re[i], re[i] * RSP_FTMIN_PER_MPS);
            if (rbest[i] >= 0)
                fprintf(f, "%.3f,%.4f", rpts[rbest[i]].step_length, rc[rbest[i]]);
            else
                fputc(',', f);
        } else {
            fputs(",,,", f);
        }
        fputc('\n', f);
    }
    return fclose(f) != 0 ? -1 : 0;
}

static int write_png(const char *out, const char *csv, const double (*win)[2], int nw, double threshold,
                     const char *crawl_title, int retimed)
{
    char png[4200], gp[4200];
    snprintf(png, sizeof png, "%s/fig12_speed_vs_limit.png", out);
    snprintf(gp, sizeof gp, "%s/fig12_speed_vs_limit.gp", out);
    FILE *f = fopen(gp, "w");
    if (!f)
        return -1;
    fprintf(f,
            "set terminal pngcairo size 1000,650 font 'Sans,11'\n"
            "set output '%s'\n"
            "set datafile separator ','\n"
            "set title 'Gait speed vs joint velocity limit: two-at-a-time (ZMP) vs crawl (Ha and Byl Fig. 12, "
            "our model)'\n"
            "set xlabel 'joint velocity limit (rad/s)'\n"
            "set ylabel 'gait speed (ft/min)'\n"
            "set y2label 'gait speed (m/s)'\nset y2tics 0.1 format '%%.1f'\nset ytics nomirror\n"
            "set link y2 via y*0.3048/60 inverse y*60/0.3048\n"
            "set grid\nset key outside below\n"
            "set xrange [%.1f:%.1f]\nset yrange [0:*]\n",
            png, V_LO, V_HI);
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
    char thr[200] = "";
    if (isfinite(threshold)) {
        fprintf(f, "set arrow 3 from %.4f, graph 0 to %.4f, graph 1 nohead dt 3 lw 2 lc rgb 'dark-red'\n", threshold,
                threshold);
        snprintf(thr, sizeof thr,
                 ", \\\n     NaN with lines dt 3 lw 2 lc rgb 'dark-red' title 'two-at-a-time feasible from %.3f "
                 "rad/s (its minimum need)'",
                 threshold);
    }
    fprintf(f,
            "plot '%s' using 1:($2 > 0 ? $3 : 1/0) with lines lw 3 lc rgb 'dark-red' title "
            "'two-at-a-time (ZMP, sqrt timing rule): fastest feasible step length', \\\n"
            "     '' using 1:6 with lines lw 3 lc rgb 'navy' title '%s', \\\n%s"
            "     NaN with lines dt 2 lw 2 lc rgb 'gray30' title \"paper's window where two-at-a-time is faster "
            "(%.2f-%.2f rad/s)\"%s%s\n",
            csv, crawl_title,
            retimed ? "     '' using 1:($7 > 0 ? $8 : 1/0) with lines lw 2 dt 4 lc rgb 'orange-red' title "
                      "'two-at-a-time re-timed: fastest (L, c) with need <= V', \\\n"
                    : "",
            PAPER_WIN_LO, PAPER_WIN_HI, thr,
            nw > 0 ? ", \\\n     NaN with filledcurves y1=0 fc rgb '#a8dba8' fs solid 0.5 title "
                     "'ours: two-at-a-time faster'"
                   : "");
    if (fclose(f) != 0)
        return -1;
    return plot_run_gnuplot(PROG, gp);
}

int figures_compare(int argc, char **argv)
{
    const char *out = NULL, *tables = "tables/default";
    int quick = 0, have_slope = 0;
    double slope_ftmin = NAN;
    rsp_crawl_method_t method = RSP_CRAWL_POLISH;
    int have_method = 0, retime = 1;
    int took;
    for (int i = 1; i < argc;) {
        const char *a = argv[i];
        if (cli_is_flag(a, "--help") || cli_is_flag(a, "-h")) {
            usage(stdout);
            return 0;
        } else if ((took = figures_take_dir(PROG, argc, argv, &i, &out, &tables)) != 0) {
            if (took < 0)
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--crawl-ftmin-per-rad-s")) {
            if (cli_take_double(PROG, argc, argv, &i, &slope_ftmin))
                return CLI_EXIT_USAGE;
            if (!(slope_ftmin > 0.0 && slope_ftmin <= 1000.0)) {
                cli_error(PROG, "--crawl-ftmin-per-rad-s expects (0, 1000] ft/min per rad/s, got %g", slope_ftmin);
                return CLI_EXIT_USAGE;
            }
            have_slope = 1;
        } else if (cli_is_flag(a, "--crawl-method")) {
            const char *v;
            if (cli_take_string(PROG, argc, argv, &i, &v))
                return CLI_EXIT_USAGE;
            if (rsp_crawl_method_from_name(v, &method) ||
                (method != RSP_CRAWL_POLISH && method != RSP_CRAWL_VI_POLISH)) {
                cli_error(PROG, "--crawl-method expects polish or vi-polish, got '%s'", v);
                return CLI_EXIT_USAGE;
            }
            have_method = 1;
        } else if (cli_is_flag(a, "--quick")) {
            quick = 1;
            i++;
        } else if (cli_is_flag(a, "--no-retime")) {
            retime = 0;
            i++;
        } else {
            cli_error(PROG, "unknown argument '%s' (see --help)", a);
            return CLI_EXIT_USAGE;
        }
    }
    if (have_slope && have_method) {
        cli_error(PROG, "--crawl-method plans the crawl, --crawl-ftmin-per-rad-s replaces it: give one");
        return CLI_EXIT_USAGE;
    }
    if ((took = figures_out_ready(PROG, out)) != 0)
        return took;
    double L[ZMP_GRID_MAX], step;
    const int n = zmp_grid(quick, L, &step);
    rsp_zmp_gait_params_t P;
    zmp_base_params(&P, RSP_ZMP_TIMING_SQRT);
    char desc[256];
    rsp_zmp_timing_describe(&P.timing, desc, sizeof desc);
    rsp_err_t err;
    int cap = 0;
    if (zmp_capacity(&P, L, n, &cap, &err)) {
        cli_error(PROG, "%s", err.message);
        return 1;
    }
    rsp_model_t *m = cli_default_model(PROG);
    if (!m)
        return 1;
    int status = 0;
    /* The crawl's slope first: a missing VI table fails before the sweep. */
    char crawl_src[512], crawl_title[256];
    const int iterations = quick ? 10 : 300;
    if (have_slope) {
        snprintf(crawl_src, sizeof crawl_src,
                 "given: --crawl-ftmin-per-rad-s %.4g (no crawl planned), linear in the limit", slope_ftmin);
        snprintf(crawl_title, sizeof crawl_title, "crawl: %.2f ft/min per rad/s (given), linear in the limit",
                 slope_ftmin);
    } else {
        rsp_crawl_report_t rep;
        double secs = 0.0;
        if (crawl_at_1(m, tables, method, iterations, &rep, &secs))
            status = 1;
        else {
            slope_ftmin = rep.speed_ftmin;
            snprintf(crawl_src, sizeof crawl_src,
                     "computed: %s crawl at 1 rad/s, family %d, H %.2f m, L %.2f m%s: %.2f ft/min (%.4f m/s), "
                     "cycle %.3f s, planned in %.1f s; scaled linearly with the limit (the paper's assumption)",
                     rsp_crawl_method_name(method), RSP_IK_PAPER_8TH_FAMILY, CRAWL_H, rep.step_length,
                     method == RSP_CRAWL_POLISH ? (quick ? ", 10 gradient iterations (quick), seed 1"
                                                         : ", 300 gradient iterations, seed 1")
                                                : "",
                     rep.speed_ftmin, rep.speed_mps, rep.cycle_time, secs);
            snprintf(crawl_title, sizeof crawl_title,
                     "crawl (%s, L %.2f m): %.2f ft/min at 1 rad/s, linear in the limit",
                     rsp_crawl_method_name(method), rep.step_length, rep.speed_ftmin);
            fprintf(stderr, "%s: crawl at 1 rad/s: %.2f ft/min (%.1f s)\n", PROG, rep.speed_ftmin, secs);
        }
    }
    rsp_ik_table_t *T = status ? NULL : zmp_open_table(PROG, m, tables, P.legs.family);
    rsp_zmp_plan_t *plan = NULL;
    if (!status && !T)
        status = 1;
    if (!status && rsp_zmp_plan_create(m, T, cap, &plan, &err)) {
        cli_error(PROG, "%s", err.message);
        status = 1;
    }
    static rsp_zmp_sweep_point_t pts[ZMP_GRID_MAX];
    if (!status && zmp_sweep(PROG, plan, &P, L, n, pts))
        status = 1;
    /* the re-timed set: every other grid length at each c, plus the sweep */
    static rsp_zmp_sweep_point_t rpts[RETIME_MAX];
    static double rc_of[RETIME_MAX];
    int nr = 0;
    if (!status && retime) {
        double Lr[ZMP_GRID_MAX];
        int nl = 0;
        for (int k = 0; k < n; k += 2)
            Lr[nl++] = L[k];
        for (int ci = 0; ci < RETIME_NC && !status; ci++) {
            rsp_zmp_gait_params_t Q = P;
            Q.timing.c = RETIME_C[ci];
            fprintf(stderr, "%s: re-timed sweep c = %.2f s/sqrt(m)\n", PROG, RETIME_C[ci]);
            if (zmp_sweep(PROG, plan, &Q, Lr, nl, rpts + nr))
                status = 1;
            for (int k = 0; k < nl; k++)
                rc_of[nr + k] = RETIME_C[ci];
            nr += nl;
        }
        for (int k = 0; k < n; k++) {
            rpts[nr] = pts[k];
            rc_of[nr++] = P.timing.c;
        }
    }
    static double re[V_MAX_N], rcrawl[V_MAX_N];
    static int rbest[V_MAX_N];
    double rwin[MAX_WINDOWS][2];
    int nrw = 0;
    static double V[V_MAX_N], zmp[V_MAX_N], crawl[V_MAX_N];
    static int best[V_MAX_N];
    double win[MAX_WINDOWS][2];
    const int nv = (int)lround((V_HI - V_LO) / V_STEP) + 1;
    int nw = 0;
    const double slope_mps = slope_ftmin / RSP_FTMIN_PER_MPS;
    const int kmin = status ? -1 : rsp_zmp_min_need(pts, n);
    const double threshold = kmin < 0 ? NAN : pts[kmin].need;
    if (!status) {
        for (int i = 0; i < nv; i++) {
            V[i] = V_LO + V_STEP * i;
            best[i] = rsp_zmp_best_at_limit(pts, n, V[i]);
        }
        nw = rsp_zmp_compare(pts, n, slope_mps, V, nv, zmp, crawl, win, MAX_WINDOWS);
        if (nr) {
            nrw = rsp_zmp_compare(rpts, nr, slope_mps, V, nv, re, rcrawl, rwin, MAX_WINDOWS);
            for (int i = 0; i < nv; i++)
                rbest[i] = rsp_zmp_best_at_limit(rpts, nr, V[i]);
        }
        char csv[4200];
        snprintf(csv, sizeof csv, "%s/fig12_speed_vs_limit.csv", out);
        if (write_csv(csv, V, nv, zmp, best, pts, crawl, nr ? re : NULL, rbest, rpts, rc_of)) {
            cli_error(PROG, "cannot write %s", csv);
            status = 1;
        } else if (write_png(out, csv, (const double(*)[2])win, nw, threshold, crawl_title, nr > 0))
            status = 1;
    }
    if (!status) {
        printf("Fig. 12, two-at-a-time vs crawl on our model: limits %.1f..%.1f rad/s step %.2f\n", V_LO, V_HI,
               V_STEP);
        printf("two-at-a-time: %s; family %d; L %.2f..%.2f m step %.2f m; speed at V = that of the fastest "
               "feasible L with need <= V\n",
               desc, P.legs.family, L[0], L[n - 1], step);
        printf("crawl: %s\n", crawl_src);
        printf("       paper's crawl: %.2f ft/min at 1 rad/s (its robot), also scaled linearly\n", PAPER_CRAWL_FTMIN);
        if (kmin < 0)
            printf("feasibility threshold: none, no step length is feasible (L %.2f m: %s)\n", L[0], pts[0].reason);
        else {
            int first = -1;
            for (int i = 0; i < nv && first < 0; i++)
                if (best[i] >= 0)
                    first = i;
            printf("feasibility threshold of the two-at-a-time gait: %.3f rad/s (its minimum need, at L %.2f m; "
                   "first grid limit with a feasible L: %.2f rad/s); paper %.1f rad/s\n",
                   threshold, pts[kmin].step_length, first < 0 ? NAN : V[first], ZMP_PAPER_MIN_NEED);
        }
        /* The largest ratio two-at-a-time / crawl over the grid. */
        int imax = -1;
        double rmax = 0.0;
        for (int i = 0; i < nv; i++)
            if (crawl[i] > 0.0 && zmp[i] / crawl[i] > rmax) {
                rmax = zmp[i] / crawl[i];
                imax = i;
            }
        if (nw == 0)
            printf("windows where the two-at-a-time gait is faster: none: the two-at-a-time gait is slower than the "
                   "crawl at every limit in [%.1f, %.0f] rad/s (paper: %.2f to %.2f rad/s)\n",
                   V_LO, V_HI, PAPER_WIN_LO, PAPER_WIN_HI);
        else {
            printf("windows where the two-at-a-time gait is faster (paper: %.2f to %.2f rad/s):", PAPER_WIN_LO,
                   PAPER_WIN_HI);
            for (int w = 0; w < nw; w++)
                printf("%s %.3f to %.3f rad/s", w ? "," : "", win[w][0], win[w][1]);
            printf("%s\n", nw == MAX_WINDOWS ? " (the first ones only)" : "");
        }
        if (imax >= 0)
            printf("largest ratio two-at-a-time / crawl: %.3f at %.2f rad/s (%.2f vs %.2f ft/min, %.4f vs %.4f m/s, "
                   "L %.2f m)\n",
                   rmax, V[imax], zmp[imax] * RSP_FTMIN_PER_MPS, crawl[imax] * RSP_FTMIN_PER_MPS, zmp[imax],
                   crawl[imax], pts[best[imax]].step_length);
        else
            printf("largest ratio two-at-a-time / crawl: 0 (no step length feasible at any limit up to %.0f rad/s)\n",
                   V_HI);
        static const double show[] = {1.0, 1.1, 1.62, 2.0, 3.0, 3.62, 5.0, 8.0};
        printf("   V rad/s | two-at-a-time ft/min (m/s)   L m | crawl ft/min (m/s)\n");
        for (size_t s = 0; s < sizeof show / sizeof show[0]; s++) {
            const int i = (int)lround((show[s] - V_LO) / V_STEP);
            if (i < 0 || i >= nv)
                continue;
            char Ls[16] = "   -";
            if (best[i] >= 0)
                snprintf(Ls, sizeof Ls, "%.2f", pts[best[i]].step_length);
            printf("   %7.2f | %8.2f (%.4f)          %s | %6.2f (%.4f)\n", V[i], zmp[i] * RSP_FTMIN_PER_MPS, zmp[i],
                   Ls, crawl[i] * RSP_FTMIN_PER_MPS, crawl[i]);
        }
        int kf = -1; /* the longest feasible step length */
        for (int k = 0; k < n; k++)
            if (pts[k].feasible)
                kf = k;
        if (kf >= 0 && best[nv - 1] == kf) {
            /* the reason's first clause ("FR foot outside the IK table's reach at t = ... s") */
            const char *why = kf == n - 1 ? "the end of the grid" : pts[kf + 1].reason;
            const int wl = (int)strcspn(why, ":");
            printf("note: from %.2f rad/s on the fastest feasible step length is the longest feasible one, L %.2f m "
                   "(L %.2f m: %.*s), so the two-at-a-time speed stays at %.2f ft/min above it\n",
                   pts[kf].need, pts[kf].step_length, kf == n - 1 ? pts[kf].step_length : pts[kf + 1].step_length,
                   wl, why, pts[kf].speed_mps * RSP_FTMIN_PER_MPS);
        }
        if (nr) {
            printf("re-timed two-at-a-time (the fastest (L, c), c in 0.5..3 s/sqrt(m) or %.3f, with need <= V):\n",
                   P.timing.c);
            if (nrw == 0)
                printf("  windows where it is faster than the crawl: none in [%.1f, %.0f] rad/s\n", V_LO, V_HI);
            else {
                printf("  windows where it is faster than the crawl:");
                for (int w = 0; w < nrw; w++)
                    printf("%s %.3f to %.3f rad/s", w ? "," : "", rwin[w][0], rwin[w][1]);
                printf("\n");
            }
            int imr = -1;
            double rr = 0.0;
            for (int i = 0; i < nv; i++)
                if (rcrawl[i] > 0.0 && re[i] / rcrawl[i] > rr) {
                    rr = re[i] / rcrawl[i];
                    imr = i;
                }
            static const double show2[] = {1.1, 1.62, 2.0, 3.0, 3.62, 5.0, 8.0};
            for (size_t q = 0; q < sizeof show2 / sizeof show2[0]; q++) {
                const int i = (int)lround((show2[q] - V_LO) / V_STEP);
                if (i < 0 || i >= nv || rbest[i] < 0)
                    continue;
                printf("   %7.2f | %8.2f (%.4f)   L %.2f m, c %.2f | crawl %6.2f\n", V[i], re[i] * RSP_FTMIN_PER_MPS,
                       re[i], rpts[rbest[i]].step_length, rc_of[rbest[i]], rcrawl[i] * RSP_FTMIN_PER_MPS);
            }
            if (imr >= 0)
                printf("  largest ratio re-timed / crawl: %.3f at %.2f rad/s\n", rr, V[imr]);
        }
        printf("wrote %s/fig12_speed_vs_limit.{csv,png}\n", out);
    }
    rsp_zmp_plan_destroy(plan);
    rsp_ik_table_close(T);
    rsp_model_destroy(m);
    return status;
}
