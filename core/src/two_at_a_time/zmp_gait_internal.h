/* Shared by the two-at-a-time gait's files (rsp_zmp_gait.h): the footholds
 * and swing schedule, the legs' IK, the COB-to-COM map and the checks. */
#ifndef RSP_ZMP_GAIT_INTERNAL_H
#define RSP_ZMP_GAIT_INTERNAL_H

#include "rsp/rsp_timed_path.h"
#include "rsp/rsp_true_zmp.h"
#include "rsp/rsp_collision.h"
#include "rsp/rsp_zmp_gait.h"
#include "rsp/rsp_zmp_reference.h"

/* The gait's geometry and schedule (zmp_gait_geometry.c). */
typedef struct zmp_geom {
    const rsp_model_t *m;
    const rsp_ik_table_t *table;
    const rsp_yaw_law_t *law;
    double L, X, ys, zg, H, body_z;
    double overlap;          /* share of the lift and lower the forward motion overlaps */
    double foot_yaw[4];      /* sole heading of each limb (B frame, that limb's convention) */
    rsp_zmp_phases_t ph;
    int cycles;
} zmp_geom_t;

static inline int zmp_is_front(int limb) { return limb == RSP_LIMB_FR || limb == RSP_LIMB_FL; }
/* Pair A = FR + RL swings first. */
static inline int zmp_in_pair_a(int limb) { return limb == RSP_LIMB_FR || limb == RSP_LIMB_RL; }
/* y of a limb's feet (FR at ys < 0, mirrored). */
static inline double zmp_limb_y(const zmp_geom_t *g, int limb)
{
    return (limb == RSP_LIMB_FR || limb == RSP_LIMB_RR) ? g->ys : -g->ys;
}
/* Minimum-jerk blend 0 -> 1 (zero velocity and acceleration at both ends). */
static inline double zmp_min_jerk(double s)
{
    s = s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
}

/* Fill g (everything but the checks' inputs): foot headings from the yaw
 * law at the nominal stance. */
void zmp_geom_init(zmp_geom_t *g, const rsp_model_t *m, const rsp_ik_table_t *table,
                   const rsp_zmp_gait_params_t *P, const rsp_zmp_phases_t *ph);
/* World J7 position of a limb's foot at gait time t (t = 0: the start of the
 * first swing of pair A; negative in the standing start): x, y on the ground
 * and z the lift above its ground pose (0 on the ground). Returns 1 while
 * the foot is on the ground, 0 in a swing. */
int zmp_foot_world(const zmp_geom_t *g, int limb, double t, double foot[3]);
/* Joints of all four legs (limb-major) for the COB at (bx, by, body_z), yaw 0,
 * and the feet's world J7 positions foot[l] (z = lift). Returns 0 or the
 * lookup's error (RSP_ERANGE, RSP_EUNREACHABLE) with the limb in *bad_limb. */
int zmp_legs_ik(const zmp_geom_t *g, double bx, double by, const double foot[4][3],
                double q[RSP_NUM_JOINTS], int *bad_limb, rsp_err_t *err);

/* The nominal COB-to-COM map (cob_com_map.c). */
typedef struct zmp_map {
    int n;                                  /* RSP_ZMP_MAP_SAMPLES + 1 (last = first + L) */
    double L;
    double b[RSP_ZMP_MAP_SAMPLES + 1];      /* COB x relative to B's first midpoint */
    double off[RSP_ZMP_MAP_SAMPLES + 1][3]; /* COM - COB (x, y, z) */
    double min_slope, off_min, off_max, z_mean;
} zmp_map_t;
/* Build over b in [-L/4, 3L/4]. Returns 0; RSP_EUNREACHABLE (the nominal
 * motion leaves the table; err says where) or RSP_EINVAL. */
int zmp_map_build(const zmp_geom_t *g, rsp_data_t *data, zmp_map_t *map, rsp_err_t *err);
/* COM - COB at COB x b (periodic in L). */
void zmp_map_offset(const zmp_map_t *map, double b, double off[3]);
/* The COB x whose COM x is c (the map must be monotonic). */
double zmp_map_invert(const zmp_map_t *map, double c);

/* The plan (zmp_gait.c builds it, zmp_gait_check.c checks it). */
struct rsp_zmp_plan {
    rsp_clearance_tracker_t clr;  /* zmp_plan_check's clearance scratch */
    const rsp_model_t *model;
    const rsp_ik_table_t *table;
    int cap, n, feasible;
    double dt, t_start;           /* sample spacing; gait time = plan time - t_start */
    int k_offset;                 /* steady_only: sample 0 is the plan's sample k_offset */
    double body_z;
    rsp_zmp_path_fn on_path;      /* rsp_zmp_plan_on_path */
    void *on_path_ctx;
    double *t, (*body)[2], (*q)[RSP_NUM_JOINTS];
    int *phase;
    unsigned *stance;
    double *com_x, *com_v, *zmp_pm, *zmp_ref, (*zmp_true)[2];
    double (*leg)[RSP_LIMB_JOINTS]; /* one leg's path for the smoothness check */
    double (*aux)[2];             /* COB x and COM x of the last COM correction */
    rsp_data_t *data;
    rsp_zmp_work_t *zw;
    zmp_map_t map;
    int have_map;
    int map_cached;               /* map holds the map of map_key (L, X, y_s, ground z, H) */
    double map_key[5];
    /* OPTIMAL: the plan as a timed path (every ZMP_TIMED_STRIDE-th sample). */
    rsp_timed_path_t *tp;
    int *tpi;                     /* sample -> timed-path sample, or -1 */
    int timed;
    double T;                     /* its duration, s */
};

#define ZMP_TIMED_STRIDE 2
#define ZMP_TIMED_GRID_CAPACITY 65536 /* grid points: a point per timed sample and as many for refinement */

/* Re-time a checked plan built from the OPTIMAL rule's nominal phases
 * (zmp_gait_timed.c). Fills the timing part of r; r->feasible and
 * r->within_limit follow the 1 ms check. Returns 0 or an error that is not
 * a verdict. */
int zmp_plan_retime(rsp_zmp_plan_t *p, const rsp_zmp_gait_params_t *P, rsp_zmp_gait_report_t *r,
                    rsp_err_t *err);

/* The checks and statistics of rsp_zmp_gait.h over samples 0..n-1; fills
 * the verdict part of the report. Returns 0 (verdict in r) or RSP_EINVAL
 * (a check could not run; named in err). */
int zmp_plan_check(rsp_zmp_plan_t *p, const rsp_zmp_gait_params_t *P, rsp_zmp_gait_report_t *r,
                   rsp_err_t *err);

#endif
