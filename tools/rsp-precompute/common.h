/* Helpers shared by the rsp-precompute subcommands (the default model comes
 * from cli_default_model in core/support/cli_args.h). */
#ifndef RSP_PRECOMPUTE_COMMON_H
#define RSP_PRECOMPUTE_COMMON_H

#include <stdint.h>

/* A grid axis typed as MIN:MAX:STEP ('pi' and '-pi' accepted): MAX - MIN
 * must be a whole number of steps (to 1e-6 of a step), 1..100000 of them;
 * with is_yaw a span of 2 pi is periodic (MAX not stored). The step is
 * re-derived from the span so typed decimals of e.g. 2pi/48 give the exact
 * grid. Prints the problem and returns -1 on bad input. */
typedef struct pc_range {
    double min, step;
    int count;
    int periodic;
} pc_range_t;
int pc_parse_range(const char *prog, const char *flag, const char *s, int is_yaw, pc_range_t *r);

/* Progress on stderr when it is a terminal (and not quiet): percent and ETA
 * per stage, at most 5 updates a second. pc_progress matches the core's
 * progress callbacks (ctx = the pc_progress_t). */
typedef struct pc_progress {
    const char *prog;
    int tty, printed;
    double t0, t_stage, last;
    char stage[32];
} pc_progress_t;
void pc_progress_init(pc_progress_t *p, const char *prog, int quiet);
void pc_progress(void *ctx, const char *stage, uint64_t done, uint64_t total);
void pc_progress_end(pc_progress_t *p);

#endif
