/* Randomized gradient search over swing waypoints (Ha & Byl sec. II.C and
 * III.C, Algorithm 1; Figs. 10-11), inspired by REINFORCE: every iteration
 * moves every waypoint in a random direction; the new path replaces the old
 * one when its gait is faster (eq. (4), the whole crawl cycle of
 * rsp_crawl.h) and feasible (every check of the cycle).
 *
 * Waypoints are 5-D (x, y, z, yaw, pitch; rsp_swing.h). Interior waypoints
 * move in all five; the two ends keep x (the step length and start are
 * fixed), z = ground_z + H and pitch 0 (the lift and lower are vertical with
 * the foot flat), and move in yaw; the common stance y of both ends may move
 * by at most y_shift_max from where it started ("the foot is now allowed to
 * travel a few mm in y", read as: the common lift/land y moves, so the gait
 * stays periodic; rsp_crawl.h). A random direction is a Gaussian vector
 * scaled per coordinate (step_xyz in m, step_angle in rad) and normalised to
 * unit length in those units times the current step factor; interior
 * waypoints that would go below the standoff height are reflected back
 * above it (the VI paths run along it) and pitch is bounded. Beyond the
 * paper: the step factor grows by `grow` after an accepted move and shrinks
 * by `shrink` after a rejected one (within [min_factor, 1]), a common
 * (1+1)-evolution-strategy rule that keeps the acceptance rate useful.
 * Deterministic for a seed (splitmix64). From an infeasible start the first
 * feasible path is accepted whatever its speed.
 *
 * The heuristic start (sec. III.C, Fig. 11): "zero yaw and pitch, constant
 * z, curved y, and a monotonically increasing x": y curved outward by
 * `bulge` at mid-swing (a half sine), x increasing linearly, n waypoints,
 * pitch 0. The paper's yaw zero (its Fig. 5) is the foot's heading at the
 * stance, not our zero (the L's arm along +x_B, rsp_kinematics.h, which
 * leaves family 3 at a joint limit mid-swing): the planner's heuristic
 * start (rsp_crawl_planner.h) turns the yaw linearly from the lift's stance
 * heading to the landing's, no turn relative to the stance. When that is
 * infeasible, rsp_heuristic_swing_scan tries yaw_count constant yaws and
 * keeps the fastest feasible cycle. */
#ifndef RSP_GRADIENT_SEARCH_H
#define RSP_GRADIENT_SEARCH_H

#include <stdint.h>

#include "rsp/rsp_crawl.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct rsp_gradient_params {
    int iterations;       /* default 300 (the paper's listing: 100) */
    uint64_t seed;        /* default 1 */
    double step_xyz;      /* m, default 0.01 */
    double step_angle;    /* rad, default 0.05 */
    double y_shift_max;   /* m, default 0.005 */
    double grow, shrink;  /* default 1.5, 0.9 */
    double min_factor;    /* default 0.05 */
    double max_pitch;     /* |pitch| bound on interior waypoints, rad (default 0.6) */
} rsp_gradient_params_t;

void rsp_gradient_params_default(rsp_gradient_params_t *p);

typedef struct rsp_gradient_report {
    int iterations, accepted;
    int start_feasible;
    double speed_start;   /* m/s, 0 if the start is infeasible */
    double speed_best;    /* m/s, 0 if nothing feasible was found */
    rsp_crawl_report_t best; /* the best path's cycle */
} rsp_gradient_report_t;

/* Search from `start`; `best` receives the fastest feasible path (the start
 * itself if nothing better was found). On return `plan` holds the best
 * path's cycle when one is feasible. Returns 0 (verdict in report), or
 * RSP_EINVAL for bad arguments (named in err). */
int rsp_gradient_search(const rsp_model_t *model, const rsp_crawl_params_t *crawl,
                        const rsp_swing_path_t *start, const rsp_gradient_params_t *params,
                        rsp_crawl_plan_t *plan, rsp_swing_path_t *best,
                        rsp_gradient_report_t *report, rsp_err_t *err);

/* The heuristic start path with yaw `yaw` at the start and `yaw_end` at the
 * end, linear in x between (equal for the paper's constant yaw; above).
 * Returns 0 or RSP_EINVAL (n outside 3..RSP_SWING_MAX_WAYPOINTS, x_e <= x_s,
 * non-finite input). */
int rsp_heuristic_swing(const rsp_swing_params_t *swing, double x_s, double x_e, double y, double bulge,
                        double yaw, double yaw_end, int n, rsp_swing_path_t *out);

/* Fallback heuristic when no constant yaw works (our model's families reach
 * the step lengths only while turning): start x fixed, the yaw linear in x
 * between any two of yaw_count yaws. Same outputs as the scan below. */
int rsp_heuristic_swing_linear_scan(const rsp_model_t *model, const rsp_crawl_params_t *crawl,
                                    double L, double x_s, double y, double bulge, int n,
                                    int yaw_count, rsp_crawl_plan_t *plan, rsp_swing_path_t *out,
                                    double *speed, rsp_err_t *err);

/* The heuristic path of step length L over start x = x_s_min + k x_s_step
 * (up to x_s_max) and yaw = -pi + 2 pi j / yaw_count: the fastest feasible
 * cycle into `out` (returns 0, *speed its m/s). When none is feasible,
 * *speed = 0 and out is the fastest path whose swing passed but whose cycle
 * failed a check (COM margin, clearance), else the first path tried.
 * RSP_EINVAL for bad input. */
int rsp_heuristic_swing_scan(const rsp_model_t *model, const rsp_crawl_params_t *crawl, double L,
                             double x_s_min, double x_s_max, double x_s_step, double y, double bulge,
                             int n, int yaw_count, rsp_crawl_plan_t *plan, rsp_swing_path_t *out,
                             double *speed, rsp_err_t *err);

#ifdef __cplusplus
}
#endif
#endif
