/* Shared command-line helpers for the rsp tools: strict number parsing and a
 * "--flag value" reader that prints one clear line to stderr on bad input,
 * e.g. "rsp-kin: --x expects a number, got 'abc'".
 *
 * Exit-code convention of every rsp tool: 0 success, 1 runtime failure
 * (I/O, solver error), CLI_EXIT_USAGE for bad arguments. */
#ifndef RSP_CLI_ARGS_H
#define RSP_CLI_ARGS_H

#define CLI_EXIT_USAGE 2

/* Whole string s is one finite decimal (or hex) floating-point number: no
 * leading/trailing space or junk, not empty, not inf/nan, no overflow.
 * Returns 0 and sets *out; -1 if malformed, -2 if well-formed but not finite
 * (inf, nan, 1e999); *out is left alone on failure. */
int cli_parse_double(const char *s, double *out);

/* Whole string s is a base-10 integer within int range (same strictness). */
int cli_parse_int(const char *s, int *out);

/* Print "PROG: message\n" to stderr (printf-style). */
void cli_error(const char *prog, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* 1 if arg is exactly flag ("--x"). */
int cli_is_flag(const char *arg, const char *flag);

/* The default robot model, or NULL after printing "PROG: cannot build the
 * robot model: ..." (every tool starts from it). */
struct rsp_model;
struct rsp_model *cli_default_model(const char *prog);

/* `PROG --version`: prints "PROG VERSION (model HASH)" (the default robot
 * model's hash, which every table records) and returns 1 when argv[1] is
 * --version, else 0. */
int cli_version(const char *prog, int argc, char **argv);

/* SIGINT and SIGTERM call handler (sigaction, no SA_RESTART: a blocking
 * call returns EINTR so a loop can see the flag the handler sets). 0 or -1. */
int cli_on_stop_signals(void (*handler)(int));

/* The table directory: `given` (a --tables flag) if not NULL, else
 * $RSP_TABLES if set, else the source tree's tables/default for a program
 * run from its build tree, else the installed one, share/rsp/tables beside
 * the program's bin/. Into buf (n bytes); returns buf. */
const char *cli_tables_dir(const char *given, char *buf, unsigned long n);

/* Readers for the value after the flag at argv[*i]: on success set *out,
 * advance *i past the value and return 0; otherwise print
 *   "PROG: --x expects a value"                (argv ends)
 *   "PROG: --x expects a number, got 'abc'"    (cli_take_double;
 *                                               "a finite number" for inf) 
 *   "PROG: --x expects an integer, got 'abc'"  (cli_take_int)
 * and return -1. The value is taken as it stands even if it starts with
 * '-', so "--x -0.5" works. */
int cli_take_string(const char *prog, int argc, char **argv, int *i, const char **out);
/* cli_take_string, then "PROG: --x expects a path" when it is empty. */
int cli_take_path(const char *prog, int argc, char **argv, int *i, const char **out);
int cli_take_double(const char *prog, int argc, char **argv, int *i, double *out);
int cli_take_int(const char *prog, int argc, char **argv, int *i, int *out);
/* cli_take_int, then "PROG: --x expects lo..hi, got v" when outside. */
int cli_take_int_in(const char *prog, int argc, char **argv, int *i, int *out, int lo, int hi);
/* cli_take_double, then "PROG: --x expects a value in [lo, hi], got v" when
 * outside (nothing is clamped). */
int cli_take_double_in(const char *prog, int argc, char **argv, int *i, double *out, double lo, double hi);

/* An acceleration limit: "inf" (no limit) or a number in [lo, hi]. */
int cli_take_limit_or_inf(const char *prog, int argc, char **argv, int *i, double *out, double lo, double hi);

#endif
