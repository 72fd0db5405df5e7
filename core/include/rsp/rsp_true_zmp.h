/* The true ZMP of a motion from the 198 point masses (Ha & Byl sec. II.B,
 * eq. (2)): each of the 33 rigid bodies is an equivalent-inertia set of six
 * point masses (rsp_model_point_masses), so their accelerations carry the
 * bodies' rotational effects that the single-point-mass cart-table model
 * neglects. With the ground at z = 0 (world frame, gravity -z):
 *   x_zmp = sum m_i (x_i (g + zdd_i) - z_i xdd_i) / sum m_i (g + zdd_i),
 * likewise for y: eq. (2) normalised by the total vertical force (the paper
 * prints the numerator with unit masses). Accelerations come from three
 * consecutive configurations dt apart by central differences (second order
 * in dt; exact for motions quadratic in time). */
#ifndef RSP_TRUE_ZMP_H
#define RSP_TRUE_ZMP_H

#include "rsp/rsp_model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Scratch for the point-mass positions (preallocated). */
typedef struct rsp_zmp_work rsp_zmp_work_t;
int rsp_zmp_work_create(const rsp_model_t *model, rsp_zmp_work_t **out, rsp_err_t *err);
void rsp_zmp_work_destroy(rsp_zmp_work_t *w);

/* True ZMP at the middle of configurations c[0], c[1], c[2] (t - dt, t,
 * t + dt). zmp = (x, y) in the world; com (may be NULL) = the COM at t.
 * Returns 0, RSP_EINVAL (bad dt, non-finite input, or no vertical force:
 * the robot would be in free fall). No allocation. */
int rsp_true_zmp(const rsp_model_t *model, rsp_zmp_work_t *w, const rsp_config_t c[3], double dt,
                 double zmp[2], double com[3]);

#ifdef __cplusplus
}
#endif
#endif
