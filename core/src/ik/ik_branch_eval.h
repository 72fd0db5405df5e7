/* The elbow-circle function of the geometric IK (see ik_geometric.c) and its
 * root search interface. Internal to rsp_core. */
#ifndef RSP_IK_BRANCH_EVAL_H
#define RSP_IK_BRANCH_EVAL_H

#include "rsp/rsp_ik.h"

#include <math.h>
#include <stdint.h>
#include <stddef.h>

/* Rows of ik_setup_t.kv: the kernel's constants (X, Y: the two 2-D
 * components). */
enum {
    IK_KV_P0X, IK_KV_P0Y, IK_KV_P1X, IK_KV_P1Y, IK_KV_P2X, IK_KV_P2Y,
    IK_KV_Q0X, IK_KV_Q0Y, IK_KV_Q1X, IK_KV_Q1Y, IK_KV_Q2X, IK_KV_Q2Y,
    IK_KV_WAX, IK_KV_WAY, IK_KV_W6X, IK_KV_W6Y, IK_KV_C0, IK_KV_C1,
    IK_KV_C2, IK_KV_C3, IK_KV_DE, IK_KV_ELL2, IK_KV_AX2, IK_KV_AX2ELL2,
    IK_KV_AY, IK_KV_AX2AY, IK_KV_AX, IK_KV_AXELL2, IK_KV_AXAY,
    IK_KV_N
};

/* Per-query constants of f(phi); see ik_geometric.c. */
typedef struct ik_setup {
    double S[3], W[3], w[3];
    double c[3], U[3], V[3];      /* circle centre and rho*u, rho*v */
    double yA[3], zA[3], xA[3];
    double x6[3], y6[3], z6[3];
    double P0[2], P1[2], P2[2];   /* d_A(phi) = P0 + cos P1 + sin P2 */
    double Q0[2], Q1[2], Q2[2];   /* e_6(phi) = Q0 - cos Q1 - sin Q2 */
    double wA[2], w6[2];          /* w projected on (y_A, z_A) and (x6, z6) */
    double C[4];                  /* C[i][j] = (x6,z6)_i . (y_A,z_A)_j */
    double de;                    /* d.e, constant on the circle */
    double ax, ay;                /* link_a = (ax, ay, 0) */
    double ell2, ax2;             /* ay^2, ax^2 */
    double axay, ax2ay, axell2, ax2ell2;
    /* The constants above that the branch kernel reads, each broadcast to
     * four lanes (ik_setup_vectors; order in ik_branch_eval.c). */
    double kv[IK_KV_N][4] __attribute__((aligned(32)));
} ik_setup_t;

/* Fills k->kv from the scalar constants (ik_branch_eval.c). */
void ik_setup_vectors(ik_setup_t *k);

/* f and df/dphi of the four branches (index 2*s + w) at one phi. */
typedef struct ik_eval {
    double f[4], df[4];
    double disc1, disc2;          /* h^2 - ay^2, k^2 - ax^2 (unclamped) */
} ik_eval_t;

#define IK_BIT_VALID 65536

/* Outputs of ik_eval_points, structure of arrays: entry i of each array. */
typedef struct ik_eval_out {
    double *f[4], *df[4];
    double *disc1, *disc2;
    /* Optional (may be NULL): scan bits, bit br of each nibble: f > 0,
     * f == 0, |f| decreasing, |f| increasing with phi; IK_BIT_VALID: both
     * discriminants >= 0 (a located edge's counting as 0). */
    int64_t *bits;
    /* Optional input (may be NULL): 1 or 2 marks a located branch edge,
     * where disc1 or disc2 is taken as exactly 0 (it rounds either way)
     * and df reports the finite dF/dt, t = sqrt(|phi - phi_edge|), instead
     * of the infinite phi slope: F(t) is smooth across the edge (t < 0 is
     * the other shoulder or wrist branch), so the edge intervals get the
     * same Hermite tests as regular ones. */
    const unsigned char *edge;
} ik_eval_out_t;

/* f, df/dphi and the discriminants of the four branches at n points given
 * by cos and sin (ik_branch_eval.c): four points per vector step with AVX2,
 * two on the SSE2 baseline, results identical on both. With out->edge set a
 * separate kernel instance handles the edge lanes. */
void ik_eval_points(const ik_setup_t *k, int n, const double *c, const double *s,
                    const ik_eval_out_t *out);

/* The joint angles of the FR chain for n elbows at (cos phi, sin phi) =
 * (c[i], s[i]) on branches br[i] are q_j = atan2(y[j n + i], x[j n + i]),
 * j = 0..5 (ik_joints_kernel.inc): with y2 from choice 1 and x4 from
 * choice 2 (ik_geometric.c), x2 = (d - ay y2) / ax and y4 = (e - ax x4) / ay
 * (unit vectors by construction), each joint's cos and sin are projections
 * on the previous frame, in closed form from the 2-D projections. */
void ik_joint_args_n(const ik_setup_t *k, int n, const double *c, const double *s, const int *br,
                     double *y, double *x);

/* out[i] = atan2(y[i], x[i]) within 3.4e-16 rad (small angles to relative
 * precision; zeros, infinities and NaN as the C library), vectorised like
 * ik_eval_points (ik_atan2_kernel.inc); the joint angles of all solutions
 * in one call. */
void ik_atan2_n(int n, const double *y, const double *x, double *out);

/* The instruction-set paths of the kernels above (ik_branch_eval.c): the
 * same operations in the same order on each, so the same bits (test_ik_
 * kernel_paths compares them). ik_eval_points and the others take the
 * fastest one the CPU has; the _on variants take the one given (one that
 * ik_kernel_path_available says the CPU has). */
enum { IK_PATH_SSE2 = 0, IK_PATH_VEX128 = 1, IK_PATH_AVX2 = 2 };
int ik_kernel_path_auto(void);
int ik_kernel_path_available(int path);
void ik_eval_points_on(int path, const ik_setup_t *k, int n, const double *c, const double *s,
                       const ik_eval_out_t *out);
void ik_atan2_n_on(int path, int n, const double *y, const double *x, double *out);
void ik_joint_args_n_on(int path, const ik_setup_t *k, int n, const double *c, const double *s,
                        const int *br, double *y, double *x);

/* The per-query constants of a link-6 pose of the FR chain (ik_geometric.c);
 * 0 when the elbow circle is degenerate (no solution). */
int ik_setup_pose(const rsp_model_t *m, const rsp_foot_pose_t *pose, ik_setup_t *k);

/* One point. */
static inline void ik_eval_at(const ik_setup_t *k, double cp, double sp, ik_eval_t *e)
{
    const ik_eval_out_t o = {{&e->f[0], &e->f[1], &e->f[2], &e->f[3]},
                             {&e->df[0], &e->df[1], &e->df[2], &e->df[3]}, &e->disc1, &e->disc2, NULL,
                             NULL};
    ik_eval_points(k, 1, &cp, &sp, &o);
}

/* cos and sin of a + t from those of a, for |t| <= 2 pi / 48 (one sample
 * interval): Taylor series, truncation below 5e-18, cheaper than the
 * library calls. */
static inline void ik_rotate(double ca, double sa, double t, double *c, double *s)
{
    const double t2 = t * t;
    const double st = t * (1.0 + t2 * (-1.0 / 6 + t2 * (1.0 / 120 + t2 * (-1.0 / 5040 +
                      t2 * (1.0 / 362880)))));
    const double ct = 1.0 + t2 * (-0.5 + t2 * (1.0 / 24 + t2 * (-1.0 / 720 + t2 * (1.0 / 40320 +
                      t2 * (-1.0 / 3628800)))));
    *c = ca * ct - sa * st;
    *s = sa * ct + ca * st;
}

typedef struct ik_root_list {
    int n;
    double phi[RSP_IK_MAX_SOLUTIONS];
    double c[RSP_IK_MAX_SOLUTIONS], s[RSP_IK_MAX_SOLUTIONS]; /* cos, sin of phi */
    int branch[RSP_IK_MAX_SOLUTIONS];
    double slope[RSP_IK_MAX_SOLUTIONS]; /* df/dphi at the root: the elbow bit */
} ik_root_list_t;

/* Every root of the four branches on the elbow circle (ik_root_search.c). */
void ik_find_all_roots(const ik_setup_t *k, ik_root_list_t *rl);

#endif
