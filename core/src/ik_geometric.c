/* Geometric IK of the 6-DOF sub-chain, all eight families (Ha & Byl sec.
 * I.B, Fig. 3; model doc sec. 6).
 *
 * The link-6 pose fixes the wrist W = J7 - R6 b and the joint-6 axis y6; the
 * body fixes the shoulder S and the joint-1 axis x_A. The elbow E lies on the
 * circle where the spheres |E-S| = |E-W| = |a| meet (the paper's blue and red
 * spheres and magenta arc), E(phi) = c + rho (cos phi u + sin phi v).
 * Choice 1 (shoulder): y2 is a unit vector in span(y_A, z_A) with
 * (E-S).y2 = a_y: two solutions. Choice 2 (wrist): x4 is a unit vector in
 * span(x6, z6) with (W-E).x4 = a_x: two solutions. Choice 3 (elbow): the
 * blue and red links meet orthogonally, f(phi) = x2.y4 = 0, usually two roots
 * per (choice 1, choice 2) branch.
 *
 * Everything in f reduces to 2-D projections, so one evaluation of all four
 * branches (f and df/dphi, analytic) costs ~200 flops and two square roots.
 *
 * Root search (find_roots):
 *  - f is sampled on a uniform phi grid. The discriminants (h^2 - a_y^2 and
 *    k^2 - a_x^2) are clamped at 0 so f stays continuous; a root where a
 *    branch does not exist is rejected.
 *  - At a branch edge f behaves like g +- c sqrt(|phi - phi_edge|), so each
 *    edge is located (Newton on the smooth discriminant) and samples are
 *    clustered quadratically towards it; intervals close to an edge without
 *    crossing it are sampled four times finer.
 *  - A sign change is refined by safeguarded Newton (bisection fallback),
 *    stopped on a step below 1e-13 rad. Without a sign change, a cubic
 *    Hermite model (values and slopes) flags an interior minimum of |f| that
 *    may reach zero; it is minimised (golden section) to split a close root
 *    pair or accept a tangential (double) root.
 *  - Roots come in pairs along each closed branch loop, so an odd count, or
 *    a pose grazing a branch edge, triggers a search on a 4x finer grid.
 * Validated by test_ik (10 000 random poses against a multi-start numeric
 * solver, no miss) and a 100 000-pose stress run (2 misses, both clusters of
 * three roots within one sample interval at near-singular poses).
 *
 * Ideas for the speed target (5 us, now ~17 us): see the issue notes; the
 * product of the four branches times (h^2 k^2)^4 is a sqrt-free
 * trigonometric polynomial of degree 16 in phi. */
#include "rsp/rsp_ik.h"
#include "rsp/rsp_collision.h"

#include "model_internal.h"
#include "rsp_math.h"

#include <float.h>

#define GRID_N 48                 /* phi samples on the circle */
#define GRID_N_FINE (4 * GRID_N)  /* retry grid for odd counts / grazed edges */
#define NEAR_EDGE_REL 0.02        /* discriminant / its scale that counts as grazing */
#define TANGENT_TOL 1e-12         /* |f| accepted as a double root */
#define ROOT_TOL 1e-12            /* |f| target of the refinement */
#define DISC_TOL 1e-12            /* allowed negative discriminant (relative) */

/* Per-query constants of f(phi); see the header comment. */
typedef struct ik_setup {
    double S[3], W[3], w[3];
    double c[3], U[3], V[3];      /* circle centre and rho*u, rho*v */
    double yA[3], zA[3], xA[3];
    double x6[3], y6[3], z6[3];
    double P0[2], P1[2], P2[2];   /* d_A(phi) = P0 + cos P1 + sin P2 */
    double Q0[2], Q1[2], Q2[2];   /* e_6(phi) = Q0 - cos Q1 - sin Q2 */
    double wA[2], w6[2];          /* w projected on (y_A, z_A) and (x6, z6) */
    double C[4];                  /* C[i][j] = (x6,z6)_i . (y_A,z_A)_j */
    double de;                    /* d.e, constant on the circle */
    double ax, ay;                /* link_a = (ax, ay, 0) */
    double ell2, ax2;
} ik_setup_t;

typedef struct branch_eval {
    double f[4];                  /* index 2*s + wr */
    double df[4];                 /* df/dphi (only from eval_all_d) */
    double disc1, disc2;          /* h^2 - ay^2, k^2 - ax^2 (unclamped) */
} branch_eval_t;

/* f of all four branches at (cos phi, sin phi); with deriv, also df/dphi
 * (analytic; infinite slopes at the branch edges are reported as 0). */
static inline void eval_branches(const ik_setup_t *k, double cp, double sp, branch_eval_t *out,
                                 int deriv)
{
    const double dA0 = k->P0[0] + cp * k->P1[0] + sp * k->P2[0];
    const double dA1 = k->P0[1] + cp * k->P1[1] + sp * k->P2[1];
    const double e60 = k->Q0[0] - cp * k->Q1[0] - sp * k->Q2[0];
    const double e61 = k->Q0[1] - cp * k->Q1[1] - sp * k->Q2[1];
    const double h2 = dA0 * dA0 + dA1 * dA1;
    const double k2 = e60 * e60 + e61 * e61;
    out->disc1 = h2 - k->ell2;
    out->disc2 = k2 - k->ax2;
    if (deriv == 2 && (out->disc1 < 0.0 || out->disc2 < 0.0)) {
        /* Sampling only: no branch exists here, so f is never looked at
         * (about half the circle); only the discriminants matter. */
        memset(out->f, 0, sizeof out->f);
        memset(out->df, 0, sizeof out->df);
        return;
    }
    const double r1 = sqrt(out->disc1 > 0.0 ? out->disc1 : 0.0);
    const double r2 = sqrt(out->disc2 > 0.0 ? out->disc2 : 0.0);
    /* y2 = (ay d_A +- r1 perp(d_A)) / h^2 in (y_A, z_A); x4 = (ax e_6 +- r2 perp(e_6)) / k^2. */
    const double inv = 1.0 / (h2 * k2);
    const double ih2 = k2 * inv, ik2 = h2 * inv;
    const double ya0 = k->ay * dA0 * ih2, ya1 = k->ay * dA1 * ih2;
    const double yb0 = -r1 * dA1 * ih2, yb1 = r1 * dA0 * ih2;
    const double xa0 = k->ax * e60 * ik2, xa1 = k->ax * e61 * ik2;
    const double xb0 = -r2 * e61 * ik2, xb1 = r2 * e60 * ik2;
    const double eA0 = k->wA[0] - dA0, eA1 = k->wA[1] - dA1;
    const double d60 = k->w6[0] - e60, d61 = k->w6[1] - e61;
    double Dya0 = 0, Dya1 = 0, Dyb0 = 0, Dyb1 = 0, Dxa0 = 0, Dxa1 = 0, Dxb0 = 0, Dxb1 = 0;
    double DdA0 = 0, DdA1 = 0, De60 = 0, De61 = 0;
    if (deriv) {
        DdA0 = -sp * k->P1[0] + cp * k->P2[0];
        DdA1 = -sp * k->P1[1] + cp * k->P2[1];
        De60 = sp * k->Q1[0] - cp * k->Q2[0];
        De61 = sp * k->Q1[1] - cp * k->Q2[1];
        const double Dh2 = 2.0 * (dA0 * DdA0 + dA1 * DdA1);
        const double Dk2 = 2.0 * (e60 * De60 + e61 * De61);
        const double Dr1 = r1 > 0.0 ? 0.5 * Dh2 / r1 : 0.0;
        const double Dr2 = r2 > 0.0 ? 0.5 * Dk2 / r2 : 0.0;
        const double gh = Dh2 * ih2, gk = Dk2 * ik2; /* d log h^2, d log k^2 */
        Dya0 = k->ay * DdA0 * ih2 - ya0 * gh;
        Dya1 = k->ay * DdA1 * ih2 - ya1 * gh;
        Dyb0 = -(Dr1 * dA1 + r1 * DdA1) * ih2 - yb0 * gh;
        Dyb1 = (Dr1 * dA0 + r1 * DdA0) * ih2 - yb1 * gh;
        Dxa0 = k->ax * De60 * ik2 - xa0 * gk;
        Dxa1 = k->ax * De61 * ik2 - xa1 * gk;
        Dxb0 = -(Dr2 * e61 + r2 * De61) * ik2 - xb0 * gk;
        Dxb1 = (Dr2 * e60 + r2 * De60) * ik2 - xb1 * gk;
    }
    /* f is bilinear in the two branch signs (sg, sw):
     * f = K0 + sg K1 + sw K2 + sg sw K3, from
     * (d - ay y2).(e - ax x4) = d.e - ax x4.d - ay y2.e + ax ay x4.C y2. */
    const double axay = k->ax * k->ay;
    const double Cya0 = k->C[0] * ya0 + k->C[1] * ya1, Cya1 = k->C[2] * ya0 + k->C[3] * ya1;
    const double Cyb0 = k->C[0] * yb0 + k->C[1] * yb1, Cyb1 = k->C[2] * yb0 + k->C[3] * yb1;
    const double K0 = k->de - k->ax * (xa0 * d60 + xa1 * d61) - k->ay * (ya0 * eA0 + ya1 * eA1) +
                      axay * (xa0 * Cya0 + xa1 * Cya1);
    const double K1 = -k->ay * (yb0 * eA0 + yb1 * eA1) + axay * (xa0 * Cyb0 + xa1 * Cyb1);
    const double K2 = -k->ax * (xb0 * d60 + xb1 * d61) + axay * (xb0 * Cya0 + xb1 * Cya1);
    const double K3 = axay * (xb0 * Cyb0 + xb1 * Cyb1);
    out->f[0] = K0 + K1 + K2 + K3;
    out->f[1] = K0 + K1 - K2 - K3;
    out->f[2] = K0 - K1 + K2 - K3;
    out->f[3] = K0 - K1 - K2 + K3;
    if (deriv) {
        const double CDa0 = k->C[0] * Dya0 + k->C[1] * Dya1, CDa1 = k->C[2] * Dya0 + k->C[3] * Dya1;
        const double CDb0 = k->C[0] * Dyb0 + k->C[1] * Dyb1, CDb1 = k->C[2] * Dyb0 + k->C[3] * Dyb1;
        /* d(d6) = -d(e6), d(eA) = -d(dA) */
        const double L0 = -k->ax * (Dxa0 * d60 + Dxa1 * d61 - xa0 * De60 - xa1 * De61) -
                          k->ay * (Dya0 * eA0 + Dya1 * eA1 - ya0 * DdA0 - ya1 * DdA1) +
                          axay * (Dxa0 * Cya0 + Dxa1 * Cya1 + xa0 * CDa0 + xa1 * CDa1);
        const double L1 = -k->ay * (Dyb0 * eA0 + Dyb1 * eA1 - yb0 * DdA0 - yb1 * DdA1) +
                          axay * (Dxa0 * Cyb0 + Dxa1 * Cyb1 + xa0 * CDb0 + xa1 * CDb1);
        const double L2 = -k->ax * (Dxb0 * d60 + Dxb1 * d61 - xb0 * De60 - xb1 * De61) +
                          axay * (Dxb0 * Cya0 + Dxb1 * Cya1 + xb0 * CDa0 + xb1 * CDa1);
        const double L3 = axay * (Dxb0 * Cyb0 + Dxb1 * Cyb1 + xb0 * CDb0 + xb1 * CDb1);
        out->df[0] = L0 + L1 + L2 + L3;
        out->df[1] = L0 + L1 - L2 - L3;
        out->df[2] = L0 - L1 + L2 - L3;
        out->df[3] = L0 - L1 - L2 + L3;
    }
}

static void eval_all(const ik_setup_t *k, double cp, double sp, branch_eval_t *out)
{
    eval_branches(k, cp, sp, out, 0);
}

static void eval_all_d(const ik_setup_t *k, double cp, double sp, branch_eval_t *out)
{
    eval_branches(k, cp, sp, out, 1);
}

/* eval_all_d for grid samples: skips f where a branch does not exist. */
static void eval_sample(const ik_setup_t *k, double cp, double sp, branch_eval_t *out)
{
    eval_branches(k, cp, sp, out, 2);
}

static double eval_one(const ik_setup_t *k, double phi, int b, double *disc1, double *disc2)
{
    branch_eval_t e;
    eval_all(k, cos(phi), sin(phi), &e);
    if (disc1)
        *disc1 = e.disc1;
    if (disc2)
        *disc2 = e.disc2;
    return e.f[b];
}

/* Root of branch br in the bracket [a, b] (fa, fb of opposite sign):
 * Newton with the analytic slope, falling back to bisection whenever the
 * step leaves the bracket or stalls (near a branch edge the slope diverges). */
static double refine_root(const ik_setup_t *k, int br, double a, double fa, double b, double fb,
                          branch_eval_t *at)
{
    double x = a - fa * (b - a) / (fb - fa); /* secant start */
    double dx_old = fabs(b - a), dx = dx_old, xe = x;
    for (int it = 0; it < 100; it++) {
        eval_all_d(k, cos(x), sin(x), at);
        xe = x;
        const double fx = at->f[br], dfx = at->df[br];
        /* Converged when f is tiny AND the Newton step it implies is below
         * 1e-13 rad: near a close root pair the slope is small and |f| alone
         * would leave phi (and the joints) visibly off. */
        if (fabs(fx) <= ROOT_TOL && fabs(fx) <= 1e-13 * fabs(dfx))
            break;
        if (fx == 0.0)
            break;
        if ((fx > 0.0) == (fa > 0.0)) {
            a = x;
            fa = fx;
        } else {
            b = x;
        }
        const double xn = x - fx / dfx;
        if (!(dfx != 0.0) || !(xn > fmin(a, b) && xn < fmax(a, b)) ||
            fabs(2.0 * fx) > fabs(dx_old * dfx)) {
            dx_old = dx;
            dx = 0.5 * (b - a);
            x = 0.5 * (a + b);
        } else {
            dx_old = dx;
            dx = xn - x;
            x = xn;
        }
        if (fabs(dx) < 1e-12 || fabs(b - a) < 1e-13) {
            eval_all_d(k, cos(x), sin(x), at); /* return the evaluation of x itself */
            return x;
        }
    }
    return xe;
}

/* Golden-section minimisation of sg*f on [a, b], where |f| may dip to zero
 * between samples (close root pair or tangential root). Stops as soon as
 * sg*f turns negative. Returns the argmin and sg*f there. */
static double minimise(const ik_setup_t *k, int br, double sg, double a, double b, double *fmin_out)
{
    const double gr = 0.6180339887498949;
    double x1 = b - gr * (b - a), x2 = a + gr * (b - a);
    double f1 = sg * eval_one(k, x1, br, NULL, NULL), f2 = sg * eval_one(k, x2, br, NULL, NULL);
    for (int it = 0; it < 80 && (b - a) > 1e-10; it++) {
        if (f1 < 0.0 || f2 < 0.0)
            break;
        if (f1 < f2) {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - gr * (b - a);
            f1 = sg * eval_one(k, x1, br, NULL, NULL);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + gr * (b - a);
            f2 = sg * eval_one(k, x2, br, NULL, NULL);
        }
    }
    *fmin_out = (f1 < f2) ? f1 : f2;
    return (f1 < f2) ? x1 : x2;
}

static int setup(const rsp_model_t *m, const rsp_foot_pose_t *pose, ik_setup_t *k)
{
    const rsp_model_params_t *p = &m->p;
    double R6[9], t[3];
    rsp_link6_rotation(pose->yaw, pose->pitch, pose->roll, R6);
    m3_col(k->x6, R6, 0);
    m3_col(k->y6, R6, 1);
    m3_col(k->z6, R6, 2);
    m3_vmul(t, R6, p->link_b);
    v3_sub(k->W, pose->j7, t);
    v3_copy(k->S, m->base_origin[RSP_LIMB_FR]);
    m3_col(k->xA, m->base_R[RSP_LIMB_FR], 0);
    m3_col(k->yA, m->base_R[RSP_LIMB_FR], 1);
    m3_col(k->zA, m->base_R[RSP_LIMB_FR], 2);
    k->ax = p->link_a[0];
    k->ay = p->link_a[1];
    k->ax2 = k->ax * k->ax;
    k->ell2 = k->ay * k->ay;
    const double r2 = k->ax2 + k->ell2;
    v3_sub(k->w, k->W, k->S);
    const double D2 = v3_dot(k->w, k->w), D = sqrt(D2);
    if (!(D > 1e-9) || D2 > 4.0 * r2)
        return 0;
    const double rho = sqrt(r2 - 0.25 * D2);
    double wh[3], ax[3] = {1, 0, 0}, u[3], v[3];
    v3_scale(wh, k->w, 1.0 / D);
    /* Any unit u perpendicular to w parameterises the circle; take the
     * coordinate axis least aligned with w for conditioning. */
    const double aw[3] = {fabs(wh[0]), fabs(wh[1]), fabs(wh[2])};
    ax[0] = 0;
    ax[(aw[0] <= aw[1] && aw[0] <= aw[2]) ? 0 : (aw[1] <= aw[2] ? 1 : 2)] = 1;
    v3_cross(u, wh, ax);
    v3_scale(u, u, 1.0 / v3_norm(u));
    v3_cross(v, wh, u);
    v3_axpy(k->c, k->S, 0.5, k->w);
    v3_scale(k->U, u, rho);
    v3_scale(k->V, v, rho);
    double h0[3];
    v3_scale(h0, k->w, 0.5);
    /* d = h0 + cos U + sin V; e = w - d = h0 - cos U - sin V. */
    k->P0[0] = v3_dot(h0, k->yA);
    k->P0[1] = v3_dot(h0, k->zA);
    k->P1[0] = v3_dot(k->U, k->yA);
    k->P1[1] = v3_dot(k->U, k->zA);
    k->P2[0] = v3_dot(k->V, k->yA);
    k->P2[1] = v3_dot(k->V, k->zA);
    k->Q0[0] = v3_dot(h0, k->x6);
    k->Q0[1] = v3_dot(h0, k->z6);
    k->Q1[0] = v3_dot(k->U, k->x6);
    k->Q1[1] = v3_dot(k->U, k->z6);
    k->Q2[0] = v3_dot(k->V, k->x6);
    k->Q2[1] = v3_dot(k->V, k->z6);
    k->wA[0] = v3_dot(k->w, k->yA);
    k->wA[1] = v3_dot(k->w, k->zA);
    k->w6[0] = v3_dot(k->w, k->x6);
    k->w6[1] = v3_dot(k->w, k->z6);
    k->C[0] = v3_dot(k->x6, k->yA);
    k->C[1] = v3_dot(k->x6, k->zA);
    k->C[2] = v3_dot(k->z6, k->yA);
    k->C[3] = v3_dot(k->z6, k->zA);
    k->de = 0.5 * D2 - r2;
    return 1;
}

/* Joint angles of the FR chain for elbow parameter phi on branch br. */
static void joints_at(const ik_setup_t *k, double phi, int br, double q[6])
{
    const int s = br >> 1, wr = br & 1;
    const double cp = cos(phi), sp = sin(phi);
    double d[3], e[3], y2[3], x2[3], x4[3], y4[3], t[3];
    for (int i = 0; i < 3; i++) {
        d[i] = 0.5 * k->w[i] + cp * k->U[i] + sp * k->V[i];
        e[i] = k->w[i] - d[i];
    }
    const double dA0 = v3_dot(d, k->yA), dA1 = v3_dot(d, k->zA);
    const double e60 = v3_dot(e, k->x6), e61 = v3_dot(e, k->z6);
    const double h2 = dA0 * dA0 + dA1 * dA1, k2 = e60 * e60 + e61 * e61;
    const double r1 = sqrt(fmax(h2 - k->ell2, 0.0)), r2 = sqrt(fmax(k2 - k->ax2, 0.0));
    const double sg = s ? -1.0 : 1.0, sw = wr ? -1.0 : 1.0;
    const double y2a = (k->ay * dA0 - sg * r1 * dA1) / h2, y2b = (k->ay * dA1 + sg * r1 * dA0) / h2;
    const double x4a = (k->ax * e60 - sw * r2 * e61) / k2, x4b = (k->ax * e61 + sw * r2 * e60) / k2;
    for (int i = 0; i < 3; i++) {
        y2[i] = y2a * k->yA[i] + y2b * k->zA[i];
        x4[i] = x4a * k->x6[i] + x4b * k->z6[i];
    }
    /* x2 = (d - ay y2) / ax, y4 = (e - ax x4) / ay; renormalise against rounding. */
    v3_axpy(x2, d, -k->ay, y2);
    v3_scale(x2, x2, 1.0 / v3_norm(x2));
    v3_axpy(y4, e, -k->ax, x4);
    v3_scale(y4, y4, (k->ay < 0.0 ? -1.0 : 1.0) / v3_norm(y4));
    q[0] = atan2(y2b, y2a);
    /* y2 = cos q1 y_A + sin q1 z_A, so (y2a, y2b) normalised are cos/sin of q1. */
    const double n2 = 1.0 / sqrt(y2a * y2a + y2b * y2b);
    const double c1 = y2a * n2, s1 = y2b * n2;
    double z1[3];
    for (int i = 0; i < 3; i++)
        z1[i] = -s1 * k->yA[i] + c1 * k->zA[i];
    q[1] = atan2(v3_dot(x2, z1), v3_dot(x2, k->xA));       /* x2 = c2 x1 + s2 z1 */
    double z2[3];
    v3_cross(z2, x2, y2);
    q[2] = atan2(v3_dot(y4, z2), v3_dot(y4, y2));           /* y3 = c3 y2 + s3 z2 */
    double z3[3];
    v3_cross(z3, x2, y4);
    q[3] = atan2(v3_dot(x4, z3), v3_dot(x4, x2));           /* x4 = c4 x3 + s4 z3 */
    double z4[3];
    v3_cross(z4, x4, y4);
    q[4] = atan2(v3_dot(k->y6, z4), v3_dot(k->y6, y4));     /* y5 = c5 y4 + s5 z4 */
    v3_cross(t, x4, k->y6);
    q[5] = atan2(v3_dot(k->x6, t), v3_dot(k->x6, x4));      /* x6 = c6 x5 + s6 z5 */
}

/* Family of an FR solution on branch br with elbow slope df at its root. */
static int family_of(int br, double df)
{
    const int bs = br >> 1, bw = br & 1, be = df < 0.0;
    return 1 + 4 * bs + 2 * be + bw;
}

int rsp_ik_family(const rsp_model_t *model, rsp_limb_t limb, const double q[RSP_LIMB_JOINTS])
{
    double qf[RSP_LIMB_JOINTS];
    rsp_mirror_joints(limb, q, qf); /* FR equivalent (the map is an involution) */
    rsp_limb_frames_t f;
    rsp_limb_fk(model, RSP_LIMB_FR, qf, &f);
    rsp_foot_pose_t pose;
    v3_copy(pose.j7, f.j7);
    rsp_link6_angles(f.R[5], &pose.yaw, &pose.pitch, &pose.roll);
    ik_setup_t k;
    if (!setup(model, &pose, &k))
        return 0; /* degenerate circle: no family */
    double d[3], y2[3], x4[3];
    v3_sub(d, f.elbow, k.S);
    m3_col(y2, f.R[1], 1);
    m3_col(x4, f.R[3], 0);
    const double dA0 = v3_dot(d, k.yA), dA1 = v3_dot(d, k.zA);
    double e[3];
    v3_sub(e, k.W, f.elbow);
    const double e60 = v3_dot(e, k.x6), e61 = v3_dot(e, k.z6);
    /* Branch signs: the component of y2 along perp(d_A) is +-r1, of x4 along perp(e_6) is +-r2. */
    const int bs = (-v3_dot(y2, k.yA) * dA1 + v3_dot(y2, k.zA) * dA0) < 0.0;
    const int bw = (-v3_dot(x4, k.x6) * e61 + v3_dot(x4, k.z6) * e60) < 0.0;
    double c[3];
    v3_sub(c, f.elbow, k.c);
    const double phi = atan2(v3_dot(c, k.V), v3_dot(c, k.U));
    branch_eval_t ev;
    eval_all_d(&k, cos(phi), sin(phi), &ev);
    return family_of(2 * bs + bw, ev.df[2 * bs + bw]);
}

int rsp_within_limits(const rsp_model_t *model, const double q[RSP_LIMB_JOINTS])
{
    for (int j = 0; j < RSP_LIMB_JOINTS; j++)
        if (!(q[j] >= model->p.q_min[j] && q[j] <= model->p.q_max[j]))
            return 0;
    return 1;
}

typedef struct root_list {
    int n;
    double phi[RSP_IK_MAX_SOLUTIONS];
    int branch[RSP_IK_MAX_SOLUTIONS];
    double slope[RSP_IK_MAX_SOLUTIONS]; /* df/dphi at the root: the elbow bit */
} root_list_t;

/* Record a root; `ev` is the evaluation at phi if the caller has it. */
static void add_root(const ik_setup_t *k, root_list_t *rl, double phi, int br, const branch_eval_t *ev)
{
    branch_eval_t own;
    if (!ev) {
        eval_all_d(k, cos(phi), sin(phi), &own);
        ev = &own;
    }
    /* A root where a branch does not exist (clamped discriminant) is no solution. */
    if (ev->disc1 < -DISC_TOL * k->ell2 || ev->disc2 < -DISC_TOL * k->ax2)
        return;
    phi = remainder(phi, 2.0 * M_PI);
    for (int i = 0; i < rl->n; i++)
        if (rl->branch[i] == br && fabs(remainder(rl->phi[i] - phi, 2.0 * M_PI)) < 1e-9)
            return;
    if (rl->n < RSP_IK_MAX_SOLUTIONS) {
        rl->phi[rl->n] = phi;
        rl->branch[rl->n] = br;
        rl->slope[rl->n] = ev->df[br];
        rl->n++;
    }
}

/* Zero of a discriminant between two grid points: disc1 = |d_A|^2 - ay^2 or
 * disc2 = |e_6|^2 - ax^2, smooth trigonometric quadratics in phi, by Newton
 * safeguarded with bisection. which: 1 = disc1, 2 = disc2. */
static double find_edge(const ik_setup_t *k, int which, double a, double da, double b, double db)
{
    (void)db;
    const double *P0 = which == 1 ? k->P0 : k->Q0, *P1 = which == 1 ? k->P1 : k->Q1;
    const double *P2 = which == 1 ? k->P2 : k->Q2;
    const double sgn = which == 1 ? 1.0 : -1.0, lim = which == 1 ? k->ell2 : k->ax2;
    double x = 0.5 * (a + b);
    for (int it = 0; it < 60; it++) {
        const double c = cos(x), s = sin(x);
        const double v0 = P0[0] + sgn * (c * P1[0] + s * P2[0]);
        const double v1 = P0[1] + sgn * (c * P1[1] + s * P2[1]);
        const double g = v0 * v0 + v1 * v1 - lim;
        const double dg = 2.0 * sgn * (v0 * (-s * P1[0] + c * P2[0]) + v1 * (-s * P1[1] + c * P2[1]));
        if (g == 0.0)
            return x;
        if ((g > 0.0) == (da > 0.0))
            a = x;
        else
            b = x;
        double xn = x - g / dg;
        if (!(dg != 0.0) || !(xn > fmin(a, b) && xn < fmax(a, b)))
            xn = 0.5 * (a + b);
        if (fabs(xn - x) < 1e-14 || fabs(b - a) < 1e-14)
            return xn;
        x = xn;
    }
    return x;
}

/* A point of the refined phi grid: the regular samples plus every branch
 * edge (where a discriminant crosses zero) located between them. */
typedef struct grid_pt {
    double phi;
    branch_eval_t ev;
    int edge; /* 1: disc1 = 0 here, 2: disc2 = 0 here */
    /* Per-branch bit masks (bit br): f > 0, f == 0, |f| decreasing, |f|
     * increasing with phi. They let the scan skip, four branches at a time,
     * the intervals with no sign change and no interior minimum of |f|. */
    unsigned char pos, zero, dec, inc;
} grid_pt_t;

/* Bound on the refined grid: the regular samples; branch edges (disc1 and
 * disc2 are trigonometric quadratics, so at most 4 + 4 edges) with 7 points
 * each; and at most 3 subdivision points per regular interval. About 80 KB
 * of stack per search. */
#define MAX_PTS (GRID_N_FINE + 8 * 7 + 3 * GRID_N_FINE)

static int valid_at(const grid_pt_t *p)
{
    const int ok1 = p->edge == 1 || p->ev.disc1 >= 0.0;
    const int ok2 = p->edge == 2 || p->ev.disc2 >= 0.0;
    return ok1 && ok2;
}

/* Returns the smallest relative discriminant seen on the regular grid (how
 * close the pose passes to a branch edge without crossing it). */
static double find_roots(const ik_setup_t *k, root_list_t *rl, int grid_n)
{
    double min_rel = INFINITY;
    double rel1[GRID_N_FINE], rel2[GRID_N_FINE];
    grid_pt_t pts[MAX_PTS];
    int n = 0;
    const double h = 2.0 * M_PI / grid_n;
    /* cos/sin of the grid by exact rotation steps (no table, no global state,
     * so the solver is reentrant); rounding drift is far below what the
     * bracketing needs, and the refinement evaluates phi exactly. */
    const double ch = cos(h), sh = sin(h);
    double cp = 1.0, sp = 0.0;
    branch_eval_t first = {{0}, {0}, 0, 0}, prev = {{0}, {0}, 0, 0};
    for (int i = 0; i <= grid_n; i++) {
        branch_eval_t ev;
        if (i < grid_n)
            eval_sample(k, cp, sp, &ev);
        else
            ev = first;
        if (i == 0)
            first = ev;
        if (i > 0) {
            /* Insert branch edges inside (phi_{i-1}, phi_i), plus points
             * clustered quadratically towards each edge: there f behaves
             * like g +- c sqrt(|phi - phi_edge|), whose curvature diverges,
             * so close roots hide next to edges. */
            const double a = h * (i - 1), b = h * i;
            double ins[2 + 2 * 2 * 3];
            int ins_edge[2 + 2 * 2 * 3], ni = 0;
            for (int which = 1; which <= 2; which++) {
                const double da = which == 1 ? prev.disc1 : prev.disc2;
                const double db = which == 1 ? ev.disc1 : ev.disc2;
                if ((da >= 0.0) == (db >= 0.0))
                    continue;
                const double e = find_edge(k, which, a, da, b, db);
                ins[ni] = e;
                ins_edge[ni++] = which;
                /* tau^2 for tau = 0.1, 0.3, 0.6 */
                static const double tau2[3] = {0.01, 0.09, 0.36};
                for (int j = 0; j < 3; j++) {
                    ins[ni] = e - (e - a) * tau2[j];
                    ins_edge[ni++] = 0;
                    ins[ni] = e + (b - e) * tau2[j];
                    ins_edge[ni++] = 0;
                }
            }
            /* Close to a branch edge without crossing it the curvature is
             * large as well: sample such intervals four times finer. */
            if (ni == 0) {
                const double m1 = fmin(prev.disc1, ev.disc1) / k->ell2;
                const double m2 = fmin(prev.disc2, ev.disc2) / k->ax2;
                /* Only where every branch exists (both discriminants
                 * positive at both ends); elsewhere there is nothing to find. */
                if (m1 > 0.0 && m2 > 0.0 && fmin(m1, m2) < 0.1)
                    for (int j = 1; j < 4; j++) {
                        ins[ni] = a + 0.25 * j * (b - a);
                        ins_edge[ni++] = 0;
                    }
            }
            for (int x = 1; x < ni; x++) /* insertion sort, ni <= 14 */
                for (int y = x; y > 0 && ins[y] < ins[y - 1]; y--) {
                    const double t = ins[y];
                    ins[y] = ins[y - 1];
                    ins[y - 1] = t;
                    const int te = ins_edge[y];
                    ins_edge[y] = ins_edge[y - 1];
                    ins_edge[y - 1] = te;
                }
            for (int x = 0; x < ni; x++) {
                if (!(ins[x] > a && ins[x] < b) || (x > 0 && ins[x] == ins[x - 1]))
                    continue;
                if (n >= MAX_PTS - (grid_n - i) - 1)
                    break; /* cannot happen by the bound above; never overflow */
                pts[n].phi = ins[x];
                /* An edge point counts as valid with its discriminant at 0
                 * (it may round below), so it always gets f. */
                if (ins_edge[x])
                    eval_all_d(k, cos(ins[x]), sin(ins[x]), &pts[n].ev);
                else
                    eval_sample(k, cos(ins[x]), sin(ins[x]), &pts[n].ev);
                pts[n].edge = ins_edge[x];
                n++;
            }
        }
        if (i == grid_n)
            break;
        rel1[i] = ev.disc1 / k->ell2;
        rel2[i] = ev.disc2 / k->ax2;
        pts[n].phi = h * i;
        pts[n].ev = ev;
        pts[n].edge = 0;
        n++;
        prev = ev;
        const double cn = cp * ch - sp * sh;
        sp = sp * ch + cp * sh;
        cp = cn;
    }
    /* Grazing: a positive local minimum of a discriminant on the regular grid
     * (the pose passes close to a branch edge without crossing it). */
    for (int i = 0; i < grid_n; i++) {
        const int im = (i + grid_n - 1) % grid_n, ip = (i + 1) % grid_n;
        if (rel1[i] > 0.0 && rel1[i] <= rel1[im] && rel1[i] <= rel1[ip] && rel1[im] > 0.0 && rel1[ip] > 0.0)
            min_rel = fmin(min_rel, rel1[i]);
        if (rel2[i] > 0.0 && rel2[i] <= rel2[im] && rel2[i] <= rel2[ip] && rel2[im] > 0.0 && rel2[ip] > 0.0)
            min_rel = fmin(min_rel, rel2[i]);
    }
    for (int i = 0; i < n; i++) {
        grid_pt_t *p = &pts[i];
        p->pos = p->zero = p->dec = p->inc = 0;
        for (int br = 0; br < 4; br++) {
            const double f = p->ev.f[br], fd = f * p->ev.df[br];
            p->pos |= (unsigned char)((f > 0.0) << br);
            p->zero |= (unsigned char)((f == 0.0) << br);
            p->dec |= (unsigned char)((fd < 0.0) << br);
            p->inc |= (unsigned char)((fd > 0.0) << br);
        }
    }
    for (int i = 0; i < n; i++) {
        const grid_pt_t *pa = &pts[i], *pb = &pts[(i + 1) % n];
        if (!valid_at(pa))
            continue; /* validity is the same for the four branches */
        const int vb = valid_at(pb);
        /* Between two regular points only a zero at a, a sign change or an
         * interior minimum of |f| (decreasing at a, increasing at b) can
         * hold a root; the per-branch tests below are exactly these. */
        unsigned todo = 0xF;
        if (vb && !pa->edge && !pb->edge)
            todo = (unsigned)(pa->zero | (pa->pos ^ pb->pos) | (pa->dec & pb->inc));
        for (int br = 0; br < 4; br++) {
            if (!((todo >> br) & 1u))
                continue;
            const double fa = pa->ev.f[br];
            if (fa == 0.0 || (pa->edge && fabs(fa) <= TANGENT_TOL)) {
                add_root(k, rl, pa->phi, br, &pa->ev);
                continue;
            }
            if (!vb)
                continue;
            const double fb = pb->ev.f[br];
            double b = pb->phi;
            if (b <= pa->phi)
                b += 2.0 * M_PI;
            if ((fa > 0.0) != (fb > 0.0)) {
                if (fb != 0.0) {
                    branch_eval_t at;
                    const double r = refine_root(k, br, pa->phi, fa, b, fb, &at);
                    add_root(k, rl, r, br, &at);
                }
                continue;
            }
            /* No sign change: look for an interior minimum of |f| that could
             * touch or cross zero (a close root pair or a tangential root). */
            const double sg = fa > 0.0 ? 1.0 : -1.0, len = b - pa->phi;
            int suspect;
            if (pa->edge || pb->edge) {
                /* The slope diverges at a branch edge, so no Hermite model:
                 * suspect when the edge value is small or the straight line
                 * from the regular end reaches zero inside the interval. */
                const grid_pt_t *reg = pa->edge ? pb : pa, *edg = pa->edge ? pa : pb;
                const double fr = reg->ev.f[br], dr = reg->ev.df[br] * (pa->edge ? -1.0 : 1.0);
                suspect = (pa->edge && pb->edge) || fabs(edg->ev.f[br]) < 0.1 * fabs(fr) ||
                          (sg * dr < 0.0 && fabs(fr) < fabs(dr) * len);
            } else {
                const double da = pa->ev.df[br] * len, db = pb->ev.df[br] * len;
                if (!(sg * da < 0.0 && sg * db > 0.0))
                    continue; /* |f| has no interior minimum */
                /* Cubic Hermite model of f on the interval predicts the minimum. */
                double hmin = fmin(fabs(fa), fabs(fb));
                for (int j = 1; j < 16; j++) {
                    const double t = j / 16.0, t2 = t * t, t3 = t2 * t;
                    const double v = (2 * t3 - 3 * t2 + 1) * fa + (t3 - 2 * t2 + t) * da +
                                     (-2 * t3 + 3 * t2) * fb + (t3 - t2) * db;
                    hmin = fmin(hmin, sg * v);
                }
                suspect = hmin < 0.5 * fmin(fabs(fa), fabs(fb)) ||
                          fmin(fabs(fa), fabs(fb)) < 0.01 * fmax(fabs(fa), fabs(fb));
            }
            if (!suspect)
                continue;
            double fmn;
            const double xm = minimise(k, br, sg, pa->phi, b, &fmn);
            if (fmn < 0.0) {
                const double fxm = sg * fmn;
                branch_eval_t at;
                double r = refine_root(k, br, pa->phi, fa, xm, fxm, &at);
                add_root(k, rl, r, br, &at);
                r = refine_root(k, br, xm, fxm, b, fb, &at);
                add_root(k, rl, r, br, &at);
            } else if (fmn < TANGENT_TOL) {
                add_root(k, rl, xm, br, NULL);
            }
        }
    }
    return min_rel;
}

int rsp_ik_solve_raw(const rsp_model_t *model, rsp_limb_t limb, const rsp_foot_pose_t *pose,
                     double foot_yaw, rsp_ik_result_t *out)
{
    out->count = 0;
    if (!model || !pose || (unsigned)limb >= RSP_NUM_LIMBS)
        return RSP_EINVAL;
    if (!isfinite(pose->j7[0]) || !isfinite(pose->j7[1]) || !isfinite(pose->j7[2]) ||
        !isfinite(pose->yaw) || !isfinite(pose->pitch) || !isfinite(pose->roll) ||
        isinf(foot_yaw))
        return RSP_EINVAL;
    rsp_foot_pose_t pf;
    rsp_mirror_pose(limb, pose, &pf); /* the mirror maps are involutions */
    ik_setup_t k;
    if (!setup(model, &pf, &k))
        return RSP_OK;
    root_list_t rl = {0};
    const double min_rel = find_roots(&k, &rl, GRID_N);
    /* Along each closed branch loop the roots of f come in pairs (the two
     * branches of a pair meet at the edges), so an odd total means a root
     * was missed between samples; a pose that grazes a branch edge can hide
     * a whole pair. Either way, search again on a four times finer grid. */
    if ((rl.n & 1) || min_rel < NEAR_EDGE_REL) {
        root_list_t fine = {0};
        find_roots(&k, &fine, GRID_N_FINE);
        if (fine.n > rl.n)
            rl = fine;
    }
    const double q7 = isnan(foot_yaw) ? 0.0 : wrap_pi(pf.yaw - rsp_mirror_yaw(limb, foot_yaw));
    for (int i = 0; i < rl.n; i++) {
        double qf[RSP_LIMB_JOINTS];
        joints_at(&k, rl.phi[i], rl.branch[i], qf);
        qf[6] = q7;
        rsp_ik_solution_t *s = &out->sol[out->count++];
        rsp_mirror_joints(limb, qf, s->q);
        s->family = family_of(rl.branch[i], rl.slope[i]);
        s->elbow_phi = rl.phi[i];
        s->within_limits = -1;
        s->collision_free = -1;
    }
    return RSP_OK;
}

int rsp_ik_solve(const rsp_model_t *model, rsp_limb_t limb, const rsp_foot_pose_t *pose,
                 double foot_yaw, rsp_ik_result_t *out)
{
    int rc = rsp_ik_solve_raw(model, limb, pose, foot_yaw, out);
    if (rc)
        return rc;
    for (int i = 0; i < out->count; i++) {
        rsp_ik_solution_t *s = &out->sol[i];
        s->within_limits = rsp_within_limits(model, s->q);
        s->collision_free = rsp_limb_collision_free(model, limb, s->q, 0.0);
    }
    return RSP_OK;
}
