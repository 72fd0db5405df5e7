/* Checked stops of a two-at-a-time plan (rspd_stops.h). */
#include "rspd_stops.h"
#include "rsp/rsp_clock.h"

#include "rsp/rsp_timed_path.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

/* Ramp lengths tried, s, gentlest first. */
static const double RAMPS[] = {0.30, 0.20, 0.14, 0.10, 0.07, 0.05, 0.035, 0.025};
#define N_RAMPS ((int)(sizeof RAMPS / sizeof RAMPS[0]))

typedef struct ramp_motion {
    const rsp_zmp_plan_t *plan;
    double t0, R, duration;
} ramp_motion_t;

/* rsp_timed_sampler_fn of the plan run through a ramp (ctx: ramp_motion_t). */
static int ramp_sampler(void *ctx, double tau, rsp_config_t *c, unsigned *stance)
{
    const ramp_motion_t *m = ctx;
    const double t = fmin(fmax(rspd_ramp_plan_time(m->t0, 1.0, m->R, tau), 0.0), m->duration);
    double body[4];
    int phase;
    const int rc = rsp_zmp_plan_sample(m->plan, t, c->q, body, &phase, stance);
    if (rc)
        return rc;
    memcpy(c->base_pos, body, 3 * sizeof body[0]);
    const double cy = cos(body[3]), sy = sin(body[3]);
    const double R[9] = {cy, -sy, 0.0, sy, cy, 0.0, 0.0, 0.0, 1.0};
    memcpy(c->base_R, R, sizeof R);
    return 0;
}

/* The longest ramp from RAMPS (tried from index *hint - 1 down) that ends
 * at plan time te and passes the check: its index, -1 if none, -2 on error. */
static int pick_ramp(const rsp_model_t *model, ramp_motion_t *m, double te, const rsp_ts_limits_t *L, int *hint,
                     rspd_stops_report_t *rep, rsp_err_t *err)
{
    for (int i = *hint > 0 ? *hint - 1 : 0; i < N_RAMPS; i++) {
        m->R = RAMPS[i];
        m->t0 = te - 0.5 * m->R;
        if (m->t0 < 0.0)
            continue;
        rsp_timed_check_report_t ck;
        rep->checks++;
        /* from just before the ramp (its first deceleration) to rest */
        if (rsp_timed_check(model, ramp_sampler, m, -0.004, m->R + 0.004, 1e-3, L, &ck, err))
            return -2;
        if (ck.ok) {
            rep->peak_accel = fmax(rep->peak_accel, ck.peak_accel);
            *hint = i;
            return i;
        }
        snprintf(rep->last_reason, sizeof rep->last_reason, "%.150s", ck.reason);
    }
    return -1;
}

int rspd_stops_find(const rsp_model_t *model, rsp_zmp_plan_t *plan, double vmax, double *start, double *ramp,
                    int cap, rspd_stops_report_t *rep, rsp_err_t *err)
{
    const double t_begin = rsp_clock_s();
    memset(rep, 0, sizeof *rep);
    rep->ramp_min = INFINITY;
    const double *t;
    const unsigned *st;
    const int n = rsp_timed_path_samples(rsp_zmp_plan_path(plan), &t, NULL, &st);
    rsp_ts_limits_t L;
    rsp_ts_limits_default(&L);
    L.v_max = vmax;
    /* the acceleration limit is not asked of a stop: braking inside a
     * transfer of the re-timed gait always needs more (see rspd_stops.h);
     * the peak is reported */
    L.a_max = INFINITY;
    L.zmp_margin = RSPD_STOP_ZMP_MARGIN;
    L.zmp_check_margin = RSPD_STOP_ZMP_MARGIN;
    L.clearance = NAN; /* the path is the plan's, checked with it */
    ramp_motion_t m = {plan, 0.0, 0.0, rsp_zmp_plan_duration(plan)};
    int count = 0, hint = 0;
    for (int k = 0; k < n && count < cap; k++) {
        /* a window: all four feet down from sample k to sample e */
        if ((st[k] & 0xfu) != 0xfu || (k > 0 && (st[k - 1] & 0xfu) == 0xfu))
            continue;
        int e = k;
        while (e + 1 < n && (st[e + 1] & 0xfu) == 0xfu)
            e++;
        rep->windows++;
        /* the ramp ends past the window's middle, away from both edges
         * (the sampler's feet change exactly there) */
        const int i = pick_ramp(model, &m, t[k] + 0.6 * (t[e] - t[k]), &L, &hint, rep, err);
        if (i == -2)
            return -1;
        if (i < 0 || (count > 0 && m.t0 <= start[count - 1]))
            continue;
        start[count] = m.t0;
        ramp[count++] = m.R;
        rep->verified++;
        rep->ramp_min = fmin(rep->ramp_min, m.R);
        rep->ramp_max = fmax(rep->ramp_max, m.R);
    }
    rep->seconds = rsp_clock_s() - t_begin;
    return count;
}
