/* Workspace study of the eight IK families of one limb (FR) for a
 * near-vertical foot. Ha & Byl sec. I.B / Fig. 3: "we study only the 3rd and
 * 8th IK solution families, because these two of the eight IK solutions
 * provided us with the largest continuous workspace for a near-vertical end
 * effector to contact the ground while avoiding self-collisions"; sec.
 * II.C / III.B: the Jacobian analysis that fixed y = -0.5, z = -0.6. The
 * docs/model.md decides that the paper's 3rd and 8th are our two families with
 * the largest such workspace; this study measures which they are.
 * Method, rules and measured results: docs/workspace.md.
 *
 * Grid: J7 at (x, y, z) on a regular grid (one step in all three axes), foot
 * yaw on a grid from -pi in steps of yaw_step (wrapping when yaw_step divides
 * 2 pi), foot pitch from a small set (default {0}: vertical foot), roll 0.
 * A node is one IK solution (rsp_ik_solve, q7 = 0) of family F at one grid
 * cell (x, y, z, yaw, pitch) that is within limits and collision-free (a cell
 * rarely holds two solutions of the same family; each is its own node).
 *
 * Continuity: two nodes of the same family in neighbouring cells (+-1 step
 * in x, y or z, +-1 in yaw with wrap, +-1 in the pitch list) are joined when
 * max_j |q_j - q'_j| (mod 2 pi, joints 1-6) < max_joint_jump, so a jump onto
 * another root of the family (the paper's warning) breaks continuity even
 * where both cells are valid.
 *
 * Component of family F (the family's "continuous workspace"):
 *  - if F has nodes at the grid cell nearest `nominal` (any yaw, pitch), the
 *    component of the one with the highest rsp_ee_speed_limit along +x there
 *    (the stance the gait starts from, with the fastest swing);
 *  - otherwise F's largest component (most distinct xyz cells).
 * Volume = distinct (x, y, z) cells of the component x step^3.
 *
 * Threads: the grid is split over x slices, each slice computed
 * independently, results merged in slice order: the output does not depend
 * on the thread count or timing. */
#ifndef RSP_WORKSPACE_H
#define RSP_WORKSPACE_H

#include <stdint.h>

#include "rsp/rsp_ik.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RSP_WS_MAX_PITCH 9

typedef struct rsp_workspace_params {
    /* Study grid, J7 in B (FR limb), metres; bounds inclusive (rounded to
     * whole steps from the minimum). */
    double x_min, x_max, y_min, y_max, z_min, z_max;
    double step;            /* 0.025 */
    double yaw_step;        /* rad, 10 deg; yaw = -pi + k yaw_step < pi */
    int n_pitch;            /* 1..RSP_WS_MAX_PITCH, default 1 */
    double pitch[RSP_WS_MAX_PITCH]; /* rad, ascending; default {0} */
    double max_joint_jump;  /* rad, 0.5: continuity bound between neighbours */
    double nominal[3];      /* (0.60, -0.50, -0.60): the N1 stance's J7 */
    /* Swing line for the speed rankings: x in [swing_x_min, swing_x_max] at
     * the nominal y, z (the paper's value-iteration line). */
    double swing_x_min, swing_x_max; /* 0.35, 0.85 */
    /* y-z joint-speed map (0 = skip it). */
    int map_enabled;        /* 1 */
    double map_y_min, map_y_max, map_z_min, map_z_max, map_step; /* -0.9..-0.2, -0.85..-0.35, 0.05 */
    double map_x_min, map_x_max, map_x_step;                      /* 0.35..0.85, 0.05 */
    int threads;            /* 0: one per online CPU (at most 16) */
} rsp_workspace_params_t;

void rsp_workspace_params_default(rsp_workspace_params_t *p);

/* How a family's component was chosen. */
enum {
    RSP_WS_SEED_NONE = 0,    /* the family has no valid node anywhere */
    RSP_WS_SEED_NOMINAL = 1, /* component through the best node at the nominal cell */
    RSP_WS_SEED_LARGEST = 2  /* nominal cell invalid for F: largest component */
};

typedef struct rsp_workspace_family {
    int family;               /* 1..8 */
    long valid_nodes;         /* all valid nodes of F on the grid */
    long valid_cells3;        /* distinct xyz cells with any valid node of F */
    long n_components;        /* connected components of F's nodes */
    long largest_cells3;      /* xyz cells of F's largest component */
    int seed_rule;            /* RSP_WS_SEED_* */
    double seed_yaw, seed_pitch; /* orientation of the seed node (NAN if none) */
    /* The chosen component: */
    long cells3;              /* distinct (x, y, z) cells */
    long cells4;              /* distinct (x, y, z, yaw, pitch) cells (the
                                 yaw-extended measure; pitch only if n_pitch > 1) */
    double volume;            /* cells3 * step^3, m^3 */
    double footprint;         /* distinct (x, y) cells at the z nearest the
                                 nominal z, * step^2, m^2 */
    int contains_nominal;     /* the nominal xyz cell is in the component */
    double nominal_speed;     /* best +x EE speed limit (m/s) over the
                                 component's nodes at the nominal cell, 0 if none */
    double swing_speed;       /* mean over the swing line's x cells of the
                                 best +x speed there (component nodes only, 0
                                 where the line leaves the component), m/s */
    double swing_coverage;    /* fraction of swing-line cells in the component */
} rsp_workspace_family_t;

typedef struct rsp_workspace_study {
    rsp_workspace_params_t params; /* as used */
    int nx, ny, nz, nyaw;          /* study grid size (n_pitch in params) */
    int nominal_index[3];          /* grid cell nearest params.nominal */
    long ik_calls;
    rsp_workspace_family_t fam[RSP_IK_NUM_FAMILIES]; /* fam[k] is family k+1 */
    /* Families sorted by volume, then cells4, then family number. */
    int ranking[RSP_IK_NUM_FAMILIES];
    /* The two largest. paper_8th is the one with the faster swing
     * (swing_speed, then nominal_speed, then volume), since the paper's only
     * distinction is that its 8th "always produced a faster swing". */
    int paper_3rd_family, paper_8th_family;
    /* Per family, per xyz cell (index ix + nx (iy + ny iz)): number of
     * (yaw, pitch) cells of the chosen component there (0 = outside). */
    uint16_t *component[RSP_IK_NUM_FAMILIES];

    /* y-z joint-speed map: map[iy + map_ny * iz] = max over families F of
     * the mean over the map's x samples of the best (over yaw and pitch) +x
     * EE speed limit of a valid F solution, counting 0 at an x where F has
     * none (a swing along x must cross every x). 0 = no valid solution. */
    int map_ny, map_nz, map_nx;
    double *map;            /* m/s */
    int *map_family;        /* the maximising family, 0 if none */
    double *map_coverage;   /* fraction of x samples valid for that family */
    int map_best_iy, map_best_iz; /* argmax (first in y-major order on ties) */
    double map_best_y, map_best_z, map_best_value;
    double map_paper_value; /* map at the sample nearest (y, z) = (-0.5, -0.6) */
    int map_paper_rank;     /* 1 = best; rank of that sample among all samples */

    double seconds;         /* wall time of the study */
} rsp_workspace_study_t;

/* Progress: called serialised (under a lock, possibly from a worker thread)
 * with stage "grid" or "map" and done/total slices. */
typedef void (*rsp_workspace_progress_fn)(void *user, const char *stage, int done, int total);

/* Runs the study for the FR limb. Returns 0 and a new study in *out (free
 * with rsp_workspace_free), RSP_EINVAL for bad params (err says which),
 * RSP_ENOMEM. */
int rsp_workspace_run(const rsp_model_t *model, const rsp_workspace_params_t *params,
                      rsp_workspace_progress_fn progress, void *user,
                      rsp_workspace_study_t **out, rsp_err_t *err);
void rsp_workspace_free(rsp_workspace_study_t *study);

/* Grid coordinates of study cells / map samples. */
double rsp_workspace_x(const rsp_workspace_study_t *s, int ix);
double rsp_workspace_y(const rsp_workspace_study_t *s, int iy);
double rsp_workspace_z(const rsp_workspace_study_t *s, int iz);
double rsp_workspace_yaw(const rsp_workspace_study_t *s, int iyaw);
double rsp_workspace_map_y(const rsp_workspace_study_t *s, int iy);
double rsp_workspace_map_z(const rsp_workspace_study_t *s, int iz);

#ifdef __cplusplus
}
#endif
#endif
