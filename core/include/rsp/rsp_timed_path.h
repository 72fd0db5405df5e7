/* A gait's geometric path as dense samples of the whole-robot configuration,
 * timed by the time scaling (rsp_time_scaling.h) and sampled at any time.
 *
 * The path is a chain of segments, each smooth; where one segment ends and
 * the next begins the tangent may turn (a corner: s' = 0 there). Within a
 * segment the parameter is the cumulative chord length of the samples in
 * (joints in rad, body x, y, z in m, yaw in rad), normalised over the path
 * to s in [0, 1], and the configuration between samples is the clamped cubic
 * spline through them (end slopes by one-sided three-point differences): C2
 * in s, so the timed motion has continuous velocity and an acceleration that
 * follows s'' and s'^2. The time scaling's grid is a subset of the samples
 * (every segment's ends, and interior samples at most grid_step apart in
 * index) with the spline's own first and second derivatives, so the motion
 * it constrains is the motion that is sampled. */
#ifndef RSP_TIMED_PATH_H
#define RSP_TIMED_PATH_H

#include "rsp/rsp_time_scaling.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct rsp_timed_path rsp_timed_path_t;

/* capacity: samples (16..4194304); grid_capacity: the time scaling's grid
 * points (16..2 capacity: every sample and the refinement's midpoints; a
 * smaller grid is thinned to fit). All storage is allocated here. */
int rsp_timed_path_create(const rsp_model_t *model, int capacity, int grid_capacity, rsp_timed_path_t **out,
                          rsp_err_t *err);
void rsp_timed_path_destroy(rsp_timed_path_t *p);

/* Empty the path (and forget its timing). */
void rsp_timed_path_clear(rsp_timed_path_t *p);

/* Append a sample: body (x, y, z, yaw of B in the world), joints, the feet
 * down and a phase label for the caller. corner = 1: the tangent may turn at
 * the previous sample (it ends one segment and starts the next). A sample at
 * zero distance from the previous one is dropped. Returns 0, RSP_EINVAL (non-finite),
 * RSP_ERANGE (capacity). */
int rsp_timed_path_add(rsp_timed_path_t *p, const double body[4], const double q[RSP_NUM_JOINTS], unsigned stance,
                       int phase, int corner);

/* Time the path. grid_step: largest index gap between grid points (>= 1).
 * periodic: PERIODIC boundary conditions, and rsp_timed_path_sample wraps
 * with the body advancing by advance_x (m) per period. Returns 0 with the
 * timing, or the time scaling's error (RSP_EUNREACHABLE: no admissible
 * timing, err says where). */
int rsp_timed_path_solve(rsp_timed_path_t *p, const rsp_ts_limits_t *limits, rsp_ts_boundary_t bc, int grid_step,
                         double advance_x, rsp_ts_result_t *result, rsp_err_t *err);

/* Solve, then re-check the timed path at 1 ms (rsp_timed_check over one
 * period, or the whole rest-to-rest motion). Where the check finds a limit
 * exceeded between grid points (speed, acceleration, the ZMP inside the
 * support, friction), the grid intervals around the failing samples are
 * split at their midpoints (points on the spline, not samples), after
 * RSP_TIMED_PATH_REFINE_FIRST rounds the solver's speed and acceleration
 * margins also grow by what was exceeded (up to 10 % and 15 %), and the
 * path is solved again, at most RSP_TIMED_PATH_ROUNDS solves in all.
 * check: the last check (check->ok: the returned timing passed). Returns 0
 * when a timing was found (whatever the check said), else as
 * rsp_timed_path_solve; a refined grid that has no timing leaves the path
 * unsolved and returns that error. */
#define RSP_TIMED_PATH_ROUNDS 24
/* Rounds of refinement alone before the margins grow too. */
#define RSP_TIMED_PATH_REFINE_FIRST 3
int rsp_timed_path_solve_checked(rsp_timed_path_t *p, const rsp_ts_limits_t *limits, rsp_ts_boundary_t bc,
                                 int grid_step, double advance_x, rsp_ts_result_t *result,
                                 rsp_timed_check_report_t *check, rsp_err_t *err);

/* Duration of the timed path (NAN before a solve). */
double rsp_timed_path_duration(const rsp_timed_path_t *p);
int rsp_timed_path_count(const rsp_timed_path_t *p);

/* The timed path at t: rest-to-rest paths clamp t to [0, T], periodic ones
 * wrap (the body x advancing per period). body and q may not be NULL; stance
 * (the feet down at both ends of the sample interval) and phase may.
 * Returns 0, RSP_EINVAL (not solved, t not finite). No allocation. */
int rsp_timed_path_sample(const rsp_timed_path_t *p, double t, double body[4], double q[RSP_NUM_JOINTS],
                          unsigned *stance, int *phase);

/* The configuration at path parameter s in [0, 1] (as rsp_timed_path_sample
 * at the time the path reaches s, without a periodic shift). */
int rsp_timed_path_sample_s(const rsp_timed_path_t *p, double s, double body[4], double q[RSP_NUM_JOINTS],
                            unsigned *stance, int *phase);

/* Braking a solved path: from its state at time t0 (s(t0), s'(t0); cycle
 * time in [0, T) for a periodic timing, braked within that cycle) to rest
 * at path parameter s_stop (> s(t0)), time-optimal along
 * the same path within limits (rsp_time_scaling_solve_stop), on the path's
 * own grid between the two. stop: a time scaling of its own (its profile is
 * the stop: rsp_time_scaling_eval over the stop's time gives s, and
 * rsp_timed_path_sample_s the configuration); buf: cap grid points of
 * scratch. Corners inside (s(t0), s_stop) stop the motion there too. No
 * allocation. Returns 0, RSP_EUNREACHABLE (it cannot be brought to rest by
 * s_stop from its speed), RSP_ERANGE (cap), RSP_EINVAL. */
int rsp_timed_path_stop(const rsp_timed_path_t *p, rsp_time_scaling_t *stop, rsp_ts_point_t *buf, int cap,
                        const rsp_ts_limits_t *limits, double t0, double s_stop, rsp_ts_result_t *result,
                        rsp_err_t *err);

/* An rsp_timed_sampler_fn over rsp_timed_path_sample (ctx: the path). */
int rsp_timed_path_sampler(void *ctx, double t, rsp_config_t *config, unsigned *stance);

/* The time, phase and feet down at each sample after a solve (corners
 * appear twice); returns the count (0 before a solve). */
int rsp_timed_path_samples(const rsp_timed_path_t *p, const double **t, const int **phase, const unsigned **stance);
/* Sample i's body pose and joints. Returns 0 or RSP_EINVAL. */
int rsp_timed_path_config(const rsp_timed_path_t *p, int i, double body[4], double q[RSP_NUM_JOINTS]);

/* The time scaling's profile of the last solve (rsp_time_scaling_profile). */
const rsp_time_scaling_t *rsp_timed_path_scaling(const rsp_timed_path_t *p);

#ifdef __cplusplus
}
#endif
#endif
