/* Root search of the geometric IK on the elbow circle; the method is
 * described in the header comment of ik_geometric.c. */
#include "ik_branch_eval.h"

#include <emmintrin.h>
#include <float.h>
#include <stdint.h>
#include <string.h>

#define GRID_N 48                 /* phi samples on the circle */
#define GRID_N_FINE (4 * GRID_N)  /* retry grid for odd counts / grazed edges */
#define NEAR_EDGE_REL 0.02        /* discriminant / its scale that counts as grazing */
#define TANGENT_TOL 1e-12         /* |f| accepted as a double root */
#define ROOT_TOL 1e-12            /* |f| target of the refinement */
#define DISC_TOL 1e-12            /* allowed negative discriminant (relative) */

/* Bound on the refined grid: the regular samples; branch edges (disc1 and
 * disc2 are trigonometric quadratics, so at most 4 + 4 edges) with 7 points
 * each (an edge tested in t first takes 1, then 3 more if clustered); and at
 * most 3 subdivision points per regular interval. */
#define MAX_PTS (GRID_N_FINE + 8 * 7 + 3 * GRID_N_FINE)
#define MAX_JOBS 32               /* root refinements run side by side */
#define NEAR_REL 0.1              /* relative discriminant counted as small (r stiff) */
#define EDGE_FAR 4.0              /* edge distance, in intervals, at which r is not stiff */
#define EDGE_BIG 1.0              /* relative discriminant at which r is never stiff */
#define EDGE_MID 1.0              /* edge distance below which the subdivision is 4x, not 2x */

enum { KIND_PLAIN = 0, KIND_T_EDGE = 1 };

static inline double min_d(double a, double b) { return a < b ? a : b; }
static inline double max_d(double a, double b) { return a > b ? a : b; }

/* Bit sets over the regular samples or intervals (bit i: sample i, or the
 * interval from it to the next), so the per-interval classification and the
 * scan visit only the few intervals that need work. */
#define MASK_WORDS ((GRID_N_FINE + 63) / 64)
typedef struct mask {
    uint64_t w[MASK_WORDS];
} mask_t;

/* The refined phi grid: the regular samples at [0, grid_n), then every
 * branch edge located between them and the points clustered around it;
 * the points inserted into regular interval i (bit i of has_ins) are
 * ins_lo[i] .. ins_lo[i] + ins_n[i] - 1, in phi order. */
typedef struct samples {
    double phi[MAX_PTS], c[MAX_PTS], s[MAX_PTS];
    double d1[MAX_PTS], d2[MAX_PTS];
    double f[4][MAX_PTS], df[4][MAX_PTS];
    /* Per-branch bit masks (see ik_eval_out_t): they let the scan skip,
     * four branches at a time, the intervals with no sign change and no
     * interior minimum of |f|. */
    int64_t bits[MAX_PTS];
    unsigned char edge[MAX_PTS]; /* 1: disc1 = 0 here, 2: disc2 = 0 here */
    /* KIND_T_EDGE: the interval starting here has one end at an edge whose
     * t-slope is known and no clustered samples yet (search_tedge). */
    unsigned char kind[MAX_PTS];
    short ins_lo[GRID_N_FINE];
    unsigned char ins_n[GRID_N_FINE];
    mask_t has_ins;
    mask_t scan;   /* intervals to scan: a valid start and work, or inserted points */
    int n; /* samples in use */
} samples_t;

/* A point with known cos/sin; evaluations nearby rotate from it. */
typedef struct base {
    double phi, c, s;
} base_t;

/* A root in the making: either known (state DONE, phi = x) or a bracket
 * [a, b] of branch br (fa, fb of opposite sign) being refined by Newton with
 * the analytic slope, falling back to bisection whenever the step leaves
 * the bracket or stalls (near a branch edge the slope diverges). A bracket
 * with one end at a branch edge e (tn set) takes Newton steps in
 * t = sqrt|phi - e|, where f is smooth. All jobs of a search advance
 * together, so their evaluations share vector steps. */
enum { JOB_DONE, JOB_NEWTON, JOB_FINAL };
typedef struct job {
    base_t o;
    double a, fa, b, x, xe, dx, dx_old;
    double xp, dfp; /* previous evaluated point and slope (curvature estimate) */
    double c, s;  /* cos, sin of x at the last evaluation */
    /* Of the last evaluation, what add_root needs: the slope of branch br
     * (the elbow bit) and the discriminants (the branch check). Only these,
     * not the whole ik_eval_t: the copies cost more than the job logic. */
    double dfr, disc1, disc2;
    double e;     /* the branch edge of a t-Newton job */
    int br, state, it, tn;
} job_t;

typedef struct jobs {
    int n;
    job_t j[MAX_JOBS];
} jobs_t;

/* x replaces the end of J's bracket with f of its sign (fx): indexed
 * stores, not a branch, as the side is a coin toss. */
static inline void job_replace_end(job_t *J, double x, double fx)
{
    const int same = (fx > 0.0) == (J->fa > 0.0);
    double ab[2] = {J->a, J->b};
    const double fv[2] = {J->fa, fx};
    ab[!same] = x;
    J->a = ab[0];
    J->b = ab[1];
    J->fa = fv[same];
}

/* One refinement step of job J after its evaluation at J->x: f and df/dphi
 * of its branch there (J->disc1, J->disc2 hold the discriminants there);
 * dmax bounds |d disc1/dphi| and |d disc2/dphi| (disc_slope_bounds). */
static void job_step(job_t *J, double fx, double dfx, const double dmax[2])
{
    const double x = J->x;
    if (J->state == JOB_FINAL) {
        J->state = JOB_DONE;
        return;
    }
    J->xe = x;
    /* Converged when f is tiny AND the Newton step it implies is below
     * 1e-13 rad: near a close root pair the slope is small and |f| alone
     * would leave phi (and the joints) visibly off. */
    if ((fabs(fx) <= ROOT_TOL && fabs(fx) <= 1e-13 * fabs(dfx)) || fx == 0.0) {
        J->state = JOB_DONE;
        return;
    }
    job_replace_end(J, x, fx);
    /* Newton in t = sqrt|u|, u = phi - e, from that in phi (step d): with
     * phi = e + sgn(u) t^2 it moves phi by d + d^2 / (4 u). Its error is
     * |(f''/f' + 1/(2u)) / 2| d^2: the sqrt part of the curvature, which
     * slows Newton in phi next to an edge, is taken out. */
    const double d = -fx / dfx, u = x - J->e, ic = J->tn ? 0.5 / u : 0.0;
    const double xn = x + d + 0.5 * ic * d * d;
    const double xp = J->xp, dfp = J->dfp;
    J->xp = x;
    J->dfp = dfx;
    if (!(dfx != 0.0) || !(xn > min_d(J->a, J->b) && xn < max_d(J->a, J->b)) ||
        fabs(2.0 * fx) > fabs(J->dx_old * dfx)) {
        J->dx_old = J->dx;
        J->dx = 0.5 * (J->b - J->a);
        J->x = 0.5 * (J->a + J->b);
    } else {
        J->dx_old = J->dx;
        J->dx = xn - x;
        J->x = xn;
        /* A small Newton step leaves an error of about |f''/(2 f')| dx^2
         * (f'' from the last two slopes): once that is below 1e-15 rad the
         * step is final and needs no evaluation; the one at x serves for
         * the elbow bit and the branch check at x + dx. The elbow bit (the
         * sign of f') holds: f' changes by |f''| |dx| < 2e-15 |f'| / |dx|.
         * The branch check holds within 1e-9 rad as before, and up to
         * 1e-7 rad when neither discriminant can reach zero on the way
         * (disc > dmax |dx|), nor, in t-Newton, is the edge within 100 |dx|:
         * that saves the third evaluation of about one root in six. */
        const double dx = J->dx, adx = fabs(dx);
        if (adx < 1e-7 && xp != x &&
            fabs(0.5 * ((dfx - dfp) / ((x - xp) * dfx) + ic)) * dx * dx < 1e-15 &&
            (adx < 1e-9 || (J->disc1 > dmax[0] * adx && J->disc2 > dmax[1] * adx &&
                            (!J->tn || 100.0 * adx < fabs(u))))) {
            J->state = JOB_DONE;
            ik_rotate(J->o.c, J->o.s, J->x - J->o.phi, &J->c, &J->s);
            return;
        }
    }
    if (fabs(J->dx) < 1e-12 || fabs(J->b - J->a) < 1e-13)
        J->state = JOB_FINAL; /* return the evaluation of x itself */
    else if (++J->it >= 100) {
        J->x = J->xe; /* bounded: keep the last evaluated point */
        J->state = JOB_DONE;
    }
}

/* Record the root of job J (its phi, cos, sin, branch, and the slope and
 * discriminants of its last evaluation). */
static void add_root(const ik_setup_t *k, ik_root_list_t *rl, const job_t *J)
{
    /* A root where a branch does not exist (clamped discriminant) is no solution. */
    if (J->disc1 < -DISC_TOL * k->ell2 || J->disc2 < -DISC_TOL * k->ax2)
        return;
    double phi = J->x;
    const int br = J->br;
    /* Into [-pi, pi]: phi lies within one turn of [0, 2 pi) (the grid plus
     * an interval), and phi -+ 2 pi is exact there (Sterbenz), as the
     * library remainder would be. */
    if (phi > M_PI)
        phi -= 2.0 * M_PI;
    else if (phi < -M_PI)
        phi += 2.0 * M_PI;
    /* a duplicate is rare: the tests of all earlier roots are or-ed
     * together rather than each taken as a branch */
    int dup = 0;
    for (int i = 0; i < rl->n; i++) {
        const double d = fabs(rl->phi[i] - phi); /* both in [-pi, pi] */
        dup |= (rl->branch[i] == br) & (min_d(d, 2.0 * M_PI - d) < 1e-9);
    }
    if (dup)
        return;
    if (rl->n < RSP_IK_MAX_SOLUTIONS) {
        rl->phi[rl->n] = phi;
        rl->c[rl->n] = J->c;
        rl->s[rl->n] = J->s;
        rl->branch[rl->n] = br;
        rl->slope[rl->n] = J->dfr;
        rl->n++;
    }
}

/* Bounds on |d disc/dphi| on the whole circle: disc1 = |v|^2 - ay^2 with
 * v = P0 + cos P1 + sin P2 has slope 2 v . (cos P2 - sin P1), at most
 * 2 (|P0| + |P1| + |P2|) (|P1| + |P2|), here with 1-norms (larger) and a
 * factor 2 for rounding; disc2 likewise with the Q. */
static void disc_slope_bounds(const ik_setup_t *k, double dmax[2])
{
    for (int which = 0; which < 2; which++) {
        const double *P0 = which == 0 ? k->P0 : k->Q0, *P1 = which == 0 ? k->P1 : k->Q1;
        const double *P2 = which == 0 ? k->P2 : k->Q2;
        const double n12 = fabs(P1[0]) + fabs(P1[1]) + fabs(P2[0]) + fabs(P2[1]);
        dmax[which] = 4.0 * (fabs(P0[0]) + fabs(P0[1]) + n12) * n12;
    }
}

/* Runs every pending job to the end (their evaluations batched) and
 * records the roots in job order. The active jobs are kept in a list that
 * shrinks as they finish (in job order, so the vector lanes and results do
 * not depend on it), rather than rescanning every job each round. */
static void flush_jobs(const ik_setup_t *k, jobs_t *Q, ik_root_list_t *rl)
{
    int act[MAX_JOBS], na = 0;
    double dmax[2];
    disc_slope_bounds(k, dmax);
    for (int i = 0; i < Q->n; i++)
        if (Q->j[i].state != JOB_DONE)
            act[na++] = i;
    /* job_step ends every job within 101 evaluations */
    for (int round = 0; round <= 101 && na > 0; round++) {
        double c[MAX_JOBS], s[MAX_JOBS], f[4][MAX_JOBS], df[4][MAX_JOBS], d1[MAX_JOBS], d2[MAX_JOBS];
        for (int m = 0; m < na; m++) {
            const job_t *J = &Q->j[act[m]];
            ik_rotate(J->o.c, J->o.s, J->x - J->o.phi, &c[m], &s[m]);
        }
        const ik_eval_out_t out = {{f[0], f[1], f[2], f[3]}, {df[0], df[1], df[2], df[3]}, d1, d2, NULL, NULL};
        ik_eval_points(k, na, c, s, &out);
        int nn = 0;
        for (int m = 0; m < na; m++) {
            job_t *J = &Q->j[act[m]];
            const int br = J->br;
            J->c = c[m];
            J->s = s[m];
            J->dfr = df[br][m];
            J->disc1 = d1[m];
            J->disc2 = d2[m];
            job_step(J, f[br][m], df[br][m], dmax);
            if (J->state != JOB_DONE)
                act[nn++] = act[m];
        }
        na = nn;
    }
    for (int i = 0; i < Q->n; i++)
        add_root(k, rl, &Q->j[i]);
    Q->n = 0;
}

static job_t *new_job(const ik_setup_t *k, jobs_t *Q, ik_root_list_t *rl)
{
    if (Q->n == MAX_JOBS)
        flush_jobs(k, Q, rl);
    return &Q->j[Q->n++];
}

static void push_root(const ik_setup_t *k, jobs_t *Q, ik_root_list_t *rl, double phi, double c,
                      double s, int br, const ik_eval_t *ev)
{
    job_t *J = new_job(k, Q, rl);
    J->x = phi;
    J->c = c;
    J->s = s;
    J->br = br;
    J->dfr = ev->df[br];
    J->disc1 = ev->disc1;
    J->disc2 = ev->disc2;
    J->state = JOB_DONE;
}

/* Root in (0, 1) of the cubic Hermite interpolant with values fa, fb
 * (opposite signs) and slopes (times the interval length) da, db: the
 * inverse interpolant's value where both are monotone, else a few Newton
 * steps from the secant, kept inside the interval. */
static double hermite_root(double fa, double da, double fb, double db)
{
    {
        /* Where both the cubic and its inverse are monotone on the
         * interval (Fritsch-Carlson: the end slopes relative to the
         * secant, da / (fb - fa) and db / (fb - fa), in (1/3, 3)), the
         * model has one root, and the inverse cubic Hermite interpolant
         * (t as a cubic in f through both ends with slopes 1/f') at f = 0
         * is as close to it as the cubic's root by Newton (both are of
         * fourth order in the interval), with its three divisions side by
         * side instead of in a chain. Elsewhere (the model may have three
         * roots) Newton picks the root as before. */
        const double df = fb - fa, u = -fa / df, m0 = df / da, m1 = df / db;
        if (m0 > 1.0 / 3.0 && m0 < 3.0 && m1 > 1.0 / 3.0 && m1 < 3.0) {
            const double u2 = u * u, u3 = u2 * u;
            return (u3 - 2.0 * u2 + u) * m0 + (-2.0 * u3 + 3.0 * u2) + (u3 - u2) * m1;
        }
    }
    double t = fa / (fa - fb);
    for (int it = 0; it < 2; it++) {
        const double t2 = t * t, t3 = t2 * t;
        const double p = (2 * t3 - 3 * t2 + 1) * fa + (t3 - 2 * t2 + t) * da +
                         (-2 * t3 + 3 * t2) * fb + (t3 - t2) * db;
        const double dp = (6 * t2 - 6 * t) * (fa - fb) + (3 * t2 - 4 * t + 1) * da + (3 * t2 - 2 * t) * db;
        const double tn = t - p / dp;
        if (!(tn > 0.0 && tn < 1.0))
            break;
        t = tn;
    }
    return t;
}

/* A bracket [a, b] of branch br with a branch edge at e (a or b), Newton
 * in t from x0. */
static void push_bracket_at(const ik_setup_t *k, jobs_t *Q, ik_root_list_t *rl, const base_t *o,
                            int br, double a, double fa, double b, double x0, double e)
{
    job_t *J = new_job(k, Q, rl);
    J->o = *o;
    J->br = br;
    J->tn = 1;
    J->e = e;
    J->a = a;
    J->fa = fa;
    J->b = b;
    J->x = x0;
    J->xe = J->x;
    J->xp = a;
    J->dfp = NAN; /* no curvature estimate before two evaluations */
    J->dx = J->dx_old = fabs(b - a);
    J->it = 0;
    J->state = JOB_NEWTON;
}

/* A bracket [a, b] of branch br; with slopes (dfa, dfb not NAN) Newton
 * starts from the Hermite interpolant's root, within ~1e-6 rad of the root
 * on a regular interval, else from the secant. */
static void push_bracket(const ik_setup_t *k, jobs_t *Q, ik_root_list_t *rl, const base_t *o,
                         int br, double a, double fa, double dfa, double b, double fb, double dfb)
{
    job_t *J = new_job(k, Q, rl);
    J->o = *o;
    J->br = br;
    J->tn = 0;
    J->e = 0.0;
    J->a = a;
    J->fa = fa;
    J->b = b;
    if (isnan(dfa) || isnan(dfb))
        J->x = a - fa * (b - a) / (fb - fa); /* secant start */
    else
        J->x = a + (b - a) * hermite_root(fa, dfa * (b - a), fb, dfb * (b - a));
    J->xe = J->x;
    J->xp = a;
    J->dfp = NAN; /* no curvature estimate before two evaluations */
    J->dx = J->dx_old = fabs(b - a);
    J->it = 0;
    J->state = JOB_NEWTON;
}

/* Minimisation of sg*f on [a, b], where |f| may dip to zero between
 * samples (close root pair or tangential root): each step evaluates four
 * equally spaced interior points in one vector call and keeps the two
 * intervals next to the smallest (the bracket shrinks to 2/5 per call,
 * where golden section took two sequential calls for 0.38). Stops as soon
 * as sg*f turns negative. Returns the argmin, sg*f and the evaluation there. */
static double minimise(const ik_setup_t *k, const base_t *o, int br, double sg, double a, double b,
                       double *fmin_out, ik_eval_t *at)
{
    double xb = 0.5 * (a + b), fbest = INFINITY;
    for (int it = 0; it < 60 && (b - a) > 1e-10; it++) {
        double x[4], c[4], s[4], f[4][4], df[4][4], d1[4], d2[4];
        for (int j = 0; j < 4; j++) {
            x[j] = a + (b - a) * (0.2 * (j + 1));
            ik_rotate(o->c, o->s, x[j] - o->phi, &c[j], &s[j]);
        }
        const ik_eval_out_t out = {{f[0], f[1], f[2], f[3]}, {df[0], df[1], df[2], df[3]}, d1, d2,
                                   NULL, NULL};
        ik_eval_points(k, 4, c, s, &out);
        int jm = 0;
        for (int j = 1; j < 4; j++)
            if (sg * f[br][j] < sg * f[br][jm])
                jm = j;
        if (sg * f[br][jm] < fbest) {
            fbest = sg * f[br][jm];
            xb = x[jm];
            for (int q = 0; q < 4; q++) {
                at->f[q] = f[q][jm];
                at->df[q] = df[q][jm];
            }
            at->disc1 = d1[jm];
            at->disc2 = d2[jm];
        }
        if (fbest < 0.0)
            break;
        const double na = jm > 0 ? x[jm - 1] : a, nb = jm < 3 ? x[jm + 1] : b;
        a = na;
        b = nb;
    }
    *fmin_out = fbest;
    return xb;
}

/* Zero of a discriminant (a smooth trigonometric quadratic) between the
 * grid point o and b (discriminant `which`, 1: |d_A|^2 - ay^2, 2: |e_6|^2
 * - ax^2): Halley from the linear interpolate, safeguarded by
 * the bracket. In o's frame the discriminant's vector is v(t) = P0 + U cos t
 * + V sin t (t = phi - phi_o; U, V: P1, P2 rotated by phi_o, with the sign),
 * so an iteration needs only cos t and sin t, and v'' = P0 - v gives g''
 * for free: Halley's cubic convergence takes two evaluations from the
 * linear start where Newton took three or more (each a long latency chain
 * through the series and a division). Once a step is below 1e-7 rad the
 * next is accurate to ~1e-21 * (g''/g')^2, so it is taken without another
 * test (Newton's rule was 1e-9 for ~1e-18 * g''/g'). */
static double find_edge(const ik_setup_t *k, int which, const base_t *o, double da, double b,
                        double db)
{
    const double *P0 = which == 1 ? k->P0 : k->Q0, *P1 = which == 1 ? k->P1 : k->Q1;
    const double *P2 = which == 1 ? k->P2 : k->Q2;
    const double sgn = which == 1 ? 1.0 : -1.0, lim = which == 1 ? k->ell2 : k->ax2;
    const double U0 = sgn * (o->c * P1[0] + o->s * P2[0]), U1 = sgn * (o->c * P1[1] + o->s * P2[1]);
    const double V0 = sgn * (o->c * P2[0] - o->s * P1[0]), V1 = sgn * (o->c * P2[1] - o->s * P1[1]);
    double lo = 0.0, hi = b - o->phi;
    double x = hi * (da / (da - db));
    for (int it = 0; it < 60; it++) {
        /* cos, sin of x by the series of ik_rotate (|x| <= one interval),
         * summed in Estrin's order: half the latency of Horner's, which
         * the iteration waits on (the terms are ~1e-4 and smaller, so the
         * order changes the result by an ulp at most). */
        const double t2 = x * x, t4 = t2 * t2, t8 = t4 * t4;
        const double st = x * ((1.0 + t2 * (-1.0 / 6)) + t4 * (1.0 / 120 + t2 * (-1.0 / 5040)) +
                               t8 * (1.0 / 362880));
        const double ct = (1.0 + t2 * -0.5) +
                          t4 * ((1.0 / 24 + t2 * (-1.0 / 720)) + t4 * (1.0 / 40320 + t2 * (-1.0 / 3628800)));
        const double w0 = U0 * ct + V0 * st, w1 = U1 * ct + V1 * st;
        const double v0 = P0[0] + w0, v1 = P0[1] + w1;
        const double e0 = V0 * ct - U0 * st, e1 = V1 * ct - U1 * st; /* v' */
        const double g = v0 * v0 + v1 * v1 - lim;
        const double dg = 2.0 * (v0 * e0 + v1 * e1);
        const double ddg = 2.0 * (e0 * e0 + e1 * e1 - v0 * w0 - v1 * w1);
        if (g == 0.0)
            return o->phi + x;
        if ((g > 0.0) == (da > 0.0))
            lo = x;
        else
            hi = x;
        const double xn = x - 2.0 * g * dg / (2.0 * dg * dg - g * ddg);
        if (!(dg != 0.0) || !(xn > min_d(lo, hi) && xn < max_d(lo, hi))) {
            x = 0.5 * (lo + hi);
            if (fabs(hi - lo) < 1e-14)
                return o->phi + x;
            continue;
        }
        if (fabs(xn - x) < 1e-7)
            return o->phi + xn;
        x = xn;
    }
    return o->phi + x;
}

/* Branch edges inside (o, b) (where a discriminant changes sign; its
 * values at the ends are d1a, d1b and d2a, d2b), plus points clustered
 * quadratically towards each edge: there f behaves like
 * g +- c sqrt(|phi - phi_edge|), whose curvature diverges, so close roots
 * hide next to edges. Writes at most 10 points in ascending order; returns
 * their count. */
static int edge_points(const ik_setup_t *k, const base_t *o, double b, double d1a, double d1b,
                       double d2a, double d2b, double ins[10], unsigned char ins_edge[10])
{
    const double a = o->phi;
    int ni = 0;
    for (int which = 1; which <= 2; which++) {
        const double da = which == 1 ? d1a : d2a;
        const double db = which == 1 ? d1b : d2b;
        if ((da >= 0.0) == (db >= 0.0))
            continue;
        const double e = find_edge(k, which, o, da, b, db);
        /* tau^2 for tau = 0.6, 0.3, 0.1, in ascending phi; on the side
         * where no branch exists only the nearest point, as a separator. */
        static const double tau2[3] = {0.36, 0.09, 0.01};
        for (int j = da >= 0.0 ? 0 : 2; j < 3; j++) {
            ins[ni] = e - (e - a) * tau2[j];
            ins_edge[ni++] = 0;
        }
        ins[ni] = e;
        ins_edge[ni++] = (unsigned char)which;
        for (int j = 2; j >= (db >= 0.0 ? 0 : 2); j--) {
            ins[ni] = e + (b - e) * tau2[j];
            ins_edge[ni++] = 0;
        }
    }
    if (ni > 5) /* two edges in one interval: merge the sorted halves */
        for (int x = 1; x < ni; x++)
            for (int y = x; y > 0 && ins[y] < ins[y - 1]; y--) {
                const double t = ins[y];
                ins[y] = ins[y - 1];
                ins[y - 1] = t;
                const unsigned char te = ins_edge[y];
                ins_edge[y] = ins_edge[y - 1];
                ins_edge[y - 1] = te;
            }
    return ni;
}

static ik_eval_out_t samples_out(samples_t *S, int off)
{
    const ik_eval_out_t o = {{S->f[0] + off, S->f[1] + off, S->f[2] + off, S->f[3] + off},
                             {S->df[0] + off, S->df[1] + off, S->df[2] + off, S->df[3] + off},
                             S->d1 + off, S->d2 + off, S->bits + off, S->edge + off};
    return o;
}

static void sample_eval(const samples_t *S, int i, ik_eval_t *e)
{
    for (int br = 0; br < 4; br++) {
        e->f[br] = S->f[br][i];
        e->df[br] = S->df[br][i];
    }
    e->disc1 = S->d1[i];
    e->disc2 = S->d2[i];
}

/* A branch exists at sample i (all four or none). */
static int valid_at(const samples_t *S, int i) { return (S->bits[i] & IK_BIT_VALID) != 0; }

/* cos and sin of the regular grid, h i for h = 2 pi / GRID_N: the values of
 * the rotation recurrence of build_grid from cos h and sin h (hex literals). */
static const double grid_c[GRID_N] = {
    0x1p+0, 0x1.fb9ea92ec689bp-1, 0x1.ee8dd4748bf14p-1, 0x1.d906bcf328d46p-1,
    0x1.bb67ae8584caap-1, 0x1.963268b572491p-1, 0x1.6a09e667f3bcbp-1, 0x1.37af93f9513e8p-1,
    0x1.ffffffffffffcp-2, 0x1.87de2a6aea96p-2, 0x1.0907dc193068ep-2, 0x1.0b5150f6da2cfp-3,
    0x1p-54, -0x1.0b5150f6da2cbp-3, -0x1.0907dc193068cp-2, -0x1.87de2a6aea95cp-2,
    -0x1.ffffffffffff8p-2, -0x1.37af93f9513e5p-1, -0x1.6a09e667f3bc7p-1, -0x1.963268b57248cp-1,
    -0x1.bb67ae8584ca4p-1, -0x1.d906bcf328d3fp-1, -0x1.ee8dd4748bf0dp-1, -0x1.fb9ea92ec6894p-1,
    -0x1.ffffffffffff9p-1, -0x1.fb9ea92ec6894p-1, -0x1.ee8dd4748bf0ep-1, -0x1.d906bcf328d4p-1,
    -0x1.bb67ae8584ca5p-1, -0x1.963268b57248dp-1, -0x1.6a09e667f3bc8p-1, -0x1.37af93f9513e6p-1,
    -0x1.ffffffffffffap-2, -0x1.87de2a6aea96p-2, -0x1.0907dc1930691p-2, -0x1.0b5150f6da2d9p-3,
    -0x1p-51, 0x1.0b5150f6da2bap-3, 0x1.0907dc1930682p-2, 0x1.87de2a6aea951p-2,
    0x1.fffffffffffebp-2, 0x1.37af93f9513dep-1, 0x1.6a09e667f3bbfp-1, 0x1.963268b572483p-1,
    0x1.bb67ae8584c9ap-1, 0x1.d906bcf328d36p-1, 0x1.ee8dd4748bf04p-1, 0x1.fb9ea92ec688bp-1,
};
static const double grid_s[GRID_N] = {
    0x0p+0, 0x1.0b5150f6da2dp-3, 0x1.0907dc193069p-2, 0x1.87de2a6aea962p-2,
    0x1.ffffffffffffep-2, 0x1.37af93f9513e8p-1, 0x1.6a09e667f3bcap-1, 0x1.963268b57248fp-1,
    0x1.bb67ae8584ca7p-1, 0x1.d906bcf328d42p-1, 0x1.ee8dd4748bf1p-1, 0x1.fb9ea92ec6896p-1,
    0x1.ffffffffffffbp-1, 0x1.fb9ea92ec6896p-1, 0x1.ee8dd4748bf1p-1, 0x1.d906bcf328d42p-1,
    0x1.bb67ae8584ca6p-1, 0x1.963268b57248ep-1, 0x1.6a09e667f3bc9p-1, 0x1.37af93f9513e7p-1,
    0x1.ffffffffffffbp-2, 0x1.87de2a6aea96p-2, 0x1.0907dc193069p-2, 0x1.0b5150f6da2d4p-3,
    0x1p-52, -0x1.0b5150f6da2c4p-3, -0x1.0907dc1930688p-2, -0x1.87de2a6aea958p-2,
    -0x1.ffffffffffff3p-2, -0x1.37af93f9513e2p-1, -0x1.6a09e667f3bc4p-1, -0x1.963268b572488p-1,
    -0x1.bb67ae8584c9fp-1, -0x1.d906bcf328d3ap-1, -0x1.ee8dd4748bf08p-1, -0x1.fb9ea92ec688fp-1,
    -0x1.ffffffffffff4p-1, -0x1.fb9ea92ec689p-1, -0x1.ee8dd4748bf0ap-1, -0x1.d906bcf328d3cp-1,
    -0x1.bb67ae8584ca1p-1, -0x1.963268b572489p-1, -0x1.6a09e667f3bc5p-1, -0x1.37af93f9513e4p-1,
    -0x1.ffffffffffff8p-2, -0x1.87de2a6aea95fp-2, -0x1.0907dc1930691p-2, -0x1.0b5150f6da2dbp-3,
};

/* Bit i of the result: bit i + 1 (mod n) of m. */
static mask_t mask_next(const mask_t *m, int n)
{
    const int nw = (n + 63) >> 6;
    mask_t r;
    /* n <= GRID_N_FINE always; the bounds against MASK_WORDS are spelled out
     * for the compiler, which otherwise warns under the sanitizers' inlining */
    for (int j = 0; j < MASK_WORDS; j++)
        r.w[j] = j < nw ? (m->w[j] >> 1) | (j + 1 < nw && j + 1 < MASK_WORDS ? m->w[j + 1] << 63 : 0) : 0;
    const int last = (n - 1) >> 6;
    if (last >= 0 && last < MASK_WORDS)
        r.w[last] |= (m->w[0] & 1u) << ((n - 1) & 63);
    return r;
}

/* The subdivision (1, 2 or 4) that discriminant g (regular samples,
 * relative minimum rel on interval i) needs for r = sqrt(g) to be smooth
 * enough on the interval for the Hermite tests. Near an edge at distance
 * delta, r's relative Hermite error on a piece of length h grows like
 * (h / delta)^4, whatever the value of g; NEAR_REL alone also flagged
 * slowly varying discriminants whose edge is far. So: 1 where g is large
 * (EDGE_BIG) or monotone over the interval and both neighbours with its
 * linear extrapolation reaching 0 more than EDGE_FAR intervals away; 2
 * beyond EDGE_MID intervals; else 4 (the former rule for every interval
 * below NEAR_REL). Both discriminants are tested: an interval with a
 * small one can lie next to the other's edge (test_ik pose 4519 has a
 * root triple there). Stress runs against a 5x finer grid (4 x 100 000
 * poses) and test_ik find the same solutions as the 4x rule everywhere
 * (EDGE_FAR 3 with EDGE_MID 0.5 still does; EDGE_FAR 2.5 alone misses). */
static int edge_far(const double *g, int n, int i, double rel)
{
    if (rel >= EDGE_BIG)
        return 1;
    const int im = i == 0 ? n - 1 : i - 1, ip = i + 1 == n ? 0 : i + 1;
    const int ipp = ip + 1 == n ? 0 : ip + 1;
    const int up = g[im] <= g[i] && g[i] <= g[ip] && g[ip] <= g[ipp];
    const int dn = g[im] >= g[i] && g[i] >= g[ip] && g[ip] >= g[ipp];
    if (!(up || dn))
        return 4;
    const double m = min_d(g[i], g[ip]), d = fabs(g[ip] - g[i]);
    return m > EDGE_FAR * d ? 1 : m > EDGE_MID * d ? 2 : 4;
}

/* Whether an interval near a branch edge (regular samples i, ip, both
 * valid, length h) may hide roots that its end samples do not show by the
 * scan's nibble test (a sign change, a zero, |f| falling at i and rising at
 * ip): some branch's |f| falls into the interval from one end steeply
 * enough that the tangent there reaches zero inside. Near an edge the
 * sqrt makes f stiff, so f can dip below zero and come back between two
 * samples where it falls at both ends (a root pair of f ~ 4e-5 in stress
 * seed 12345, pose 8315). Only the intervals that pass this or the nibble
 * test are subdivided (edge_far): 3 of the 7 per pose that were, with the
 * same solutions against the 5x finer grid (4 x 100 000 poses; the nibble
 * test alone missed 12 and 10 more on seeds 12345 and 777; test_ik part 7
 * holds six of those poses). Branch-free: the outcome is a coin toss. */
static int tangent_reach(const samples_t *S, int i, int ip, double h)
{
    int r = 0;
    for (int br = 0; br < 4; br++) {
        const double fa = S->f[br][i], da = S->df[br][i], fb = S->f[br][ip], db = S->df[br][ip];
        r |= ((fa * da < 0.0) & (fabs(fa) < h * fabs(da))) | ((fb * db > 0.0) & (fabs(fb) < h * fabs(db)));
    }
    return r;
}

/* What the stages of build_grid share: the regular grid (grid_n samples
 * h apart), the inverse discriminant scales and the per-sample flags of
 * grid_masks. */
typedef struct grid_build {
    const ik_setup_t *k;
    samples_t *S;
    int grid_n;
    double h, i_ell2, i_ax2;
    /* The discriminants' signs (p1, p2), both relative discriminants
     * positive (q) or one below NEAR_REL (nr), a branch (valid). With
     * q = disc / scale per sample, min(q_i, q_i+1) compares exactly like
     * the scaled minimum of the two discriminants. gz: the samples the
     * grazing test of grid_min_rel looks at. work: the regular intervals
     * where scan_pair's nibble test (a zero at the start, a sign change or
     * an interior minimum of |f|, the latter two only with a valid end)
     * leaves a branch to search; plain intervals without one are not
     * visited at all (visiting them cost loop exits that branch prediction
     * missed). */
    mask_t p1, p2, q, nr, valid, gz, work;
} grid_build_t;

/* cos/sin and phi of the regular grid, with no edges among its samples. */
static void grid_regular(samples_t *S, int grid_n, double h)
{
    /* cos/sin of the grid by exact rotation steps (no global state, so the
     * solver is reentrant); rounding drift is far below what the bracketing
     * needs. The regular grid takes them from a constant table holding the
     * same values (the rotation is a long latency chain). */
    if (grid_n == GRID_N) {
        memcpy(S->c, grid_c, sizeof grid_c);
        memcpy(S->s, grid_s, sizeof grid_s);
    } else {
        const double ch = grid_n == GRID_N_FINE ? cos(2.0 * M_PI / GRID_N_FINE) : cos(h);
        const double sh = grid_n == GRID_N_FINE ? sin(2.0 * M_PI / GRID_N_FINE) : sin(h);
        double cp = 1.0, sp = 0.0;
        for (int i = 0; i < grid_n; i++) {
            S->c[i] = cp;
            S->s[i] = sp;
            const double cn = cp * ch - sp * sh;
            sp = sp * ch + cp * sh;
            cp = cn;
        }
    }
    for (int i = 0; i < grid_n; i++)
        S->phi[i] = h * i;
    memset(S->edge, 0, (size_t)grid_n);
}

/* The per-sample flags of grid_build_t in one branch-free pass over the
 * evaluated regular samples. Two samples per SSE2 compare, their flags by
 * movemask (the scalar loop took ~12 cycles a sample in shifts and ors).
 * The compares are ordered like the scalar ones (false on NaN), and q1, q2
 * are the same products, so the masks are the same bits. grid_n (48 or
 * 192) is even, so the pairs never straddle a word or run past grid_n.
 * bits[grid_n], not yet evaluated, holds bits[0] meanwhile, the end of the
 * last interval. */
static void grid_masks(grid_build_t *G)
{
    samples_t *S = G->S;
    const int grid_n = G->grid_n;
    const double *g1 = S->d1, *g2 = S->d2;
    const double lim1 = 1.01 * NEAR_EDGE_REL * G->k->ell2, lim2 = 1.01 * NEAR_EDGE_REL * G->k->ax2;
    S->bits[grid_n] = S->bits[0];
    const __m128i one = _mm_set1_epi64x(1), nib = _mm_set1_epi64x(0xF), izero = _mm_setzero_si128();
    const __m128d zero = _mm_setzero_pd(), near = _mm_set1_pd(NEAR_REL);
    const __m128d l1 = _mm_set1_pd(lim1), l2 = _mm_set1_pd(lim2);
    const __m128d ie = _mm_set1_pd(G->i_ell2), ia2 = _mm_set1_pd(G->i_ax2);
    for (int j = 0; j < MASK_WORDS; j++) {
        uint64_t mp1 = 0, mp2 = 0, mq = 0, mnr = 0, mv = 0, mgz = 0, mw = 0;
        const int i0 = 64 * j, nb = grid_n - i0 < 64 ? grid_n - i0 : 64;
        for (int b = 0; b < nb; b += 2) {
            const int i = i0 + b;
            const __m128d a1 = _mm_loadu_pd(g1 + i), a2 = _mm_loadu_pd(g2 + i);
            const __m128d q1 = _mm_mul_pd(a1, ie), q2 = _mm_mul_pd(a2, ia2);
            /* bit 16 (IK_BIT_VALID) of each int64 moved to its sign bit */
            _Static_assert(IK_BIT_VALID == 1 << 16, "valid flag at bit 16");
            const __m128i bv = _mm_slli_epi64(_mm_loadu_si128((const __m128i *)(S->bits + i)), 47);
            mp1 |= (uint64_t)_mm_movemask_pd(_mm_cmpge_pd(a1, zero)) << b;
            mp2 |= (uint64_t)_mm_movemask_pd(_mm_cmpge_pd(a2, zero)) << b;
            mq |= (uint64_t)_mm_movemask_pd(_mm_and_pd(_mm_cmpgt_pd(q1, zero), _mm_cmpgt_pd(q2, zero))) << b;
            mnr |= (uint64_t)_mm_movemask_pd(_mm_or_pd(_mm_cmplt_pd(q1, near), _mm_cmplt_pd(q2, near))) << b;
            mv |= (uint64_t)_mm_movemask_pd(_mm_castsi128_pd(bv)) << b;
            mgz |= (uint64_t)_mm_movemask_pd(
                       _mm_or_pd(_mm_and_pd(_mm_cmpgt_pd(a1, zero), _mm_cmplt_pd(a1, l1)),
                                 _mm_and_pd(_mm_cmpgt_pd(a2, zero), _mm_cmplt_pd(a2, l2))))
                   << b;
            /* the nibble test of scan_pair on (i, i + 1), two at a time */
            const __m128i ba = _mm_loadu_si128((const __m128i *)(S->bits + i));
            const __m128i bb = _mm_loadu_si128((const __m128i *)(S->bits + i + 1));
            const __m128i vbm = _mm_sub_epi64(izero, _mm_and_si128(_mm_srli_epi64(bb, 16), one));
            const __m128i t = _mm_and_si128(
                nib, _mm_or_si128(_mm_srli_epi64(ba, 4),
                                  _mm_and_si128(vbm, _mm_or_si128(_mm_xor_si128(ba, bb),
                                                                  _mm_and_si128(_mm_srli_epi64(ba, 8),
                                                                                _mm_srli_epi64(bb, 12))))));
            /* t < 16: its low dword's zero test, moved to the sign bits */
            const __m128i z = _mm_shuffle_epi32(_mm_cmpeq_epi32(t, izero), _MM_SHUFFLE(2, 2, 0, 0));
            mw |= (uint64_t)(~_mm_movemask_pd(_mm_castsi128_pd(z)) & 3) << b;
        }
        G->p1.w[j] = mp1;
        G->p2.w[j] = mp2;
        G->q.w[j] = mq;
        G->nr.w[j] = mnr;
        G->valid.w[j] = mv;
        G->gz.w[j] = mgz & mnr;
        G->work.w[j] = mw;
    }
}

/* The points to insert into regular interval i (ends i, ip; o at phi_i, b
 * the end's phi), which lies near a branch edge or crosses one: writes
 * them in phi order with their edge marks and returns their count (0:
 * nothing to insert); *kind gets the kind of the intervals after them. */
static int interval_points(const grid_build_t *G, int i, int ip, const base_t *o, double b, double ins[],
                           unsigned char ins_edge[], unsigned char *kind)
{
    const double *g1 = G->S->d1, *g2 = G->S->d2;
    const double a = o->phi;
    const int x1 = (g1[i] >= 0.0) != (g1[ip] >= 0.0), x2 = (g2[i] >= 0.0) != (g2[ip] >= 0.0);
    const double r1 = min_d(g1[i], g1[ip]) * G->i_ell2, r2 = min_d(g2[i], g2[ip]) * G->i_ax2;
    if (!x1 && !x2) {
        /* Close to a branch edge without crossing it the curvature
         * is large as well: sample such intervals two or four times
         * finer (busy only where every branch exists: both
         * discriminants positive at both ends; elsewhere there is
         * nothing to find), when the end samples give a reason (the
         * test in grid_insert). (Products of the branch pairs, smooth
         * there, missed root clusters of tiny |f| unless tested so
         * loosely that the tests cost more than these samples.) */
        const int f1 = edge_far(g1, G->grid_n, i, r1), f2 = edge_far(g2, G->grid_n, i, r2);
        const int sub = f1 > f2 ? f1 : f2;
        if (sub == 1)
            return 0;
        /* x / sub by a multiply: sub is 2 or 4, both exact */
        const double isub = sub == 2 ? 0.5 : 0.25;
        int ni = 0;
        for (int x = 1; x < sub; x++) {
            ins[ni] = a + x * isub * (b - a);
            ins_edge[ni++] = 0;
        }
        return ni;
    }
    if (x1 != x2 && (x1 ? r2 : r1) >= NEAR_REL) {
        /* One edge, the other discriminant well positive: in t =
         * sqrt|phi - phi_edge| each branch pair is one smooth curve,
         * so the edge (with its t-slope) is the only extra sample. */
        const int which = x1 ? 1 : 2;
        ins[0] = find_edge(G->k, which, o, x1 ? g1[i] : g2[i], b, x1 ? g1[ip] : g2[ip]);
        ins_edge[0] = (unsigned char)which;
        *kind = KIND_T_EDGE;
        return 1;
    }
    if (x1 != x2 && max_d(x1 ? g2[i] : g1[i], x1 ? g2[ip] : g1[ip]) < 0.0)
        return 0; /* the other discriminant is negative at both ends: no branch */
    return edge_points(G->k, o, b, g1[i], g1[ip], g2[i], g2[ip], ins, ins_edge);
}

/* Appends the ni points ins of regular interval i (from o to b) to S at n
 * (those inside the interval, without repeats) and records them as the
 * interval's inserted points of the given kind; returns the new count. */
static int insert_points(samples_t *S, int i, const base_t *o, double b, const double ins[],
                         const unsigned char ins_edge[], int ni, unsigned char kind, int n)
{
    const double a = o->phi;
    const int lo = n;
    for (int x = 0; x < ni; x++) {
        if (!(ins[x] > a && ins[x] < b) || (x > 0 && ins[x] == ins[x - 1]))
            continue;
        if (n >= MAX_PTS)
            break; /* cannot happen by the bound of MAX_PTS; never overflow */
        S->phi[n] = ins[x];
        ik_rotate(o->c, o->s, ins[x] - a, &S->c[n], &S->s[n]);
        S->edge[n] = ins_edge[x];
        S->kind[n] = kind;
        n++;
    }
    if (n > lo) {
        S->kind[i] = kind;
        S->ins_lo[i] = (short)lo;
        S->ins_n[i] = (unsigned char)(n - lo);
        S->has_ins.w[i >> 6] |= (uint64_t)1 << (i & 63);
    }
    return n;
}

/* Inserts points into the intervals that need them: a discriminant changes
 * sign, or both are positive at both ends and one is small. Two passes:
 * the intervals near an edge without a crossing first, so their points (no
 * edge among them) form one block [grid_n, *n_plain) for the cheaper
 * kernel instance without edge lanes; then those with a crossing. Returns
 * the number of samples. */
static int grid_insert(grid_build_t *G, int *n_plain)
{
    samples_t *S = G->S;
    const int grid_n = G->grid_n;
    const mask_t p1n = mask_next(&G->p1, grid_n), p2n = mask_next(&G->p2, grid_n);
    const mask_t qn = mask_next(&G->q, grid_n), nrn = mask_next(&G->nr, grid_n);
    int n = grid_n;
    *n_plain = grid_n;
    for (int j = 0; j < MASK_WORDS; j++)
        S->has_ins.w[j] = 0;
    for (int pass = 0; pass < 2; pass++) {
        if (pass == 1)
            *n_plain = n;
        for (int j = 0; j < MASK_WORDS; j++) {
            const uint64_t cross = (G->p1.w[j] ^ p1n.w[j]) | (G->p2.w[j] ^ p2n.w[j]);
            uint64_t busy = pass ? cross : G->q.w[j] & qn.w[j] & (G->nr.w[j] | nrn.w[j]) & ~cross;
            while (busy) {
                const int i = 64 * j + __builtin_ctzll(busy);
                busy &= busy - 1;
                const int ip = i + 1 == grid_n ? 0 : i + 1;
                if (!pass && !((G->work.w[j] >> (i & 63)) & 1u) && !tangent_reach(S, i, ip, G->h))
                    continue; /* near an edge, but the samples show no sign of a root */
                const double b = G->h * (i + 1);
                const base_t o = {S->phi[i], S->c[i], S->s[i]};
                double ins[2 + 2 * 2 * 3];
                unsigned char ins_edge[2 + 2 * 2 * 3];
                unsigned char kind = KIND_PLAIN; /* of the intervals after the inserted points */
                const int ni = interval_points(G, i, ip, &o, b, ins, ins_edge, &kind);
                n = insert_points(S, i, &o, b, ins, ins_edge, ni, kind, n);
            }
        }
    }
    return n;
}

/* Grazing: the smallest positive local minimum of a relative discriminant
 * on the regular grid. Only a minimum below NEAR_EDGE_REL matters to the
 * caller, so the rare samples below that bound (gz, from the mask pass:
 * walking every nr sample with the test as a branch cost more than the
 * rest of it) are the only ones tested; they are among those flagged nr
 * (NEAR_EDGE_REL * 1.01 < NEAR_REL). */
static double grid_min_rel(const grid_build_t *G)
{
    const ik_setup_t *k = G->k;
    const int grid_n = G->grid_n;
    const double *g1 = G->S->d1, *g2 = G->S->d2;
    double mr = INFINITY;
    for (int j = 0; j < MASK_WORDS; j++)
        for (uint64_t m = G->gz.w[j]; m; m &= m - 1) {
            const int i = 64 * j + __builtin_ctzll(m);
            const int im = i == 0 ? grid_n - 1 : i - 1, ip = i + 1 == grid_n ? 0 : i + 1;
            if (g1[i] > 0.0 && g1[i] <= g1[im] && g1[i] <= g1[ip] && g1[im] > 0.0 && g1[ip] > 0.0)
                mr = min_d(mr, g1[i] / k->ell2);
            if (g2[i] > 0.0 && g2[i] <= g2[im] && g2[i] <= g2[ip] && g2[im] > 0.0 && g2[ip] > 0.0)
                mr = min_d(mr, g2[i] / k->ax2);
        }
    return mr;
}

/* Evaluates the refined grid for a regular grid of grid_n points into S;
 * *min_rel gets the smallest positive local minimum of a relative
 * discriminant on the regular grid (how close the pose passes to a branch
 * edge without crossing it). */
static void build_grid(const ik_setup_t *k, int grid_n, samples_t *S, double *min_rel)
{
    grid_build_t G;
    G.k = k;
    G.S = S;
    G.grid_n = grid_n;
    G.h = 2.0 * M_PI / grid_n;
    G.i_ell2 = 1.0 / k->ell2;
    G.i_ax2 = 1.0 / k->ax2;
    grid_regular(S, grid_n, G.h);
    ik_eval_out_t out = samples_out(S, 0);
    out.edge = NULL; /* no edges among the regular samples */
    ik_eval_points(k, grid_n, S->c, S->s, &out);
    grid_masks(&G);
    int n_plain;
    const int n = grid_insert(&G, &n_plain);
    /* The intervals to scan: a valid start and work, or inserted points. */
    for (int j = 0; j < MASK_WORDS; j++)
        S->scan.w[j] = (G.valid.w[j] & G.work.w[j]) | S->has_ins.w[j];
    out = samples_out(S, grid_n);
    out.edge = NULL;
    ik_eval_points(k, n_plain - grid_n, S->c + grid_n, S->s + grid_n, &out);
    out = samples_out(S, n_plain);
    ik_eval_points(k, n - n_plain, S->c + n_plain, S->s + n_plain, &out);
    /* Validity comes with the scan bits; an edge point counts as valid with
     * its discriminant at 0 (it may round below). */
    *min_rel = grid_min_rel(&G);
    S->n = n;
}

/* Whether the cubic Hermite model of a smooth g on an interval (values ga,
 * gb, slopes times the length da, db, no sign change) has an interior
 * minimum of |g| that may reach zero (a close root pair or a tangential
 * root). */
static int hermite_suspect(double ga, double da, double gb, double db)
{
    const double sg = ga > 0.0 ? 1.0 : -1.0;
    if (!(sg * da < 0.0 && sg * db > 0.0))
        return 0; /* |g| has no interior minimum */
    const double gmn = min_d(fabs(ga), fabs(gb));
    double hmin = gmn;
    for (int j = 1; j < 16; j++) {
        const double t = j / 16.0, t2 = t * t, t3 = t2 * t;
        const double v = (2 * t3 - 3 * t2 + 1) * ga + (t3 - 2 * t2 + t) * da +
                         (-2 * t3 + 3 * t2) * gb + (t3 - t2) * db;
        hmin = min_d(hmin, sg * v);
    }
    return hmin < 0.5 * gmn || gmn < 0.01 * max_d(fabs(ga), fabs(gb));
}

/* Whether the cubic Hermite model of g on an interval (values ga, gb,
 * slopes times the length da, db) may hide roots that its end values do
 * not show: one end value is tiny, or at an interior critical point the
 * model comes closer to zero than both ends (either side of zero if the
 * ends differ in sign), or it has three roots. Looser than hermite_suspect
 * (the model in t is less certain; stress runs missed roots of tiny |f|
 * with the threshold at half the end value), and exact, as it decides
 * whether an edge interval gets clustered samples. */
static int cubic_suspect(double ga, double da, double gb, double db)
{
    const double gmn = min_d(fabs(ga), fabs(gb));
    if (gmn < 0.01 * max_d(fabs(ga), fabs(gb)))
        return 1;
    const int change = (ga > 0.0) != (gb > 0.0);
    /* g(t) = ga + da t + c2 t^2 + c3 t^3, g'(t) = da + 2 c2 t + 3 c3 t^2 */
    const double c2 = 3.0 * (gb - ga) - 2.0 * da - db, c3 = 2.0 * (ga - gb) + da + db;
    const double A = 3.0 * c3, B = 2.0 * c2, disc = B * B - 4.0 * A * da;
    /* No critical point in (0, 1): g' has no zero (disc < 0, monotone), or
     * its slopes at both ends have one sign and the vertex of g' lies
     * outside (0, 1), so g' keeps its sign (the common case, no sqrt or
     * division). The comparisons combine without short circuits: one
     * branch instead of a chain of unpredictable ones. */
    const double d1 = da + B + A; /* g'(1) */
    const int same = ((da > 0.0) & (d1 > 0.0)) | ((da < 0.0) & (d1 < 0.0));
    const int vout = ((A > 0.0) & ((B >= 0.0) | (-B >= 2.0 * A))) |
                     ((A < 0.0) & ((B <= 0.0) | (-B <= 2.0 * A)));
    const int mono = !(disc >= 0.0);
    if (mono | (same & vout))
        return 0;
    /* Bernstein form (control values ga, ga + da/3, gb - db/3, gb; the
     * cubic lies in their hull): without a sign change, inner control
     * values on the far side of gmn keep g there, so no critical point
     * dips below the nearer end; with one, a monotone control polygon
     * makes g monotone. Either way no square root, and the common
     * outcome (3 of 11 calls per pose came this far). */
    const double b1 = ga + da * (1.0 / 3.0), b2 = gb - db * (1.0 / 3.0);
    if (!change ? (ga > 0.0 ? (b1 >= gmn && b2 >= gmn) : (-b1 >= gmn && -b2 >= gmn))
                : (ga < 0.0 ? (ga < b1 && b1 < b2 && b2 < gb) : (ga > b1 && b1 > b2 && b2 > gb)))
        return 0;
    double tc[2];
    int nc = 0;
    if (A == 0.0) {
        if (B != 0.0)
            tc[nc++] = -da / B;
    } else {
        const double q = -0.5 * (B + (B < 0.0 ? -1.0 : 1.0) * sqrt(disc));
        tc[nc++] = q / A;
        if (q != 0.0)
            tc[nc++] = da / q;
    }
    double v[2];
    int nin = 0;
    for (int j = 0; j < nc; j++) {
        const double t = tc[j];
        if (!(t > 0.0 && t < 1.0))
            continue;
        v[nin] = ga + t * (da + t * (c2 + t * c3));
        if (change ? fabs(v[nin]) < gmn : (ga > 0.0 ? v[nin] : -v[nin]) < gmn)
            return 1;
        nin++;
    }
    return change && nin == 2 && (v[0] > 0.0) != (v[1] > 0.0);
}

/* Whether cubic_suspect says any of four branches is suspect (values ga,
 * gb, slopes da, db; a branch with a zero value is skipped): its tests
 * that rule a branch out without a square root (the quick test and the
 * Bernstein hull), two branches per SSE2 step with the same operations
 * (so the same outcomes); a branch they leave open takes cubic_suspect.
 * Nearly every edge interval rules all four out, so one call per interval
 * instead of four, without their unpredictable branches. */
typedef double v2d_rs __attribute__((vector_size(16)));
typedef long long v2l_rs __attribute__((vector_size(16)));
static int cubic_suspect4(const double ga[4], const double da[4], const double gb[4],
                          const double db[4])
{
    const v2d_rs zero = {0.0, 0.0};
    const v2l_rs absm = {0x7fffffffffffffffLL, 0x7fffffffffffffffLL};
    int open = 0;
    for (int h = 0; h < 4; h += 2) {
        v2d_rs a, b, sa, sb;
        memcpy(&a, ga + h, sizeof a);
        memcpy(&b, gb + h, sizeof b);
        memcpy(&sa, da + h, sizeof sa);
        memcpy(&sb, db + h, sizeof sb);
        const v2d_rs fa = (v2d_rs)((v2l_rs)a & absm), fb = (v2d_rs)((v2l_rs)b & absm);
        const v2l_rs lt = fa < fb, gt = fa > fb;
        const v2d_rs gmn = (v2d_rs)((lt & (v2l_rs)fa) | (~lt & (v2l_rs)fb));
        const v2d_rs gmx = (v2d_rs)((gt & (v2l_rs)fa) | (~gt & (v2l_rs)fb));
        const v2l_rs live = (a != zero) & (b != zero);
        const v2l_rs early = gmn < 0.01 * gmx;
        const v2l_rs apos = a > zero, change = apos ^ (b > zero);
        const v2d_rs c2 = 3.0 * (b - a) - 2.0 * sa - sb, c3 = 2.0 * (a - b) + sa + sb;
        const v2d_rs A = 3.0 * c3, B = 2.0 * c2, disc = B * B - 4.0 * A * sa;
        const v2d_rs d1 = sa + B + A;
        const v2l_rs same = ((sa > zero) & (d1 > zero)) | ((sa < zero) & (d1 < zero));
        const v2l_rs vout = ((A > zero) & ((B >= zero) | (-B >= 2.0 * A))) |
                            ((A < zero) & ((B <= zero) | (-B <= 2.0 * A)));
        const v2l_rs mono = ~(disc >= zero);
        const v2d_rs b1 = a + sa * (1.0 / 3.0), b2 = b - sb * (1.0 / 3.0);
        const v2l_rs hull = (apos & (b1 >= gmn) & (b2 >= gmn)) | (~apos & (-b1 >= gmn) & (-b2 >= gmn));
        const v2l_rs neg = a < zero;
        const v2l_rs mon = (neg & (a < b1) & (b1 < b2) & (b2 < b)) | (~neg & (a > b1) & (b1 > b2) & (b2 > b));
        const v2l_rs out = mono | (same & vout) | (~change & hull) | (change & mon);
        const v2l_rs o = live & (early | ~out);
        open |= (int)((o[0] & 1) | ((o[1] & 1) << 1)) << h;
    }
    for (int br = 0; br < 4; br++)
        if (((open >> br) & 1) && cubic_suspect(ga[br], da[br], gb[br], db[br]))
            return 1;
    return 0;
}

/* Follows up a suspect interior minimum of sg * f_br on [o, b]: a negative
 * minimum splits a root pair, a vanishing one is a tangential root. */
static void search_minimum(const ik_setup_t *k, const samples_t *S, const base_t *o, int ia,
                           int ib, double b, int br, double sg, jobs_t *Q,
                           ik_root_list_t *rl)
{
    double fmn;
    ik_eval_t at;
    memset(&at, 0, sizeof at); /* filled by minimise unless [a, b] is already tiny */
    const double xm = minimise(k, o, br, sg, o->phi, b, &fmn, &at);
    if (fmn < 0.0) {
        push_bracket(k, Q, rl, o, br, o->phi, S->f[br][ia], NAN, xm, at.f[br], NAN);
        push_bracket(k, Q, rl, o, br, xm, at.f[br], NAN, b, S->f[br][ib], NAN);
        return;
    }
    if (fmn < TANGENT_TOL) {
        double c, s;
        ik_rotate(o->c, o->s, xm - o->phi, &c, &s);
        push_root(k, Q, rl, xm, c, s, br, &at);
    }
}

/* Slopes (times the length) of branch br on [ia, ib], one end an edge, in
 * tau in [0, 1] with phi = a + len tau^2 from an edge at a, phi = b - len
 * (1 - tau)^2 towards an edge at b: the edge's t-slope times sqrt(len) and
 * 2 len f' at the regular end (T = sqrt(len), taken once per interval). */
static void t_slopes(const samples_t *S, int ia, int ib, int br, double len, double T,
                     double *da, double *db)
{
    const int ea = S->edge[ia] != 0;
    *da = ea ? T * S->df[br][ia] : 2.0 * len * S->df[br][ia];
    *db = ea ? 2.0 * len * S->df[br][ib] : -T * S->df[br][ib];
}

/* The refinement of a sign change of branch br on [o, b] (length len), one
 * end an edge (ea: the start): Newton in t from the cubic model's root in
 * tau (t_slopes). */
static void push_tedge_bracket(const ik_setup_t *k, jobs_t *Q, ik_root_list_t *rl,
                               const base_t *o, int br, int ea, double fa, double da, double fb,
                               double db, double b, double len)
{
    const double t = hermite_root(fa, da, fb, db);
    const double x0 = ea ? o->phi + len * t * t : b - len * (1.0 - t) * (1.0 - t);
    push_bracket_at(k, Q, rl, o, br, o->phi, fa, b, x0, ea ? o->phi : b);
}

/* Modes of search_interval: T_EDGE, one end is an edge with its t-slope
 * (sign changes start Newton from the cubic in t); T_TEST, with the
 * interior test in t as well. */
enum { MODE_PLAIN = 0, MODE_T_EDGE = 1, MODE_T_TEST = 2 };

/* Roots of branch br between samples ia and ib of S (ia valid). */
static void search_interval(const ik_setup_t *k, const samples_t *S, int ia, int ib, int br,
                            int mode, jobs_t *Q, ik_root_list_t *rl)
{
    const base_t o = {S->phi[ia], S->c[ia], S->s[ia]};
    const double fa = S->f[br][ia];
    if (fa == 0.0 || (S->edge[ia] && fabs(fa) <= TANGENT_TOL)) {
        ik_eval_t e;
        sample_eval(S, ia, &e);
        push_root(k, Q, rl, o.phi, o.c, o.s, br, &e);
        return;
    }
    if (!valid_at(S, ib))
        return;
    const double fb = S->f[br][ib];
    double b = S->phi[ib];
    if (b <= o.phi)
        b += 2.0 * M_PI;
    const double len = b - o.phi;
    if (mode & MODE_T_EDGE) {
        const int ea = S->edge[ia] != 0;
        double da, db;
        t_slopes(S, ia, ib, br, len, sqrt(len), &da, &db);
        if ((fa > 0.0) != (fb > 0.0)) {
            if (fb != 0.0)
                push_tedge_bracket(k, Q, rl, &o, br, ea, fa, da, fb, db, b, len);
            return;
        }
        if ((mode & MODE_T_TEST) && cubic_suspect(fa, da, fb, db))
            search_minimum(k, S, &o, ia, ib, b, br, fa > 0.0 ? 1.0 : -1.0, Q, rl);
        return;
    }
    if ((fa > 0.0) != (fb > 0.0)) {
        if (fb != 0.0)
            push_bracket(k, Q, rl, &o, br, o.phi, fa, S->edge[ia] ? NAN : S->df[br][ia], b, fb,
                         S->edge[ib] ? NAN : S->df[br][ib]);
        return;
    }
    /* No sign change: look for an interior minimum of |f| that could touch
     * or cross zero (a close root pair or a tangential root). */
    const double sg = fa > 0.0 ? 1.0 : -1.0;
    int suspect;
    if (S->edge[ia] || S->edge[ib]) {
        /* The slope diverges at a branch edge, so no Hermite model: suspect
         * when the edge value is small or the straight line from the
         * regular end reaches zero inside the interval. */
        const int reg = S->edge[ia] ? ib : ia, edg = S->edge[ia] ? ia : ib;
        const double fr = S->f[br][reg], dr = S->df[br][reg] * (S->edge[ia] ? -1.0 : 1.0);
        suspect = (S->edge[ia] && S->edge[ib]) || fabs(S->f[br][edg]) < 0.1 * fabs(fr) ||
                  (sg * dr < 0.0 && fabs(fr) < fabs(dr) * len);
    } else
        suspect = hermite_suspect(fa, S->df[br][ia] * len, fb, S->df[br][ib] * len);
    if (suspect)
        search_minimum(k, S, &o, ia, ib, b, br, sg, Q, rl);
}

static unsigned scan_bits(const samples_t *S, int ia, int ib)
{
    const int64_t ba = S->bits[ia], bb = S->bits[ib];
    return (unsigned)(((ba >> 4) | (ba ^ bb) | ((ba >> 8) & (bb >> 12))) & 0xF);
}

/* An interval [ia, ib] between a regular sample and a located edge: in t
 * each branch is smooth, so its cubic model tells whether roots may hide;
 * only then are samples clustered towards the edge (tau = 0.1, 0.3, 0.6). */
static void search_tedge(const ik_setup_t *k, samples_t *S, int ia, int ib, jobs_t *Q,
                         ik_root_list_t *rl)
{
    double b = S->phi[ib];
    if (b <= S->phi[ia])
        b += 2.0 * M_PI;
    const double a = S->phi[ia], len = b - a;
    const int ea = S->edge[ia] != 0;
    /* all four branches' t-slopes, with one square root */
    double da[4], db[4], fa4[4], fb4[4];
    const double T = sqrt(len);
    for (int br = 0; br < 4; br++) {
        t_slopes(S, ia, ib, br, len, T, &da[br], &db[br]);
        fa4[br] = S->f[br][ia];
        fb4[br] = S->f[br][ib];
    }
    const int sus = cubic_suspect4(fa4, da, fb4, db);
    if (!sus || S->n + 3 > MAX_PTS) {
        /* search_interval's MODE_T_EDGE on each branch (ib is valid) */
        const base_t o = {a, S->c[ia], S->s[ia]};
        for (int br = 0; br < 4; br++) {
            const double fa = S->f[br][ia], fb = S->f[br][ib];
            if (fa == 0.0 || (ea && fabs(fa) <= TANGENT_TOL)) {
                ik_eval_t e;
                sample_eval(S, ia, &e);
                push_root(k, Q, rl, o.phi, o.c, o.s, br, &e);
            } else if ((fa > 0.0) != (fb > 0.0) && fb != 0.0)
                push_tedge_bracket(k, Q, rl, &o, br, ea, fa, da[br], fb, db[br], b, len);
        }
        return;
    }
    const int n0 = S->n;
    static const double tau2[3] = {0.01, 0.09, 0.36};
    int idx[5] = {ia, n0, n0 + 1, n0 + 2, ib};
    for (int j = 0; j < 3; j++) {
        const double x = ea ? a + len * tau2[j] : b - len * tau2[2 - j];
        S->phi[n0 + j] = x;
        ik_rotate(S->c[ia], S->s[ia], x - a, &S->c[n0 + j], &S->s[n0 + j]);
        S->edge[n0 + j] = 0;
        S->kind[n0 + j] = KIND_PLAIN;
    }
    ik_eval_out_t out = samples_out(S, n0);
    out.edge = NULL;
    ik_eval_points(k, 3, S->c + n0, S->s + n0, &out);
    S->n = n0 + 3;
    for (int j = 0; j < 4; j++) {
        const int ja = idx[j], jb = idx[j + 1];
        if (!valid_at(S, ja))
            continue;
        const int mode = (ea && j == 0) || (!ea && j == 3) ? MODE_T_EDGE | MODE_T_TEST : MODE_PLAIN;
        const unsigned todo = mode != MODE_PLAIN || !valid_at(S, jb) ? 0xF : scan_bits(S, ja, jb);
        for (int br = 0; br < 4; br++)
            if ((todo >> br) & 1u)
                search_interval(k, S, ja, jb, br, mode, Q, rl);
    }
}

/* Roots between consecutive samples ia, ib of S (the scan's unit). */
static inline void scan_pair(const ik_setup_t *k, samples_t *S, int ia, int ib, int vb,
                             jobs_t *Q, ik_root_list_t *rl)
{
    /* Between two regular points only a zero at a, a sign change or an
     * interior minimum of |f| (decreasing at a, increasing at b) can hold a
     * root; the per-branch tests in search_interval are exactly these. */
    unsigned todo = 0xF;
    if (!S->edge[ia] && !(vb && S->edge[ib])) {
        const int64_t ba = S->bits[ia], bb = S->bits[ib];
        todo = vb ? (unsigned)(((ba >> 4) | (ba ^ bb) | ((ba >> 8) & (bb >> 12))) & 0xF)
                  : (unsigned)((ba >> 4) & 0xF); /* only a zero at a */
    }
    if (vb && S->kind[ia] == KIND_T_EDGE && !S->edge[ia] != !S->edge[ib])
        search_tedge(k, S, ia, ib, Q, rl);
    else
        for (; todo; todo &= todo - 1)
            search_interval(k, S, ia, ib, __builtin_ctz(todo), MODE_PLAIN, Q, rl);
}

/* Roots on a regular grid of grid_n points; returns min_rel of build_grid.
 * Intervals in phi order, each regular one followed by its inserted
 * points, so the roots come in phi order. */
static double find_roots(const ik_setup_t *k, ik_root_list_t *rl, int grid_n, samples_t *S)
{
    double min_rel;
    build_grid(k, grid_n, S, &min_rel);
    jobs_t Q;
    Q.n = 0;
    for (int j = 0; j < MASK_WORDS; j++)
        for (uint64_t m = S->scan.w[j]; m; m &= m - 1) {
            const int i = 64 * j + __builtin_ctzll(m);
            const int ip = i + 1 == grid_n ? 0 : i + 1;
            if (!((S->has_ins.w[j] >> (i & 63)) & 1u)) {
                /* a plain regular interval with a valid start */
                scan_pair(k, S, i, ip, valid_at(S, ip), &Q, rl);
                continue;
            }
            int ia = i, va = valid_at(S, i);
            const int lo = S->ins_lo[i], hi = lo + S->ins_n[i];
            for (int x = lo; x <= hi; x++) {
                const int ib = x < hi ? x : ip, vb = valid_at(S, ib);
                if (va)
                    scan_pair(k, S, ia, ib, vb, &Q, rl);
                ia = ib;
                va = vb;
            }
        }
    flush_jobs(k, &Q, rl);
    return min_rel;
}

void ik_find_all_roots(const ik_setup_t *k, ik_root_list_t *rl)
{
    samples_t S;
    rl->n = 0;
    const double min_rel = find_roots(k, rl, GRID_N, &S);
    /* Along each closed branch loop the roots of f come in pairs (the two
     * branches of a pair meet at the edges), so an odd total means a root
     * was missed between samples; a pose that grazes a branch edge can hide
     * a whole pair. Either way, search again on a four times finer grid. */
    if ((rl->n & 1) || min_rel < NEAR_EDGE_REL) {
        ik_root_list_t fine;
        fine.n = 0; /* no initialiser: only the first n entries are read */
        find_roots(k, &fine, GRID_N_FINE, &S);
        if (fine.n > rl->n)
            *rl = fine;
    }
}
