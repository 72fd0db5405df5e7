/* Randomized gradient search (Algorithm 1): reproducible for a seed, never
 * worse than its start, the best path feasible with the moves the search is
 * allowed (ends keep x, z, pitch; common stance y within y_shift_max); the
 * heuristic start's shape; bad input. */
#include "rsp/rsp_gradient_search.h"
#include "rsp_test.h"
#include "support/crawl_paths.h"
#include "support/default_model.h"

#include <string.h>

int main(void)
{
    rsp_model_t *m = test_default_model();
    CHECK(m != NULL);
    if (!m)
        return rsp_test_finish("test_gradient_search");
    rsp_err_t err;
    rsp_crawl_params_t C;
    rsp_crawl_params_default(&C);
    C.swing.family = 3;
    rsp_crawl_plan_t *plan = NULL;
    CHECK_EQ_INT(rsp_crawl_plan_create(m, 1 << 15, &plan, &err), 0);
    rsp_swing_path_t start, best, best2;
    test_vi_path_056(&start);
    rsp_gradient_params_t G;
    rsp_gradient_params_default(&G);
    G.iterations = 40;
    G.seed = 1;
    rsp_gradient_report_t R, R2;
    CHECK_EQ_INT(rsp_gradient_search(m, &C, &start, &G, plan, &best, &R, &err), 0);
    printf("gradient: %.3f -> %.3f ft/min, %d of %d accepted\n", R.speed_start * RSP_FTMIN_PER_MPS,
           R.speed_best * RSP_FTMIN_PER_MPS, R.accepted, R.iterations);
    CHECK(R.start_feasible);
    CHECK_EQ_INT(R.iterations, 40);
    CHECK(R.speed_best >= R.speed_start);
    CHECK(R.accepted >= 1); /* 40 tries from the coarse VI path find something */
    /* The best path is a feasible cycle of exactly the reported speed, and
     * the plan holds it. */
    rsp_crawl_report_t cr;
    CHECK_EQ_INT(rsp_crawl_plan_build(m, &C, &best, NULL, plan, &cr, &err), 0);
    CHECK(cr.feasible);
    CHECK_NEAR(cr.speed_mps, R.speed_best, 1e-12);
    CHECK_NEAR(R.best.speed_mps, R.speed_best, 1e-12);
    /* Allowed moves only. */
    const int n = best.n;
    CHECK_EQ_INT(n, start.n);
    CHECK_NEAR(best.w[0][0], start.w[0][0], 0.0);
    CHECK_NEAR(best.w[n - 1][0], start.w[n - 1][0], 0.0);
    CHECK_NEAR(best.w[0][2], start.w[0][2], 0.0);
    CHECK_NEAR(best.w[n - 1][4], 0.0, 0.0);
    CHECK_NEAR(best.w[0][1], best.w[n - 1][1], 0.0);
    CHECK(fabs(best.w[0][1] - start.w[0][1]) <= G.y_shift_max + 1e-12);
    for (int i = 1; i < n - 1; i++)
        CHECK(best.w[i][2] >= C.swing.ground_z + C.swing.step_height - 1e-12 && fabs(best.w[i][4]) <= G.max_pitch);
    /* Reproducible. */
    CHECK_EQ_INT(rsp_gradient_search(m, &C, &start, &G, plan, &best2, &R2, &err), 0);
    CHECK(!memcmp(&best, &best2, sizeof best) && R2.speed_best == R.speed_best && R2.accepted == R.accepted);
    /* No iterations: the start. */
    G.iterations = 0;
    CHECK_EQ_INT(rsp_gradient_search(m, &C, &start, &G, plan, &best2, &R2, &err), 0);
    CHECK(!memcmp(&best2, &start, sizeof start) && R2.speed_best == R2.speed_start);

    /* Heuristic start shape (Fig. 11). */
    rsp_swing_path_t h;
    CHECK_EQ_INT(rsp_heuristic_swing(&C.swing, 0.2, 0.76, -0.45, 0.05, 0.3, 0.3, 7, &h), 0);
    int shape = h.n == 7;
    for (int i = 0; i < h.n; i++) {
        shape &= h.w[i][2] == C.swing.ground_z + C.swing.step_height && h.w[i][4] == 0.0 && h.w[i][3] == 0.3;
        if (i > 0)
            shape &= h.w[i][0] > h.w[i - 1][0];
    }
    shape &= fabs(h.w[3][1] - (-0.50)) < 1e-12 && h.w[0][1] == -0.45 && fabs(h.w[6][1] + 0.45) < 1e-12;
    CHECK(shape);
    CHECK_EQ_INT(rsp_heuristic_swing(&C.swing, 0.2, 0.1, -0.45, 0.05, 0.3, 0.3, 7, &h), RSP_EINVAL);
    CHECK_EQ_INT(rsp_heuristic_swing(&C.swing, 0.2, 0.7, -0.45, 0.05, 0.3, 0.3, 2, &h), RSP_EINVAL);
    /* Bad parameters. */
    rsp_gradient_params_default(&G);
    G.step_xyz = -1;
    CHECK_EQ_INT(rsp_gradient_search(m, &C, &start, &G, plan, &best, &R, &err), RSP_EINVAL);
    rsp_gradient_params_default(&G);
    G.iterations = -2;
    CHECK_EQ_INT(rsp_gradient_search(m, &C, &start, &G, plan, &best, &R, &err), RSP_EINVAL);
    rsp_crawl_plan_destroy(plan);
    rsp_model_destroy(m);
    return rsp_test_finish("test_gradient_search");
}
