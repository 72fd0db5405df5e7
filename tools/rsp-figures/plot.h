/* Running gnuplot (pngcairo) on a script file without a shell; the output
 * directory; a clock for progress lines. */
#ifndef RSP_FIGURES_PLOT_H
#define RSP_FIGURES_PLOT_H

/* Runs `gnuplot SCRIPT`; 0 on success, -1 (message printed) otherwise. */
int plot_run_gnuplot(const char *prog, const char *script);

/* d is a directory afterwards (made if missing): 0, or -1. */
int figures_ensure_dir(const char *d);

/* Monotonic wall-clock seconds. */
double figures_now(void);

#endif
