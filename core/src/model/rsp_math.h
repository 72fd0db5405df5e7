/* Small fixed-size vector/matrix helpers (row-major 3x3), header-only so the
 * hot kinematics loops inline them. Internal to rsp_core. */
#ifndef RSP_MATH_H
#define RSP_MATH_H

#include <math.h>
#include <string.h>

static inline void v3_set(double r[3], double x, double y, double z) { r[0] = x; r[1] = y; r[2] = z; }
static inline void v3_copy(double r[3], const double a[3]) { r[0] = a[0]; r[1] = a[1]; r[2] = a[2]; }
static inline void v3_add(double r[3], const double a[3], const double b[3])
{ r[0] = a[0] + b[0]; r[1] = a[1] + b[1]; r[2] = a[2] + b[2]; }
static inline void v3_sub(double r[3], const double a[3], const double b[3])
{ r[0] = a[0] - b[0]; r[1] = a[1] - b[1]; r[2] = a[2] - b[2]; }
static inline void v3_scale(double r[3], const double a[3], double s)
{ r[0] = a[0] * s; r[1] = a[1] * s; r[2] = a[2] * s; }
/* r = a + s*b */
static inline void v3_axpy(double r[3], const double a[3], double s, const double b[3])
{ r[0] = a[0] + s * b[0]; r[1] = a[1] + s * b[1]; r[2] = a[2] + s * b[2]; }
static inline double v3_dot(const double a[3], const double b[3])
{ return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static inline void v3_cross(double r[3], const double a[3], const double b[3])
{
    double x = a[1] * b[2] - a[2] * b[1], y = a[2] * b[0] - a[0] * b[2], z = a[0] * b[1] - a[1] * b[0];
    r[0] = x; r[1] = y; r[2] = z;
}
static inline double v3_norm(const double a[3]) { return sqrt(v3_dot(a, a)); }
static inline double v3_dist(const double a[3], const double b[3])
{ double d[3]; v3_sub(d, a, b); return v3_norm(d); }

static inline void m3_identity(double R[9])
{ memset(R, 0, 9 * sizeof R[0]); R[0] = R[4] = R[8] = 1.0; }
/* Column j of R. */
static inline void m3_col(double c[3], const double R[9], int j) { c[0] = R[j]; c[1] = R[3 + j]; c[2] = R[6 + j]; }
static inline void m3_set_col(double R[9], int j, const double c[3]) { R[j] = c[0]; R[3 + j] = c[1]; R[6 + j] = c[2]; }
static inline void m3_mul(double r[9], const double a[9], const double b[9])
{
    double t[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            t[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
    memcpy(r, t, sizeof t);
}
/* r = a^T b */
static inline void m3_tmul(double r[9], const double a[9], const double b[9])
{
    double t[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            t[3 * i + j] = a[i] * b[j] + a[3 + i] * b[3 + j] + a[6 + i] * b[6 + j];
    memcpy(r, t, sizeof t);
}
static inline void m3_transpose(double r[9], const double a[9])
{
    double t[9] = {a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]};
    memcpy(r, t, sizeof t);
}
static inline void m3_vmul(double r[3], const double R[9], const double v[3])
{
    double x = R[0] * v[0] + R[1] * v[1] + R[2] * v[2];
    double y = R[3] * v[0] + R[4] * v[1] + R[5] * v[2];
    double z = R[6] * v[0] + R[7] * v[1] + R[8] * v[2];
    r[0] = x; r[1] = y; r[2] = z;
}
/* r = R^T v */
static inline void m3_tvmul(double r[3], const double R[9], const double v[3])
{
    double x = R[0] * v[0] + R[3] * v[1] + R[6] * v[2];
    double y = R[1] * v[0] + R[4] * v[1] + R[7] * v[2];
    double z = R[2] * v[0] + R[5] * v[1] + R[8] * v[2];
    r[0] = x; r[1] = y; r[2] = z;
}
static inline void m3_rotx(double R[9], double a)
{ double c = cos(a), s = sin(a); double t[9] = {1, 0, 0, 0, c, -s, 0, s, c}; memcpy(R, t, sizeof t); }
static inline void m3_roty(double R[9], double a)
{ double c = cos(a), s = sin(a); double t[9] = {c, 0, s, 0, 1, 0, -s, 0, c}; memcpy(R, t, sizeof t); }
static inline void m3_rotz(double R[9], double a)
{ double c = cos(a), s = sin(a); double t[9] = {c, -s, 0, s, c, 0, 0, 0, 1}; memcpy(R, t, sizeof t); }
/* Rotation angle of R^T Q (geodesic distance), robust near 0 and pi. */
static inline double m3_angle_between(const double R[9], const double Q[9])
{
    double D[9];
    m3_tmul(D, R, Q);
    double s = 0.5 * sqrt((D[7] - D[5]) * (D[7] - D[5]) + (D[2] - D[6]) * (D[2] - D[6]) +
                          (D[3] - D[1]) * (D[3] - D[1]));
    double c = 0.5 * (D[0] + D[4] + D[8] - 1.0);
    return atan2(s, c);
}
/* Wrap an angle to (-pi, pi]. */
static inline double wrap_pi(double a)
{
    double w = remainder(a, 2.0 * M_PI);
    return (w <= -M_PI) ? w + 2.0 * M_PI : w;
}

#endif
