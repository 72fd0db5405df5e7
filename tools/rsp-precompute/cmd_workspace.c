/* rsp-precompute workspace: the IK-family workspace study and the y-z
 * joint-speed map (rsp_workspace.h; Ha & Byl sec. I.B, II.C, III.B; method
 * and results in docs/workspace.md).
 *   rsp-precompute workspace [--step S] [--yaw-step DEG] [--pitch DEG[,DEG..]]
 *                            [--max-dq RAD] [--threads N] [--json] [--out FILE.csv]
 * Exit codes: 0 ok, 1 runtime failure, 2 (CLI_EXIT_USAGE) bad arguments. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli_args.h"
#include "json_out.h"
#include "rsp/rsp_workspace.h"

#if defined(__has_include)
#if __has_include("commands.h")
#include "commands.h"
#endif
#endif
int cmd_workspace(int argc, char **argv);

static const char *PROG = "rsp-precompute workspace";

#define DEG (M_PI / 180.0)

static void usage(FILE *o)
{
    fprintf(o,
            "usage: rsp-precompute workspace [--step S] [--yaw-step DEG] [--pitch DEG[,DEG...]]\n"
            "                                [--max-dq RAD] [--threads N] [--json] [--out FILE.csv]\n"
            "  Workspace of each of the 8 IK families of the FR limb for a near-vertical foot\n"
            "  (J7 grid x 0.20..1.00, y -0.95..-0.15, z -0.85..-0.35 m), its largest\n"
            "  continuous part, the ranking and the paper's 3rd/8th families, then the y-z\n"
            "  map of the +x end-effector speed limit. See docs/workspace.md.\n"
            "  --step S        grid step in m, 0.005..0.2 (default 0.025)\n"
            "  --yaw-step DEG  yaw grid step in degrees, 1..360 (default 10)\n"
            "  --pitch LIST    foot pitches in degrees, comma-separated, each within +-45,\n"
            "                  at most %d (default 0: vertical foot)\n"
            "  --max-dq RAD    continuity bound on max |dq| between neighbours (default 0.5)\n"
            "  --threads N     worker threads, 1..16 (default: one per CPU)\n"
            "  --json          print one JSON object instead of text\n"
            "  --out FILE.csv  also write the chosen components' cells\n"
            "                  (family,x,y,z,orientations)\n"
            "  Exit status: 0 ok, 1 failure, 2 bad arguments.\n",
            RSP_WS_MAX_PITCH);
}

static int parse_pitch_list(const char *s, rsp_workspace_params_t *p)
{
    char buf[512];
    if (strlen(s) >= sizeof buf || s[0] == '\0') {
        cli_error(PROG, "--pitch expects a comma-separated list of degrees, got '%s'", s);
        return -1;
    }
    strcpy(buf, s);
    int n = 0;
    double v[RSP_WS_MAX_PITCH];
    char *save = NULL;
    /* strtok_r would skip empty fields ("0,,10"); reject them explicitly. */
    if (strstr(buf, ",,") || buf[0] == ',' || buf[strlen(buf) - 1] == ',') {
        cli_error(PROG, "--pitch has an empty entry in '%s'", s);
        return -1;
    }
    for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        double d;
        if (cli_parse_double(tok, &d) != 0) {
            cli_error(PROG, "--pitch expects numbers (degrees), got '%s'", tok);
            return -1;
        }
        if (fabs(d) > 45.0) {
            cli_error(PROG, "--pitch %g deg is not near-vertical (|pitch| <= 45)", d);
            return -1;
        }
        if (n == RSP_WS_MAX_PITCH) {
            cli_error(PROG, "--pitch takes at most %d values", RSP_WS_MAX_PITCH);
            return -1;
        }
        v[n++] = d;
    }
    /* Sorted ascending: the pitch list is a grid axis for continuity. */
    for (int i = 1; i < n; i++)
        for (int k = i; k > 0 && v[k] < v[k - 1]; k--) {
            double t = v[k];
            v[k] = v[k - 1];
            v[k - 1] = t;
        }
    for (int i = 1; i < n; i++)
        if (v[i] == v[i - 1]) {
            cli_error(PROG, "--pitch lists %g twice", v[i]);
            return -1;
        }
    p->n_pitch = n;
    for (int i = 0; i < n; i++)
        p->pitch[i] = v[i] * DEG;
    return 0;
}

static void progress(void *user, const char *stage, int done, int total)
{
    (void)user;
    fprintf(stderr, "\r%s: %s %d/%d   ", PROG, stage, done, total);
    if (done == total)
        fputc('\n', stderr);
    fflush(stderr);
}

/* Secondary view: families by the yaw-extended measure (cells4). */
static void rank_by_cells4(const rsp_workspace_study_t *s, int order[RSP_IK_NUM_FAMILIES])
{
    for (int f = 0; f < RSP_IK_NUM_FAMILIES; f++) {
        int k = f;
        while (k > 0 && s->fam[f].cells4 > s->fam[order[k - 1] - 1].cells4) {
            order[k] = order[k - 1];
            k--;
        }
        order[k] = f + 1;
    }
}

/* Cells by which the 2nd-ranked family beats the 3rd: how firm the pick is. */
static long rank_margin(const rsp_workspace_study_t *s)
{
    return s->fam[s->ranking[1] - 1].cells3 - s->fam[s->ranking[2] - 1].cells3;
}

static const char *seed_name(int rule)
{
    return rule == RSP_WS_SEED_NOMINAL ? "nominal" : rule == RSP_WS_SEED_LARGEST ? "largest" : "none";
}

static int write_csv(FILE *f, const char *path, const rsp_workspace_study_t *s)
{
    fprintf(f, "family,x,y,z,orientations\n");
    for (int fam = 0; fam < RSP_IK_NUM_FAMILIES; fam++)
        for (int iz = 0; iz < s->nz; iz++)
            for (int iy = 0; iy < s->ny; iy++)
                for (int ix = 0; ix < s->nx; ix++) {
                    const int c = s->component[fam][ix + s->nx * (iy + s->ny * iz)];
                    if (c)
                        fprintf(f, "%d,%.4f,%.4f,%.4f,%d\n", fam + 1, rsp_workspace_x(s, ix),
                                rsp_workspace_y(s, iy), rsp_workspace_z(s, iz), c);
                }
    if (ferror(f) | (fclose(f) != 0)) {
        cli_error(PROG, "cannot write '%s'", path);
        return 1;
    }
    return 0;
}

static void print_text(const rsp_workspace_study_t *s, int threads)
{
    const rsp_workspace_params_t *p = &s->params;
    printf("workspace study, FR limb, J7 grid x %.3f..%.3f y %.3f..%.3f z %.3f..%.3f m, step %.4g m\n",
           p->x_min, rsp_workspace_x(s, s->nx - 1), p->y_min, rsp_workspace_y(s, s->ny - 1), p->z_min,
           rsp_workspace_z(s, s->nz - 1), p->step);
    printf("yaw step %.4g deg (%d values), pitch {", p->yaw_step / DEG, s->nyaw);
    for (int i = 0; i < p->n_pitch; i++)
        printf("%s%.4g", i ? ", " : "", p->pitch[i] / DEG);
    printf("} deg, continuity max|dq| < %.3g rad\n", p->max_joint_jump);
    printf("cells %d x %d x %d x %d x %d, IK calls %ld, %.1f s on %d thread%s\n", s->nx, s->ny, s->nz,
           s->nyaw, p->n_pitch, s->ik_calls, s->seconds, threads, threads == 1 ? "" : "s");
    printf("nominal stance cell (%.3f, %.3f, %.3f)\n\n", rsp_workspace_x(s, s->nominal_index[0]),
           rsp_workspace_y(s, s->nominal_index[1]), rsp_workspace_z(s, s->nominal_index[2]));
    printf("family volume_m3 cells3 cells4  footprint_m2 nominal seed    seed_yaw "
           "v_nominal v_swing components valid_cells3\n");
    for (int f = 0; f < RSP_IK_NUM_FAMILIES; f++) {
        const rsp_workspace_family_t *F = &s->fam[f];
        printf("%6d %9.5f %6ld %7ld %12.4f %7s %-7s %8.0f %9.3f %7.3f %10ld %12ld\n", F->family, F->volume,
               F->cells3, F->cells4, F->footprint, F->contains_nominal ? "yes" : "no",
               seed_name(F->seed_rule), isfinite(F->seed_yaw) ? F->seed_yaw / DEG : 0.0, F->nominal_speed,
               F->swing_speed, F->n_components, F->valid_cells3);
    }
    printf("\nranking by volume:");
    for (int i = 0; i < RSP_IK_NUM_FAMILIES; i++)
        printf(" %d", s->ranking[i]);
    const long margin = rank_margin(s);
    const long c2 = s->fam[s->ranking[1] - 1].cells3;
    printf("\nmargin of #2 over #3: %ld cells (%.2f%%)\n", margin, c2 ? 100.0 * margin / c2 : 0.0);
    int o4[RSP_IK_NUM_FAMILIES];
    rank_by_cells4(s, o4);
    printf("ranking by cells4 (yaw-extended):");
    for (int i = 0; i < RSP_IK_NUM_FAMILIES; i++)
        printf(" %d", o4[i]);
    printf("\npaper_3rd_family=%d paper_8th_family=%d\n", s->paper_3rd_family, s->paper_8th_family);
    printf("(the two largest; the paper's 8th is the one with the faster +x swing along the\n"
           " line x %.2f..%.2f at the nominal y, z)\n",
           p->swing_x_min, p->swing_x_max);
    if (!p->map_enabled)
        return;
    printf("\ny-z map: +x EE speed limit (m/s, v_max = model's), mean over x %.2f..%.2f step %.2f,\n"
           "best yaw%s, best family (0 where no family reaches)\n",
           p->map_x_min, p->map_x_max, p->map_x_step, p->n_pitch > 1 ? " and pitch" : "");
    printf("  y \\ z");
    for (int iz = 0; iz < s->map_nz; iz++)
        printf(" %6.2f", rsp_workspace_map_z(s, iz));
    printf("\n");
    for (int iy = 0; iy < s->map_ny; iy++) {
        printf("%7.2f", rsp_workspace_map_y(s, iy));
        for (int iz = 0; iz < s->map_nz; iz++)
            printf(" %6.3f", s->map[iy + s->map_ny * iz]);
        printf("\n");
    }
    const int b = s->map_best_iy + s->map_ny * s->map_best_iz;
    printf("map best: y=%.2f z=%.2f speed=%.4f m/s (family %d, x coverage %.2f)\n", s->map_best_y,
           s->map_best_z, s->map_best_value, s->map_family[b], s->map_coverage[b]);
    printf("paper point y=-0.50 z=-0.60: speed=%.4f m/s, %.1f%% of best, rank %d of %d\n",
           s->map_paper_value, s->map_best_value > 0 ? 100.0 * s->map_paper_value / s->map_best_value : 0.0,
           s->map_paper_rank, s->map_ny * s->map_nz);
}

/* The "grid" object: the J7 grid's bounds and steps, the foot pitches, the
 * continuity bound, the cell counts and the nominal stance cell. */
static void json_grid(json_t *w, const rsp_workspace_study_t *s)
{
    const rsp_workspace_params_t *p = &s->params;
    json_key(w, "grid");
    json_begin_object(w);
    const double lo[3] = {p->x_min, p->y_min, p->z_min};
    const double hi[3] = {rsp_workspace_x(s, s->nx - 1), rsp_workspace_y(s, s->ny - 1),
                          rsp_workspace_z(s, s->nz - 1)};
    json_key(w, "min");
    json_number_array(w, lo, 3);
    json_key(w, "max");
    json_number_array(w, hi, 3);
    json_field_number(w, "step", p->step);
    json_field_number(w, "yaw_step_deg", p->yaw_step / DEG);
    json_key(w, "pitch_deg");
    json_begin_array(w);
    for (int i = 0; i < p->n_pitch; i++)
        json_number(w, p->pitch[i] / DEG);
    json_end_array(w);
    json_field_number(w, "max_joint_jump", p->max_joint_jump);
    const int dims[5] = {s->nx, s->ny, s->nz, s->nyaw, p->n_pitch};
    json_key(w, "cells");
    json_begin_array(w);
    for (int i = 0; i < 5; i++)
        json_int(w, dims[i]);
    json_end_array(w);
    const double nom[3] = {rsp_workspace_x(s, s->nominal_index[0]), rsp_workspace_y(s, s->nominal_index[1]),
                           rsp_workspace_z(s, s->nominal_index[2])};
    json_key(w, "nominal_cell");
    json_number_array(w, nom, 3);
    json_end_object(w);
}

/* The "families" array: one object per IK family. */
static void json_families(json_t *w, const rsp_workspace_study_t *s)
{
    json_key(w, "families");
    json_begin_array(w);
    for (int f = 0; f < RSP_IK_NUM_FAMILIES; f++) {
        const rsp_workspace_family_t *F = &s->fam[f];
        json_begin_object(w);
        json_field_int(w, "family", F->family);
        json_field_number(w, "volume_m3", F->volume);
        json_field_int(w, "cells3", F->cells3);
        json_field_int(w, "cells4", F->cells4);
        json_field_number(w, "footprint_m2", F->footprint);
        json_field_bool(w, "contains_nominal", F->contains_nominal);
        json_field_string(w, "seed_rule", seed_name(F->seed_rule));
        json_key(w, "seed_yaw_deg");
        if (isfinite(F->seed_yaw))
            json_number(w, F->seed_yaw / DEG);
        else
            json_null(w);
        json_field_number(w, "nominal_speed", F->nominal_speed);
        json_field_number(w, "swing_speed", F->swing_speed);
        json_field_number(w, "swing_coverage", F->swing_coverage);
        json_field_int(w, "components", F->n_components);
        json_field_int(w, "largest_cells3", F->largest_cells3);
        json_field_int(w, "valid_cells3", F->valid_cells3);
        json_field_int(w, "valid_nodes", F->valid_nodes);
        json_end_object(w);
    }
    json_end_array(w);
}

/* The rankings (by volume, its margin, by cells4) and the paper's two families. */
static void json_rankings(json_t *w, const rsp_workspace_study_t *s)
{
    json_key(w, "ranking");
    json_begin_array(w);
    for (int i = 0; i < RSP_IK_NUM_FAMILIES; i++)
        json_int(w, s->ranking[i]);
    json_end_array(w);
    json_field_int(w, "rank_margin_cells", rank_margin(s));
    int o4[RSP_IK_NUM_FAMILIES];
    rank_by_cells4(s, o4);
    json_key(w, "ranking_cells4");
    json_begin_array(w);
    for (int i = 0; i < RSP_IK_NUM_FAMILIES; i++)
        json_int(w, o4[i]);
    json_end_array(w);
    json_field_int(w, "paper_3rd_family", s->paper_3rd_family);
    json_field_int(w, "paper_8th_family", s->paper_8th_family);
}

/* The "yz_map" object: its axes, the speed and best-family rows (y) by
 * columns (z), as the text table, the best point and the paper's point. */
static void json_yz_map(json_t *w, const rsp_workspace_study_t *s)
{
    const rsp_workspace_params_t *p = &s->params;
    json_key(w, "yz_map");
    json_begin_object(w);
    json_key(w, "x_range");
    const double xr[3] = {p->map_x_min, p->map_x_max, p->map_x_step};
    json_number_array(w, xr, 3);
    json_key(w, "y");
    json_begin_array(w);
    for (int iy = 0; iy < s->map_ny; iy++)
        json_number(w, rsp_workspace_map_y(s, iy));
    json_end_array(w);
    json_key(w, "z");
    json_begin_array(w);
    for (int iz = 0; iz < s->map_nz; iz++)
        json_number(w, rsp_workspace_map_z(s, iz));
    json_end_array(w);
    json_key(w, "speed");
    json_begin_array(w); /* rows y, columns z, as the text table */
    for (int iy = 0; iy < s->map_ny; iy++) {
        json_begin_array(w);
        for (int iz = 0; iz < s->map_nz; iz++)
            json_number(w, s->map[iy + s->map_ny * iz]);
        json_end_array(w);
    }
    json_end_array(w);
    json_key(w, "family");
    json_begin_array(w);
    for (int iy = 0; iy < s->map_ny; iy++) {
        json_begin_array(w);
        for (int iz = 0; iz < s->map_nz; iz++)
            json_int(w, s->map_family[iy + s->map_ny * iz]);
        json_end_array(w);
    }
    json_end_array(w);
    const int b = s->map_best_iy + s->map_ny * s->map_best_iz;
    json_key(w, "best");
    json_begin_object(w);
    json_field_number(w, "y", s->map_best_y);
    json_field_number(w, "z", s->map_best_z);
    json_field_number(w, "speed", s->map_best_value);
    json_field_int(w, "family", s->map_family[b]);
    json_end_object(w);
    json_key(w, "paper_point");
    json_begin_object(w);
    json_field_number(w, "y", -0.5);
    json_field_number(w, "z", -0.6);
    json_field_number(w, "speed", s->map_paper_value);
    json_field_int(w, "rank", s->map_paper_rank);
    json_end_object(w);
    json_end_object(w);
}

static void print_json(json_t *w, const rsp_workspace_study_t *s, int threads)
{
    json_begin_object(w);
    json_field_string(w, "limb", "FR");
    json_grid(w, s);
    json_field_int(w, "ik_calls", s->ik_calls);
    json_field_number(w, "seconds", s->seconds);
    json_field_int(w, "threads", threads);
    json_families(w, s);
    json_rankings(w, s);
    if (s->params.map_enabled)
        json_yz_map(w, s);
    json_end_object(w);
    json_newline(w);
}

/* The numeric flags (--step, --yaw-step, --max-dq, --threads) at argv[*i],
 * each in its range: 0 taken, -1 bad (message printed), 1 not one of them. */
static int workspace_take_number(rsp_workspace_params_t *p, int argc, char **argv, int *i)
{
    const char *a = argv[*i];
    double d;
    int k;
    if (cli_is_flag(a, "--step")) {
        if (cli_take_double(PROG, argc, argv, i, &d) != 0)
            return -1;
        if (!(d >= 0.005 && d <= 0.2)) {
            cli_error(PROG, "--step must be within 0.005..0.2 m, got %g", d);
            return -1;
        }
        p->step = d;
    } else if (cli_is_flag(a, "--yaw-step")) {
        if (cli_take_double(PROG, argc, argv, i, &d) != 0)
            return -1;
        if (!(d >= 1.0 && d <= 360.0)) {
            cli_error(PROG, "--yaw-step must be within 1..360 deg, got %g", d);
            return -1;
        }
        p->yaw_step = d * DEG;
    } else if (cli_is_flag(a, "--max-dq")) {
        if (cli_take_double(PROG, argc, argv, i, &d) != 0)
            return -1;
        if (!(d > 0.0 && d <= M_PI)) {
            cli_error(PROG, "--max-dq must be within (0, pi] rad, got %g", d);
            return -1;
        }
        p->max_joint_jump = d;
    } else if (cli_is_flag(a, "--threads")) {
        if (cli_take_int(PROG, argc, argv, i, &k) != 0)
            return -1;
        if (k < 1 || k > 16) {
            cli_error(PROG, "--threads must be within 1..16, got %d", k);
            return -1;
        }
        p->threads = k;
    } else {
        return 1;
    }
    return 0;
}

/* Reads the command line into *p, *json and *out: -1 to go on, else the exit
 * status (0 after --help). */
static int workspace_parse_args(int argc, char **argv, rsp_workspace_params_t *p, int *json, const char **out)
{
    /* Accept argv starting either after the subcommand or at it. */
    int i = (argc > 0 && strcmp(argv[0], "workspace") == 0) ? 1 : 0;
    rsp_workspace_params_default(p);
    *json = 0;
    *out = NULL;
    for (; i < argc;) {
        const char *a = argv[i];
        int took;
        if (cli_is_flag(a, "--help") || cli_is_flag(a, "-h")) {
            usage(stdout);
            return 0;
        } else if (cli_is_flag(a, "--json")) {
            *json = 1;
            i++;
        } else if ((took = workspace_take_number(p, argc, argv, &i)) <= 0) {
            if (took < 0)
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--pitch")) {
            const char *v;
            if (cli_take_string(PROG, argc, argv, &i, &v) != 0 || parse_pitch_list(v, p) != 0)
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--out")) {
            if (cli_take_string(PROG, argc, argv, &i, out) != 0)
                return CLI_EXIT_USAGE;
            if ((*out)[0] == '\0') {
                cli_error(PROG, "--out expects a file name");
                return CLI_EXIT_USAGE;
            }
        } else {
            cli_error(PROG, "unknown argument '%s' (try --help)", a);
            return CLI_EXIT_USAGE;
        }
    }
    return -1;
}

/* The study on stdout, as JSON or text: 0, or 1 if it could not be written. */
static int workspace_print(const rsp_workspace_study_t *s, int json, int threads)
{
    int status = 0;
    if (json) {
        json_t w;
        json_init(&w, stdout);
        print_json(&w, s, threads);
        if (fflush(stdout) != 0 || json_status(&w) != 0) {
            cli_error(PROG, "%s", w.nonfinite ? "result is not finite" : "cannot write output");
            status = 1;
        }
    } else {
        print_text(s, threads);
        if (fflush(stdout) != 0 || ferror(stdout)) {
            cli_error(PROG, "cannot write output");
            status = 1;
        }
    }
    return status;
}

int cmd_workspace(int argc, char **argv)
{
    rsp_workspace_params_t p;
    int json;
    const char *out;
    const int parsed = workspace_parse_args(argc, argv, &p, &json, &out);
    if (parsed >= 0)
        return parsed;
    /* Open the CSV first: a bad path should not cost a whole study. */
    FILE *csv = NULL;
    if (out && !(csv = fopen(out, "w"))) {
        cli_error(PROG, "cannot open '%s' for writing", out);
        return 1;
    }
    rsp_model_t *model = cli_default_model(PROG);
    if (!model) {
        if (csv)
            fclose(csv);
        return 1;
    }
    rsp_err_t err;
    rsp_workspace_study_t *s = NULL;
    const int rc = rsp_workspace_run(model, &p, isatty(STDERR_FILENO) ? progress : NULL, NULL, &s, &err);
    if (rc != 0) {
        cli_error(PROG, "%s", err.message);
        rsp_model_destroy(model);
        if (csv)
            fclose(csv);
        /* EINVAL: a flag combination the library rejects (e.g. a grid too fine). */
        return rc == RSP_EINVAL ? CLI_EXIT_USAGE : 1;
    }
    long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
    const int threads = p.threads ? p.threads : (ncpu < 1 ? 1 : ncpu > 16 ? 16 : (int)ncpu);
    int status = workspace_print(s, json, threads);
    if (csv && write_csv(csv, out, s) != 0)
        status = 1;
    rsp_workspace_free(s);
    rsp_model_destroy(model);
    return status;
}
