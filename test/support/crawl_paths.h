/* Test helper: a feasible family-3 crawl swing of 0.56 m from the value-
 * iteration mesh (H 0.06, ground_z -0.70), shared by the crawl, gradient
 * and polish tests. */
#ifndef RSP_TEST_CRAWL_PATHS_H
#define RSP_TEST_CRAWL_PATHS_H

#include "rsp/rsp_swing.h"

void test_vi_path_056(rsp_swing_path_t *p);

#endif
