/* rsp-zmp: plan the two-at-a-time (trot-walk) ZMP gait and report its
 * timing, speed, joint-speed need and ZMP checks (Ha & Byl sec. II.B,
 * sec. III.A; rsp_zmp_gait.h, rsp_zmp_sweep.h).
 *   rsp-zmp --vmax V [--amax A|inf] [--step-length L] [--timing optimal|fixed|foot-speed|sqrt]
 *           [--step-height H] [--family F] [--tables DIR] [--cycles N]
 *           [--com-iterations K] [--json] [--trajectory-out FILE.csv] [--dt DT]
 * optimal (default): the shape search of rsp_zmp_optimal.h, then the plan
 * re-timed at V and A. The rules: without --step-length the fastest step
 * length of a need sweep over 0.02..0.40 m whose need is at most V.
 * Exit codes: 0 feasible and within the limit, 1 no feasible plan within the
 * limit or runtime failure, 2 bad arguments. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli_args.h"
#include "json_out.h"
#include "rsp/rsp_clock.h"
#include "rsp/rsp_ik_table.h"
#include "rsp/rsp_model.h"
#include "rsp/rsp_zmp_gait.h"
#include "rsp/rsp_zmp_optimal.h"
#include "rsp/rsp_zmp_shape_table.h"
#include "rsp/rsp_zmp_sweep.h"
#include "rsp/rsp_zmp_timing.h"
#include "trajectory_csv.h"

static const char *PROG = "rsp-zmp";

/* The sweep's step lengths: 0.02, 0.03, ..., 0.40 m. */
#define SWEEP_N 39
static double sweep_length(int i) { return (2 + i) / 100.0; }

static void usage(FILE *o)
{
    fprintf(o,
            "usage: rsp-zmp --vmax V [--amax A|inf] [--step-length L]\n"
            "               [--timing optimal|fixed|foot-speed|sqrt] [--step-height H] [--family F]\n"
            "               [--tables DIR] [--cycles N] [--com-iterations K] [--json]\n"
            "               [--trajectory-out FILE.csv] [--dt DT] [--search]\n"
            "  Plans the two-at-a-time (trot-walk) gait by ZMP preview control for joint-speed\n"
            "  limit V (rad/s, 0.01..100) with the IK table DIR/ik_familyF.rspt (F default 6,\n"
            "  the paper's 3rd family; DIR default $RSP_TABLES, else the build tree's\n"
            "  tables/default or the installed share/rsp/tables; `make tables`),\n"
            "  step height H (m, 0.01..0.3, default 0.06), N cycles (1..100, default 4) and K\n"
            "  COB corrections by the plan's own COM (0..10, default 0).\n"
            "  --timing optimal (default): the path's shape (step length, nominal swing,\n"
            "  transfer and lift times) is searched for the fastest cycle re-timed at V and\n"
            "  the joint acceleration limit A (rad/s^2, default 20; inf: none) with the true\n"
            "  ZMP inside the support; --step-length fixes L. The shape comes from the table\n"
            "  DIR/zmp_shapes_familyF_hMMM.rspt (MMM: H in mm; `make tables`) at the grid\n"
            "  point at or below V and A when it has one, else (or with --search) from the\n"
            "  search. The rules (fixed, foot-speed,\n"
            "  sqrt: the paper's Fig. 7 timing): --step-length L plans at L; without it the\n"
            "  need (steady-cycle peak joint speed) is swept over L = 0.02, 0.03, .., 0.40 m\n"
            "  and the fastest L whose need is at most V is planned.\n"
            "  Prints feasibility, step length, phase times, speed (ft/min and m/s), peak joint\n"
            "  speed and need, the ZMP and COM-map checks; one JSON object with --json.\n"
            "  --trajectory-out writes the plan (only when feasible and within the limit) every\n"
            "  DT s (default 0.01, 1e-4..0.01) from 0 to the plan's end inclusive: t, body_x,\n"
            "  body_y, body_z, body_yaw, FR_q1..FR_q7, FL_q1.., RR_q1.., RL_q1.. (SI, world\n"
            "  body pose, x forward).\n"
            "  Exit status: 0 feasible and within V, 1 no feasible plan within V or failure,\n"
            "  2 bad arguments.\n");
}

/* Samples of a plan at step length L with `cycles` cycles (rsp_zmp_plan_build's count). */
static int plan_samples(const rsp_zmp_gait_params_t *P, double L, int cycles, double *out, rsp_err_t *err)
{
    rsp_zmp_phases_t ph;
    const int rc = rsp_zmp_timing_eval(&P->timing, L, &ph, err);
    if (rc)
        return rc;
    *out = floor((P->t_start + cycles * ph.cycle + P->t_stop) / P->preview.dt + 1e-9) + 1.0;
    return 0;
}

static int sample_zmp(void *ctx, double t, double q[28], double body[4])
{
    return rsp_zmp_plan_sample((const rsp_zmp_plan_t *)ctx, t, q, body, NULL, NULL) ? -1 : 0;
}

/* A number; non-finite values (parts of an infeasible report never filled)
 * are written as null on purpose when lenient, so they do not count as a
 * writer error. */
static void num(json_t *w, const char *key, double v, int lenient)
{
    if (lenient && !isfinite(v)) {
        json_key(w, key);
        json_null(w);
    } else {
        json_field_number(w, key, v);
    }
}

static void joint_name(int j, char *buf, size_t n)
{
    if (j >= 0 && j < RSP_NUM_JOINTS)
        snprintf(buf, n, "%s q%d", rsp_limb_name((rsp_limb_t)(j / RSP_LIMB_JOINTS)), j % RSP_LIMB_JOINTS + 1);
    else
        snprintf(buf, n, "?");
}

typedef struct sweep_info {
    int ran;              /* the sweep chose (or failed to choose) the step length */
    int feasible_points;  /* of SWEEP_N */
    int best, min_i;      /* indices (-1: none) */
    double best_need, min_need, min_need_L;
    double seconds;
    int passed_over;      /* faster L with need <= V whose N-cycle plan exceeded V */
    double passed[SWEEP_N];
} sweep_info_t;

static void json_sweep(json_t *w, const sweep_info_t *s)
{
    json_key(w, "sweep");
    json_begin_object(w);
    json_field_number(w, "step_length_min", sweep_length(0));
    json_field_number(w, "step_length_max", sweep_length(SWEEP_N - 1));
    json_field_int(w, "points", SWEEP_N);
    json_field_int(w, "feasible_points", s->feasible_points);
    num(w, "min_need", s->min_i >= 0 ? s->min_need : NAN, 1);
    num(w, "min_need_step_length", s->min_i >= 0 ? s->min_need_L : NAN, 1);
    json_field_number(w, "seconds", s->seconds);
    json_end_object(w);
}

/* The "zmp" object: the true ZMP against the cart-table ZMP and the
 * support (null when l: the plan is infeasible). */
static void json_zmp(json_t *w, const rsp_zmp_gait_report_t *r, int l)
{
#define CHK(v) (l ? NAN : (v))
    json_key(w, "zmp");
    json_begin_object(w);
    num(w, "bias_x", CHK(r->zmp_bias[0]), l);
    num(w, "bias_y", CHK(r->zmp_bias[1]), l);
    num(w, "std_x", CHK(r->zmp_std[0]), l);
    num(w, "std_y", CHK(r->zmp_std[1]), l);
    num(w, "max_error", CHK(r->zmp_err_max), l);
    num(w, "min_margin", CHK(r->min_zmp_margin), l);
    num(w, "min_margin_steady", CHK(r->min_zmp_margin_steady), l);
    num(w, "preview_error", CHK(r->preview_error), l);
    json_end_object(w);
#undef CHK
}

/* The "map" object: the nominal COB-to-COM map's figures (null without a
 * map). */
static void json_map(json_t *w, const rsp_zmp_gait_report_t *r, int have_map, int l)
{
#define MAP(v) (have_map ? (v) : NAN)
    json_key(w, "map");
    json_begin_object(w);
    num(w, "min_slope", MAP(r->map_min_slope), l);
    if (have_map)
        json_field_bool(w, "monotonic", r->map_min_slope > 0.0);
    else {
        json_key(w, "monotonic");
        json_null(w);
    }
    num(w, "off_min", MAP(r->map_off_min), l);
    num(w, "off_max", MAP(r->map_off_max), l);
    json_end_object(w);
#undef MAP
}

/* For an infeasible plan the statistics of the checks are null (the build
 * stopped before them); the map's are given when it was built. */
static void json_plan(json_t *w, const rsp_zmp_gait_report_t *r, int have_map, const char *traj)
{
    const int l = !r->feasible;
#define CHK(v) (l ? NAN : (v))
    char jn[32];
    json_field_bool(w, "feasible", r->feasible);
    json_field_bool(w, "within_limit", r->within_limit);
    if (r->reason[0])
        json_field_string(w, "reason", r->reason);
    else {
        json_key(w, "reason");
        json_null(w);
    }
    json_field_number(w, "step_length", r->step_length);
    json_field_number(w, "speed_ftmin", r->speed_ftmin);
    json_field_number(w, "speed_mps", r->speed_mps);
    json_key(w, "phases");
    json_begin_object(w);
    json_field_number(w, "t_swing", r->phases.t_swing);
    json_field_number(w, "t_transfer", r->phases.t_transfer);
    json_field_number(w, "t_lift", r->phases.t_lift);
    json_field_number(w, "cycle", r->phases.cycle);
    json_end_object(w);
    num(w, "peak_joint_velocity", l ? NAN : r->peak_joint_speed, l);
    num(w, "need", l ? NAN : r->peak_joint_speed_steady, l);
    if (r->feasible) {
        joint_name(r->peak_joint, jn, sizeof jn);
        json_field_string(w, "peak_joint", jn);
    } else {
        json_key(w, "peak_joint");
        json_null(w);
    }
    num(w, "peak_time", l ? NAN : r->peak_time, l);
    num(w, "z_c", r->z_c > 0.0 ? r->z_c : NAN, l);
    json_zmp(w, r, l);
    num(w, "com_map_error_nominal", CHK(r->com_map_error_nominal), l);
    num(w, "com_map_error", CHK(r->com_map_error), l);
    json_map(w, r, have_map, l);
    num(w, "min_clearance", CHK(r->min_clearance), l);
    num(w, "periodicity", CHK(r->periodicity), l);
    num(w, "body_speed_max", CHK(r->body_speed_max), l);
    num(w, "duration", CHK(r->duration), l);
    json_field_int(w, "samples", r->samples);
    json_field_number(w, "limit_use", r->limit_use);
    json_field_number(w, "plan_seconds", r->plan_seconds);
    json_field_string(w, "trajectory", traj); /* NULL: null */
#undef CHK
}

/* The verdict fields of a report without a plan. */
static void json_no_plan(json_t *w, const char *reason)
{
    json_field_bool(w, "feasible", 0);
    json_field_bool(w, "within_limit", 0);
    json_field_string(w, "reason", reason);
    json_field_number(w, "limit_use", 0.0);
    json_key(w, "trajectory");
    json_null(w);
}

static void human_plan(const rsp_zmp_gait_report_t *r, const char *traj, double vmax, int com_iter)
{
    char jn[32];
    printf("  phases: swing %.3f s (lift and lower %.3f s each), transfer %.3f s, cycle %.3f s\n", r->phases.t_swing,
           r->phases.t_lift, r->phases.t_transfer, r->phases.cycle);
    printf("  speed %.2f ft/min (%.4f m/s)\n", r->speed_ftmin, r->speed_mps);
    if (r->feasible) {
        joint_name(r->peak_joint, jn, sizeof jn);
        printf("  joint speed: peak %.3f rad/s over the plan (limit %.3f); need %.3f rad/s in the steady "
               "cycle (%s at t = %.3f s)\n",
               r->peak_joint_speed, vmax, r->peak_joint_speed_steady, jn, r->peak_time);
        if (r->timed)
            printf("  true ZMP at the 1 ms check of the re-timed plan: %.4f m inside the support\n",
                   r->min_zmp_margin_timed);
        else
            printf("  ZMP (true - cart-table, z_c %.4f m): bias x %.4f y %.4f m, std x %.4f y %.4f m, max %.4f m;\n"
                   "    support margin min %.4f m (steady cycle %.4f m); preview error %.2e m\n",
                   r->z_c, r->zmp_bias[0], r->zmp_bias[1], r->zmp_std[0], r->zmp_std[1], r->zmp_err_max,
                   r->min_zmp_margin, r->min_zmp_margin_steady, r->preview_error);
        printf("  COB-to-COM map: min slope %.4f (%s), COM - COB x %.4f..%.4f m; COM error %.4f m nominal, "
               "%.4f m after %d corrections\n",
               r->map_min_slope, r->map_min_slope > 0.0 ? "monotonic" : "NOT monotonic", r->map_off_min,
               r->map_off_max, r->com_map_error_nominal, r->com_map_error, com_iter);
        printf("  clearance %.4f m, periodicity %.2e rad, duration %.3f s (%d samples), planned in %.2f s\n",
               r->min_clearance, r->periodicity, r->duration, r->samples, r->plan_seconds);
    } else {
        printf("  planned in %.2f s (%d samples)\n", r->plan_seconds, r->samples);
    }
    if (r->within_limit)
        printf("  feasible and within the limit\n");
    else if (r->feasible)
        printf("  feasible but NOT within the limit: %s\n", r->reason[0] ? r->reason : "peak above v_max");
    else
        printf("  NOT feasible: %s\n", r->reason[0] ? r->reason : "(no reason given)");
    if (traj)
        printf("  trajectory: %s\n", traj);
}

/* Where the shape came from: the table's grid point, or the search. */
typedef struct shape_source {
    int table;
    double grid_vmax, grid_amax;
    char why[240]; /* why the search ran, when a table was there */
} shape_source_t;

/* The JSON report of an optimal plan. Returns 0, or -1 on a write error. */
static int json_optimal(const rsp_zmp_gait_params_t *P, const rsp_zmp_optimal_params_t *po,
                        const rsp_zmp_optimal_result_t *res, const rsp_zmp_gait_report_t *rp,
                        const rsp_zmp_plan_t *plan, const char *timing, const char *written, int L_given,
                        const shape_source_t *src)
{
    json_t w;
    json_init(&w, stdout);
    json_begin_object(&w);
    json_field_number(&w, "vmax", P->legs.v_max);
    json_field_limit(&w, "amax", P->legs.a_max);
    json_field_int(&w, "family", P->legs.family);
    json_field_number(&w, "step_height", P->legs.step_height);
    json_field_string(&w, "timing_rule", "optimal");
    json_field_string(&w, "timing", timing);
    json_field_int(&w, "cycles", P->cycles);
    json_key(&w, "search");
    json_begin_object(&w);
    json_field_string(&w, "shape_source", src->table ? "table" : "search");
    if (src->table) {
        json_field_number(&w, "table_vmax", src->grid_vmax);
        json_field_number(&w, "table_amax", src->grid_amax);
    } else if (src->why[0]) {
        json_field_string(&w, "table_not_used", src->why);
    }
    json_field_int(&w, "evaluations", res->evals);
    json_field_int(&w, "feasible_evaluations", res->feasible_evals);
    json_field_number(&w, "seconds", res->seconds);
    json_field_bool(&w, "step_length_given", L_given);
    if (res->found) {
        json_field_number(&w, "step_length", res->shape[RSP_ZMP_SHAPE_L]);
        json_field_number(&w, "nominal_t_swing", res->timing.t_swing);
        json_field_number(&w, "nominal_t_transfer", res->timing.t_transfer);
        json_field_number(&w, "nominal_lift_share", res->timing.lift_share);
        json_field_number(&w, "swing_overlap", po->swing_overlap);
    } else {
        json_field_string(&w, "reason", res->reason);
    }
    json_end_object(&w);
    if (res->found) {
        json_plan(&w, rp, rsp_zmp_plan_map(plan, NULL, NULL) > 0, written);
        json_field_number(&w, "peak_joint_acceleration", rp->peak_joint_accel);
        json_field_number(&w, "min_zmp_margin_timed", rp->min_zmp_margin_timed);
        json_key(&w, "nominal_phases");
        json_begin_object(&w);
        json_field_number(&w, "t_swing", rp->phases_nominal.t_swing);
        json_field_number(&w, "t_transfer", rp->phases_nominal.t_transfer);
        json_field_number(&w, "t_lift", rp->phases_nominal.t_lift);
        json_end_object(&w);
        json_key(&w, "bound_by");
        json_begin_object(&w);
        static const char *names[6] = {"none", "speed", "accel", "zmp", "friction", "normal"};
        for (int k = 0; k < 6; k++)
            json_field_int(&w, names[k], rp->timing.bind_count[k]);
        json_end_object(&w);
    } else {
        json_no_plan(&w, res->reason);
    }
    json_end_object(&w);
    json_newline(&w);
    return json_status(&w) ? -1 : 0;
}

/* The tabulated shape for P, if DIR has the table of P's family and step
 * height and it covers P's limits; 1 when found (res filled), 0 if not
 * (src->why says why, when a table was there). */
static int table_shape(const rsp_model_t *model, const rsp_ik_table_t *T, const char *tables,
                       const rsp_zmp_gait_params_t *P, rsp_zmp_optimal_result_t *res, shape_source_t *src)
{
    memset(res, 0, sizeof *res);
    char path[4200];
    const int mm = (int)lround(P->legs.step_height * 1000.0);
    if (snprintf(path, sizeof path, "%s/zmp_shapes_family%d_h%03d.rspt", tables, P->legs.family, mm) >=
            (int)sizeof path ||
        access(path, F_OK) != 0)
        return 0;
    rsp_err_t err;
    rsp_err_clear(&err);
    rsp_zmp_shape_table_t *st = NULL;
    int found = 0;
    if (!rsp_zmp_shape_table_open(model, T, path, &st, &err) &&
        !rsp_zmp_shape_table_lookup(st, P, res, &src->grid_vmax, &src->grid_amax, &err) && res->found)
        found = src->table = 1;
    else
        snprintf(src->why, sizeof src->why, "%.230s", res->found || err.message[0] ? err.message : res->reason);
    rsp_zmp_shape_table_close(st);
    return found;
}

/* The default model and the IK table DIR/ik_familyF.rspt; check_family:
 * the table must be of family F. Returns -1 to go on (both open), else the
 * exit status (nothing left open). */
static int open_model_table(const char *tables, int family, int check_family, rsp_model_t **model,
                            rsp_ik_table_t **T, rsp_err_t *err)
{
    char tpath[4200];
    if (snprintf(tpath, sizeof tpath, "%s/ik_family%d.rspt", tables, family) >= (int)sizeof tpath) {
        cli_error(PROG, "--tables: path too long");
        return CLI_EXIT_USAGE;
    }
    *model = cli_default_model(PROG);
    if (!*model)
        return 1;
    if (rsp_ik_table_open(*model, tpath, T, err)) {
        cli_error(PROG, "%s\n  (build the tables with `make tables`, or `rsp-precompute ik --family %d --out %s`)",
                  err->message, family, tpath);
        rsp_model_destroy(*model);
        return 1;
    }
    if (check_family && rsp_ik_table_family(*T) != family) {
        cli_error(PROG, "%s is for family %d, not the requested family %d", tpath, rsp_ik_table_family(*T), family);
        rsp_ik_table_close(*T);
        rsp_model_destroy(*model);
        return CLI_EXIT_USAGE;
    }
    return -1;
}

/* One OPTIMAL run: the search's parameters, the shape found and where it
 * came from, the plan's report, and the search and final plans. */
typedef struct optimal_run {
    rsp_zmp_optimal_params_t o;
    rsp_zmp_optimal_result_t res;
    shape_source_t src;
    rsp_zmp_gait_report_t r;
    rsp_zmp_plan_t *search, *plan;
} optimal_run_t;

/* The shape from the table or the search (L fixed when not NAN), applied
 * to P, then the plan built. Returns 0 (u->res.found: whether a shape was
 * found) or the error. */
static int optimal_plan(optimal_run_t *u, const rsp_model_t *model, const rsp_ik_table_t *T, const char *tables,
                        rsp_zmp_gait_params_t *P, double L, int force_search, rsp_err_t *err)
{
    rsp_zmp_optimal_params_t *o = &u->o;
    rsp_zmp_optimal_params_default(o);
    if (!isnan(L))
        o->lo[RSP_ZMP_SHAPE_L] = o->hi[RSP_ZMP_SHAPE_L] = o->start[RSP_ZMP_SHAPE_L] = L;
    /* A search plan holds o.cycles cycles of the longest nominal timing. */
    const double longest = 2.0 * o->hi[RSP_ZMP_SHAPE_TS] * (1.0 + o->hi[RSP_ZMP_SHAPE_K]);
    int rc = 0;
    if (force_search || !isnan(L) || !table_shape(model, T, tables, P, &u->res, &u->src)) {
        rc = rsp_zmp_plan_create(
            model, T, (int)((P->t_start + o->cycles * longest + P->t_stop) / P->preview.dt) + 8, &u->search, err);
        if (!rc)
            rc = rsp_zmp_optimal_search(u->search, P, o, &u->res, err);
    }
    if (!rc && u->res.found) {
        rsp_zmp_optimal_apply(&u->res, o, P);
        rsp_zmp_phases_t ph;
        rc = rsp_zmp_timing_eval(&P->timing, P->step_length, &ph, err);
        if (!rc)
            rc = rsp_zmp_plan_create(model, T,
                                     (int)((P->t_start + P->cycles * ph.cycle + P->t_stop) / P->preview.dt) + 8,
                                     &u->plan, err);
        if (!rc)
            rc = rsp_zmp_plan_build(u->plan, P, &u->r, err);
    }
    return rc;
}

/* The human summary of an OPTIMAL run. */
static void optimal_human(const rsp_zmp_gait_params_t *P, const optimal_run_t *u, const char *timing,
                          const char *written)
{
    const rsp_zmp_optimal_result_t *res = &u->res;
    const rsp_zmp_gait_report_t *r = &u->r;
    printf("two-at-a-time ZMP gait, optimal timing: family %d, H %.3f m, v_max %.3f rad/s, a_max %.3g rad/s^2, "
           "%d cycles\n",
           P->legs.family, P->legs.step_height, P->legs.v_max, P->legs.a_max, P->cycles);
    if (u->src.table)
        printf("  shape from the table at %.3g rad/s, %.3g rad/s^2 (tabulated %.2f ft/min)\n", u->src.grid_vmax,
               u->src.grid_amax, res->speed_mps * 60.0 / 0.3048);
    else
        printf("  shape search: %d candidates (%d feasible) in %.2f s%s%s\n", res->evals, res->feasible_evals,
               res->seconds, u->src.why[0] ? "; table not used: " : "", u->src.why);
    if (res->found) {
        printf("  step length %.3f m; path from %s\n", r->step_length, timing);
        human_plan(r, written, P->legs.v_max, P->com_iterations);
        printf("  limit use %.1f %% of the steady cycle; peak acceleration %.2f rad/s^2; true ZMP %.4f m inside\n",
               100.0 * r->limit_use, r->peak_joint_accel, r->min_zmp_margin_timed);
    } else {
        printf("  %s\n", res->reason);
    }
}

/* The OPTIMAL rule: the shape from the table or the search (L fixed when
 * given), then the plan. */
static int run_optimal(rsp_zmp_gait_params_t *P, double L, const char *tables, const char *traj, double dt, int json,
                       int force_search)
{
    rsp_err_t err;
    rsp_err_clear(&err);
    rsp_model_t *model = NULL;
    rsp_ik_table_t *T = NULL;
    int status = open_model_table(tables, P->legs.family, 0, &model, &T, &err);
    if (status >= 0)
        return status;
    optimal_run_t u;
    memset(&u, 0, sizeof u);
    const int rc = optimal_plan(&u, model, T, tables, P, L, force_search, &err);
    status = 0;
    if (rc) {
        cli_error(PROG, "%s", err.message);
        status = rc == RSP_EINVAL ? CLI_EXIT_USAGE : 1;
    }
    const int ok = !rc && u.res.found && u.r.within_limit;
    const char *written = NULL;
    if (!rc && traj) {
        if (ok && !trajectory_write_csv(traj, rsp_zmp_plan_duration(u.plan), dt, sample_zmp, u.plan))
            written = traj;
        else {
            cli_error(PROG, ok ? "cannot write %s" : "--trajectory-out %s not written: no feasible plan", traj);
            status = 1;
        }
    }
    if (!rc && !ok)
        status = 1;
    char timing[240];
    rsp_zmp_timing_describe(&P->timing, timing, sizeof timing);
    if (!rc && json) {
        if (json_optimal(P, &u.o, &u.res, &u.r, u.plan, timing, written, isnan(L) ? 0 : 1, &u.src))
            status = 1;
    } else if (!rc) {
        optimal_human(P, &u, timing, written);
    }
    rsp_zmp_plan_destroy(u.plan);
    rsp_zmp_plan_destroy(u.search);
    rsp_ik_table_close(T);
    rsp_model_destroy(model);
    return status;
}

/* rsp-zmp's flags. */
typedef struct zmp_cli {
    rsp_zmp_timing_rule_t rule;
    int family, cycles, com_iter, json, have_vmax, have_L, force_search;
    double vmax, L, H, dt, amax;
    const char *tables, *traj;
} zmp_cli_t;

/* The flags into *o (defaults first): -1 to go on, else the exit status. */
static int parse_args(int argc, char **argv, int default_family, zmp_cli_t *o)
{
    *o = (zmp_cli_t){RSP_ZMP_TIMING_OPTIMAL, default_family, 4, 0, 0, 0, 0, 0, 0.0, 0.0, 0.06, 0.01, RSP_AMAX_DEFAULT,
                     NULL, NULL};
    for (int i = 1; i < argc;) {
        const char *a = argv[i], *v = NULL;
        if (cli_is_flag(a, "--help") || cli_is_flag(a, "-h")) {
            usage(stdout);
            return 0;
        } else if (cli_is_flag(a, "--vmax")) {
            if (cli_take_double_in(PROG, argc, argv, &i, &o->vmax, 0.01, 100.0))
                return CLI_EXIT_USAGE;
            o->have_vmax = 1;
        } else if (cli_is_flag(a, "--amax")) {
            if (cli_take_limit_or_inf(PROG, argc, argv, &i, &o->amax, RSP_AMAX_MIN, RSP_AMAX_MAX))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--step-length")) {
            if (cli_take_double_in(PROG, argc, argv, &i, &o->L, 0.01, 1.0))
                return CLI_EXIT_USAGE;
            o->have_L = 1;
        } else if (cli_is_flag(a, "--timing")) {
            if (cli_take_string(PROG, argc, argv, &i, &v))
                return CLI_EXIT_USAGE;
            if (rsp_zmp_timing_from_name(v, &o->rule)) {
                cli_error(PROG, "--timing expects optimal, fixed, foot-speed or sqrt, got '%s'", v);
                return CLI_EXIT_USAGE;
            }
        } else if (cli_is_flag(a, "--step-height")) {
            if (cli_take_double_in(PROG, argc, argv, &i, &o->H, 0.01, 0.3))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--family")) {
            if (cli_take_int_in(PROG, argc, argv, &i, &o->family, 1, 8))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--cycles")) {
            if (cli_take_int_in(PROG, argc, argv, &i, &o->cycles, 1, 100))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--com-iterations")) {
            if (cli_take_int_in(PROG, argc, argv, &i, &o->com_iter, 0, 10))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--tables") || cli_is_flag(a, "--trajectory-out")) {
            if (cli_take_path(PROG, argc, argv, &i, &v))
                return CLI_EXIT_USAGE;
            if (!strcmp(a, "--tables"))
                o->tables = v;
            else
                o->traj = v;
        } else if (cli_is_flag(a, "--dt")) {
            if (cli_take_double_in(PROG, argc, argv, &i, &o->dt, 1e-4, 0.01))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--json")) {
            o->json = 1;
            i++;
        } else if (cli_is_flag(a, "--search")) {
            o->force_search = 1;
            i++;
        } else {
            cli_error(PROG, "unknown argument '%s' (see --help)", a);
            return CLI_EXIT_USAGE;
        }
    }
    if (!o->have_vmax) {
        cli_error(PROG, "--vmax is required (see --help)");
        return CLI_EXIT_USAGE;
    }

    return -1;
}

/* The rule's report as one JSON object. Returns 0, or -1 on a write error. */
static int rule_json(const rsp_zmp_gait_params_t *P, const zmp_cli_t *o, const sweep_info_t *sw,
                     const rsp_zmp_gait_report_t *r, const rsp_zmp_plan_t *plan, int have_plan, const char *reason,
                     const char *written, const char *timing)
{
    json_t w;
    json_init(&w, stdout);
    json_begin_object(&w);
    json_field_number(&w, "vmax", o->vmax);
    json_field_limit(&w, "amax", P->legs.a_max); /* the rules do not use it */
    json_field_int(&w, "family", o->family);
    json_field_number(&w, "step_height", o->H);
    json_field_string(&w, "timing_rule", rsp_zmp_timing_name(o->rule));
    json_field_string(&w, "timing", timing);
    json_field_int(&w, "cycles", o->cycles);
    json_field_int(&w, "com_iterations", o->com_iter);
    json_field_bool(&w, "chosen_from_sweep", !o->have_L);
    if (!o->have_L) {
        if (have_plan) {
            json_field_number(&w, "sweep_need", sw->best_need);
            json_key(&w, "passed_over");
            json_number_array(&w, sw->passed, sw->passed_over);
        }
        json_sweep(&w, sw);
    }
    if (have_plan) {
        json_plan(&w, r, rsp_zmp_plan_map(plan, NULL, NULL) > 0, written);
    } else {
        json_no_plan(&w, reason);
    }
    json_end_object(&w);
    json_newline(&w);
    return json_status(&w) ? -1 : 0;
}

/* The rule's human summary. */
static void rule_human(const zmp_cli_t *o, const sweep_info_t *sw, const rsp_zmp_gait_report_t *r, int have_plan,
                       const char *reason, const char *written, const char *timing)
{
    printf("two-at-a-time ZMP gait: family %d, H %.3f m, v_max %.3f rad/s, %d cycles, %d COM corrections\n",
           o->family, o->H, o->vmax, o->cycles, o->com_iter);
    printf("  timing %s\n", timing);
    if (!o->have_L) {
        printf("  sweep of L = %.2f..%.2f m: %d of %d feasible", sweep_length(0), sweep_length(SWEEP_N - 1),
               sw->feasible_points, SWEEP_N);
        if (sw->min_i >= 0)
            printf(", smallest need %.3f rad/s at L = %.2f m", sw->min_need, sw->min_need_L);
        printf(" (%.1f s)\n", sw->seconds);
    }
    if (have_plan) {
        if (o->have_L)
            printf("  step length %.3f m (given)\n", r->step_length);
        else
            printf("  step length %.3f m: the fastest with need <= %.3f rad/s (sweep need %.3f rad/s)\n",
                   r->step_length, o->vmax, sw->best_need);
        for (int i = 0; i < sw->passed_over; i++)
            printf("  (L = %.2f m passed over: its need is within the limit, but its %d-cycle plan with the "
                   "standing start and stop peaks above it)\n",
                   sw->passed[i], o->cycles);
        human_plan(r, written, o->vmax, o->com_iter);
    } else {
        printf("  %s\n", reason);
    }
}

/* The rule's report: one JSON object, or the human summary. Returns the
 * exit status given, or 1 when the JSON could not be written whole. */
static int report_rule(const rsp_zmp_gait_params_t *P, const zmp_cli_t *o, const sweep_info_t *sw,
                       const rsp_zmp_gait_report_t *r, const rsp_zmp_plan_t *plan, int have_plan,
                       const char *reason, const char *written, int status)
{
    char timing[200];
    rsp_zmp_timing_describe(&P->timing, timing, sizeof timing);
    if (o->json)
        return rule_json(P, o, sw, r, plan, have_plan, reason, written, timing) ? 1 : status;
    rule_human(o, sw, r, have_plan, reason, written, timing);
    return status;
}

/* Samples the plan buffer must hold: the one plan, or every sweep plan
 * (its own cycle counts) and the chosen one. Returns -1 to go on (the count
 * in *need), else the exit status. */
static int rule_capacity(const rsp_zmp_gait_params_t *P, const zmp_cli_t *o, double *need, rsp_err_t *err)
{
    const int cycles = o->cycles, have_L = o->have_L;
    double need_samples = 0.0, s;
    const int nL = have_L ? 1 : SWEEP_N;
    for (int i = 0; i < nL; i++) {
        const double Li = have_L ? o->L : sweep_length(i);
        int c = cycles;
        if (plan_samples(P, Li, c, &s, err)) {
            cli_error(PROG, "%s", err->message);
            return CLI_EXIT_USAGE;
        }
        need_samples = fmax(need_samples, s);
        if (!have_L) {
            if (rsp_zmp_steady_cycles(P, Li, &c, err) || plan_samples(P, Li, c, &s, err)) {
                cli_error(PROG, "%s", err->message);
                return CLI_EXIT_USAGE;
            }
            need_samples = fmax(need_samples, s);
        }
    }
    if (need_samples > (double)(1 << 22)) {
        cli_error(PROG, "the plan would need %.0f samples (at most %d); use fewer --cycles", need_samples, 1 << 22);
        return CLI_EXIT_USAGE;
    }
    *need = need_samples;
    return -1;
}

/* The need sweep over the step lengths: its figures in *sw and the fastest
 * step length whose need is within vmax into P. Returns the sweep's error. */
static int rule_sweep(rsp_zmp_plan_t *plan, rsp_zmp_gait_params_t *P, double vmax, rsp_zmp_sweep_point_t *pts,
                      sweep_info_t *sw, rsp_err_t *err)
{
    double Ls[SWEEP_N];
    for (int i = 0; i < SWEEP_N; i++)
        Ls[i] = sweep_length(i);
    const double t0 = rsp_clock_s();
    const int rc = rsp_zmp_need_sweep(plan, P, Ls, SWEEP_N, pts, err);
    sw->ran = 1;
    sw->seconds = rsp_clock_s() - t0;
    if (!rc) {
        for (int i = 0; i < SWEEP_N; i++)
            sw->feasible_points += pts[i].feasible;
        sw->best = rsp_zmp_best_at_limit(pts, SWEEP_N, vmax);
        sw->min_i = rsp_zmp_min_need(pts, SWEEP_N);
        if (sw->min_i >= 0) {
            sw->min_need = pts[sw->min_i].need;
            sw->min_need_L = pts[sw->min_i].step_length;
        }
        if (sw->best >= 0) {
            sw->best_need = pts[sw->best].need;
            P->step_length = pts[sw->best].step_length;
        }
    }
    return rc;
}

/* The sweep's need is the steady cycle's peak; the N-cycle plan's
 * standing start and stop can add up to ~0.01 rad/s to its whole-plan
 * peak. If that puts the chosen L over V, take the next-fastest L whose
 * need is at most V (in the sweep's order), and if none is within V,
 * report the first choice. */
static int rule_pass_over(rsp_zmp_plan_t *plan, rsp_zmp_gait_params_t *P, double vmax,
                          const rsp_zmp_sweep_point_t *pts, sweep_info_t *sw, rsp_zmp_gait_report_t *r,
                          rsp_err_t *err)
{
    int rc = 0;
    rsp_zmp_sweep_point_t cand[SWEEP_N];
    memcpy(cand, pts, sizeof cand);
    for (int i = sw->best; !rc && i >= 0 && !r->within_limit; i = rsp_zmp_best_at_limit(cand, SWEEP_N, vmax)) {
        if (i != sw->best) {
            P->step_length = pts[i].step_length;
            rc = rsp_zmp_plan_build(plan, P, r, err);
            if (!rc && r->within_limit) {
                sw->best = i;
                sw->best_need = pts[i].need;
                break;
            }
        }
        if (sw->passed_over < SWEEP_N)
            sw->passed[sw->passed_over++] = pts[i].step_length;
        cand[i].feasible = 0;
    }
    if (!rc && !r->within_limit) { /* none: back to the first choice */
        sw->passed_over = 0;
        P->step_length = pts[sw->best].step_length;
        rc = rsp_zmp_plan_build(plan, P, r, err);
    }
    return rc;
}

/* Why the sweep left no plan: the least need above vmax, or no step length
 * feasible at all. */
static void rule_no_plan_reason(const sweep_info_t *sw, const rsp_zmp_sweep_point_t *pts, double vmax, char *reason,
                                size_t n)
{
    if (sw->min_i >= 0)
        snprintf(reason, n,
                 "no step length is feasible at %.2f rad/s: the gait needs at least %.3f rad/s (at L = %.2f m)",
                 vmax, sw->min_need, sw->min_need_L);
    else
        snprintf(reason, n, "no step length in %.2f..%.2f m is feasible at all (L = %.2f m: %.200s)",
                 sweep_length(0), sweep_length(SWEEP_N - 1), sweep_length(0), pts[0].reason);
}

/* --trajectory-out: the plan's CSV when it is within the limit (ok).
 * Returns the path written or NULL; *status 1 when the write fails. */
static const char *write_trajectory(const char *traj, double dt, rsp_zmp_plan_t *plan, int ok, int *status)
{
    if (!traj)
        return NULL;
    if (!ok) {
        cli_error(PROG, "--trajectory-out %s not written: no feasible plan within the limit", traj);
        return NULL;
    }
    if (trajectory_write_csv(traj, rsp_zmp_plan_duration(plan), dt, sample_zmp, plan)) {
        cli_error(PROG, "cannot write %s", traj);
        *status = 1;
        return NULL;
    }
    return traj;
}

/* A timing rule (fixed, foot-speed, sqrt): the plan at the given step length,
 * or the need swept over the lengths and the fastest within the limit
 * planned; then the report. Returns the exit status. */
static int run_rule(rsp_zmp_gait_params_t *Pp, const zmp_cli_t *o, const char *tables)
{
    const int have_L = o->have_L;
    const double vmax = o->vmax;
    rsp_zmp_gait_params_t P = *Pp;
    rsp_err_t err;
    rsp_err_clear(&err);
    double need_samples = 0.0;
    int status = rule_capacity(&P, o, &need_samples, &err);
    if (status >= 0)
        return status;
    rsp_model_t *model = NULL;
    rsp_ik_table_t *T = NULL;
    if ((status = open_model_table(tables, o->family, 1, &model, &T, &err)) >= 0)
        return status;
    rsp_zmp_plan_t *plan = NULL;
    int rc = rsp_zmp_plan_create(model, T, (int)need_samples, &plan, &err);

    sweep_info_t sw;
    memset(&sw, 0, sizeof sw);
    sw.best = sw.min_i = -1;
    static rsp_zmp_sweep_point_t pts[SWEEP_N];
    if (!rc && !have_L)
        rc = rule_sweep(plan, &P, vmax, pts, &sw, &err);
    rsp_zmp_gait_report_t r;
    memset(&r, 0, sizeof r);
    const int have_plan = !rc && (have_L || sw.best >= 0);
    if (have_plan)
        rc = rsp_zmp_plan_build(plan, &P, &r, &err);
    if (!rc && have_plan && !have_L && !r.within_limit && r.feasible)
        rc = rule_pass_over(plan, &P, vmax, pts, &sw, &r, &err);

    status = 0;
    if (rc) {
        cli_error(PROG, "%s", err.message);
        status = rc == RSP_EINVAL ? CLI_EXIT_USAGE : 1;
    } else {
        char reason[400] = "";
        if (!have_plan) {
            rule_no_plan_reason(&sw, pts, vmax, reason, sizeof reason);
            status = 1;
        } else if (!r.within_limit) {
            status = 1;
        }
        const char *written = write_trajectory(o->traj, o->dt, plan, have_plan && r.within_limit, &status);
        status = report_rule(&P, o, &sw, &r, plan, have_plan, reason, written, status);
    }
    rsp_zmp_plan_destroy(plan);
    rsp_ik_table_close(T);
    rsp_model_destroy(model);
    return status;
}

int main(int argc, char **argv)
{
    if (cli_version(PROG, argc, argv))
        return 0;
    rsp_zmp_gait_params_t P;
    rsp_zmp_gait_params_default(&P);
    zmp_cli_t o;
    const int prc = parse_args(argc, argv, P.legs.family, &o);
    if (prc >= 0)
        return prc;
    const rsp_zmp_timing_rule_t rule = o.rule;
    const int family = o.family, cycles = o.cycles, com_iter = o.com_iter, json = o.json, have_L = o.have_L;
    const double vmax = o.vmax, L = o.L, H = o.H, dt = o.dt, amax = o.amax;
    const char *tables = o.tables, *traj = o.traj;
    const int force_search = o.force_search;
    P.legs.v_max = vmax;
    P.legs.a_max = amax;
    P.legs.family = family;
    P.legs.step_height = H;
    rsp_zmp_timing_default(&P.timing, rule);
    P.timing.step_height = H;
    P.cycles = cycles;
    P.com_iterations = com_iter;
    if (have_L)
        P.step_length = L;

    char tdir[4096];
    tables = cli_tables_dir(tables, tdir, sizeof tdir);
    if (rule == RSP_ZMP_TIMING_OPTIMAL)
        return run_optimal(&P, have_L ? L : NAN, tables, traj, dt, json, force_search);
    return run_rule(&P, &o, tables);
}
