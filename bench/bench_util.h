/* What every benchmark needs besides rsp_clock_s (rsp_clock.h): the
 * comparison qsort takes for medians. Header-only. */
#ifndef RSP_BENCH_UTIL_H
#define RSP_BENCH_UTIL_H

static inline int bench_cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

#endif
