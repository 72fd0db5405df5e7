/* Value iteration for the swing leg of the crawl gait (Ha & Byl sec. II.C,
 * eq. (3); sec. III.B, Figs. 8-9).
 *
 * States: a 4-D mesh over J7 (x, y, z) and yaw of the FRONT-RIGHT foot, pitch
 * and roll 0 (foot vertical). A mesh point is VALID when the family has an IK
 * solution there, within the joint limits and with the capsules clear of the
 * limb itself and the chassis by coll_margin; its joints are stored (q7 =
 * yaw - foot_yaw with foot_yaw = 0, so q7 turns with the yaw). The mesh's z
 * axis starts at ground_z + H, so every state keeps the sole at or above the
 * standoff height (a vertical foot's lowest point is J7 z - foot_length).
 *
 * Actions (the paper: "a combination of different distance, azimuth,
 * elevation, and change in yaw ... place the reachable S' on spheres of
 * different radii around S"): for every radius r, azimuth a (n_azimuth
 * directions), elevation e and yaw change k yaw steps (|k| <= max_dyaw), the
 * target S + r (cos e cos a, cos e sin a, sin e) in metres, snapped to the
 * mesh, plus the pure yaw turns (r = 0, k != 0). An action is walked from S
 * outward one mesh cell at a time; it ends at the last VALID point before
 * the first point that is not VALID or that the IK reaches only by a joint
 * jump ("any actions resulting in an infeasible end effector pose were
 * reduced in magnitude to end at feasible mesh points"). Duplicate targets
 * are merged.
 *
 * One-step cost: the time of the move with the fastest joint at v_max, i.e.
 * max_i |q_i(S') - q_i(S)| / v_max over the 7 stored joints (the paper's
 * segment rule). A move is a jump, and no edge, when that joint change
 * exceeds max_joint_ratio times the EE step |dp| + RSP_SMOOTH_ROT_LENGTH
 * |dyaw| (the smoothness check's ratio, rsp_smoothness.h).
 *
 * Value iteration: V(goal) = 0; V = 0 elsewhere at the start; then
 * synchronous sweeps V(s) <- min_a [C(s, a) + V(s')] (gamma = 1) until no
 * value changes (exact termination: costs are positive and the graph finite,
 * so after finitely many sweeps every value is a shortest-path sum). States
 * that cannot reach the goal at all are excluded up front (their value is
 * +inf; with zero start values they would grow without bound). The policy
 * is the minimising successor. */
#ifndef RSP_VALUE_ITERATION_H
#define RSP_VALUE_ITERATION_H

#include <stdint.h>

#include "rsp/rsp_error.h"
#include "rsp/rsp_model.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct rsp_vi_axis {
    double min, step;
    int count;
} rsp_vi_axis_t;

#define RSP_VI_MAX_RADII 4
#define RSP_VI_MAX_ELEVATIONS 5

typedef struct rsp_vi_params {
    int family;                 /* 1..8 */
    double v_max;               /* rad/s */
    double step_height;         /* H, m */
    double ground_z;            /* J7 height with the foot on the ground, m */
    double coll_margin;         /* m */
    rsp_vi_axis_t x, y, z;      /* z.min must be ground_z + H */
    int yaw_count;              /* yaw = -pi + k 2 pi / yaw_count, periodic */
    int n_radii;
    double radii[RSP_VI_MAX_RADII];           /* m */
    int n_azimuth;                            /* directions in the horizontal plane */
    int n_elevation;
    double elevations[RSP_VI_MAX_ELEVATIONS]; /* rad */
    int max_dyaw;                             /* yaw steps per action */
    double max_joint_ratio;                   /* rad per m of EE step (default 20) */
    int threads;                              /* >= 1; results do not depend on it */
    void (*progress)(void *ctx, const char *stage, uint64_t done, uint64_t total);
    void *progress_ctx;
} rsp_vi_params_t;

/* Defaults: family RSP_IK_PAPER_8TH_FAMILY, v_max 1, H 0.06, ground_z -0.70;
 * x -0.20..1.00, y -0.77..-0.37, z from ground_z + H, 4 levels, all step
 * 0.04 m; 24 yaws (15 deg); radii 0.04, 0.08, 0.12 m; 8 azimuths;
 * elevations -45, 0, +45 deg; yaw changes up to 2 steps; ratio 20; margin
 * 0.01 m; 2 threads. Call rsp_vi_params_set_height after changing H or
 * ground_z (it moves z.min). */
void rsp_vi_params_default(rsp_vi_params_t *p);
void rsp_vi_params_set_height(rsp_vi_params_t *p, double ground_z, double step_height);

typedef struct rsp_vi_mesh rsp_vi_mesh_t;

/* Build the mesh: IK of every point, the action set and the edges.
 * Deterministic. Returns 0, RSP_EINVAL (bad params, named in err), RSP_ENOMEM. */
int rsp_vi_mesh_build(const rsp_model_t *model, const rsp_vi_params_t *params,
                      rsp_vi_mesh_t **out, rsp_err_t *err);
void rsp_vi_mesh_destroy(rsp_vi_mesh_t *mesh);

const rsp_vi_params_t *rsp_vi_mesh_params(const rsp_vi_mesh_t *mesh);
int rsp_vi_state_count(const rsp_vi_mesh_t *mesh);
uint64_t rsp_vi_edge_count(const rsp_vi_mesh_t *mesh);
int rsp_vi_valid_count(const rsp_vi_mesh_t *mesh);
int rsp_vi_action_count(const rsp_vi_mesh_t *mesh); /* before snapping and merging */
/* State index of mesh indices (ix, iy, iz, iyaw), or -1 out of range. */
int rsp_vi_state_index(const rsp_vi_mesh_t *mesh, int ix, int iy, int iz, int iyaw);
/* Nearest mesh state to (x, y, z, yaw) (yaw wrapped), -1 if off the mesh by
 * more than half a step in x, y or z. */
int rsp_vi_nearest_state(const rsp_vi_mesh_t *mesh, double x, double y, double z, double yaw);
/* Coordinates (x, y, z, yaw) of a state; its joints (q7 = yaw); VALID flag. */
void rsp_vi_state_coords(const rsp_vi_mesh_t *mesh, int s, double c[4]);
int rsp_vi_state_valid(const rsp_vi_mesh_t *mesh, int s);
const double *rsp_vi_state_joints(const rsp_vi_mesh_t *mesh, int s);
/* Edges of s: count, and (target, cost in s) arrays valid for the mesh's life. */
int rsp_vi_edges(const rsp_vi_mesh_t *mesh, int s, const int32_t **target, const float **cost);

typedef struct rsp_vi_solution {
    int n_states;
    int goal;
    int iterations;      /* sweeps until no value changed */
    int reachable;       /* states with a finite value */
    double *value;       /* s; +inf where the goal cannot be reached */
    int32_t *policy;     /* next state, -1 at the goal and where unreachable */
} rsp_vi_solution_t;

/* Allocate a solution for the mesh (value/policy arrays). */
int rsp_vi_solution_create(const rsp_vi_mesh_t *mesh, rsp_vi_solution_t **out, rsp_err_t *err);
void rsp_vi_solution_destroy(rsp_vi_solution_t *sol);

/* Value iteration to a VALID goal state. Returns 0, RSP_EINVAL (goal not a
 * VALID state), RSP_ENOCONVERGE (max_iterations reached; values so far). */
int rsp_vi_solve(const rsp_vi_mesh_t *mesh, int goal, int max_iterations, rsp_vi_solution_t *sol,
                 rsp_err_t *err);

/* Dijkstra on the same graph (reference for tests): value[] of every state. */
int rsp_vi_dijkstra(const rsp_vi_mesh_t *mesh, int goal, double *value, rsp_err_t *err);

/* Follow the policy from start: states[0] = start ... goal; returns the
 * count (<= max), 0 if start cannot reach the goal, -1 if max is too small. */
int rsp_vi_extract_path(const rsp_vi_solution_t *sol, int start, int32_t *states, int max);

#ifdef __cplusplus
}
#endif
#endif
