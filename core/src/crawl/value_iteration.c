/* Value iteration, eq. (3) of Ha & Byl (sec. II.C): V(s) = min_A [C(S, A, S')
 * + gamma V(S')], gamma = 1, a unique goal with fixed cost 0, values started
 * at 0 and swept synchronously until none changes; and Dijkstra on the same
 * graph as its reference. See rsp_value_iteration.h. */
#include "rsp/rsp_value_iteration.h"

#include "vi_internal.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

int rsp_vi_solution_create(const rsp_vi_mesh_t *m, rsp_vi_solution_t **out, rsp_err_t *err)
{
    if (!m || !out)
        return rsp_err_set(err, RSP_EINVAL, "vi: NULL argument");
    rsp_vi_solution_t *s = calloc(1, sizeof *s);
    if (!s)
        return rsp_err_set(err, RSP_ENOMEM, "vi: out of memory");
    s->n_states = m->n;
    s->goal = -1;
    s->value = malloc(sizeof *s->value * (size_t)m->n);
    s->policy = malloc(sizeof *s->policy * (size_t)m->n);
    if (!s->value || !s->policy) {
        rsp_vi_solution_destroy(s);
        return rsp_err_set(err, RSP_ENOMEM, "vi: out of memory for %d states", m->n);
    }
    *out = s;
    return RSP_OK;
}

void rsp_vi_solution_destroy(rsp_vi_solution_t *s)
{
    if (!s)
        return;
    free(s->value);
    free(s->policy);
    free(s);
}

typedef struct sweep_ctx {
    const rsp_vi_mesh_t *m;
    const unsigned char *reach;
    const double *vold;
    double *vnew;
    int32_t *policy;
    int goal, nth;
    int changed[64];
} sweep_ctx_t;

typedef struct sweep_arg {
    sweep_ctx_t *c;
    int tid;
} sweep_arg_t;

/* One synchronous Bellman sweep over this thread's states; returns whether
 * any value changed. Ties go to the first edge (targets are sorted). */
static int sweep_part(const sweep_ctx_t *c, int tid)
{
    const rsp_vi_mesh_t *m = c->m;
    int changed = 0;
    for (int s = tid; s < m->n; s += c->nth) {
        if (!c->reach[s] || s == c->goal)
            continue;
        double best = INFINITY;
        int32_t arg = -1;
        for (uint64_t e = m->off[s]; e < m->off[s + 1]; e++) {
            const int32_t t = m->tgt[e];
            if (!c->reach[t])
                continue;
            const double v = (double)m->cost[e] + c->vold[t];
            if (v < best) {
                best = v;
                arg = t;
            }
        }
        if (best != c->vold[s])
            changed = 1;
        c->vnew[s] = best;
        c->policy[s] = arg;
    }
    return changed;
}

static void *sweep_thread(void *arg)
{
    sweep_arg_t *a = arg;
    a->c->changed[a->tid] = sweep_part(a->c, a->tid);
    return NULL;
}

int rsp_vi_solve(const rsp_vi_mesh_t *m, int goal, int max_iterations, rsp_vi_solution_t *sol,
                 rsp_err_t *err)
{
    if (!m || !sol || sol->n_states != m->n)
        return rsp_err_set(err, RSP_EINVAL, "vi: NULL or mismatched solution");
    if (goal < 0 || goal >= m->n || !m->valid[goal])
        return rsp_err_set(err, RSP_EINVAL, "vi: goal state %d is not a VALID mesh state", goal);
    if (max_iterations < 1)
        return rsp_err_set(err, RSP_EINVAL, "vi: max_iterations %d < 1", max_iterations);
    unsigned char *reach = calloc((size_t)m->n, 1);
    double *other = malloc(sizeof(double) * (size_t)m->n);
    if (!reach || !other) {
        free(reach);
        free(other);
        return rsp_err_set(err, RSP_ENOMEM, "vi: out of memory");
    }
    /* States that can reach the goal: a forward fixpoint (sweeps until no
     * flag changes; at most the graph's diameter). */
    reach[goal] = 1;
    for (int changed = 1; changed;) {
        changed = 0;
        for (int s = 0; s < m->n; s++) {
            if (reach[s])
                continue;
            for (uint64_t e = m->off[s]; e < m->off[s + 1]; e++)
                if (reach[m->tgt[e]]) {
                    reach[s] = 1;
                    changed = 1;
                    break;
                }
        }
    }
    sol->goal = goal;
    sol->reachable = 0;
    for (int s = 0; s < m->n; s++) {
        sol->value[s] = reach[s] ? 0.0 : INFINITY;
        other[s] = sol->value[s];
        sol->policy[s] = -1;
        sol->reachable += reach[s];
    }
    double *vold = sol->value, *vnew = other;
    int it = 0, converged = 0;
    const int nth = m->p.threads;
    sweep_ctx_t c = {m, reach, NULL, NULL, sol->policy, goal, nth, {0}};
    for (; it < max_iterations; it++) {
        c.vold = vold;
        c.vnew = vnew;
        int changed = 0;
        pthread_t th[64];
        sweep_arg_t args[64];
        int started = 1;
        for (int t = 1; t < nth; t++) {
            args[t] = (sweep_arg_t){&c, t};
            if (pthread_create(&th[t], NULL, sweep_thread, &args[t]) != 0)
                break;
            started++;
        }
        /* Shares a worker could not take are swept here (same result). */
        for (int t = started; t < nth; t++)
            c.changed[t] = sweep_part(&c, t);
        c.changed[0] = sweep_part(&c, 0);
        for (int t = 1; t < started; t++)
            pthread_join(th[t], NULL);
        for (int t = 0; t < nth; t++)
            changed |= c.changed[t];
        double *t = vold;
        vold = vnew;
        vnew = t;
        if (!changed) {
            converged = 1;
            it++;
            break;
        }
    }
    if (vold != sol->value)
        memcpy(sol->value, vold, sizeof(double) * (size_t)m->n);
    sol->iterations = it;
    free(reach);
    free(other);
    if (!converged)
        return rsp_err_set(err, RSP_ENOCONVERGE, "vi: no convergence in %d sweeps", max_iterations);
    return RSP_OK;
}

/* ---- Dijkstra (reference) ------------------------------------------------ */

typedef struct heap_item {
    double v;
    int32_t s;
} heap_item_t;

static void heap_push(heap_item_t *h, int *n, heap_item_t x)
{
    int i = (*n)++;
    while (i > 0) {
        const int p = (i - 1) / 2;
        if (h[p].v < x.v || (h[p].v == x.v && h[p].s <= x.s))
            break;
        h[i] = h[p];
        i = p;
    }
    h[i] = x;
}

static heap_item_t heap_pop(heap_item_t *h, int *n)
{
    const heap_item_t top = h[0], x = h[--*n];
    int i = 0;
    for (;;) {
        int c = 2 * i + 1;
        if (c >= *n)
            break;
        if (c + 1 < *n && (h[c + 1].v < h[c].v || (h[c + 1].v == h[c].v && h[c + 1].s < h[c].s)))
            c++;
        if (x.v < h[c].v || (x.v == h[c].v && x.s <= h[c].s))
            break;
        h[i] = h[c];
        i = c;
    }
    h[i] = x;
    return top;
}

int rsp_vi_dijkstra(const rsp_vi_mesh_t *m, int goal, double *value, rsp_err_t *err)
{
    if (!m || !value)
        return rsp_err_set(err, RSP_EINVAL, "vi: NULL argument");
    if (goal < 0 || goal >= m->n || !m->valid[goal])
        return rsp_err_set(err, RSP_EINVAL, "vi: goal state %d is not a VALID mesh state", goal);
    const uint64_t ne = m->off[m->n];
    /* Reverse graph: predecessors of every state with the edge's cost. */
    uint64_t *roff = calloc((size_t)m->n + 1, sizeof *roff);
    int32_t *rsrc = malloc(sizeof *rsrc * (size_t)(ne ? ne : 1));
    float *rcost = malloc(sizeof *rcost * (size_t)(ne ? ne : 1));
    uint64_t *fill = malloc(sizeof *fill * (size_t)m->n);
    heap_item_t *heap = malloc(sizeof *heap * (size_t)(ne + 1));
    unsigned char *done = calloc((size_t)m->n, 1);
    int rc = RSP_OK;
    if (!roff || !rsrc || !rcost || !fill || !heap || !done) {
        rc = rsp_err_set(err, RSP_ENOMEM, "vi: out of memory");
        goto out;
    }
    for (uint64_t e = 0; e < ne; e++)
        roff[m->tgt[e] + 1]++;
    for (int s = 0; s < m->n; s++)
        roff[s + 1] += roff[s];
    memcpy(fill, roff, sizeof *fill * (size_t)m->n);
    for (int s = 0; s < m->n; s++)
        for (uint64_t e = m->off[s]; e < m->off[s + 1]; e++) {
            const uint64_t k = fill[m->tgt[e]]++;
            rsrc[k] = s;
            rcost[k] = m->cost[e];
        }
    for (int s = 0; s < m->n; s++)
        value[s] = INFINITY;
    value[goal] = 0.0;
    int hn = 0;
    heap_push(heap, &hn, (heap_item_t){0.0, goal});
    while (hn > 0) {
        const heap_item_t it = heap_pop(heap, &hn);
        if (done[it.s])
            continue;
        done[it.s] = 1;
        for (uint64_t k = roff[it.s]; k < roff[it.s + 1]; k++) {
            const int32_t p = rsrc[k];
            const double v = (double)rcost[k] + value[it.s]; /* the same sum as the sweep */
            if (!done[p] && v < value[p]) {
                value[p] = v;
                heap_push(heap, &hn, (heap_item_t){v, p});
            }
        }
    }
out:
    free(roff);
    free(rsrc);
    free(rcost);
    free(fill);
    free(heap);
    free(done);
    return rc;
}

int rsp_vi_extract_path(const rsp_vi_solution_t *sol, int start, int32_t *states, int max)
{
    if (!sol || !states || max < 1 || start < 0 || start >= sol->n_states)
        return -1;
    if (!isfinite(sol->value[start]))
        return 0;
    int n = 0, s = start;
    /* Values strictly decrease along the policy, so this ends at the goal
     * within n_states steps. */
    while (n < max && n <= sol->n_states) {
        states[n++] = s;
        if (s == sol->goal)
            return n;
        s = sol->policy[s];
        if (s < 0)
            return 0;
    }
    return -1;
}
