/* The two-at-a-time plan re-timed by the time scaling (the OPTIMAL timing
 * rule, rsp_zmp_gait.h): reachability analysis (Pham & Pham 2018) over the
 * plan's own samples, then the 1 ms check. */
#include "zmp_gait_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static int add_sample(rsp_zmp_plan_t *p, int k)
{
    const double body[4] = {p->body[k][0], p->body[k][1], p->body_z, 0.0};
    return rsp_timed_path_add(p->tp, body, p->q[k], p->stance[k], p->phase[k], 0);
}

/* The re-timed steady cycle's phase times: the mean of the two swings and of
 * the two transfers, the lift from the nominal lift's end in swing A. */
static void steady_phases(const rsp_zmp_plan_t *p, const rsp_zmp_gait_report_t *r, rsp_zmp_phases_t *o)
{
    double sum[4] = {0, 0, 0, 0};
    int first_a = -1;
    for (int k = r->steady_first + 1; k <= r->steady_last; k++) {
        const int ph = p->phase[k];
        if (ph < 0 || ph > 3)
            continue;
        sum[ph] += p->t[k] - p->t[k - 1];
        if (ph == RSP_ZMP_PHASE_SWING_A && first_a < 0)
            first_a = k - 1;
    }
    o->t_swing = 0.5 * (sum[RSP_ZMP_PHASE_SWING_A] + sum[RSP_ZMP_PHASE_SWING_B]);
    o->t_transfer = 0.5 * (sum[RSP_ZMP_PHASE_TRANSFER_1] + sum[RSP_ZMP_PHASE_TRANSFER_2]);
    o->t_lift = 0.0;
    if (first_a >= 0) {
        int kl = first_a + (int)lround(r->phases_nominal.t_lift / p->dt);
        if (kl > r->steady_last)
            kl = r->steady_last;
        o->t_lift = p->t[kl] - p->t[first_a];
    }
    o->cycle = p->t[r->steady_last] - p->t[r->steady_first];
    o->speed = o->cycle > 0.0 ? r->step_length / o->cycle : 0.0;
}

/* Samples a..b into the timed path (every ZMP_TIMED_STRIDE-th and b); tpi
 * maps a sample to its timed-path sample (-1: not in it). */
static int fill_path(rsp_zmp_plan_t *p, int a, int b, rsp_err_t *err)
{
    rsp_timed_path_clear(p->tp);
    int rc = RSP_OK;
    for (int k = a; k <= b && !rc; k++) {
        p->tpi[k] = -1;
        if ((k - a) % ZMP_TIMED_STRIDE == 0 || k == b) {
            rc = add_sample(p, k);
            p->tpi[k] = rsp_timed_path_count(p->tp) - 1;
        }
    }
    if (rc)
        return rsp_err_set(err, rc, "zmp gait: the plan does not fit its timed path (%d samples)", b - a + 1);
    return RSP_OK;
}

/* Times of the nominal samples a..b from the timed path: exact at its
 * samples, interpolated between them (for the dense export only). */
static void sample_times(rsp_zmp_plan_t *p, int a, int b)
{
    const double *tt;
    rsp_timed_path_samples(p->tp, &tt, NULL, NULL);
    int prev = a;
    for (int k = a; k <= b; k++) {
        if (p->tpi[k] >= 0) {
            p->t[k] = tt[p->tpi[k]];
            for (int j = prev + 1; j < k; j++)
                p->t[j] = p->t[prev] + (p->t[k] - p->t[prev]) * (j - prev) / (k - prev);
            prev = k;
        }
    }
}

static void timing_limits(const rsp_zmp_gait_params_t *P, rsp_ts_limits_t *L)
{
    rsp_ts_limits_default(L);
    L->v_max = P->legs.v_max;
    L->a_max = P->legs.a_max;
    L->balance = 1;
    L->zmp_margin = P->ts_zmp_margin;
    L->mu = P->mu;
}

/* An infeasible timing (no admissible one) as the verdict. */
static int no_timing(rsp_zmp_gait_report_t *r, const rsp_err_t *e)
{
    r->feasible = r->within_limit = 0;
    snprintf(r->reason, sizeof r->reason, "timing: %.220s", e->message);
    return RSP_OK;
}

/* steady_only: the steady cycle alone, periodic, without the 1 ms check. */
static int retime_steady(rsp_zmp_plan_t *p, const rsp_zmp_gait_params_t *P, rsp_zmp_gait_report_t *r,
                         rsp_err_t *err)
{
    const int a = r->steady_first, b = r->steady_last;
    int rc = fill_path(p, a, b, err);
    if (rc)
        return rc;
    rsp_ts_limits_t L;
    timing_limits(P, &L);
    rsp_err_t e;
    rsp_err_clear(&e);
    rc = rsp_timed_path_solve(p->tp, &L, RSP_TS_PERIODIC, 1, r->step_length, &r->timing, &e);
    if (rc == RSP_EUNREACHABLE)
        return no_timing(r, &e);
    if (rc) {
        if (err)
            *err = e;
        return rc;
    }
    sample_times(p, a, b);
    steady_phases(p, r, &r->phases);
    r->speed_mps = r->phases.speed;
    r->speed_ftmin = r->speed_mps * 60.0 / 0.3048;
    /* The share of the cycle at the speed limit: joints only (no FK). */
    rsp_ts_limits_t Lj = L;
    Lj.balance = 0;
    Lj.clearance = NAN;
    rsp_timed_check_report_t cs;
    if ((rc = rsp_timed_check(p->model, rsp_timed_path_sampler, p->tp, 0.0, rsp_timed_path_duration(p->tp), 1e-3, &Lj,
                              &cs, err)))
        return rc;
    r->limit_use = cs.limit_use;
    r->peak_joint_speed = r->peak_joint_speed_steady = cs.peak_speed;
    r->peak_joint_accel = cs.peak_accel;
    r->within_limit = r->feasible;
    return RSP_OK;
}

int zmp_plan_retime(rsp_zmp_plan_t *p, const rsp_zmp_gait_params_t *P, rsp_zmp_gait_report_t *r, rsp_err_t *err)
{
    r->timed = 1;
    r->phases_nominal = r->phases;
    p->timed = 0;
    if (P->steady_only)
        return retime_steady(p, P, r, err);
    int rc = fill_path(p, 0, p->n - 1, err);
    if (rc)
        return rc;
    rsp_ts_limits_t L;
    timing_limits(P, &L);
    rsp_timed_check_report_t ck;
    rsp_err_t e;
    rsp_err_clear(&e);
    rc = rsp_timed_path_solve_checked(p->tp, &L, RSP_TS_REST_TO_REST, 1, 0.0, &r->timing, &ck, &e);
    if (rc == RSP_EUNREACHABLE)
        return no_timing(r, &e);
    if (rc) {
        if (err)
            *err = e;
        return rc;
    }
    sample_times(p, 0, p->n - 1);
    p->T = rsp_timed_path_duration(p->tp);
    p->timed = 1;
    r->duration = p->T;
    r->peak_joint_speed = ck.peak_speed;
    r->peak_joint_accel = ck.peak_accel;
    r->min_zmp_margin_timed = r->min_zmp_margin = r->min_zmp_margin_steady = ck.min_zmp_margin;
    steady_phases(p, r, &r->phases);
    r->speed_mps = r->phases.speed;
    r->speed_ftmin = r->speed_mps * 60.0 / 0.3048;
    /* The steady cycle's own figures (joints only: the balance was checked
     * over the whole plan). */
    rsp_timed_check_report_t cs;
    const double ta = p->t[r->steady_first], tb = p->t[r->steady_last];
    rsp_ts_limits_t Lj = L;
    Lj.balance = 0;
    Lj.clearance = NAN;
    if ((rc = rsp_timed_check(p->model, rsp_timed_path_sampler, p->tp, ta, tb, 1e-3, &Lj, &cs, err)))
        return rc;
    r->limit_use = cs.limit_use;
    r->peak_joint_speed_steady = cs.peak_speed;
    r->peak_joint = cs.peak_speed_joint;
    r->peak_time = cs.peak_speed_time;
    if (!ck.ok) {
        r->feasible = r->within_limit = 0;
        snprintf(r->reason, sizeof r->reason, "1 ms check of the re-timed plan: %.200s", ck.reason);
        return RSP_OK;
    }
    r->within_limit = 1;
    return RSP_OK;
}
