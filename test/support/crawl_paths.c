/* Test helper (crawl_paths.h). The waypoints are rsp-precompute vi's policy
 * path for L = 0.56 m on the test mesh (test_vi_table.c). */
#include "support/crawl_paths.h"
#include "rsp/rsp_crawl_planner.h"

#include <math.h>
#include <string.h>

void test_vi_path_056(rsp_swing_path_t *p)
{
    static const double w[10][5] = {
        {0.12, -0.45, -0.64, 1.5707963267948966, 0}, {0.16, -0.41, -0.64, 1.3089969389957465, 0},
        {0.20, -0.41, -0.64, 1.3089969389957465, 0}, {0.32, -0.41, -0.64, 1.0471975511965974, 0},
        {0.36, -0.41, -0.64, 1.0471975511965974, 0}, {0.40, -0.41, -0.64, 1.0471975511965974, 0},
        {0.44, -0.41, -0.64, 1.0471975511965974, 0}, {0.56, -0.41, -0.64, 1.0471975511965974, 0},
        {0.64, -0.41, -0.64, 1.0471975511965974, 0}, {0.68, -0.45, -0.64, 1.0471975511965974, 0}};
    memset(p, 0, sizeof *p);
    p->n = 10;
    memcpy(p->w, w, sizeof w);
    p->foot_yaw = 1.308996938995747;
}

int test_sample_crawl(void *ctx, double t, rsp_config_t *c, unsigned *stance)
{
    double b[4];
    memset(c, 0, sizeof *c);
    c->base_R[0] = c->base_R[4] = c->base_R[8] = 1.0;
    if (rsp_crawl_plan_sample((const rsp_crawl_plan_t *)ctx, t, c->q, b, NULL, stance))
        return -1;
    memcpy(c->base_pos, b, sizeof c->base_pos);
    return 0;
}

double test_crawl_period_gap(const rsp_crawl_plan_t *plan, double T, double *advance)
{
    double q0[RSP_NUM_JOINTS], qT[RSP_NUM_JOINTS], b0[4], bT[4];
    if (rsp_crawl_plan_sample(plan, 0.0, q0, b0, NULL, NULL) || rsp_crawl_plan_sample(plan, T, qT, bT, NULL, NULL))
        return NAN;
    *advance = bT[0] - b0[0];
    double gap = 0.0;
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        gap = fmax(gap, fabs(qT[j] - q0[j]));
    return gap;
}

void test_moving_setup(rsp_swing_path_t *path, rsp_crawl_params_t *P, double *D, double *b_max)
{
    test_vi_path_056(path);
    *D = path->w[path->n - 1][0] - path->w[0][0];
    *b_max = (*D - 4.0 * RSP_CRAWL_MIN_SHIFT) / 3.0;
    rsp_crawl_params_default(P);
    P->swing.family = 3;
    P->zmp_margin = RSP_CRAWL_MOVING_ZMP_MARGIN;
}
