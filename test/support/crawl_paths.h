/* Test helper: a feasible family-3 crawl swing of 0.56 m from the value-
 * iteration mesh (H 0.06, ground_z -0.70), shared by the crawl, gradient
 * and polish tests. */
#ifndef RSP_TEST_CRAWL_PATHS_H
#define RSP_TEST_CRAWL_PATHS_H

#include "rsp/rsp_crawl.h"
#include "rsp/rsp_swing.h"

void test_vi_path_056(rsp_swing_path_t *p);

/* That path and the crawl parameters of its family at the moving cycle's
 * ZMP margin with the body still in the swings (swing_advance 0); its
 * span D and its largest advance b_max = (D - 4 RSP_CRAWL_MIN_SHIFT) / 3. */
void test_moving_setup(rsp_swing_path_t *path, rsp_crawl_params_t *P, double *D, double *b_max);

/* A feasible crawl plan (ctx, const rsp_crawl_plan_t *) as a
 * test_sampler_fn (timed_motion.h): periodic, the body's pose in c. */
int test_sample_crawl(void *ctx, double t, rsp_config_t *c, unsigned *stance);

/* Periodicity of a feasible crawl plan of cycle time T: the largest joint
 * gap between t = 0 and t = T (NAN if it cannot be sampled), and the body's
 * advance over it in *advance. */
double test_crawl_period_gap(const rsp_crawl_plan_t *plan, double T, double *advance);

#endif
