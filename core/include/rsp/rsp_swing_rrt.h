/* Sampling-based swing: the RRT baseline of the crawl (Ha & Byl sec. I:
 * the earlier RoboSimian planner was RRT-based, about 6 ft/min), built on
 * OMPL 1.5 (RRT-Connect, Kuffner & LaValle 2000; RRT* as an option,
 * Karaman & Frazzoli 2011).
 *
 * The free part of the FR swing is planned in the limb's 7-D joint space,
 * between the top of the lift and the top of the lower (both from
 * rsp_swing_vertical, so they stay exactly vertical). Every state an edge
 * passes, at most check_step apart in joint space, must pass
 * rsp_swing_free_state_ok: joint limits, the family kept, clear of
 * singularities, capsule clearance to the limb itself, the chassis and the
 * stance legs, and the sole at or above the standoff height. The path is
 * then shortened by OMPL's shortcut smoothing (reduceVertices, then
 * shortcutPath; both check the states they add) and its corners rounded by
 * smoothBSpline (checked likewise), sampled at most sample_step apart in
 * every joint, put between the lift and lower samples and verified on its
 * own by rsp_swing_verify_samples. Its timing is the caller's
 * (rsp_crawl_plan_build_samples: the timing core at v_max and a_max).
 *
 * Reproducible with a seed: the state sampler, the planner and the
 * simplifier each get their own OMPL RNG seeded from it, and the search ends
 * after max_iterations planner iterations (counted by its termination
 * condition), not after a time. max_seconds is only a guard; a run it cuts
 * short says so in the report, since it may not repeat. */
#ifndef RSP_SWING_RRT_H
#define RSP_SWING_RRT_H

#include "rsp/rsp_swing.h"

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef enum rsp_rrt_algorithm {
    RSP_RRT_CONNECT = 0, /* bidirectional, stops at the first connection */
    RSP_RRT_STAR = 1     /* asymptotically optimal (joint-space length), runs all its iterations */
} rsp_rrt_algorithm_t;

typedef struct rsp_rrt_params {
    int algorithm;                 /* an rsp_rrt_algorithm_t (an int: it comes from outside), default RSP_RRT_CONNECT */
    uint32_t seed;                 /* default 1 */
    int max_iterations;            /* planner iterations (default 20000; RRT* 10000) */
    double max_seconds;            /* wall-time guard of the search, s (default 30) */
    double range;                  /* longest tree edge, rad (default 0.4) */
    double check_step;             /* joint-space distance between checked states on an edge, rad (default 0.01) */
    int simplify;                  /* 1: shortcut smoothing and B-spline rounding (default 1) */
    int shortcut_steps;            /* shortcut attempts (default 200) */
    double sample_step;            /* largest joint step between output samples, rad (default 0.01) */
} rsp_rrt_params_t;

/* Defaults as above for algorithm a. */
void rsp_rrt_params_default(rsp_rrt_params_t *p, rsp_rrt_algorithm_t a);

typedef struct rsp_rrt_report {
    int solved;            /* 1: the planner connected start and goal */
    int iterations;        /* planner iterations used */
    int tree_states;       /* states in the planner's tree(s) */
    int timed_out;         /* the max_seconds guard ended the search (may not repeat) */
    int vertices_raw, vertices_final;   /* path vertices before and after smoothing */
    double length_raw, length_final;    /* joint-space path length, rad */
    double seconds;        /* wall time of rsp_swing_rrt */
    char message[200];     /* why no swing was returned, or "solved" */
    rsp_swing_report_t verified; /* the returned swing's checks (rsp_swing_verify_samples) */
} rsp_rrt_report_t;

/* Scratch and the returned swing's samples (capacity: samples). */
typedef struct rsp_rrt_work rsp_rrt_work_t;
int rsp_rrt_work_create(int capacity, rsp_rrt_work_t **out, rsp_err_t *err);
void rsp_rrt_work_destroy(rsp_rrt_work_t *work);

/* Plan a swing between the footholds of ends (its first and last waypoints
 * and foot_yaw; the waypoints between are not used). obstacles: the stance
 * legs (may be NULL). Returns 0 with the report; the swing's samples are in
 * the work (rsp_rrt_samples) when report->verified.feasible, else the
 * report's message says why there is none (no IK at a foothold, no
 * connection within the iterations, a smoothed path failing the
 * verification). RSP_EINVAL for bad input, RSP_ERANGE when the capacity is
 * too small. */
int rsp_swing_rrt(const rsp_model_t *model, const rsp_swing_params_t *swing, const rsp_swing_path_t *ends,
                  const double *q_hint, const rsp_swing_obstacles_t *obstacles, const rsp_rrt_params_t *params,
                  rsp_rrt_work_t *work, rsp_rrt_report_t *report, rsp_err_t *err);

/* The returned swing: count, FR joints, parts (0 lift, 1 free, 2 lower),
 * times (saturation rule); valid until the next call with this work. */
int rsp_rrt_samples(const rsp_rrt_work_t *work, const double (**q)[RSP_LIMB_JOINTS], const int **part,
                    const double **t);

#ifdef __cplusplus
}
#endif
#endif
