/* Specialised FK + 6x6 Jacobian of joints 1..6 (limb_fk_fast.h). The
 * elementary rotations only mix two columns of the running frame, so each
 * joint costs 6 multiply-adds instead of a 3x3 product. */
#include "limb_fk_fast.h"

#include "model_internal.h"

/* R <- R Rx(q): columns 1, 2 turn. */
static inline void post_rotx(double R[9], double c, double s)
{
    for (int i = 0; i < 3; i++) {
        const double y = R[3 * i + 1], z = R[3 * i + 2];
        R[3 * i + 1] = c * y + s * z;
        R[3 * i + 2] = c * z - s * y;
    }
}

/* R <- R Ry(-q): columns 0, 2 turn. */
static inline void post_rotny(double R[9], double c, double s)
{
    for (int i = 0; i < 3; i++) {
        const double x = R[3 * i], z = R[3 * i + 2];
        R[3 * i] = c * x + s * z;
        R[3 * i + 2] = c * z - s * x;
    }
}

static inline void add_rv(double p[3], const double R[9], const double v[3])
{
    p[0] += R[0] * v[0] + R[1] * v[1] + R[2] * v[2];
    p[1] += R[3] * v[0] + R[4] * v[1] + R[5] * v[2];
    p[2] += R[6] * v[0] + R[7] * v[1] + R[8] * v[2];
}

void rsp_limb_fk6(const rsp_model_t *model, rsp_limb_t limb, const double c[6], const double s[6],
                  double R6[9], double j7[3], double J[36])
{
    const double *a = model->p.link_a, *b = model->p.link_b;
    double R[9], axis[6][3], org[3][3];
    for (int i = 0; i < 9; i++)
        R[i] = model->base_R[limb][i];
    double p[3] = {model->base_origin[limb][0], model->base_origin[limb][1],
                   model->base_origin[limb][2]};
    for (int k = 0; k < 6; k++) {
        if (k & 1) {
            /* Pitch joint: axis -y of the frame (unchanged by Ry). */
            axis[k][0] = -R[1]; axis[k][1] = -R[4]; axis[k][2] = -R[7];
            post_rotny(R, c[k], s[k]);
            add_rv(p, R, k == 5 ? b : a); /* Tr(a) after joints 2, 4; Tr(b) after 6 */
        } else {
            /* Roll joint: axis x of the frame (unchanged by Rx). */
            org[k / 2][0] = p[0]; org[k / 2][1] = p[1]; org[k / 2][2] = p[2];
            axis[k][0] = R[0]; axis[k][1] = R[3]; axis[k][2] = R[6];
            post_rotx(R, c[k], s[k]);
        }
    }
    for (int i = 0; i < 9; i++)
        R6[i] = R[i];
    j7[0] = p[0]; j7[1] = p[1]; j7[2] = p[2];
    if (!J)
        return;
    for (int k = 0; k < 6; k++) {
        const double *ax = axis[k], *o = org[k / 2];
        const double r0 = p[0] - o[0], r1 = p[1] - o[1], r2 = p[2] - o[2];
        J[0 * 6 + k] = ax[1] * r2 - ax[2] * r1;
        J[1 * 6 + k] = ax[2] * r0 - ax[0] * r2;
        J[2 * 6 + k] = ax[0] * r1 - ax[1] * r0;
        J[3 * 6 + k] = ax[0];
        J[4 * 6 + k] = ax[1];
        J[5 * 6 + k] = ax[2];
    }
}
