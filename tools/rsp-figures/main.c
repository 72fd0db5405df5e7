/* rsp-figures: reproduce the paper's figures on our model as CSV + PNG
 * (Ha & Byl sec. III).
 *   rsp-figures crawl --out DIR ...   Fig. 8 and the crawl table of methods
 * Exit codes: 0 ok, 1 failure, 2 bad arguments. */
#include <stdio.h>
#include <string.h>

#include "cli_args.h"
#include "commands.h"

int main(int argc, char **argv)
{
    if (argc >= 2 && !strcmp(argv[1], "crawl"))
        return figures_crawl(argc - 1, argv + 1);
    if (argc >= 2 && (!strcmp(argv[1], "--help") || !strcmp(argv[1], "-h"))) {
        printf("usage: rsp-figures crawl --out DIR [...]   (rsp-figures crawl --help)\n");
        return 0;
    }
    cli_error("rsp-figures", "expected a subcommand: crawl (see --help)");
    return CLI_EXIT_USAGE;
}
