/* Running gnuplot (pngcairo) on a script file without a shell; the output
 * directory; a clock for progress lines. */
#ifndef RSP_FIGURES_PLOT_H
#define RSP_FIGURES_PLOT_H

/* Runs `gnuplot SCRIPT`; 0 on success, -1 (message printed) otherwise. */
int plot_run_gnuplot(const char *prog, const char *script);

/* d is a directory afterwards (made if missing): 0, or -1. */
int figures_ensure_dir(const char *d);

/* The --out DIR / --tables DIR pair every subcommand takes: if argv[*i] is
 * one of them, its value is checked (a non-empty path), stored and *i
 * advanced: returns 1; 0 when argv[*i] is another flag; -1 after printing
 * the error (exit CLI_EXIT_USAGE). */
int figures_take_dir(const char *prog, int argc, char **argv, int *i, const char **out, const char **tables);

/* After the flags: --out given and the directory there. Returns 0, or the
 * exit code after printing why (CLI_EXIT_USAGE, 1). */
int figures_out_ready(const char *prog, const char *out);

#endif
