/* IK table lookup speed (target: median <= 2 us; rsp_ik_table.h). Builds a
 * small family-6 table in a temp dir (or uses --table FILE), then times 100k
 * lookups at random poses inside VALID cells and prints median / p90 (us),
 * the fraction answered, and the largest FK residual of the answers. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "rsp/rsp_clock.h"
#include "rsp/rsp_ik_table.h"
#include "rsp/rsp_table_file.h"

static uint64_t rng = 88172645463325252ull;
static double urand(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

static int cmp_d(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv)
{
    const char *table = NULL;
    int n = 100000;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--table") && i + 1 < argc)
            table = argv[++i];
        else if (!strcmp(argv[i], "--n") && i + 1 < argc)
            n = atoi(argv[++i]);
        else {
            fprintf(stderr, "usage: bench_lookup [--table FILE] [--n N]\n");
            return 2;
        }
    }
    if (n < 1)
        n = 1;
    rsp_model_params_t mp;
    rsp_model_params_default(&mp);
    rsp_model_t *m = NULL;
    rsp_err_t err;
    if (rsp_model_create(&mp, &m, &err))
        return 1;
    char dir[] = "/tmp/rsp_bench_lookup_XXXXXX", path[128] = "";
    if (!table) {
        if (!mkdtemp(dir))
            return 1;
        snprintf(path, sizeof path, "%s/ik6.rspt", dir);
        rsp_ik_build_params_t bp;
        rsp_ik_build_params_default(&bp);
        bp.x = (rsp_ik_axis_t){0.40, 0.04, 11, 0};
        bp.y = (rsp_ik_axis_t){-0.70, 0.035, 11, 0};
        bp.z = (rsp_ik_axis_t){-0.75, 0.025, 11, 0};
        const double t0 = rsp_clock_s();
        if (rsp_ik_table_build(m, &bp, path, NULL, &err)) {
            fprintf(stderr, "build: %s\n", err.message);
            return 1;
        }
        printf("built %s in %.2f s\n", path, rsp_clock_s() - t0);
        table = path;
    }
    rsp_ik_table_t *t = NULL;
    if (rsp_ik_table_open(m, table, &t, &err)) {
        fprintf(stderr, "open: %s\n", err.message);
        return 1;
    }
    const rsp_table_header_t *h = rsp_table_header(rsp_ik_table_container(t));
    const rsp_table_dim_t *D = h->dims;
    /* Random poses in cells whose corners are all VALID (rejection sampled
     * by a first lookup, outside the timing). */
    rsp_foot_pose_t *poses = malloc((size_t)n * sizeof *poses);
    double *dt = malloc((size_t)n * sizeof *dt);
    int np = 0;
    double q[7];
    for (long tries = 0; np < n && tries < 100L * n; tries++) {
        rsp_foot_pose_t p = {{D[0].min + urand() * (D[0].count - 1) * D[0].step,
                              D[1].min + urand() * (D[1].count - 1) * D[1].step,
                              D[2].min + urand() * (D[2].count - 1) * D[2].step},
                             D[3].min + urand() * D[3].count * D[3].step, 0.0, 0.0};
        if (h->ndim == 5)
            p.pitch = D[4].min + urand() * (D[4].count - 1) * D[4].step;
        if (rsp_ik_table_lookup(t, RSP_LIMB_FR, &p, NAN, q, NULL) == 0)
            poses[np++] = p;
    }
    if (np == 0) {
        fprintf(stderr, "no valid poses found\n");
        return 1;
    }
    double resid = 0.0, sink = 0.0;
    int fails = 0;
    for (int i = 0; i < np; i++) {
        const double t0 = rsp_clock_s();
        const int rc = rsp_ik_table_lookup(t, RSP_LIMB_FR, &poses[i], NAN, q, NULL);
        dt[i] = rsp_clock_s() - t0;
        sink += q[0];
        if (rc) {
            fails++;
            continue;
        }
        rsp_limb_frames_t f;
        rsp_limb_fk(m, RSP_LIMB_FR, q, &f);
        double R[9];
        rsp_link6_rotation(poses[i].yaw, poses[i].pitch, poses[i].roll, R);
        for (int k = 0; k < 3; k++)
            resid = fmax(resid, fabs(f.j7[k] - poses[i].j7[k]));
        for (int k = 0; k < 9; k++)
            resid = fmax(resid, fabs(f.R[5][k] - R[k]));
    }
    /* Untimed pass: how the answers were reached, and the reference path's time. */
    int steps = 0, paths[4] = {0};
    double tref = 0.0;
    for (int i = 0; i < np; i++) {
        rsp_ik_lookup_stats_t st;
        if (rsp_ik_table_lookup_ex(t, RSP_LIMB_FR, &poses[i], NAN, 0, q, &st, NULL) == 0) {
            steps += st.newton_steps;
            paths[st.family_check & 3]++;
        }
        const double t0 = rsp_clock_s();
        rsp_ik_table_lookup_ex(t, RSP_LIMB_FR, &poses[i], NAN, RSP_IK_LOOKUP_REFERENCE, q, NULL,
                               NULL);
        tref += rsp_clock_s() - t0;
        sink += q[0];
    }
    printf("newton steps %.2f per lookup; family certified %d, computed %d, solved %d; "
           "reference path mean %.3f us\n", (double)steps / np, paths[RSP_IK_FAMILY_CERTIFIED],
           paths[RSP_IK_FAMILY_COMPUTED], paths[RSP_IK_FAMILY_SOLVED], 1e6 * tref / np);
    qsort(dt, (size_t)np, sizeof *dt, cmp_d);
    printf("lookups %d: median %.3f us, p90 %.3f us, max %.1f us, failures %d, "
           "max residual %.3g (m / rotation entries) [%g]\n",
           np, 1e6 * dt[np / 2], 1e6 * dt[(np * 9) / 10], 1e6 * dt[np - 1], fails, resid,
           sink * 0.0);
    rsp_ik_table_close(t);
    rsp_model_destroy(m);
    free(poses);
    free(dt);
    if (path[0]) {
        unlink(path);
        rmdir(dir);
    }
    return 0;
}
