/* Inverse kinematics of a RoboSimian limb, all eight solution families.
 * Ha & Byl sec. I.B and Fig. 3; geometric construction of docs/model.md
 * sec. 6 (elbow E on the circle where the spheres |E-S| = |E-W| = r meet, a
 * 1-D root search for the orthogonality of the blue and red links at E).
 *
 * Input: the pose of link 6 as J7 in B plus (yaw, pitch, roll) in the
 * convention of rsp_kinematics.h, for any limb (solved in the FR frame via
 * the mirror rule, so family k means the same geometry on every limb).
 * Output: every solution of joints 1-6, filtering nothing, each with its
 * family and flags; joint 7 = yaw - foot_yaw so the sole keeps the requested
 * heading on the ground (foot_yaw = yaw, i.e. q7 = 0, when not given).
 *
 * Family numbering: the three binary geometric choices of the construction
 * (docs/model.md sec. 6), evaluated on the FR-equivalent joints:
 *   shoulder bit s: which of the two shoulder solutions, i.e. the sign of
 *       y2 along perp(d_A) (d_A = E - S projected on the y_A-z_A plane);
 *       the pair merges where sin(q2) = 0;
 *   wrist bit w: which of the two joint-5 axes x4 in the x6-z6 plane (sign of
 *       x4 along perp(e_6), e_6 = W - E projected); merges where sin(q5) = 0;
 *   elbow bit e: which of the two roots of the orthogonality condition
 *       f = x2.y4 on the elbow circle: e = 1 where f decreases through zero as
 *       E moves positively about the axis S->W. The two merge where f is
 *       tangent to zero (an elbow singularity).
 *   family = 1 + 4 s + 2 e + w.
 * Each bit can only flip at a singularity, so a smooth non-singular joint
 * path stays in one family.
 * A pose usually has 8, 6, 4 or 2 solutions; rarely more than one per family
 * (up to RSP_IK_MAX_SOLUTIONS), all returned. */
#ifndef RSP_IK_H
#define RSP_IK_H

#include "rsp/rsp_kinematics.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RSP_IK_NUM_FAMILIES 8

/* The paper's "3rd" and "8th" IK families (Ha & Byl sec. I.B, Fig. 3) on
 * our numbering. Measured by the workspace study (rsp-precompute workspace,
 * docs/workspace.md): our two families with the largest continuous,
 * collision-free, within-limits workspace for a vertical foot are 3 and 6;
 * the paper's 8th "always produced a faster swing", and family 3 swings
 * faster along y = -0.5, z = -0.6. test_paper_families re-derives this. */
#define RSP_IK_PAPER_3RD_FAMILY 6
#define RSP_IK_PAPER_8TH_FAMILY 3
#define RSP_IK_MAX_SOLUTIONS 16

typedef struct rsp_ik_solution {
    int family;          /* 1..8 */
    double q[RSP_LIMB_JOINTS];
    int within_limits;   /* all 7 joints inside the model's limits */
    int collision_free;  /* capsules clear of the chassis and of the limb itself */
    double elbow_phi;    /* circle parameter of E (diagnostics) */
} rsp_ik_solution_t;

typedef struct rsp_ik_result {
    int count;
    rsp_ik_solution_t sol[RSP_IK_MAX_SOLUTIONS];
} rsp_ik_result_t;

/* All solutions for a pose. foot_yaw: NAN for "q7 = 0". Returns 0 (count may
 * be 0 when the pose is unreachable) or RSP_EINVAL for non-finite input. */
int rsp_ik_solve(const rsp_model_t *model, rsp_limb_t limb, const rsp_foot_pose_t *pose,
                 double foot_yaw, rsp_ik_result_t *out);

/* Same, without the flag computation (collision_free = within_limits = -1):
 * the raw solver, for benchmarks and inner loops that check flags later. */
int rsp_ik_solve_raw(const rsp_model_t *model, rsp_limb_t limb, const rsp_foot_pose_t *pose,
                     double foot_yaw, rsp_ik_result_t *out);

/* Family 1..8 of a joint vector of `limb` (definition above); 0 if the
 * elbow circle degenerates. */
int rsp_ik_family(const rsp_model_t *model, rsp_limb_t limb, const double q[RSP_LIMB_JOINTS]);

/* Joint-limit check against the model. */
int rsp_within_limits(const rsp_model_t *model, const double q[RSP_LIMB_JOINTS]);

#ifdef __cplusplus
}
#endif
#endif
