/* rsp-precompute verify FILE: full validation of a table against the
 * default model (container checks of tables/FORMAT.md plus the layout
 * checks of its kind: rsp_ik_table_open for IK tables, rsp_vi_table_open on
 * the value/policy pair for VI tables, rsp_zmp_shape_table_open with the IK
 * table beside it for shape tables), then the header and a summary. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli_args.h"
#include "commands.h"
#include "common.h"
#include "rsp/rsp_ik_table.h"
#include "rsp/rsp_table_file.h"
#include "rsp/rsp_vi_table.h"
#include "rsp/rsp_zmp_shape_table.h"

static const char *PROG = "rsp-precompute verify";

/* A VI table: find its sibling by the file name and check the pair. */
static int verify_vi(const rsp_model_t *model, const char *path, uint32_t kind)
{
    const char *mine = kind == RSP_TABLE_KIND_VI_VALUE ? ".value.rspt" : ".policy.rspt";
    const char *other = kind == RSP_TABLE_KIND_VI_VALUE ? ".policy.rspt" : ".value.rspt";
    const size_t n = strlen(path), m = strlen(mine);
    if (n <= m || strcmp(path + n - m, mine) || n - m + 16 > 4096) {
        cli_error(PROG, "INVALID: %s: a VI table must be named PREFIX%s (its pair is PREFIX%s)", path, mine,
                  other);
        return 1;
    }
    char sib[4096];
    snprintf(sib, sizeof sib, "%.*s%s", (int)(n - m), path, other);
    const char *vp = kind == RSP_TABLE_KIND_VI_VALUE ? path : sib;
    const char *pp = kind == RSP_TABLE_KIND_VI_VALUE ? sib : path;
    rsp_err_t err;
    rsp_vi_table_t *t = NULL;
    if (rsp_vi_table_open(model, vp, pp, &t, &err) != 0) {
        cli_error(PROG, "INVALID: %s", err.message);
        return 1;
    }
    rsp_table_t *c = NULL;
    if (rsp_table_open(path, kind, NULL, &c, &err) == 0) {
        rsp_table_print_header(c, path, stdout);
        rsp_table_close(c);
    }
    printf("VI table pair: family %d, step height %.3f m, ground_z %.3f m, v_max %.3f rad/s\n",
           rsp_vi_table_family(t), rsp_vi_table_step_height(t), rsp_vi_table_ground_z(t), rsp_vi_table_v_max(t));
    for (int k = 0; k < rsp_vi_table_length_count(t); k++) {
        rsp_swing_path_t sw;
        double v = NAN;
        if (rsp_vi_table_has_path(t, k) && rsp_vi_table_swing(t, k, rsp_vi_table_v_max(t), &sw, &v) == 0)
            printf("  L %.3f m: start x %.3f, end x %.3f, %d waypoints, VI value %.4f s\n", rsp_vi_table_length(t, k),
                   sw.w[0][0], sw.w[sw.n - 1][0], sw.n, v);
        else
            printf("  L %.3f m: no feasible pair\n", rsp_vi_table_length(t, k));
    }
    printf("OK %s (with %s)\n", path, sib);
    rsp_vi_table_close(t);
    return 0;
}

/* A shape table: with the IK table of its family in the same directory. */
static int verify_shapes(const rsp_model_t *model, const char *path)
{
    rsp_err_t err;
    rsp_err_clear(&err);
    rsp_table_t *c = NULL;
    double fam = 0.0;
    if (rsp_table_open(path, RSP_TABLE_KIND_ZMP_SHAPES, NULL, &c, &err) || rsp_table_param(c, "family", &fam) ||
        !(fam >= 1 && fam <= 8)) {
        cli_error(PROG, "INVALID: %s: %s", path, err.message[0] ? err.message : "no family parameter");
        rsp_table_close(c);
        return 1;
    }
    const char *slash = strrchr(path, '/');
    char ik_path[4200];
    snprintf(ik_path, sizeof ik_path, "%.*sik_family%d.rspt", slash ? (int)(slash - path + 1) : 0, path, (int)fam);
    rsp_ik_table_t *ik = NULL;
    rsp_zmp_shape_table_t *t = NULL;
    if (rsp_ik_table_open(model, ik_path, &ik, &err) || rsp_zmp_shape_table_open(model, ik, path, &t, &err)) {
        cli_error(PROG, "INVALID: %s (shape tables are checked with the IK table beside them, %s)", err.message,
                  ik_path);
        rsp_ik_table_close(ik);
        rsp_table_close(c);
        return 1;
    }
    rsp_table_print_header(c, path, stdout);
    const rsp_zmp_shape_grid_t *g = rsp_zmp_shape_table_grid(t);
    int found = 0;
    for (int a = 0; a < g->amax_count; a++)
        for (int v = 0; v < g->vmax_count; v++) {
            rsp_zmp_gait_params_t P;
            rsp_zmp_gait_params_default(&P);
            P.legs.step_height = rsp_zmp_shape_table_step_height(t);
            P.legs.v_max = g->vmax_min + v * g->vmax_step;
            P.legs.a_max = g->amax_min + a * g->amax_step;
            rsp_zmp_optimal_result_t r;
            found += !rsp_zmp_shape_table_lookup(t, &P, &r, NULL, NULL, &err) && r.found;
        }
    printf("shape table: family %d, H %.3f m, %d x %d limits, %d with a feasible shape (IK table %s)\n", (int)fam,
           rsp_zmp_shape_table_step_height(t), g->vmax_count, g->amax_count, found, ik_path);
    printf("OK %s\n", path);
    rsp_zmp_shape_table_close(t);
    rsp_ik_table_close(ik);
    rsp_table_close(c);
    return 0;
}

int cmd_verify(int argc, char **argv)
{
    if (argc == 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h"))) {
        printf("usage: rsp-precompute verify FILE\n"
               "  Validates FILE against the default robot model: an IK table (kind 1), or\n"
               "  one of a VI pair PREFIX.value.rspt / PREFIX.policy.rspt (kinds 2, 3; both\n"
               "  files are checked together), or a two-at-a-time shape table (kind 4; with\n"
               "  the IK table of its family beside it):\n"
               "  exit 0 valid, 1 invalid (message on stderr), 2 bad arguments.\n");
        return 0;
    }
    if (argc != 2 || argv[1][0] == '-') {
        cli_error(PROG, "expects exactly one table file (usage: rsp-precompute verify FILE)");
        return CLI_EXIT_USAGE;
    }
    const char *path = argv[1];
    rsp_model_t *model = cli_default_model(PROG);
    if (!model)
        return 1;
    rsp_err_t err;
    /* The kind decides the layout checks. */
    {
        rsp_table_t *any = NULL;
        if (rsp_table_open(path, 0, NULL, &any, &err) != 0) {
            cli_error(PROG, "INVALID: %s", err.message);
            rsp_model_destroy(model);
            return 1;
        }
        const uint32_t kind = rsp_table_header(any)->kind;
        rsp_table_close(any);
        if (kind == RSP_TABLE_KIND_VI_VALUE || kind == RSP_TABLE_KIND_VI_POLICY ||
            kind == RSP_TABLE_KIND_ZMP_SHAPES) {
            const int rc =
                kind == RSP_TABLE_KIND_ZMP_SHAPES ? verify_shapes(model, path) : verify_vi(model, path, kind);
            rsp_model_destroy(model);
            return rc;
        }
    }
    rsp_ik_table_t *t = NULL;
    if (rsp_ik_table_open(model, path, &t, &err) != 0) {
        cli_error(PROG, "INVALID: %s", err.message);
        rsp_model_destroy(model);
        return 1;
    }
    const rsp_table_t *c = rsp_ik_table_container(t);
    const rsp_table_header_t *h = rsp_table_header(c);
    rsp_table_print_header(c, path, stdout);
    double nr = 0, nm = 0;
    rsp_table_param(c, "n_reachable", &nr);
    rsp_table_param(c, "n_multiple", &nm);
    const uint64_t nv = rsp_ik_table_valid_count(t);
    const rsp_yaw_law_t *law = rsp_ik_table_yaw_law(t);
    printf("IK table: family %d (FR limb, others mirrored)\n", rsp_ik_table_family(t));
    printf("  points %llu, reachable %.0f, valid %llu, multiple-solution points %.0f\n",
           (unsigned long long)h->record_count, nr, (unsigned long long)nv, nm);
    printf("  valid_frac=%.6f\n", (double)nv / (double)h->record_count);
    if (law->valid)
        printf("  yaw law: psi = %.6f %+.6f (x - %.2f) %+.6f (y - %.2f) %+.6f (z - %.2f) rad\n"
               "           rms %.4f rad, max %.4f rad over %d points in x [%.2f, %.2f] "
               "y [%.2f, %.2f] z [%.2f, %.2f]\n",
               law->c[0], law->c[1], law->ref[0], law->c[2], law->ref[1], law->c[3], law->ref[2],
               law->rms, law->max_resid, law->npts, law->region[0], law->region[1],
               law->region[2], law->region[3], law->region[4], law->region[5]);
    else
        printf("  yaw law: not fitted (no valid points in the fit region)\n");
    printf("OK %s\n", path);
    rsp_ik_table_close(t);
    rsp_model_destroy(model);
    return 0;
}
