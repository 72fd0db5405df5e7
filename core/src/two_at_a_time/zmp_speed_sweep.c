/* Need and speed of the two-at-a-time gait over step lengths, the timing
 * calibration and the comparison with the crawl (rsp_zmp_sweep.h; Ha & Byl
 * Figs. 7 and 12). */
#include "rsp/rsp_zmp_sweep.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

int rsp_zmp_steady_cycles(const rsp_zmp_gait_params_t *base, double L, int *cycles, rsp_err_t *err)
{
    rsp_zmp_phases_t ph;
    const int rc = rsp_zmp_timing_eval(&base->timing, L, &ph, err);
    if (rc)
        return rc;
    const double h = base->preview.horizon;
    if (!(h > 0.0) || !isfinite(h) || !(ph.cycle > 0.0))
        return rsp_err_set(err, RSP_EINVAL, "zmp sweep: preview horizon %g s or cycle %g s not positive", h,
                           ph.cycle);
    const double c = 2.0 * ceil(h / ph.cycle) + 3.0;
    if (c > 10000.0)
        return rsp_err_set(err, RSP_EINVAL, "zmp sweep: a %.4f s cycle needs too many cycles", ph.cycle);
    *cycles = (int)c;
    return RSP_OK;
}

int rsp_zmp_need_sweep(rsp_zmp_plan_t *plan, const rsp_zmp_gait_params_t *base, const double *L, int n,
                       rsp_zmp_sweep_point_t *out, rsp_err_t *err)
{
    if (!plan || !base || !L || n < 1 || !out)
        return rsp_err_set(err, RSP_EINVAL, "zmp sweep: NULL argument or no step length");
    for (int i = 0; i < n; i++) {
        rsp_zmp_gait_params_t P = *base;
        P.step_length = L[i];
        int rc = rsp_zmp_steady_cycles(&P, L[i], &P.cycles, err);
        if (rc)
            return rc;
        rsp_zmp_gait_report_t r;
        if ((rc = rsp_zmp_plan_build(plan, &P, &r, err)))
            return rc;
        rsp_zmp_sweep_point_t *o = &out[i];
        memset(o, 0, sizeof *o);
        o->step_length = L[i];
        o->feasible = r.feasible;
        o->need = r.feasible ? r.peak_joint_speed_steady : NAN;
        o->need_whole = r.feasible ? r.peak_joint_speed : NAN;
        o->speed_mps = r.phases.speed;
        o->phases = r.phases;
        o->zmp_bias_x = r.zmp_bias[0];
        o->zmp_std_x = r.zmp_std[0];
        o->min_zmp_margin = r.min_zmp_margin_steady;
        if (!r.feasible)
            snprintf(o->reason, sizeof o->reason, "%.159s", r.reason);
    }
    return RSP_OK;
}

int rsp_zmp_best_at_limit(const rsp_zmp_sweep_point_t *pts, int n, double v_limit)
{
    int best = -1;
    for (int i = 0; i < n; i++)
        if (pts[i].feasible && pts[i].need <= v_limit && (best < 0 || pts[i].speed_mps > pts[best].speed_mps))
            best = i;
    return best;
}

int rsp_zmp_min_need(const rsp_zmp_sweep_point_t *pts, int n)
{
    int best = -1;
    for (int i = 0; i < n; i++)
        if (pts[i].feasible && (best < 0 || pts[i].need < pts[best].need))
            best = i;
    return best;
}

/* Minimum need of a sweep at time constant c (NAN if nothing is feasible). */
static int min_need_at(rsp_zmp_plan_t *plan, const rsp_zmp_gait_params_t *base, const double *L, int n, double c,
                       rsp_zmp_sweep_point_t *out, double *need, rsp_err_t *err)
{
    rsp_zmp_gait_params_t P = *base;
    P.timing.c = c;
    const int rc = rsp_zmp_need_sweep(plan, &P, L, n, out, err);
    if (rc)
        return rc;
    const int i = rsp_zmp_min_need(out, n);
    *need = i < 0 ? NAN : out[i].need;
    return RSP_OK;
}

int rsp_zmp_calibrate_sqrt(rsp_zmp_plan_t *plan, const rsp_zmp_gait_params_t *base, const double *L, int n,
                           double target, double c_lo, double c_hi, double rel_tol, double *c_out,
                           rsp_zmp_sweep_point_t *out, rsp_err_t *err)
{
    if (!base || base->timing.rule != RSP_ZMP_TIMING_SQRT || !c_out || !(target > 0.0) || !(c_lo > 0.0) ||
        !(c_hi > c_lo) || !(rel_tol > 0.0) || !isfinite(c_hi) || !isfinite(target))
        return rsp_err_set(err, RSP_EINVAL, "zmp calibration: needs the sqrt rule, target > 0, 0 < c_lo < c_hi, "
                                            "rel_tol > 0");
    double n_lo, n_hi;
    int rc = min_need_at(plan, base, L, n, c_lo, out, &n_lo, err);
    if (!rc)
        rc = min_need_at(plan, base, L, n, c_hi, out, &n_hi, err);
    if (rc)
        return rc;
    if (!(n_lo >= target && n_hi <= target))
        return rsp_err_set(err, RSP_ENOCONVERGE,
                           "zmp calibration: the minimum need is %.4f rad/s at c = %g and %.4f at c = %g; "
                           "%.4f is not between them",
                           n_lo, c_lo, n_hi, c_hi, target);
    double lo = c_lo, hi = c_hi;
    for (int it = 0; it < 60 && hi - lo > rel_tol * hi; it++) {
        const double mid = 0.5 * (lo + hi);
        double nm;
        if ((rc = min_need_at(plan, base, L, n, mid, out, &nm, err)))
            return rc;
        if (nm > target)
            lo = mid;
        else
            hi = mid;
    }
    *c_out = 0.5 * (lo + hi);
    double nm;
    return min_need_at(plan, base, L, n, *c_out, out, &nm, err);
}

int rsp_zmp_compare(const rsp_zmp_sweep_point_t *pts, int n, double crawl_mps_per_rad_s, const double *V, int m,
                    double *zmp_mps, double *crawl_mps, double (*windows)[2], int max_windows)
{
    int nw = 0, open = 0;
    double prev_d = 0.0;
    for (int i = 0; i < m; i++) {
        const int b = rsp_zmp_best_at_limit(pts, n, V[i]);
        const double z = b < 0 ? 0.0 : pts[b].speed_mps, c = crawl_mps_per_rad_s * V[i];
        if (zmp_mps)
            zmp_mps[i] = z;
        if (crawl_mps)
            crawl_mps[i] = c;
        const double d = z - c;
        /* crossing between grid points i-1 and i, interpolated linearly */
        const double x = i > 0 ? V[i - 1] + (V[i] - V[i - 1]) * prev_d / (prev_d - d) : V[0];
        if (d > 0.0 && !open) {
            open = 1;
            if (nw < max_windows)
                windows[nw][0] = i > 0 ? x : V[0];
        } else if (d <= 0.0 && open) {
            open = 0;
            if (nw < max_windows)
                windows[nw][1] = x;
            nw++;
        }
        prev_d = d;
    }
    if (open) {
        if (nw < max_windows)
            windows[nw][1] = V[m - 1];
        nw++;
    }
    return nw < max_windows ? nw : max_windows;
}
