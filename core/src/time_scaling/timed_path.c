/* A dense geometric path timed by the time scaling (rsp_timed_path.h):
 * chord-length parameter, three-point derivatives, cubic Hermite sampling. */
#include "rsp/rsp_timed_path.h"

#include "time_scaling_internal.h"
#include "timed_path_internal.h"

#include "model_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define D TP_D

int rsp_timed_path_create(const rsp_model_t *model, int capacity, int grid_capacity, rsp_timed_path_t **out,
                          rsp_err_t *err)
{
    if (!model || !out || capacity < 16 || capacity > (1 << 22) || grid_capacity < 16 ||
        grid_capacity > 2 * capacity)
        return rsp_err_set(err, RSP_EINVAL, "timed path: NULL model, or capacity %d / grid %d out of range",
                           capacity, grid_capacity);
    *out = NULL;
    rsp_timed_path_t *p = calloc(1, sizeof *p);
    if (!p)
        return rsp_err_set(err, RSP_ENOMEM, "timed path: out of memory");
    p->model = model;
    p->cap = capacity;
    p->gcap = grid_capacity;
    const size_t n = (size_t)capacity;
    p->c = malloc(sizeof *p->c * n);
    p->m = malloc(sizeof *p->m * n);
    p->tri = malloc(sizeof *p->tri * n);
    p->s = malloc(sizeof *p->s * n);
    p->t = malloc(sizeof *p->t * n);
    p->stance = malloc(sizeof *p->stance * n);
    p->phase = malloc(sizeof *p->phase * n);
    p->seg_start = malloc(n);
    p->grid = malloc(sizeof *p->grid * (size_t)grid_capacity);
    p->gs = malloc(sizeof *p->gs * (size_t)grid_capacity);
    p->gf = malloc(sizeof *p->gf * (size_t)grid_capacity);
    p->glo = malloc(sizeof *p->glo * (size_t)grid_capacity);
    int rc = RSP_OK;
    if (!p->c || !p->m || !p->tri || !p->s || !p->t || !p->stance || !p->phase || !p->seg_start || !p->grid || !p->gs || !p->gf || !p->glo)
        rc = rsp_err_set(err, RSP_ENOMEM, "timed path: out of memory for %d samples", capacity);
    if (!rc)
        rc = rsp_time_scaling_create(model, grid_capacity, &p->ts, err);
    if (rc) {
        rsp_timed_path_destroy(p);
        return rc;
    }
    p->T = NAN;
    *out = p;
    return RSP_OK;
}

void rsp_timed_path_destroy(rsp_timed_path_t *p)
{
    if (!p)
        return;
    free(p->c);
    free(p->m);
    free(p->tri);
    free(p->s);
    free(p->t);
    free(p->stance);
    free(p->phase);
    free(p->seg_start);
    free(p->grid);
    free(p->gs);
    free(p->gf);
    free(p->glo);
    rsp_time_scaling_destroy(p->ts);
    free(p);
}

void rsp_timed_path_clear(rsp_timed_path_t *p)
{
    if (!p)
        return;
    p->n = 0;
    p->solved = 0;
    p->T = NAN;
}

int rsp_timed_path_count(const rsp_timed_path_t *p) { return p ? p->n : 0; }
double rsp_timed_path_duration(const rsp_timed_path_t *p) { return p && p->solved ? p->T : NAN; }
const rsp_time_scaling_t *rsp_timed_path_scaling(const rsp_timed_path_t *p) { return p ? p->ts : NULL; }

static void push(rsp_timed_path_t *p, const double c[D], unsigned stance, int phase, int start)
{
    memcpy(p->c[p->n], c, sizeof p->c[0]);
    p->stance[p->n] = stance;
    p->phase[p->n] = phase;
    p->seg_start[p->n] = (unsigned char)start;
    p->n++;
}

int rsp_timed_path_add(rsp_timed_path_t *p, const double body[4], const double q[RSP_NUM_JOINTS], unsigned stance,
                       int phase, int corner)
{
    if (!p || !body || !q)
        return RSP_EINVAL;
    double c[D];
    memcpy(c, body, 4 * sizeof c[0]);
    memcpy(c + 4, q, RSP_NUM_JOINTS * sizeof c[0]);
    for (int j = 0; j < D; j++)
        if (!isfinite(c[j]))
            return RSP_EINVAL;
    p->solved = 0;
    if (p->n == 0) {
        if (p->cap < 1)
            return RSP_ERANGE;
        push(p, c, stance, phase, 1);
        return RSP_OK;
    }
    double d2 = 0.0; /* a zero chord would divide the spline by zero */
    for (int j = 0; j < D; j++)
        d2 += (c[j] - p->c[p->n - 1][j]) * (c[j] - p->c[p->n - 1][j]);
    if (!(d2 > 0.0))
        return RSP_OK;
    if (corner && !p->seg_start[p->n - 1]) {
        /* The previous sample ends a segment; a copy of it starts the next,
         * labelled like the new samples. */
        if (p->n + 2 > p->cap)
            return RSP_ERANGE;
        const double *prev = p->c[p->n - 1];
        double tmp[D];
        memcpy(tmp, prev, sizeof tmp);
        push(p, tmp, stance, phase, 1);
    }
    if (p->n + 1 > p->cap)
        return RSP_ERANGE;
    push(p, c, stance, phase, 0);
    return RSP_OK;
}

/* Chord length within segments (0 across a corner), normalised to [0, 1]. */
static double parameterise(rsp_timed_path_t *p)
{
    p->s[0] = 0.0;
    for (int i = 1; i < p->n; i++) {
        double d2 = 0.0;
        if (!p->seg_start[i])
            for (int j = 0; j < D; j++) {
                const double d = p->c[i][j] - p->c[i - 1][j];
                d2 += d * d;
            }
        p->s[i] = p->s[i - 1] + sqrt(d2);
    }
    const double total = p->s[p->n - 1];
    if (total > 0.0)
        for (int i = 0; i < p->n; i++)
            p->s[i] /= total;
    return total;
}

/* One-sided three-point first derivative at a segment's end (i = a or b). */
static void end_slope(const rsp_timed_path_t *p, int a, int b, int i, double d1[D])
{
    const double *s = p->s;
    if (b - a < 2) {
        for (int j = 0; j < D; j++)
            d1[j] = (p->c[b][j] - p->c[a][j]) / (s[b] - s[a]);
        return;
    }
    const int k = i == a ? a + 1 : b - 1;
    const double h1 = s[k] - s[k - 1], h2 = s[k + 1] - s[k];
    double w0, w1, w2;
    if (i == a) {
        w0 = -(2.0 * h1 + h2) / (h1 * (h1 + h2));
        w1 = (h1 + h2) / (h1 * h2);
        w2 = -h1 / (h2 * (h1 + h2));
    } else {
        w0 = h2 / (h1 * (h1 + h2));
        w1 = -(h1 + h2) / (h1 * h2);
        w2 = (2.0 * h2 + h1) / (h2 * (h1 + h2));
    }
    for (int j = 0; j < D; j++)
        d1[j] = w0 * p->c[k - 1][j] + w1 * p->c[k][j] + w2 * p->c[k + 1][j];
}

/* The clamped cubic spline of segment [a, b] (end slopes from end_slope):
 * its second derivatives at the samples into M (p->m), by the Thomas
 * algorithm on the tridiagonal system (one factorisation for all D
 * coordinates). */
static void spline_segment(rsp_timed_path_t *p, int a, int b)
{
    const double *s = p->s;
    double (*M)[D] = p->m;
    double *cp = p->tri;
    double ya[D], yb[D];
    end_slope(p, a, b, a, ya);
    end_slope(p, a, b, b, yb);
    const int n = b - a + 1;
    /* Row r (sample a + r): lower l_r, diagonal d_r, upper u_r; RHS in M. */
    for (int r = 0; r < n; r++) {
        const int k = a + r;
        const double hl = r > 0 ? s[k] - s[k - 1] : 0.0, hr = r < n - 1 ? s[k + 1] - s[k] : 0.0;
        const double l = hl, d = 2.0 * (hl + hr), u = hr;
        for (int j = 0; j < D; j++) {
            const double gr = r < n - 1 ? (p->c[k + 1][j] - p->c[k][j]) / hr : yb[j];
            const double gl = r > 0 ? (p->c[k][j] - p->c[k - 1][j]) / hl : ya[j];
            M[k][j] = 6.0 * (gr - gl);
        }
        /* Forward sweep. */
        const double den = r > 0 ? d - l * cp[r - 1] : d;
        cp[r] = u / den;
        for (int j = 0; j < D; j++)
            M[k][j] = (M[k][j] - (r > 0 ? l * M[k - 1][j] : 0.0)) / den;
    }
    for (int r = n - 2; r >= 0; r--)
        for (int j = 0; j < D; j++)
            M[a + r][j] -= cp[r] * M[a + r + 1][j];
    /* A coordinate that holds still over part of the segment (a stance leg
     * while another swings) gets second derivatives there that decay from
     * the motion by a factor of about 3.7 per sample; below 1e-12 of the
     * coordinate's largest they are zero, so that the spline holds it
     * exactly (it moves less than 1e-12 of the segment's bend) and the time
     * scaling sees a joint or limb that does not move. */
    double big[D];
    for (int j = 0; j < D; j++)
        big[j] = 0.0;
    for (int k = a; k <= b; k++)
        for (int j = 0; j < D; j++)
            big[j] = fmax(big[j], fabs(M[k][j]));
    for (int k = a; k <= b; k++)
        for (int j = 0; j < D; j++)
            if (fabs(M[k][j]) <= 1e-12 * big[j])
                M[k][j] = 0.0;
}

/* The spline of interval [lo, lo + 1] at f in [0, 1]: value, first and
 * second derivative in s (any of them may be NULL). */
static void spline_at(const rsp_timed_path_t *p, int lo, double f, double c[D], double d1[D], double d2[D])
{
    const int hi = lo + 1;
    const double h = p->s[hi] - p->s[lo], g = 1.0 - f;
    const double *y0 = p->c[lo], *y1 = p->c[hi], *M0 = p->m[lo], *M1 = p->m[hi];
    for (int j = 0; j < D; j++) {
        if (c)
            c[j] = g * y0[j] + f * y1[j] + h * h / 6.0 * ((g * g * g - g) * M0[j] + (f * f * f - f) * M1[j]);
        if (d1)
            d1[j] = (y1[j] - y0[j]) / h + h / 6.0 * (-(3.0 * g * g - 1.0) * M0[j] + (3.0 * f * f - 1.0) * M1[j]);
        if (d2)
            d2[j] = g * M0[j] + f * M1[j];
    }
}

static void grid_point(const rsp_timed_path_t *p, int lo, double f, rsp_ts_point_t *g)
{
    double c[D], d1[D], d2[D];
    spline_at(p, lo, f, c, d1, d2);
    g->s = p->s[lo] + f * (p->s[lo + 1] - p->s[lo]);
    memcpy(g->body, c, 4 * sizeof(double));
    memcpy(g->dbody, d1, 4 * sizeof(double));
    memcpy(g->ddbody, d2, 4 * sizeof(double));
    memcpy(g->q, c + 4, RSP_NUM_JOINTS * sizeof(double));
    memcpy(g->dq, d1 + 4, RSP_NUM_JOINTS * sizeof(double));
    memcpy(g->ddq, d2 + 4, RSP_NUM_JOINTS * sizeof(double));
    g->stance = f <= 0.0 ? p->stance[lo] : (f >= 1.0 ? p->stance[lo + 1] : p->stance[lo] & p->stance[lo + 1]);
}

static void grid_add(rsp_timed_path_t *p, int lo, double f)
{
    p->glo[p->ng] = lo;
    p->gf[p->ng] = f;
    p->gs[p->ng] = p->s[lo] + f * (p->s[lo + 1] - p->s[lo]);
    p->ng++;
}

/* The splines of every segment and the initial grid: each segment's ends
 * and every step-th sample between. */
static int build_grid(rsp_timed_path_t *p, int grid_step, rsp_err_t *err)
{
    if (!(parameterise(p) > 0.0))
        return rsp_err_set(err, RSP_EINVAL, "timed path: the path does not move");
    int segs = 0;
    for (int i = 0; i < p->n; i++)
        segs += p->seg_start[i];
    const int room = p->gcap - 2 * segs;
    if (room < 0)
        return rsp_err_set(err, RSP_ERANGE, "timed path: %d segments need more than %d grid points", segs, p->gcap);
    int step = grid_step;
    if (p->n / step > room / 2) /* half the grid kept for refinement */
        step = (2 * p->n + room - 1) / (room > 1 ? room : 1) + 1;
    p->ng = 0;
    for (int a = 0; a < p->n;) {
        int b = a + 1;
        while (b < p->n && !p->seg_start[b])
            b++;
        b--; /* [a, b] is the segment */
        if (b <= a)
            return rsp_err_set(err, RSP_EINVAL, "timed path: a segment of one sample at %d", a);
        spline_segment(p, a, b);
        /* Every step-th sample, and both samples of every contact switch
         * (the supports on either side must both be seen). */
        for (int i = a, last = a - step; i < b; i++) {
            const int sw = (i > a && p->stance[i] != p->stance[i - 1]) || p->stance[i] != p->stance[i + 1];
            if ((i - last >= step && (i == a || b - i >= step / 2)) || sw) {
                if (p->ng >= p->gcap - 1)
                    return rsp_err_set(err, RSP_ERANGE, "timed path: more than %d grid points", p->gcap);
                grid_add(p, i, 0.0);
                last = i;
            }
        }
        if (p->ng >= p->gcap)
            return rsp_err_set(err, RSP_ERANGE, "timed path: more than %d grid points", p->gcap);
        grid_add(p, b - 1, 1.0);
        a = b + 1;
    }
    return RSP_OK;
}

/* The sample interval [a, a + 1] holding path parameter sv: the last a
 * with s_a <= sv, at most n - 2 (after a corner, its copy). */
static int sample_interval(const rsp_timed_path_t *p, double sv)
{
    int a = 0, b = p->n - 1;
    while (b - a > 1) {
        const int mid = (a + b) / 2;
        if (p->s[mid] <= sv)
            a = mid;
        else
            b = mid;
    }
    return a;
}

/* Split the grid intervals around path parameter sv (the interval holding
 * it and its neighbours in the same segment) at their midpoints. Returns
 * the number of points added. */
static int refine_at(rsp_timed_path_t *p, double sv)
{
    int lo = 0, hi = p->ng - 1;
    while (hi - lo > 1) {
        const int mid = (lo + hi) / 2;
        if (p->gs[mid] <= sv)
            lo = mid;
        else
            hi = mid;
    }
    int added = 0;
    for (int i = lo + 1; i >= lo - 1; i--) {
        if (i < 0 || i + 1 >= p->ng || p->ng >= p->gcap || !(p->gs[i + 1] > p->gs[i]))
            continue;
        const double sm = 0.5 * (p->gs[i] + p->gs[i + 1]);
        /* The sample interval holding sm (strictly inside a segment). */
        const int a = sample_interval(p, sm);
        const double h = p->s[a + 1] - p->s[a];
        if (!(h > 0.0))
            continue;
        memmove(&p->glo[i + 2], &p->glo[i + 1], sizeof p->glo[0] * (size_t)(p->ng - i - 1));
        memmove(&p->gf[i + 2], &p->gf[i + 1], sizeof p->gf[0] * (size_t)(p->ng - i - 1));
        memmove(&p->gs[i + 2], &p->gs[i + 1], sizeof p->gs[0] * (size_t)(p->ng - i - 1));
        p->glo[i + 1] = a;
        p->gf[i + 1] = (sm - p->s[a]) / h;
        p->gs[i + 1] = sm;
        p->ng++;
        added++;
    }
    return added;
}

static int solve_grid(rsp_timed_path_t *p, const rsp_ts_limits_t *L, rsp_ts_boundary_t bc, double advance_x,
                      rsp_ts_result_t *res, rsp_err_t *err)
{
    p->solved = 0;
    for (int i = 0; i < p->ng; i++)
        grid_point(p, p->glo[i], p->gf[i], &p->grid[i]);
    int rc = rsp_time_scaling_solve(p->ts, p->grid, p->ng, L, bc, res, err);
    if (rc)
        return rc;
    p->T = res->duration;
    if (!(p->T > 0.0) || !isfinite(p->T))
        return rsp_err_set(err, RSP_EUNREACHABLE, "timed path: duration %g s", p->T);
    for (int i = 0; i < p->n; i++)
        p->t[i] = rsp_time_scaling_time_at(p->ts, p->s[i]);
    p->periodic = bc == RSP_TS_PERIODIC;
    p->advance_x = advance_x;
    p->solved = 1;
    return RSP_OK;
}

int rsp_timed_path_solve(rsp_timed_path_t *p, const rsp_ts_limits_t *L, rsp_ts_boundary_t bc, int grid_step,
                         double advance_x, rsp_ts_result_t *res, rsp_err_t *err)
{
    if (!p || !L || !res)
        return rsp_err_set(err, RSP_EINVAL, "timed path: NULL argument");
    p->solved = 0;
    if (p->n < 2)
        return rsp_err_set(err, RSP_EINVAL, "timed path: %d samples (at least 2)", p->n);
    if (grid_step < 1 || !isfinite(advance_x))
        return rsp_err_set(err, RSP_EINVAL, "timed path: grid_step %d < 1 or advance %g not finite", grid_step,
                           advance_x);
    int rc = build_grid(p, grid_step, err);
    if (rc)
        return rc;
    return solve_grid(p, L, bc, advance_x, res, err);
}

int tp_view_of(const rsp_timed_path_t *p, tp_view_t *v)
{
    if (!p || !p->solved)
        return RSP_EINVAL;
    const double *gs, *gx, *gu, *gt;
    const int ng = rsp_time_scaling_profile(p->ts, &gs, &gx, &gu, &gt, NULL);
    if (ng < 2 || p->n < 2)
        return RSP_EINVAL;
    v->n = p->n;
    v->ng = ng;
    v->linear = p->ts->free_u;
    v->periodic = p->periodic;
    v->c = (const double(*)[TP_D])p->c;
    v->m = (const double(*)[TP_D])p->m;
    v->s = p->s;
    v->stance = p->stance;
    v->phase = p->phase;
    v->gs = gs;
    v->gx = gx;
    v->gu = gu;
    v->gt = gt;
    v->T = p->T;
    v->advance_x = p->advance_x;
    v->cycle_T = 0.0;
    v->cycle_L = 0.0;
    v->t_lo = -INFINITY;
    v->t_hi = INFINITY;
    return RSP_OK;
}

/* The sample interval [a, a + 1] of the view holding path parameter sv:
 * the last a with s_a <= sv, at most n - 2 (sample_interval's rule). */
static int view_interval(const tp_view_t *v, double sv)
{
    int a = 0, b = v->n - 1;
    while (b - a > 1) {
        const int mid = (a + b) / 2;
        if (v->s[mid] <= sv)
            a = mid;
        else
            b = mid;
    }
    return a;
}

/* The configuration at path parameter sv (no periodic shift). */
static void view_config_at_s(const tp_view_t *v, double sv, double body[4], double q[RSP_NUM_JOINTS],
                             unsigned *stance, int *phase)
{
    const int lo = view_interval(v, sv), hi = lo + 1;
    const double h = v->s[hi] - v->s[lo];
    double c[D];
    if (!(h > 0.0)) {
        memcpy(c, v->c[hi], sizeof c);
    } else {
        double f = (sv - v->s[lo]) / h;
        f = f < 0.0 ? 0.0 : (f > 1.0 ? 1.0 : f);
        /* The saturation rule's timing is linear between samples. */
        const int lin = v->linear;
        const double g = 1.0 - f, k0 = h * h / 6.0 * (g * g * g - g), k1 = h * h / 6.0 * (f * f * f - f);
        for (int j = 0; j < D; j++)
            c[j] = g * v->c[lo][j] + f * v->c[hi][j] + (lin ? 0.0 : k0 * v->m[lo][j] + k1 * v->m[hi][j]);
    }
    memcpy(body, c, 4 * sizeof c[0]);
    memcpy(q, c + 4, RSP_NUM_JOINTS * sizeof c[0]);
    if (stance)
        *stance = v->stance[lo] & v->stance[hi];
    if (phase)
        *phase = v->phase[hi];
}

int tp_view_sample(const tp_view_t *v, double t, double body[4], double q[RSP_NUM_JOINTS], unsigned *stance,
                   int *phase)
{
    if (!body || !q || !isfinite(t) || !(t >= v->t_lo) || !(t <= v->t_hi))
        return RSP_EINVAL;
    /* the crawl's cycle (rsp_crawl_plan_sample) */
    double cycles = 0.0;
    if (v->cycle_T > 0.0) {
        cycles = floor(t / v->cycle_T);
        t -= cycles * v->cycle_T;
        if (t >= v->cycle_T)
            t = v->cycle_T;
    }
    double shift = 0.0;
    if (v->periodic) {
        const double c = floor(t / v->T);
        t -= c * v->T;
        shift = c * v->advance_x;
    }
    double sv;
    if (ts_profile_eval(v->ng, v->gs, v->gx, v->gu, v->gt, v->linear, t, &sv, NULL, NULL))
        return RSP_EINVAL;
    view_config_at_s(v, sv, body, q, stance, phase);
    body[0] += shift;
    if (v->cycle_T > 0.0)
        body[0] += cycles * v->cycle_L;
    return RSP_OK;
}

int rsp_timed_path_sample(const rsp_timed_path_t *p, double t, double body[4], double q[RSP_NUM_JOINTS],
                          unsigned *stance, int *phase)
{
    tp_view_t v;
    if (tp_view_of(p, &v))
        return RSP_EINVAL;
    return tp_view_sample(&v, t, body, q, stance, phase);
}

int rsp_timed_path_sample_s(const rsp_timed_path_t *p, double s, double body[4], double q[RSP_NUM_JOINTS],
                            unsigned *stance, int *phase)
{
    tp_view_t v;
    if (!body || !q || !(s >= 0.0 && s <= 1.0) || tp_view_of(p, &v))
        return RSP_EINVAL;
    view_config_at_s(&v, s, body, q, stance, phase);
    return RSP_OK;
}

/* The grid point at path parameter sv (inside a segment). */
static void grid_point_at(const rsp_timed_path_t *p, double sv, rsp_ts_point_t *g)
{
    int a = sample_interval(p, sv);
    if (!(p->s[a + 1] > p->s[a]) && a > 0)
        a--; /* a corner's copy: the interval that ends there */
    const double h = p->s[a + 1] - p->s[a];
    grid_point(p, a, h > 0.0 ? fmin(fmax((sv - p->s[a]) / h, 0.0), 1.0) : 0.0, g);
}

int rsp_timed_path_stop(const rsp_timed_path_t *p, rsp_time_scaling_t *stop, rsp_ts_point_t *buf, int cap,
                        const rsp_ts_limits_t *L, double t0, double s_stop, rsp_ts_result_t *res, rsp_err_t *err)
{
    if (!p || !p->solved || !stop || !buf || !L || !res)
        return rsp_err_set(err, RSP_EINVAL, "timed path stop: NULL argument, or an unsolved path");
    /* a periodic timing is braked within one of its cycles: t0 is cycle time */
    if (p->periodic && !(t0 >= 0.0 && t0 < p->T))
        return rsp_err_set(err, RSP_EINVAL, "timed path stop: t0 %g outside the cycle [0, %g)", t0, p->T);
    double s0, sd0;
    if (!isfinite(t0) || rsp_time_scaling_eval(p->ts, t0, &s0, &sd0, NULL) || !(s_stop > s0 && s_stop <= 1.0))
        return rsp_err_set(err, RSP_EINVAL, "timed path stop: t0 %g or s_stop %g outside the path", t0, s_stop);
    int n = 0;
    grid_point_at(p, s0, &buf[n++]);
    for (int i = 0; i < p->ng && n < cap - 1; i++)
        if (p->gs[i] > s0 && p->gs[i] < s_stop)
            grid_point(p, p->glo[i], p->gf[i], &buf[n++]);
    if (n >= cap - 1)
        return rsp_err_set(err, RSP_ERANGE, "timed path stop: more than %d grid points", cap);
    grid_point_at(p, s_stop, &buf[n++]);
    return rsp_time_scaling_solve_stop(stop, buf, n, L, sd0 * sd0, res, err);
}

int rsp_timed_path_sampler(void *ctx, double t, rsp_config_t *config, unsigned *stance)
{
    double body[4], q[RSP_NUM_JOINTS];
    const int rc = rsp_timed_path_sample((const rsp_timed_path_t *)ctx, t, body, q, stance, NULL);
    if (rc)
        return rc;
    ts_config(body, q, config);
    return RSP_OK;
}

int rsp_timed_path_samples(const rsp_timed_path_t *p, const double **t, const int **phase, const unsigned **stance)
{
    if (!p || !p->solved)
        return 0;
    if (t)
        *t = p->t;
    if (phase)
        *phase = p->phase;
    if (stance)
        *stance = p->stance;
    return p->n;
}

int rsp_timed_path_config(const rsp_timed_path_t *p, int i, double body[4], double q[RSP_NUM_JOINTS])
{
    if (!p || i < 0 || i >= p->n || !body || !q)
        return RSP_EINVAL;
    memcpy(body, p->c[i], 4 * sizeof(double));
    memcpy(q, p->c[i] + 4, RSP_NUM_JOINTS * sizeof(double));
    return RSP_OK;
}

int rsp_timed_path_solve_checked(rsp_timed_path_t *p, const rsp_ts_limits_t *limits, rsp_ts_boundary_t bc,
                                 int grid_step, double advance_x, rsp_ts_result_t *res,
                                 rsp_timed_check_report_t *ck, rsp_err_t *err)
{
    if (!ck || !limits)
        return rsp_err_set(err, RSP_EINVAL, "timed path: NULL argument");
    rsp_ts_limits_t L = *limits; /* solved with; checked against *limits */
    /* Until the joint speeds and accelerations pass, the check leaves out
     * the balance and the clearance: the kinematic check costs a fifth of
     * the whole one, and those rounds only refine the grid. */
    rsp_ts_limits_t kin = *limits;
    kin.balance = 0;
    kin.clearance = NAN;
    int kinematic = 1;
    int rc = rsp_timed_path_solve(p, &L, bc, grid_step, advance_x, res, err);
    for (int round = 0; !rc; round++) {
        if ((rc = rsp_timed_check(p->model, rsp_timed_path_sampler, p, 0.0, p->T, 1e-3, kinematic ? &kin : limits, ck,
                                  err)))
            return rc;
        if (kinematic && ck->ok) {
            kinematic = 0;
            if ((rc = rsp_timed_check(p->model, rsp_timed_path_sampler, p, 0.0, p->T, 1e-3, limits, ck, err)))
                return rc;
        }
        /* The saturation rule times the samples themselves: no midpoints.
         * A timing given up on while only the kinematics were checked gets
         * the whole check, so that its report covers balance and
         * clearance too. */
        if (ck->ok || round + 1 >= RSP_TIMED_PATH_ROUNDS || p->ts->free_u)
            return kinematic ? rsp_timed_check(p->model, rsp_timed_path_sampler, p, 0.0, p->T, 1e-3, limits, ck, err)
                             : RSP_OK;
        /* Refine the grid where a limit was exceeded; where the excess is
         * the spline's between grid points rather than the grid's, a
         * margin grown by the excess removes it. */
        int added = 0;
        for (int k = 0; k < ck->marks; k++) {
            double sv;
            if (rsp_time_scaling_eval(p->ts, fmod(ck->mark_time[k], p->T), &sv, NULL, NULL) == 0)
                added += refine_at(p, sv);
        }
        int tightened = 0;
        if (round >= RSP_TIMED_PATH_REFINE_FIRST) {
            if (ck->peak_speed > limits->v_max && L.v_margin < 0.1) {
                L.v_margin = fmin(0.1, 1.0 - (1.0 - L.v_margin) * limits->v_max / ck->peak_speed * (1.0 - 1e-4));
                tightened = 1;
            }
            if (isfinite(limits->a_max) && ck->peak_accel > limits->a_max && L.a_margin < 0.15) {
                L.a_margin = fmin(0.15, 1.0 - (1.0 - L.a_margin) * limits->a_max / ck->peak_accel * (1.0 - 1e-3));
                tightened = 1;
            }
        }
        if (!added && !tightened)
            return kinematic ? rsp_timed_check(p->model, rsp_timed_path_sampler, p, 0.0, p->T, 1e-3, limits, ck, err)
                             : RSP_OK;
        rc = solve_grid(p, &L, bc, advance_x, res, err);
    }
    return rc;
}
