/* ZMP reference of the two-at-a-time gait (rsp_zmp_reference.h). */
#include "rsp/rsp_zmp_reference.h"

#include <math.h>
#include <stddef.h>

double rsp_zmp_reference_x(double L, const rsp_zmp_phases_t *ph, double t, int *phase, double *s)
{
    const double T = ph->cycle, ts = ph->t_swing, td = ph->t_transfer;
    const double c = floor(t / T);
    double tc = t - c * T;
    if (tc < 0.0)
        tc = 0.0;
    double x0 = c * L, f = 0.0; /* B's midpoint at the start of this cycle, relative */
    int p;
    if (tc < ts) {
        p = RSP_ZMP_PHASE_SWING_A;
        f = tc / ts;
    } else if (tc < ts + td) {
        p = RSP_ZMP_PHASE_TRANSFER_1;
        f = (tc - ts) / td;
        x0 += 0.5 * L * f;
    } else if (tc < 2.0 * ts + td) {
        p = RSP_ZMP_PHASE_SWING_B;
        f = (tc - ts - td) / ts;
        x0 += 0.5 * L;
    } else {
        p = RSP_ZMP_PHASE_TRANSFER_2;
        f = td > 0.0 ? (tc - 2.0 * ts - td) / td : 1.0;
        x0 += 0.5 * L + 0.5 * L * f;
    }
    if (phase)
        *phase = p;
    if (s)
        *s = f;
    return x0;
}

int rsp_zmp_reference_sample(double L, const rsp_zmp_phases_t *ph, double dt, int n, double *ref, int *phase,
                             rsp_err_t *err)
{
    if (!ph || !ref || n < 1 || !(dt > 0.0) || !isfinite(dt) || !(L > 0.0) || !isfinite(L))
        return rsp_err_set(err, RSP_EINVAL, "zmp reference: bad step length %g, dt %g or count %d", L, dt, n);
    if (!(ph->t_swing > 0.0) || !(ph->t_transfer >= 0.0) || !(ph->cycle > 0.0))
        return rsp_err_set(err, RSP_EINVAL, "zmp reference: phase times T_s %g, T_d %g invalid", ph->t_swing,
                           ph->t_transfer);
    for (int k = 0; k < n; k++)
        ref[k] = rsp_zmp_reference_x(L, ph, k * dt, phase ? &phase[k] : NULL, NULL);
    return RSP_OK;
}
