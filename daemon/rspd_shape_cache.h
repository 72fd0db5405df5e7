/* The two-at-a-time gait's shape searches, memoized (rspd_planner.c). A
 * search (rsp_zmp_optimal.h) costs about 40 candidate plans, ~0.7 s, and
 * its result depends only on the limits, the step height and the step
 * length (free or given), so a repeated request skips it, and a new one
 * starts from the cached shape nearest in vmax, which converges in fewer
 * candidates (RSPD_SHAPE_WARM_EVALS) than the cold search's scan of L: on
 * our model the warm result is at least as fast as the cold one at every
 * limit tried (0.5..2 rad/s from 1 rad/s; amax 5 from 20 rad/s^2).
 * The crawl's step-length scan (one cycle built per table length) is
 * memoized the same way in a second cache: its key has the crawl's family,
 * its result only the step length chosen (result.step_length).
 * A two-at-a-time entry also keeps its last plan's first configuration, so
 * a repeated request starts moving before its plan is built.
 * A fixed number of entries, allocated with the planner and replaced least
 * recently used first: nothing is allocated per request. Not thread-safe
 * (the planner thread alone uses it). */
#ifndef RSPD_SHAPE_CACHE_H
#define RSPD_SHAPE_CACHE_H

#include "rsp/rsp_zmp_optimal.h"

#define RSPD_SHAPE_CACHE_N 16
#define RSPD_SHAPE_WARM_EVALS 16

typedef struct rspd_shape_key {
    double vmax, amax;   /* rad/s, rad/s^2 */
    double step_height;  /* m */
    double step_length;  /* m, NAN: the search chooses */
    int family;          /* the crawl's IK family (0 for the two-at-a-time gait's shapes) */
    int crawl_cycle;     /* the crawl's cycle, RSP_GAIT_REQUEST_T_CRAWL_CYCLE_* (0 for the shapes) */
} rspd_shape_key_t;

typedef struct rspd_shape_entry {
    int used;
    unsigned long long stamp; /* last use, for the replacement */
    rspd_shape_key_t key;
    rsp_zmp_optimal_result_t result; /* found or not: both are answers */
    int have_start;                  /* the first configuration of its plan of start_cycles */
    int start_cycles;
    double q_start[RSP_NUM_JOINTS], body_start[4];
} rspd_shape_entry_t;

typedef struct rspd_shape_cache {
    unsigned long long clock;
    int hits, misses;
    rspd_shape_entry_t e[RSPD_SHAPE_CACHE_N];
} rspd_shape_cache_t;

void rspd_shape_cache_init(rspd_shape_cache_t *c);
/* The result searched for exactly this key (and marks it used), or NULL. */
const rsp_zmp_optimal_result_t *rspd_shape_cache_find(rspd_shape_cache_t *c, const rspd_shape_key_t *k);
/* The entry with a found shape nearest to k, or NULL if none. Distance:
 * |ln(vmax / vmax')| + 0.1 (|ln(amax / amax')| + |H - H'| / 0.06 m), so vmax
 * decides, since the shape follows it most. */
const rspd_shape_entry_t *rspd_shape_cache_nearest(const rspd_shape_cache_t *c, const rspd_shape_key_t *k);
/* Stores r for k, replacing k's entry, a free one or the least recently used. */
void rspd_shape_cache_put(rspd_shape_cache_t *c, const rspd_shape_key_t *k, const rsp_zmp_optimal_result_t *r);
/* The first configuration of the plan of k's shape over `cycles` cycles,
 * kept with the shape (the preview controller's start depends on the whole
 * reference, so on the cycles too): 1 and q, body filled if known. */
int rspd_shape_cache_start(const rspd_shape_cache_t *c, const rspd_shape_key_t *k, int cycles,
                           double q[RSP_NUM_JOINTS], double body[4]);
/* Keeps it for k's entry (nothing if k has none). */
void rspd_shape_cache_set_start(rspd_shape_cache_t *c, const rspd_shape_key_t *k, int cycles,
                                const double q[RSP_NUM_JOINTS], const double body[4]);
/* The search parameters for k: the defaults, with a given step length fixed
 * (bounds and start), and, warm started from `warm` (may be NULL), its shape
 * as the start (so the scan of L is skipped) and RSPD_SHAPE_WARM_EVALS. */
void rspd_shape_search_params(const rspd_shape_key_t *k, const rspd_shape_entry_t *warm,
                              rsp_zmp_optimal_params_t *o);

#endif
