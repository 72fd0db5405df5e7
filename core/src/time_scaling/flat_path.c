/* The flat form of a timed path (rsp_flat_path.h): a header and fixed-offset
 * arrays in the caller's memory, sampled through tp_view_sample, the
 * evaluation every timed-path sampler shares. */
#include "rsp/rsp_flat_path.h"

#include "time_scaling_internal.h"
#include "timed_path_internal.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

#define FLAT_MAGIC 0x48544150544c4652ull /* "RFLTPATH" */
#define FLAT_MAX (1 << 22)
/* What a checked path may hold: durations of 1 ms to a day, lengths within
 * 100 m, phases of a gait's cycle (rsp_crawl.h, rsp_zmp_gait.h: at most 8). */
#define FLAT_MIN_T 1e-3
#define FLAT_MAX_T 86400.0
#define FLAT_MAX_LENGTH 100.0
#define FLAT_MAX_PHASE 64

typedef struct flat_hdr {
    uint64_t magic;
    int32_t cap, gcap;             /* the layout */
    int32_t n, ng, linear, periodic, valid, pad;
    double T, advance_x, cycle_T, cycle_L, t_lo, t_hi;
} flat_hdr_t;

/* Byte offsets of the arrays for capacities cap and gcap. */
typedef struct flat_layout {
    size_t c, m, s, stance, phase, gs, gx, gu, gt, end;
} flat_layout_t;

static size_t up8(size_t n) { return (n + 7u) & ~(size_t)7u; }

static int layout(int cap, int gcap, flat_layout_t *L)
{
    if (cap < 2 || cap > FLAT_MAX || gcap < 2 || gcap > FLAT_MAX)
        return -1;
    const size_t n = (size_t)cap, g = (size_t)gcap;
    L->c = up8(sizeof(flat_hdr_t));
    L->m = L->c + n * TP_D * sizeof(double);
    L->s = L->m + n * TP_D * sizeof(double);
    L->stance = L->s + n * sizeof(double);
    L->phase = L->stance + up8(n * sizeof(unsigned));
    L->gs = L->phase + up8(n * sizeof(int));
    L->gx = L->gs + g * sizeof(double);
    L->gu = L->gx + g * sizeof(double);
    L->gt = L->gu + g * sizeof(double);
    L->end = L->gt + g * sizeof(double);
    return 0;
}

_Static_assert(sizeof(flat_hdr_t) == 88, "the header size RSP_FLAT_PATH_BYTES assumes");

size_t rsp_flat_path_bytes(int cap, int gcap)
{
    flat_layout_t L;
    return layout(cap, gcap, &L) ? 0 : L.end;
}

/* The header as it is now (one copy: the memory may be another process's),
 * checked against the layout and the byte size; the view of its arrays. */
static int open_view(const void *mem, size_t bytes, flat_hdr_t *h, tp_view_t *v)
{
    flat_layout_t L;
    if (!mem || ((uintptr_t)mem & 7u) || bytes < sizeof *h)
        return -1;
    memcpy(h, mem, sizeof *h);
    if (h->magic != FLAT_MAGIC || layout(h->cap, h->gcap, &L) || L.end > bytes || h->valid != 1 || h->n < 2 ||
        h->n > h->cap || h->ng < 2 || h->ng > h->gcap || !(h->T > 0.0) || !isfinite(h->T))
        return -1;
    const unsigned char *b = mem;
    v->n = h->n;
    v->ng = h->ng;
    v->linear = h->linear != 0;
    v->periodic = h->periodic != 0;
    v->c = (const double(*)[TP_D])(const void *)(b + L.c);
    v->m = (const double(*)[TP_D])(const void *)(b + L.m);
    v->s = (const double *)(const void *)(b + L.s);
    v->stance = (const unsigned *)(const void *)(b + L.stance);
    v->phase = (const int *)(const void *)(b + L.phase);
    v->gs = (const double *)(const void *)(b + L.gs);
    v->gx = (const double *)(const void *)(b + L.gx);
    v->gu = (const double *)(const void *)(b + L.gu);
    v->gt = (const double *)(const void *)(b + L.gt);
    v->T = h->T;
    v->advance_x = h->advance_x;
    v->cycle_T = h->cycle_T;
    v->cycle_L = h->cycle_L;
    v->t_lo = h->t_lo;
    v->t_hi = h->t_hi;
    return 0;
}

int rsp_flat_path_init(void *mem, size_t bytes, int cap, int gcap, rsp_err_t *err)
{
    flat_layout_t L;
    if (!mem || ((uintptr_t)mem & 7u) || layout(cap, gcap, &L) || L.end > bytes)
        return rsp_err_set(err, RSP_EINVAL, "flat path: %zu bytes (8-byte aligned) cannot hold %d samples and %d "
                           "profile points", bytes, cap, gcap);
    flat_hdr_t h;
    memset(&h, 0, sizeof h);
    h.magic = FLAT_MAGIC;
    h.cap = cap;
    h.gcap = gcap;
    memcpy(mem, &h, sizeof h);
    return RSP_OK;
}

void rsp_flat_path_clear(void *mem, size_t bytes)
{
    if (!mem || ((uintptr_t)mem & 7u) || bytes < sizeof(flat_hdr_t))
        return;
    flat_hdr_t *h = mem;
    h->valid = 0;
}

int tp_flatten(const tp_view_t *v, void *mem, size_t bytes, rsp_err_t *err)
{
    flat_layout_t L;
    flat_hdr_t h;
    if (!mem || ((uintptr_t)mem & 7u) || bytes < sizeof h)
        return rsp_err_set(err, RSP_EINVAL, "flat path: NULL or misaligned memory");
    memcpy(&h, mem, sizeof h);
    if (h.magic != FLAT_MAGIC || layout(h.cap, h.gcap, &L) || L.end > bytes)
        return rsp_err_set(err, RSP_EINVAL, "flat path: the memory was not laid out by rsp_flat_path_init");
    if (v->n > h.cap || v->ng > h.gcap)
        return rsp_err_set(err, RSP_ERANGE, "flat path: %d samples and %d profile points, room for %d and %d", v->n,
                           v->ng, h.cap, h.gcap);
    flat_hdr_t *w = mem;
    w->valid = 0; /* a reader sees an empty path while the arrays change */
    unsigned char *b = mem;
    const size_t n = (size_t)v->n, g = (size_t)v->ng;
    memcpy(b + L.c, v->c, n * sizeof v->c[0]);
    memcpy(b + L.m, v->m, n * sizeof v->m[0]);
    memcpy(b + L.s, v->s, n * sizeof v->s[0]);
    memcpy(b + L.stance, v->stance, n * sizeof v->stance[0]);
    memcpy(b + L.phase, v->phase, n * sizeof v->phase[0]);
    memcpy(b + L.gs, v->gs, g * sizeof(double));
    memcpy(b + L.gx, v->gx, g * sizeof(double));
    memcpy(b + L.gu, v->gu, g * sizeof(double));
    memcpy(b + L.gt, v->gt, g * sizeof(double));
    h.n = v->n;
    h.ng = v->ng;
    h.linear = v->linear;
    h.periodic = v->periodic;
    h.T = v->T;
    h.advance_x = v->advance_x;
    h.cycle_T = v->cycle_T;
    h.cycle_L = v->cycle_L;
    h.t_lo = v->t_lo;
    h.t_hi = v->t_hi;
    h.valid = 0;
    memcpy(mem, &h, sizeof h);
    w->valid = 1;
    return RSP_OK;
}

int rsp_timed_path_flatten(const rsp_timed_path_t *p, void *mem, size_t bytes, rsp_err_t *err)
{
    tp_view_t v;
    if (tp_view_of(p, &v))
        return rsp_err_set(err, RSP_EINVAL, "flat path: the timed path is not solved");
    return tp_flatten(&v, mem, bytes, err);
}

int rsp_flat_path_sample(const void *mem, size_t bytes, double t, double body[4], double q[RSP_NUM_JOINTS],
                         unsigned *stance, int *phase)
{
    flat_hdr_t h;
    tp_view_t v;
    if (!body || !q || open_view(mem, bytes, &h, &v))
        return RSP_EINVAL;
    const int rc = tp_view_sample(&v, t, body, q, stance, phase);
    if (rc)
        return rc;
    /* memory another process wrote: nothing not finite leaves here */
    double sum = 0.0;
    for (int k = 0; k < 4; k++)
        sum += body[k] * 0.0;
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        sum += q[j] * 0.0;
    return sum == 0.0 ? RSP_OK : RSP_EINVAL;
}

double rsp_flat_path_duration(const void *mem, size_t bytes)
{
    flat_hdr_t h;
    tp_view_t v;
    if (open_view(mem, bytes, &h, &v))
        return NAN;
    return h.cycle_T > 0.0 ? h.cycle_T : h.T;
}

double rsp_flat_path_cycle_time(const void *mem, size_t bytes)
{
    flat_hdr_t h;
    tp_view_t v;
    if (open_view(mem, bytes, &h, &v) || !(h.cycle_T > 0.0))
        return NAN;
    return h.cycle_T;
}

static int all_finite(const double *a, size_t n)
{
    double sum = 0.0;
    for (size_t i = 0; i < n; i++)
        sum += a[i] * 0.0;
    return sum == 0.0;
}

int rsp_flat_path_check(const void *mem, size_t bytes, rsp_err_t *err)
{
    flat_hdr_t h;
    tp_view_t v;
    if (open_view(mem, bytes, &h, &v))
        return rsp_err_set(err, RSP_EFORMAT, "flat path: bad header (magic, layout, counts or duration)");
    const double hd[6] = {h.advance_x, h.cycle_T, h.cycle_L, 0.0, 0.0, 0.0};
    if (!all_finite(hd, 3) || isnan(h.t_lo) || isnan(h.t_hi) || !(h.cycle_T >= 0.0))
        return rsp_err_set(err, RSP_EFORMAT, "flat path: a header number is not finite");
    if (!all_finite(&v.c[0][0], (size_t)v.n * TP_D) || !all_finite(&v.m[0][0], (size_t)v.n * TP_D) ||
        !all_finite(v.s, (size_t)v.n))
        return rsp_err_set(err, RSP_EFORMAT, "flat path: a sample is not finite");
    if (!all_finite(v.gs, (size_t)v.ng) || !all_finite(v.gx, (size_t)v.ng) || !all_finite(v.gu, (size_t)v.ng) ||
        !all_finite(v.gt, (size_t)v.ng))
        return rsp_err_set(err, RSP_EFORMAT, "flat path: a profile point is not finite");
    /* consistent with itself, and within what any of rsp's plans can be */
    if (!(h.t_lo <= 0.0 && h.t_hi >= 0.0) || !(h.T >= FLAT_MIN_T && h.T <= FLAT_MAX_T) ||
        !(h.cycle_T == 0.0 || (h.cycle_T >= FLAT_MIN_T && h.cycle_T <= FLAT_MAX_T)) ||
        !(fabs(h.cycle_L) <= FLAT_MAX_LENGTH) || !(fabs(h.advance_x) <= FLAT_MAX_LENGTH))
        return rsp_err_set(err, RSP_EFORMAT, "flat path: its time window, duration, cycle or advance is out of range");
    if (!(v.gt[0] == 0.0) || !(fabs(v.gt[v.ng - 1] - h.T) <= 1e-9 * h.T) ||
        (h.cycle_T > 0.0 && !(fabs(h.cycle_T - h.T) <= 1e-9 * h.T)))
        return rsp_err_set(err, RSP_EFORMAT, "flat path: its profile does not run from 0 to its duration");
    if (!(v.gs[0] >= v.s[0]) || !(v.gs[v.ng - 1] <= v.s[v.n - 1]))
        return rsp_err_set(err, RSP_EFORMAT, "flat path: its profile runs outside its path");
    for (int i = 0; i < v.n; i++)
        if (v.stance[i] > 15u || v.phase[i] < -1 || v.phase[i] >= FLAT_MAX_PHASE)
            return rsp_err_set(err, RSP_EFORMAT, "flat path: stance mask or phase out of range at sample %d", i);
    for (int i = 1; i < v.n; i++)
        if (!(v.s[i] >= v.s[i - 1]))
            return rsp_err_set(err, RSP_EFORMAT, "flat path: the path parameter falls at sample %d", i);
    for (int i = 0; i < v.ng; i++) {
        if (i > 0 && (!(v.gs[i] >= v.gs[i - 1]) || !(v.gt[i] >= v.gt[i - 1])))
            return rsp_err_set(err, RSP_EFORMAT, "flat path: the profile falls at point %d", i);
        if (!(v.gx[i] >= 0.0))
            return rsp_err_set(err, RSP_EFORMAT, "flat path: s'^2 < 0 at profile point %d", i);
    }
    return RSP_OK;
}
