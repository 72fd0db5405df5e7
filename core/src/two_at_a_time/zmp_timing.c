/* Phase-timing rules of the two-at-a-time gait (rsp_zmp_timing.h). */
#include "rsp/rsp_zmp_timing.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const char *NAMES[4] = {"fixed", "foot-speed", "sqrt", "optimal"};

const char *rsp_zmp_timing_name(rsp_zmp_timing_rule_t r) { return (unsigned)r < 4u ? NAMES[r] : "unknown"; }

int rsp_zmp_timing_from_name(const char *name, rsp_zmp_timing_rule_t *r)
{
    for (int i = 0; name && r && i < 4; i++)
        if (!strcmp(name, NAMES[i])) {
            *r = (rsp_zmp_timing_rule_t)i;
            return RSP_OK;
        }
    return RSP_EINVAL;
}

void rsp_zmp_timing_default(rsp_zmp_timing_t *t, rsp_zmp_timing_rule_t rule)
{
    if (!t)
        return;
    memset(t, 0, sizeof *t);
    t->rule = rule;
    t->step_height = 0.06;
    t->t_swing = 1.0;
    t->t_transfer = 0.5;
    t->lift_share = 0.3;
    t->step_speed = 0.5;
    t->min_swing = 0.75;
    t->hold = 1.0;
    /* Calibrated (rsp-figures zmp --calibrate; docs/zmp.md) so that the
     * two-at-a-time gait's minimum need on our model is the paper's
     * 1.1 rad/s (Fig. 7); the minimum then falls at L = 0.11 m, against the
     * paper's ~0.1 m, which is the check. */
    t->c = RSP_ZMP_SQRT_C_DEFAULT;
    t->k = 0.5;
    t->share = 0.3;
}

static int pos(double v, double hi) { return v > 0.0 && v <= hi && isfinite(v); }

int rsp_zmp_timing_eval(const rsp_zmp_timing_t *t, double L, rsp_zmp_phases_t *o, rsp_err_t *err)
{
    if (!t || !o)
        return rsp_err_set(err, RSP_EINVAL, "zmp timing: NULL argument");
    if (!pos(L, 5.0))
        return rsp_err_set(err, RSP_EINVAL, "zmp timing: step length %g outside (0, 5] m", L);
    if (!pos(t->step_height, 0.5))
        return rsp_err_set(err, RSP_EINVAL, "zmp timing: step height %g outside (0, 0.5] m", t->step_height);
    const double H = t->step_height;
    switch (t->rule) {
    case RSP_ZMP_TIMING_FIXED:
    case RSP_ZMP_TIMING_OPTIMAL:
        if (!pos(t->t_swing, 100.0) || !(t->t_transfer >= 0.0 && t->t_transfer <= 100.0) ||
            !(t->lift_share > 0.0 && t->lift_share < 0.5))
            return rsp_err_set(err, RSP_EINVAL, "zmp timing (%s): T_s %g, T_d %g or lift share %g out of range",
                               NAMES[t->rule], t->t_swing, t->t_transfer, t->lift_share);
        o->t_swing = t->t_swing;
        o->t_transfer = t->t_transfer;
        o->t_lift = t->lift_share * t->t_swing;
        break;
    case RSP_ZMP_TIMING_FOOT_SPEED: {
        if (!pos(t->step_speed, 10.0) || !(t->min_swing >= 0.0 && t->min_swing <= 100.0) ||
            !(t->hold >= 0.0 && t->hold <= 100.0))
            return rsp_err_set(err, RSP_EINVAL,
                               "zmp timing (foot-speed): step speed %g, min swing %g or hold %g out of range",
                               t->step_speed, t->min_swing, t->hold);
        /* Drake: lift-off -> apex (15 % of the step, height H) -> apex (85 %)
         * -> touchdown, every segment at step_speed / 2. */
        const double v = 0.5 * t->step_speed;
        const double up = sqrt(0.15 * L * 0.15 * L + H * H) / v, mid = 0.7 * L / v;
        /* Floored at min_swing; the extra time goes to the middle segment,
         * so the lift and lower keep their own time (why Drake's rule shows
         * no rise of the joint-speed need at small steps). */
        o->t_swing = fmax(2.0 * up + mid, t->min_swing);
        o->t_transfer = t->hold;
        o->t_lift = up;
        break;
    }
    case RSP_ZMP_TIMING_SQRT:
        if (!pos(t->c, 100.0) || !(t->k >= 0.0 && t->k <= 10.0) || !(t->share > 0.0 && t->share < 0.5))
            return rsp_err_set(err, RSP_EINVAL, "zmp timing (sqrt): c %g, k %g or share %g out of range", t->c,
                               t->k, t->share);
        o->t_swing = t->c * sqrt(L);
        o->t_transfer = t->k * o->t_swing;
        o->t_lift = t->share * o->t_swing;
        break;
    default:
        return rsp_err_set(err, RSP_EINVAL, "zmp timing: unknown rule %d", (int)t->rule);
    }
    o->cycle = 2.0 * (o->t_swing + o->t_transfer);
    o->speed = L / o->cycle;
    return RSP_OK;
}

void rsp_zmp_timing_describe(const rsp_zmp_timing_t *t, char *buf, int n)
{
    if (!t || !buf || n <= 0)
        return;
    switch (t->rule) {
    case RSP_ZMP_TIMING_FIXED:
        snprintf(buf, (size_t)n, "fixed: T_s %.3f s, T_d %.3f s, lift share %.2f, H %.3f m", t->t_swing,
                 t->t_transfer, t->lift_share, t->step_height);
        break;
    case RSP_ZMP_TIMING_OPTIMAL:
        snprintf(buf, (size_t)n,
                 "optimal: time-optimal under the joint limits and the true ZMP, path from T_s %.3f s, T_d %.3f s, "
                 "lift share %.2f, H %.3f m",
                 t->t_swing, t->t_transfer, t->lift_share, t->step_height);
        break;
    case RSP_ZMP_TIMING_FOOT_SPEED:
        snprintf(buf, (size_t)n, "foot-speed: step speed %.3f m/s, min swing %.3f s, hold %.3f s, H %.3f m",
                 t->step_speed, t->min_swing, t->hold, t->step_height);
        break;
    case RSP_ZMP_TIMING_SQRT:
        snprintf(buf, (size_t)n, "sqrt: T_s = %.3f sqrt(L), T_d = %.3f T_s, lift/lower share %.2f, H %.3f m", t->c,
                 t->k, t->share, t->step_height);
        break;
    default:
        snprintf(buf, (size_t)n, "unknown rule %d", (int)t->rule);
    }
}
