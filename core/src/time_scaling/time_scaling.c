/* Time-optimal path parameterization by reachability analysis (Pham & Pham,
 * IEEE T-RO 2018, sec. IV-V; rsp_time_scaling.h): the controllable sets
 * backward, then the greedy forward pass. The constraint rows come from
 * time_scaling_constraints.c. */
#include "rsp/rsp_time_scaling.h"

#include "time_scaling_internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

void rsp_ts_limits_default(rsp_ts_limits_t *l)
{
    if (!l)
        return;
    l->v_max = 1.0;
    l->a_max = RSP_AMAX_DEFAULT;
    l->balance = 1;
    l->zmp_margin = RSP_TS_ZMP_MARGIN_DEFAULT;
    l->mu = RSP_TS_MU_DEFAULT;
    l->v_margin = RSP_TS_V_MARGIN_DEFAULT;
    l->a_margin = RSP_TS_A_MARGIN_DEFAULT;
    l->sd_max = INFINITY;
    l->clearance = 0.01;
    l->zmp_check_margin = 0.0;
}

int rsp_ts_limits_check(const rsp_ts_limits_t *l, rsp_err_t *err)
{
    if (!l)
        return rsp_err_set(err, RSP_EINVAL, "time scaling: NULL limits");
    if (!(l->v_max > 0.0) || !isfinite(l->v_max))
        return rsp_err_set(err, RSP_EINVAL, "time scaling: v_max %g must be a positive finite joint speed (rad/s)",
                           l->v_max);
    if (!(l->a_max > 0.0) || isnan(l->a_max))
        return rsp_err_set(err, RSP_EINVAL, "time scaling: a_max %g must be > 0 rad/s^2 (inf: no limit)", l->a_max);
    if (l->balance != 0 && l->balance != 1)
        return rsp_err_set(err, RSP_EINVAL, "time scaling: balance must be 0 or 1");
    if (!(l->zmp_margin >= 0.0 && l->zmp_margin < 0.05))
        return rsp_err_set(err, RSP_EINVAL, "time scaling: zmp_margin %g outside [0, 0.05) m", l->zmp_margin);
    if (!(l->mu > 0.0) || isnan(l->mu))
        return rsp_err_set(err, RSP_EINVAL, "time scaling: mu %g must be > 0 (inf: no friction limit)", l->mu);
    if (!(l->v_margin >= 0.0 && l->v_margin < 0.2) || !(l->a_margin >= 0.0 && l->a_margin < 0.2))
        return rsp_err_set(err, RSP_EINVAL, "time scaling: margins %g, %g outside [0, 0.2)", l->v_margin,
                           l->a_margin);
    if (!(l->zmp_check_margin >= 0.0 && l->zmp_check_margin < 0.05))
        return rsp_err_set(err, RSP_EINVAL, "time scaling: zmp_check_margin %g outside [0, 0.05) m",
                           l->zmp_check_margin);
    if (!isnan(l->clearance) && !(l->clearance >= 0.0 && l->clearance < 0.5))
        return rsp_err_set(err, RSP_EINVAL, "time scaling: clearance %g outside [0, 0.5) m (NAN: none)",
                           l->clearance);
    if (!(l->sd_max > 0.0) || isnan(l->sd_max))
        return rsp_err_set(err, RSP_EINVAL, "time scaling: sd_max %g must be > 0 (inf: none)", l->sd_max);
    return RSP_OK;
}

int rsp_time_scaling_create(const rsp_model_t *model, int capacity, rsp_time_scaling_t **out, rsp_err_t *err)
{
    if (!model || !out || capacity < 2 || capacity > 1000000)
        return rsp_err_set(err, RSP_EINVAL, "time scaling: NULL model or capacity %d outside 2..1000000", capacity);
    *out = NULL;
    rsp_time_scaling_t *ts = calloc(1, sizeof *ts);
    if (!ts)
        return rsp_err_set(err, RSP_ENOMEM, "time scaling: out of memory");
    ts->model = model;
    ts->cap = capacity;
    const size_t n = (size_t)capacity;
    ts->rows = malloc(sizeof *ts->rows * n);
    ts->s = malloc(sizeof *ts->s * n);
    ts->x = malloc(sizeof *ts->x * n);
    ts->u = malloc(sizeof *ts->u * n);
    ts->t = malloc(sizeof *ts->t * n);
    ts->klo = malloc(sizeof *ts->klo * n);
    ts->khi = malloc(sizeof *ts->khi * n);
    ts->bind = malloc(sizeof *ts->bind * n);
    ts->dq_next = malloc(sizeof *ts->dq_next * n);
    int rc = RSP_OK;
    if (!ts->dq_next || !ts->rows || !ts->s || !ts->x || !ts->u || !ts->t || !ts->klo || !ts->khi || !ts->bind)
        rc = rsp_err_set(err, RSP_ENOMEM, "time scaling: out of memory for %d grid points", capacity);
    if (rc) {
        rsp_time_scaling_destroy(ts);
        return rc;
    }
    ts_body_moments(model, ts->moments);
    *out = ts;
    return RSP_OK;
}

void rsp_time_scaling_destroy(rsp_time_scaling_t *ts)
{
    if (!ts)
        return;
    free(ts->rows);
    free(ts->s);
    free(ts->x);
    free(ts->u);
    free(ts->t);
    free(ts->klo);
    free(ts->khi);
    free(ts->bind);
    free(ts->dq_next);
    free(ts);
}

/* ---- the per-step LP ------------------------------------------------------- */

/* Half-plane p x + q y <= r in the step's variables (x = x_i, y = x_{i+1}). */
typedef struct hp {
    double p, q, r;
} hp_t;

/* Rows of point i (a u + b x <= c) in (x, y) with u = (y - x) / (2 d). */
static hp_t to_xy(const ts_row_t *row, double d)
{
    const double k = row->a / (2.0 * d);
    hp_t h = {row->b - k, k, row->c};
    return h;
}

/* Seidel's incremental 2-variable LP in a fixed order (deterministic):
 * maximise sgn * x, ties broken towards larger y, over the box [x0, x1] x
 * [y0, y1] and the half-planes. Returns 1 with the optimum, 0 if empty. Each
 * violated half-plane moves the optimum onto its line, where a 1-variable LP
 * over the earlier ones gives the new optimum. */
static int lp2(const hp_t *h, int m, double x0, double x1, double y0, double y1, double sgn, double *xo,
               double *yo)
{
    double x = sgn > 0 ? x1 : x0, y = y1;
    const double sx = fmax(fabs(x0), fabs(x1)) + 1e-300, sy = fmax(fabs(y0), fabs(y1)) + 1e-300;
    for (int k = 0; k < m; k++) {
        const double scale = fabs(h[k].p) * sx + fabs(h[k].q) * sy + fabs(h[k].r);
        const double tol = 1e-12 * scale;
        if (h[k].p * x + h[k].q * y <= h[k].r + tol)
            continue;
        /* The line p x + q y = r: a point on it and a direction. */
        const double P = h[k].p, Q = h[k].q, R = h[k].r;
        double px, py, dx, dy;
        if (fabs(Q) * sy >= fabs(P) * sx) {
            px = 0.0;
            py = R / Q;
            dx = 1.0;
            dy = -P / Q;
        } else {
            py = 0.0;
            px = R / P;
            dy = 1.0;
            dx = -Q / P;
        }
        double tlo = -INFINITY, thi = INFINITY;
        /* The box, then the earlier half-planes. */
#define CLIP(A, B, C)                                                                                                \
    do {                                                                                                             \
        const double den_ = (A) * dx + (B) * dy, rhs_ = (C) - ((A) * px + (B) * py);                                 \
        const double tl_ = 1e-12 * (fabs(A) * sx + fabs(B) * sy + fabs(C));                                         \
        if (fabs(den_) <= 1e-15 * (fabs(A) + fabs(B))) {                                                             \
            if (rhs_ < -tl_)                                                                                         \
                return 0;                                                                                            \
        } else if (den_ > 0.0) {                                                                                     \
            thi = ts_min(thi, rhs_ / den_);                                                                          \
        } else {                                                                                                     \
            tlo = ts_max(tlo, rhs_ / den_);                                                                          \
        }                                                                                                            \
    } while (0)
        CLIP(1.0, 0.0, x1);
        CLIP(-1.0, 0.0, -x0);
        CLIP(0.0, 1.0, y1);
        CLIP(0.0, -1.0, -y0);
        for (int j = 0; j < k; j++)
            CLIP(h[j].p, h[j].q, h[j].r);
#undef CLIP
        const double tsc = 1e-12 * (fabs(tlo) + fabs(thi) + (sx + sy) / (fabs(dx) * sx + fabs(dy) * sy + 1e-300));
        if (!(tlo <= thi + tsc))
            return 0;
        if (tlo > thi)
            tlo = thi = 0.5 * (tlo + thi);
        /* The objective along the direction (sgn x, then y). */
        const double gain = sgn * dx != 0.0 ? sgn * dx : dy;
        const double t = gain > 0.0 ? thi : tlo;
        if (!isfinite(t))
            return 0;
        x = px + t * dx;
        y = py + t * dy;
        x = ts_min(ts_max(x, x0), x1);
        y = ts_min(ts_max(y, y0), y1);
    }
    *xo = x;
    *yo = y;
    return 1;
}

/* ---- passes ---------------------------------------------------------------- */

/* The half-planes of interval i in (x_i, y = x_{i+1}): the rows of point i
 * at (u_i, x_i) and those of point i + 1 at (u_i, x_{i+1}) (toppra's
 * first-order interpolation: the limits hold at both ends of every
 * interval, not only where it starts). Returns the count. */
static int interval_rows(const rsp_time_scaling_t *ts, int i, double d, hp_t *h)
{
    ts_row_t rows[TS_MAX_ROWS];
    int m = 0;
    const int ma = ts_rows(ts, i, rows);
    for (int k = 0; k < ma; k++)
        h[m++] = to_xy(&rows[k], d);
    const int mb = ts_rows(ts, i + 1, rows);
    for (int k = 0; k < mb; k++) {
        const double kk = rows[k].a / (2.0 * d);
        h[m].p = -kk;
        h[m].q = rows[k].b + kk;
        h[m].r = rows[k].c;
        m++;
    }
    return m;
}

/* The controllable sets K_i = [klo_i, khi_i] for the target [lo, hi] at the
 * last point. Returns -1 when all are nonempty, else the first (from the
 * end) empty one. */
static int backward(rsp_time_scaling_t *ts, int n, double lo, double hi)
{
    ts->klo[n - 1] = fmax(lo, 0.0);
    ts->khi[n - 1] = fmin(hi, ts->rows[n - 1].xmax);
    if (ts->klo[n - 1] > ts->khi[n - 1] * (1 + 1e-12) + 1e-300)
        return n - 1;
    hp_t h[2 * TS_MAX_ROWS];
    for (int i = n - 2; i >= 0; i--) {
        const ts_point_rows_t *R = &ts->rows[i];
        const double d = ts->s[i + 1] - ts->s[i];
        if (R->brk || !(d > 0.0)) {
            /* A corner: s' = 0 on both sides. */
            if (ts->klo[i + 1] > 0.0)
                return i;
            ts->klo[i] = ts->khi[i] = 0.0;
            continue;
        }
        const int m = interval_rows(ts, i, d, h);
        double xa, ya, xb, yb;
        if (!lp2(h, m, 0.0, R->xmax, ts->klo[i + 1], ts->khi[i + 1], 1.0, &xa, &ya) ||
            !lp2(h, m, 0.0, R->xmax, ts->klo[i + 1], ts->khi[i + 1], -1.0, &xb, &yb))
            return i;
        ts->khi[i] = xa;
        /* The LP's rounding must not exclude rest. */
        ts->klo[i] = xb <= 1e-9 * xa ? 0.0 : fmin(xb, xa);
    }
    return -1;
}

/* The greedy forward pass from x_0 (in K_0): x_{i+1} the largest value the
 * rows of interval i allow within K_{i+1}. */
static void forward(rsp_time_scaling_t *ts, int n, double x0)
{
    hp_t h[2 * TS_MAX_ROWS];
    ts->x[0] = x0;
    for (int i = 0; i + 1 < n; i++) {
        const ts_point_rows_t *R = &ts->rows[i];
        const double d = ts->s[i + 1] - ts->s[i], xi = ts->x[i];
        if (R->brk || !(d > 0.0)) {
            ts->x[i + 1] = 0.0;
            ts->u[i] = 0.0;
            continue;
        }
        const int m = interval_rows(ts, i, d, h);
        double yhi = ts->khi[i + 1], ylo = ts->klo[i + 1];
        for (int k = 0; k < m; k++) {
            const double rhs = h[k].r - h[k].p * xi;
            if (h[k].q > 0.0)
                yhi = ts_min(yhi, rhs / h[k].q);
            else if (h[k].q < 0.0)
                ylo = ts_max(ylo, rhs / h[k].q);
        }
        /* x_i in K_i guarantees ylo <= yhi up to rounding. */
        double y = yhi >= ylo ? yhi : 0.5 * (yhi + ylo);
        y = fmin(fmax(y, ts->klo[i + 1]), ts->khi[i + 1]);
        if (y < 0.0)
            y = 0.0;
        ts->x[i + 1] = y;
        ts->u[i] = (y - xi) / (2.0 * d);
    }
    ts->u[n - 1] = 0.0;
}

/* Times at the grid points: exact for constant u (2 d / (sqrt x_i + sqrt
 * x_{i+1})); without u constraints the saturation rule's max_j |dq_j| / V,
 * since s' may jump. */
static int times(rsp_time_scaling_t *ts, int n, rsp_err_t *err)
{
    ts->t[0] = 0.0;
    for (int i = 0; i + 1 < n; i++) {
        const double d = ts->s[i + 1] - ts->s[i];
        double dt = 0.0;
        if (d > 0.0) {
            const double a = sqrt(ts->x[i]), b = sqrt(ts->x[i + 1]);
            dt = ts->free_u ? fmax(ts->dq_next[i] / ts->vel, d / ts->sd_max) : 2.0 * d / (a + b);
            if (!isfinite(dt) || !(a + b > 0.0))
                return rsp_err_set(err, RSP_EUNREACHABLE,
                                   "time scaling: the path stops between s = %.6g and %.6g (no timing moves it)",
                                   ts->s[i], ts->s[i + 1]);
        }
        ts->t[i + 1] = ts->t[i] + dt;
    }
    return RSP_OK;
}

#define STOP_START_TOL 1e-3 /* relative, on s'^2 (5e-4 on the speed) */

/* The solve; stop: from s'^2 = x_start at the first point to rest at the
 * last (bc unused). */
static int solve(rsp_time_scaling_t *ts, const rsp_ts_point_t *pts, int n, const rsp_ts_limits_t *L,
                 rsp_ts_boundary_t bc, int stop, double x_start, rsp_ts_result_t *res, rsp_err_t *err)
{
    if (!ts || !pts || !res)
        return rsp_err_set(err, RSP_EINVAL, "time scaling: NULL argument");
    ts->n = 0;
    memset(res, 0, sizeof *res);
    int rc = rsp_ts_limits_check(L, err);
    if (rc)
        return rc;
    if (n < 2 || n > ts->cap)
        return rsp_err_set(err, RSP_EINVAL, "time scaling: %d grid points (2..%d)", n, ts->cap);
    if (bc != RSP_TS_REST_TO_REST && bc != RSP_TS_PERIODIC)
        return rsp_err_set(err, RSP_EINVAL, "time scaling: unknown boundary condition %d", (int)bc);
    if ((rc = ts_build_rows(ts, pts, n, L, err)))
        return rc;
    if (stop && ts->free_u)
        return rsp_err_set(err, RSP_EINVAL, "time scaling: a stop needs an acceleration limit or the balance rows");
    /* Without u constraints every x in [0, xmax] is reachable from anywhere. */
    if (stop) {
        const int bad = backward(ts, n, 0.0, 0.0);
        if (bad >= 0)
            return ts_unreachable(ts, pts, bad, err);
        /* A start on the plan's own limit curve may lie a hair above this
         * grid's (its first point is interpolated): up to STOP_START_TOL it
         * starts on the curve, a speed step the 1 ms check of the stop sees. */
        if (!(x_start <= ts->khi[0] * (1.0 + STOP_START_TOL) && x_start >= ts->klo[0] * (1.0 - STOP_START_TOL)))
            return rsp_err_set(err, RSP_EUNREACHABLE,
                               "time scaling: no stop by s = %.6g from s' = %.6g (at most %.6g can be stopped there)",
                               pts[n - 1].s, sqrt(x_start), sqrt(ts->khi[0]));
        forward(ts, n, fmin(fmax(x_start, ts->klo[0]), ts->khi[0]));
        res->passes = 1;
    } else if (ts->free_u) {
        for (int i = 0; i < n; i++) {
            ts->x[i] = ts->rows[i].xmax;
            ts->u[i] = 0.0;
        }
        res->passes = 1;
    } else if (bc == RSP_TS_REST_TO_REST) {
        const int bad = backward(ts, n, 0.0, 0.0);
        if (bad >= 0)
            return ts_unreachable(ts, pts, bad, err);
        if (ts->klo[0] > 0.0)
            return ts_unreachable(ts, pts, 0, err);
        forward(ts, n, 0.0);
        res->passes = 1;
    } else {
        /* a, the bound on both ends, only falls: the largest periodic
         * timing is its limit. */
        double a = ts->rows[0].xmax, x0 = 0.0, xe = 0.0;
        int pass = 0, closed = 0;
        for (; pass < TS_PERIODIC_PASSES && !closed; pass++) {
            const int bad = backward(ts, n, 0.0, a);
            if (bad >= 0)
                return ts_unreachable(ts, pts, bad, err);
            x0 = fmin(a, ts->khi[0]);
            if (x0 < ts->klo[0])
                return ts_unreachable(ts, pts, 0, err);
            forward(ts, n, x0);
            xe = ts->x[n - 1];
            closed = fabs(xe - x0) <= TS_PERIODIC_TOL * x0 || x0 <= 1e-300;
            a = fmin(x0, xe);
        }
        if (!closed)
            return rsp_err_set(err, RSP_EUNREACHABLE,
                               "time scaling: no periodic timing (s'^2 %.6g at the start, %.6g at the end after %d "
                               "passes)",
                               x0, xe, pass);
        res->passes = pass;
    }
    if ((rc = times(ts, n, err)))
        return rc;
    ts_classify(ts, n, res->bind_count);
    ts->n = n;
    res->points = n;
    res->duration = ts->t[n - 1];
    res->sd_start = sqrt(ts->x[0]);
    res->sd_end = sqrt(ts->x[n - 1]);
    return RSP_OK;
}

int rsp_time_scaling_solve(rsp_time_scaling_t *ts, const rsp_ts_point_t *pts, int n, const rsp_ts_limits_t *L,
                           rsp_ts_boundary_t bc, rsp_ts_result_t *res, rsp_err_t *err)
{
    return solve(ts, pts, n, L, bc, 0, 0.0, res, err);
}

int rsp_time_scaling_solve_stop(rsp_time_scaling_t *ts, const rsp_ts_point_t *pts, int n, const rsp_ts_limits_t *L,
                                double x_start, rsp_ts_result_t *res, rsp_err_t *err)
{
    if (!(x_start >= 0.0) || !isfinite(x_start))
        return rsp_err_set(err, RSP_EINVAL, "time scaling: a stop from s'^2 = %g", x_start);
    return solve(ts, pts, n, L, RSP_TS_REST_TO_REST, 1, x_start, res, err);
}

int rsp_time_scaling_profile(const rsp_time_scaling_t *ts, const double **s, const double **x, const double **u,
                             const double **t, const int **bind)
{
    if (!ts || ts->n == 0)
        return 0;
    if (s)
        *s = ts->s;
    if (x)
        *x = ts->x;
    if (u)
        *u = ts->u;
    if (t)
        *t = ts->t;
    if (bind)
        *bind = ts->bind;
    return ts->n;
}

int ts_profile_eval(int n, const double *ps, const double *px, const double *pu, const double *pt, int free_u,
                    double t, double *s, double *sd, double *sdd)
{
    if (n < 2 || !isfinite(t))
        return RSP_EINVAL;
    if (t <= 0.0)
        t = 0.0;
    if (t >= pt[n - 1])
        t = pt[n - 1];
    int lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        const int mid = (lo + hi) / 2;
        if (pt[mid] <= t)
            lo = mid;
        else
            hi = mid;
    }
    /* Skip zero-length intervals (breaks). */
    while (lo + 1 < n - 1 && pt[lo + 1] <= t && pt[lo + 1] >= pt[lo + 2])
        lo++;
    const double d = ps[lo + 1] - ps[lo], tau = t - pt[lo], span = pt[lo + 1] - pt[lo];
    double sv, v, a;
    if (!(span > 0.0) || !(d > 0.0)) {
        sv = ps[lo + 1];
        v = sqrt(px[lo + 1]);
        a = 0.0;
    } else if (free_u) {
        /* s' jumps at grid points: s linear in t within an interval. */
        const double f = tau / span;
        sv = ps[lo] + f * d;
        v = d / span;
        a = 0.0;
    } else {
        const double v0 = sqrt(px[lo]), u = pu[lo];
        sv = ps[lo] + v0 * tau + 0.5 * u * tau * tau;
        v = v0 + u * tau;
        a = u;
        if (sv > ps[lo + 1])
            sv = ps[lo + 1];
        if (v < 0.0)
            v = 0.0;
    }
    if (s)
        *s = sv;
    if (sd)
        *sd = v;
    if (sdd)
        *sdd = a;
    return RSP_OK;
}

int rsp_time_scaling_eval(const rsp_time_scaling_t *ts, double t, double *s, double *sd, double *sdd)
{
    if (!ts || ts->n == 0 || !isfinite(t))
        return RSP_EINVAL;
    if (ts->n == 1) { /* a single point: rest there */
        if (s)
            *s = ts->s[0];
        if (sd)
            *sd = sqrt(ts->x[0]);
        if (sdd)
            *sdd = 0.0;
        return RSP_OK;
    }
    return ts_profile_eval(ts->n, ts->s, ts->x, ts->u, ts->t, ts->free_u, t, s, sd, sdd);
}

double rsp_time_scaling_time_at(const rsp_time_scaling_t *ts, double s)
{
    if (!ts || ts->n == 0 || isnan(s))
        return NAN;
    const int n = ts->n;
    if (s <= ts->s[0])
        return 0.0;
    if (s >= ts->s[n - 1])
        return ts->t[n - 1];
    int lo = 0, hi = n - 1;
    while (hi - lo > 1) {
        const int mid = (lo + hi) / 2;
        if (ts->s[mid] <= s)
            lo = mid;
        else
            hi = mid;
    }
    const double d = ts->s[lo + 1] - ts->s[lo], span = ts->t[lo + 1] - ts->t[lo], ds = s - ts->s[lo];
    if (!(d > 0.0) || !(span > 0.0))
        return ts->t[lo];
    if (ts->free_u)
        return ts->t[lo] + span * ds / d;
    /* s_i + v0 tau + u tau^2 / 2 = s, the root in [0, span]. */
    const double v0 = sqrt(ts->x[lo]), u = ts->u[lo];
    const double disc = fmax(v0 * v0 + 2.0 * u * ds, 0.0);
    const double tau = 2.0 * ds / (v0 + sqrt(disc));
    return ts->t[lo] + fmin(fmax(tau, 0.0), span);
}
