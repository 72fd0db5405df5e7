/* rsp-precompute verify FILE: full validation of an IK table against the
 * default model (container checks of tables/FORMAT.md plus the IK layout of
 * rsp_ik_table_open), then the header and an IK summary on stdout. */
#include <stdio.h>
#include <string.h>

#include "cli_args.h"
#include "commands.h"
#include "common.h"
#include "rsp/rsp_ik_table.h"
#include "rsp/rsp_table_file.h"

static const char *PROG = "rsp-precompute verify";

int cmd_verify(int argc, char **argv)
{
    if (argc == 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h"))) {
        printf("usage: rsp-precompute verify FILE\n"
               "  Validates FILE (an IK table, kind 1) against the default robot model:\n"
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
