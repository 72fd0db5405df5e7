/* The constraint rows of the time scaling, linear in (u = s'', x = s'^2) at
 * each grid point (rsp_time_scaling.h; toppra's "canonical linear" form
 * a u + b x <= c): joint acceleration, and from the 198 point masses of
 * Ha & Byl eq. (2) the true ZMP in the support, the normal force and
 * friction. Joint speed is a bound on x alone. */
#include "time_scaling_internal.h"

#include "model_internal.h"
#include "rsp/rsp_kinematics.h"
#include "rsp_math.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

void ts_config(const double body[4], const double q[RSP_NUM_JOINTS], rsp_config_t *c)
{
    memset(c, 0, sizeof *c);
    c->base_pos[0] = body[0];
    c->base_pos[1] = body[1];
    c->base_pos[2] = body[2];
    const double cy = cos(body[3]), sy = sin(body[3]);
    c->base_R[0] = cy;
    c->base_R[1] = -sy;
    c->base_R[3] = sy;
    c->base_R[4] = cy;
    c->base_R[8] = 1.0;
    memcpy(c->q, q, sizeof c->q);
}

int ts_stance_soles(const rsp_model_t *m, const rsp_config_t *c, unsigned stance, double soles[4][2])
{
    int k = 0;
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        if (!(stance & (1u << l)))
            continue;
        rsp_limb_frames_t f;
        rsp_limb_fk(m, (rsp_limb_t)l, &c->q[RSP_LIMB_JOINTS * l], &f);
        double w[3];
        m3_vmul(w, c->base_R, f.sole);
        soles[k][0] = w[0] + c->base_pos[0];
        soles[k][1] = w[1] + c->base_pos[1];
        k++;
    }
    return k;
}

/* Outward edges (n, e: n . p <= e) of the support: the hull of polygons P
 * inscribed in the stance sole discs (radius rho, TS_DISC_POINTS
 * vertices), i.e. hull(soles) + P (Minkowski). A convex polygon is the
 * intersection of the half-planes n . p <= h(n) over its edge normals, and
 * the sum's edge normals are P's and those of the soles' hull; h is the sum
 * of the support functions. Every pair of soles contributes its two
 * normals, a superset of the hull's edges: the extra half-planes are
 * supporting ones and cut nothing. Returns the count. */
static int support_edges(const double soles[4][2], int ns, double rho, double edges[][3])
{
    /* cos of P's edge normals (2 j + 1) pi / 16 and of its vertices 2 j pi / 16;
     * sin is cos a quarter turn (4 entries) earlier. */
    static const double NC[TS_DISC_POINTS] = {0.98078528040323043, 0.83146961230254524, 0.55557023301960229, 0.19509032201612833, -0.19509032201612819, -0.55557023301960196, -0.83146961230254535, -0.98078528040323043, -0.98078528040323043, -0.83146961230254546, -0.55557023301960218, -0.19509032201612866, 0.1950903220161283, 0.55557023301960184, 0.83146961230254524, 0.98078528040323032};
    static const double VC[TS_DISC_POINTS] = {1, 0.92387953251128674, 0.70710678118654757, 0.38268343236508984, 6.123233995736766e-17, -0.38268343236508973, -0.70710678118654746, -0.92387953251128674, -1, -0.92387953251128685, -0.70710678118654768, -0.38268343236509034, -1.8369701987210297e-16, 0.38268343236509, 0.70710678118654735, 0.92387953251128652};
    int ne = 0;
    for (int j = 0; j < TS_DISC_POINTS; j++) {
        const double nx = NC[j], ny = NC[(j + 12) % TS_DISC_POINTS];
        double h = -INFINITY;
        for (int k = 0; k < ns; k++)
            h = ts_max(h, nx * soles[k][0] + ny * soles[k][1]);
        edges[ne][0] = nx;
        edges[ne][1] = ny;
        edges[ne][2] = h + rho * NC[0]; /* P's support along its own edge normal */
        ne++;
    }
    for (int a = 0; a < ns; a++)
        for (int b = a + 1; b < ns; b++) {
            const double dx = soles[b][0] - soles[a][0], dy = soles[b][1] - soles[a][1], len = hypot(dx, dy);
            if (!(len > 1e-9))
                continue;
            for (int sgn = -1; sgn <= 1; sgn += 2) {
                const double nx = sgn * dy / len, ny = -sgn * dx / len;
                double h = -INFINITY, hp = -INFINITY;
                for (int k = 0; k < ns; k++)
                    h = ts_max(h, nx * soles[k][0] + ny * soles[k][1]);
                for (int j = 0; j < TS_DISC_POINTS; j++)
                    hp = ts_max(hp, nx * VC[j] + ny * VC[(j + 12) % TS_DISC_POINTS]);
                edges[ne][0] = nx;
                edges[ne][1] = ny;
                edges[ne][2] = h + rho * hp;
                ne++;
            }
        }
    return ne;
}

void ts_body_moments(const rsp_model_t *m, ts_moments_t mo[RSP_NUM_BODIES])
{
    for (int b = 0; b < RSP_NUM_BODIES; b++) {
        ts_moments_t *o = &mo[b];
        memset(o, 0, sizeof *o);
        for (int i = 0; i < RSP_BODY_POINT_MASSES; i++) {
            const double mi = m->pm_mass[b][i], *r = m->pm_pos[b][i];
            o->m += mi;
            for (int a = 0; a < 3; a++) {
                o->c[a] += mi * r[a];
                for (int k = 0; k < 3; k++)
                    o->J[3 * a + k] += mi * r[a] * r[k];
            }
        }
    }
    /* The wheel rides on link 7: its moments are link 7's. */
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        ts_moments_t *o = &mo[RSP_BODY_INDEX(l, 6)], *w = &mo[RSP_BODY_INDEX(l, 7)];
        o->m += w->m;
        for (int k = 0; k < 9; k++)
            o->J[k] += w->J[k];
        v3_add(o->c, o->c, w->c);
        memset(w, 0, sizeof *w);
    }
    for (int b = 0; b < RSP_NUM_BODIES; b++)
        mo[b].trJ = mo[b].J[0] + mo[b].J[4] + mo[b].J[8];
}

/* The motion of one frame along the path: rotation and origin in the world,
 * and their s-derivatives (angular velocity and acceleration, origin
 * velocity and acceleration). */
typedef struct motion {
    double R[9], t[3], w[3], al[3], v[3], a[3];
} motion_t;

/* Running sums over bodies: sum m p, sum m p', sum m p'', sum m p x p',
 * sum m p x p''. */
typedef struct acc {
    double M, p[3], v[3], a[3], hv[3], ha[3];
} acc_t;

/* A rigid body's share of the sums, from its moments about its frame
 * (rho = R r): sum m rho x (w x rho) = tr(J) w - P w and sum m rho x rho''
 * = tr(J) al - P al + (P w) x w, with P = R J R^T. */
static void body_add(acc_t *A, const ts_moments_t *o, const motion_t *f, int still)
{
    double C[3], Pw[3], Pa[3], l[3], t1[3], t2[3];
    m3_vmul(C, f->R, o->c);
    A->M += o->m;
    if (still) { /* only the positions count */
        for (int k = 0; k < 3; k++)
            A->p[k] += o->m * f->t[k] + C[k];
        return;
    }
    m3_tvmul(l, f->R, f->w);
    m3_vmul(t1, o->J, l);
    m3_vmul(Pw, f->R, t1);
    m3_tvmul(l, f->R, f->al);
    m3_vmul(t1, o->J, l);
    m3_vmul(Pa, f->R, t1);
    double wC[3], wwC[3], aC[3], cv[3], ca[3];
    v3_cross(wC, f->w, C);
    v3_cross(wwC, f->w, wC);
    v3_cross(aC, f->al, C);
    for (int k = 0; k < 3; k++) {
        A->p[k] += o->m * f->t[k] + C[k];
        A->v[k] += o->m * f->v[k] + wC[k];
        A->a[k] += o->m * f->a[k] + aC[k] + wwC[k];
    }
    /* sum m p x p' = m t x v + t x (w x C) + C x v + tr(J) w - P w */
    double mv[3], ma[3], aw[3];
    v3_scale(mv, f->v, o->m);
    v3_cross(t1, f->t, mv);
    v3_cross(t2, f->t, wC);
    v3_cross(cv, C, f->v);
    for (int k = 0; k < 3; k++)
        A->hv[k] += t1[k] + t2[k] + cv[k] + o->trJ * f->w[k] - Pw[k];
    /* sum m p x p'' = m t x a + t x (al x C + w x (w x C)) + C x a + sum m rho x rho'' */
    v3_scale(ma, f->a, o->m);
    v3_cross(t1, f->t, ma);
    v3_add(aw, aC, wwC);
    v3_cross(t2, f->t, aw);
    v3_cross(ca, C, f->a);
    double pww[3];
    v3_cross(pww, Pw, f->w);
    for (int k = 0; k < 3; k++)
        A->ha[k] += t1[k] + t2[k] + ca[k] + o->trJ * f->al[k] - Pa[k] + pww[k];
}

/* Frame c rigidly attached to frame f at the world offset d = c.t - f.t:
 * the same rotation rates, the origin's velocity and acceleration carried. */
static void carry(const motion_t *f, const double d[3], motion_t *c)
{
    double wd[3], wwd[3], ad[3];
    v3_cross(wd, f->w, d);
    v3_cross(wwd, f->w, wd);
    v3_cross(ad, f->al, d);
    for (int k = 0; k < 3; k++) {
        c->w[k] = f->w[k];
        c->al[k] = f->al[k];
        c->v[k] = f->v[k] + wd[k];
        c->a[k] = f->a[k] + ad[k] + wwd[k];
    }
}

/* One limb's share of the sums alone and its sole centre (x, y in the
 * world): the forward recursion of its links' motions from the body's. */
static inline void limb_share(const rsp_model_t *m, const ts_moments_t *mo, int l, const double *q,
                              const double *dq, const double *ddq, const double Rz[9], const motion_t *root,
                              int still, acc_t *Al, double sole[2])
{
    memset(Al, 0, sizeof *Al);
    rsp_limb_frames_t fk;
    rsp_limb_fk(m, (rsp_limb_t)l, q, &fk);
    double sw[3];
    m3_vmul(sw, Rz, fk.sole);
    sole[0] = sw[0] + root->t[0];
    sole[1] = sw[1] + root->t[1];
    motion_t prev = *root, cur;
    for (int k = 0; k < RSP_LIMB_JOINTS; k++) {
        m3_mul(cur.R, Rz, fk.R[k]);
        m3_vmul(cur.t, Rz, fk.p[k]);
        v3_add(cur.t, cur.t, root->t);
        double d[3];
        v3_sub(d, cur.t, prev.t);
        carry(&prev, d, &cur);
        /* the joint's axis is fixed in the parent: +x for the roll
         * joints, -y for the pitch joints (limb_fk.c) */
        double z[3], wz[3];
        m3_col(z, cur.R, (k & 1) ? 1 : 0);
        if (k & 1)
            v3_scale(z, z, -1.0);
        v3_cross(wz, prev.w, z);
        for (int i = 0; i < 3; i++) {
            cur.w[i] += z[i] * dq[k];
            cur.al[i] += z[i] * ddq[k] + wz[i] * dq[k];
        }
        body_add(Al, &mo[RSP_BODY_INDEX(l, k)], &cur, still); /* link 7 holds the wheel */
        prev = cur;
    }
}

/* Adds a limb's share Al to the running sums A. */
static inline void acc_add(acc_t *A, const acc_t *Al)
{
    A->M += Al->M;
    for (int k = 0; k < 3; k++) {
        A->p[k] += Al->p[k];
        A->v[k] += Al->v[k];
        A->a[k] += Al->a[k];
        A->hv[k] += Al->hv[k];
        A->ha[k] += Al->ha[k];
    }
}

/* Keeps a still limb's share (positions only) and sole for reuse while
 * its pose and the body's hold; forgets it otherwise. */
static inline void still_store(ts_still_limb_t *c, int still, const double *q, const double body[4],
                               const acc_t *Al, const double sole[2])
{
    c->valid = still;
    if (still) {
        memcpy(c->q, q, sizeof c->q);
        memcpy(c->body, body, sizeof c->body);
        c->M = Al->M;
        v3_copy(c->p, Al->p);
        c->sole[0] = sole[0];
        c->sole[1] = sole[1];
    }
}

/* The sums the rows use, from the running sums; RSP_EINVAL when not finite. */
static inline int sums_out(const acc_t *A, ts_sums_t *S)
{
    S->M = A->M;
    S->Sx = A->p[0];
    S->Sy = A->p[1];
    /* sum m (p_x p'_z - p_z p'_x) = -(sum m p x p')_y, and so on */
    S->Aux = -A->hv[1];
    S->Axx = -A->ha[1];
    S->Auy = A->hv[0];
    S->Axy = A->ha[0];
    S->Zu = A->v[2];
    S->Zx = A->a[2];
    S->Fxu = A->v[0];
    S->Fxx = A->a[0];
    S->Fyu = A->v[1];
    S->Fyx = A->a[1];
    return isfinite(S->Aux + S->Axx + S->Auy + S->Axy + S->Zu + S->Zx + S->Fxx + S->Fyx) ? RSP_OK : RSP_EINVAL;
}

/* Point-mass sums of a grid point, exact: the forward recursion of the
 * frames' velocities and accelerations with respect to s from the body to
 * each limb's links (Featherstone, "Rigid Body Dynamics Algorithms", 2008,
 * sec. 3.5), then each body's share from its mass moments; and the four
 * sole centres (x, y in the world). */
int ts_point_sums(rsp_time_scaling_t *ts, const rsp_ts_point_t *p, ts_sums_t *S, double soles[RSP_NUM_LIMBS][2])
{
    const rsp_model_t *m = ts->model;
    const ts_moments_t *mo = ts->moments;
    if (!isfinite(p->body[3]))
        return RSP_EINVAL;
    motion_t root;
    const double cy = cos(p->body[3]), sy = sin(p->body[3]);
    const double Rz[9] = {cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0};
    memcpy(root.R, Rz, sizeof Rz);
    for (int k = 0; k < 3; k++) {
        root.t[k] = p->body[k];
        root.v[k] = p->dbody[k];
        root.a[k] = p->ddbody[k];
    }
    v3_set(root.w, 0.0, 0.0, p->dbody[3]);
    v3_set(root.al, 0.0, 0.0, p->ddbody[3]);
    int body_still = 1;
    for (int j = 0; j < 4; j++)
        body_still &= p->dbody[j] == 0.0 && p->ddbody[j] == 0.0;
    acc_t A;
    memset(&A, 0, sizeof A);
    body_add(&A, &mo[RSP_BODY_CHASSIS], &root, body_still);
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        const double *q = &p->q[RSP_LIMB_JOINTS * l], *dq = &p->dq[RSP_LIMB_JOINTS * l],
                     *ddq = &p->ddq[RSP_LIMB_JOINTS * l];
        /* A stance limb while the body is still adds positions only, the
         * same as at the previous grid point while the pose holds. */
        int still = body_still;
        for (int j = 0; j < RSP_LIMB_JOINTS; j++)
            still &= dq[j] == 0.0 && ddq[j] == 0.0;
        ts_still_limb_t *c = &ts->still[l];
        if (still && c->valid && !memcmp(c->q, q, sizeof c->q) && !memcmp(c->body, p->body, sizeof c->body)) {
            A.M += c->M;
            v3_add(A.p, A.p, c->p);
            soles[l][0] = c->sole[0];
            soles[l][1] = c->sole[1];
            continue;
        }
        /* the limb's share alone, then added: the same sum as a reused one */
        acc_t Al;
        limb_share(m, mo, l, q, dq, ddq, Rz, &root, still, &Al, soles[l]);
        acc_add(&A, &Al);
        still_store(c, still, q, p->body, &Al, soles[l]);
    }
    return sums_out(&A, S);
}

static void add(ts_row_t *out, int *m, double a, double b, double c, int kind)
{
    out[*m].a = a;
    out[*m].b = b;
    out[*m].c = c;
    out[*m].kind = kind;
    (*m)++;
}

int ts_rows(const rsp_time_scaling_t *ts, int i, ts_row_t *out)
{
    const rsp_ts_point_t *p = &ts->pts[i];
    const ts_point_rows_t *R = &ts->rows[i];
    int m = 0;
    if (ts->accel)
        for (int j = 0; j < RSP_NUM_JOINTS; j++) {
            if (p->dq[j] == 0.0 && p->ddq[j] == 0.0)
                continue;
            add(out, &m, p->dq[j], p->ddq[j], ts->A, RSP_TS_BIND_ACCEL);
            add(out, &m, -p->dq[j], -p->ddq[j], ts->A, RSP_TS_BIND_ACCEL);
        }
    if (!ts->balance)
        return m;
    const ts_sums_t *S = &R->S;
    const double g = ts->g, Mg = S->M * g, mu = ts->mu;
    for (int k = 0; k < R->ne; k++) {
        const double nx = R->edge[k][0], ny = R->edge[k][1], e = R->edge[k][2];
        add(out, &m, nx * S->Aux + ny * S->Auy - e * S->Zu, nx * S->Axx + ny * S->Axy - e * S->Zx,
            e * Mg - g * (nx * S->Sx + ny * S->Sy), RSP_TS_BIND_ZMP);
    }
    add(out, &m, -S->Zu, -S->Zx, (1.0 - TS_MIN_NORMAL) * Mg, RSP_TS_BIND_NORMAL);
    if (ts->fric) {
        /* The octagonal pyramid inscribed in the cone: faces at 0, 45, 90 and
         * 135 degrees, both signs, at mu cos(pi / 8) (ts->mu). */
        static const double c4[4] = {1.0, 0.70710678118654757, 0.0, -0.70710678118654757};
        static const double s4[4] = {0.0, 0.70710678118654757, 1.0, 0.70710678118654757};
        for (int k = 0; k < 4; k++) {
            const double fu = c4[k] * S->Fxu + s4[k] * S->Fyu, fx = c4[k] * S->Fxx + s4[k] * S->Fyx;
            add(out, &m, fu - mu * S->Zu, fx - mu * S->Zx, mu * Mg, RSP_TS_BIND_FRICTION);
            add(out, &m, -fu - mu * S->Zu, -fx - mu * S->Zx, mu * Mg, RSP_TS_BIND_FRICTION);
        }
    }
    return m;
}

static int finite_point(const rsp_ts_point_t *p)
{
    if (!isfinite(p->s))
        return 0;
    for (int j = 0; j < 4; j++)
        if (!isfinite(p->body[j]) || !isfinite(p->dbody[j]) || !isfinite(p->ddbody[j]))
            return 0;
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        if (!isfinite(p->q[j]) || !isfinite(p->dq[j]) || !isfinite(p->ddq[j]))
            return 0;
    return 1;
}

/* The support of grid point i from its sole centres `all`: the feet down
 * on both intervals that meet here, as the edges of their discs' hull. */
static inline int point_support(const rsp_ts_point_t *pts, int n, int i, const double all[RSP_NUM_LIMBS][2],
                                double rho, ts_point_rows_t *R, rsp_err_t *err)
{
    const rsp_ts_point_t *p = &pts[i];
    double soles[RSP_NUM_LIMBS][2];
    unsigned down = p->stance;
    if (i > 0)
        down &= pts[i - 1].stance;
    if (i + 1 < n)
        down &= pts[i + 1].stance;
    int ns = 0;
    for (int l = 0; l < RSP_NUM_LIMBS; l++)
        if (down & (1u << l)) {
            soles[ns][0] = all[l][0];
            soles[ns][1] = all[l][1];
            ns++;
        }
    if (ns == 0)
        return rsp_err_set(err, RSP_EUNREACHABLE, "time scaling: no foot on the ground at s = %.6g", p->s);
    double edges[TS_MAX_EDGES][3];
    const int ne = support_edges((const double(*)[2])soles, ns, rho, edges);
    memcpy(R->edge, edges, sizeof edges[0] * (size_t)ne);
    R->ne = ne;
    return RSP_OK;
}

int ts_build_rows(rsp_time_scaling_t *ts, const rsp_ts_point_t *pts, int n, const rsp_ts_limits_t *L,
                  rsp_err_t *err)
{
    const rsp_model_t *m = ts->model;
    const double V = L->v_max * (1.0 - L->v_margin);
    const double rho = m->p.foot_radius - L->zmp_margin;
    ts->pts = pts;
    ts->n_build = n;
    memset(ts->still, 0, sizeof ts->still);
    ts->A = L->a_max * (1.0 - L->a_margin);
    ts->mu = L->mu * 0.92387953251128674; /* cos(pi / 8) */
    ts->g = m->p.gravity;
    ts->accel = isfinite(L->a_max);
    ts->balance = L->balance;
    ts->fric = isfinite(L->mu);
    ts->free_u = !ts->accel && !L->balance;
    ts->vel = V;
    ts->sd_max = L->sd_max;
    if (L->balance && !(rho > 0.0))
        return rsp_err_set(err, RSP_EINVAL, "time scaling: zmp_margin %g leaves no support inside the %g m soles",
                           L->zmp_margin, m->p.foot_radius);
    for (int i = 0; i < n; i++) {
        const rsp_ts_point_t *p = &pts[i];
        if (!finite_point(p))
            return rsp_err_set(err, RSP_EINVAL, "time scaling: grid point %d is not finite", i);
        if (i > 0 && !(p->s >= pts[i - 1].s))
            return rsp_err_set(err, RSP_EINVAL, "time scaling: s decreases at grid point %d (%.9g < %.9g)", i, p->s,
                               pts[i - 1].s);
        if (i > 1 && p->s == pts[i - 1].s && pts[i - 1].s == pts[i - 2].s)
            return rsp_err_set(err, RSP_EINVAL, "time scaling: three grid points at s = %.9g (a corner is two)",
                               p->s);
        ts->s[i] = p->s;
        ts->dq_next[i] = 0.0;
        if (i + 1 < n)
            for (int j = 0; j < RSP_NUM_JOINTS; j++)
                ts->dq_next[i] = ts_max(ts->dq_next[i], fabs(pts[i + 1].q[j] - p->q[j]));
        ts_point_rows_t *R = &ts->rows[i];
        R->ne = 0;
        R->brk = i + 1 < n && pts[i + 1].s == p->s;
        double dmax = 0.0;
        for (int j = 0; j < RSP_NUM_JOINTS; j++)
            dmax = ts_max(dmax, fabs(p->dq[j]));
        R->xvel = dmax > 0.0 ? (V / dmax) * (V / dmax) : INFINITY;
        R->xmax = fmin(fmin(R->xvel, L->sd_max * L->sd_max), TS_X_CAP);
        if (!L->balance)
            continue;
        double all[RSP_NUM_LIMBS][2];
        if (ts_point_sums(ts, p, &R->S, all))
            return rsp_err_set(err, RSP_EINVAL, "time scaling: the configuration at grid point %d is not valid", i);
        const int rc = point_support(pts, n, i, (const double(*)[2])all, rho, R, err);
        if (rc)
            return rc;
    }
    return RSP_OK;
}

static const char *kind_name(int k)
{
    switch (k) {
    case RSP_TS_BIND_ACCEL: return "joint acceleration";
    case RSP_TS_BIND_ZMP: return "ZMP in the support";
    case RSP_TS_BIND_FRICTION: return "friction";
    case RSP_TS_BIND_NORMAL: return "normal force";
    default: return "speed";
    }
}

int ts_unreachable(const rsp_time_scaling_t *ts, const rsp_ts_point_t *pts, int i, rsp_err_t *err)
{
    /* Name the rows that fail at rest (u = x = 0): usually the static ZMP
     * outside the support. */
    ts_row_t rows[TS_MAX_ROWS];
    const int m = ts_rows(ts, i, rows);
    int kind = 0;
    for (int k = 0; k < m && !kind; k++)
        if (rows[k].c < 0.0)
            kind = rows[k].kind;
    char feet[24] = "";
    for (int l = 0; l < RSP_NUM_LIMBS; l++)
        if (pts[i].stance & (1u << l)) {
            strcat(feet, " ");
            strcat(feet, rsp_limb_name((rsp_limb_t)l));
        }
    return rsp_err_set(err, RSP_EUNREACHABLE,
                       "time scaling: no admissible timing at grid point %d of %d (s = %.6g, feet down:%s)%s%s", i,
                       ts->n_build, pts[i].s, feet, kind ? "; violated at rest: " : "",
                       kind ? kind_name(kind) : "");
}

/* The kind of the first row of R active at (u, x), or 0. */
static int active(const rsp_time_scaling_t *ts, int i, double u, double x)
{
    ts_row_t rows[TS_MAX_ROWS];
    const int m = ts_rows(ts, i, rows);
    for (int k = 0; k < m; k++) {
        const ts_row_t *r = &rows[k];
        const double lhs = r->a * u + r->b * x, sc = fabs(r->a * u) + fabs(r->b * x) + fabs(r->c);
        if (lhs >= r->c - 1e-7 * sc)
            return r->kind;
    }
    return RSP_TS_BIND_NONE;
}

void ts_classify(rsp_time_scaling_t *ts, int n, int count[6])
{
    memset(count, 0, 6 * sizeof count[0]);
    for (int i = 0; i < n; i++) {
        const ts_point_rows_t *R = &ts->rows[i];
        int kind = RSP_TS_BIND_NONE;
        if (isfinite(R->xvel) && ts->x[i] >= R->xvel * (1.0 - 1e-6))
            kind = RSP_TS_BIND_SPEED;
        else if (!R->brk && i + 1 < n && !ts->free_u) {
            /* Either end of the interval that starts here. */
            kind = active(ts, i, ts->u[i], ts->x[i]);
            if (!kind)
                kind = active(ts, i + 1, ts->u[i], ts->x[i + 1]);
        }
        ts->bind[i] = kind;
        count[kind]++;
    }
}
