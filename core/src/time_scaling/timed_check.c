/* The independent re-check of a timed motion at a fine time step
 * (rsp_time_scaling.h, rsp_timed_check): finite differences of sampled
 * configurations only, nothing from the time scaling's own model of the
 * constraints; the true ZMP and the contact force from the 198 point masses
 * (Ha & Byl eq. (2)). */
#include "time_scaling_internal.h"

#include "model_internal.h"
#include "rsp/rsp_collision.h"
#include "rsp/rsp_ik.h"
#include "rsp/rsp_support_polygon.h"
#include "rsp_math.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>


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

/* One sample: configuration and stance, and from one forward kinematics
 * per limb the bodies' world poses (balance), the capsules (clearance) and
 * the soles. */
typedef struct sample {
    rsp_config_t c;
    unsigned st;
    double R[RSP_NUM_BODIES][9], t[RSP_NUM_BODIES][3];
    rsp_limb_capsules_t caps[RSP_NUM_LIMBS];
    double sole[RSP_NUM_LIMBS][2];
} sample_t;

/* A rolling window of three samples (slot k of the window is s[(head + k) % 3]). */
typedef struct window {
    sample_t s[3];
    int head;
    ts_moments_t mo[RSP_NUM_BODIES];
    rsp_clearance_tracker_t clr;
} window_t;

static int take(const rsp_model_t *m, rsp_timed_sampler_fn f, void *ctx, double t, const rsp_ts_limits_t *L,
                sample_t *s, rsp_err_t *err)
{
    if (f(ctx, t, &s->c, &s->st))
        return rsp_err_set(err, RSP_EINVAL, "timed check: the motion cannot be sampled at t = %.4f s", t);
    int bad = 0;
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        bad |= !isfinite(s->c.q[j]);
    for (int j = 0; j < 3; j++)
        bad |= !isfinite(s->c.base_pos[j]);
    for (int j = 0; j < 9; j++)
        bad |= !isfinite(s->c.base_R[j]);
    if (bad)
        return rsp_err_set(err, RSP_EINVAL, "timed check: the configuration at t = %.4f s is not valid", t);
    if (!L->balance && isnan(L->clearance))
        return RSP_OK;
    const double *BR = s->c.base_R, *Bp = s->c.base_pos;
    memcpy(s->R[RSP_BODY_CHASSIS], BR, sizeof s->R[0]);
    v3_copy(s->t[RSP_BODY_CHASSIS], Bp);
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        rsp_limb_frames_t fr;
        rsp_limb_fk(m, (rsp_limb_t)l, &s->c.q[RSP_LIMB_JOINTS * l], &fr);
        if (!isnan(L->clearance))
            rsp_limb_capsules(m, &fr, &s->caps[l]);
        double w[3];
        m3_vmul(w, BR, fr.sole);
        s->sole[l][0] = w[0] + Bp[0];
        s->sole[l][1] = w[1] + Bp[1];
        if (!L->balance)
            continue;
        for (int k = 0; k < RSP_LIMB_BODIES; k++) {
            const int src = k == 7 ? 6 : k, b = RSP_BODY_INDEX(l, k); /* the wheel rides on link 7 */
            m3_mul(s->R[b], BR, fr.R[src]);
            m3_vmul(w, BR, fr.p[src]);
            v3_add(s->t[b], w, Bp);
        }
    }
    return RSP_OK;
}

/* The contact wrench terms of the middle sample by central differences of
 * the point masses' positions, summed per body from its mass moments: with
 * p = R r + t and D = p(+h) - 2 p + p(-h) = dR r + dt per point,
 * sum m D = dR c + m dt and sum m p D^T = R J dR^T + (R c) dt^T + t (dR c)^T
 * + m t dt^T (dR, dt the second differences of the body's pose). */
typedef struct wrench {
    double M, mx, my;      /* sum m, sum m x, sum m y */
    double D[3];           /* sum m D */
    double xDz, zDx, yDz, zDy; /* sum m x Dz, ... */
} wrench_t;

static void wrench(const window_t *w, wrench_t *o)
{
    const sample_t *a = &w->s[w->head], *s = &w->s[(w->head + 1) % 3], *b = &w->s[(w->head + 2) % 3];
    memset(o, 0, sizeof *o);
    for (int k = 0; k < RSP_NUM_BODIES; k++) {
        const ts_moments_t *mo = &w->mo[k];
        if (mo->m == 0.0)
            continue;
        const double *R = s->R[k], *t = s->t[k];
        double dR[9], dt[3], RJ[9], C[3], dRc[3];
        for (int i = 0; i < 9; i++)
            dR[i] = b->R[k][i] - 2.0 * R[i] + a->R[k][i];
        for (int i = 0; i < 3; i++)
            dt[i] = b->t[k][i] - 2.0 * t[i] + a->t[k][i];
        m3_mul(RJ, R, mo->J);
        m3_vmul(C, R, mo->c);
        m3_vmul(dRc, dR, mo->c);
        /* entry (i, j) of sum m p D^T */
#define PD(i, j)                                                                                                    \
    (RJ[3 * (i)] * dR[3 * (j)] + RJ[3 * (i) + 1] * dR[3 * (j) + 1] + RJ[3 * (i) + 2] * dR[3 * (j) + 2] +            \
     C[i] * dt[j] + t[i] * dRc[j] + mo->m * t[i] * dt[j])
        o->xDz += PD(0, 2);
        o->zDx += PD(2, 0);
        o->yDz += PD(1, 2);
        o->zDy += PD(2, 1);
#undef PD
        o->M += mo->m;
        o->mx += C[0] + mo->m * t[0];
        o->my += C[1] + mo->m * t[1];
        for (int i = 0; i < 3; i++)
            o->D[i] += dRc[i] + mo->m * dt[i];
    }
}

/* Joint speeds and accelerations of the middle sample o by central
 * differences (a before, b after): peaks and violations; returns the
 * fastest joint's speed. */
static double check_joint_rates(rsp_timed_check_report_t *r, const rsp_config_t *a, const rsp_config_t *o,
                                const rsp_config_t *b, double t, double ih, double ih2, double V, double A)
{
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
    return vmax;
}

/* Clearance of the middle sample's capsules, tracked across the window. */
static void check_clearance(const rsp_model_t *m, window_t *w, const sample_t *mid, const rsp_ts_limits_t *L,
                            rsp_timed_check_report_t *r, double t)
{
    memcpy(w->clr.now, mid->caps, sizeof w->clr.now);
    rsp_collision_report_t cr;
    (void)rsp_clearance_track(m, &w->clr, NULL, L->clearance, &cr); /* cannot fail: capsules given */
    r->min_clearance = w->clr.least;
    if (!(rsp_collision_report_min(&cr) > L->clearance)) {
        char d[160];
        rsp_collision_report_describe(&cr, d, sizeof d);
        violation(r, t, "%s at t = %.4f s", d, t);
    }
}

/* The true ZMP against the support polygon of the middle sample's stance
 * feet (widened by the foot radius). */
static void check_zmp(const rsp_model_t *m, const sample_t *mid, const rsp_ts_limits_t *L,
                      rsp_timed_check_report_t *r, double t, const double zmp[2])
{
    double soles[4][2];
    int ns = 0;
    for (int l = 0; l < RSP_NUM_LIMBS; l++)
        if (mid->st & (1u << l)) {
            soles[ns][0] = mid->sole[l][0];
            soles[ns][1] = mid->sole[l][1];
            ns++;
        }
    if (ns == 0) {
        violation(r, t, "no foot on the ground at t = %.4f s", t);
    } else {
        const double mg = m->p.foot_radius + rsp_hull_signed_distance(soles, ns, zmp);
        if (mg < r->min_zmp_margin) {
            r->min_zmp_margin = mg;
            r->min_zmp_time = t;
        }
        if (mg < L->zmp_check_margin)
            violation(r, t, "true ZMP (%.4f, %.4f) %.4f m from the support's edge (%s) at t = %.4f s", zmp[0],
                      zmp[1], fabs(mg), mg < 0.0 ? "outside" : "inside, within the margin", t);
    }
}

/* Balance of the middle sample (eq. (2)): the contact force from the
 * point masses' accelerations, its normal part, friction and the true ZMP. */
static void check_balance(const rsp_model_t *m, const window_t *w, const sample_t *mid, const rsp_ts_limits_t *L,
                          rsp_timed_check_report_t *r, double t, double g, double ih2)
{
    wrench_t W;
    wrench(w, &W);
    const double M = W.M, fz = M * g + W.D[2] * ih2, fx = W.D[0] * ih2, fy = W.D[1] * ih2;
    const double nx = g * W.mx + (W.xDz - W.zDx) * ih2, ny = g * W.my + (W.yDz - W.zDy) * ih2;
    r->min_normal = fmin(r->min_normal, fz / (M * g));
    if (!(fz > 0.0)) {
        violation(r, t, "no normal force (%.1f N) at t = %.4f s: the robot would leave the ground", fz, t);
        return;
    }
    const double zmp[2] = {nx / fz, ny / fz}, fr = hypot(fx, fy) / fz;
    if (fr > r->max_friction) {
        r->max_friction = fr;
        r->max_friction_time = t;
    }
    if (fr > L->mu)
        violation(r, t, "friction |F_xy| / F_z = %.3f > mu %.3f at t = %.4f s", fr, L->mu, t);
    check_zmp(m, mid, L, r, t, zmp);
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
    window_t *w = calloc(1, sizeof *w); /* 60 kB: off the stack (planning threads) */
    if (!w)
        return rsp_err_set(err, RSP_ENOMEM, "timed check: out of memory");
    ts_body_moments(m, w->mo);
    rsp_clearance_tracker_reset(&w->clr);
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
    rc = take(m, f, ctx, t0 - he, L, &w->s[0], err);
    if (!rc)
        rc = take(m, f, ctx, t0, L, &w->s[1], err);
    for (long k = 0; k <= K && !rc; k++) {
        const double t = t0 + k * he;
        sample_t *mid = &w->s[(w->head + 1) % 3];
        if ((rc = take(m, f, ctx, t + he, L, &w->s[(w->head + 2) % 3], err)))
            break;
        const rsp_config_t *a = &w->s[w->head].c, *o = &mid->c, *b = &w->s[(w->head + 2) % 3].c;
        const double vmax = check_joint_rates(r, a, o, b, t, ih, ih2, V, A);
        if (vmax >= 0.9 * V)
            busy++;
        for (int l = 0; l < RSP_NUM_LIMBS; l++)
            if (!rsp_within_limits(m, &o->q[RSP_LIMB_JOINTS * l]))
                violation(r, t, "%s joint limit exceeded at t = %.4f s", rsp_limb_name((rsp_limb_t)l), t);
        if (!isnan(L->clearance))
            check_clearance(m, w, mid, L, r, t);
        if (L->balance)
            check_balance(m, w, mid, L, r, t, g, ih2);
        r->samples++;
        w->head = (w->head + 1) % 3; /* the oldest slot takes the next sample */
    }
    free(w);
    if (rc)
        return rc;
    r->limit_use = r->samples > 0 ? (double)busy / r->samples : 0.0;
    return RSP_OK;
}
