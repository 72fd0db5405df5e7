/* The IK kernels' instruction-set paths (AVX2 four lanes, VEX two lanes,
 * SSE2 two lanes; core/src/ik/ik_branch_eval.c) give the same bits: the branch
 * kernel (values, slopes, discriminants, scan bits, with and without located
 * edges), the joint arguments and atan2, on random poses and points, for
 * every call size up to three vector steps (partial steps included). That
 * is what makes the IK tables the same bytes on any x86-64 machine. Paths
 * the CPU (or a build with RSP_IK_NO_AVX2) lacks are skipped, and said so. */
#include "../../core/src/ik/ik_branch_eval.h"
#include "rsp_test.h"
#include "support/default_model.h"
#include "support/random_joints.h"

#include <string.h>

enum { NP = 13 }; /* points per call, at most: three AVX2 steps and a partial one */

typedef struct evals {
    double f[4][NP], df[4][NP], d1[NP], d2[NP];
    int64_t bits[NP];
} evals_t;

/* Whether the results of point i agree bit for bit: the discriminants
 * always; f, its slope and the scan bits where a branch may exist (the
 * kernel's margin; elsewhere they are not defined: a vector step of four
 * lanes computes them where one of two would skip). */
static int same_at(const ik_setup_t *k, const evals_t *a, const evals_t *b, int i)
{
    if (memcmp(&a->d1[i], &b->d1[i], sizeof(double)) ||
        memcmp(&a->d2[i], &b->d2[i], sizeof(double)))
        return 0;
    if (!(a->d1[i] > -1e-3 * k->ell2 && a->d2[i] > -1e-3 * k->ax2))
        return 1;
    for (int br = 0; br < 4; br++)
        if (memcmp(&a->f[br][i], &b->f[br][i], sizeof(double)) ||
            memcmp(&a->df[br][i], &b->df[br][i], sizeof(double)))
            return 0;
    return a->bits[i] == b->bits[i];
}

static void eval_on(int path, const ik_setup_t *k, int n, const double *c, const double *s,
                    const unsigned char *edge, evals_t *e)
{
    memset(e, 0, sizeof *e);
    const ik_eval_out_t out = {{e->f[0], e->f[1], e->f[2], e->f[3]},
                               {e->df[0], e->df[1], e->df[2], e->df[3]}, e->d1, e->d2, e->bits,
                               edge};
    ik_eval_points_on(path, k, n, c, s, &out);
}

int main(void)
{
    rsp_model_t *m = test_default_model();
    CHECK(m != NULL);
    if (!m)
        return rsp_test_finish("test_ik_kernel_paths");
    const char *name[3] = {"SSE2", "VEX128", "AVX2"};
    int have[3];
    for (int p = 0; p < 3; p++) {
        have[p] = ik_kernel_path_available(p);
        printf("path %s: %s\n", name[p],
               have[p] ? "compared" : "not available (CPU or build), skipped");
    }
    CHECK(have[IK_PATH_SSE2]);
    CHECK(ik_kernel_path_available(ik_kernel_path_auto()));
    unsigned long long seed = 4242;
    long compared = 0, differ[3] = {0, 0, 0};
    int poses = 0;
    while (poses < 1500) {
        double q[7];
        test_random_joints(&seed, q);
        rsp_foot_pose_t pose;
        rsp_limb_fk_pose(m, RSP_LIMB_FR, q, &pose, NULL);
        ik_setup_t k;
        if (!ik_setup_pose(m, &pose, &k))
            continue;
        poses++;
        const int n = 1 + poses % NP;
        double c[NP], s[NP], y[6 * NP], x[6 * NP];
        unsigned char edge[NP];
        int br[NP];
        for (int i = 0; i < n; i++) {
            const double phi = 2.0 * M_PI * test_urand(&seed);
            c[i] = cos(phi);
            s[i] = sin(phi);
            const double u = test_urand(&seed);
            edge[i] = (unsigned char)(u < 0.2 ? 1 : u < 0.4 ? 2 : 0);
            br[i] = (int)(4.0 * test_urand(&seed)) & 3;
        }
        evals_t ref, got;
        for (int with_edges = 0; with_edges < 2; with_edges++) {
            eval_on(IK_PATH_SSE2, &k, n, c, s, with_edges ? edge : NULL, &ref);
            for (int p = 1; p < 3; p++) {
                if (!have[p])
                    continue;
                eval_on(p, &k, n, c, s, with_edges ? edge : NULL, &got);
                for (int i = 0; i < n; i++) {
                    compared++;
                    differ[p] += !same_at(&k, &ref, &got, i);
                }
            }
        }
        /* joint arguments at the same points, then their atan2, plus the
         * quadrant edges and signed zeros */
        double yr[6 * NP], xr[6 * NP], ar[6 * NP + 8], ag[6 * NP + 8];
        ik_joint_args_n_on(IK_PATH_SSE2, &k, n, c, s, br, yr, xr);
        const double sy[8] = {0.0, -0.0, 1.0, -1.0, 1e-300, -2.0, 3.0, 0.0};
        const double sx[8] = {1.0, -1.0, 0.0, -0.0, -1.0, -2.0, 3.0, 0.0};
        double ya[6 * NP + 8], xa[6 * NP + 8];
        memcpy(ya, yr, sizeof(double) * 6 * (size_t)n);
        memcpy(xa, xr, sizeof(double) * 6 * (size_t)n);
        memcpy(ya + 6 * n, sy, sizeof sy);
        memcpy(xa + 6 * n, sx, sizeof sx);
        ik_atan2_n_on(IK_PATH_SSE2, 6 * n + 8, ya, xa, ar);
        for (int p = 1; p < 3; p++) {
            if (!have[p])
                continue;
            ik_joint_args_n_on(p, &k, n, c, s, br, y, x);
            ik_atan2_n_on(p, 6 * n + 8, ya, xa, ag);
            compared += n;
            differ[p] += memcmp(yr, y, sizeof(double) * 6 * (size_t)n) != 0 ||
                         memcmp(xr, x, sizeof(double) * 6 * (size_t)n) != 0 ||
                         memcmp(ar, ag, sizeof(double) * (6 * (size_t)n + 8)) != 0;
        }
    }
    printf("%d poses, %ld points compared with SSE2: VEX128 differs in %ld, AVX2 in %ld\n", poses,
           compared, differ[IK_PATH_VEX128], differ[IK_PATH_AVX2]);
    CHECK_EQ_INT(differ[IK_PATH_VEX128], 0);
    CHECK_EQ_INT(differ[IK_PATH_AVX2], 0);
    rsp_model_destroy(m);
    return rsp_test_finish("test_ik_kernel_paths");
}
