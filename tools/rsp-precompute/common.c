/* Helpers shared by the rsp-precompute subcommands (common.h). */
#include "common.h"

#include <time.h>


double pc_now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}
