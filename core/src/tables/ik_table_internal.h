/* Helpers shared by the IK table builder (ik_table_build.c), the loader and
 * lookup (ik_table_lookup.c) and the yaw law (yaw_law.c). Internal to
 * rsp_core; layout in tables/FORMAT.md "IK lookup table (kind 1)". */
#ifndef RSP_IK_TABLE_INTERNAL_H
#define RSP_IK_TABLE_INTERNAL_H

#include <math.h>
#include <stdint.h>

#include "rsp/rsp_ik_table.h"

/* Grid dimensions, slowest first: x, y, z, yaw[, pitch]. */
#define IKT_MAX_DIMS 5

static inline const char *ikt_dim_name(int d)
{
    static const char *const names[IKT_MAX_DIMS] = {"x", "y", "z", "yaw", "pitch"};
    return (d >= 0 && d < IKT_MAX_DIMS) ? names[d] : "?";
}

/* Wrap to [-pi, pi) (no work for angles already inside). */
static inline double ikt_wrap_angle(double a)
{
    if (a >= -M_PI && a < M_PI)
        return a;
    a = fmod(a + M_PI, 2.0 * M_PI);
    if (a < 0.0)
        a += 2.0 * M_PI;
    return a - M_PI;
}

/* A periodic axis must span exactly 2 pi. */
static inline int ikt_spans_2pi(uint32_t count, double step)
{
    return fabs(count * step - 2.0 * M_PI) <= 1e-9;
}

/* Row-major record strides (last dimension fastest); returns the point count. */
static inline uint64_t ikt_strides(int nd, const rsp_ik_axis_t *ax, uint64_t *stride)
{
    stride[nd - 1] = 1;
    for (int d = nd - 2; d >= 0; d--)
        stride[d] = stride[d + 1] * ax[d + 1].count;
    return stride[0] * ax[0].count;
}

/* Joint distance used for continuity and for picking among solutions: max
 * over q1..q6 of |a - b|, the roll joints (q1, q3, q5) wrapped. */
static inline double ikt_joint_dist(const double *a, const double *b)
{
    double m = 0.0;
    for (int j = 0; j < 6; j++) {
        double d = a[j] - b[j];
        if (!(j & 1))
            d = ikt_wrap_angle(d);
        m = fmax(m, fabs(d));
    }
    return m;
}

static inline void ikt_record_q(const rsp_ik_record_t *r, double q[6])
{
    for (int j = 0; j < 6; j++)
        q[j] = r->q[j];
}

#endif
