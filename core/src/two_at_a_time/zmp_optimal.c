/* The shape search of the fastest re-timed two-at-a-time gait
 * (rsp_zmp_optimal.h): a compass search (Kolda, Lewis & Torczon, "Optimization
 * by direct search", SIAM Review 2003, sec. 3) over step length and the
 * nominal phase times. */
#include "rsp/rsp_zmp_optimal.h"
#include "rsp/rsp_clock.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

void rsp_zmp_optimal_params_default(rsp_zmp_optimal_params_t *p)
{
    if (!p)
        return;
    memset(p, 0, sizeof *p);
    static const double lo[RSP_ZMP_SHAPES] = {0.06, 0.3, 0.1, 0.1}, hi[RSP_ZMP_SHAPES] = {0.34, 3.0, 1.5, 0.45};
    static const double st[RSP_ZMP_SHAPES] = {NAN, NAN, 0.4, 0.3}, step[RSP_ZMP_SHAPES] = {0.04, 0.2, 0.15, 0.05};
    memcpy(p->lo, lo, sizeof lo);
    memcpy(p->hi, hi, sizeof hi);
    memcpy(p->start, st, sizeof st);
    memcpy(p->step, step, sizeof step);
    p->min_step_share = 0.2;
    p->scan_points = 5;
    p->swing_overlap = 1.0;
    p->cycles = 3;
    p->max_evals = 40;
}

void rsp_zmp_optimal_shape(const double x[RSP_ZMP_SHAPES], double dt, double overlap, rsp_zmp_gait_params_t *P)
{
    const double ts = fmax(dt, dt * round(x[RSP_ZMP_SHAPE_TS] / dt));
    rsp_zmp_timing_default(&P->timing, RSP_ZMP_TIMING_OPTIMAL);
    P->timing.step_height = P->legs.step_height;
    P->timing.t_swing = ts;
    P->timing.t_transfer = dt * round(x[RSP_ZMP_SHAPE_K] * ts / dt);
    P->timing.lift_share = x[RSP_ZMP_SHAPE_F];
    P->step_length = x[RSP_ZMP_SHAPE_L];
    P->swing_overlap = overlap;
}

typedef struct search {
    rsp_zmp_plan_t *plan;
    rsp_zmp_gait_params_t P;
    const rsp_zmp_optimal_params_t *o;
    rsp_zmp_optimal_result_t *res;
    double best[RSP_ZMP_SHAPES], best_speed;
    char last_reason[200];
} search_t;

/* Evaluate a shape (clamped to the bounds); keeps the best. speed: 0 when
 * infeasible. Returns 0 or a build error that is not a verdict. */
static int eval(search_t *S, const double xin[RSP_ZMP_SHAPES], double *speed, rsp_err_t *err)
{
    double x[RSP_ZMP_SHAPES];
    for (int i = 0; i < RSP_ZMP_SHAPES; i++)
        x[i] = fmin(fmax(xin[i], S->o->lo[i]), S->o->hi[i]);
    rsp_zmp_optimal_shape(x, S->P.preview.dt, S->o->swing_overlap, &S->P);
    rsp_zmp_gait_report_t r;
    rsp_err_t e;
    rsp_err_clear(&e);
    const int rc = rsp_zmp_plan_build(S->plan, &S->P, &r, &e);
    S->res->evals++;
    *speed = 0.0;
    if (rc == RSP_EINVAL || rc == RSP_ERANGE) { /* a shape the builder refuses: not a candidate */
        snprintf(S->last_reason, sizeof S->last_reason, "%.190s", e.message);
        return RSP_OK;
    }
    if (rc) {
        if (err)
            *err = e;
        return rc;
    }
    if (!r.feasible) {
        snprintf(S->last_reason, sizeof S->last_reason, "L %.3f m: %.170s", x[RSP_ZMP_SHAPE_L], r.reason);
        return RSP_OK;
    }
    S->res->feasible_evals++;
    *speed = r.speed_mps;
    if (r.speed_mps > S->best_speed) {
        S->best_speed = r.speed_mps;
        memcpy(S->best, x, sizeof S->best);
        S->res->found = 1;
        memcpy(S->res->shape, x, sizeof x);
        S->res->speed_mps = r.speed_mps;
        S->res->cycle = r.phases.cycle;
        S->res->limit_use = r.limit_use;
        S->res->timing = S->P.timing;
        S->res->step_length = x[RSP_ZMP_SHAPE_L];
    }
    return RSP_OK;
}

int rsp_zmp_optimal_search(rsp_zmp_plan_t *plan, const rsp_zmp_gait_params_t *base,
                           const rsp_zmp_optimal_params_t *o, rsp_zmp_optimal_result_t *res, rsp_err_t *err)
{
    if (!plan || !base || !o || !res)
        return rsp_err_set(err, RSP_EINVAL, "zmp optimal: NULL argument");
    memset(res, 0, sizeof *res);
    const double t0 = rsp_clock_s();
    for (int i = 0; i < RSP_ZMP_SHAPES; i++)
        if (!(o->lo[i] > 0.0 && o->hi[i] >= o->lo[i] && isfinite(o->hi[i])) || !(o->step[i] > 0.0) ||
            !isfinite(o->step[i]))
            return rsp_err_set(err, RSP_EINVAL, "zmp optimal: bounds or step of shape parameter %d out of range", i);
    if (o->scan_points < 1 || o->scan_points > 100 || o->max_evals < 1 || o->max_evals > 100000 || o->cycles < 1 ||
        o->cycles > 100 || !(o->min_step_share > 0.0 && o->min_step_share <= 1.0) ||
        !(o->swing_overlap >= 0.0 && o->swing_overlap <= 1.0))
        return rsp_err_set(err, RSP_EINVAL, "zmp optimal: scan_points, max_evals, cycles, min_step_share or "
                                            "swing_overlap out of range");
    if (!(base->legs.v_max > 0.0) || !isfinite(base->legs.v_max))
        return rsp_err_set(err, RSP_EINVAL, "zmp optimal: v_max %g", base->legs.v_max);
    search_t S;
    memset(&S, 0, sizeof S);
    S.plan = plan;
    S.P = *base;
    S.P.cycles = o->cycles;
    S.P.steady_only = 1;
    S.o = o;
    S.res = res;
    double x[RSP_ZMP_SHAPES];
    memcpy(x, o->start, sizeof x);
    if (isnan(x[RSP_ZMP_SHAPE_TS]))
        x[RSP_ZMP_SHAPE_TS] = 0.7 * 1.62 / base->legs.v_max;
    int rc;
    /* The scan of L picks the start (unless given). */
    if (isnan(x[RSP_ZMP_SHAPE_L])) {
        double bestv = -1.0, bestL = o->hi[RSP_ZMP_SHAPE_L];
        for (int i = 0; i < o->scan_points && res->evals < o->max_evals; i++) {
            double y[RSP_ZMP_SHAPES];
            memcpy(y, x, sizeof y);
            y[RSP_ZMP_SHAPE_L] = o->scan_points == 1 ? o->hi[RSP_ZMP_SHAPE_L]
                                                     : o->lo[RSP_ZMP_SHAPE_L] + (o->hi[RSP_ZMP_SHAPE_L] -
                                                                                 o->lo[RSP_ZMP_SHAPE_L]) *
                                                                                    i / (o->scan_points - 1);
            double v;
            if ((rc = eval(&S, y, &v, err)))
                return rc;
            if (v > bestv) {
                bestv = v;
                bestL = y[RSP_ZMP_SHAPE_L];
            }
        }
        x[RSP_ZMP_SHAPE_L] = bestL;
    }
    double fx;
    if (S.best_speed > 0.0) {
        memcpy(x, S.best, sizeof x);
        fx = S.best_speed;
    } else if ((rc = eval(&S, x, &fx, err))) {
        return rc;
    }
    double step[RSP_ZMP_SHAPES];
    memcpy(step, o->step, sizeof step);
    while (res->evals < o->max_evals) {
        int improved = 0;
        for (int i = 0; i < RSP_ZMP_SHAPES && res->evals < o->max_evals; i++)
            for (int sgn = 1; sgn >= -1; sgn -= 2) {
                double y[RSP_ZMP_SHAPES];
                memcpy(y, x, sizeof y);
                y[i] += sgn * step[i];
                if (y[i] < o->lo[i] - 1e-12 || y[i] > o->hi[i] + 1e-12 || res->evals >= o->max_evals)
                    continue;
                double v;
                if ((rc = eval(&S, y, &v, err)))
                    return rc;
                if (v > fx * (1.0 + 1e-4)) {
                    memcpy(x, y, sizeof x);
                    fx = v;
                    improved = 1;
                    break;
                }
            }
        if (!improved) {
            int small = 1;
            for (int i = 0; i < RSP_ZMP_SHAPES; i++) {
                step[i] *= 0.5;
                small &= step[i] < o->min_step_share * o->step[i];
            }
            if (small)
                break;
        }
    }
    if (!res->found)
        snprintf(res->reason, sizeof res->reason, "no feasible shape in %d candidates; last: %.150s", res->evals,
                 S.last_reason);
    res->seconds = rsp_clock_s() - t0;
    return RSP_OK;
}

void rsp_zmp_optimal_apply(const rsp_zmp_optimal_result_t *r, const rsp_zmp_optimal_params_t *o,
                           rsp_zmp_gait_params_t *P)
{
    if (!r || !o || !P)
        return;
    P->timing = r->timing;
    P->step_length = r->step_length;
    P->swing_overlap = o->swing_overlap;
    P->steady_only = 0;
}
