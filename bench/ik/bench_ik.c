/* IK benchmark (`make bench`): time to find all eight families for one pose,
 * median and p90 over random reachable poses, for the raw solver and with
 * the within-limits / collision flags. Prints figures; asserts nothing. */
#include "rsp/rsp_collision.h"
#include "rsp/rsp_clock.h"
#include "rsp/rsp_ik.h"

#include "bench_util.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static double urand(unsigned long long *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(*s >> 11) / 9007199254740992.0;
}

/* Times `reps` calls per pose (to resolve microseconds) and reports per call. */
static void run(const rsp_model_t *m, const char *label, const rsp_foot_pose_t *poses, int n,
                int with_flags)
{
    double *t = malloc(sizeof(double) * (size_t)n);
    if (!t)
        return;
    rsp_ik_result_t r;
    long sols = 0;
    const int reps = 5;
    for (int i = 0; i < n; i++) {
        const double t0 = rsp_clock_s();
        for (int k = 0; k < reps; k++) {
            if (with_flags)
                rsp_ik_solve(m, RSP_LIMB_FR, &poses[i], NAN, &r);
            else
                rsp_ik_solve_raw(m, RSP_LIMB_FR, &poses[i], NAN, &r);
        }
        t[i] = (rsp_clock_s() - t0) / reps * 1e6;
        sols += r.count;
    }
    qsort(t, (size_t)n, sizeof t[0], bench_cmp_double);
    printf("%-44s median %7.2f us  p90 %7.2f us  (%d poses, %.2f solutions/pose)\n", label,
           t[n / 2], t[(9 * n) / 10], n, (double)sols / n);
    free(t);
}

int main(void)
{
    rsp_model_params_t p;
    rsp_model_params_default(&p);
    rsp_model_t *m;
    rsp_err_t err;
    if (rsp_model_create(&p, &m, &err)) {
        fprintf(stderr, "bench_ik: %s\n", err.message);
        return 1;
    }
    enum { N = 4000 };
    static rsp_foot_pose_t joint_poses[N], work_poses[N];
    unsigned long long seed = 7;
    /* (a) FK of uniformly random joints: every kind of reachable pose. */
    for (int i = 0; i < N; i++) {
        double q[7];
        for (int j = 0; j < 7; j++)
            q[j] = (2.0 * urand(&seed) - 1.0) * M_PI;
        rsp_limb_fk_pose(m, RSP_LIMB_FR, q, &joint_poses[i], NULL);
    }
    /* (b) Vertical-foot poses in the walking workspace that have solutions. */
    for (int i = 0; i < N;) {
        rsp_foot_pose_t ps = {{0.3 + 0.6 * urand(&seed), -0.8 + 0.5 * urand(&seed),
                               -0.8 + 0.4 * urand(&seed)},
                              (2.0 * urand(&seed) - 1.0) * M_PI, 0.0, 0.0};
        rsp_ik_result_t r;
        rsp_ik_solve_raw(m, RSP_LIMB_FR, &ps, NAN, &r);
        if (r.count > 0)
            work_poses[i++] = ps;
    }
    printf("bench_ik: all IK families for one pose (target: <= 5 us median)\n");
    run(m, "raw solver, random-joint poses", joint_poses, N, 0);
    run(m, "raw solver, walking-workspace poses", work_poses, N, 0);
    run(m, "with limit+collision flags, random-joint", joint_poses, N, 1);
    run(m, "with limit+collision flags, workspace", work_poses, N, 1);
    /* Context: forward kinematics and one collision check. */
    double q[7] = {0.0569, 1.8833, 0.0060, -1.9106, 0.2068, 0.0279, 0.0};
    rsp_limb_frames_t f;
    const int reps = 200000;
    double t0 = rsp_clock_s();
    for (int i = 0; i < reps; i++) {
        q[0] = 0.0569 + 1e-9 * i;
        rsp_limb_fk(m, RSP_LIMB_FR, q, &f);
    }
    printf("%-44s %7.3f us\n", "limb FK", (rsp_clock_s() - t0) / reps * 1e6);
    t0 = rsp_clock_s();
    int ok = 0;
    for (int i = 0; i < reps; i++) {
        q[0] = 0.0569 + 1e-9 * i;
        ok += rsp_limb_collision_free(m, RSP_LIMB_FR, q, 0.0);
    }
    printf("%-44s %7.3f us (%d free)\n", "limb collision check", (rsp_clock_s() - t0) / reps * 1e6, ok);
    rsp_model_destroy(m);
    return 0;
}
