/* rsp-figures crawl: the paper's Fig. 8 (crawl gait speed vs step length for
 * two IK families x two step heights) and its table of methods (sec. III.B-C)
 * on our model, as CSV, a markdown table and PNGs drawn by gnuplot. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli_args.h"
#include "commands.h"
#include "plot.h"
#include "rsp/rsp_crawl_planner.h"
#include "rsp/rsp_ik.h"
#include "vi_paths.h"

static const char *PROG = "rsp-figures crawl";

static void usage(FILE *o)
{
    fprintf(o,
            "usage: rsp-figures crawl --out DIR [--tables DIR] [--vmax V] [--iterations N]\n"
            "                         [--seed S] [--quick]\n"
            "  Fig. 8: crawl gait speed vs step length for IK families 3 and 6 (the paper's\n"
            "  8th and 3rd) at step heights 6 and 10 cm (VI policy paths evaluated as full\n"
            "  crawl cycles), and the table of methods (vi, gradient-vi, gradient-heuristic,\n"
            "  polish, rrt: OMPL RRT-Connect, seeded by --seed) for family 3, H 6 cm, at\n"
            "  the default amax and at amax inf, at the two fastest VI step lengths and the\n"
            "  fastest polished one, next to the paper's numbers, in the paper's cycle and\n"
            "  in the moving-body cycle (plus its polish at the fastest length found, the\n"
            "  default crawl); Fig. 8 and the polished crawl at every length (also drawn\n"
            "  in Fig. 8) are in the paper's cycle. VI tables come from --tables (default\n"
            "  $RSP_TABLES, else the build tree's tables/default or the installed ones,\n"
            "  vi_familyF_hHHH.*); missing ones are built into DIR (and reused from there).\n"
            "  Writes DIR/fig8_speed_vs_length.{csv,png}, DIR/crawl_polish_vs_length.csv,\n"
            "  DIR/crawl_methods.{csv,md}. --iterations: gradient search (default 300).\n"
            "  --quick: a small mesh and 10 iterations (for tests).\n"
            "  Exit status: 0 ok, 1 failure, 2 bad arguments.\n");
}

typedef struct row {
    int family;
    double H, L;
    int feasible;
    rsp_crawl_report_t r;
} row_t;

/* Open the VI table of (family, H): from tables_dir, else build into out_dir. */
static int get_table(const rsp_model_t *m, const char *tables_dir, const char *out_dir, int family, double H,
                     double vmax, int quick, rsp_vi_table_t **T, rsp_err_t *err)
{
    char prefix[4096], v[4200], p[4200];
    if (cli_vi_prefix(prefix, sizeof prefix, tables_dir, family, H))
        return rsp_err_set(err, RSP_EINVAL, "table path too long");
    snprintf(v, sizeof v, "%s.value.rspt", prefix);
    snprintf(p, sizeof p, "%s.policy.rspt", prefix);
    if (!quick && rsp_vi_table_open(m, v, p, T, err) == 0)
        return RSP_OK;
    if (cli_vi_prefix(prefix, sizeof prefix, out_dir, family, H))
        return rsp_err_set(err, RSP_EINVAL, "output path too long");
    snprintf(v, sizeof v, "%s.value.rspt", prefix);
    snprintf(p, sizeof p, "%s.policy.rspt", prefix);
    if (!quick && rsp_vi_table_open(m, v, p, T, err) == 0)
        return RSP_OK; /* built by an earlier run into the same directory */
    fprintf(stderr, "%s: building the VI tables of family %d, H %.2f m into %s (about %s)\n", PROG, family, H,
            prefix, quick ? "2 s" : "30 s");
    rsp_vi_params_t vp;
    rsp_vi_params_default(&vp);
    vp.family = family;
    vp.v_max = vmax;
    rsp_vi_params_set_height(&vp, vp.ground_z, H);
    rsp_crawl_vi_params_t sp;
    rsp_crawl_vi_params_default(&sp);
    if (quick)
        rsp_crawl_vi_params_quick(&vp, &sp);
    rsp_crawl_params_t cp;
    rsp_crawl_params_default(&cp);
    cp.swing.family = family;
    cp.swing.v_max = vmax;
    cp.swing.step_height = H;
    rsp_vi_mesh_t *mesh = NULL;
    rsp_crawl_plan_t *plan = NULL;
    static rsp_crawl_vi_entry_t e[RSP_CRAWL_VI_MAX_LENGTHS];
    int rc = rsp_vi_mesh_build(m, &vp, &mesh, err);
    if (!rc)
        rc = rsp_crawl_plan_create(m, 1 << 16, &plan, err);
    if (!rc)
        rc = rsp_crawl_vi_search(m, &cp, mesh, &sp, plan, e, err);
    if (!rc)
        rc = rsp_vi_table_write(m, mesh, &sp, e, prefix, err);
    rsp_crawl_plan_destroy(plan);
    rsp_vi_mesh_destroy(mesh);
    if (!rc)
        rc = rsp_vi_table_open(m, v, p, T, err);
    return rc;
}

/* Rows of (family, H, L) crawl results as CSV. */
static int write_rows(const char *path, const row_t *rows, int n, const char *prog)
{
    FILE *f = fopen(path, "w");
    if (!f) {
        cli_error(prog, "cannot write %s", path);
        return -1;
    }
    fprintf(f, "family,step_height_m,step_length_m,feasible,speed_ftmin,speed_mps,t_swing_s,t_shift_s,cycle_s\n");
    for (int i = 0; i < n; i++)
        fprintf(f, "%d,%.3f,%.3f,%d,%.4f,%.6f,%.4f,%.4f,%.4f\n", rows[i].family, rows[i].H, rows[i].L, rows[i].feasible,
                rows[i].feasible ? rows[i].r.speed_ftmin : 0.0, rows[i].feasible ? rows[i].r.speed_mps : 0.0,
                rows[i].r.t_swing, rows[i].r.t_shift_total, rows[i].r.cycle_time);
    if (fclose(f) != 0) {
        cli_error(prog, "cannot write %s", path);
        return -1;
    }
    return 0;
}

static int write_fig8(const char *out, const row_t *rows, int n, const row_t *prow, int np, const char *prog)
{
    char path[4200], png[4200], gp[4200];
    snprintf(path, sizeof path, "%s/fig8_speed_vs_length.csv", out);
    char ppath[4200];
    snprintf(ppath, sizeof ppath, "%s/crawl_polish_vs_length.csv", out);
    if (write_rows(path, rows, n, prog) || write_rows(ppath, prow, np, prog))
        return -1;
    FILE *f;
    snprintf(png, sizeof png, "%s/fig8_speed_vs_length.png", out);
    snprintf(gp, sizeof gp, "%s/fig8_speed_vs_length.gp", out);
    f = fopen(gp, "w");
    if (!f)
        return -1;
    fprintf(f,
            "set terminal pngcairo size 900,600 font 'Sans,11'\n"
            "set output '%s'\n"
            "set datafile separator ','\n"
            "set title 'Crawl gait speed vs step length (v_{max} = 1 rad/s; value iteration as in Ha and Byl Fig. 8, and polished)'\n"
            "set xlabel 'step length (m)'\nset ylabel 'gait speed (ft/min)'\n"
            "set y2label 'gait speed (m/s)'\nset y2tics\nset ytics nomirror\n"
            "set grid\nset key outside below\n"
            "set link y2 via y*0.3048/60 inverse y*60/0.3048\n"
            "plot '%s' using ($1==3 && $2<0.08 && $4==1 ? $3 : 1/0):5 with linespoints lw 2 pt 7 title "
            "'family 3 (paper 8th), H 6 cm', \\\n"
            "     '' using ($1==3 && $2>0.08 && $4==1 ? $3 : 1/0):5 with linespoints lw 2 pt 5 title "
            "'family 3 (paper 8th), H 10 cm', \\\n"
            "     '' using ($1==6 && $2<0.08 && $4==1 ? $3 : 1/0):5 with linespoints lw 2 pt 9 dt 2 title "
            "'family 6 (paper 3rd), H 6 cm', \\\n"
            "     '' using ($1==6 && $2>0.08 && $4==1 ? $3 : 1/0):5 with linespoints lw 2 pt 11 dt 2 title "
            "'family 6 (paper 3rd), H 10 cm', \\\n"
            "     '%s' using ($4==1 ? $3 : 1/0):5 with linespoints lw 3 pt 13 lc rgb 'black' title "
            "'family 3, H 6 cm, gradient + Ipopt polish'\n",
            png, path, ppath);
    if (fclose(f) != 0)
        return -1;
    return plot_run_gnuplot(prog, gp);
}

/* The polished crawl at every length of the family-3, 6 cm table (the
 * gradient searches and the Ipopt polish of rsp_crawl_planner.h) into prow;
 * returns the count, and the fastest length in *best_L (NAN if none). */
static int polish_rows(rsp_crawl_planner_t *P, const rsp_vi_table_t *T3, double vmax, int iterations, int seed,
                       row_t *prow, double *best_L)
{
    rsp_err_t err;
    int np = 0;
    double best_polish = 0.0;
    *best_L = NAN;
    rsp_crawl_params_t cp;
    rsp_crawl_params_default(&cp);
    cp.swing.family = rsp_vi_table_family(T3);
    cp.swing.step_height = rsp_vi_table_step_height(T3);
    cp.swing.ground_z = rsp_vi_table_ground_z(T3);
    for (int k = 0; k < rsp_vi_table_length_count(T3); k++) {
        if (!rsp_vi_table_has_path(T3, k)) { /* a gap in the curve, not a join */
            row_t *r = &prow[np++];
            memset(r, 0, sizeof *r);
            r->family = cp.swing.family;
            r->H = cp.swing.step_height;
            r->L = rsp_vi_table_length(T3, k);
            continue;
        }
        rsp_crawl_request_t rq;
        rsp_crawl_request_default(&rq);
        rq.method = RSP_CRAWL_POLISH;
        rq.cycle = RSP_CRAWL_CYCLE_PAPER; /* the paper's Fig. 8 */
        rq.v_max = vmax;
        rq.step_length = rsp_vi_table_length(T3, k);
        rq.gradient.iterations = iterations;
        rq.gradient.seed = (uint64_t)seed;
        rsp_crawl_result_t res;
        row_t *r = &prow[np++];
        memset(r, 0, sizeof *r);
        r->family = cp.swing.family;
        r->H = cp.swing.step_height;
        r->L = rq.step_length;
        if (rsp_crawl_planner_run(P, T3, &cp, &rq, &res, &err) == 0) {
            r->feasible = 1;
            r->r = res.report;
            if (res.report.speed_mps > best_polish) {
                best_polish = res.report.speed_mps;
                *best_L = r->L;
            }
        }
        fprintf(stderr, "%s: polish at L %.2f m: %.2f ft/min\n", PROG, r->L, r->feasible ? r->r.speed_ftmin : 0.0);
    }
    return np;
}

/* One row of the table of methods: method mth at length L, as a CSV and a
 * markdown row and a line on stdout (or the reason it failed, on stderr too). */
static void methods_row(rsp_crawl_planner_t *P, const rsp_vi_table_t *T3, const rsp_crawl_params_t *cp, FILE *csv,
                        FILE *md, double L, int mth, rsp_crawl_cycle_t cycle, double vmax, double amax,
                        int iterations, int seed)
{
    rsp_err_t err;
    static const double paper[RSP_CRAWL_METHODS] = {9.04, 12.64, 15.04, NAN, NAN, 6.0};
    rsp_crawl_request_t rq;
    rsp_crawl_request_default(&rq);
    rq.method = (rsp_crawl_method_t)mth;
    rq.cycle = cycle;
    rq.v_max = vmax;
    rq.a_max = amax;
    rq.step_length = L;
    rq.gradient.iterations = iterations;
    rq.gradient.seed = (uint64_t)seed;
    rq.rrt.seed = (uint32_t)seed;
    rsp_crawl_result_t res;
    const char *name = rsp_crawl_method_name(rq.method), *cy = rsp_crawl_cycle_name(cycle);
    /* the paper's figures are for its cycle only */
    const double pv = cycle == RSP_CRAWL_CYCLE_PAPER ? paper[mth] : NAN;
    char am[16], Ls[16], pvs[16] = "";
    snprintf(am, sizeof am, isinf(amax) ? "inf" : "%g", amax);
    if (!isnan(pv))
        snprintf(pvs, sizeof pvs, "%.2f", pv);
    const int search = isnan(L);
    snprintf(Ls, sizeof Ls, isnan(L) ? "search" : "%.2f", L);
    if (rsp_crawl_planner_run(P, T3, cp, &rq, &res, &err)) {
        fprintf(csv, "%s,%s,%d,%s,%.3f,,,,%s,,,,\"%s\"\n", name, cy, search, am, L, pvs, err.message);
        fprintf(md, "| %s | %s | %s | %s | | none | none | %s | | | %s |\n", name, cy, am, Ls, pvs, err.message);
        fprintf(stderr, "%s: %s (%s cycle): %s\n", PROG, name, cy, err.message);
        return;
    }
    if (isnan(L))
        snprintf(Ls, sizeof Ls, "%.2f*", res.report.step_length);
    cy = rsp_crawl_cycle_name(res.cycle); /* the cycle planned: the paper's when the moving one fell back */
    char note[256] = "";
    if (mth == RSP_CRAWL_GRADIENT_HEURISTIC && res.heuristic_stance_yaw)
        snprintf(note, sizeof note, "start: zero yaw relative to the stance headings");
    else if (mth == RSP_CRAWL_GRADIENT_HEURISTIC && res.heuristic_linear_yaw)
        snprintf(note, sizeof note, "heuristic start needed a linear yaw (no constant yaw feasible)");
    if (mth == RSP_CRAWL_POLISH)
        snprintf(note, sizeof note, "%sfrom %s; %.180s", isnan(L) ? "* the fastest length found (the default); " : "",
                 rsp_crawl_method_name((rsp_crawl_method_t)res.polish_from), res.polish.message);
    if (mth == RSP_CRAWL_RRT)
        snprintf(note, sizeof note, "OMPL RRT-Connect, seed %d: %d iterations, path %.2f -> %.2f rad smoothed", seed,
                 res.rrt.iterations, res.rrt.length_raw, res.rrt.length_final);
    if (res.cycle_fallback)
        snprintf(note, sizeof note, "the moving cycle found none: %.200s", res.cycle_reason);
    const rsp_crawl_report_t *r = &res.report;
    const int pp = cycle == RSP_CRAWL_CYCLE_PAPER;
    fprintf(csv, "%s,%s,%d,%s,%.3f,%.3f,%.4f,%.6f,%s,%.4f,%.4f,%.2f,\"%s\"\n", name, cy, search, am, r->step_length,
            r->stride, r->speed_ftmin, r->speed_mps, pvs, r->t_swing, r->t_shift_total, res.seconds, note);
    fprintf(md, "| %s | %s | %s | %s | %.3f | %.2f | %.4f | %s | %.3f | %.3f | %s |\n", name, cy, am, Ls, r->stride,
            r->speed_ftmin, r->speed_mps,
            !pp ? "—"
            : mth < 3 ? (mth == 0   ? "9.04 (L 0.72)"
                       : mth == 1 ? "12.64"
                                  : "15.04")
                    : mth == RSP_CRAWL_RRT ? "about 6" : "—",
            r->t_swing, r->t_shift_total, note);
    printf("%-19s %-6s amax %-3s L %-5s m  %6.2f ft/min (%.4f m/s)  paper %s  [%.1f s]\n", name, cy, am, Ls,
           r->speed_ftmin, r->speed_mps,
           !pp ? "-"
           : mth < 3 ? (mth == 0   ? "9.04"
                      : mth == 1 ? "12.64"
                                 : "15.04")
                   : mth == RSP_CRAWL_RRT ? "~6" : "-",
           res.seconds);
}

/* The table of methods (crawl_methods.csv and .md in out) at the given
 * lengths: every method of rsp_crawl_planner.h, next to the paper's figure.
 * Returns 0, or 1 if a file could not be written. */
static int write_methods(rsp_crawl_planner_t *P, const rsp_vi_table_t *T3, const char *out, const double lengths[3],
                         double vmax, int iterations, int seed)
{
    int status = 0;
    char path[4200];
    snprintf(path, sizeof path, "%s/crawl_methods.csv", out);
    FILE *csv = fopen(path, "w");
    snprintf(path, sizeof path, "%s/crawl_methods.md", out);
    FILE *md = fopen(path, "w");
    if (!csv || !md) {
        cli_error(PROG, "cannot write the methods table in %s", out);
        status = 1;
    } else {
        fprintf(csv, "method,cycle,length_search,amax_rad_s2,step_length_m,stride_m,speed_ftmin,speed_mps,paper_ftmin,t_swing_s,"
                     "t_shift_s,planning_s,note\n");
        fprintf(md,
                "| method | cycle | amax (rad/s^2) | step length (m) | stride (m) | speed (ft/min) | speed (m/s) | "
                "paper (ft/min, its robot) | swing (s) | shift (s) | note |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|\n");
        rsp_crawl_params_t cp;
        rsp_crawl_params_default(&cp);
        cp.swing.family = rsp_vi_table_family(T3);
        cp.swing.step_height = rsp_vi_table_step_height(T3);
        cp.swing.ground_z = rsp_vi_table_ground_z(T3);
        /* at the robot's acceleration limit, and without one (the paper's
         * timing but for the balance rows) */
        const double amaxes[2] = {RSP_AMAX_DEFAULT, INFINITY};
        static const int methods[] = {RSP_CRAWL_VI, RSP_CRAWL_GRADIENT_VI, RSP_CRAWL_GRADIENT_HEURISTIC,
                                      RSP_CRAWL_POLISH, RSP_CRAWL_RRT};
        for (int ai = 0; ai < 2; ai++)
            for (int cy = RSP_CRAWL_CYCLE_PAPER; cy <= RSP_CRAWL_CYCLE_MOVING; cy++) {
                for (int li = 0; li < 3; li++) {
                    const double L = lengths[li];
                    if (isnan(L))
                        continue;
                    for (size_t k = 0; k < sizeof methods / sizeof methods[0]; k++)
                        methods_row(P, T3, &cp, csv, md, L, methods[k], (rsp_crawl_cycle_t)cy, vmax, amaxes[ai],
                                    iterations, seed);
                }
                /* the default crawl: polish at the fastest length it finds */
                if (cy == RSP_CRAWL_CYCLE_MOVING)
                    methods_row(P, T3, &cp, csv, md, NAN, RSP_CRAWL_POLISH, RSP_CRAWL_CYCLE_MOVING, vmax,
                                amaxes[ai], iterations, seed);
            }
    }
    if ((csv && fclose(csv) != 0) || (md && fclose(md) != 0))
        status = 1;
    return status;
}

/* The command line's settings. */
typedef struct crawl_fig_opts {
    const char *out, *tables;
    double vmax;
    int quick, iterations, seed;
} crawl_fig_opts_t;

/* Reads the command line into *o: -1 to go on, else the exit status (0 after --help). */
static int crawl_fig_parse_args(int argc, char **argv, crawl_fig_opts_t *o)
{
    o->out = o->tables = NULL;
    o->vmax = 1.0;
    o->quick = 0;
    o->iterations = -1;
    o->seed = 1;
    int took;
    for (int i = 1; i < argc;) {
        const char *a = argv[i];
        if (cli_is_flag(a, "--help") || cli_is_flag(a, "-h")) {
            usage(stdout);
            return 0;
        } else if ((took = figures_take_dir(PROG, argc, argv, &i, &o->out, &o->tables)) != 0) {
            if (took < 0)
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--vmax")) {
            if (cli_take_double(PROG, argc, argv, &i, &o->vmax))
                return CLI_EXIT_USAGE;
            if (!(o->vmax > 0.0 && o->vmax <= 100.0)) {
                cli_error(PROG, "--vmax expects (0, 100] rad/s, got %g", o->vmax);
                return CLI_EXIT_USAGE;
            }
        } else if (cli_is_flag(a, "--iterations") || cli_is_flag(a, "--seed")) {
            int v;
            if (cli_take_int(PROG, argc, argv, &i, &v))
                return CLI_EXIT_USAGE;
            if (v < 0 || v > 100000) {
                cli_error(PROG, "%s expects 0..100000, got %d", a, v);
                return CLI_EXIT_USAGE;
            }
            if (!strcmp(a, "--seed"))
                o->seed = v;
            else
                o->iterations = v;
        } else if (cli_is_flag(a, "--quick")) {
            o->quick = 1;
            i++;
        } else {
            cli_error(PROG, "unknown argument '%s' (see --help)", a);
            return CLI_EXIT_USAGE;
        }
    }
    return -1;
}

/* Fig. 8's rows of one table (family, H): the VI crawl at each of its
 * lengths, appended to rows[*nr]. */
static void fig8_table_rows(rsp_crawl_planner_t *P, const rsp_vi_table_t *T, int family, double H, double vmax,
                            row_t *rows, int *nr)
{
    rsp_err_t err;
    rsp_crawl_params_t cp;
    rsp_crawl_params_default(&cp);
    cp.swing.family = family;
    cp.swing.step_height = H;
    cp.swing.ground_z = rsp_vi_table_ground_z(T);
    for (int k = 0; k < rsp_vi_table_length_count(T); k++) {
        row_t *r = &rows[(*nr)++];
        memset(r, 0, sizeof *r);
        r->family = family;
        r->H = H;
        r->L = rsp_vi_table_length(T, k);
        rsp_crawl_request_t rq;
        rsp_crawl_request_default(&rq);
        rq.method = RSP_CRAWL_VI;
        rq.cycle = RSP_CRAWL_CYCLE_PAPER; /* the paper's Fig. 8 */
        rq.v_max = vmax;
        rq.step_length = r->L;
        rsp_crawl_result_t res;
        if (rsp_vi_table_has_path(T, k) && rsp_crawl_planner_run(P, T, &cp, &rq, &res, &err) == 0) {
            r->feasible = 1;
            r->r = res.report;
        }
    }
}

/* Fig. 8's VI rows for the two families x two step heights into rows (*nr
 * of them); keeps the family-3, 6 cm table open in *T3. Returns 0, or 1 if
 * a table could not be had. */
static int fig8_vi_rows(const rsp_model_t *m, rsp_crawl_planner_t *P, const char *tables, const crawl_fig_opts_t *o,
                        row_t *rows, int *nr, rsp_vi_table_t **T3)
{
    rsp_err_t err;
    int status = 0;
    static const int fams[2] = {RSP_IK_PAPER_8TH_FAMILY, RSP_IK_PAPER_3RD_FAMILY};
    static const double Hs[2] = {0.06, 0.10};
    for (int fi = 0; fi < 2 && !status; fi++)
        for (int hi = 0; hi < 2 && !status; hi++) {
            rsp_vi_table_t *T = NULL;
            if (get_table(m, tables, o->out, fams[fi], Hs[hi], o->vmax, o->quick, &T, &err)) {
                cli_error(PROG, "%s", err.message);
                status = 1;
                break;
            }
            fig8_table_rows(P, T, fams[fi], Hs[hi], o->vmax, rows, nr);
            if (fi == 0 && hi == 0)
                *T3 = T;
            else
                rsp_vi_table_close(T);
        }
    return status;
}

/* The table of methods' lengths: family 3, H 6 cm, the two fastest VI
 * lengths (the paper compared its methods at the fastest VI length) and the
 * length where the polished crawl is fastest (on our model the ranking of
 * lengths changes once the path is optimised), NAN where none. */
static void methods_lengths(const row_t *rows, int nr, double best_polish_L, double lengths[3])
{
    lengths[0] = lengths[1] = lengths[2] = NAN;
    for (int pick = 0; pick < 2; pick++) {
        double best = 0.0;
        for (int i = 0; i < nr; i++) {
            if (rows[i].family != RSP_IK_PAPER_8TH_FAMILY || rows[i].H > 0.08 || !rows[i].feasible)
                continue;
            int used = 0;
            for (int q = 0; q < pick; q++)
                used |= fabs(lengths[q] - rows[i].L) < 1e-9;
            if (!used && rows[i].r.speed_mps > best) {
                best = rows[i].r.speed_mps;
                lengths[pick] = rows[i].L;
            }
        }
    }
    if (!(fabs(best_polish_L - lengths[0]) < 1e-9 || fabs(best_polish_L - lengths[1]) < 1e-9))
        lengths[2] = best_polish_L;
}

int figures_crawl(int argc, char **argv)
{
    crawl_fig_opts_t o;
    int took = crawl_fig_parse_args(argc, argv, &o);
    if (took >= 0)
        return took;
    if ((took = figures_out_ready(PROG, o.out)) != 0)
        return took;
    char tdir[4096];
    const char *tables = cli_tables_dir(o.tables, tdir, sizeof tdir);
    if (o.iterations < 0)
        o.iterations = o.quick ? 10 : 300;
    rsp_model_t *m = cli_default_model(PROG);
    if (!m)
        return 1;
    rsp_err_t err;
    static row_t rows[4 * RSP_CRAWL_VI_MAX_LENGTHS];
    int nr = 0;
    rsp_crawl_planner_t *P = NULL;
    rsp_vi_table_t *T3 = NULL;
    if (rsp_crawl_planner_create(m, 1 << 16, &P, &err)) {
        cli_error(PROG, "%s", err.message);
        rsp_model_destroy(m);
        return 1;
    }
    int status = fig8_vi_rows(m, P, tables, &o, rows, &nr, &T3);
    /* The polished crawl at every feasible length (family 3, H 6 cm). */
    static row_t prow[RSP_CRAWL_VI_MAX_LENGTHS];
    double best_polish_L = NAN;
    const int np = !status && T3 ? polish_rows(P, T3, o.vmax, o.iterations, o.seed, prow, &best_polish_L) : 0;
    if (!status && write_fig8(o.out, rows, nr, prow, np, PROG))
        status = 1;
    double lengths[3];
    methods_lengths(rows, nr, best_polish_L, lengths);
    if (!status && T3)
        status = write_methods(P, T3, o.out, lengths, o.vmax, o.iterations, o.seed);
    rsp_vi_table_close(T3);
    rsp_crawl_planner_destroy(P);
    rsp_model_destroy(m);
    if (!status)
        printf("wrote %s/fig8_speed_vs_length.{csv,png} and %s/crawl_methods.{csv,md}\n", o.out, o.out);
    return status;
}
