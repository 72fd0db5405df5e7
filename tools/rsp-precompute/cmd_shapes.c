/* rsp-precompute zmp-shapes: the table of fastest two-at-a-time shapes over
 * a grid of joint speed and acceleration limits (rsp_zmp_shape_table.h),
 * with the tabulated speeds printed. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli_args.h"
#include "rsp/rsp_clock.h"
#include "commands.h"
#include "common.h"
#include "rsp/rsp_zmp_shape_table.h"

static const char *PROG = "rsp-precompute zmp-shapes";

static void usage(FILE *o)
{
    fprintf(o, "usage: rsp-precompute zmp-shapes --ik FILE --out FILE [--step-height H]\n"
               "                                 [--vmax MIN:MAX:STEP|V] [--amax MIN:MAX:STEP|A] [--quiet]\n"
               "  Runs the two-at-a-time shape search (rsp-zmp's optimal timing) at every grid\n"
               "  point of joint speed limit (rad/s) and acceleration limit (rad/s^2) on the IK\n"
               "  table FILE (the gait's family), at step height H (m, default 0.06), and writes\n"
               "  the fastest shape of each as a table that rsp-zmp and rspd look up instead of\n"
               "  searching. Defaults: --vmax 0.5:5:0.25, --amax 10:40:10. Each a_max row is\n"
               "  searched from its lowest v_max up, warm started from the previous shape.\n"
               "  Exit status: 0 ok, 1 failure, 2 bad arguments.\n");
}

static void progress(void *ctx, int done, int total) { pc_progress(ctx, "shapes", (uint64_t)done, (uint64_t)total); }

/* The command line's settings. */
typedef struct shapes_opts {
    rsp_zmp_shape_grid_t g;
    rsp_zmp_gait_params_t P;
    const char *ik_path, *out;
    int quiet;
} shapes_opts_t;

/* --vmax or --amax MIN:MAX:STEP or one value: the grid's axis of that limit;
 * 0, or -1 (message printed). */
static int shapes_take_limits(rsp_zmp_shape_grid_t *g, int argc, char **argv, int *i)
{
    const char *a = argv[*i], *v = NULL;
    pc_range_t r;
    if (cli_take_string(PROG, argc, argv, i, &v))
        return -1;
    if (!strchr(v, ':')) { /* one value */
        r.count = 1;
        r.step = 1.0;
        if (cli_parse_double(v, &r.min) || !(r.min > 0.0)) {
            cli_error(PROG, "%s expects MIN:MAX:STEP or one positive value, got '%s'", a, v);
            return -1;
        }
    } else if (pc_parse_range(PROG, a, v, 0, &r)) {
        return -1;
    }
    if (!strcmp(a, "--vmax")) {
        g->vmax_min = r.min;
        g->vmax_step = r.step;
        g->vmax_count = r.count;
    } else {
        g->amax_min = r.min;
        g->amax_step = r.step;
        g->amax_count = r.count;
    }
    return 0;
}

/* Reads the command line into *o: -1 to go on, else the exit status (0 after --help). */
static int shapes_parse_args(int argc, char **argv, shapes_opts_t *o)
{
    rsp_zmp_shape_grid_default(&o->g);
    rsp_zmp_gait_params_default(&o->P);
    o->ik_path = o->out = NULL;
    o->quiet = 0;
    for (int i = 1; i < argc;) {
        const char *a = argv[i], *v = NULL;
        if (cli_is_flag(a, "--help") || cli_is_flag(a, "-h")) {
            usage(stdout);
            return 0;
        } else if (cli_is_flag(a, "--ik") || cli_is_flag(a, "--out")) {
            if (cli_take_path(PROG, argc, argv, &i, &v))
                return CLI_EXIT_USAGE;
            if (!strcmp(a, "--ik"))
                o->ik_path = v;
            else
                o->out = v;
        } else if (cli_is_flag(a, "--step-height")) {
            if (cli_take_double_in(PROG, argc, argv, &i, &o->P.legs.step_height, 0.01, 0.3))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--vmax") || cli_is_flag(a, "--amax")) {
            if (shapes_take_limits(&o->g, argc, argv, &i))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--quiet")) {
            o->quiet = 1;
            i++;
        } else {
            cli_error(PROG, "unknown argument '%s' (see --help)", a);
            return CLI_EXIT_USAGE;
        }
    }
    if (!o->ik_path || !o->out) {
        cli_error(PROG, "--ik and --out are required (see --help)");
        return CLI_EXIT_USAGE;
    }
    return -1;
}

/* The table written and its speeds, looked up at every grid point; returns
 * the lookup's error code (0 when every row printed). */
static int shapes_print_table(const rsp_zmp_shape_table_t *t, const shapes_opts_t *o, double t0, rsp_err_t *err)
{
    const rsp_zmp_shape_grid_t *g = &o->g;
    const rsp_zmp_gait_params_t *P = &o->P;
    int rc = 0;
    printf("wrote %s: family %d, H %.3f m, %d x %d limits, %.1f s\n", o->out, P->legs.family, P->legs.step_height,
           g->vmax_count, g->amax_count, rsp_clock_s() - t0);
    printf("%8s %10s %8s %8s %8s %8s %10s %8s\n", "v_max", "a_max", "L_m", "T_s_s", "k", "f", "speed_mps",
           "ft_min");
    for (int a = 0; a < g->amax_count && !rc; a++)
        for (int v = 0; v < g->vmax_count && !rc; v++) {
            rsp_zmp_gait_params_t Q = *P;
            Q.legs.v_max = g->vmax_min + v * g->vmax_step;
            Q.legs.a_max = g->amax_min + a * g->amax_step;
            rsp_zmp_optimal_result_t res;
            if ((rc = rsp_zmp_shape_table_lookup(t, &Q, &res, NULL, NULL, err)))
                break;
            if (!res.found)
                printf("%8.3f %10.3f  no feasible shape\n", Q.legs.v_max, Q.legs.a_max);
            else
                printf("%8.3f %10.3f %8.3f %8.3f %8.3f %8.3f %10.4f %8.2f\n", Q.legs.v_max, Q.legs.a_max,
                       res.shape[0], res.shape[1], res.shape[2], res.shape[3], res.speed_mps,
                       res.speed_mps * 60.0 / 0.3048);
        }
    return rc;
}

int cmd_shapes(int argc, char **argv)
{
    shapes_opts_t o;
    const int parsed = shapes_parse_args(argc, argv, &o);
    if (parsed >= 0)
        return parsed;
    rsp_model_t *model = cli_default_model(PROG);
    if (!model)
        return 1;
    rsp_err_t err;
    rsp_err_clear(&err);
    rsp_ik_table_t *ik = NULL;
    rsp_zmp_shape_table_t *t = NULL;
    pc_progress_t pr;
    pc_progress_init(&pr, PROG, o.quiet);
    int rc = rsp_ik_table_open(model, o.ik_path, &ik, &err);
    if (!rc)
        o.P.legs.family = rsp_ik_table_family(ik);
    if (!rc)
        rc = rsp_zmp_shape_table_write(model, ik, &o.P, &o.g, o.out, progress, &pr, &err);
    pc_progress_end(&pr);
    if (!rc)
        rc = rsp_zmp_shape_table_open(model, ik, o.out, &t, &err);
    if (!rc && !o.quiet)
        rc = shapes_print_table(t, &o, pr.t0, &err);
    rsp_zmp_shape_table_close(t);
    rsp_ik_table_close(ik);
    rsp_model_destroy(model);
    if (rc) {
        cli_error(PROG, "%s", err.message);
        return rc == RSP_EINVAL ? CLI_EXIT_USAGE : 1;
    }
    return 0;
}
