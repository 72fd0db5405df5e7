/* Braking stops of a plan (rspd_stops.h). */
#include "rspd_stops.h"
#include "rsp/rsp_clock.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define GRID_CAP 4096          /* grid points of one stop (a few hundred at the plans' grids) */
#define LOOKBACK 3.0           /* s: the earliest a two-at-a-time stop leaves the plan before its rest */
#define EARLIER_STEP 0.02      /* s: a start moved earlier when its check fails */
#define EARLIER_TRIES 8
#define CRAWL_REST_STEP 0.25   /* s of cycle time: how much further on each try a crawl stop rests */

struct rspd_stop_finder {
    const rsp_model_t *model;
    rsp_time_scaling_t *ts;
    rsp_ts_point_t *buf;
};

int rspd_stop_finder_create(const rsp_model_t *model, rspd_stop_finder_t **out, rsp_err_t *err)
{
    rspd_stop_finder_t *f = calloc(1, sizeof *f);
    if (!f || !(f->buf = calloc(GRID_CAP, sizeof *f->buf))) {
        free(f);
        return rsp_err_set(err, RSP_ENOMEM, "rspd stops: out of memory");
    }
    f->model = model;
    const int rc = rsp_time_scaling_create(model, GRID_CAP, &f->ts, err);
    if (rc) {
        free(f->buf);
        free(f);
        return rc;
    }
    *out = f;
    return RSP_OK;
}

void rspd_stop_finder_destroy(rspd_stop_finder_t *f)
{
    if (!f)
        return;
    rsp_time_scaling_destroy(f->ts);
    free(f->buf);
    free(f);
}

/* A stop as the loop plays it: the plan before t0, the table after. */
typedef struct stop_motion {
    const rsp_timed_path_t *tp;
    const double *tab;
    int len;
} stop_motion_t;

/* rsp_timed_sampler_fn of a stop (ctx: stop_motion_t). */
static int stop_sampler(void *ctx, double tau, rsp_config_t *c, unsigned *stance)
{
    const stop_motion_t *m = ctx;
    double body[4];
    const int rc = rsp_timed_path_sample(m->tp, rspd_stop_plan_time(m->tab, m->len, tau), body, c->q, stance, NULL);
    if (rc)
        return rc;
    memcpy(c->base_pos, body, 3 * sizeof body[0]);
    const double cy = cos(body[3]), sy = sin(body[3]);
    const double R[9] = {cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0};
    memcpy(c->base_R, R, sizeof R);
    return 0;
}

/* Brake from t0 to rest at s_stop: 0 (f->ts holds it), RSP_EUNREACHABLE, or
 * another code (with err). */
static int solve(rspd_stop_finder_t *f, const rsp_timed_path_t *tp, const rsp_ts_limits_t *L, double t0,
                 double s_stop, rspd_stops_report_t *rep, rsp_ts_result_t *res, rsp_err_t *err)
{
    rep->solves++;
    const int rc = rsp_timed_path_stop(tp, f->ts, f->buf, GRID_CAP, L, t0, s_stop, res, err);
    /* more grid points than a stop has room for: no stop from there */
    return rc == RSP_ERANGE ? RSP_EUNREACHABLE : rc;
}

/* The solved stop from t0, tabulated into out's pool and checked; kept if
 * it passes. Returns 1 kept, 0 failed its check or no room, <0 error. */
static int keep(rspd_stop_finder_t *f, const rsp_timed_path_t *tp, const rsp_ts_limits_t *L, double t0,
                const rsp_ts_result_t *res, rspd_stops_t *out, rspd_stops_report_t *rep, rsp_err_t *err)
{
    const int off = out->n ? out->off[out->n - 1] + out->len[out->n - 1] : 0;
    if (!(res->duration >= 0.0 && res->duration < 60.0))
        return rsp_err_set(err, RSP_EINVAL, "rspd stops: a stop from %.3f s lasts %g s", t0, res->duration);
    const int len = (int)ceil(res->duration / RSPD_STOP_DT) + 1;
    if (out->n >= RSPD_MAX_STOPS || len > RSPD_STOP_POOL - off) {
        snprintf(rep->last_reason, sizeof rep->last_reason, "no room for more stops (%d kept)", out->n);
        rep->pool_full = 1;
        return 0;
    }
    const rsp_time_scaling_t *plan = rsp_timed_path_scaling(tp);
    double *tab = out->plan + off;
    tab[0] = t0;
    for (int j = 1; j < len; j++) {
        double s;
        if (rsp_time_scaling_eval(f->ts, fmin(j * RSPD_STOP_DT, res->duration), &s, NULL, NULL))
            return rsp_err_set(err, RSP_EINVAL, "rspd stops: the stop from %.3f s cannot be evaluated", t0);
        tab[j] = fmax(tab[j - 1], rsp_time_scaling_time_at(plan, s));
        if (!isfinite(tab[j]))
            return rsp_err_set(err, RSP_EINVAL, "rspd stops: no plan time along the stop from %.3f s", t0);
    }
    stop_motion_t m = {tp, tab, len};
    rsp_timed_check_report_t ck;
    rep->checks++;
    const double before = fmin(0.004, t0);
    const int rc = rsp_timed_check(f->model, stop_sampler, &m, -before, (len - 1) * RSPD_STOP_DT + 0.004, 1e-3, L, &ck,
                                   err);
    if (rc)
        return rc;
    if (!ck.ok) {
        snprintf(rep->last_reason, sizeof rep->last_reason, "stop from %.3f s: %.120s", t0, ck.reason);
        return 0;
    }
    out->t0[out->n] = t0;
    out->off[out->n] = off;
    out->len[out->n] = len;
    out->n++;
    rep->verified++;
    rep->peak_accel = fmax(rep->peak_accel, ck.peak_accel);
    rep->brake_min = fmin(rep->brake_min, res->duration);
    rep->brake_max = fmax(rep->brake_max, res->duration);
    rep->lead_max = fmax(rep->lead_max, tab[len - 1] - t0);
    return 1;
}

static double grid_ms(double t) { return floor(t / RSPD_STOP_DT + 1e-9) * RSPD_STOP_DT; }

/* The two-at-a-time's stop resting at s_stop (plan time te), leaving the
 * plan after t_lo: the latest start that brakes in time, earlier when its
 * check fails. */
static int window_stop(rspd_stop_finder_t *f, const rsp_timed_path_t *tp, const rsp_ts_limits_t *L, double t_lo,
                       double te, double s_stop, rspd_stops_t *out, rspd_stops_report_t *rep, rsp_err_t *err)
{
    rsp_ts_result_t res;
    /* in whole steps: lo reaches rest in time, hi does not */
    long lo = (long)ceil(fmax(t_lo, te - LOOKBACK) / RSPD_STOP_DT - 1e-9), hi = (long)floor(te / RSPD_STOP_DT) - 2;
    if (hi < lo)
        return 0;
    int rc = solve(f, tp, L, lo * RSPD_STOP_DT, s_stop, rep, &res, err);
    if (rc == RSP_EUNREACHABLE) {
        snprintf(rep->last_reason, sizeof rep->last_reason, "no rest at %.3f s from %.3f s", te, lo * RSPD_STOP_DT);
        return 0;
    }
    if (rc)
        return rc;
    rc = solve(f, tp, L, hi * RSPD_STOP_DT, s_stop, rep, &res, err);
    if (rc && rc != RSP_EUNREACHABLE)
        return rc;
    if (rc) {
        while (hi - lo > 1) {
            const long mid = (lo + hi) / 2;
            rc = solve(f, tp, L, mid * RSPD_STOP_DT, s_stop, rep, &res, err);
            if (rc && rc != RSP_EUNREACHABLE)
                return rc;
            if (rc)
                hi = mid;
            else
                lo = mid;
        }
    } else {
        lo = hi;
    }
    for (int k = 0; k < EARLIER_TRIES; k++) {
        const double t0 = lo * RSPD_STOP_DT - k * EARLIER_STEP;
        if (t0 <= t_lo)
            return 0;
        if ((rc = solve(f, tp, L, t0, s_stop, rep, &res, err)))
            return rc == RSP_EUNREACHABLE ? 0 : rc;
        if ((rc = keep(f, tp, L, t0, &res, out, rep, err)))
            return rc;
    }
    return 0;
}

/* The two-at-a-time's windows. */
static int find_windows(rspd_stop_finder_t *f, const rsp_timed_path_t *tp, const rsp_ts_limits_t *L, rspd_stops_t *out,
                        rspd_stops_report_t *rep, rsp_err_t *err)
{
    const double *t;
    const unsigned *st;
    const int n = rsp_timed_path_samples(tp, &t, NULL, &st);
    const rsp_time_scaling_t *plan = rsp_timed_path_scaling(tp);
    for (int k = 0; k < n && out->n < RSPD_MAX_STOPS && !rep->pool_full; k++) {
        /* a window: all four feet down from sample k to sample e */
        if ((st[k] & 0xfu) != 0xfu || (k > 0 && (st[k - 1] & 0xfu) == 0xfu))
            continue;
        int e = k;
        while (e + 1 < n && (st[e + 1] & 0xfu) == 0xfu)
            e++;
        if (e + 1 >= n)
            break; /* the plan's own end: at rest there */
        rep->windows++;
        const double te = t[k] + 0.6 * (t[e] - t[k]);
        double s_stop;
        if (rsp_time_scaling_eval(plan, te, &s_stop, NULL, NULL))
            return rsp_err_set(err, RSP_EINVAL, "rspd stops: no path point at %.3f s", te);
        const double t_lo = out->n ? out->t0[out->n - 1] : 0.0;
        const int rc = window_stop(f, tp, L, t_lo, te, s_stop, out, rep, err);
        if (rc < 0)
            return rc;
    }
    return 0;
}

/* The crawl's stops through one cycle. */
static int find_cycle(rspd_stop_finder_t *f, const rsp_timed_path_t *tp, const rsp_ts_limits_t *L, rspd_stops_t *out,
                      rspd_stops_report_t *rep, rsp_err_t *err)
{
    const double T = rsp_timed_path_duration(tp);
    const rsp_time_scaling_t *plan = rsp_timed_path_scaling(tp);
    for (double t0 = 0.0; t0 < T - CRAWL_REST_STEP && out->n < RSPD_MAX_STOPS && !rep->pool_full;
         t0 = grid_ms(t0 + RSPD_CRAWL_STOP_SPACING + 1e-9)) {
        double s0, sd0;
        if (rsp_time_scaling_eval(plan, t0, &s0, &sd0, NULL))
            return rsp_err_set(err, RSP_EINVAL, "rspd stops: no path point at %.3f s", t0);
        if (sd0 < 1e-6)
            continue; /* at rest there (a corner): nothing to brake */
        rep->windows++;
        int rc = RSP_EUNREACHABLE;
        rsp_ts_result_t res;
        for (double te = t0 + CRAWL_REST_STEP; te <= T && rc == RSP_EUNREACHABLE; te += CRAWL_REST_STEP) {
            double s_stop;
            if (rsp_time_scaling_eval(plan, te, &s_stop, NULL, NULL))
                return rsp_err_set(err, RSP_EINVAL, "rspd stops: no path point at %.3f s", te);
            rc = solve(f, tp, L, t0, s_stop, rep, &res, err);
        }
        if (rc == RSP_EUNREACHABLE) {
            snprintf(rep->last_reason, sizeof rep->last_reason, "no rest in the cycle from %.3f s: %.100s", t0,
                     err ? err->message : "");
            continue;
        }
        if (rc)
            return rc;
        if ((rc = keep(f, tp, L, t0, &res, out, rep, err)) < 0)
            return rc;
    }
    return 0;
}

void rspd_stops_copy(rspd_stops_t *dst, const rspd_stops_t *src)
{
    const int n = src->n;
    const int used = n ? src->off[n - 1] + src->len[n - 1] : 0;
    dst->n = n;
    memcpy(dst->t0, src->t0, sizeof dst->t0[0] * (size_t)n);
    memcpy(dst->off, src->off, sizeof dst->off[0] * (size_t)n);
    memcpy(dst->len, src->len, sizeof dst->len[0] * (size_t)n);
    memcpy(dst->plan, src->plan, sizeof dst->plan[0] * (size_t)used);
}

int rspd_stops_find(rspd_stop_finder_t *f, const rsp_timed_path_t *tp, int periodic, const rsp_ts_limits_t *L,
                    rspd_stops_t *out, rspd_stops_report_t *rep, rsp_err_t *err)
{
    if (!f || !tp || !L || !out || !rep)
        return rsp_err_set(err, RSP_EINVAL, "rspd stops: NULL argument");
    const double t_begin = rsp_clock_s();
    memset(rep, 0, sizeof *rep);
    rep->brake_min = INFINITY;
    out->n = 0;
    const int rc = periodic ? find_cycle(f, tp, L, out, rep, err) : find_windows(f, tp, L, out, rep, err);
    if (!rep->verified)
        rep->brake_min = 0.0;
    rep->seconds = rsp_clock_s() - t_begin;
    return rc;
}
