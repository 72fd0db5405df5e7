/* Test helper (crawl_paths.h). The waypoints are rsp-precompute vi's policy
 * path for L = 0.56 m on the test mesh (test_vi_table.c). */
#include "support/crawl_paths.h"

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
