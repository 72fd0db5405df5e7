/* Whole-cycle polish: Ha & Byl's Algorithm 1 in joint space against the
 * timed whole cycle (rsp_cycle_polish.h). */
#include "rsp/rsp_cycle_polish.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "crawl_rng.h"
#include "rsp/rsp_clock.h"

#define MAX_MODES 8
/* The body's pacing exponents tried (the moving cycle's, rsp_crawl.h). */
static const double PACE_SCAN[] = {0.6, 0.7, 0.8, 0.9, 1.1, 1.25};

struct rsp_cycle_polish_work {
    int cap, n;
    double (*best)[RSP_LIMB_JOINTS], (*cand)[RSP_LIMB_JOINTS], (*base)[RSP_LIMB_JOINTS];
    int *part;
    double *t;   /* saturation times from the dense check (unused beyond it) */
    double *s;   /* each sample's place in the free part, 0..1 */
};

void rsp_cycle_polish_params_default(rsp_cycle_polish_params_t *p)
{
    if (!p)
        return;
    p->iterations = 120;
    p->modes = 3;
    p->step = 0.04;
    p->grow = 1.5;
    p->shrink = 0.9;
    p->min_factor = 0.05;
    p->seed = 1;
    p->scan_pace = 1;
}

int rsp_cycle_polish_work_create(int capacity, rsp_cycle_polish_work_t **out, rsp_err_t *err)
{
    if (!out || capacity < 8 || capacity > (1 << 22))
        return rsp_err_set(err, RSP_EINVAL, "cycle polish work: capacity %d outside 8..4194304", capacity);
    *out = NULL;
    rsp_cycle_polish_work_t *w = calloc(1, sizeof *w);
    if (!w)
        return rsp_err_set(err, RSP_ENOMEM, "cycle polish work: out of memory");
    const size_t c = (size_t)capacity;
    w->cap = capacity;
    w->best = malloc(sizeof *w->best * c);
    w->cand = malloc(sizeof *w->cand * c);
    w->base = malloc(sizeof *w->base * c);
    w->part = malloc(sizeof *w->part * c);
    w->t = malloc(sizeof *w->t * c);
    w->s = malloc(sizeof *w->s * c);
    if (!w->best || !w->cand || !w->base || !w->part || !w->t || !w->s) {
        rsp_cycle_polish_work_destroy(w);
        return rsp_err_set(err, RSP_ENOMEM, "cycle polish work: out of memory");
    }
    *out = w;
    return RSP_OK;
}

void rsp_cycle_polish_work_destroy(rsp_cycle_polish_work_t *w)
{
    if (!w)
        return;
    free(w->best);
    free(w->cand);
    free(w->base);
    free(w->part);
    free(w->t);
    free(w->s);
    free(w);
}

int rsp_cycle_polish_samples(const rsp_cycle_polish_work_t *w, const double (**q)[RSP_LIMB_JOINTS], const int **part)
{
    if (!w)
        return 0;
    if (q)
        *q = (const double(*)[RSP_LIMB_JOINTS])w->best;
    if (part)
        *part = w->part;
    return w->n;
}

static int check(const rsp_cycle_polish_params_t *p, rsp_err_t *err)
{
    if (p->iterations < 0 || p->iterations > 100000 || p->modes < 1 || p->modes > MAX_MODES)
        return rsp_err_set(err, RSP_EINVAL, "cycle polish: iterations %d (0..100000) or modes %d (1..%d) out of range",
                           p->iterations, p->modes, MAX_MODES);
    if (!(p->step > 0.0 && p->step <= 1.0) || !(p->grow >= 1.0 && p->grow <= 10.0) ||
        !(p->shrink > 0.0 && p->shrink <= 1.0) || !(p->min_factor > 0.0 && p->min_factor <= 1.0))
        return rsp_err_set(err, RSP_EINVAL, "cycle polish: step %g rad or grow/shrink/min_factor out of range",
                           p->step);
    return RSP_OK;
}

/* The cycle of a swing, timed; speed 0 when the swing or the cycle fails. */
static int speed_of(const rsp_model_t *m, const rsp_crawl_params_t *C, const rsp_swing_path_t *path,
                    const rsp_swing_obstacles_t *obs, rsp_cycle_polish_work_t *w, const double (*q)[RSP_LIMB_JOINTS],
                    rsp_crawl_plan_t *plan, double *speed, int *swing_failed, rsp_err_t *err)
{
    *speed = 0.0;
    *swing_failed = 0;
    rsp_swing_report_t sr;
    int rc = rsp_swing_verify_samples(m, &C->swing, obs, w->n, q, w->part, w->t, &sr, err);
    if (rc)
        return rc;
    if (!sr.feasible) {
        *swing_failed = 1;
        return RSP_OK;
    }
    rsp_crawl_report_t cr;
    rc = rsp_crawl_plan_build_samples(m, C, path, w->n, q, w->part, plan, &cr, err);
    if (rc == RSP_EINVAL) /* a sample set the builder refuses: not a candidate */
        return RSP_OK;
    if (rc)
        return rc;
    *speed = cr.feasible ? cr.speed_mps : 0.0;
    return RSP_OK;
}

int rsp_cycle_polish(const rsp_model_t *m, const rsp_crawl_params_t *params, const rsp_swing_path_t *path,
                     const rsp_swing_obstacles_t *obs, int n, const double (*q)[RSP_LIMB_JOINTS], const int *part,
                     const rsp_cycle_polish_params_t *cp, rsp_cycle_polish_work_t *w, rsp_crawl_plan_t *plan,
                     rsp_cycle_polish_report_t *rep, rsp_err_t *err)
{
    if (!m || !params || !path || !q || !part || !cp || !w || !plan || !rep)
        return rsp_err_set(err, RSP_EINVAL, "cycle polish: NULL argument");
    int rc = check(cp, err);
    if (rc)
        return rc;
    if (n < 3 || n > w->cap)
        return rsp_err_set(err, n > w->cap ? RSP_ERANGE : RSP_EINVAL, "cycle polish: %d samples (capacity %d)", n,
                           w->cap);
    const double t0 = rsp_clock_s();
    memset(rep, 0, sizeof *rep);
    rsp_crawl_params_t C = *params;
    C.timed_check = 0;
    w->n = n;
    /* the free part runs from the top of the lift (the last lift sample)
     * to the top of the lower (the last free sample; the lower's own
     * samples follow it), both fixed; s runs over it by sample index (the
     * polish's samples are uniform in its spline parameter) */
    int a = -1, b = -1;
    for (int i = 0; i < n; i++) {
        w->part[i] = part[i];
        memcpy(w->best[i], q[i], sizeof w->best[i]);
        memcpy(w->base[i], q[i], sizeof w->base[i]);
        if (part[i] == 1) {
            if (a < 0)
                a = i;
            b = i;
        }
    }
    if (a < 1 || b >= n - 1 || b - a < 2)
        return rsp_err_set(err, RSP_EINVAL, "cycle polish: the swing has no free part between lift and lower");
    a--; /* the top of the lift */
    for (int i = 0; i < n; i++)
        w->s[i] = i <= a ? 0.0 : i >= b ? 1.0 : (double)(i - a) / (double)(b - a);
    double v_best;
    int bad;
    if ((rc = speed_of(m, &C, path, obs, w, (const double(*)[RSP_LIMB_JOINTS])w->best, plan, &v_best, &bad, err)))
        return rc;
    if (!(v_best > 0.0))
        return rsp_err_set(err, RSP_EINVAL, "cycle polish: the start swing's cycle is infeasible");
    rep->speed_before = v_best;
    /* the body's pacing first (moving cycle): a scan of its exponent with
     * the swing as it is; as one more coordinate of the random search it
     * would get only about a 1/sqrt(22) share of each step */
    rep->pace = params->swing_pace;
    if (cp->scan_pace && C.swing_advance > 0.0)
        for (size_t k = 0; k < sizeof PACE_SCAN / sizeof PACE_SCAN[0]; k++) {
            double v;
            C.swing_pace = PACE_SCAN[k];
            if ((rc = speed_of(m, &C, path, obs, w, (const double(*)[RSP_LIMB_JOINTS])w->best, plan, &v, &bad, err)))
                return rc;
            if (v > v_best) {
                v_best = v;
                rep->pace = PACE_SCAN[k];
            }
        }
    C.swing_pace = rep->pace;
    const int K = cp->modes, nc = RSP_LIMB_JOINTS * K;
    double coef[RSP_LIMB_JOINTS * MAX_MODES] = {0}, cand[RSP_LIMB_JOINTS * MAX_MODES];
    uint64_t rng = cp->seed;
    double factor = 1.0;
    for (int it = 0; it < cp->iterations; it++) {
        double d[RSP_LIMB_JOINTS * MAX_MODES], norm = 0.0;
        for (int k = 0; k < nc; k++) {
            d[k] = crawl_rng_gauss(&rng);
            norm += d[k] * d[k];
        }
        norm = sqrt(norm);
        for (int k = 0; k < nc; k++)
            cand[k] = coef[k] + factor * cp->step * d[k] / norm;
        for (int i = 0; i < n; i++)
            for (int j = 0; j < RSP_LIMB_JOINTS; j++) {
                double dq = 0.0;
                if (i > a && i < b)
                    for (int k = 0; k < K; k++)
                        dq += cand[j * K + k] * sin((k + 1) * M_PI * w->s[i]);
                w->cand[i][j] = w->base[i][j] + dq;
            }
        double v;
        if ((rc = speed_of(m, &C, path, obs, w, (const double(*)[RSP_LIMB_JOINTS])w->cand, plan, &v, &bad, err)))
            return rc;
        rep->iterations = it + 1;
        rep->rejected_swing += bad;
        if (v > v_best) {
            v_best = v;
            memcpy(coef, cand, sizeof coef);
            memcpy(w->best, w->cand, sizeof *w->best * (size_t)n);
            rep->accepted++;
            factor = fmin(1.0, factor * cp->grow);
        } else {
            factor = fmax(cp->min_factor, factor * cp->shrink);
        }
    }
    rep->speed_after = v_best;
    /* leave the best cycle in the plan */
    double v;
    if ((rc = speed_of(m, &C, path, obs, w, (const double(*)[RSP_LIMB_JOINTS])w->best, plan, &v, &bad, err)))
        return rc;
    rep->seconds = rsp_clock_s() - t0;
    return RSP_OK;
}
