/* A family-6 IK table on a reduced grid for the two-at-a-time gait's tests:
 * the default grid's points (rsp_ik_build_params_default) restricted to
 * x 0.28..0.84, y -0.62..-0.34, z -0.725..-0.50 (all yaws). It holds the
 * yaw-law fit region, so its yaw law and lookups equal those of the default
 * tables/default/ik_family6.rspt, and builds in about a second. */
#ifndef RSP_TEST_GAIT_TABLE_H
#define RSP_TEST_GAIT_TABLE_H

#include "rsp/rsp_ik_table.h"

/* Build it into dir/ik_family6.rspt (dir must exist) and open it; NULL on
 * failure (printed). */
rsp_ik_table_t *test_gait_table(const rsp_model_t *m, const char *dir);

/* The default model and that table in a fresh temporary directory, and
 * their removal. open returns 0, or -1 after printing why. */
typedef struct test_gait_fixture {
    rsp_model_t *model;
    rsp_ik_table_t *table;
    char dir[64];
} test_gait_fixture_t;
int test_gait_fixture_open(test_gait_fixture_t *f);
void test_gait_fixture_close(test_gait_fixture_t *f);

#endif
