/* rsp-figures: reproduce the paper's figures on our model as CSV + PNG
 * (Ha & Byl sec. III).
 *   rsp-figures crawl --out DIR ...     Fig. 8 and the crawl table of methods
 *   rsp-figures zmp --out DIR ...       Fig. 7: two-at-a-time need vs step length
 *   rsp-figures compare --out DIR ...   Fig. 12: two-at-a-time vs crawl speed vs limit
 * Exit codes: 0 ok, 1 failure, 2 bad arguments. */
#include <stdio.h>
#include <string.h>

#include "cli_args.h"
#include "commands.h"

int main(int argc, char **argv)
{
    if (cli_version("rsp-figures", argc, argv))
        return 0;
    if (argc >= 2 && !strcmp(argv[1], "crawl"))
        return figures_crawl(argc - 1, argv + 1);
    if (argc >= 2 && !strcmp(argv[1], "zmp"))
        return figures_zmp(argc - 1, argv + 1);
    if (argc >= 2 && !strcmp(argv[1], "compare"))
        return figures_compare(argc - 1, argv + 1);
    if (argc >= 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h"))) {
        printf("usage: rsp-figures crawl --out DIR [...]     Fig. 8 and the crawl methods table\n"
               "       rsp-figures zmp --out DIR [...]       Fig. 7, two-at-a-time need vs step length\n"
               "       rsp-figures compare --out DIR [...]   Fig. 12, two-at-a-time vs crawl speed vs limit\n"
               "  (rsp-figures SUBCOMMAND --help for each)\n");
        return 0;
    }
    cli_error("rsp-figures", "expected a subcommand: crawl, zmp or compare (see --help)");
    return CLI_EXIT_USAGE;
}
