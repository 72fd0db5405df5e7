/* Value-iteration tables of the crawl (table kinds RSP_TABLE_KIND_VI_VALUE
 * and RSP_TABLE_KIND_VI_POLICY; Ha & Byl sec. II.C and III.B). Written by
 * `rsp-precompute vi`, read by the daemon to plan a crawl of a given step
 * length without solving anything online.
 *
 * Two files with the same grid, 5 dimensions (last fastest):
 *   L (the step lengths of the sweep), x, y, z, yaw (periodic)
 * = one slice per step length over the VI mesh (rsp_value_iteration.h).
 * For each L the slice holds the value iteration of the goal of the fastest
 * feasible start/end pair found by rsp_crawl_vi_search:
 *   value file  (kind 2): record f64 value (s, at the table's v_max; +inf
 *               where the goal cannot be reached);
 *   policy file (kind 3): record {i32 next state (flat index within the
 *               slice, -1 at the goal / unreachable), u32 flags}: bit 0 the
 *               state is VALID on the mesh, bit 1 it is the slice's start,
 *               bit 2 its goal. A slice without bit 1 anywhere had no
 *               feasible pair.
 * Header parameters (both files): family, step_height, ground_z, v_max,
 * stance_y, coll_margin, the action set (n_radii, radius0.., n_azimuth,
 * n_elevation, elev0.., max_dyaw, max_joint_ratio) and per-L results are
 * not stored (the daemon re-evaluates the cycle, which is cheap). Values
 * scale as 1 / v_max and the policy does not depend on it, so one table
 * serves every joint-speed limit. Layout details: tables/FORMAT.md. */
#ifndef RSP_VI_TABLE_H
#define RSP_VI_TABLE_H

#include "rsp/rsp_crawl_vi.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RSP_VI_POLICY_RECORD_SIZE 8u
enum { RSP_VIT_VALID = 1u, RSP_VIT_START = 2u, RSP_VIT_GOAL = 4u };

/* Write <prefix>.value.rspt and <prefix>.policy.rspt for the search
 * results (entries as filled by rsp_crawl_vi_search with the same params).
 * Deterministic bytes. Returns 0, RSP_EINVAL, RSP_ENOMEM, RSP_EIO. */
int rsp_vi_table_write(const rsp_model_t *model, const rsp_vi_mesh_t *mesh,
                       const rsp_crawl_vi_params_t *params, const rsp_crawl_vi_entry_t *entries,
                       const char *prefix, rsp_err_t *err);

typedef struct rsp_vi_table rsp_vi_table_t;

/* Open and validate both files (container checks against the model hash,
 * the same grid and parameters in both, record sizes, next-state indices in
 * range, at most one start and one goal per slice, the policy descending in
 * value). Errors name the file and the problem. */
int rsp_vi_table_open(const rsp_model_t *model, const char *value_path, const char *policy_path,
                      rsp_vi_table_t **out, rsp_err_t *err);
void rsp_vi_table_close(rsp_vi_table_t *table);

/* Table parameters. */
int rsp_vi_table_family(const rsp_vi_table_t *t);
double rsp_vi_table_step_height(const rsp_vi_table_t *t);
double rsp_vi_table_ground_z(const rsp_vi_table_t *t);
double rsp_vi_table_v_max(const rsp_vi_table_t *t);
int rsp_vi_table_length_count(const rsp_vi_table_t *t);
double rsp_vi_table_length(const rsp_vi_table_t *t, int k);
/* 1 if slice k has a start/goal pair. */
int rsp_vi_table_has_path(const rsp_vi_table_t *t, int k);
/* Index of the slice whose L is nearest `length` within half a step, or -1. */
int rsp_vi_table_find_length(const rsp_vi_table_t *t, double length);
/* The loaded value / policy containers (rsp_table_file.h), e.g. for their
 * payload hashes. */
const struct rsp_table *rsp_vi_table_value_container(const rsp_vi_table_t *t);
const struct rsp_table *rsp_vi_table_policy_container(const rsp_vi_table_t *t);

/* The policy path of slice k as a swing path (rsp_crawl_vi_path_to_swing's
 * rules) and the start's value at v_max (s, scaled from the table's).
 * Returns 0, RSP_EINVAL (k out of range, v_max not positive),
 * RSP_EUNREACHABLE (no pair in this slice), RSP_EFORMAT (the walk from the
 * start does not reach the goal within the slice's number of states: a
 * policy loop, which the open-time checks already refuse). No allocation. */
int rsp_vi_table_swing(const rsp_vi_table_t *t, int k, double v_max, rsp_swing_path_t *path,
                       double *value);

#ifdef __cplusplus
}
#endif
#endif
