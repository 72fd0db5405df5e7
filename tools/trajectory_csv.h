/* --trajectory-out of the gait tools (rsp-crawl, rsp-zmp): a planned motion
 * sampled every dt from t = 0 to its end, one CSV row per time, columns
 *   t, body_x, body_y, body_z, body_yaw, FR_q1..FR_q7, FL_q1.., RR_q1.., RL_q1..
 * (SI; body pose of the COB in the world, x forward; joints limb-major in the
 * model's convention, %.9f). */
#ifndef RSP_TOOLS_TRAJECTORY_CSV_H
#define RSP_TOOLS_TRAJECTORY_CSV_H

/* The motion at time t: 28 joints and the body (x, y, z, yaw). 0 on success. */
typedef int (*trajectory_sample_fn)(void *ctx, double t, double q[28], double body[4]);

/* Write rows at t = k dt for k = 0 .. floor(end / dt) and one more row at
 * exactly t = end unless the grid already ends there (within 1e-12 s).
 * Returns 0, or -1 on bad arguments (end or dt not positive and finite, no
 * sampler), a failed sample or an I/O error (the file may then be partial). */
int trajectory_write_csv(const char *path, double end, double dt, trajectory_sample_fn sample, void *ctx);

#endif
