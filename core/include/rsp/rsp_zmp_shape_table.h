/* The table of fastest two-at-a-time shapes (tables/FORMAT.md, kind 4): the
 * shape search of rsp_zmp_optimal.h run offline over a grid of joint speed
 * and acceleration limits, so that a planner on the robot builds the plan
 * of a request at once instead of searching about 40 candidate plans.
 *
 * Grid: v_max and a_max (rad/s, rad/s^2), uniform. Each row of one a_max is
 * searched from its lowest v_max up: cold (the scan of L) at the first,
 * then warm started from the previous shape with RSP_ZMP_SHAPE_WARM_EVALS
 * candidates. Deterministic: the same model, IK table and parameters give
 * the same bytes.
 *
 * Lookup takes the grid point at or below the request in both limits: the
 * shape's path is timed again at the request's limits, which are no
 * tighter, so the shape stays a valid candidate (its speed at the request
 * is at least the tabulated one) and the plan's own 1 ms check decides.
 * The table fits one IK table (the first 48 bits of its payload SHA-256 are
 * a header parameter, checked at open), one step height, swing overlap and
 * preview time step; anything else is RSP_ERANGE at lookup, and the caller
 * searches. Opening copies the records out of the file: a table changed on
 * disk afterwards changes nothing. */
#ifndef RSP_ZMP_SHAPE_TABLE_H
#define RSP_ZMP_SHAPE_TABLE_H

#include "rsp/rsp_ik_table.h"
#include "rsp/rsp_table_file.h"
#include "rsp/rsp_zmp_optimal.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RSP_ZMP_SHAPE_RECORD_SIZE 64u
/* Candidates of a warm-started search along a row. */
#define RSP_ZMP_SHAPE_WARM_EVALS 16
/* Largest grid (records), so that a table is a few kB in memory. */
#define RSP_ZMP_SHAPE_MAX_RECORDS 4096

typedef struct rsp_zmp_shape_grid {
    double vmax_min, vmax_step; /* rad/s */
    int vmax_count;
    double amax_min, amax_step; /* rad/s^2 */
    int amax_count;
} rsp_zmp_shape_grid_t;

/* v_max 0.5 .. 5 rad/s in 0.25 steps, a_max 10 .. 40 rad/s^2 in 10s. */
void rsp_zmp_shape_grid_default(rsp_zmp_shape_grid_t *g);

/* Progress of a build: done of total grid points. */
typedef void (*rsp_zmp_shape_progress_fn)(void *ctx, int done, int total);

/* Search every grid point with base's parameters (its legs' limits set per
 * point) on the IK table ik, which the table then fits, and write the table
 * to path (atomically). Returns 0, RSP_EINVAL for a bad grid or parameters,
 * or a search or write error. */
int rsp_zmp_shape_table_write(const rsp_model_t *model, const rsp_ik_table_t *ik, const rsp_zmp_gait_params_t *base,
                              const rsp_zmp_shape_grid_t *grid, const char *path, rsp_zmp_shape_progress_fn progress,
                              void *progress_ctx, rsp_err_t *err);

typedef struct rsp_zmp_shape_table rsp_zmp_shape_table_t;

/* Open and validate path (rsp_table_open's checks, then the grid, the
 * parameters and every record) for model and the IK table ik. */
int rsp_zmp_shape_table_open(const rsp_model_t *model, const rsp_ik_table_t *ik, const char *path,
                             rsp_zmp_shape_table_t **out, rsp_err_t *err);
void rsp_zmp_shape_table_close(rsp_zmp_shape_table_t *t);

/* The tabulated search result for P's limits (legs.v_max, legs.a_max; an
 * infinite a_max takes the largest row) as rsp_zmp_optimal_search gives it
 * (result->found: a feasible shape was found there; speed_mps, cycle and
 * limit_use at the grid point), and the grid point used. RSP_ERANGE (err
 * says why) below the grid or for another step height, swing overlap or
 * preview step. */
int rsp_zmp_shape_table_lookup(const rsp_zmp_shape_table_t *t, const rsp_zmp_gait_params_t *P,
                               rsp_zmp_optimal_result_t *result, double *grid_vmax, double *grid_amax, rsp_err_t *err);

double rsp_zmp_shape_table_step_height(const rsp_zmp_shape_table_t *t);
const rsp_zmp_shape_grid_t *rsp_zmp_shape_table_grid(const rsp_zmp_shape_table_t *t);
/* The payload SHA-256 (32 bytes) of the file as it was validated at open. */
const uint8_t *rsp_zmp_shape_table_sha256(const rsp_zmp_shape_table_t *t);

#ifdef __cplusplus
}
#endif
#endif
