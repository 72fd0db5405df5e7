/* Subcommands of rsp-figures (each returns the exit status). */
#ifndef RSP_FIGURES_COMMANDS_H
#define RSP_FIGURES_COMMANDS_H

int figures_crawl(int argc, char **argv);   /* crawl_figures.c: Fig. 8 and the methods table */
int figures_zmp(int argc, char **argv);     /* zmp_figures.c: Fig. 7, need vs step length */
int figures_compare(int argc, char **argv); /* compare_figures.c: Fig. 12, speed vs limit */

#endif
