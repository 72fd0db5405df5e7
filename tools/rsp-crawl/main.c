/* rsp-crawl: plan the one-at-a-time crawl gait and report its timing and
 * speed (Ha & Byl sec. III.B-C, eq. (4); rsp_crawl_planner.h).
 *   rsp-crawl --vmax V --method vi|gradient-vi|gradient-heuristic|polish|vi-polish|rrt
 *             [--family F] [--step-height H] [--step-length L] [--json]
 *             [--trajectory-out FILE.csv] [--dt DT] [--cycles N] ...
 * Exit codes: 0 ok, 1 no feasible gait or runtime failure, 2 bad arguments. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli_args.h"
#include "json_out.h"
#include "rsp/rsp_crawl_planner.h"
#include "crawl_snapshot.h"
#include "trajectory_csv.h"
#include "vi_paths.h"

static const char *PROG = "rsp-crawl";

static void usage(FILE *o)
{
    fprintf(o,
            "usage: rsp-crawl --vmax V [--amax A|inf] [--no-zmp]\n"
            "                 [--method vi|gradient-vi|gradient-heuristic|polish|vi-polish|rrt]\n"
            "                 [--family F] [--step-height H] [--step-length L] [--json]\n"
            "                 [--cycle paper|moving] [--swing-advance B] [--zmp-margin M]\n"
            "                 [--tables DIR | --vi PREFIX] [--iterations N] [--seed S]\n"
            "                 [--polish-cpu SEC] [--polish-spans M] [--cycle-polish N]\n"
            "                 [--rrt-star] [--rrt-iterations N] [--obstacle X,Y,Z,DX,DY,DZ]...\n"
            "                 [--trajectory-out FILE.csv] [--snapshot FILE.png]\n"
            "                 [--dt DT]\n"
            "                 [--cycles N]\n"
            "  Plans the crawl of the front-right swing (others mirrored) for joint-speed\n"
            "  limit V (rad/s) from the value-iteration tables of IK family F (default 3,\n"
            "  the paper's 8th) and step height H (m, default 0.06): DIR/vi_familyF_hHHH\n"
            "  (HHH in mm; DIR default $RSP_TABLES, else the build tree's tables/default\n"
            "  or the installed share/rsp/tables; `make tables`) or PREFIX\n"
            "  (.value.rspt/.policy.rspt). --step-length must be one of the table's lengths;\n"
            "  without it the table's fastest VI length is used, and for polish the fastest\n"
            "  polished crawl found (vi-polish at every length, the whole method at the 3\n"
            "  fastest; the search is reported). Method default: polish.\n"
            "  --cycle: moving (default) moves the body forward during each swing's free part\n"
            "  too, by B (--swing-advance, m, at most b_max = (L - 4 mm)/3, so that every\n"
            "  shift keeps 1 mm; default the largest of 1, 3/4, 1/2, 1/4 of b_max whose VI\n"
            "  cycle is feasible, else the paper's cycle), and each shift by (L - 3B)/4: a\n"
            "  stride of L + B per cycle. paper: the body still in swings\n"
            "  (Fig. 6). --zmp-margin M: the true ZMP's margin inside the support (m,\n"
            "  default 0.01; the moving cycle keeps at least 0.03, see rsp_crawl_planner.h).\n"
            "  --iterations/--seed: the gradient search (default 300, 1; the seed also the\n"
            "  whole-cycle polish's). --polish-cpu:\n"
            "  Ipopt max_cpu_time (default 1 s); --polish-spans: B-spline spans (default 10).\n"
            "  --cycle-polish N: polish then re-shapes the polished swing and paces the body\n"
            "  against the whole cycle's timed length, N candidates (default 120, 0: off).\n"
            "  rrt: the RRT baseline on OMPL, RRT-Connect (--rrt-star: RRT*) in the swing\n"
            "  leg's joint space between the VI path's footholds, shortcut-smoothed;\n"
            "  --seed S (default 1) repeats it exactly; --rrt-iterations: the planner's\n"
            "  iterations (default 20000, RRT* 10000).\n"
            "  --obstacle (repeatable, at most 8): a box, centre X,Y,Z and sizes DX,DY,DZ (m)\n"
            "  in the world frame (ground z = 0, body at x = 0 when the crawl starts, walking\n"
            "  +x) that every link clears by the clearance margin over the --cycles cycles;\n"
            "  rrt plans around it, the others keep to it or say no cycle clears it.\n"
            "  --snapshot draws the planned FR swing (nearest the first box) with the boxes.\n"
            "  The cycle is timed at V and the joint acceleration limit A (rad/s^2, default\n"
            "  20; inf: none) with the true ZMP kept inside the support (--no-zmp: not; the\n"
            "  static COM margin is checked either way). --amax inf --no-zmp is the paper's\n"
            "  saturation rule (the fastest joint at V, velocity changing instantly).\n"
            "  Prints step length, swing, lift, lower and\n"
            "  shift times and the gait speed (speed_ftmin, speed_mps), as JSON with --json.\n"
            "  --trajectory-out writes N cycles (default 1) every DT s (default 0.01, at\n"
            "  most 0.01) plus the exact end: t, body_x, body_y, body_z, body_yaw,\n"
            "  FR_q1..FR_q7, FL_q1.., RR_q1.., RL_q1.. (SI, world body pose, x forward).\n"
            "  Exit status: 0 ok, 1 no feasible gait or failure, 2 bad arguments.\n");
}


static void json_report(json_t *w, const rsp_crawl_report_t *r)
{
    json_field_number(w, "step_length", r->step_length);
    json_field_number(w, "swing_advance", r->swing_advance);
    json_field_number(w, "stride", r->stride);
    json_field_number(w, "t_swing", r->t_swing);
    json_field_number(w, "t_lift", r->t_lift);
    json_field_number(w, "t_free", r->t_free);
    json_field_number(w, "t_lower", r->t_lower);
    json_field_number(w, "t_shift", r->t_shift_total);
    json_key(w, "t_shift_each");
    json_number_array(w, r->t_shift, 4);
    json_field_number(w, "cycle_time", r->cycle_time);
    json_field_number(w, "speed_mps", r->speed_mps);
    json_field_number(w, "speed_ftmin", r->speed_ftmin);
    json_field_number(w, "com_margin", r->min_com_margin);
    json_field_number(w, "clearance", r->min_clearance);
    json_field_number(w, "yaw_start", r->psi_s);
    json_field_number(w, "yaw_end", r->psi_e);
    json_field_number(w, "limit_use", r->limit_use);
    json_key(w, "t_swing_each");
    json_number_array(w, r->t_swing_leg, 4);
    json_key(w, "timing");
    json_begin_object(w);
    json_field_bool(w, "checked_1ms", r->timed_checked);
    json_field_number(w, "zmp_margin", r->zmp_margin);
    json_field_number(w, "peak_speed", r->peak_speed);
    json_field_number(w, "peak_accel", r->peak_accel);
    /* without the ZMP constraint the check has no support margin to report */
    if (isfinite(r->min_zmp_margin))
        json_field_number(w, "min_zmp_margin", r->min_zmp_margin);
    else {
        json_key(w, "min_zmp_margin");
        json_null(w);
    }
    json_field_number(w, "max_friction", r->max_friction);
    json_field_int(w, "grid_points", r->timing.points);
    json_key(w, "bound_by");
    json_begin_object(w);
    static const char *names[6] = {"none", "speed", "accel", "zmp", "friction", "normal"};
    for (int k = 0; k < 6; k++)
        json_field_int(w, names[k], r->timing.bind_count[k]);
    json_end_object(w);
    json_end_object(w);
}

static void json_gradient(json_t *w, const char *key, const rsp_gradient_report_t *g)
{
    json_key(w, key);
    json_begin_object(w);
    json_field_int(w, "iterations", g->iterations);
    json_field_int(w, "accepted", g->accepted);
    json_field_bool(w, "start_feasible", g->start_feasible);
    json_field_number(w, "speed_start_ftmin", g->speed_start * RSP_FTMIN_PER_MPS);
    json_field_number(w, "speed_best_ftmin", g->speed_best * RSP_FTMIN_PER_MPS);
    json_end_object(w);
}

/* The result as one JSON object on stdout; 0, or 1 if it could not be
 * written whole. */
static int json_result(const rsp_crawl_result_t *res, const rsp_crawl_params_t *bp, const rsp_crawl_request_t *rqp,
                       int zmp, const char *traj)
{
    const rsp_crawl_params_t base = *bp;
    const rsp_crawl_request_t rq = *rqp;
    const rsp_crawl_report_t *r = &res->report;
    json_t w;
    json_init(&w, stdout);
    json_begin_object(&w);
    json_field_string(&w, "method", rsp_crawl_method_name(res->method));
    json_field_string(&w, "cycle", rsp_crawl_cycle_name(res->cycle));
    if (res->cycle_fallback)
        json_field_string(&w, "cycle_fallback", res->cycle_reason);
    json_field_int(&w, "family", base.swing.family);
    json_field_number(&w, "step_height", base.swing.step_height);
    json_field_number(&w, "vmax", rq.v_max);
    json_field_limit(&w, "amax", rq.a_max);
    json_field_bool(&w, "zmp_constraint", zmp);
    json_report(&w, r);
    json_field_number(&w, "vi_value", res->vi_value);
    json_field_number(&w, "speed_vi_ftmin", res->speed_vi * RSP_FTMIN_PER_MPS);
    if (res->method == RSP_CRAWL_GRADIENT_VI || res->method == RSP_CRAWL_POLISH)
        json_gradient(&w, "gradient_vi", &res->grad_vi);
    if (res->method == RSP_CRAWL_GRADIENT_HEURISTIC || res->method == RSP_CRAWL_POLISH) {
        json_gradient(&w, "gradient_heuristic", &res->grad_heuristic);
        json_field_string(&w, "heuristic_yaw", res->heuristic_stance_yaw   ? "stance"
                                               : res->heuristic_linear_yaw ? "linear"
                                                                           : "constant");
    }
    if (res->method == RSP_CRAWL_POLISH || res->method == RSP_CRAWL_VI_POLISH) {
        const rsp_polish_report_t *p = &res->polish;
        json_key(&w, "polish");
        json_begin_object(&w);
        json_field_string(&w, "from", rsp_crawl_method_name((rsp_crawl_method_t)res->polish_from));
        json_field_int(&w, "spans", rq.polish.spans);
        json_field_bool(&w, "polished", p->polished);
        json_field_string(&w, "message", p->message);
        json_field_int(&w, "ipopt_status", p->ipopt_status);
        json_field_int(&w, "iterations", p->iterations);
        json_field_string(&w, "hessian", "limited-memory");
        json_field_number(&w, "solve_seconds", p->solve_seconds);
        json_field_number(&w, "t_swing_before", p->t_before);
        json_field_number(&w, "t_swing_after", p->t_after);
        json_field_int(&w, "variables", p->variables);
        json_field_int(&w, "constraints", p->constraints);
        json_end_object(&w);
    }
    if (res->method == RSP_CRAWL_POLISH && (res->cycle_polish.iterations > 0 || res->cycle_polish_failed[0])) {
        const rsp_cycle_polish_report_t *c = &res->cycle_polish;
        json_key(&w, "cycle_polish");
        json_begin_object(&w);
        json_field_bool(&w, "used", res->cycle_polished);
        json_field_int(&w, "iterations", c->iterations);
        json_field_int(&w, "accepted", c->accepted);
        json_field_int(&w, "rejected_swing", c->rejected_swing);
        json_field_number(&w, "speed_before_ftmin", c->speed_before * RSP_FTMIN_PER_MPS);
        json_field_number(&w, "speed_after_ftmin", c->speed_after * RSP_FTMIN_PER_MPS);
        json_field_number(&w, "swing_pace", res->report.swing_pace);
        json_field_string(&w, "failed", res->cycle_polish_failed);
        json_field_number(&w, "seconds", c->seconds);
        json_end_object(&w);
    }
    if (res->length_search.n > 0) {
        const rsp_crawl_length_search_t *L = &res->length_search;
        json_key(&w, "length_search");
        json_begin_array(&w);
        for (int i = 0; i < L->n; i++) {
            json_begin_object(&w);
            json_field_number(&w, "step_length", L->length[i]);
            json_field_number(&w, "vi_polish_ftmin", L->vi_polish[i] * RSP_FTMIN_PER_MPS);
            json_field_number_or_null(&w, "polish_ftmin", !isnan(L->polish[i]), L->polish[i] * RSP_FTMIN_PER_MPS);
            json_end_object(&w);
        }
        json_end_array(&w);
    }
    if (res->method == RSP_CRAWL_RRT) {
        const rsp_rrt_report_t *p = &res->rrt;
        json_key(&w, "rrt");
        json_begin_object(&w);
        json_field_string(&w, "planner", rq.rrt.algorithm == RSP_RRT_STAR ? "RRT*" : "RRT-Connect");
        json_field_int(&w, "seed", (int)rq.rrt.seed);
        json_field_string(&w, "message", p->message);
        json_field_int(&w, "iterations", p->iterations);
        json_field_int(&w, "tree_states", p->tree_states);
        json_field_int(&w, "vertices_raw", p->vertices_raw);
        json_field_int(&w, "vertices_smoothed", p->vertices_final);
        json_field_number(&w, "length_raw_rad", p->length_raw);
        json_field_number(&w, "length_smoothed_rad", p->length_final);
        json_field_bool(&w, "timed_out", p->timed_out);
        json_field_number(&w, "seconds", p->seconds);
        json_end_object(&w);
    }
    json_field_number(&w, "planning_seconds", res->seconds);
    if (traj)
        json_field_string(&w, "trajectory", traj);
    json_end_object(&w);
    json_newline(&w);
    return json_status(&w) ? 1 : 0;
}

/* The result for a reader. */
static void print_result(const rsp_crawl_result_t *res, const rsp_crawl_params_t *bp, const rsp_crawl_request_t *rqp,
                         int zmp)
{
    const rsp_crawl_params_t base = *bp;
    const rsp_crawl_request_t rq = *rqp;
    const rsp_crawl_report_t *r = &res->report;
    printf("%s: family %d, H %.3f m, v_max %.3f rad/s, a_max %.3g rad/s^2%s, L %.3f m\n",
           rsp_crawl_method_name(res->method), base.swing.family, base.swing.step_height, rq.v_max, rq.a_max,
           zmp ? ", true ZMP in the support" : "", r->step_length);
    printf("  %s cycle: the body advances %.3f m per swing, a stride of %.3f m per cycle\n",
           r->swing_advance > 0.0 ? "moving-body" : "paper's", r->swing_advance, r->stride);
    if (res->cycle_fallback)
        printf("  (the moving cycle found none: %s)\n", res->cycle_reason);
    printf("  swing %.3f s (lift %.3f, free %.3f, lower %.3f), shifts %.3f s, cycle %.3f s\n", r->t_swing,
           r->t_lift, r->t_free, r->t_lower, r->t_shift_total, r->cycle_time);
    printf("  speed %.2f ft/min (%.4f m/s); VI path %.2f ft/min; planned in %.2f s\n", r->speed_ftmin,
           r->speed_mps, res->speed_vi * RSP_FTMIN_PER_MPS, res->seconds);
    printf("  1 ms check: peak %.3f rad/s, %.3f rad/s^2, true ZMP %.4f m inside (margin %.3f m%s); limit use %.1f %%\n",
           r->peak_speed, r->peak_accel, r->min_zmp_margin, r->zmp_margin,
           r->zmp_margin > base.zmp_margin ? ", the moving cycle's least, above --zmp-margin" : "",
           100.0 * r->limit_use);
    if (res->method == RSP_CRAWL_POLISH || res->method == RSP_CRAWL_VI_POLISH)
        printf("  polish (from %s): %s, Ipopt status %d, %d iterations, %.3f s\n",
               rsp_crawl_method_name((rsp_crawl_method_t)res->polish_from), res->polish.message,
               res->polish.ipopt_status, res->polish.iterations, res->polish.solve_seconds);
    if (res->method == RSP_CRAWL_POLISH && res->cycle_polish_failed[0])
        printf("  whole-cycle polish: not run (%s)\n", res->cycle_polish_failed);
    else if (res->method == RSP_CRAWL_POLISH && res->cycle_polish.iterations > 0)
        printf("  whole-cycle polish: %s, %d of %d candidates kept (%d swings refused), %.2f -> %.2f ft/min, %.1f s\n",
               res->cycle_polished ? "used" : "not faster", res->cycle_polish.accepted, res->cycle_polish.iterations,
               res->cycle_polish.rejected_swing, res->cycle_polish.speed_before * RSP_FTMIN_PER_MPS,
               res->cycle_polish.speed_after * RSP_FTMIN_PER_MPS, res->cycle_polish.seconds);
    if (res->length_search.n > 0) {
        const rsp_crawl_length_search_t *L = &res->length_search;
        printf("  length search: vi-polish at %d table lengths, the whole method at the %d fastest:", L->n,
               RSP_CRAWL_POLISH_LENGTHS);
        for (int i = 0; i < L->n; i++)
            if (!isnan(L->polish[i]))
                printf(" L %.2f %.2f ft/min (vi-polish %.2f);", L->length[i], L->polish[i] * RSP_FTMIN_PER_MPS,
                       L->vi_polish[i] * RSP_FTMIN_PER_MPS);
        printf(" kept L %.2f\n", r->step_length);
    }
    if (res->method == RSP_CRAWL_RRT)
        printf("  rrt (%s, seed %u): %s, %d iterations, %d tree states, path %.3f -> %.3f rad smoothed, %.3f s\n",
               rq.rrt.algorithm == RSP_RRT_STAR ? "RRT*" : "RRT-Connect", (unsigned)rq.rrt.seed, res->rrt.message,
               res->rrt.iterations, res->rrt.tree_states, res->rrt.length_raw, res->rrt.length_final,
               res->rrt.seconds);
}

/* The command line's settings. */
typedef struct crawl_opts {
    rsp_crawl_request_t rq;
    int family, json, cycles, have_vmax, family_given, h_given, zmp, rrt_iterations_given;
    int n_boxes;
    double box_center[RSP_CRAWL_MAX_BOXES][3], box_half[RSP_CRAWL_MAX_BOXES][3];
    double H, dt, zmp_margin;
    const char *tables, *vi, *traj, *snapshot;
} crawl_opts_t;

/* The planner's flags (limits, method, search and polish settings) at argv[*i]:
 * 0 taken, -1 bad (message printed), 1 not one of them. */
static int crawl_take_plan_flag(crawl_opts_t *o, int argc, char **argv, int *i)
{
    const char *a = argv[*i], *v = NULL;
    if (cli_is_flag(a, "--vmax")) {
        if (cli_take_double_in(PROG, argc, argv, i, &o->rq.v_max, 0.01, 100.0))
            return -1;
        o->have_vmax = 1;
    } else if (cli_is_flag(a, "--amax")) {
        if (cli_take_limit_or_inf(PROG, argc, argv, i, &o->rq.a_max, RSP_AMAX_MIN, RSP_AMAX_MAX))
            return -1;
    } else if (cli_is_flag(a, "--no-zmp")) {
        o->zmp = 0;
        (*i)++;
    } else if (cli_is_flag(a, "--method")) {
        if (cli_take_string(PROG, argc, argv, i, &v))
            return -1;
        if (rsp_crawl_method_from_name(v, &o->rq.method)) {
            cli_error(PROG,
                      "--method expects vi, gradient-vi, gradient-heuristic, polish, vi-polish or rrt, got '%s'", v);
            return -1;
        }
    } else if (cli_is_flag(a, "--cycle")) {
        if (cli_take_string(PROG, argc, argv, i, &v))
            return -1;
        if (rsp_crawl_cycle_from_name(v, &o->rq.cycle)) {
            cli_error(PROG, "--cycle expects paper or moving, got '%s'", v);
            return -1;
        }
    } else if (cli_is_flag(a, "--swing-advance")) {
        if (cli_take_double_in(PROG, argc, argv, i, &o->rq.swing_advance, 0.0, 1.0))
            return -1;
    } else if (cli_is_flag(a, "--iterations")) {
        if (cli_take_int_in(PROG, argc, argv, i, &o->rq.gradient.iterations, 0, 100000))
            return -1;
    } else if (cli_is_flag(a, "--seed")) {
        int s;
        if (cli_take_int(PROG, argc, argv, i, &s))
            return -1;
        if (s < 0) {
            cli_error(PROG, "--seed expects a non-negative integer, got %d", s);
            return -1;
        }
        o->rq.gradient.seed = (uint64_t)s;
        o->rq.cycle_polish.seed = (uint64_t)s;
        o->rq.rrt.seed = (uint32_t)s;
    } else if (cli_is_flag(a, "--rrt-star")) {
        /* the iteration default follows the algorithm unless given */
        const int given = o->rrt_iterations_given, n = o->rq.rrt.max_iterations;
        const uint32_t seed = o->rq.rrt.seed;
        rsp_rrt_params_default(&o->rq.rrt, RSP_RRT_STAR);
        o->rq.rrt.seed = seed;
        if (given)
            o->rq.rrt.max_iterations = n;
        (*i)++;
    } else if (cli_is_flag(a, "--rrt-iterations")) {
        if (cli_take_int_in(PROG, argc, argv, i, &o->rq.rrt.max_iterations, 1, 10000000))
            return -1;
        o->rrt_iterations_given = 1;
    } else if (cli_is_flag(a, "--obstacle")) {
        if (cli_take_string(PROG, argc, argv, i, &v))
            return -1;
        double b[6];
        char tail;
        if (o->n_boxes >= RSP_CRAWL_MAX_BOXES) {
            cli_error(PROG, "at most %d --obstacle boxes", RSP_CRAWL_MAX_BOXES);
            return -1;
        }
        if (sscanf(v, "%lf,%lf,%lf,%lf,%lf,%lf%c", &b[0], &b[1], &b[2], &b[3], &b[4], &b[5], &tail) != 6 ||
            !isfinite(b[0]) || !isfinite(b[1]) || !isfinite(b[2]) || !(b[3] > 0 && b[3] < 200) ||
            !(b[4] > 0 && b[4] < 200) || !(b[5] > 0 && b[5] < 200)) {
            cli_error(PROG, "--obstacle expects X,Y,Z,DX,DY,DZ (centre and full sizes in m, sizes > 0), got '%s'", v);
            return -1;
        }
        for (int k = 0; k < 3; k++) {
            o->box_center[o->n_boxes][k] = b[k];
            o->box_half[o->n_boxes][k] = 0.5 * b[3 + k];
        }
        o->n_boxes++;
    } else if (cli_is_flag(a, "--polish-spans")) {
        if (cli_take_int_in(PROG, argc, argv, i, &o->rq.polish.spans, 2, 64))
            return -1;
    } else if (cli_is_flag(a, "--polish-cpu")) {
        if (cli_take_double_in(PROG, argc, argv, i, &o->rq.polish.max_cpu_time, 0.001, 3600.0))
            return -1;
    } else if (cli_is_flag(a, "--cycle-polish")) {
        if (cli_take_int_in(PROG, argc, argv, i, &o->rq.cycle_polish.iterations, 0, 100000))
            return -1;
    } else {
        return 1;
    }
    return 0;
}

/* The gait's and the files' flags (family, heights, lengths, tables,
 * trajectory, output form) at argv[*i]: 0 taken, -1 bad, 1 not one of them. */
static int crawl_take_gait_flag(crawl_opts_t *o, int argc, char **argv, int *i)
{
    const char *a = argv[*i], *v = NULL;
    if (cli_is_flag(a, "--family")) {
        if (cli_take_int_in(PROG, argc, argv, i, &o->family, 1, 8))
            return -1;
        o->family_given = 1;
    } else if (cli_is_flag(a, "--step-height")) {
        if (cli_take_double_in(PROG, argc, argv, i, &o->H, 0.01, 0.3))
            return -1;
        o->h_given = 1;
    } else if (cli_is_flag(a, "--step-length")) {
        if (cli_take_double_in(PROG, argc, argv, i, &o->rq.step_length, 0.01, 2.0))
            return -1;
    } else if (cli_is_flag(a, "--tables") || cli_is_flag(a, "--vi") || cli_is_flag(a, "--trajectory-out") ||
               cli_is_flag(a, "--snapshot")) {
        if (cli_take_string(PROG, argc, argv, i, &v))
            return -1;
        if (!v[0]) {
            cli_error(PROG, "%s expects a path", a);
            return -1;
        }
        if (!strcmp(a, "--tables"))
            o->tables = v;
        else if (!strcmp(a, "--snapshot"))
            o->snapshot = v;
        else if (!strcmp(a, "--vi"))
            o->vi = v;
        else
            o->traj = v;
    } else if (cli_is_flag(a, "--zmp-margin")) {
        if (cli_take_double_in(PROG, argc, argv, i, &o->zmp_margin, 0.0, 0.2))
            return -1;
    } else if (cli_is_flag(a, "--dt")) {
        if (cli_take_double_in(PROG, argc, argv, i, &o->dt, 1e-4, 0.01))
            return -1;
    } else if (cli_is_flag(a, "--cycles")) {
        if (cli_take_int_in(PROG, argc, argv, i, &o->cycles, 1, 1000))
            return -1;
    } else if (cli_is_flag(a, "--json")) {
        o->json = 1;
        (*i)++;
    } else {
        return 1;
    }
    return 0;
}

/* Reads the command line into *o: -1 to go on, else the exit status (0 after --help). */
static int crawl_parse_args(int argc, char **argv, crawl_opts_t *o)
{
    rsp_crawl_request_default(&o->rq);
    o->family = 3;
    o->json = 0;
    o->cycles = 1;
    o->n_boxes = 0;
    o->have_vmax = 0;
    o->family_given = 0;
    o->h_given = 0;
    o->zmp = 1;
    o->H = 0.06;
    o->dt = 0.01;
    o->zmp_margin = RSP_TS_ZMP_MARGIN_DEFAULT;
    o->tables = o->vi = o->traj = o->snapshot = NULL;
    for (int i = 1; i < argc;) {
        const char *a = argv[i];
        if (cli_is_flag(a, "--help") || cli_is_flag(a, "-h")) {
            usage(stdout);
            return 0;
        }
        int took = crawl_take_plan_flag(o, argc, argv, &i);
        if (took > 0)
            took = crawl_take_gait_flag(o, argc, argv, &i);
        if (took < 0)
            return CLI_EXIT_USAGE;
        if (took > 0) {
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

/* Sizes of the table prefix and of the value/policy paths built on it. */
enum { CRAWL_PREFIX_MAX = 4096, CRAWL_PATH_MAX = 4200 };

/* The VI table pair's prefix (--vi, else the tables directory's name for the
 * family and height) and its value and policy paths: 0, or the exit status. */
static int crawl_table_paths(const crawl_opts_t *o, char prefix[CRAWL_PREFIX_MAX], char vpath[CRAWL_PATH_MAX],
                             char ppath[CRAWL_PATH_MAX])
{
    char tdir[4096];
    const char *tables = cli_tables_dir(o->tables, tdir, sizeof tdir);
    if (o->vi) {
        if (strlen(o->vi) >= CRAWL_PREFIX_MAX) {
            cli_error(PROG, "--vi: path too long");
            return CLI_EXIT_USAGE;
        }
        strcpy(prefix, o->vi);
    } else if (cli_vi_prefix(prefix, CRAWL_PREFIX_MAX, tables, o->family, o->H)) {
        cli_error(PROG, "--step-height %g is not a whole number of millimetres (table names use mm)", o->H);
        return CLI_EXIT_USAGE;
    }
    snprintf(vpath, CRAWL_PATH_MAX, "%s.value.rspt", prefix);
    snprintf(ppath, CRAWL_PATH_MAX, "%s.policy.rspt", prefix);
    return 0;
}

/* Opens the VI tables and sets the gait parameters from them, refusing a
 * table of another family or height than asked: 0, or the exit status. */
static int crawl_open_table(const rsp_model_t *model, const crawl_opts_t *o, const char *prefix, const char *vpath,
                            const char *ppath, rsp_vi_table_t **T, rsp_crawl_params_t *base)
{
    rsp_err_t err;
    if (rsp_vi_table_open(model, vpath, ppath, T, &err)) {
        cli_error(PROG,
                  "%s\n  (build the tables with `make tables`, or `rsp-precompute vi --family %d "
                  "--step-height %g --vmax 1 --out %s`)",
                  err.message, o->family, o->H, prefix);
        return 1;
    }
    rsp_crawl_params_default(base);
    base->swing.family = rsp_vi_table_family(*T);
    base->swing.step_height = rsp_vi_table_step_height(*T);
    base->swing.ground_z = rsp_vi_table_ground_z(*T);
    base->balance = o->zmp;
    base->zmp_margin = o->zmp_margin;
    if ((o->family_given && base->swing.family != o->family) ||
        (o->h_given && fabs(base->swing.step_height - o->H) > 1e-9)) {
        cli_error(PROG, "%s is for family %d, H %.3f m, not the requested family %d, H %.3f m", vpath,
                  base->swing.family, base->swing.step_height, o->family, o->H);
        rsp_vi_table_close(*T);
        *T = NULL;
        return CLI_EXIT_USAGE;
    }
    return 0;
}

/* Plans the crawl, writes the trajectory when asked and reports the result
 * (text or JSON); returns the exit status. */
static int crawl_plan_and_report(const rsp_model_t *model, const rsp_vi_table_t *T, const rsp_crawl_params_t *base,
                                 const crawl_opts_t *o)
{
    rsp_err_t err;
    rsp_crawl_planner_t *P = NULL;
    rsp_crawl_result_t res;
    /* the boxes, over every cycle the trajectory repeats */
    rsp_crawl_params_t bp = *base;
    bp.n_boxes = o->n_boxes;
    memcpy(bp.box_center, o->box_center, sizeof bp.box_center);
    memcpy(bp.box_half, o->box_half, sizeof bp.box_half);
    bp.box_cycles = o->cycles;
    base = &bp;
    int rc = rsp_crawl_planner_create(model, 1 << 16, &P, &err);
    if (!rc)
        rc = rsp_crawl_planner_run(P, T, base, &o->rq, &res, &err);
    int status = 0;
    if (rc) {
        cli_error(PROG, "%s", err.message);
        status = rc == RSP_EINVAL ? CLI_EXIT_USAGE : 1;
    } else if (o->traj && crawl_write_csv(rsp_crawl_planner_plan(P), o->traj, o->dt, o->cycles)) {
        cli_error(PROG, "cannot write %s", o->traj);
        status = 1;
    }
    if (!rc && o->snapshot) {
        char cap[160], why[300];
        snprintf(cap, sizeof cap, "%s crawl, %.2f ft/min, L %.2f m, %d obstacle box%s", rsp_crawl_method_name(res.method),
                 res.report.speed_ftmin, res.report.step_length, base->n_boxes, base->n_boxes == 1 ? "" : "es");
        if (crawl_snapshot(model, rsp_crawl_planner_plan(P), base, o->snapshot, cap, why, sizeof why)) {
            cli_error(PROG, "cannot draw %s: %s", o->snapshot, why);
            status = 1;
        }
    }
    if (!rc) {
        if (o->json) {
            if (json_result(&res, base, &o->rq, o->zmp, o->traj))
                status = 1;
        } else {
            print_result(&res, base, &o->rq, o->zmp);
        }
    }
    rsp_crawl_planner_destroy(P);
    return status;
}

int main(int argc, char **argv)
{
    if (cli_version(PROG, argc, argv))
        return 0;
    crawl_opts_t o;
    const int parsed = crawl_parse_args(argc, argv, &o);
    if (parsed >= 0)
        return parsed;
    char prefix[CRAWL_PREFIX_MAX], vpath[CRAWL_PATH_MAX], ppath[CRAWL_PATH_MAX];
    const int bad_path = crawl_table_paths(&o, prefix, vpath, ppath);
    if (bad_path)
        return bad_path;
    rsp_model_t *model = cli_default_model(PROG);
    if (!model)
        return 1;
    rsp_vi_table_t *T = NULL;
    rsp_crawl_params_t base;
    const int bad_table = crawl_open_table(model, &o, prefix, vpath, ppath, &T, &base);
    if (bad_table) {
        rsp_model_destroy(model);
        return bad_table;
    }
    const int status = crawl_plan_and_report(model, T, &base, &o);
    rsp_vi_table_close(T);
    rsp_model_destroy(model);
    return status;
}
