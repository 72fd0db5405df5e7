/* rsp-figures zmp: the paper's Fig. 7 (the joint speed the two-at-a-time
 * gait needs vs its step length, Ha & Byl sec. III.A) on our model, for each
 * timing rule of rsp_zmp_timing.h, as CSV and a PNG drawn by gnuplot; with
 * --calibrate also the SQRT rule's time constant fitted to the paper's
 * 1.1 rad/s minimum (rsp_zmp_calibrate_sqrt).
 *
 * The OPTIMAL rule has no need of its own: it re-times the path at whatever
 * limit it is given. Its counterpart of the need is the smallest limit at
 * which a step length can be planned at all, found by bisection on V
 * (optimal_trot_min_limit) on one fixed path per L rather than a searched
 * shape: one build per bisection step keeps the full grid at a few seconds
 * where a search per step (12 candidates or more) would take minutes, a
 * fixed path makes feasibility monotone in V, and a fixed rule for the
 * shape is what the other curves have too. On our model that limit is the
 * bracket's floor wherever the path is geometrically feasible: re-timed,
 * the gait slows down with the limit (a quasi-static trot on the discs of
 * the stance soles) instead of becoming infeasible, so the sqrt rule's
 * threshold belongs to its fixed phase times, not to the robot. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli_args.h"
#include "rsp/rsp_clock.h"
#include "commands.h"
#include "optimal_trot.h"
#include "plot.h"
#include "rsp/rsp_crawl.h"
#include "zmp_common.h"

static const char *PROG = "rsp-figures zmp";

#define OPT_V_LO 0.2 /* rad/s: the optimal rule's bisection bracket and tolerance */
#define OPT_V_HI 5.0
#define OPT_V_TOL 0.02

static void usage(FILE *o)
{
    fprintf(o,
            "usage: rsp-figures zmp --out DIR [--tables DIR] [--quick] [--calibrate]\n"
            "  Fig. 7: the largest joint speed of the two-at-a-time gait's steady cycle\n"
            "  (family 6, the paper's 3rd; H 6 cm) vs step length L = 0.02..0.34 m, step\n"
            "  0.01 m (--quick: 0.04 m), for each timing rule (fixed, foot-speed, sqrt;\n"
            "  rsp_zmp_timing.h defaults), and per rule the minimum need and its L (the\n"
            "  feasibility threshold) next to the paper's 1.1 rad/s at about 0.1 m.\n"
            "  Optimal timing (re-timed at the limit, rsp-zmp --timing optimal): per L the\n"
            "  smallest limit V in [%.1f, %.1f] rad/s (bisection to %.2f rad/s; %.1f: feasible\n"
            "  there already) at which the steady cycle is feasible on one path (nominal\n"
            "  T_s 0.7 s, the shape search's start at 1.62 rad/s; T_d 0.4 T_s, lift share\n"
            "  0.3, corners rounded; a_max %g rad/s^2), and the speed there. A fixed path\n"
            "  makes feasibility monotone in V; one build per step keeps it fast. The\n"
            "  CSV's optimal_* columns depend on L only and repeat on each rule's row.\n"
            "  The IK table is DIR/ik_family6.rspt of --tables (default $RSP_TABLES, else the build tree's or the installed tables).\n"
            "  --calibrate: also fit the sqrt rule's c to a 1.1 rad/s minimum (c in [2, 6],\n"
            "  relative tolerance 1e-4, the same L grid; about 17 sweeps, 2-3 min on the\n"
            "  full grid), next to the built-in %.3f.\n"
            "  Writes DIR/fig7_need_vs_step.{csv,png}.\n"
            "  Exit status: 0 ok, 1 failure, 2 bad arguments.\n",
            OPT_V_LO, OPT_V_HI, OPT_V_TOL, OPT_V_LO, RSP_AMAX_DEFAULT, RSP_ZMP_SQRT_C_DEFAULT);
}

static const rsp_zmp_timing_rule_t RULES[3] = {RSP_ZMP_TIMING_FIXED, RSP_ZMP_TIMING_FOOT_SPEED,
                                               RSP_ZMP_TIMING_SQRT};

/* A finite value, or an empty CSV field. */
static void csv_num(FILE *f, const char *fmt, double v)
{
    fputc(',', f);
    if (isfinite(v))
        fprintf(f, fmt, v);
}

/* A CSV string field, quoted ("" for a quote). */
static void csv_str(FILE *f, const char *s)
{
    fputs(",\"", f);
    for (; *s; s++) {
        if (*s == '"')
            fputc('"', f);
        fputc(*s == '\n' ? ' ' : *s, f);
    }
    fputc('"', f);
}

static int write_csv(const char *path, rsp_zmp_sweep_point_t (*pts)[ZMP_GRID_MAX], int n, const double *opt_v,
                     const double *opt_mps)
{
    FILE *f = fopen(path, "w");
    if (!f)
        return -1;
    fprintf(f, "rule,step_length_m,feasible,need_rad_s,need_whole_rad_s,speed_mps,speed_ftmin,t_swing_s,"
               "t_transfer_s,t_lift_s,zmp_bias_x_m,zmp_std_x_m,min_zmp_margin_m,optimal_min_limit_rad_s,"
               "optimal_speed_mps,reason\n");
    for (int r = 0; r < 3; r++)
        for (int i = 0; i < n; i++) {
            const rsp_zmp_sweep_point_t *p = &pts[r][i];
            const int ok = p->feasible;
            fprintf(f, "%s,%.3f,%d", rsp_zmp_timing_name(RULES[r]), p->step_length, ok);
            csv_num(f, "%.6f", ok ? p->need : NAN);
            csv_num(f, "%.6f", ok ? p->need_whole : NAN);
            csv_num(f, "%.8f", p->speed_mps);
            csv_num(f, "%.6f", p->speed_mps * RSP_FTMIN_PER_MPS);
            csv_num(f, "%.6f", p->phases.t_swing);
            csv_num(f, "%.6f", p->phases.t_transfer);
            csv_num(f, "%.6f", p->phases.t_lift);
            csv_num(f, "%.6f", ok ? p->zmp_bias_x : NAN);
            csv_num(f, "%.6f", ok ? p->zmp_std_x : NAN);
            csv_num(f, "%.6f", ok ? p->min_zmp_margin : NAN);
            csv_num(f, "%.4f", opt_v[i]);
            csv_num(f, "%.8f", isfinite(opt_v[i]) ? opt_mps[i] : NAN);
            csv_str(f, ok ? "" : p->reason);
            fputc('\n', f);
        }
    return fclose(f) != 0 ? -1 : 0;
}

static int write_png(const char *out, const char *csv, char desc[3][256])
{
    char png[4200], gp[4200];
    snprintf(png, sizeof png, "%s/fig7_need_vs_step.png", out);
    snprintf(gp, sizeof gp, "%s/fig7_need_vs_step.gp", out);
    FILE *f = fopen(gp, "w");
    if (!f)
        return -1;
    static const char *style[3] = {"lw 2 pt 7", "lw 2 pt 5 dt 2", "lw 3 pt 9"};
    fprintf(f,
            "set terminal pngcairo size 1000,650 font 'Sans,11'\n"
            "set output '%s'\n"
            "set datafile separator ','\n"
            "set title 'Two-at-a-time gait: required joint speed vs step length (family 6, H 6 cm; Ha and Byl "
            "Fig. 7)'\n"
            "set xlabel 'step length L (m)   (a gap or a missing end point: no feasible plan there)'\n"
            "set ylabel 'required joint speed, steady cycle (rad/s)'\n"
            "set grid\nset key outside below\n"
            "set xrange [0:0.36]\nset yrange [0:*]\n"
            "$paper << EOD\n%.2f,%.2f\nEOD\n"
            "plot ",
            png, ZMP_PAPER_MIN_L, ZMP_PAPER_MIN_NEED);
    for (int r = 0; r < 3; r++)
        fprintf(f, "'%s' using (strcol(1) eq '%s' && $3==1 ? $2 : 1/0):4 with linespoints %s title '%s', \\\n     ",
                csv, rsp_zmp_timing_name(RULES[r]), style[r], desc[r]);
    /* one rule's rows carry the optimal curve (every rule's rows repeat it) */
    fprintf(f, "'%s' using (strcol(1) eq '%s' ? $2 : 1/0):14 with linespoints lw 3 pt 11 lc rgb 'dark-green' title "
               "'optimal timing (re-timed at the limit): smallest limit with a feasible plan (0.2: the floor tried)', \\\n     ",
            csv, rsp_zmp_timing_name(RULES[0]));
    fprintf(f, "$paper using 1:2 with points pt 3 ps 3 lw 2 lc rgb 'black' title "
               "'paper (Ha and Byl, its robot): minimum 1.1 rad/s at about 0.1 m'\n");
    if (fclose(f) != 0)
        return -1;
    return plot_run_gnuplot(PROG, gp);
}

/* The optimal rule's smallest feasible limit per step length (NAN: none up
 * to OPT_V_HI) and the speed there; -1 after printing. */
static int optimal_curve(const rsp_model_t *m, const rsp_ik_table_t *T, const double *L, int n, double *v,
                         double *mps)
{
    optimal_trot_t ot;
    rsp_err_t err;
    if (optimal_trot_create(m, T, RSP_AMAX_DEFAULT, 1, &ot, &err)) { /* no search: max_evals unused */
        cli_error(PROG, "%s", err.message);
        return -1;
    }
    const double t0 = rsp_clock_s();
    int rc = 0;
    for (int i = 0; i < n && !rc; i++)
        if ((rc = optimal_trot_min_limit(&ot, L[i], OPT_V_LO, OPT_V_HI, OPT_V_TOL, &v[i], &mps[i], &err)))
            cli_error(PROG, "optimal timing at L %.2f m: %s", L[i], err.message);
    optimal_trot_destroy(&ot);
    if (!rc)
        fprintf(stderr, "%s: optimal timing, smallest feasible limit, %d lengths: %.1f s\n", PROG, n,
                rsp_clock_s() - t0);
    return rc ? -1 : 0;
}

static void print_rules(rsp_zmp_sweep_point_t (*pts)[ZMP_GRID_MAX], const double *L, int n, char desc[3][256],
                        const double *opt_v, const double *opt_mps)
{
    for (int r = 0; r < 3; r++) {
        int feas = 0;
        for (int i = 0; i < n; i++)
            feas += pts[r][i].feasible;
        const int k = rsp_zmp_min_need(pts[r], n);
        printf("%-10s %s\n", rsp_zmp_timing_name(RULES[r]), desc[r]);
        if (k < 0)
            printf("           no step length feasible (%d of %d); L %.2f m: %s\n", feas, n, L[0], pts[r][0].reason);
        else
            printf("           minimum need %.3f rad/s at L %.2f m (threshold; paper %.1f at about %.1f m); "
                   "there %.2f ft/min (%.4f m/s); feasible at %d of %d lengths\n",
                   pts[r][k].need, pts[r][k].step_length, ZMP_PAPER_MIN_NEED, ZMP_PAPER_MIN_L,
                   pts[r][k].speed_mps * RSP_FTMIN_PER_MPS, pts[r][k].speed_mps, feas, n);
    }
    int k = -1, feas = 0, floor = 0;
    for (int i = 0; i < n; i++)
        if (isfinite(opt_v[i])) {
            feas++;
            floor += opt_v[i] <= OPT_V_LO;
            if (k < 0 || opt_v[i] < opt_v[k])
                k = i;
        }
    printf("%-10s re-timed at the limit: the smallest limit in [%.1f, %.1f] rad/s with a feasible steady cycle on one "
           "path per L (nominal T_s 0.7 s, T_d 0.4 T_s, lift share 0.3)\n",
           "optimal", OPT_V_LO, OPT_V_HI);
    if (k < 0)
        printf("           no step length feasible up to %.1f rad/s\n", OPT_V_HI);
    else
        printf("           minimum limit %s%.2f rad/s at L %.2f m; there %.2f ft/min (%.4f m/s); feasible at %d of %d "
               "lengths, %d of them at %.1f rad/s already\n",
               opt_v[k] <= OPT_V_LO ? "<= " : "", opt_v[k], L[k], opt_mps[k] * RSP_FTMIN_PER_MPS, opt_mps[k], feas, n,
               floor, OPT_V_LO);
}

/* --calibrate: 0 or 1 after printing. */
static int calibrate_sqrt(rsp_zmp_plan_t *plan, const rsp_zmp_gait_params_t *Pcal, const double *L, int n)
{
    static rsp_zmp_sweep_point_t cal[ZMP_GRID_MAX];
    double c = NAN;
    rsp_err_t err;
    const double t0 = rsp_clock_s();
    if (rsp_zmp_calibrate_sqrt(plan, Pcal, L, n, ZMP_PAPER_MIN_NEED, 2.0, 6.0, 1e-4, &c, cal, &err)) {
        cli_error(PROG, "calibration: %s", err.message);
        return 1;
    }
    const int k = rsp_zmp_min_need(cal, n);
    fprintf(stderr, "%s: calibration: %.1f s\n", PROG, rsp_clock_s() - t0);
    printf("calibrated sqrt rule (target %.1f rad/s, c in [2, 6], rel_tol 1e-4, this L grid): c = %.4f "
           "s/sqrt(m) (+-%.4f), built-in RSP_ZMP_SQRT_C_DEFAULT = %.3f; minimum need %.4f rad/s at L %.2f m\n",
           ZMP_PAPER_MIN_NEED, c, 0.5e-4 * c, RSP_ZMP_SQRT_C_DEFAULT, k < 0 ? NAN : cal[k].need,
           k < 0 ? NAN : cal[k].step_length);
    return 0;
}

/* Each rule's parameters and description, and the plan samples its sweep
 * (and with calibrate the calibration's) needs; -1 after printing. */
static int rule_params(rsp_zmp_gait_params_t P[3], char desc[3][256], const double *L, int n, int calibrate, int *cap)
{
    rsp_err_t err;
    for (int r = 0; r < 4; r++) {
        rsp_zmp_gait_params_t Q;
        if (r < 3) {
            zmp_base_params(&P[r], RULES[r]);
            rsp_zmp_timing_describe(&P[r].timing, desc[r], sizeof desc[r]);
            Q = P[r];
        } else if (calibrate) { /* the largest c of the bracket gives the longest plans */
            Q = P[2];
            Q.timing.c = 6.0;
        } else {
            break;
        }
        int c = 0;
        if (zmp_capacity(&Q, L, n, &c, &err)) {
            cli_error(PROG, "%s", err.message);
            return -1;
        }
        if (c > *cap)
            *cap = c;
    }
    return 0;
}

int figures_zmp(int argc, char **argv)
{
    const char *out = NULL, *tables = NULL;
    int quick = 0, calibrate = 0;
    int took;
    for (int i = 1; i < argc;) {
        const char *a = argv[i];
        if (cli_is_flag(a, "--help") || cli_is_flag(a, "-h")) {
            usage(stdout);
            return 0;
        } else if ((took = figures_take_dir(PROG, argc, argv, &i, &out, &tables)) != 0) {
            if (took < 0)
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--quick")) {
            quick = 1;
            i++;
        } else if (cli_is_flag(a, "--calibrate")) {
            calibrate = 1;
            i++;
        } else {
            cli_error(PROG, "unknown argument '%s' (see --help)", a);
            return CLI_EXIT_USAGE;
        }
    }
    if ((took = figures_out_ready(PROG, out)) != 0)
        return took;
    char tdir[4096];
    tables = cli_tables_dir(tables, tdir, sizeof tdir);
    double L[ZMP_GRID_MAX], step;
    const int n = zmp_grid(quick, L, &step);
    rsp_zmp_gait_params_t P[3];
    char desc[3][256];
    int cap = 0;
    rsp_err_t err;
    if (rule_params(P, desc, L, n, calibrate, &cap))
        return 1;
    rsp_model_t *m = cli_default_model(PROG);
    if (!m)
        return 1;
    rsp_ik_table_t *T = zmp_open_table(PROG, m, tables, P[0].legs.family);
    rsp_zmp_plan_t *plan = NULL;
    int status = 0;
    if (!T)
        status = 1;
    else if (rsp_zmp_plan_create(m, T, cap, &plan, &err)) {
        cli_error(PROG, "%s", err.message);
        status = 1;
    }
    static rsp_zmp_sweep_point_t pts[3][ZMP_GRID_MAX];
    double opt_v[ZMP_GRID_MAX], opt_mps[ZMP_GRID_MAX];
    for (int r = 0; r < 3 && !status; r++)
        if (zmp_sweep(PROG, plan, &P[r], L, n, pts[r]))
            status = 1;
    if (!status && optimal_curve(m, T, L, n, opt_v, opt_mps))
        status = 1;
    char csv[4200];
    snprintf(csv, sizeof csv, "%s/fig7_need_vs_step.csv", out);
    if (!status && write_csv(csv, pts, n, opt_v, opt_mps)) {
        cli_error(PROG, "cannot write %s", csv);
        status = 1;
    }
    if (!status && write_png(out, csv, desc))
        status = 1;
    if (!status) {
        printf("Fig. 7, two-at-a-time gait on our model: family %d, H %.3f m, L %.2f..%.2f m step %.2f m "
               "(%d lengths)\n",
               P[0].legs.family, P[0].legs.step_height, L[0], L[n - 1], step, n);
        printf("need = largest joint speed of the steady (middle) cycle; the paper: minimum %.1f rad/s at about "
               "%.1f m\n",
               ZMP_PAPER_MIN_NEED, ZMP_PAPER_MIN_L);
        print_rules(pts, L, n, desc, opt_v, opt_mps);
    }
    if (!status && calibrate)
        status = calibrate_sqrt(plan, &P[2], L, n);
    if (!status)
        printf("wrote %s/fig7_need_vs_step.{csv,png}\n", out);
    rsp_zmp_plan_destroy(plan);
    rsp_ik_table_close(T);
    rsp_model_destroy(m);
    return status;
}
