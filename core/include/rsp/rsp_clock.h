/* The monotonic clock (CLOCK_MONOTONIC) that every timing in rsp uses:
 * planning times, benchmarks, the daemon's deadlines. Never the wall clock,
 * which steps. */
#ifndef RSP_CLOCK_H
#define RSP_CLOCK_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Seconds, nanoseconds and microseconds since an arbitrary fixed point. */
double rsp_clock_s(void);
int64_t rsp_clock_ns(void);
int64_t rsp_clock_us(void);

#ifdef __cplusplus
}
#endif
#endif
