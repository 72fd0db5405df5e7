/* IK lookup tables (table kind RSP_TABLE_KIND_IK) and the stance-leg yaw law.
 *
 * Ha & Byl sec. I.B: the IK of a 7-DOF limb is solved "a priori" and stored
 * in lookup tables per solution family; sec. II.A-C: the end-effector state
 * is (x, y, z, yaw) with the foot perpendicular to the ground, and the
 * joint-speed map ("calculating the Jacobian across the workspace") picks the
 * regions where the limb moves fastest; sec. III intro: the stance-leg yaw is
 * "an in-house heuristic law that sets yaw as a function of end effector
 * position".
 *
 * A table covers the FRONT-RIGHT limb (the others by the mirror rule of
 * rsp_kinematics.h) for one family F (rsp_ik.h numbering) on a grid over
 * (x, y, z, yaw[, pitch]) of the J7 position in B and the link-6 angles
 * (roll = 0). Record layout and header parameters: tables/FORMAT.md,
 * "IK lookup table (kind 1)".
 *
 * Speed measure (rsp_ik_speed_measures): rsp_ee_speed_limit at the model's
 * v_max, in m/s, along +x_B (the walking direction) and the minimum over
 * +-x, +-y, +-z. The measure is symmetric in the sign of the direction (the
 * joint rates of -d are minus those of d), so v_x is also the measure along
 * -x, the direction a stance foot moves relative to the body.
 *
 * Stance-leg yaw law (ours; the paper's is unpublished). For every grid
 * (x, y, z) at pitch 0, psi*(x, y, z) is the yaw among the family's VALID
 * grid points that maximises v_x: within the yaw-connected run of VALID
 * samples containing (or nearest to) the nominal -pi/2 (the map has a second,
 * disjoint valid yaw interval), the centre of the samples within 2 % of the
 * run's maximum (the top is a flat plateau, so a bare argmax is noisy).
 * Rationale: a stance foot is fixed on
 * the ground while the body advances, so in B it moves along -x; the yaw
 * that maximises v_x lets the body move fastest for the joint-speed limit
 * (the paper's timing rule saturates the fastest joint). psi* is then fitted
 * by least squares on the stance region (default x 0.40..0.80, y
 * -0.60..-0.40, z -0.70..-0.50 around the nominal stance J7 =
 * (0.60, -0.50, -0.60)):
 *     psi(x, y, z) = c0 + c1 (x - 0.6) + c2 (y + 0.5) + c3 (z + 0.6)
 * (angles unwrapped around -pi/2 before the fit). Coefficients, rms and max
 * residual and the region are header parameters. A term whose coordinate
 * does not vary over the fitted points is dropped (coefficient 0).
 * Measured (default family-6 table): c = (-1.994, 2.662, -1.123, -0.648),
 * rms 0.34 rad: the speed-optimal stance yaw at the nominal position is
 * about -114 deg, not the nominal stance's -90 deg.
 *
 * Lookup: mirror to FR, multilinear interpolation of the stored joints over
 * the enclosing cell (roll joints unwrapped relative to the first corner,
 * every corner must be VALID), Newton refinement of q1..q6 on the 6x6
 * link-6 Jacobian to |dJ7| < 1e-9 m and orientation error < 1e-9 rad, a
 * family check (rsp_ik_family) with a fallback to rsp_ik_solve (the family's
 * solution nearest the seed), q7 = yaw - foot_yaw as in rsp_ik.h, mirror
 * back. Collision freedom is guaranteed at the cell's corners only.
 * The Newton steps and the family check take the fast path documented in
 * ik_table_lookup.c (median about 1.9 us a lookup on the development machine;
 * bench/bench_lookup.c). */
#ifndef RSP_IK_TABLE_H
#define RSP_IK_TABLE_H

#include <stdint.h>

#include "rsp/rsp_error.h"
#include "rsp/rsp_kinematics.h"
#include "rsp/rsp_model.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RSP_IK_TABLE_RECORD_VERSION 1
#define RSP_IK_TABLE_RECORD_SIZE 36u

/* Record flags (u32 at byte 32 of a record). */
enum {
    RSP_IKT_REACHABLE = 1u << 0,      /* the family has a solution here */
    RSP_IKT_WITHIN_LIMITS = 1u << 1,  /* ... inside the joint limits */
    RSP_IKT_COLLISION_FREE = 1u << 2, /* ... capsules clear (margin coll_margin) */
    RSP_IKT_SMOOTH = 1u << 3,         /* within smooth_dq of every reachable grid neighbour */
    RSP_IKT_MULTIPLE = 1u << 4,       /* the family had > 1 solution (nearest to neighbour kept) */
    RSP_IKT_VALID = RSP_IKT_REACHABLE | RSP_IKT_WITHIN_LIMITS | RSP_IKT_COLLISION_FREE | RSP_IKT_SMOOTH
};

/* One record (36 bytes, little-endian, no padding). q7 is not stored: it is
 * yaw - foot_yaw, a choice of the caller, not a function of the grid. */
typedef struct rsp_ik_record {
    float q[6];    /* q1..q6 of family F (FR), rad; 0 when not reachable */
    float v_x;     /* speed measure along +-x_B at v_max, m/s; NaN if not reachable */
    float v_min;   /* min over +-x, +-y, +-z, m/s */
    uint32_t flags;
} rsp_ik_record_t;

/* One grid axis: coordinates min + i step, i = 0..count-1; periodic axes
 * wrap with period count * step. */
typedef struct rsp_ik_axis {
    double min, step;
    uint32_t count;
    int periodic;
} rsp_ik_axis_t;

typedef struct rsp_yaw_law {
    int valid;          /* 0: no fitted points (eval returns NAN) */
    double c[4];        /* c0 (rad), c1, c2, c3 (rad/m) */
    double ref[3];      /* (0.6, -0.5, -0.6) */
    double rms, max_resid; /* fit residual over the fitted points, rad */
    double region[6];   /* x0, x1, y0, y1, z0, z1 of the fitted region */
    int npts;
} rsp_yaw_law_t;

typedef struct rsp_ik_build_params {
    int family;                  /* 1..8 */
    rsp_ik_axis_t x, y, z, yaw;  /* yaw usually periodic over 2 pi */
    int has_pitch;               /* 0: pitch fixed at 0, 4-D grid */
    rsp_ik_axis_t pitch;         /* 5th (fastest) dimension; must contain 0 */
    double smooth_dq;            /* rad, neighbour continuity bound (default 0.6) */
    double coll_margin;          /* m, rsp_limb_collision_free margin (default 0) */
    double yaw_region[6];        /* fit region x0, x1, y0, y1, z0, z1 */
    int threads;                 /* worker threads >= 1 (output does not depend on it) */
    /* Called from the calling thread about every 50 ms and once at the end. */
    void (*progress)(void *ctx, uint64_t done, uint64_t total);
    void *progress_ctx;
} rsp_ik_build_params_t;

typedef struct rsp_ik_build_stats {
    uint64_t points, reachable, valid, multiple;
    rsp_yaw_law_t law;
} rsp_ik_build_stats_t;

/* Defaults: x 0.20..1.00 step 0.04, y -0.90..-0.20 step 0.035, z
 * -0.85..-0.35 step 0.025, yaw -pi..pi periodic step 2 pi / 48; 21 x 21 x 21
 * x 48 = 444528 points; family 6 (the one containing the nominal stance N1),
 * 2 threads. */
void rsp_ik_build_params_default(rsp_ik_build_params_t *p);

/* Build the table and write it to path (deterministic bytes). Returns 0,
 * RSP_EINVAL (bad params), RSP_ENOMEM, RSP_EIO. stats may be NULL. */
int rsp_ik_table_build(const rsp_model_t *model, const rsp_ik_build_params_t *params,
                       const char *path, rsp_ik_build_stats_t *stats, rsp_err_t *err);

/* The table's speed measures for FR joints q (see above), m/s at v_max.
 * Same values as rsp_ee_speed_limit (0 at a singularity). */
void rsp_ik_speed_measures(const rsp_model_t *model, const double q[RSP_LIMB_JOINTS],
                           double *v_x, double *v_min);

typedef struct rsp_ik_table rsp_ik_table_t;

/* Open and validate (container checks with kind IK and the model's hash,
 * then the IK layout: dims, record size, parameters, flag counts). The model
 * must outlive the table. Errors name the file and the problem. */
int rsp_ik_table_open(const rsp_model_t *model, const char *path, rsp_ik_table_t **out,
                      rsp_err_t *err);
void rsp_ik_table_close(rsp_ik_table_t *table);

/* Joints of `limb` for the pose (J7 in B + link-6 angles), family of the
 * table. foot_yaw: NAN for q7 = 0. No allocation. Returns 0; RSP_ERANGE if
 * the pose is outside the grid (roll, and pitch without a pitch dimension,
 * must be within RSP_IK_TABLE_ANGLE_TOL of the table's value);
 * RSP_EUNREACHABLE if a corner of the cell is not VALID or the family has no
 * solution; RSP_EINVAL for bad input. */
#define RSP_IK_TABLE_ANGLE_TOL 0.02
int rsp_ik_table_lookup(const rsp_ik_table_t *table, rsp_limb_t limb, const rsp_foot_pose_t *pose,
                        double foot_yaw, double q_out[RSP_LIMB_JOINTS], rsp_err_t *err);

/* The same with options and diagnostics (tests, benchmarks). flags: 0 or
 * RSP_IK_LOOKUP_REFERENCE, the unoptimised path (library FK per Newton step
 * until the error is below 1e-10, family always by rsp_ik_family); the
 * default path is described in ik_table_lookup.c (one FK+Jacobian pass per
 * step, a residual bound instead of a final FK, the family certified from
 * the signs of sin q2, sin q5 and det J6 where they are certain). Both give
 * the same answers (to rounding) and never one of another family. stats may
 * be NULL. */
enum { RSP_IK_LOOKUP_REFERENCE = 1u };
enum {
    RSP_IK_FAMILY_CERTIFIED = 1, /* family from the sign certificate */
    RSP_IK_FAMILY_COMPUTED = 2,  /* family by rsp_ik_family */
    RSP_IK_FAMILY_SOLVED = 3     /* Newton failed or left the family: rsp_ik_solve */
};
typedef struct rsp_ik_lookup_stats {
    int newton_steps; /* Newton updates applied */
    int family_check; /* RSP_IK_FAMILY_* (0 if the lookup stopped before) */
} rsp_ik_lookup_stats_t;
int rsp_ik_table_lookup_ex(const rsp_ik_table_t *table, rsp_limb_t limb,
                           const rsp_foot_pose_t *pose, double foot_yaw, unsigned flags,
                           double q_out[RSP_LIMB_JOINTS], rsp_ik_lookup_stats_t *stats,
                           rsp_err_t *err);
/* The lookup's family certificate at FR joints q: the family (1..8) when
 * the signs of sin q2, sin q5 and det J6 settle it, 0 when they do not (near
 * a singularity, or the sign map did not calibrate for the model). Where
 * nonzero it equals rsp_ik_family. */
int rsp_ik_table_fast_family(const rsp_ik_table_t *table, const double q[RSP_LIMB_JOINTS]);

int rsp_ik_table_family(const rsp_ik_table_t *table);
const rsp_yaw_law_t *rsp_ik_table_yaw_law(const rsp_ik_table_t *table);
/* Underlying container (header, records) for tools. */
const struct rsp_table *rsp_ik_table_container(const rsp_ik_table_t *table);
uint64_t rsp_ik_table_valid_count(const rsp_ik_table_t *table);

/* Yaw law psi for the FR limb at J7 = (x, y, z) in B, wrapped to [-pi, pi). */
double rsp_yaw_law_eval(const rsp_yaw_law_t *law, double x, double y, double z);
/* Any limb: j7 in B of that limb; mirrored to FR and back. */
double rsp_yaw_law_eval_limb(const rsp_yaw_law_t *law, rsp_limb_t limb, const double j7[3]);

#ifdef __cplusplus
}
#endif
#endif
