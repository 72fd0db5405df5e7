/* The tests' own 1 ms check of a timed motion (timed_motion.h). */
#include "support/timed_motion.h"

#include "rsp/rsp_collision.h"
#include "rsp/rsp_kinematics.h"
#include "rsp/rsp_true_zmp.h"

#include <math.h>

static double seg_dist(const double a[2], const double b[2], const double c[2])
{
    const double ex = b[0] - a[0], ey = b[1] - a[1], l2 = ex * ex + ey * ey;
    double f = l2 > 0 ? ((c[0] - a[0]) * ex + (c[1] - a[1]) * ey) / l2 : 0.0;
    f = f < 0 ? 0 : (f > 1 ? 1 : f);
    return hypot(c[0] - a[0] - f * ex, c[1] - a[1] - f * ey);
}

double test_disc_hull_margin(double (*p)[2], int n, double r, const double c[2])
{
    if (n == 1)
        return r - hypot(c[0] - p[0][0], c[1] - p[0][1]);
    if (n == 2)
        return r - seg_dist(p[0], p[1], c);
    double cx = 0, cy = 0;
    for (int i = 0; i < n; i++) {
        cx += p[i][0] / n;
        cy += p[i][1] / n;
    }
    for (int i = 1; i < n; i++) /* counter-clockwise about the centroid */
        for (int j = i; j > 0 && atan2(p[j][1] - cy, p[j][0] - cx) < atan2(p[j - 1][1] - cy, p[j - 1][0] - cx); j--)
            for (int d = 0; d < 2; d++) {
                const double t = p[j][d];
                p[j][d] = p[j - 1][d];
                p[j - 1][d] = t;
            }
    double in = INFINITY, out = INFINITY;
    int outside = 0;
    for (int i = 0; i < n; i++) {
        const double *a = p[i], *b = p[(i + 1) % n];
        const double ex = b[0] - a[0], ey = b[1] - a[1];
        const double sd = (ex * (c[1] - a[1]) - ey * (c[0] - a[0])) / hypot(ex, ey);
        outside |= sd < 0;
        in = fmin(in, sd);
        out = fmin(out, seg_dist(a, b, c));
    }
    return r + (outside ? -out : in);
}

void test_check_1ms(const rsp_model_t *m, test_sampler_fn f, void *ctx, double t0, double t1, double *vpk,
                    double *apk, double *zmin)
{
    rsp_zmp_work_t *zw = NULL;
    rsp_err_t err;
    *vpk = *apk = 0.0;
    *zmin = -INFINITY;
    if (rsp_zmp_work_create(m, &zw, &err))
        return;
    *zmin = INFINITY;
    const double h = 1e-3, rf = rsp_model_get_params(m)->foot_radius;
    for (long k = 0; t0 + k * h <= t1 + 1e-12; k++) {
        rsp_config_t c[3];
        unsigned st[3];
        int bad = 0;
        for (int i = 0; i < 3; i++)
            bad |= f(ctx, t0 + (k + i - 1) * h, &c[i], &st[i]) != 0;
        if (bad) {
            *zmin = -INFINITY;
            continue;
        }
        for (int j = 0; j < RSP_NUM_JOINTS; j++) {
            *vpk = fmax(*vpk, fabs(c[2].q[j] - c[0].q[j]) / (2 * h));
            *apk = fmax(*apk, fabs(c[2].q[j] - 2 * c[1].q[j] + c[0].q[j]) / (h * h));
        }
        double zmp[2], soles[4][2];
        if (rsp_true_zmp(m, zw, c, h, zmp, NULL)) { /* no normal force: worse than outside */
            *zmin = -INFINITY;
            continue;
        }
        int ns = 0;
        for (int l = 0; l < RSP_NUM_LIMBS; l++)
            if (st[1] >> l & 1u) {
                rsp_limb_frames_t fr;
                rsp_limb_fk(m, (rsp_limb_t)l, &c[1].q[RSP_LIMB_JOINTS * l], &fr);
                double w[3];
                for (int d = 0; d < 3; d++)
                    w[d] = c[1].base_R[3 * d] * fr.sole[0] + c[1].base_R[3 * d + 1] * fr.sole[1] +
                           c[1].base_R[3 * d + 2] * fr.sole[2];
                soles[ns][0] = w[0] + c[1].base_pos[0];
                soles[ns][1] = w[1] + c[1].base_pos[1];
                ns++;
            }
        *zmin = fmin(*zmin, ns > 0 ? test_disc_hull_margin(soles, ns, rf, zmp) : -INFINITY);
    }
    rsp_zmp_work_destroy(zw);
}

double test_min_clearance(const rsp_model_t *m, test_sampler_fn f, void *ctx, double t0, double t1, double h)
{
    const long K = (long)ceil((t1 - t0) / h - 1e-9);
    const double he = (t1 - t0) / (double)(K > 0 ? K : 1);
    double least = INFINITY;
    for (long k = 0; k <= K; k++) {
        rsp_config_t c;
        unsigned st;
        rsp_collision_report_t cr;
        if (f(ctx, t0 + k * he, &c, &st) || rsp_config_collision_report(m, c.q, &cr))
            return NAN;
        least = fmin(least, fmin(cr.min_limb_limb, fmin(cr.min_limb_body, cr.min_intra_limb)));
    }
    return least;
}
