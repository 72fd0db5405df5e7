/* rsp-precompute vi: value-iteration value and policy tables of the crawl
 * for one family and step height (rsp_vi_table.h; Ha & Byl sec. II.C, III.B,
 * eq. (3), Fig. 8), with the step-length sweep printed. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli_args.h"
#include "rsp/rsp_clock.h"
#include "commands.h"
#include "common.h"
#include "rsp/rsp_vi_table.h"

static const char *PROG = "rsp-precompute vi";

static void usage(FILE *o)
{
    fprintf(o,
            "usage: rsp-precompute vi --family F --step-height H --vmax V --out PREFIX\n"
            "                         [--ground-z Z] [--stance-y Y] [--lengths MIN:MAX:STEP]\n"
            "                         [--x MIN:MAX:STEP] [--y MIN:MAX:STEP] [--z-levels N]\n"
            "                         [--yaw-count N] [--candidates K] [--threads N] [--quiet]\n"
            "  Builds the 4-D value-iteration mesh (x, y, z, yaw of the FR foot, vertical foot)\n"
            "  of IK family F (1..8) at step height H (m, e.g. 0.06 or 0.10) and joint speed\n"
            "  limit V (rad/s), solves eq. (3) for every goal on the stance line, keeps for\n"
            "  each step length the fastest feasible crawl cycle, and writes\n"
            "  PREFIX.value.rspt and PREFIX.policy.rspt. Defaults: --ground-z -0.70 (J7\n"
            "  height on the ground), --stance-y -0.45,-0.41 (candidate stance lines; the\n"
            "  crawl picks the faster), --lengths 0.32:0.96:0.04, --x -0.2:1:0.04,\n"
            "  --y -0.77:-0.37:0.04, --z-levels 4 (0.04 m apart from ground-z + H),\n"
            "  --yaw-count 24, --candidates 24, --threads 2. Step lengths must be multiples of\n"
            "  the x step and the stance y a mesh y. Progress on stderr when it is a terminal.\n"
            "  Exit status: 0 ok, 1 failure, 2 bad arguments.\n");
}

/* The command line's settings and the parameters they fill. */
typedef struct vi_opts {
    rsp_crawl_params_t cp;
    rsp_vi_params_t vp;
    rsp_crawl_vi_params_t sp;
    int family, quiet, have_h, have_v;
    double H, vmax, gz;
    const char *out;
} vi_opts_t;

/* The defaults before the flags. */
static void vi_opts_default(vi_opts_t *o)
{
    rsp_crawl_params_default(&o->cp);
    /* The table's step-length sweep (Fig. 8) is the paper's: its cycles are
     * timed by the saturation rule, and the planners re-time what they take
     * from it. */
    rsp_crawl_params_saturation(&o->cp);
    o->cp.timed_check = 0;
    rsp_vi_params_default(&o->vp);
    rsp_crawl_vi_params_default(&o->sp);
    o->family = o->quiet = o->have_h = o->have_v = 0;
    o->H = 0.0;
    o->vmax = 0.0;
    o->gz = o->cp.swing.ground_z;
    o->out = NULL;
}

/* --stance-y Y or Y1,Y2,.. (up to RSP_CRAWL_VI_MAX_STANCE_Y), each a mesh y:
 * 0, or -1 (message printed). */
static int vi_take_stance_y(vi_opts_t *o, int argc, char **argv, int *i)
{
    const char *v = NULL;
    if (cli_take_string(PROG, argc, argv, i, &v))
        return -1;
    char buf[256];
    if (strlen(v) >= sizeof buf) {
        cli_error(PROG, "--stance-y: value too long");
        return -1;
    }
    strcpy(buf, v);
    o->sp.n_stance_y = 0;
    char *save = NULL;
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        double y;
        if (o->sp.n_stance_y >= RSP_CRAWL_VI_MAX_STANCE_Y || cli_parse_double(tok, &y) ||
            !(y >= -1.5 && y <= 0.0)) {
            cli_error(PROG, "--stance-y expects 1..%d comma-separated values in [-1.5, 0], got '%s'",
                      RSP_CRAWL_VI_MAX_STANCE_Y, v);
            return -1;
        }
        o->sp.stance_y[o->sp.n_stance_y++] = y;
    }
    if (o->sp.n_stance_y == 0) {
        cli_error(PROG, "--stance-y expects a value");
        return -1;
    }
    return 0;
}

/* --lengths, --x or --y MIN:MAX:STEP: the step-length sweep or a mesh axis;
 * 0, or -1 (message printed). */
static int vi_take_range(vi_opts_t *o, int argc, char **argv, int *i)
{
    const char *a = argv[*i], *v = NULL;
    pc_range_t r;
    if (cli_take_string(PROG, argc, argv, i, &v) || pc_parse_range(PROG, a, v, 0, &r))
        return -1;
    if (!strcmp(a, "--lengths")) {
        if (r.count > RSP_CRAWL_VI_MAX_LENGTHS || !(r.min > 0.0)) {
            cli_error(PROG, "--lengths: at most %d positive lengths", RSP_CRAWL_VI_MAX_LENGTHS);
            return -1;
        }
        o->sp.length_min = r.min;
        o->sp.length_step = r.step;
        o->sp.length_count = r.count;
    } else {
        rsp_vi_axis_t *ax = !strcmp(a, "--x") ? &o->vp.x : &o->vp.y;
        *ax = (rsp_vi_axis_t){r.min, r.step, r.count};
    }
    return 0;
}

/* --z-levels, --yaw-count, --candidates or --threads N, each in its own
 * range: 0, or -1 (message printed). */
static int vi_take_count(vi_opts_t *o, int argc, char **argv, int *i)
{
    const char *a = argv[*i];
    int n;
    if (cli_take_int(PROG, argc, argv, i, &n))
        return -1;
    const int hi = !strcmp(a, "--yaw-count")    ? 720
                   : !strcmp(a, "--threads")    ? 64
                   : !strcmp(a, "--candidates") ? 32
                                                : 50;
    if (n < 1 || n > hi) {
        cli_error(PROG, "%s expects 1..%d, got %d", a, hi, n);
        return -1;
    }
    if (!strcmp(a, "--z-levels"))
        o->vp.z.count = n;
    else if (!strcmp(a, "--yaw-count"))
        o->vp.yaw_count = n;
    else if (!strcmp(a, "--candidates"))
        o->sp.candidates = n;
    else
        o->vp.threads = n;
    return 0;
}

/* Reads the command line into *o: -1 to go on, else the exit status (0 after --help). */
static int vi_parse_args(int argc, char **argv, vi_opts_t *o)
{
    for (int i = 1; i < argc;) {
        const char *a = argv[i];
        if (cli_is_flag(a, "--help") || cli_is_flag(a, "-h")) {
            usage(stdout);
            return 0;
        } else if (cli_is_flag(a, "--family")) {
            if (cli_take_int_in(PROG, argc, argv, &i, &o->family, 1, 8))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--step-height")) {
            if (cli_take_double_in(PROG, argc, argv, &i, &o->H, 0.01, 0.3))
                return CLI_EXIT_USAGE;
            o->have_h = 1;
        } else if (cli_is_flag(a, "--vmax")) {
            if (cli_take_double_in(PROG, argc, argv, &i, &o->vmax, 0.01, 100.0))
                return CLI_EXIT_USAGE;
            o->have_v = 1;
        } else if (cli_is_flag(a, "--ground-z")) {
            if (cli_take_double_in(PROG, argc, argv, &i, &o->gz, -1.5, 0.0))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--stance-y")) {
            if (vi_take_stance_y(o, argc, argv, &i))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--lengths") || cli_is_flag(a, "--x") || cli_is_flag(a, "--y")) {
            if (vi_take_range(o, argc, argv, &i))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--z-levels") || cli_is_flag(a, "--yaw-count") ||
                   cli_is_flag(a, "--candidates") || cli_is_flag(a, "--threads")) {
            if (vi_take_count(o, argc, argv, &i))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--out")) {
            if (cli_take_string(PROG, argc, argv, &i, &o->out))
                return CLI_EXIT_USAGE;
            if (!o->out[0]) {
                cli_error(PROG, "--out expects a file prefix");
                return CLI_EXIT_USAGE;
            }
        } else if (cli_is_flag(a, "--quiet")) {
            o->quiet = 1;
            i++;
        } else {
            cli_error(PROG, "unknown argument '%s' (see --help)", a);
            return CLI_EXIT_USAGE;
        }
    }
    if (!o->family || !o->have_h || !o->have_v || !o->out) {
        cli_error(PROG, "--family, --step-height, --vmax and --out are required (see --help)");
        return CLI_EXIT_USAGE;
    }
    return -1;
}

/* The tables written and the step-length sweep (Fig. 8), one row per length. */
static void vi_print_sweep(const vi_opts_t *o, const rsp_vi_mesh_t *mesh, const rsp_crawl_vi_entry_t *entries,
                           double t0)
{
    printf("wrote %s.value.rspt and %s.policy.rspt: family %d, H %.3f m, v_max %.3f rad/s, %d states "
           "(%d valid), %llu edges, %.1f s\n",
           o->out, o->out, o->family, o->H, o->vmax, rsp_vi_state_count(mesh), rsp_vi_valid_count(mesh),
           (unsigned long long)rsp_vi_edge_count(mesh), rsp_clock_s() - t0);
    printf("%8s %8s %8s %8s %8s %8s %8s %8s %9s %9s %6s\n", "L_m", "x_s_m", "y_m", "vi_s", "swing_s", "lift_s",
           "lower_s", "shift_s", "speed_mps", "ft_min", "sweeps");
    for (int k = 0; k < o->sp.length_count; k++) {
        const rsp_crawl_vi_entry_t *e = &entries[k];
        if (!e->found) {
            printf("%8.3f  no feasible cycle: %s\n", e->length, e->reason);
            continue;
        }
        const rsp_crawl_report_t *r = &e->report;
        printf("%8.3f %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f %9.4f %9.2f %6d\n", e->length, e->path.w[0][0],
               e->path.w[0][1], e->vi_value, r->t_swing, r->t_lift, r->t_lower, r->t_shift_total, r->speed_mps,
               r->speed_ftmin, e->vi_iterations);
    }
}

int cmd_vi(int argc, char **argv)
{
    vi_opts_t o;
    vi_opts_default(&o);
    const int parsed = vi_parse_args(argc, argv, &o);
    if (parsed >= 0)
        return parsed;
    o.cp.swing.family = o.vp.family = o.family;
    o.cp.swing.v_max = o.vp.v_max = o.vmax;
    o.cp.swing.step_height = o.H;
    o.cp.swing.ground_z = o.gz;
    rsp_vi_params_set_height(&o.vp, o.gz, o.H);
    rsp_model_t *model = cli_default_model(PROG);
    if (!model)
        return 1;
    pc_progress_t pr;
    pc_progress_init(&pr, PROG, o.quiet);
    o.vp.progress = o.sp.progress = pc_progress;
    o.vp.progress_ctx = o.sp.progress_ctx = &pr;
    rsp_err_t err;
    rsp_vi_mesh_t *mesh = NULL;
    rsp_crawl_plan_t *plan = NULL;
    static rsp_crawl_vi_entry_t entries[RSP_CRAWL_VI_MAX_LENGTHS];
    int rc = rsp_vi_mesh_build(model, &o.vp, &mesh, &err);
    if (!rc)
        rc = rsp_crawl_plan_create(model, 1 << 16, &plan, &err);
    if (!rc)
        rc = rsp_crawl_vi_search(model, &o.cp, mesh, &o.sp, plan, entries, &err);
    if (!rc)
        rc = rsp_vi_table_write(model, mesh, &o.sp, entries, o.out, &err);
    pc_progress_end(&pr);
    if (!rc && !o.quiet)
        vi_print_sweep(&o, mesh, entries, pr.t0);
    rsp_crawl_plan_destroy(plan);
    rsp_vi_mesh_destroy(mesh);
    rsp_model_destroy(model);
    if (rc) {
        cli_error(PROG, "%s", err.message);
        return rc == RSP_EINVAL ? CLI_EXIT_USAGE : 1;
    }
    return 0;
}
