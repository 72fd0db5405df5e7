/* Specialised kinematics of joints 1..6 for Newton iterations (the IK table
 * lookup): one pass gives the link-6 rotation, J7 and the 6x6 Jacobian of
 * (v_J7, omega) with respect to q1..q6, from the joints' cosines and sines,
 * which the caller can advance by small steps without calling sin/cos.
 * Same chain as rsp_limb_fk (limb_fk.c): T(q) = Rx(q1) Ry(-q2) Tr(a) Rx(q3)
 * Ry(-q4) Tr(a) Rx(q5) Ry(-q6) Tr(b) in the limb base frame. Internal. */
#ifndef RSP_LIMB_FK_FAST_H
#define RSP_LIMB_FK_FAST_H

#include <math.h>

#include "rsp/rsp_kinematics.h"

/* c[k], s[k]: cos and sin of q[k], k = 0..5. Out: R6 the link-6 rotation
 * in B (row-major, = rsp_limb_fk's R[5]), j7 the joint-7 centre in B and,
 * unless J is NULL, J the row-major 6x6 Jacobian (rows 0-2 dJ7/dq, rows 3-5
 * omega/dq; = rsp_limb_jacobian's first six columns at RSP_POINT_J7). */
void rsp_limb_fk6(const rsp_model_t *model, rsp_limb_t limb, const double c[6], const double s[6],
                  double R6[9], double j7[3], double J[36]);

/* cos(q + d), sin(q + d) from c = cos q, s = sin q, for |d| <= 0.05
 * (Taylor to d^8: truncation below 1e-17). */
static inline void rsp_sincos_advance(double *c, double *s, double d)
{
    const double d2 = d * d;
    const double sd = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0)));
    const double cd = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0 * (1.0 - d2 / 56.0)));
    const double c1 = *c * cd - *s * sd, s1 = *s * cd + *c * sd;
    *c = c1;
    *s = s1;
}

#endif
