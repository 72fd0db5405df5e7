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


int cmd_vi(int argc, char **argv)
{
    rsp_crawl_params_t cp;
    rsp_crawl_params_default(&cp);
    /* The table's step-length sweep (Fig. 8) is the paper's: its cycles are
     * timed by the saturation rule, and the planners re-time what they take
     * from it. */
    rsp_crawl_params_saturation(&cp);
    cp.timed_check = 0;
    rsp_vi_params_t vp;
    rsp_vi_params_default(&vp);
    rsp_crawl_vi_params_t sp;
    rsp_crawl_vi_params_default(&sp);
    int family = 0, quiet = 0, have_h = 0, have_v = 0;
    double H = 0.0, vmax = 0.0, gz = cp.swing.ground_z;
    const char *out = NULL;
    for (int i = 1; i < argc;) {
        const char *a = argv[i], *v = NULL;
        pc_range_t r;
        if (cli_is_flag(a, "--help") || cli_is_flag(a, "-h")) {
            usage(stdout);
            return 0;
        } else if (cli_is_flag(a, "--family")) {
            if (cli_take_int_in(PROG, argc, argv, &i, &family, 1, 8))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--step-height")) {
            if (cli_take_double_in(PROG, argc, argv, &i, &H, 0.01, 0.3))
                return CLI_EXIT_USAGE;
            have_h = 1;
        } else if (cli_is_flag(a, "--vmax")) {
            if (cli_take_double_in(PROG, argc, argv, &i, &vmax, 0.01, 100.0))
                return CLI_EXIT_USAGE;
            have_v = 1;
        } else if (cli_is_flag(a, "--ground-z")) {
            if (cli_take_double_in(PROG, argc, argv, &i, &gz, -1.5, 0.0))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--stance-y")) {
            /* Y or Y1,Y2,.. (up to RSP_CRAWL_VI_MAX_STANCE_Y), each a mesh y. */
            if (cli_take_string(PROG, argc, argv, &i, &v))
                return CLI_EXIT_USAGE;
            char buf[256];
            if (strlen(v) >= sizeof buf) {
                cli_error(PROG, "--stance-y: value too long");
                return CLI_EXIT_USAGE;
            }
            strcpy(buf, v);
            sp.n_stance_y = 0;
            char *save = NULL;
            for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
                double y;
                if (sp.n_stance_y >= RSP_CRAWL_VI_MAX_STANCE_Y || cli_parse_double(tok, &y) || !(y >= -1.5 && y <= 0.0)) {
                    cli_error(PROG, "--stance-y expects 1..%d comma-separated values in [-1.5, 0], got '%s'",
                              RSP_CRAWL_VI_MAX_STANCE_Y, v);
                    return CLI_EXIT_USAGE;
                }
                sp.stance_y[sp.n_stance_y++] = y;
            }
            if (sp.n_stance_y == 0) {
                cli_error(PROG, "--stance-y expects a value");
                return CLI_EXIT_USAGE;
            }
        } else if (cli_is_flag(a, "--lengths") || cli_is_flag(a, "--x") || cli_is_flag(a, "--y")) {
            if (cli_take_string(PROG, argc, argv, &i, &v) || pc_parse_range(PROG, a, v, 0, &r))
                return CLI_EXIT_USAGE;
            if (!strcmp(a, "--lengths")) {
                if (r.count > RSP_CRAWL_VI_MAX_LENGTHS || !(r.min > 0.0)) {
                    cli_error(PROG, "--lengths: at most %d positive lengths", RSP_CRAWL_VI_MAX_LENGTHS);
                    return CLI_EXIT_USAGE;
                }
                sp.length_min = r.min;
                sp.length_step = r.step;
                sp.length_count = r.count;
            } else {
                rsp_vi_axis_t *ax = !strcmp(a, "--x") ? &vp.x : &vp.y;
                *ax = (rsp_vi_axis_t){r.min, r.step, r.count};
            }
        } else if (cli_is_flag(a, "--z-levels") || cli_is_flag(a, "--yaw-count") ||
                   cli_is_flag(a, "--candidates") || cli_is_flag(a, "--threads")) {
            int n;
            if (cli_take_int(PROG, argc, argv, &i, &n))
                return CLI_EXIT_USAGE;
            const int hi = !strcmp(a, "--yaw-count") ? 720 : !strcmp(a, "--threads") ? 64 : !strcmp(a, "--candidates") ? 32 : 50;
            if (n < 1 || n > hi) {
                cli_error(PROG, "%s expects 1..%d, got %d", a, hi, n);
                return CLI_EXIT_USAGE;
            }
            if (!strcmp(a, "--z-levels"))
                vp.z.count = n;
            else if (!strcmp(a, "--yaw-count"))
                vp.yaw_count = n;
            else if (!strcmp(a, "--candidates"))
                sp.candidates = n;
            else
                vp.threads = n;
        } else if (cli_is_flag(a, "--out")) {
            if (cli_take_string(PROG, argc, argv, &i, &out))
                return CLI_EXIT_USAGE;
            if (!out[0]) {
                cli_error(PROG, "--out expects a file prefix");
                return CLI_EXIT_USAGE;
            }
        } else if (cli_is_flag(a, "--quiet")) {
            quiet = 1;
            i++;
        } else {
            cli_error(PROG, "unknown argument '%s' (see --help)", a);
            return CLI_EXIT_USAGE;
        }
    }
    if (!family || !have_h || !have_v || !out) {
        cli_error(PROG, "--family, --step-height, --vmax and --out are required (see --help)");
        return CLI_EXIT_USAGE;
    }
    cp.swing.family = vp.family = family;
    cp.swing.v_max = vp.v_max = vmax;
    cp.swing.step_height = H;
    cp.swing.ground_z = gz;
    rsp_vi_params_set_height(&vp, gz, H);
    rsp_model_t *model = cli_default_model(PROG);
    if (!model)
        return 1;
    pc_progress_t pr;
    pc_progress_init(&pr, PROG, quiet);
    vp.progress = sp.progress = pc_progress;
    vp.progress_ctx = sp.progress_ctx = &pr;
    rsp_err_t err;
    rsp_vi_mesh_t *mesh = NULL;
    rsp_crawl_plan_t *plan = NULL;
    static rsp_crawl_vi_entry_t entries[RSP_CRAWL_VI_MAX_LENGTHS];
    int rc = rsp_vi_mesh_build(model, &vp, &mesh, &err);
    if (!rc)
        rc = rsp_crawl_plan_create(model, 1 << 16, &plan, &err);
    if (!rc)
        rc = rsp_crawl_vi_search(model, &cp, mesh, &sp, plan, entries, &err);
    if (!rc)
        rc = rsp_vi_table_write(model, mesh, &sp, entries, out, &err);
    pc_progress_end(&pr);
    if (!rc && !quiet) {
        printf("wrote %s.value.rspt and %s.policy.rspt: family %d, H %.3f m, v_max %.3f rad/s, %d states "
               "(%d valid), %llu edges, %.1f s\n",
               out, out, family, H, vmax, rsp_vi_state_count(mesh), rsp_vi_valid_count(mesh),
               (unsigned long long)rsp_vi_edge_count(mesh), rsp_clock_s() - pr.t0);
        printf("%8s %8s %8s %8s %8s %8s %8s %8s %9s %9s %6s\n", "L_m", "x_s_m", "y_m", "vi_s", "swing_s", "lift_s",
               "lower_s", "shift_s", "speed_mps", "ft_min", "sweeps");
        for (int k = 0; k < sp.length_count; k++) {
            const rsp_crawl_vi_entry_t *e = &entries[k];
            if (!e->found) {
                printf("%8.3f  no feasible cycle: %s\n", e->length, e->reason);
                continue;
            }
            const rsp_crawl_report_t *r = &e->report;
            printf("%8.3f %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f %9.4f %9.2f %6d\n", e->length, e->path.w[0][0],
                   e->path.w[0][1],
                   e->vi_value, r->t_swing, r->t_lift, r->t_lower, r->t_shift_total, r->speed_mps,
                   r->speed_ftmin, e->vi_iterations);
        }
    }
    rsp_crawl_plan_destroy(plan);
    rsp_vi_mesh_destroy(mesh);
    rsp_model_destroy(model);
    if (rc) {
        cli_error(PROG, "%s", err.message);
        return rc == RSP_EINVAL ? CLI_EXIT_USAGE : 1;
    }
    return 0;
}
