/* Capsule self-collision (docs/model.md sec. 2 and 5; see rsp_collision.h for
 * the capsule layout and why close pairs are skipped). Everything is exact
 * closed-form geometry on the stack: rsp_limb_collision_free runs millions
 * of times inside the table builders. */
#include "rsp/rsp_collision.h"

#include "model_internal.h"
#include "rsp_math.h"

#include <float.h>

static inline double clamp01(double t) { return t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t); }

void rsp_limb_capsules(const rsp_model_t *m, const rsp_limb_frames_t *f, rsp_limb_capsules_t *out)
{
    const rsp_model_params_t *p = &m->p;
    /* Roll links 2, 4, 6 have frames R[1], R[3], R[5] at p[1], p[3], p[5]. */
    for (int l = 0; l < 3; l++) {
        const int k = 2 * l + 1;
        const double *off = (l == 2) ? p->link_b : p->link_a;
        const double leg[3] = {0.0, off[1], 0.0};
        double corner[3];
        m3_vmul(corner, f->R[k], leg);
        v3_add(corner, corner, f->p[k]);
        v3_copy(out->a[2 * l], f->p[k]);
        v3_copy(out->b[2 * l], corner);
        v3_copy(out->a[2 * l + 1], corner);
        v3_copy(out->b[2 * l + 1], f->p[k + 1]);
        out->radius[2 * l] = out->radius[2 * l + 1] = p->tube_radius;
    }
    v3_copy(out->a[6], f->j7);
    v3_copy(out->b[6], f->sole);
    out->radius[6] = p->foot_radius;
}

/* Squared distance from x to segment a + t d, t in [0, 1]. */
static inline double point_segment_d2(const double x[3], const double a[3], const double d[3],
                                      double dd)
{
    double r[3];
    v3_sub(r, x, a);
    double t = (dd > 0.0) ? clamp01(v3_dot(r, d) / dd) : 0.0;
    double c[3];
    v3_axpy(c, r, -t, d);
    return v3_dot(c, c);
}

/* The convex quadratic |p0 + s u - q0 - t v|^2 on [0,1]^2 has its minimum
 * either at the unique interior stationary point (non-parallel lines) or on
 * one of the four edges, i.e. at an endpoint-to-segment distance. Taking the
 * min over those five candidates is exact and needs no special cases for
 * parallel or zero-length segments (those just skip the interior candidate). */
double rsp_segment_segment_distance(const double p0[3], const double p1[3], const double q0[3],
                                    const double q1[3])
{
    double u[3], v[3], w[3];
    v3_sub(u, p1, p0);
    v3_sub(v, q1, q0);
    const double uu = v3_dot(u, u), vv = v3_dot(v, v);
    double best = point_segment_d2(p0, q0, v, vv);
    double d2 = point_segment_d2(p1, q0, v, vv);
    best = d2 < best ? d2 : best;
    d2 = point_segment_d2(q0, p0, u, uu);
    best = d2 < best ? d2 : best;
    d2 = point_segment_d2(q1, p0, u, uu);
    best = d2 < best ? d2 : best;
    const double uv = v3_dot(u, v);
    const double den = uu * vv - uv * uv; /* |u x v|^2 >= 0 */
    /* Relative threshold: for nearly parallel lines the minimum over the
     * square is within rounding of an edge value anyway. */
    if (den > 1e-14 * uu * vv && best > 0.0) {
        v3_sub(w, p0, q0);
        const double uw = v3_dot(u, w), vw = v3_dot(v, w);
        const double s = (uv * vw - vv * uw) / den;
        const double t = (uu * vw - uv * uw) / den;
        if (s > 0.0 && s < 1.0 && t > 0.0 && t < 1.0) {
            double c[3];
            for (int i = 0; i < 3; i++)
                c[i] = w[i] + s * u[i] - t * v[i];
            d2 = v3_dot(c, c);
            best = d2 < best ? d2 : best;
        }
    }
    return sqrt(best);
}

/* Squared distance from a + t d (box-relative) to the box |x| <= h. */
static inline double box_d2_at(const double a[3], const double d[3], const double h[3], double t)
{
    double s = 0.0;
    for (int k = 0; k < 3; k++) {
        const double x = a[k] + t * d[k];
        const double e = x > h[k] ? x - h[k] : (x < -h[k] ? x + h[k] : 0.0);
        s += e * e;
    }
    return s;
}

/* d^2(t) = sum_k phi_k(a_k + t d_k), phi_k(x) = dist(x, [-h_k, h_k])^2, is
 * convex and piecewise quadratic; its pieces end where a coordinate crosses
 * +-h_k (<= 6 breakpoints). On each piece the active terms sum to
 * A t^2 + B t + C with the vertex -B / 2A, clamped into the piece. The value
 * is then evaluated from the original terms (not from A, B, C) to avoid
 * cancellation. */
double rsp_segment_box_distance(const double p0[3], const double p1[3], const double center[3],
                                const double half[3])
{
    double a[3], d[3];
    v3_sub(a, p0, center);
    v3_sub(d, p1, p0);
    double bp[8];
    int n = 0;
    bp[n++] = 0.0;
    for (int k = 0; k < 3; k++) {
        if (d[k] == 0.0)
            continue;
        const double t1 = (half[k] - a[k]) / d[k], t2 = (-half[k] - a[k]) / d[k];
        if (t1 > 0.0 && t1 < 1.0)
            bp[n++] = t1;
        if (t2 > 0.0 && t2 < 1.0)
            bp[n++] = t2;
    }
    bp[n++] = 1.0;
    /* Insertion sort of the (at most 6) interior breakpoints. */
    for (int i = 2; i < n - 1; i++) {
        const double x = bp[i];
        int j = i - 1;
        while (j > 0 && bp[j] > x) {
            bp[j + 1] = bp[j];
            j--;
        }
        bp[j + 1] = x;
    }
    double best = DBL_MAX;
    for (int i = 0; i + 1 < n; i++) {
        const double lo = bp[i], hi = bp[i + 1];
        const double tm = 0.5 * (lo + hi);
        double A = 0.0, B = 0.0;
        for (int k = 0; k < 3; k++) {
            const double x = a[k] + tm * d[k];
            if (x > half[k]) {
                A += d[k] * d[k];
                B += 2.0 * d[k] * (a[k] - half[k]);
            } else if (x < -half[k]) {
                A += d[k] * d[k];
                B += 2.0 * d[k] * (a[k] + half[k]);
            }
        }
        /* No quadratic term: d^2 is constant on the piece (0 when every
         * coordinate is inside its slab); the midpoint avoids the rounding
         * of a breakpoint, where one coordinate sits at +-h_k. */
        double t = tm;
        if (A > 0.0) {
            t = -B / (2.0 * A);
            t = t < lo ? lo : (t > hi ? hi : t);
        }
        const double v = box_d2_at(a, d, half, t);
        if (v < best) {
            best = v;
            if (best == 0.0)
                break;
        }
    }
    return sqrt(best);
}

/* Lower bound on the distance between two segments: the gap between their
 * bounding boxes. Cheap enough to skip most exact tests in the table
 * builders, where the limb is usually far from the body and itself. */
static inline double seg_seg_bound(const double p0[3], const double p1[3], const double q0[3],
                                   const double q1[3])
{
    double g2 = 0.0;
    for (int k = 0; k < 3; k++) {
        const double plo = p0[k] < p1[k] ? p0[k] : p1[k], phi = p0[k] < p1[k] ? p1[k] : p0[k];
        const double qlo = q0[k] < q1[k] ? q0[k] : q1[k], qhi = q0[k] < q1[k] ? q1[k] : q0[k];
        const double g = plo > qhi ? plo - qhi : (qlo > phi ? qlo - phi : 0.0);
        g2 += g * g;
    }
    return g2 > 0.0 ? sqrt(g2) : 0.0;
}

static inline double seg_box_bound(const double p0[3], const double p1[3], const double h[3])
{
    double g2 = 0.0;
    for (int k = 0; k < 3; k++) {
        const double lo = p0[k] < p1[k] ? p0[k] : p1[k], hi = p0[k] < p1[k] ? p1[k] : p0[k];
        const double g = lo > h[k] ? lo - h[k] : (hi < -h[k] ? -h[k] - hi : 0.0);
        g2 += g * g;
    }
    return g2 > 0.0 ? sqrt(g2) : 0.0;
}

/* The *_min helpers return the exact minimum whenever it is <= cap, and
 * some value > cap otherwise: a pair is skipped when its lower bound already
 * exceeds cap or the best value so far. cap = DBL_MAX gives the plain min. */
static double self_min(const rsp_limb_capsules_t *c, double cap)
{
    double best = DBL_MAX;
    for (int i = 0; i < RSP_LIMB_CAPSULES; i++)
        for (int j = i + 3; j < RSP_LIMB_CAPSULES; j++) {
            const double r = c->radius[i] + c->radius[j];
            const double lb = seg_seg_bound(c->a[i], c->b[i], c->a[j], c->b[j]) - r;
            if (lb > cap || lb >= best)
                continue;
            const double d = rsp_segment_segment_distance(c->a[i], c->b[i], c->a[j], c->b[j]) - r;
            best = d < best ? d : best;
        }
    return best;
}

static double body_min(const rsp_model_t *m, const rsp_limb_capsules_t *c, double cap)
{
    static const double origin[3] = {0.0, 0.0, 0.0};
    const rsp_model_params_t *p = &m->p;
    double h[2][3];
    v3_scale(h[0], p->box_main, 0.5);
    v3_scale(h[1], p->box_cross, 0.5);
    double best = DBL_MAX;
    for (int i = 0; i < RSP_LIMB_CAPSULES; i++)
        for (int b = 0; b < 2; b++) {
            const double lb = seg_box_bound(c->a[i], c->b[i], h[b]) - c->radius[i];
            if (lb > cap || lb >= best)
                continue;
            const double d = rsp_segment_box_distance(c->a[i], c->b[i], origin, h[b]) - c->radius[i];
            best = d < best ? d : best;
        }
    return best;
}

double rsp_limb_self_distance(const rsp_limb_capsules_t *c) { return self_min(c, DBL_MAX); }

double rsp_limb_body_distance(const rsp_model_t *m, const rsp_limb_capsules_t *c)
{
    return body_min(m, c, DBL_MAX);
}

double rsp_limb_limb_distance(const rsp_limb_capsules_t *a, const rsp_limb_capsules_t *b)
{
    double best = DBL_MAX;
    for (int i = 0; i < RSP_LIMB_CAPSULES; i++)
        for (int j = 0; j < RSP_LIMB_CAPSULES; j++) {
            const double r = a->radius[i] + b->radius[j];
            if (seg_seg_bound(a->a[i], a->b[i], b->a[j], b->b[j]) - r >= best)
                continue;
            const double d = rsp_segment_segment_distance(a->a[i], a->b[i], b->a[j], b->b[j]) - r;
            best = d < best ? d : best;
        }
    return best;
}

int rsp_limb_collision_free(const rsp_model_t *m, rsp_limb_t limb, const double q[RSP_LIMB_JOINTS],
                            double margin)
{
    for (int j = 0; j < RSP_LIMB_JOINTS; j++)
        if (!isfinite(q[j]))
            return 0;
    rsp_limb_frames_t f;
    rsp_limb_capsules_t c;
    rsp_limb_fk(m, limb, q, &f);
    rsp_limb_capsules(m, &f, &c);
    /* Body first: it is the cheaper test and the commoner failure. The
     * negated comparisons also reject NaN distances. */
    if (!(body_min(m, &c, margin) > margin))
        return 0;
    return self_min(&c, margin) > margin;
}

int rsp_config_capsules(const rsp_model_t *m, const double q[RSP_NUM_JOINTS], rsp_limb_capsules_t c[RSP_NUM_LIMBS])
{
    if (!m || !q || !c)
        return RSP_EINVAL;
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        if (!isfinite(q[j]))
            return RSP_EINVAL;
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        rsp_limb_frames_t f;
        rsp_limb_fk(m, (rsp_limb_t)l, &q[RSP_LIMB_JOINTS * l], &f);
        rsp_limb_capsules(m, &f, &c[l]);
    }
    return RSP_OK;
}

int rsp_capsules_collision_report(const rsp_model_t *m, const rsp_limb_capsules_t c[RSP_NUM_LIMBS],
                                  rsp_collision_report_t *out)
{
    if (!m || !c || !out)
        return RSP_EINVAL;
    out->min_limb_body = out->min_intra_limb = out->min_limb_limb = DBL_MAX;
    out->limb_a = 0;
    out->limb_b = 1;
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        const double db = rsp_limb_body_distance(m, &c[l]);
        const double ds = rsp_limb_self_distance(&c[l]);
        out->min_limb_body = db < out->min_limb_body ? db : out->min_limb_body;
        out->min_intra_limb = ds < out->min_intra_limb ? ds : out->min_intra_limb;
    }
    for (int i = 0; i < RSP_NUM_LIMBS; i++)
        for (int j = i + 1; j < RSP_NUM_LIMBS; j++) {
            const double d = rsp_limb_limb_distance(&c[i], &c[j]);
            if (d < out->min_limb_limb) {
                out->min_limb_limb = d;
                out->limb_a = i;
                out->limb_b = j;
            }
        }
    return RSP_OK;
}

int rsp_config_collision_report(const rsp_model_t *m, const double q[RSP_NUM_JOINTS],
                                rsp_collision_report_t *out)
{
    if (!out)
        return RSP_EINVAL;
    rsp_limb_capsules_t c[RSP_NUM_LIMBS];
    const int rc = rsp_config_capsules(m, q, c);
    return rc ? rc : rsp_capsules_collision_report(m, c, out);
}

double rsp_limb_capsules_displacement(const rsp_limb_capsules_t *a, const rsp_limb_capsules_t *b)
{
    double d2 = 0.0;
    for (int i = 0; i < RSP_LIMB_CAPSULES; i++)
        for (int e = 0; e < 2; e++) {
            const double *x = e ? a->b[i] : a->a[i], *y = e ? b->b[i] : b->a[i];
            const double dx = x[0] - y[0], dy = x[1] - y[1], dz = x[2] - y[2];
            const double v = dx * dx + dy * dy + dz * dz;
            d2 = v > d2 ? v : d2;
        }
    return sqrt(d2);
}

void rsp_clearance_tracker_reset(rsp_clearance_tracker_t *c)
{
    if (!c)
        return;
    c->have = 0;
    c->least = INFINITY;
}

double rsp_collision_report_min(const rsp_collision_report_t *r)
{
    return fmin(r->min_limb_limb, fmin(r->min_limb_body, r->min_intra_limb));
}

void rsp_collision_report_describe(const rsp_collision_report_t *r, char *buf, size_t n)
{
    const double c = rsp_collision_report_min(r);
    if (r->min_limb_limb <= c)
        snprintf(buf, n, "capsule clearance %.4f m between %s and %s", c, rsp_limb_name((rsp_limb_t)r->limb_a),
                 rsp_limb_name((rsp_limb_t)r->limb_b));
    else
        snprintf(buf, n, "capsule clearance %.4f m (%s)", c, r->min_limb_body <= c ? "limb-body" : "within a limb");
}

int rsp_clearance_track(const rsp_model_t *m, rsp_clearance_tracker_t *c, const double *q, double need,
                        rsp_collision_report_t *out)
{
    if (!m || !c || !out)
        return RSP_EINVAL;
    if (q && rsp_config_capsules(m, q, c->now))
        return RSP_EINVAL;
    out->min_limb_body = out->min_intra_limb = out->min_limb_limb = INFINITY;
    out->limb_a = 0;
    out->limb_b = 1;
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        if (c->have) {
            const double lb = c->limb_value[l] - 2.0 * rsp_limb_capsules_displacement(&c->limb[l], &c->now[l]);
            if (lb > need && lb >= c->least)
                continue;
        }
        const double db = rsp_limb_body_distance(m, &c->now[l]), ds = rsp_limb_self_distance(&c->now[l]);
        out->min_limb_body = fmin(out->min_limb_body, db);
        out->min_intra_limb = fmin(out->min_intra_limb, ds);
        c->limb[l] = c->now[l];
        c->limb_value[l] = fmin(db, ds);
    }
    for (int i = 0, k = 0; i < RSP_NUM_LIMBS; i++)
        for (int j = i + 1; j < RSP_NUM_LIMBS; j++, k++) {
            if (c->have) {
                const double lb = c->pair_value[k] - rsp_limb_capsules_displacement(&c->pair[k][0], &c->now[i]) -
                                  rsp_limb_capsules_displacement(&c->pair[k][1], &c->now[j]);
                if (lb > need && lb >= c->least)
                    continue;
            }
            const double d = rsp_limb_limb_distance(&c->now[i], &c->now[j]);
            if (d < out->min_limb_limb) {
                out->min_limb_limb = d;
                out->limb_a = i;
                out->limb_b = j;
            }
            c->pair[k][0] = c->now[i];
            c->pair[k][1] = c->now[j];
            c->pair_value[k] = d;
        }
    c->have = 1;
    c->least = fmin(c->least, rsp_collision_report_min(out));
    return RSP_OK;
}
