/* rsp-precompute ik: build the IK lookup table of one family over the
 * (x, y, z, yaw[, pitch]) grid of the FR limb (rsp_ik_table.h; Ha & Byl sec.
 * I.B, II.C, III intro). Every flag is validated; nothing is clamped. */
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "cli_args.h"
#include "rsp/rsp_clock.h"
#include "commands.h"
#include "common.h"
#include "rsp/rsp_ik_table.h"

static const char *PROG = "rsp-precompute ik";

static void usage(FILE *o)
{
    fprintf(o,
            "usage: rsp-precompute ik --family F --out FILE [--x MIN:MAX:STEP] [--y MIN:MAX:STEP]\n"
            "                         [--z MIN:MAX:STEP] [--yaw MIN:MAX:STEP] [--pitch MIN:MAX:STEP]\n"
            "                         [--threads N] [--smooth-dq RAD] [--quiet]\n"
            "  Table of family F (1..8) for the FR limb's J7 position (m, body frame) and\n"
            "  foot yaw/pitch (rad). Defaults: --x 0.2:1.0:0.04 --y -0.9:-0.2:0.035\n"
            "  --z -0.85:-0.35:0.025 --yaw -pi:pi:<2pi/48>, no pitch dimension (pitch 0).\n"
            "  MAX - MIN must be a whole number of STEPs (to 1e-6 of a step); a yaw range\n"
            "  spanning 2 pi is periodic (MAX = MIN not stored). 'pi' and '-pi' are accepted.\n"
            "  --pitch adds a 5th dimension; its grid must contain 0. --threads: worker\n"
            "  threads (default 2; the output does not depend on it). --smooth-dq: joint\n"
            "  jump (rad) between grid neighbours that clears the smooth flag (default 0.6).\n"
            "  Progress on stderr when it is a terminal. Exit status: 0 ok, 1 failure,\n"
            "  2 bad arguments.\n");
}

/* MIN:MAX:STEP -> IK table axis (pc_parse_range). */
static int parse_range(const char *flag, const char *s, int is_yaw, rsp_ik_axis_t *ax)
{
    pc_range_t r;
    if (pc_parse_range(PROG, flag, s, is_yaw, &r))
        return -1;
    ax->min = r.min;
    ax->step = r.step;
    ax->count = (uint32_t)r.count;
    ax->periodic = r.periodic;
    return 0;
}

static void on_progress(void *ctx, uint64_t done, uint64_t total) { pc_progress(ctx, "", done, total); }

int cmd_ik(int argc, char **argv)
{
    rsp_ik_build_params_t bp;
    rsp_ik_build_params_default(&bp);
    int family = 0, quiet = 0;
    const char *out = NULL;
    for (int i = 1; i < argc;) { /* the cli_take_* readers advance i */
        const char *a = argv[i];
        const char *v = NULL;
        if (cli_is_flag(a, "--help") || cli_is_flag(a, "-h")) {
            usage(stdout);
            return 0;
        } else if (cli_is_flag(a, "--family")) {
            if (cli_take_int_in(PROG, argc, argv, &i, &family, 1, 8))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--out")) {
            if (cli_take_string(PROG, argc, argv, &i, &out))
                return CLI_EXIT_USAGE;
            if (!out[0]) {
                cli_error(PROG, "--out expects a file name");
                return CLI_EXIT_USAGE;
            }
        } else if (cli_is_flag(a, "--x") || cli_is_flag(a, "--y") || cli_is_flag(a, "--z") ||
                   cli_is_flag(a, "--yaw") || cli_is_flag(a, "--pitch")) {
            if (cli_take_string(PROG, argc, argv, &i, &v))
                return CLI_EXIT_USAGE;
            rsp_ik_axis_t *ax = a[2] == 'x' ? &bp.x : a[2] == 'z' ? &bp.z
                                : !strcmp(a, "--y") ? &bp.y : !strcmp(a, "--yaw") ? &bp.yaw
                                : &bp.pitch;
            if (parse_range(a, v, ax == &bp.yaw, ax))
                return CLI_EXIT_USAGE;
            if (ax == &bp.pitch) {
                bp.has_pitch = 1;
                const double u = -ax->min / ax->step, ui = floor(u + 0.5);
                if (!(ui >= 0 && ui < ax->count) || fabs(ax->min + ui * ax->step) > 1e-9) {
                    cli_error(PROG, "--pitch: the grid must contain 0 (the yaw law is fitted at "
                              "pitch 0)");
                    return CLI_EXIT_USAGE;
                }
            }
        } else if (cli_is_flag(a, "--threads")) {
            if (cli_take_int_in(PROG, argc, argv, &i, &bp.threads, 1, 64))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--smooth-dq")) {
            if (cli_take_double(PROG, argc, argv, &i, &bp.smooth_dq))
                return CLI_EXIT_USAGE;
            if (!(bp.smooth_dq > 0)) {
                cli_error(PROG, "--smooth-dq must be > 0, got %g", bp.smooth_dq);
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
    if (!family || !out) {
        cli_error(PROG, "--family and --out are required (see --help)");
        return CLI_EXIT_USAGE;
    }
    bp.family = family;
    const double npts = (double)bp.x.count * bp.y.count * bp.z.count * bp.yaw.count *
                        (bp.has_pitch ? bp.pitch.count : 1);
    if (npts > 50e6) {
        cli_error(PROG, "the grid has %.0f points (at most 50 million)", npts);
        return CLI_EXIT_USAGE;
    }
    rsp_model_t *model = cli_default_model(PROG);
    if (!model)
        return 1;
    rsp_err_t err;
    pc_progress_t pr;
    pc_progress_init(&pr, PROG, quiet);
    bp.progress = on_progress;
    bp.progress_ctx = &pr;
    rsp_ik_build_stats_t st;
    const int rc = rsp_ik_table_build(model, &bp, out, &st, &err);
    pc_progress_end(&pr);
    rsp_model_destroy(model);
    if (rc) {
        cli_error(PROG, "%s", err.message);
        return rc == RSP_EINVAL ? CLI_EXIT_USAGE : 1;
    }
    if (!quiet)
        printf("wrote %s: family %d, %llu points, reachable %llu, valid %llu (%.4f), "
               "yaw law c0 %.4f c1 %.4f c2 %.4f c3 %.4f rms %.4f, %.2f s\n",
               out, family, (unsigned long long)st.points, (unsigned long long)st.reachable,
               (unsigned long long)st.valid, (double)st.valid / (double)st.points, st.law.c[0],
               st.law.c[1], st.law.c[2], st.law.c[3], st.law.rms, rsp_clock_s() - pr.t0);
    return 0;
}
