/* Shape-preserving spline of the swing waypoints (rsp_swing.h; Ha & Byl sec.
 * II.C: "we use a spline to connect the new waypoints"). Monotone piecewise
 * cubic Hermite interpolation (Fritsch & Carlson 1980, with the harmonic-mean
 * slopes of Fritsch & Butland): on uniform knots the slope at an interior
 * knot is 0 where the neighbouring secants differ in sign (a local extremum
 * stays at the knot), else their harmonic mean; end slopes by the
 * non-centred three-point formula, limited so the ends do not overshoot. */
#include "rsp/rsp_swing.h"

#include <math.h>

static double end_slope(double s0, double s1)
{
    double d = 1.5 * s0 - 0.5 * s1;
    if (d * s0 <= 0.0)
        d = 0.0;
    else if (s0 * s1 <= 0.0 && fabs(d) > 3.0 * fabs(s0))
        d = 3.0 * s0;
    return d;
}

int rsp_swing_spline_init(rsp_swing_spline_t *s, const rsp_swing_path_t *path)
{
    if (!s || !path || path->n < 2 || path->n > RSP_SWING_MAX_WAYPOINTS)
        return RSP_EINVAL;
    const int n = path->n;
    s->n = n;
    for (int i = 0; i < n; i++)
        for (int k = 0; k < RSP_SWING_DIM; k++) {
            if (!isfinite(path->w[i][k]))
                return RSP_EINVAL;
            s->y[i][k] = path->w[i][k];
        }
    for (int k = 0; k < RSP_SWING_DIM; k++) {
        if (n == 2) {
            s->d[0][k] = s->d[1][k] = s->y[1][k] - s->y[0][k];
            continue;
        }
        for (int i = 1; i < n - 1; i++) {
            const double a = s->y[i][k] - s->y[i - 1][k], b = s->y[i + 1][k] - s->y[i][k];
            s->d[i][k] = (a * b > 0.0) ? 2.0 * a * b / (a + b) : 0.0;
        }
        s->d[0][k] = end_slope(s->y[1][k] - s->y[0][k], s->y[2][k] - s->y[1][k]);
        s->d[n - 1][k] = -end_slope(-(s->y[n - 1][k] - s->y[n - 2][k]), -(s->y[n - 2][k] - s->y[n - 3][k]));
    }
    return RSP_OK;
}

void rsp_swing_spline_eval(const rsp_swing_spline_t *s, double u, double out[RSP_SWING_DIM],
                           double d[RSP_SWING_DIM])
{
    const double umax = (double)(s->n - 1);
    if (!(u > 0.0))
        u = 0.0;
    if (u > umax)
        u = umax;
    int i = (int)floor(u);
    if (i > s->n - 2)
        i = s->n - 2;
    const double t = u - i, t2 = t * t, t3 = t2 * t;
    const double h00 = 2 * t3 - 3 * t2 + 1, h10 = t3 - 2 * t2 + t, h01 = -2 * t3 + 3 * t2, h11 = t3 - t2;
    for (int k = 0; k < RSP_SWING_DIM; k++) {
        const double y0 = s->y[i][k], y1 = s->y[i + 1][k], d0 = s->d[i][k], d1 = s->d[i + 1][k];
        out[k] = h00 * y0 + h10 * d0 + h01 * y1 + h11 * d1;
        if (d)
            d[k] = (6 * t2 - 6 * t) * y0 + (3 * t2 - 4 * t + 1) * d0 + (-6 * t2 + 6 * t) * y1 +
                   (3 * t2 - 2 * t) * d1;
    }
}
