/* Evaluation of the four IK branches on the elbow circle, four phi samples
 * per step (see ik_branch_eval.h and the header of ik_geometric.c), and the
 * joint angles of the solutions (ik_joints_kernel.inc, ik_atan2_kernel.inc),
 * with the same AVX2 / SSE2 dispatch. */
#include "ik_branch_eval.h"

#include <string.h>

typedef double v4d __attribute__((vector_size(32)));
typedef double v2d __attribute__((vector_size(16)));
/* The same, allowed to alias the double rows of ik_setup_t.kv. */
typedef double v4d_a __attribute__((vector_size(32), may_alias));
typedef double v2d_a __attribute__((vector_size(16), may_alias));

/* Bitwise select on vector lanes: m ? a : 0 (m from a lane comparison). */
#define V_AND(m, a) ((VD)((__typeof__(m))(a) & (m)))
/* m ? a : b, lane by lane */
#define V_SEL(m, a, b) ((VD)(((__typeof__(m))(a) & (m)) | ((__typeof__(m))(b) & ~(m))))

/* With h^2 = |d_A|^2, k^2 = |e_6|^2 and r1, r2 the square roots of the
 * discriminants,
 *   h^2 k^2 f = A0 + s r1 A1 + w r2 A2 + s w r1 r2 A3,
 * where A0..A3 are trigonometric polynomials (degree 4, 3, 3, 2) in the 2-D
 * projections: about 200 flops and one division, 1/(r1 r2 h^2 k^2), per
 * vector step. A discriminant below 0 is clamped (f stays continuous); the
 * infinite slope of r at a branch edge is reported as 0. Written on 4-lane
 * vectors, without fused multiply-adds (-ffp-contract=off for this file),
 * so the AVX2 clone and the baseline SSE2 code give identical bits, and IK
 * tables the same bytes on either (FMA contraction was measured at 3 %
 * faster on this machine: not worth that). */
/* Instances, same operations in the same order: four lanes with AVX2; two
 * lanes with AVX2's VEX encoding, for the branch kernel and atan2 on Zen 1
 * (family 17h up to Zen+), which executes every 256-bit operation as two
 * 128-bit halves: the branch kernel is bound by its loads and stores
 * (constants, spills) there, and two lanes without the split are ~10 %
 * faster per point; atan2 is bound by its latency chain, and two lanes
 * keep more steps in the reorder window (~20 % faster). The joint
 * arguments gained nothing that way (that path uses their four-lane
 * instance). And two lanes on the SSE2 baseline (GCC splits wider generic
 * vectors badly there). */
#ifndef RSP_IK_NO_AVX2 /* define it to build and test the baseline path alone */
#define VD v4d
#define VDA v4d_a
#define VW 4
#define KERNEL_ATTR __attribute__((target("avx2")))
#define any_lane(m) ((m)[0] | (m)[1] | (m)[2] | (m)[3])
#define BRANCH_POINTS eval_points_avx2
#define BRANCH_EDGES eval_edges_avx2
#include "ik_branch_instances.inc"
#define ATAN2_KERNEL atan2_avx2
#include "ik_atan2_kernel.inc"
#undef ATAN2_KERNEL
#define JOINTS_KERNEL joint_args_avx2
#include "ik_joints_kernel.inc"
#undef JOINTS_KERNEL
#undef VD
#undef VDA
#undef VW
#undef KERNEL_ATTR
#undef any_lane
#endif
/* two lanes: the VEX128 branch kernel, then the SSE2 baseline */
#define VD v2d
#define VDA v2d_a
#define VW 2
#define any_lane(m) ((m)[0] | (m)[1])
#ifndef RSP_IK_NO_AVX2
#define KERNEL_ATTR __attribute__((target("avx2")))
#define BRANCH_POINTS eval_points_vex128
#define BRANCH_EDGES eval_edges_vex128
#include "ik_branch_instances.inc"
#define ATAN2_KERNEL atan2_vex128
#include "ik_atan2_kernel.inc"
#undef ATAN2_KERNEL
#undef KERNEL_ATTR
#endif
#define KERNEL_ATTR
#define BRANCH_POINTS eval_points_sse2
#define BRANCH_EDGES eval_edges_sse2
#include "ik_branch_instances.inc"
#define ATAN2_KERNEL atan2_sse2
#include "ik_atan2_kernel.inc"
#define JOINTS_KERNEL joint_args_sse2
#include "ik_joints_kernel.inc"

void ik_setup_vectors(ik_setup_t *k)
{
    double v[IK_KV_N];
    for (int i = 0; i < 2; i++) {
        v[IK_KV_P0X + i] = k->P0[i];
        v[IK_KV_P1X + i] = k->P1[i];
        v[IK_KV_P2X + i] = k->P2[i];
        v[IK_KV_Q0X + i] = k->Q0[i];
        v[IK_KV_Q1X + i] = k->Q1[i];
        v[IK_KV_Q2X + i] = k->Q2[i];
        v[IK_KV_WAX + i] = k->wA[i];
        v[IK_KV_W6X + i] = k->w6[i];
    }
    for (int i = 0; i < 4; i++)
        v[IK_KV_C0 + i] = k->C[i];
    v[IK_KV_DE] = k->de;
    v[IK_KV_ELL2] = k->ell2;
    v[IK_KV_AX2] = k->ax2;
    v[IK_KV_AX2ELL2] = k->ax2ell2;
    v[IK_KV_AY] = k->ay;
    v[IK_KV_AX2AY] = k->ax2ay;
    v[IK_KV_AX] = k->ax;
    v[IK_KV_AXELL2] = k->axell2;
    v[IK_KV_AXAY] = k->axay;
    for (int i = 0; i < IK_KV_N; i++)
        for (int l = 0; l < 4; l++)
            k->kv[i][l] = v[i];
}

int ik_kernel_path_auto(void)
{
#ifndef RSP_IK_NO_AVX2
    if (__builtin_cpu_supports("avx2"))
        return __builtin_cpu_is("znver1") ? IK_PATH_VEX128 : IK_PATH_AVX2;
#endif
    return IK_PATH_SSE2;
}

int ik_kernel_path_available(int path)
{
#ifndef RSP_IK_NO_AVX2
    if (path == IK_PATH_AVX2 || path == IK_PATH_VEX128)
        return __builtin_cpu_supports("avx2");
#endif
    return path == IK_PATH_SSE2;
}

void ik_eval_points_on(int path, const ik_setup_t *k, int n, const double *c, const double *s,
                       const ik_eval_out_t *out)
{
#ifndef RSP_IK_NO_AVX2
    if (path == IK_PATH_AVX2) {
        (out->edge ? eval_edges_avx2 : eval_points_avx2)(k, n, c, s, out);
        return;
    }
    if (path == IK_PATH_VEX128) {
        (out->edge ? eval_edges_vex128 : eval_points_vex128)(k, n, c, s, out);
        return;
    }
#endif
    (void)path;
    (out->edge ? eval_edges_sse2 : eval_points_sse2)(k, n, c, s, out);
}

void ik_eval_points(const ik_setup_t *k, int n, const double *c, const double *s,
                    const ik_eval_out_t *out)
{
    ik_eval_points_on(ik_kernel_path_auto(), k, n, c, s, out);
}

void ik_atan2_n_on(int path, int n, const double *y, const double *x, double *out)
{
#ifndef RSP_IK_NO_AVX2
    if (path == IK_PATH_AVX2) {
        atan2_avx2(n, y, x, out);
        return;
    }
    if (path == IK_PATH_VEX128) {
        atan2_vex128(n, y, x, out);
        return;
    }
#endif
    (void)path;
    atan2_sse2(n, y, x, out);
}

void ik_atan2_n(int n, const double *y, const double *x, double *out)
{
    ik_atan2_n_on(ik_kernel_path_auto(), n, y, x, out);
}

void ik_joint_args_n_on(int path, const ik_setup_t *k, int n, const double *c, const double *s,
                        const int *br, double *y, double *x)
{
#ifndef RSP_IK_NO_AVX2
    if (path == IK_PATH_AVX2 || path == IK_PATH_VEX128) {
        joint_args_avx2(k, n, c, s, br, y, x, n);
        return;
    }
#endif
    (void)path;
    joint_args_sse2(k, n, c, s, br, y, x, n);
}

void ik_joint_args_n(const ik_setup_t *k, int n, const double *c, const double *s, const int *br,
                     double *y, double *x)
{
    ik_joint_args_n_on(ik_kernel_path_auto(), k, n, c, s, br, y, x);
}
