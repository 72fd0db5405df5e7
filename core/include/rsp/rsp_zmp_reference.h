/* ZMP reference of the two-at-a-time (trot-walk) gait (Ha & Byl sec. II.B,
 * Fig. 4): the diagonal pairs A = (FR, RL) and B = (FL, RR) swing in turn.
 * While a pair swings, the ZMP reference sits at the midpoint of the other
 * (stance) pair's feet; once all four feet are down it moves, linearly over
 * the transfer time, to the midpoint of the pair that just landed, which is
 * the next support. Each motion advances it by L/2, two motions a cycle.
 *
 * Steady state (body frame at the start, x forward): pair B's feet are L/2
 * ahead of pair A's in x, so the first swing is pair A's with the ZMP at B's
 * midpoint. With the feet placed symmetrically about the body's x axis the
 * diagonal midpoints lie on it, so the lateral reference is constant (0 for
 * a symmetric stance). Phases per cycle: swing A (T_s), transfer (T_d),
 * swing B (T_s), transfer (T_d) (rsp_zmp_timing.h). */
#ifndef RSP_ZMP_REFERENCE_H
#define RSP_ZMP_REFERENCE_H

#include "rsp/rsp_zmp_timing.h"

#ifdef __cplusplus
extern "C" {
#endif

enum {
    RSP_ZMP_PHASE_SWING_A = 0, /* FR + RL in the air */
    RSP_ZMP_PHASE_TRANSFER_1 = 1,
    RSP_ZMP_PHASE_SWING_B = 2, /* FL + RR in the air */
    RSP_ZMP_PHASE_TRANSFER_2 = 3
};

/* The reference x (m, relative to B's midpoint at the start) and the phase
 * at time t >= 0 for step length L and phases ph (rsp_zmp_timing_eval).
 * s (may be NULL) receives the progress 0..1 within the phase. */
double rsp_zmp_reference_x(double L, const rsp_zmp_phases_t *ph, double t, int *phase, double *s);

/* Sampled: n values at k dt into ref (and phases into phase if not NULL).
 * Returns 0, RSP_EINVAL. */
int rsp_zmp_reference_sample(double L, const rsp_zmp_phases_t *ph, double dt, int n, double *ref, int *phase,
                             rsp_err_t *err);

#ifdef __cplusplus
}
#endif
#endif
