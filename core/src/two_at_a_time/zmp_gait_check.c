/* Checks and statistics of a two-at-a-time plan (rsp_zmp_gait.h): joint
 * limits, capsule clearance, smoothness, the true ZMP of the 198 point masses
 * (Ha & Byl eq. (2)) against the cart-table ZMP and the support, and the
 * joint speed the gait needs (Fig. 7). */
#include "zmp_gait_internal.h"
#include "rsp/rsp_ik.h"

#include "model_internal.h"
#include "rsp_math.h"
#include "rsp/rsp_support_polygon.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static void config_at(const rsp_zmp_plan_t *p, int k, rsp_config_t *c)
{
    memset(c, 0, sizeof *c);
    c->base_pos[0] = p->body[k][0];
    c->base_pos[1] = p->body[k][1];
    c->base_pos[2] = p->body_z;
    m3_identity(c->base_R);
    memcpy(c->q, p->q[k], sizeof c->q);
}

/* The first defect found becomes the reason; the scan goes on so that the
 * statistics cover the whole plan. */
static void defect(rsp_zmp_gait_report_t *r, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void defect(rsp_zmp_gait_report_t *r, const char *fmt, ...)
{
    if (!r->feasible)
        return;
    r->feasible = 0;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->reason, sizeof r->reason, fmt, ap);
    va_end(ap);
}

/* Joints linear between samples at plan time t (for the periodicity). */
static void joints_at(const rsp_zmp_plan_t *p, double t, double q[RSP_NUM_JOINTS])
{
    const double s = t / p->dt;
    int k = (int)floor(s);
    if (k < 0)
        k = 0;
    if (k > p->n - 2)
        k = p->n - 2;
    const double f = s - k;
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        q[j] = p->q[k][j] + f * (p->q[k + 1][j] - p->q[k][j]);
}

/* Joint limits and capsule clearance at every sample. */
static int check_limits_clearance(rsp_zmp_plan_t *p, const rsp_zmp_gait_params_t *P, rsp_zmp_gait_report_t *r,
                                  rsp_err_t *err)
{
    const rsp_model_t *m = p->model;
    rsp_clearance_tracker_reset(&p->clr);
    for (int k = 0; k < p->n; k++) {
        rsp_config_t cfg;
        config_at(p, k, &cfg);
        for (int l = 0; l < RSP_NUM_LIMBS; l++)
            if (!rsp_within_limits(m, &cfg.q[RSP_LIMB_JOINTS * l]))
                defect(r, "%s joint limit exceeded at t = %.3f s", rsp_limb_name((rsp_limb_t)l), p->t[k]);
        rsp_collision_report_t cr;
        if (rsp_clearance_track(m, &p->clr, cfg.q, P->legs.coll_margin, &cr))
            return rsp_err_set(err, RSP_EINVAL, "zmp gait: non-finite joints at t = %.3f s", p->t[k]);
        r->min_clearance = p->clr.least;
        if (!(rsp_collision_report_min(&cr) > P->legs.coll_margin)) {
            char d[160];
            rsp_collision_report_describe(&cr, d, sizeof d);
            defect(r, "%s at t = %.3f s", d, p->t[k]);
        }
    }
    return RSP_OK;
}

/* Each leg's joint path through the smoothness check. */
static int check_smoothness(rsp_zmp_plan_t *p, const rsp_zmp_gait_params_t *P, rsp_zmp_gait_report_t *r,
                            rsp_err_t *err)
{
    const int n = p->n;
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        for (int k = 0; k < n; k++)
            memcpy(p->leg[k], &p->q[k][RSP_LIMB_JOINTS * l], sizeof p->leg[k]);
        rsp_smoothness_report_t sm;
        if (rsp_check_joint_path(p->model, (rsp_limb_t)l, (const double(*)[RSP_LIMB_JOINTS])p->leg, n, NULL,
                                 &P->legs.smooth, &sm))
            return rsp_err_set(err, RSP_EINVAL, "zmp gait: the smoothness check rejected its parameters or "
                               "the %s path", rsp_limb_name((rsp_limb_t)l));
        if (!sm.ok)
            defect(r, "%s joint path not smooth at t = %.3f s: %s", rsp_limb_name((rsp_limb_t)l),
                   p->t[sm.first_bad_index], sm.reason);
    }
    return RSP_OK;
}

/* The margin of ZMP z inside the support of the stance soles of sample k
 * (configuration c), foot radius included; *ns: the stance feet. */
static double support_margin_at(const rsp_zmp_plan_t *p, int k, const rsp_config_t *c, const double z[2], int *ns)
{
    const rsp_model_t *m = p->model;
    double soles[4][2];
    *ns = 0;
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        if (!(p->stance[k] & (1u << l)))
            continue;
        rsp_limb_frames_t f;
        rsp_limb_fk(m, (rsp_limb_t)l, &c->q[RSP_LIMB_JOINTS * l], &f);
        soles[*ns][0] = f.sole[0] + c->base_pos[0];
        soles[*ns][1] = f.sole[1] + c->base_pos[1];
        (*ns)++;
    }
    return rsp_support_margin((const double(*)[2])soles, *ns, z) + m->p.foot_radius;
}

/* True ZMP (central differences of the configurations) against the
 * cart-table ZMP and the support. With the OPTIMAL rule the nominal
 * timing is only a parameter of the path: the re-timed plan's ZMP is
 * checked instead (zmp_gait_timed.c). */
static void check_true_zmp(rsp_zmp_plan_t *p, const rsp_zmp_gait_params_t *P, rsp_zmp_gait_report_t *r)
{
    const int n = p->n, k0 = r->steady_first, k1 = r->steady_last;
    const int nominal_zmp = P->timing.rule != RSP_ZMP_TIMING_OPTIMAL;
    double sum[2] = {0, 0}, sum2[2] = {0, 0};
    int cnt = 0;
    r->zmp_err_max = 0.0;
    r->com_map_error = 0.0;
    r->preview_error = 0.0;
    rsp_config_t c3[3];
    config_at(p, 0, &c3[1]);
    config_at(p, 1, &c3[2]);
    for (int k = 1; nominal_zmp && k + 1 < n; k++) {
        c3[0] = c3[1];
        c3[1] = c3[2];
        config_at(p, k + 1, &c3[2]);
        double z[2], com[3];
        if (rsp_true_zmp(p->model, p->zw, c3, p->dt, z, com)) {
            /* inputs are finite here, so the total vertical force is not
             * positive: the motion would lift the robot off the ground */
            defect(r, "no upward ground force at t = %.3f s (the legs accelerate down faster than g)", p->t[k]);
            continue;
        }
        p->zmp_true[k][0] = z[0];
        p->zmp_true[k][1] = z[1];
        const double ex = z[0] - p->zmp_pm[k], ey = z[1]; /* the cart-table ZMP's y is 0 */
        r->zmp_err_max = fmax(r->zmp_err_max, hypot(ex, ey));
        r->com_map_error = fmax(r->com_map_error, fabs(com[0] - p->com_x[k]));
        const int ph = p->phase[k];
        if (ph == RSP_ZMP_PHASE_SWING_A || ph == RSP_ZMP_PHASE_SWING_B)
            r->preview_error = fmax(r->preview_error, fabs(p->zmp_pm[k] - p->zmp_ref[k]));
        if (k >= k0 && k <= k1) {
            sum[0] += ex;
            sum[1] += ey;
            sum2[0] += ex * ex;
            sum2[1] += ey * ey;
            cnt++;
        }
        int ns;
        const double mg = support_margin_at(p, k, &c3[1], z, &ns);
        r->min_zmp_margin = fmin(r->min_zmp_margin, mg);
        if (k >= k0 && k <= k1)
            r->min_zmp_margin_steady = fmin(r->min_zmp_margin_steady, mg);
        if (mg < P->zmp_margin)
            defect(r, "true ZMP %.4f m outside the %s support at t = %.3f s", -mg,
                   ns == 2 ? "two-foot" : "four-foot", p->t[k]);
    }
    for (int i = 0; i < 2 && cnt > 0; i++) {
        r->zmp_bias[i] = sum[i] / cnt;
        r->zmp_std[i] = sqrt(fmax(0.0, sum2[i] / cnt - r->zmp_bias[i] * r->zmp_bias[i]));
    }
}

/* Joint speeds (finite differences of the dt samples) and the body's.
 * Returns the steady cycle's samples with a joint at >= 0.9 v_max. */
static int check_joint_speeds(const rsp_zmp_plan_t *p, const rsp_zmp_gait_params_t *P, rsp_zmp_gait_report_t *r)
{
    const int n = p->n, k0 = r->steady_first, k1 = r->steady_last;
    r->peak_joint_speed = r->peak_joint_speed_steady = r->body_speed_max = 0.0;
    r->peak_joint = -1;
    int busy = 0;
    for (int k = 0; k + 1 < n; k++) {
        double vk = 0.0;
        for (int j = 0; j < RSP_NUM_JOINTS; j++)
            vk = fmax(vk, fabs(p->q[k + 1][j] - p->q[k][j]) / p->dt);
        if (k >= k0 && k < k1 && vk >= 0.9 * P->legs.v_max)
            busy++;
        for (int j = 0; j < RSP_NUM_JOINTS; j++) {
            const double v = fabs(p->q[k + 1][j] - p->q[k][j]) / p->dt;
            r->peak_joint_speed = fmax(r->peak_joint_speed, v);
            if (k >= k0 && k < k1 && v > r->peak_joint_speed_steady) {
                r->peak_joint_speed_steady = v;
                r->peak_joint = j;
                r->peak_time = p->t[k] + 0.5 * p->dt;
            }
        }
        r->body_speed_max = fmax(r->body_speed_max, fabs(p->body[k + 1][0] - p->body[k][0]) / p->dt);
    }
    return busy;
}

/* The largest joint difference between the steady cycle's ends. */
static void check_periodicity(const rsp_zmp_plan_t *p, const rsp_zmp_gait_params_t *P, rsp_zmp_gait_report_t *r)
{
    double qa[RSP_NUM_JOINTS], qb[RSP_NUM_JOINTS];
    const double ta = P->t_start + (P->cycles / 2) * r->phases.cycle - p->k_offset * p->dt;
    joints_at(p, ta, qa);
    joints_at(p, fmin(ta + r->phases.cycle, (p->n - 1) * p->dt), qb);
    r->periodicity = 0.0;
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        r->periodicity = fmax(r->periodicity, fabs(qb[j] - qa[j]));
}

/* The reason of a feasible plan above the limit: the whole plan's fastest
 * joint. */
static void speed_reason(const rsp_zmp_plan_t *p, const rsp_zmp_gait_params_t *P, rsp_zmp_gait_report_t *r)
{
    int jj = 0;
    double best = -1.0;
    for (int k = 0; k + 1 < p->n; k++)
        for (int j = 0; j < RSP_NUM_JOINTS; j++) {
            const double v = fabs(p->q[k + 1][j] - p->q[k][j]) / p->dt;
            if (v > best) {
                best = v;
                jj = j;
            }
        }
    snprintf(r->reason, sizeof r->reason, "the gait needs %.3f rad/s (%s q%d), above the limit %.3f rad/s",
             r->peak_joint_speed, rsp_limb_name((rsp_limb_t)(jj / RSP_LIMB_JOINTS)), jj % RSP_LIMB_JOINTS + 1,
             P->legs.v_max);
}

int zmp_plan_check(rsp_zmp_plan_t *p, const rsp_zmp_gait_params_t *P, rsp_zmp_gait_report_t *r, rsp_err_t *err)
{
    const int n = p->n, k0 = r->steady_first, k1 = r->steady_last;
    if (n < 3)
        return rsp_err_set(err, RSP_EINVAL, "zmp gait: a plan of %d samples is too short to check", n);
    r->feasible = 1;
    r->min_clearance = r->min_zmp_margin = r->min_zmp_margin_steady = INFINITY;
    int rc = check_limits_clearance(p, P, r, err);
    if (rc)
        return rc;
    if ((rc = check_smoothness(p, P, r, err)))
        return rc;
    check_true_zmp(p, P, r);
    const int busy = check_joint_speeds(p, P, r);
    check_periodicity(p, P, r);

    r->limit_use = k1 > k0 ? (double)busy / (k1 - k0) : 0.0;
    r->within_limit = r->feasible && r->peak_joint_speed <= P->legs.v_max * (1.0 + 1e-9);
    if (P->timing.rule == RSP_ZMP_TIMING_OPTIMAL)
        return RSP_OK; /* speed: the re-timed plan's */
    if (r->feasible && !r->within_limit)
        speed_reason(p, P, r);
    return RSP_OK;
}
