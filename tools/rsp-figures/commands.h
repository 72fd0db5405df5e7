/* Subcommands of rsp-figures (each returns the exit status). */
#ifndef RSP_FIGURES_COMMANDS_H
#define RSP_FIGURES_COMMANDS_H

int figures_crawl(int argc, char **argv); /* crawl_figures.c: Fig. 8 and the methods table */

#endif
