/* Internal layout of the value-iteration mesh (vi_mesh.c, value_iteration.c). */
#ifndef RSP_VI_INTERNAL_H
#define RSP_VI_INTERNAL_H

#include "rsp/rsp_swing.h"
#include "rsp/rsp_value_iteration.h"

struct rsp_vi_mesh {
    rsp_vi_params_t p;
    int n, n_valid, n_actions;
    double (*actions)[4];   /* dx, dy, dz (m), dyaw (steps) */
    double (*q)[7];         /* joints per state (q7 = yaw) */
    unsigned char *valid;
    uint64_t *off;          /* CSR offsets, n + 1 */
    int32_t *tgt;
    float *cost;            /* s */
};

/* Coordinates (x, y, z, yaw) of flat state s of a mesh with these axes. */
static inline void vi_coords(const rsp_vi_params_t *p, int s, double c[4])
{
    const int kyaw = s % p->yaw_count;
    s /= p->yaw_count;
    const int kz = s % p->z.count;
    s /= p->z.count;
    const int ky = s % p->y.count, kx = s / p->y.count;
    c[0] = p->x.min + kx * p->x.step;
    c[1] = p->y.min + ky * p->y.step;
    c[2] = p->z.min + kz * p->z.step;
    c[3] = -3.14159265358979323846 + kyaw * (2.0 * 3.14159265358979323846 / p->yaw_count);
}

/* Swing path through states[0..n-1] (rsp_crawl_vi_path_to_swing). */
int vi_states_to_swing(const rsp_vi_params_t *p, const int32_t *states, int n, int n_states,
                       rsp_swing_path_t *path);

#endif
