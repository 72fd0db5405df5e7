/* The crawl searches' random numbers (the gradient search, the whole-cycle
 * polish): splitmix64 and a Box-Muller normal, deterministic for a seed on
 * every platform (no libc rand). */
#ifndef RSP_CRAWL_RNG_H
#define RSP_CRAWL_RNG_H

#include <math.h>
#include <stdint.h>

static inline uint64_t crawl_rng_u64(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static inline double crawl_rng_uniform01(uint64_t *s)
{
    return ((double)(crawl_rng_u64(s) >> 11) + 0.5) / 9007199254740992.0;
}

static inline double crawl_rng_gauss(uint64_t *s)
{
    const double u = crawl_rng_uniform01(s), v = crawl_rng_uniform01(s);
    return sqrt(-2.0 * log(u)) * cos(2.0 * M_PI * v);
}

#endif
