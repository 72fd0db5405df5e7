/* Internal layout of the value-iteration mesh (vi_mesh.c, value_iteration.c). */
#ifndef RSP_VI_INTERNAL_H
#define RSP_VI_INTERNAL_H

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

#endif
