/* Memoized shape searches (rspd_shape_cache.h). */
#include "rspd_shape_cache.h"

#include <math.h>
#include <string.h>

void rspd_shape_cache_init(rspd_shape_cache_t *c) { memset(c, 0, sizeof *c); }

/* Equal keys: the same numbers as sent (a repeated request repeats them
 * exactly), a free step length matching only a free one. */
static int same(const rspd_shape_key_t *a, const rspd_shape_key_t *b)
{
    const int la = isnan(a->step_length), lb = isnan(b->step_length);
    return a->vmax == b->vmax && a->amax == b->amax && a->step_height == b->step_height && a->family == b->family &&
           a->crawl_cycle == b->crawl_cycle && la == lb && (la || a->step_length == b->step_length);
}

static int index_of(const rspd_shape_cache_t *c, const rspd_shape_key_t *k)
{
    for (int i = 0; i < RSPD_SHAPE_CACHE_N; i++)
        if (c->e[i].used && same(&c->e[i].key, k))
            return i;
    return -1;
}

const rsp_zmp_optimal_result_t *rspd_shape_cache_find(rspd_shape_cache_t *c, const rspd_shape_key_t *k)
{
    const int i = index_of(c, k);
    if (i < 0) {
        c->misses++;
        return NULL;
    }
    c->hits++;
    c->e[i].stamp = ++c->clock;
    return &c->e[i].result;
}

const rspd_shape_entry_t *rspd_shape_cache_nearest(const rspd_shape_cache_t *c, const rspd_shape_key_t *k)
{
    const rspd_shape_entry_t *best = NULL;
    double best_d = INFINITY;
    for (int i = 0; i < RSPD_SHAPE_CACHE_N; i++) {
        const rspd_shape_entry_t *e = &c->e[i];
        if (!e->used || !e->result.found)
            continue;
        const double d = fabs(log(k->vmax / e->key.vmax)) +
                         0.1 * (fabs(log(k->amax / e->key.amax)) + fabs(k->step_height - e->key.step_height) / 0.06);
        if (d < best_d) {
            best_d = d;
            best = e;
        }
    }
    return best;
}

void rspd_shape_cache_put(rspd_shape_cache_t *c, const rspd_shape_key_t *k, const rsp_zmp_optimal_result_t *r)
{
    int i = index_of(c, k);
    for (int j = 0; i < 0 && j < RSPD_SHAPE_CACHE_N; j++)
        if (!c->e[j].used)
            i = j;
    if (i < 0) {
        i = 0;
        for (int j = 1; j < RSPD_SHAPE_CACHE_N; j++)
            if (c->e[j].stamp < c->e[i].stamp)
                i = j;
    }
    if (index_of(c, k) != i)
        c->e[i].have_start = 0; /* another key's start */
    c->e[i].used = 1;
    c->e[i].stamp = ++c->clock;
    c->e[i].key = *k;
    c->e[i].result = *r;
}

int rspd_shape_cache_start(const rspd_shape_cache_t *c, const rspd_shape_key_t *k, int cycles,
                           double q[RSP_NUM_JOINTS], double body[4])
{
    const int i = index_of(c, k);
    if (i < 0 || !c->e[i].have_start || c->e[i].start_cycles != cycles)
        return 0;
    memcpy(q, c->e[i].q_start, sizeof c->e[i].q_start);
    memcpy(body, c->e[i].body_start, sizeof c->e[i].body_start);
    return 1;
}

void rspd_shape_cache_set_start(rspd_shape_cache_t *c, const rspd_shape_key_t *k, int cycles,
                                const double q[RSP_NUM_JOINTS], const double body[4])
{
    const int i = index_of(c, k);
    if (i < 0)
        return;
    memcpy(c->e[i].q_start, q, sizeof c->e[i].q_start);
    memcpy(c->e[i].body_start, body, sizeof c->e[i].body_start);
    c->e[i].start_cycles = cycles;
    c->e[i].have_start = 1;
}

void rspd_shape_search_params(const rspd_shape_key_t *k, const rspd_shape_entry_t *warm, rsp_zmp_optimal_params_t *o)
{
    rsp_zmp_optimal_params_default(o);
    if (warm) {
        /* the shape as it was, T_s not rescaled by the vmax ratio
         * (docs/time_scaling.md, the daemon) */
        for (int i = 0; i < RSP_ZMP_SHAPES; i++) /* within this search's bounds, where its steps can move */
            o->start[i] = fmin(fmax(warm->result.shape[i], o->lo[i]), o->hi[i]);
        o->max_evals = RSPD_SHAPE_WARM_EVALS;
    }
    if (!isnan(k->step_length))
        o->lo[RSP_ZMP_SHAPE_L] = o->hi[RSP_ZMP_SHAPE_L] = o->start[RSP_ZMP_SHAPE_L] = k->step_length;
}
