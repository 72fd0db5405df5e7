/* Smoothness check of sampled IK trajectories (Ha & Byl sec. I.B); the
 * definitions of EE step, jump, singularity and family change are in
 * rsp/rsp_smoothness.h. */
#include "rsp/rsp_smoothness.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "rsp/rsp_joint_speed.h"
#include "rsp_math.h"

void rsp_smoothness_params_default(rsp_smoothness_params_t *params)
{
    if (!params)
        return;
    params->max_joint_step_ratio = 20.0;
    params->min_sigma = 1e-3;
    params->max_abs_joint_step = 0.05;
    params->max_joint_step = 0.2;
    /* Where the ratio bound and the absolute bound agree, so the allowed
     * joint step max(abs, ratio * s) has no step at the switch-over. */
    params->min_step_for_ratio = params->max_abs_joint_step / params->max_joint_step_ratio;
}

static int params_valid(const rsp_smoothness_params_t *p)
{
    return isfinite(p->max_joint_step_ratio) && p->max_joint_step_ratio > 0.0 &&
           isfinite(p->min_sigma) && p->min_sigma >= 0.0 &&
           isfinite(p->min_step_for_ratio) && p->min_step_for_ratio >= 0.0 &&
           isfinite(p->max_abs_joint_step) && p->max_abs_joint_step > 0.0 &&
           !isnan(p->max_joint_step) && p->max_joint_step > 0.0;
}

/* Record the first defect only; later ones still update the worst values. */
__attribute__((format(printf, 3, 4))) static void flag(rsp_smoothness_report_t *r, int index,
                                                       const char *fmt, ...)
{
    if (!r->ok)
        return;
    r->ok = 0;
    r->first_bad_index = index;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->reason, sizeof r->reason, fmt, ap);
    va_end(ap);
}

int rsp_check_joint_path(const rsp_model_t *model, rsp_limb_t limb,
                         const double (*q)[RSP_LIMB_JOINTS], int n, const int *family,
                         const rsp_smoothness_params_t *params,
                         rsp_smoothness_report_t *report)
{
    if (!model || !q || !report || n < 2 || (int)limb < 0 || (int)limb >= RSP_NUM_LIMBS)
        return RSP_EINVAL;
    rsp_smoothness_params_t def;
    if (!params) {
        rsp_smoothness_params_default(&def);
        params = &def;
    }
    if (!params_valid(params))
        return RSP_EINVAL;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < RSP_LIMB_JOINTS; j++)
            if (!isfinite(q[i][j]))
                return RSP_EINVAL;

    memset(report, 0, sizeof *report);
    report->ok = 1;
    report->first_bad_index = -1;
    report->worst_ratio = 0.0;
    report->worst_sigma = INFINITY;

    rsp_limb_frames_t prev, cur;
    double Jref[6 * RSP_LIMB_JOINTS] = {0}, sref = 0.0;
    int have_ref = 0;
    for (int i = 0; i < n; i++) {
        rsp_limb_fk(model, limb, q[i], &cur);
        if (i > 0) {
            const double th6 = m3_angle_between(prev.R[5], cur.R[5]);
            const double th7 = m3_angle_between(prev.R[6], cur.R[6]);
            const double s = v3_dist(prev.j7, cur.j7) + RSP_SMOOTH_ROT_LENGTH * fmax(th6, th7);
            double dq = 0.0;
            int jmax = 0;
            for (int j = 0; j < RSP_LIMB_JOINTS; j++) {
                const double d = fabs(q[i][j] - q[i - 1][j]);
                if (d > dq) {
                    dq = d;
                    jmax = j;
                }
            }
            const double ratio = dq / fmax(s, params->min_step_for_ratio);
            if (ratio > report->worst_ratio)
                report->worst_ratio = ratio;
            if (dq > params->max_joint_step)
                flag(report, i, "joint %d steps %.3g rad in one sample (max %.3g, samples %d-%d)",
                     jmax + 1, dq, params->max_joint_step, i - 1, i);
            else if (s >= params->min_step_for_ratio ? dq > params->max_joint_step_ratio * s
                                                     : dq > params->max_abs_joint_step)
                flag(report, i, "joint %d jumps %.3g rad for an EE step of %.3g m (samples %d-%d)",
                     jmax + 1, dq, s, i - 1, i);
        }
        /* sigma_min is computed where it could be below min_sigma or below
         * the least so far; elsewhere Weyl's inequality |sigma(A) -
         * sigma(B)| <= ||A - B||_F against the last computed Jacobian
         * certifies it, so the verdict and worst_sigma are those of
         * computing it at every sample. */
        double J[6 * RSP_LIMB_JOINTS], d2 = 0.0;
        rsp_limb_jacobian_frames(&cur, RSP_POINT_J7, J);
        for (int r = 0; r < 6; r++)
            for (int c = 0; c < 6; c++) {
                const double d = J[r * RSP_LIMB_JOINTS + c] - Jref[r * RSP_LIMB_JOINTS + c];
                d2 += d * d;
            }
        const double lb = have_ref ? sref - sqrt(d2) : -INFINITY;
        if (!(lb > params->min_sigma && lb >= report->worst_sigma)) {
            const double sigma = rsp_limb_sigma_min(model, limb, q[i]);
            if (sigma < report->worst_sigma)
                report->worst_sigma = sigma;
            if (sigma < params->min_sigma)
                flag(report, i, "sample %d singular: sigma_min %.3g < %.3g", i, sigma,
                     params->min_sigma);
            memcpy(Jref, J, sizeof Jref);
            sref = sigma;
            have_ref = 1;
        }
        if (family && i > 0 && family[i] != family[i - 1]) {
            report->family_changed = 1;
            flag(report, i, "IK family changes from %d to %d at sample %d", family[i - 1],
                 family[i], i);
        }
        prev = cur;
    }
    return RSP_OK;
}
