/* The independent re-check of a timed motion at a fine time step
 * (rsp_time_scaling.h, rsp_timed_check): finite differences of sampled
 * configurations only, nothing from the time scaling's own model of the
 * constraints; the true ZMP and the contact force from the 198 point masses
 * (Ha & Byl eq. (2)). */
#include "time_scaling_internal.h"

#include "model_internal.h"
#include "rsp/rsp_collision.h"
#include "rsp/rsp_ik.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NPM RSP_NUM_POINT_MASSES

static double seg_dist(const double a[2], const double b[2], const double c[2])
{
    const double ex = b[0] - a[0], ey = b[1] - a[1], l2 = ex * ex + ey * ey;
    double f = l2 > 0.0 ? ((c[0] - a[0]) * ex + (c[1] - a[1]) * ey) / l2 : 0.0;
    f = f < 0.0 ? 0.0 : (f > 1.0 ? 1.0 : f);
    return hypot(c[0] - a[0] - f * ex, c[1] - a[1] - f * ey);
}

/* Signed distance of c to the hull of discs of radius r around the points
 * (positive inside): r plus the signed distance to the points' hull. */
static double disc_hull_margin(double (*pts)[2], int n, double r, const double c[2])
{
    double h[5][2];
    const int nh = ts_hull(pts, n, h);
    if (nh <= 2) {
        const double d = nh == 1 ? hypot(c[0] - h[0][0], c[1] - h[0][1]) : seg_dist(h[0], h[1], c);
        return r - d;
    }
    double inside = INFINITY, outside = INFINITY;
    int out = 0;
    for (int i = 0; i < nh; i++) {
        const double *a = h[i], *b = h[(i + 1) % nh];
        const double ex = b[0] - a[0], ey = b[1] - a[1], len = hypot(ex, ey);
        const double sd = (ex * (c[1] - a[1]) - ey * (c[0] - a[0])) / len; /* ccw: inside to the left */
        if (sd < 0.0)
            out = 1;
        inside = fmin(inside, sd);
        outside = fmin(outside, seg_dist(a, b, c));
    }
    return r + (out ? -outside : inside);
}

static void mark(rsp_timed_check_report_t *r, double t)
{
    if (r->marks > 0 && t - r->mark_time[r->marks - 1] < 0.01)
        return;
    if (r->marks < (int)(sizeof r->mark_time / sizeof r->mark_time[0]))
        r->mark_time[r->marks++] = t;
}

static int violation(rsp_timed_check_report_t *r, double t, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int violation(rsp_timed_check_report_t *r, double t, const char *fmt, ...)
{
    mark(r, t);
    if (!r->ok)
        return 0;
    r->ok = 0;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->reason, sizeof r->reason, fmt, ap);
    va_end(ap);
    return 0;
}

/* The capsule clearance, computed per item (a limb against the chassis and
 * itself, a pair of limbs) only where it could be below the required
 * clearance or below the least so far; elsewhere the displacement of the
 * item's capsules since it was last computed certifies it
 * (rsp_limb_capsules_displacement). The verdict and the least clearance
 * are those of computing every item at every sample. */
typedef struct clearance {
    int have;                                   /* the references below are set */
    rsp_limb_capsules_t now[RSP_NUM_LIMBS];     /* the sample's */
    rsp_limb_capsules_t limb[RSP_NUM_LIMBS];    /* at the limb's last computation */
    double limb_value[RSP_NUM_LIMBS];           /* min(chassis, self) there */
    rsp_limb_capsules_t pair[6][2];             /* at the pair's last computation */
    double pair_value[6];
    double last;                                /* the least value computed at this sample */
} clearance_t;

/* Returns 1 when the sample's clearance is not above `need` (the least value
 * in c->last), 0 when it is, -1 when it cannot be computed. */
static int clearance(const rsp_model_t *m, clearance_t *c, const double q[RSP_NUM_JOINTS], double need,
                     rsp_timed_check_report_t *r)
{
    if (rsp_config_capsules(m, q, c->now))
        return -1;
    double d[RSP_NUM_LIMBS];
    for (int l = 0; l < RSP_NUM_LIMBS; l++)
        d[l] = c->have ? rsp_limb_capsules_displacement(&c->limb[l], &c->now[l]) : INFINITY;
    c->last = INFINITY;
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        const double lb = c->limb_value[l] - 2.0 * d[l];
        if (c->have && lb > need && lb >= r->min_clearance)
            continue;
        const double v = fmin(rsp_limb_body_distance(m, &c->now[l]), rsp_limb_self_distance(&c->now[l]));
        c->limb[l] = c->now[l];
        c->limb_value[l] = v;
        c->last = fmin(c->last, v);
    }
    for (int i = 0, k = 0; i < RSP_NUM_LIMBS; i++)
        for (int j = i + 1; j < RSP_NUM_LIMBS; j++, k++) {
            if (c->have) {
                const double lb = c->pair_value[k] - rsp_limb_capsules_displacement(&c->pair[k][0], &c->now[i]) -
                                  rsp_limb_capsules_displacement(&c->pair[k][1], &c->now[j]);
                if (lb > need && lb >= r->min_clearance)
                    continue;
            }
            const double v = rsp_limb_limb_distance(&c->now[i], &c->now[j]);
            c->pair[k][0] = c->now[i];
            c->pair[k][1] = c->now[j];
            c->pair_value[k] = v;
            c->last = fmin(c->last, v);
        }
    c->have = 1;
    r->min_clearance = fmin(r->min_clearance, c->last);
    return c->last > need ? 0 : 1;
}

/* A rolling window of three samples: configurations, stances, point masses. */
typedef struct window {
    rsp_config_t c[3];
    unsigned st[3];
    double pos[3][NPM][3];
    double mass[NPM];
    clearance_t clr;
} window_t;

static int take(const rsp_model_t *m, rsp_data_t *data, rsp_timed_sampler_fn f, void *ctx, double t, window_t *w,
                int slot, int masses, rsp_err_t *err)
{
    if (f(ctx, t, &w->c[slot], &w->st[slot]))
        return rsp_err_set(err, RSP_EINVAL, "timed check: the motion cannot be sampled at t = %.4f s", t);
    if (masses && rsp_model_point_mass_positions(m, data, &w->c[slot], w->pos[slot], w->mass))
        return rsp_err_set(err, RSP_EINVAL, "timed check: the configuration at t = %.4f s is not valid", t);
    return RSP_OK;
}

int rsp_timed_check(const rsp_model_t *m, rsp_timed_sampler_fn f, void *ctx, double t0, double t1, double h,
                    const rsp_ts_limits_t *L, rsp_timed_check_report_t *r, rsp_err_t *err)
{
    if (!m || !f || !r || !L)
        return rsp_err_set(err, RSP_EINVAL, "timed check: NULL argument");
    memset(r, 0, sizeof *r);
    int rc = rsp_ts_limits_check(L, err);
    if (rc)
        return rc;
    if (!isfinite(t0) || !isfinite(t1) || !(t1 > t0) || !(h >= 1e-4 && h <= 0.1) || (t1 - t0) / h > 1e8)
        return rsp_err_set(err, RSP_EINVAL, "timed check: interval [%g, %g] s or step %g s out of range", t0, t1, h);
    rsp_data_t *data = NULL;
    if ((rc = rsp_data_create(m, &data, err)))
        return rc;
    window_t *w = calloc(1, sizeof *w); /* 25 kB: off the stack (planning threads) */
    if (!w) {
        rsp_data_destroy(data);
        return rsp_err_set(err, RSP_ENOMEM, "timed check: out of memory");
    }
    r->ok = 1;
    r->min_zmp_margin = INFINITY;
    r->min_normal = INFINITY;
    r->min_clearance = INFINITY;
    /* K steps of he <= h over [t0, t1]: every window of three samples is
     * evenly spaced, the last one included. */
    const long K = (long)ceil((t1 - t0) / h - 1e-9);
    const double he = (t1 - t0) / (double)(K > 0 ? K : 1);
    const double g = m->p.gravity, V = L->v_max, A = L->a_max, ih = 1.0 / he, ih2 = 1.0 / (he * he);
    long busy = 0;
    rc = take(m, data, f, ctx, t0 - he, w, 0, L->balance, err);
    if (!rc)
        rc = take(m, data, f, ctx, t0, w, 1, L->balance, err);
    for (long k = 0; k <= K && !rc; k++) {
        const double t = t0 + k * he;
        if ((rc = take(m, data, f, ctx, t + he, w, 2, L->balance, err)))
            break;
        const rsp_config_t *a = &w->c[0], *o = &w->c[1], *b = &w->c[2];
        double vmax = 0.0;
        for (int j = 0; j < RSP_NUM_JOINTS; j++) {
            const double v = fabs(b->q[j] - a->q[j]) * 0.5 * ih, acc = fabs(b->q[j] - 2.0 * o->q[j] + a->q[j]) * ih2;
            vmax = fmax(vmax, v);
            if (v > r->peak_speed) {
                r->peak_speed = v;
                r->peak_speed_joint = j;
                r->peak_speed_time = t;
            }
            if (acc > r->peak_accel) {
                r->peak_accel = acc;
                r->peak_accel_joint = j;
                r->peak_accel_time = t;
            }
            if (v > V * (1.0 + 1e-9))
                violation(r, t, "joint %d (%s) at %.6f rad/s > %.4f at t = %.4f s", j,
                          rsp_limb_name((rsp_limb_t)(j / RSP_LIMB_JOINTS)), v, V, t);
            if (acc > A * (1.0 + 1e-9))
                violation(r, t, "joint %d (%s) accelerates at %.4f rad/s^2 > %.3f at t = %.4f s", j,
                          rsp_limb_name((rsp_limb_t)(j / RSP_LIMB_JOINTS)), acc, A, t);
        }
        if (vmax >= 0.9 * V)
            busy++;
        for (int l = 0; l < RSP_NUM_LIMBS; l++)
            if (!rsp_within_limits(m, &o->q[RSP_LIMB_JOINTS * l]))
                violation(r, t, "%s joint limit exceeded at t = %.4f s", rsp_limb_name((rsp_limb_t)l), t);
        if (!isnan(L->clearance)) {
            const int cl = clearance(m, &w->clr, o->q, L->clearance, r);
            if (cl < 0)
                violation(r, t, "capsule clearance not computable at t = %.4f s", t);
            else if (cl)
                violation(r, t, "capsule clearance %.4f m at t = %.4f s", w->clr.last, t);
        }
        if (L->balance) {
            double nx = 0.0, ny = 0.0, fz = 0.0, fx = 0.0, fy = 0.0, M = 0.0;
            for (int i = 0; i < NPM; i++) {
                const double *p0 = w->pos[0][i], *p = w->pos[1][i], *p2 = w->pos[2][i], mi = w->mass[i];
                const double ax = (p2[0] - 2.0 * p[0] + p0[0]) * ih2, ay = (p2[1] - 2.0 * p[1] + p0[1]) * ih2;
                const double az = (p2[2] - 2.0 * p[2] + p0[2]) * ih2;
                nx += mi * (p[0] * (g + az) - p[2] * ax);
                ny += mi * (p[1] * (g + az) - p[2] * ay);
                fz += mi * (g + az);
                fx += mi * ax;
                fy += mi * ay;
                M += mi;
            }
            r->min_normal = fmin(r->min_normal, fz / (M * g));
            if (!(fz > 0.0)) {
                violation(r, t, "no normal force (%.1f N) at t = %.4f s: the robot would leave the ground", fz, t);
            } else {
                const double zmp[2] = {nx / fz, ny / fz}, fr = hypot(fx, fy) / fz;
                if (fr > r->max_friction) {
                    r->max_friction = fr;
                    r->max_friction_time = t;
                }
                if (fr > L->mu)
                    violation(r, t, "friction |F_xy| / F_z = %.3f > mu %.3f at t = %.4f s", fr, L->mu, t);
                double soles[4][2];
                const int ns = ts_stance_soles(m, o, w->st[1], soles);
                if (ns == 0) {
                    violation(r, t, "no foot on the ground at t = %.4f s", t);
                } else {
                    const double mg = disc_hull_margin(soles, ns, m->p.foot_radius, zmp);
                    if (mg < r->min_zmp_margin) {
                        r->min_zmp_margin = mg;
                        r->min_zmp_time = t;
                    }
                    if (mg < L->zmp_check_margin)
                        violation(r, t, "true ZMP (%.4f, %.4f) %.4f m from the support's edge (%s) at t = %.4f s",
                                  zmp[0], zmp[1], fabs(mg), mg < 0.0 ? "outside" : "inside, within the margin",
                                  t);
                }
            }
        }
        r->samples++;
        /* Shift the window. */
        w->c[0] = w->c[1];
        w->c[1] = w->c[2];
        w->st[0] = w->st[1];
        w->st[1] = w->st[2];
        if (L->balance) {
            memcpy(w->pos[0], w->pos[1], sizeof w->pos[0]);
            memcpy(w->pos[1], w->pos[2], sizeof w->pos[1]);
        }
    }
    rsp_data_destroy(data);
    free(w);
    if (rc)
        return rc;
    r->limit_use = r->samples > 0 ? (double)busy / r->samples : 0.0;
    return RSP_OK;
}
