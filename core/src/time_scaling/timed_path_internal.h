/* Shared by the timed path (timed_path.c), its flat form (flat_path.c) and
 * the gaits that sample through them (crawl_gait.c, zmp_gait.c): the path's
 * storage and the one evaluation every sampler goes through. */
#ifndef RSP_TIMED_PATH_INTERNAL_H
#define RSP_TIMED_PATH_INTERNAL_H

#include "rsp/rsp_timed_path.h"

#define TP_D 32 /* body x, y, z, yaw and the 28 joints */

struct rsp_timed_path {
    const rsp_model_t *model;
    int cap, gcap, n, solved, periodic;
    double (*c)[TP_D], (*m)[TP_D]; /* samples, the spline's second derivatives */
    double *tri;             /* the spline solve's scratch */
    double *s, *t;
    unsigned *stance;
    int *phase;
    unsigned char *seg_start; /* 1: a segment starts at this sample */
    rsp_ts_point_t *grid;
    double *gs, *gf;          /* grid: s, and its place f in spline interval glo */
    int *glo, ng;
    rsp_time_scaling_t *ts;
    double T, advance_x;
};

/* What sampling a timed path reads, wherever it lives (the path's heap
 * arrays or a flat path's memory): n >= 2 samples, ng >= 2 profile points
 * (s, x = s'^2, u, t), the saturation rule's linear timing, the periodic
 * wrap of the path itself (T, advance_x) and an outer cycle (the crawl's:
 * cycle_T > 0 wraps t first and advances the body by cycle_L per cycle);
 * t outside [t_lo, t_hi] is refused. */
typedef struct tp_view {
    int n, ng, linear, periodic;
    const double (*c)[TP_D], (*m)[TP_D];
    const double *s;
    const unsigned *stance;
    const int *phase;
    const double *gs, *gx, *gu, *gt;
    double T, advance_x;
    double cycle_T, cycle_L;
    double t_lo, t_hi;
} tp_view_t;

/* The view of a solved timed path (no outer cycle, any finite t); 0, or
 * RSP_EINVAL if it is not solved. */
int tp_view_of(const rsp_timed_path_t *p, tp_view_t *v);
/* The configuration at time t: the one implementation behind
 * rsp_timed_path_sample, rsp_crawl_plan_sample, rsp_zmp_plan_sample and
 * rsp_flat_path_sample. Returns 0 or RSP_EINVAL. */
int tp_view_sample(const tp_view_t *v, double t, double body[4], double q[RSP_NUM_JOINTS], unsigned *stance,
                   int *phase);
/* Copy the view's arrays into the flat path at mem (rsp_flat_path.h). */
int tp_flatten(const tp_view_t *v, void *mem, size_t bytes, rsp_err_t *err);

#endif
