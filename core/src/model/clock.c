/* The monotonic clock (rsp_clock.h). */
#include "rsp/rsp_clock.h"

#include <time.h>

int64_t rsp_clock_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t); /* cannot fail for CLOCK_MONOTONIC with a valid pointer */
    return (int64_t)t.tv_sec * 1000000000LL + t.tv_nsec;
}

int64_t rsp_clock_us(void) { return rsp_clock_ns() / 1000; }

double rsp_clock_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}
