/* Capsule self-collision for RoboSimian (docs/model.md sec. 2 chain, sec. 5:
 * "a capsule self-collision check (tube radius 0.055 m)" on top of the
 * heuristic joint limits).
 *
 * Each limb is 7 capsules in chain order, built from the FK link frames
 * (rsp_limb_frames_t). The roll links 2, 4, 6 are L-shaped (docs/model.md sec. 2):
 * first |offset.y| along the proximal pitch axis, then offset.x along the
 * distal roll axis, so link k (frame R[k-1], origin p[k-1], k = 2, 4, 6) has a
 * corner C_k = p[k-1] + R[k-1] (0, off_y, 0), with off = link_a (links 2, 4)
 * or link_b (link 6); the link then ends at the next origin
 * p[k] = p[k-1] + R[k-1] off.
 *   s0 = S  -> C2    s1 = C2 -> E     (link 2, blue)
 *   s2 = E  -> C4    s3 = C4 -> W     (link 4, red)
 *   s4 = W  -> C6    s5 = C6 -> J7    (link 6, green L)
 *   s6 = J7 -> F     (the foot, to the sole centre F)
 * Radii: params->tube_radius (0.055 m) for s0..s5, params->foot_radius for s6.
 * The pitch links 1, 3, 5 have zero length (they sit at S, E, W) and the
 * Chrono wheel is not modelled.
 *
 * Within one limb only pairs (i, j) with j - i >= 3 are tested: neighbours
 * (j - i = 1) share an endpoint, and j - i = 2 pairs are joined by one short
 * leg (0.117 m, barely more than the 0.11 m sum of two tube radii, or the
 * 0.2865 m arm meeting the next L at its joint), so their tubes overlap or
 * nearly touch at the actuator in every configuration; the real actuator
 * housing there is not a tube. Such "contacts" would say nothing.
 *
 * All distances are surface distances: centre-line distance minus the radii,
 * negative = penetration. Against the boxes the centre-line distance is 0
 * once the segment touches or enters a box, so body penetration saturates
 * at -radius (enough for a yes/no check and a clearance margin). Frames:
 * everything in the body frame B. */
#ifndef RSP_COLLISION_H
#define RSP_COLLISION_H

#include "rsp/rsp_kinematics.h"
#include "rsp/rsp_model.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RSP_LIMB_CAPSULES 7

typedef struct rsp_limb_capsules {
    double a[RSP_LIMB_CAPSULES][3], b[RSP_LIMB_CAPSULES][3]; /* segment ends in B */
    double radius[RSP_LIMB_CAPSULES];
} rsp_limb_capsules_t;

/* The 7 capsules of a limb from its FK frames (see above). */
void rsp_limb_capsules(const rsp_model_t *m, const rsp_limb_frames_t *f, rsp_limb_capsules_t *out);

/* Exact closest distance between segments [p0, p1] and [q0, q1] (centre
 * lines, no radii); robust for parallel and zero-length segments. */
double rsp_segment_segment_distance(const double p0[3], const double p1[3], const double q0[3],
                                    const double q1[3]);

/* Exact distance from segment [p0, p1] to the axis-aligned box
 * |x - center| <= half (componentwise); 0 if they intersect. Closed form on
 * the <= 7 pieces where d^2(t) is one quadratic; no iteration. */
double rsp_segment_box_distance(const double p0[3], const double p1[3], const double center[3],
                                const double half[3]);

/* Min surface distance over the capsule pairs (i, j) of one limb with j - i >= 3. */
double rsp_limb_self_distance(const rsp_limb_capsules_t *c);

/* Min surface distance of the 7 capsules to the chassis boxes params->box_main
 * and params->box_cross (full sizes, centred at the B origin, axis-aligned). */
double rsp_limb_body_distance(const rsp_model_t *m, const rsp_limb_capsules_t *c);

/* Min surface distance over all 49 capsule pairs of two limbs. */
double rsp_limb_limb_distance(const rsp_limb_capsules_t *a, const rsp_limb_capsules_t *b);

/* 1 if the limb at q (body frame) has self and body distances > margin, else
 * 0 (also 0 for non-finite q). No allocation; meant for table builders. */
int rsp_limb_collision_free(const rsp_model_t *m, rsp_limb_t limb, const double q[RSP_LIMB_JOINTS],
                            double margin);

typedef struct rsp_collision_report {
    double min_limb_body;  /* over all 4 limbs */
    double min_intra_limb; /* over all 4 limbs, pairs j - i >= 3 */
    double min_limb_limb;  /* over all 6 limb pairs */
    int limb_a, limb_b;    /* the limb pair attaining min_limb_limb (limb_a < limb_b) */
} rsp_collision_report_t;

/* Whole-robot report for q[28] (limb-major, body frame). Returns RSP_OK, or
 * RSP_EINVAL for NULL arguments or non-finite q. */
int rsp_config_collision_report(const rsp_model_t *m, const double q[RSP_NUM_JOINTS],
                                rsp_collision_report_t *out);

/* The 28 capsules of q[28] (body frame). RSP_OK, or RSP_EINVAL for NULL
 * arguments or non-finite q. */
int rsp_config_capsules(const rsp_model_t *m, const double q[RSP_NUM_JOINTS], rsp_limb_capsules_t c[RSP_NUM_LIMBS]);
/* The whole-robot report of the capsules (rsp_config_collision_report is
 * rsp_config_capsules and this). */
int rsp_capsules_collision_report(const rsp_model_t *m, const rsp_limb_capsules_t c[RSP_NUM_LIMBS],
                                  rsp_collision_report_t *out);
/* The largest distance any capsule end of a limb moved between a and b.
 * Every surface distance (segment to segment, or to the fixed chassis
 * boxes) is 1-Lipschitz in each segment's ends, so from a to b a limb's
 * distance to the chassis shrinks by at most this, its self distance by
 * twice this, and its distance to another limb by this plus the other's:
 * bounds that certify clearance without computing it. */
double rsp_limb_capsules_displacement(const rsp_limb_capsules_t *a, const rsp_limb_capsules_t *b);

/* The clearance of a sampled motion, sample by sample, computed per item (a
 * limb against the chassis and itself, a pair of limbs) only where it could
 * be at or below `need` or below the least clearance so far; elsewhere the
 * displacement of the item's capsules since it was last computed certifies
 * it (rsp_limb_capsules_displacement). The verdict at every sample and the
 * least clearance (least) are those of computing everything everywhere.
 * Scratch of a few kB, reset before each motion. */
typedef struct rsp_clearance_tracker {
    int have;                                /* the references below are set */
    double least;                            /* the least clearance so far, m */
    rsp_limb_capsules_t now[RSP_NUM_LIMBS];  /* the sample's capsules */
    rsp_limb_capsules_t limb[RSP_NUM_LIMBS]; /* at each limb's last computation */
    double limb_value[RSP_NUM_LIMBS];
    rsp_limb_capsules_t pair[6][2];          /* at each pair's last computation */
    double pair_value[6];
} rsp_clearance_tracker_t;

void rsp_clearance_tracker_reset(rsp_clearance_tracker_t *c);
/* One sample: its capsules from q[28], or, with q NULL, those the caller
 * put in c->now. *out holds the minima over the items computed at this
 * sample (INFINITY where none was): every item left out is certified above
 * need, so the sample's clearance is above need exactly when all of out's
 * are, and then out describes the failing items. RSP_OK, or RSP_EINVAL for
 * NULL arguments or non-finite q. */
int rsp_clearance_track(const rsp_model_t *m, rsp_clearance_tracker_t *c, const double *q, double need,
                        rsp_collision_report_t *out);
/* The least of a report's three minima. */
double rsp_collision_report_min(const rsp_collision_report_t *r);
/* "capsule clearance X m between FR and RL" or "... (limb-body)" /
 * "(within a limb)": the report's least item, for messages. */
void rsp_collision_report_describe(const rsp_collision_report_t *r, char *buf, size_t n);

#ifdef __cplusplus
}
#endif
#endif
