/* Helpers shared by the rsp-precompute subcommands (the default model comes
 * from cli_default_model in tools/cli_args.h). */
#ifndef RSP_PRECOMPUTE_COMMON_H
#define RSP_PRECOMPUTE_COMMON_H

/* Monotonic clock, seconds. */
double pc_now_s(void);

#endif
