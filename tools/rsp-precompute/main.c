/* rsp-precompute: builds and checks the precomputed tables (Ha & Byl sec.
 * I.B: IK lookup tables; sec. II.C: joint-speed map; tables/FORMAT.md).
 *   rsp-precompute ik --family F --out FILE [grid flags]
 *   rsp-precompute verify FILE
 *   rsp-precompute workspace ...
 *   rsp-precompute vi --family F --step-height H --vmax V --out PREFIX
 *   rsp-precompute zmp-shapes --ik FILE --out FILE
 * Exit codes: 0 ok, 1 runtime failure, 2 bad arguments. */
#include <stdio.h>
#include <string.h>

#include "cli_args.h"
#include "commands.h"

static void usage(FILE *o)
{
    fprintf(o, "usage: rsp-precompute ik --family F --out FILE [--x MIN:MAX:STEP] [--y ...]\n"
               "                         [--z ...] [--yaw ...] [--pitch ...] [--threads N]\n"
               "       rsp-precompute verify FILE\n"
               "       rsp-precompute workspace ...\n"
               "       rsp-precompute vi --family F --step-height H --vmax V --out PREFIX\n"
               "       rsp-precompute zmp-shapes --ik FILE --out FILE [--vmax ...] [--amax ...]\n"
               "       rsp-precompute SUBCOMMAND --help\n"
               "  Exit status: 0 ok, 1 failure, 2 bad arguments.\n");
}

int main(int argc, char **argv)
{
    if (cli_version("rsp-precompute", argc, argv))
        return 0;
    if (argc < 2) {
        usage(stderr);
        return CLI_EXIT_USAGE;
    }
    const char *sub = argv[1];
    if (!strcmp(sub, "--help") || !strcmp(sub, "-h")) {
        usage(stdout);
        return 0;
    }
    if (!strcmp(sub, "ik"))
        return cmd_ik(argc - 1, argv + 1);
    if (!strcmp(sub, "verify"))
        return cmd_verify(argc - 1, argv + 1);
    if (!strcmp(sub, "workspace"))
        return cmd_workspace(argc - 1, argv + 1);
    if (!strcmp(sub, "vi"))
        return cmd_vi(argc - 1, argv + 1);
    if (!strcmp(sub, "zmp-shapes"))
        return cmd_shapes(argc - 1, argv + 1);
    cli_error("rsp-precompute", "unknown subcommand '%s' (expected ik, vi, zmp-shapes, verify or workspace)", sub);
    usage(stderr);
    return CLI_EXIT_USAGE;
}
