/* Workspace study (rsp_workspace.h) on a coarse grid: sizes are consistent,
 * each chosen component is connected, the ranking and the paper's 3rd/8th
 * are well-formed, the nominal stance's family has a workspace containing
 * the stance, the y-z map is sane, and results do not depend on threads. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rsp/rsp_ik.h"
#include "rsp/rsp_workspace.h"
#include "rsp_test.h"
#include "support/default_model.h"

/* Coarse enough for ASan: 17 x 17 x 11 x 12 cells, a 8 x 6 x 6 x 12 map. */
static void coarse_params(rsp_workspace_params_t *p, int threads)
{
    rsp_workspace_params_default(p);
    p->step = 0.05;
    p->yaw_step = 30.0 * M_PI / 180.0; /* keeps yaw = -90 deg (N1) on the grid */
    p->map_step = 0.1;
    p->map_x_step = 0.1;
    p->threads = threads;
}

/* Number of xyz cells reachable from the first one through 6-neighbours
 * inside the mask: equals the component's cell count iff it is connected
 * (a 4-D/5-D component projects onto a 6-connected xyz set, since each of
 * its edges moves at most one step in x, y or z). */
static long flood_count(const rsp_workspace_study_t *s, const uint16_t *mask)
{
    const long n3 = (long)s->nx * s->ny * s->nz;
    long *stack = malloc(n3 * sizeof *stack);
    char *seen = calloc(n3, 1);
    long top = 0, count = 0;
    for (long c = 0; c < n3 && top == 0 && count == 0; c++)
        if (mask[c]) {
            stack[top++] = c;
            seen[c] = 1;
        }
    while (top > 0) {
        const long c = stack[--top];
        count++;
        const int ix = (int)(c % s->nx), iy = (int)(c / s->nx % s->ny), iz = (int)(c / ((long)s->nx * s->ny));
        const int d[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
        for (int k = 0; k < 6; k++) {
            const int jx = ix + d[k][0], jy = iy + d[k][1], jz = iz + d[k][2];
            if (jx < 0 || jy < 0 || jz < 0 || jx >= s->nx || jy >= s->ny || jz >= s->nz)
                continue;
            const long m = jx + (long)s->nx * (jy + (long)s->ny * jz);
            if (mask[m] && !seen[m]) {
                seen[m] = 1;
                stack[top++] = m;
            }
        }
    }
    free(stack);
    free(seen);
    return count;
}

static void check_study(const rsp_model_t *m, const rsp_workspace_study_t *s)
{
    const double cell = s->params.step * s->params.step * s->params.step;
    const long n3 = (long)s->nx * s->ny * s->nz;
    CHECK_EQ_INT(s->nx, 17);
    CHECK_EQ_INT(s->nyaw, 12);
    for (int f = 0; f < RSP_IK_NUM_FAMILIES; f++) {
        const rsp_workspace_family_t *F = &s->fam[f];
        CHECK_EQ_INT(F->family, f + 1);
        CHECK(F->volume >= 0.0 && F->footprint >= 0.0);
        CHECK_NEAR(F->volume, F->cells3 * cell, 1e-12);
        CHECK(F->cells3 <= F->largest_cells3 && F->largest_cells3 <= F->valid_cells3);
        CHECK(F->cells3 <= F->cells4 && F->cells4 <= F->valid_nodes);
        long c3 = 0, c4 = 0;
        for (long c = 0; c < n3; c++) {
            c3 += s->component[f][c] > 0;
            c4 += s->component[f][c];
        }
        CHECK_EQ_INT(c3, F->cells3);
        CHECK_EQ_INT(c4, F->cells4);
        CHECK_MSG(flood_count(s, s->component[f]) == F->cells3, "family %d component not connected",
                  f + 1);
        CHECK(F->nominal_speed >= 0.0 && F->swing_speed >= 0.0 && F->swing_coverage <= 1.0);
    }
    /* Ranking: a permutation, volumes non-increasing; the paper's pair is
     * the top two, distinct. */
    int seen[RSP_IK_NUM_FAMILIES + 1] = {0};
    for (int i = 0; i < RSP_IK_NUM_FAMILIES; i++) {
        CHECK(s->ranking[i] >= 1 && s->ranking[i] <= RSP_IK_NUM_FAMILIES);
        if (s->ranking[i] >= 1 && s->ranking[i] <= RSP_IK_NUM_FAMILIES)
            seen[s->ranking[i]]++;
        if (i > 0)
            CHECK(s->fam[s->ranking[i] - 1].volume <= s->fam[s->ranking[i - 1] - 1].volume);
    }
    for (int f = 1; f <= RSP_IK_NUM_FAMILIES; f++)
        CHECK_EQ_INT(seen[f], 1);
    CHECK(s->paper_3rd_family != s->paper_8th_family);
    CHECK((s->paper_3rd_family == s->ranking[0] && s->paper_8th_family == s->ranking[1]) ||
          (s->paper_3rd_family == s->ranking[1] && s->paper_8th_family == s->ranking[0]));
    CHECK(s->fam[s->paper_8th_family - 1].swing_speed >= s->fam[s->paper_3rd_family - 1].swing_speed);

    /* The N1 stance (docs/model.md sec. 4) belongs to a family whose workspace
     * contains the nominal point. */
    const double qn1[RSP_LIMB_JOINTS] = {0.0569, 1.8833, 0.0060, -1.9106, 0.2068, 0.0279, 0};
    const int fn1 = rsp_ik_family(m, RSP_LIMB_FR, qn1);
    CHECK(fn1 >= 1 && fn1 <= RSP_IK_NUM_FAMILIES);
    if (fn1 >= 1 && fn1 <= RSP_IK_NUM_FAMILIES) {
        const rsp_workspace_family_t *F = &s->fam[fn1 - 1];
        CHECK_MSG(F->volume > 0.0, "N1 family %d has no workspace", fn1);
        CHECK(F->contains_nominal);
        CHECK_EQ_INT(F->seed_rule, RSP_WS_SEED_NOMINAL);
        const int *ni = s->nominal_index;
        CHECK(s->component[fn1 - 1][ni[0] + (long)s->nx * (ni[1] + (long)s->ny * ni[2])] > 0);
        CHECK_NEAR(rsp_workspace_x(s, ni[0]), 0.60, 1e-9);
        CHECK_NEAR(rsp_workspace_y(s, ni[1]), -0.50, 1e-9);
        CHECK_NEAR(rsp_workspace_z(s, ni[2]), -0.60, 1e-9);
        /* The IK at N1's pose returns N1 itself with that family, valid. */
        rsp_foot_pose_t pose = {{0.60, -0.50, -0.60}, -M_PI / 2, 0.0, 0.0};
        rsp_ik_result_t r;
        CHECK_EQ_INT(rsp_ik_solve(m, RSP_LIMB_FR, &pose, NAN, &r), 0);
        int found = 0;
        for (int i = 0; i < r.count; i++) {
            double d = 0.0;
            for (int j = 0; j < 6; j++)
                d = fmax(d, fabs(r.sol[i].q[j] - qn1[j]));
            if (d < 1e-3) {
                found = 1;
                CHECK_EQ_INT(r.sol[i].family, fn1);
                CHECK(r.sol[i].within_limits == 1 && r.sol[i].collision_free == 1);
            }
        }
        CHECK(found);
    }

    /* y-z map: finite, non-negative, positive exactly where a family reaches. */
    CHECK_EQ_INT(s->map_ny, 8);
    CHECK_EQ_INT(s->map_nz, 6);
    int positive = 0;
    for (int k = 0; k < s->map_ny * s->map_nz; k++) {
        CHECK(isfinite(s->map[k]) && s->map[k] >= 0.0);
        CHECK((s->map[k] > 0.0) == (s->map_family[k] != 0));
        if (s->map_family[k])
            CHECK(s->map_coverage[k] > 0.0 && s->map_coverage[k] <= 1.0);
        positive += s->map[k] > 0.0;
        CHECK(s->map[k] <= s->map_best_value);
    }
    CHECK(positive > 0);
    CHECK(s->map_best_value > 0.0 && s->map_paper_value > 0.0);
    CHECK(s->map_paper_rank >= 1 && s->map_paper_rank <= s->map_ny * s->map_nz);
}

static int same_study(const rsp_workspace_study_t *a, const rsp_workspace_study_t *b)
{
    const long n3 = (long)a->nx * a->ny * a->nz;
    const size_t mn = (size_t)a->map_ny * a->map_nz;
    if (memcmp(a->fam, b->fam, sizeof a->fam) || memcmp(a->ranking, b->ranking, sizeof a->ranking) ||
        a->paper_3rd_family != b->paper_3rd_family || a->paper_8th_family != b->paper_8th_family ||
        a->ik_calls != b->ik_calls)
        return 0;
    for (int f = 0; f < RSP_IK_NUM_FAMILIES; f++)
        if (memcmp(a->component[f], b->component[f], n3 * sizeof *a->component[f]))
            return 0;
    return !memcmp(a->map, b->map, mn * sizeof *a->map) &&
           !memcmp(a->map_family, b->map_family, mn * sizeof *a->map_family) &&
           !memcmp(a->map_coverage, b->map_coverage, mn * sizeof *a->map_coverage);
}

static int progress_calls;
static void count_progress(void *user, const char *stage, int done, int total)
{
    (void)user;
    (void)stage;
    if (done >= 1 && done <= total)
        progress_calls++;
}

int main(void)
{
    rsp_model_t *m = test_default_model();
    if (!m)
        return 1;
    rsp_err_t err;
    rsp_workspace_params_t p;
    rsp_workspace_study_t *a = NULL, *b = NULL;

    /* Bad parameters are rejected with a message. */
    coarse_params(&p, 1);
    p.step = 0.0;
    CHECK_EQ_INT(rsp_workspace_run(m, &p, NULL, NULL, &a, &err), RSP_EINVAL);
    CHECK(a == NULL && err.message[0] != '\0');
    coarse_params(&p, 1);
    p.n_pitch = 2;
    p.pitch[0] = 0.1;
    p.pitch[1] = 0.0; /* not ascending */
    CHECK_EQ_INT(rsp_workspace_run(m, &p, NULL, NULL, &a, &err), RSP_EINVAL);
    coarse_params(&p, 1);
    p.max_joint_jump = NAN;
    CHECK_EQ_INT(rsp_workspace_run(m, &p, NULL, NULL, &a, &err), RSP_EINVAL);

    /* Two runs with different thread counts give identical results. */
    coarse_params(&p, 2);
    CHECK_EQ_INT(rsp_workspace_run(m, &p, count_progress, NULL, &a, &err), 0);
    CHECK(progress_calls == 17 + 48);
    coarse_params(&p, 1);
    CHECK_EQ_INT(rsp_workspace_run(m, &p, NULL, NULL, &b, &err), 0);
    if (a && b) {
        check_study(m, a);
        CHECK_MSG(same_study(a, b), "results differ between runs");
        printf("coarse study: %.2f s; volumes", a->seconds);
        for (int f = 0; f < RSP_IK_NUM_FAMILIES; f++)
            printf(" %d:%.4f", f + 1, a->fam[f].volume);
        const double qn1[RSP_LIMB_JOINTS] = {0.0569, 1.8833, 0.0060, -1.9106, 0.2068, 0.0279, 0};
        printf("; paper 3rd=%d 8th=%d; N1 family %d; map best y=%.2f z=%.2f\n", a->paper_3rd_family,
               a->paper_8th_family, rsp_ik_family(m, RSP_LIMB_FR, qn1), a->map_best_y, a->map_best_z);
    }
    rsp_workspace_free(a);
    rsp_workspace_free(b);
    rsp_model_destroy(m);
    return rsp_test_finish("test_workspace");
}
