/* The tests' own 1 ms check of a timed motion, independent of the core's
 * rsp_timed_check: finite differences of sampled configurations, the true
 * ZMP by rsp_true_zmp, the support from the stance soles' FK. */
#ifndef RSP_TEST_TIMED_MOTION_H
#define RSP_TEST_TIMED_MOTION_H

#include "rsp/rsp_model.h"

/* Signed distance of c to the hull of discs of radius r around the n (1..4)
 * points, which must be in convex position (positive inside). Reorders p. */
double test_disc_hull_margin(double (*p)[2], int n, double r, const double c[2]);

/* The configuration and the feet down at time t; 0 or an error. */
typedef int (*test_sampler_fn)(void *ctx, double t, rsp_config_t *config, unsigned *stance);

/* Peak joint speed and acceleration and the smallest true-ZMP margin of the
 * motion sampled every 1 ms over [t0, t1] (each sample from its neighbours
 * 1 ms away). A sampler error or a motion without normal force gives a
 * margin of -INFINITY. */
void test_check_1ms(const rsp_model_t *m, test_sampler_fn f, void *ctx, double t0, double t1, double *vpk,
                    double *apk, double *zmin);

/* The least capsule clearance (rsp_config_collision_report at every sample)
 * over the samples rsp_timed_check takes: [t0, t1] in even steps of at most
 * h. NAN on a sampler or collision error. */
double test_min_clearance(const rsp_model_t *m, test_sampler_fn f, void *ctx, double t0, double t1, double h);

#endif
