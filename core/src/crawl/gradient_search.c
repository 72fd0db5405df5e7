/* Randomized gradient search, Algorithm 1 of Ha & Byl (rsp_gradient_search.h). */
#include "rsp/rsp_gradient_search.h"

#include <math.h>
#include <string.h>

#include "crawl_rng.h"

void rsp_gradient_params_default(rsp_gradient_params_t *p)
{
    if (!p)
        return;
    p->iterations = 300;
    p->seed = 1;
    p->step_xyz = 0.01;
    p->step_angle = 0.05;
    p->y_shift_max = 0.005;
    p->grow = 1.5;
    p->shrink = 0.9;
    p->min_factor = 0.05;
    p->max_pitch = 0.6;
}

int rsp_heuristic_swing(const rsp_swing_params_t *sw, double xs, double xe, double y, double bulge, double yaw,
                        double yaw_end, int n, rsp_swing_path_t *out)
{
    if (!sw || !out || n < 3 || n > RSP_SWING_MAX_WAYPOINTS || !isfinite(xs) || !isfinite(xe) ||
        !isfinite(y) || !isfinite(bulge) || !isfinite(yaw) || !isfinite(yaw_end) || !(xe > xs))
        return RSP_EINVAL;
    memset(out, 0, sizeof *out);
    out->n = n;
    const double z = sw->ground_z + sw->step_height;
    for (int i = 0; i < n; i++) {
        const double f = (double)i / (n - 1);
        out->w[i][0] = xs + f * (xe - xs);
        out->w[i][1] = y - bulge * sin(M_PI * f); /* outward = away from the body (FR: -y) */
        out->w[i][2] = z;
        out->w[i][3] = yaw + f * (yaw_end - yaw);
        out->w[i][4] = 0.0;
    }
    out->foot_yaw = 0.5 * (yaw + yaw_end);
    return RSP_OK;
}

static int check(const rsp_gradient_params_t *p, rsp_err_t *err)
{
    if (p->iterations < 0 || p->iterations > 1000000)
        return rsp_err_set(err, RSP_EINVAL, "gradient: iterations %d outside 0..1000000", p->iterations);
    if (!(p->step_xyz > 0.0 && p->step_xyz <= 0.2) || !(p->step_angle > 0.0 && p->step_angle <= 1.0))
        return rsp_err_set(err, RSP_EINVAL, "gradient: steps %g m / %g rad out of range", p->step_xyz, p->step_angle);
    if (!(p->y_shift_max >= 0.0 && p->y_shift_max <= 0.05))
        return rsp_err_set(err, RSP_EINVAL, "gradient: y_shift_max %g outside [0, 0.05] m", p->y_shift_max);
    if (!(p->grow >= 1.0 && p->grow <= 10.0) || !(p->shrink > 0.0 && p->shrink <= 1.0) ||
        !(p->min_factor > 0.0 && p->min_factor <= 1.0) || !(p->max_pitch >= 0.0 && p->max_pitch <= 1.5))
        return rsp_err_set(err, RSP_EINVAL, "gradient: grow/shrink/min_factor/max_pitch out of range");
    return RSP_OK;
}

/* Evaluate a path as a whole cycle; speed 0 when infeasible. */
static int speed_of(const rsp_model_t *m, const rsp_crawl_params_t *c, const rsp_swing_path_t *path,
                    rsp_crawl_plan_t *plan, rsp_crawl_report_t *rep, double *speed, rsp_err_t *err)
{
    const int rc = rsp_crawl_plan_build(m, c, path, NULL, plan, rep, err);
    if (rc == RSP_EINVAL || rc == RSP_ERANGE) {
        /* A perturbed path the builder rejects as input (e.g. a wild
         * waypoint): simply not a candidate. */
        *speed = 0.0;
        rep->feasible = 0;
        return RSP_OK;
    }
    if (rc)
        return rc;
    *speed = rep->feasible ? rep->speed_mps : 0.0;
    return RSP_OK;
}

/* One candidate start of a scan: keep the fastest feasible cycle; while none
 * is feasible, the fastest one whose swing is feasible and only a cycle
 * check (COM, clearance) fails, a start the search can often repair. */
static int try_start(const rsp_model_t *m, const rsp_crawl_params_t *c, const rsp_swing_path_t *h,
                     rsp_crawl_plan_t *plan, rsp_swing_path_t *out, double *speed, double *fallback, rsp_err_t *err)
{
    rsp_crawl_report_t r;
    const int rc = rsp_crawl_plan_build(m, c, h, NULL, plan, &r, err);
    if (rc)
        return rc;
    if (r.feasible && r.speed_mps > *speed) {
        *speed = r.speed_mps;
        *out = *h;
    } else if (!r.feasible && *speed == 0.0 && r.cycle_time > 0.0 && r.speed_mps > *fallback) {
        *fallback = r.speed_mps;
        *out = *h;
    }
    return RSP_OK;
}

int rsp_heuristic_swing_scan(const rsp_model_t *m, const rsp_crawl_params_t *c, double L, double x0, double x1,
                             double dx, double y, double bulge, int n, int yaw_count, rsp_crawl_plan_t *plan,
                             rsp_swing_path_t *out, double *speed, rsp_err_t *err)
{
    if (!m || !c || !plan || !out || !speed || yaw_count < 1 || yaw_count > 720)
        return rsp_err_set(err, RSP_EINVAL, "heuristic: NULL argument or yaw_count %d outside 1..720", yaw_count);
    if (!(L > 0.0) || !isfinite(x0) || !(x1 >= x0) || !(dx > 0.0) || (x1 - x0) / dx > 10000.0)
        return rsp_err_set(err, RSP_EINVAL, "heuristic: bad scan (L %g, x %g..%g step %g)", L, x0, x1, dx);
    *speed = 0.0;
    if (rsp_heuristic_swing(&c->swing, x0, x0 + L, y, bulge, 0.0, 0.0, n, out))
        return rsp_err_set(err, RSP_EINVAL, "heuristic: bad path parameters (y %g, bulge %g, n %d)", y, bulge, n);
    double fallback = 0.0;
    for (int i = 0; x0 + i * dx <= x1 + 1e-9; i++)
        for (int k = 0; k < yaw_count; k++) {
            const double xs = x0 + i * dx;
            rsp_swing_path_t h;
            const double yaw = -M_PI + 2.0 * M_PI * k / yaw_count;
            rsp_heuristic_swing(&c->swing, xs, xs + L, y, bulge, yaw, yaw, n, &h);
            const int rc = try_start(m, c, &h, plan, out, speed, &fallback, err);
            if (rc)
                return rc;
        }
    return RSP_OK;
}

int rsp_heuristic_swing_linear_scan(const rsp_model_t *m, const rsp_crawl_params_t *c, double L, double xs,
                                    double y, double bulge, int n, int yaw_count, rsp_crawl_plan_t *plan,
                                    rsp_swing_path_t *out, double *speed, rsp_err_t *err)
{
    if (!m || !c || !plan || !out || !speed || yaw_count < 1 || yaw_count > 180 || !(L > 0.0))
        return rsp_err_set(err, RSP_EINVAL, "heuristic: bad linear-yaw scan (L %g, yaw_count %d)", L, yaw_count);
    *speed = 0.0;
    if (rsp_heuristic_swing(&c->swing, xs, xs + L, y, bulge, 0.0, 0.0, n, out))
        return rsp_err_set(err, RSP_EINVAL, "heuristic: bad path parameters (x %g, y %g, bulge %g, n %d)", xs, y,
                           bulge, n);
    double fallback = 0.0;
    for (int a = 0; a < yaw_count; a++)
        for (int b = 0; b < yaw_count; b++) {
            const double ya = -M_PI + 2.0 * M_PI * a / yaw_count;
            /* The end yaw within pi of the start: the short way round. */
            const double yb = ya + remainder(2.0 * M_PI * (b - a) / yaw_count, 2.0 * M_PI);
            rsp_swing_path_t h;
            rsp_heuristic_swing(&c->swing, xs, xs + L, y, bulge, ya, yb, n, &h);
            const int rc = try_start(m, c, &h, plan, out, speed, &fallback, err);
            if (rc)
                return rc;
        }
    return RSP_OK;
}

int rsp_gradient_search(const rsp_model_t *m, const rsp_crawl_params_t *c, const rsp_swing_path_t *start,
                        const rsp_gradient_params_t *p, rsp_crawl_plan_t *plan, rsp_swing_path_t *best,
                        rsp_gradient_report_t *rep, rsp_err_t *err)
{
    if (!m || !c || !start || !p || !plan || !best || !rep)
        return rsp_err_set(err, RSP_EINVAL, "gradient: NULL argument");
    int rc = check(p, err);
    if (rc)
        return rc;
    if (start->n < 2 || start->n > RSP_SWING_MAX_WAYPOINTS)
        return rsp_err_set(err, RSP_EINVAL, "gradient: %d waypoints", start->n);
    memset(rep, 0, sizeof *rep);
    *best = *start;
    rsp_crawl_report_t cr;
    double v_best = 0.0;
    if ((rc = speed_of(m, c, start, plan, &cr, &v_best, err)))
        return rc;
    rep->start_feasible = v_best > 0.0;
    rep->speed_start = v_best;
    if (v_best > 0.0)
        rep->best = cr;
    const double y0 = start->w[0][1];
    uint64_t rng = p->seed;
    double factor = 1.0;
    const int n = start->n;
    for (int it = 0; it < p->iterations; it++) {
        rsp_swing_path_t cand = *best;
        /* One random direction over all moving coordinates, normalised in
         * the scaled units (a unit Gaussian direction in R^k). */
        double d[RSP_SWING_MAX_WAYPOINTS][RSP_SWING_DIM] = {{0}}, dy = 0.0, norm = 0.0;
        for (int i = 0; i < n; i++)
            for (int k = 0; k < RSP_SWING_DIM; k++) {
                const int end = (i == 0 || i == n - 1);
                if (end && k != 3)
                    continue;
                d[i][k] = crawl_rng_gauss(&rng);
                norm += d[i][k] * d[i][k];
            }
        if (p->y_shift_max > 0.0) {
            dy = crawl_rng_gauss(&rng);
            norm += dy * dy;
        }
        norm = sqrt(norm);
        if (!(norm > 0.0))
            continue;
        for (int i = 0; i < n; i++)
            for (int k = 0; k < RSP_SWING_DIM; k++) {
                const double scale = k < 3 ? p->step_xyz : p->step_angle;
                cand.w[i][k] += factor * scale * d[i][k] / norm;
            }
        if (p->y_shift_max > 0.0) {
            double ny = cand.w[0][1] + factor * p->step_xyz * dy / norm;
            if (fabs(ny - y0) > p->y_shift_max) /* reflect back inside the allowed band */
                ny = y0 + copysign(p->y_shift_max, ny - y0) - (ny - y0 - copysign(p->y_shift_max, ny - y0));
            cand.w[0][1] = cand.w[n - 1][1] = ny;
        }
        /* The search space's walls: interior waypoints reflect off the
         * standoff height (most good paths run along it, so a plain random
         * step would almost always dip below somewhere) and stay within
         * the pitch bound. */
        const double ztop = c->swing.ground_z + c->swing.step_height;
        for (int i = 1; i < n - 1; i++) {
            if (cand.w[i][2] < ztop)
                cand.w[i][2] = 2.0 * ztop - cand.w[i][2];
            if (fabs(cand.w[i][4]) > p->max_pitch)
                cand.w[i][4] = copysign(p->max_pitch, cand.w[i][4]);
        }
        /* Keep the sole heading centred on the yaw range (q7 = yaw - foot_yaw). */
        double lo = INFINITY, hi = -INFINITY;
        for (int i = 0; i < n; i++) {
            lo = fmin(lo, cand.w[i][3]);
            hi = fmax(hi, cand.w[i][3]);
        }
        cand.foot_yaw = 0.5 * (lo + hi);
        double v;
        if ((rc = speed_of(m, c, &cand, plan, &cr, &v, err)))
            return rc;
        rep->iterations = it + 1;
        if (v > v_best) {
            *best = cand;
            v_best = v;
            rep->best = cr;
            rep->accepted++;
            factor = fmin(1.0, factor * p->grow);
        } else {
            factor = fmax(p->min_factor, factor * p->shrink);
        }
    }
    rep->speed_best = v_best;
    /* Leave the best cycle in the plan. */
    if (v_best > 0.0 && (rc = speed_of(m, c, best, plan, &cr, &v_best, err)))
        return rc;
    return RSP_OK;
}
