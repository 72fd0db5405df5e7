/* Running gnuplot (pngcairo) on a script file without a shell. */
#ifndef RSP_FIGURES_PLOT_H
#define RSP_FIGURES_PLOT_H

/* Runs `gnuplot SCRIPT`; 0 on success, -1 (message printed) otherwise. */
int plot_run_gnuplot(const char *prog, const char *script);

#endif
