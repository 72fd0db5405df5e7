/* Natural cubic spline of the swing waypoints (rsp_swing.h; Ha & Byl sec.
 * II.C: "we use a spline to connect the new waypoints"). Uniform knots, so
 * the second derivatives solve the tridiagonal system
 *     M_{i-1} + 4 M_i + M_{i+1} = 6 (y_{i+1} - 2 y_i + y_{i-1}),  M_0 = M_{n-1} = 0. */
#include "rsp/rsp_swing.h"

#include <math.h>

int rsp_swing_spline_init(rsp_swing_spline_t *s, const rsp_swing_path_t *path)
{
    if (!s || !path || path->n < 2 || path->n > RSP_SWING_MAX_WAYPOINTS)
        return RSP_EINVAL;
    const int n = path->n;
    s->n = n;
    for (int i = 0; i < n; i++)
        for (int d = 0; d < RSP_SWING_DIM; d++) {
            if (!isfinite(path->w[i][d]))
                return RSP_EINVAL;
            s->y[i][d] = path->w[i][d];
            s->m2[i][d] = 0.0;
        }
    if (n < 3)
        return RSP_OK;
    /* Thomas algorithm on the n-2 interior unknowns (diagonally dominant). */
    double cp[RSP_SWING_MAX_WAYPOINTS];
    for (int d = 0; d < RSP_SWING_DIM; d++) {
        double dp[RSP_SWING_MAX_WAYPOINTS];
        for (int i = 1; i < n - 1; i++) {
            const double rhs = 6.0 * (s->y[i + 1][d] - 2.0 * s->y[i][d] + s->y[i - 1][d]);
            const double denom = 4.0 - (i > 1 ? cp[i - 1] : 0.0);
            cp[i] = 1.0 / denom;
            dp[i] = (rhs - (i > 1 ? dp[i - 1] : 0.0)) / denom;
        }
        s->m2[n - 2][d] = dp[n - 2];
        for (int i = n - 3; i >= 1; i--)
            s->m2[i][d] = dp[i] - cp[i] * s->m2[i + 1][d];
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
    const double t = u - i, a = 1.0 - t;
    for (int k = 0; k < RSP_SWING_DIM; k++) {
        const double y0 = s->y[i][k], y1 = s->y[i + 1][k];
        const double m0 = s->m2[i][k], m1 = s->m2[i + 1][k];
        out[k] = a * y0 + t * y1 + ((a * a * a - a) * m0 + (t * t * t - t) * m1) / 6.0;
        if (d)
            d[k] = y1 - y0 + ((-3.0 * a * a + 1.0) * m0 + (3.0 * t * t - 1.0) * m1) / 6.0;
    }
}
