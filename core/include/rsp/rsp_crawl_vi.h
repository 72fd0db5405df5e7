/* The crawl from value iteration: for each step length L, the fastest
 * start/end pair over the VI solutions (Ha & Byl sec. III.B: "first
 * calculating solutions for each of a set of beginning and finishing
 * x-coordinates for any given step size. Then, the best (i.e., fastest)
 * start-end combination for any given step length is selected"; Fig. 8).
 *
 * Goals: every VALID mesh state at the top of the lift (z = ground_z + H)
 * on a stance line y = stance_y[j], any x and yaw; one value iteration per
 * goal. Starts: the states on the same line at x_e - L, any yaw. Both ends
 * must also be reachable on the ground below them (liftoff and touchdown
 * poses: the family's IK within limits and collision-free). For each L,
 * stance y and start x the 3 pairs with the smallest VI value (the swing's free-part
 * time on the mesh) are kept; up to `candidates` of them are evaluated, first
 * every start x's best (by value), then every second best, so the
 * evaluations spread over the start positions. Each is turned into a swing
 * path (the policy's states as
 * waypoints, thinned evenly to at most RSP_SWING_MAX_WAYPOINTS, yaw
 * unwrapped, pitch 0) and evaluated as whole crawl cycles (rsp_crawl.h:
 * dense swing time with lift and lower, body shifts, every check); the
 * fastest feasible cycle is kept. So a reported speed is always one of an
 * executable, checked gait, not of the mesh approximation (whose value is
 * reported next to it). */
#ifndef RSP_CRAWL_VI_H
#define RSP_CRAWL_VI_H

#include "rsp/rsp_crawl.h"
#include "rsp/rsp_value_iteration.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RSP_CRAWL_VI_MAX_LENGTHS 64
#define RSP_CRAWL_VI_MAX_STANCE_Y 4

typedef struct rsp_crawl_vi_params {
    int n_stance_y;       /* candidate stance lines, 1..RSP_CRAWL_VI_MAX_STANCE_Y */
    double stance_y[RSP_CRAWL_VI_MAX_STANCE_Y]; /* FR foot y, mesh ys (default -0.45, -0.41) */
    double length_min, length_step; /* L = length_min + k length_step, multiples of the x step */
    int length_count;     /* 1..RSP_CRAWL_VI_MAX_LENGTHS */
    int candidates;       /* full evaluations per L (default 24) */
    int max_iterations;   /* per VI solve (default 100000) */
    void (*progress)(void *ctx, const char *stage, uint64_t done, uint64_t total);
    void *progress_ctx;
} rsp_crawl_vi_params_t;

/* Defaults: stance y -0.45 and -0.41, L 0.32..0.96 in 0.04 steps (17
 * lengths), 24 candidates. The stance y: the joint-speed map over y-z
 * (rsp-precompute workspace, docs/workspace.md) peaks at y = -0.45 and is
 * flat within 3 % from -0.45 to -0.40 at the swing height (z -0.65); the
 * paper fixed y from its map "to limit the number of iterations". We keep
 * the map's best and its neighbouring mesh y inside that plateau and let
 * the crawl cycle decide (on our model -0.41 is about 10 % faster). */
void rsp_crawl_vi_params_default(rsp_crawl_vi_params_t *p);

typedef struct rsp_crawl_vi_entry {
    double length;            /* L, m */
    int found;                /* 1: a feasible cycle was found */
    int start, goal;          /* mesh states (top of lift / lower) */
    double vi_value;          /* V(start): mesh time of the free part, s */
    int vi_iterations;        /* sweeps of the goal's value iteration */
    int path_states;          /* states on the policy path */
    rsp_swing_path_t path;    /* the swing evaluated */
    rsp_crawl_report_t report;/* its crawl cycle */
    char reason[200];         /* when not found: why the best candidate failed */
} rsp_crawl_vi_entry_t;

/* A small mesh and sweep for tests and quick runs (rsp-figures --quick, the
 * benchmark without tables): x 0.00..0.80, y -0.49..-0.41 (both default
 * stance lines), 2 z levels, L 0.56..0.64 m, 8 candidates; the rest as the
 * defaults. About 2 s. Family, H and v_max are left as they are in vp. */
void rsp_crawl_vi_params_quick(rsp_vi_params_t *vp, rsp_crawl_vi_params_t *sp);

/* Search every length. mesh: built for the crawl's family, H, ground_z and
 * v_max (checked). plan: scratch for the evaluations (its content after the
 * call is unspecified). entries: length_count of them. Returns 0,
 * RSP_EINVAL (bad or mismatched params, named in err), RSP_ENOMEM. */
int rsp_crawl_vi_search(const rsp_model_t *model, const rsp_crawl_params_t *crawl,
                        const rsp_vi_mesh_t *mesh, const rsp_crawl_vi_params_t *params,
                        rsp_crawl_plan_t *plan, rsp_crawl_vi_entry_t *entries, rsp_err_t *err);

/* The swing path of a policy path (states[0..n-1], start first): waypoints
 * as described above. Returns 0, RSP_EINVAL (n < 2, or an end not at the
 * top of the lift with pitch 0). */
int rsp_crawl_vi_path_to_swing(const rsp_vi_mesh_t *mesh, const int32_t *states, int n,
                               rsp_swing_path_t *path);

#ifdef __cplusplus
}
#endif
#endif
