/* Path IK by continuation; see rsp_ik_track.h. */
#include "rsp/rsp_ik_track.h"
#include "rsp/rsp_error.h"
#include "rsp/rsp_ik.h"

#include "ik_newton.h"
#include "rsp_math.h"

#define TRACK_MAX_IT 12

static void unwrap_near(double q[7], const double seed[7])
{
    for (int j = 0; j < 7; j++)
        q[j] = seed[j] + wrap_pi(q[j] - seed[j]);
}

int rsp_ik_track(const rsp_model_t *model, rsp_limb_t limb, const rsp_foot_pose_t *pose,
                 int family, const double q_seed[RSP_LIMB_JOINTS], double foot_yaw,
                 double q_out[RSP_LIMB_JOINTS])
{
    if (!model || !pose || !q_seed || !q_out || (unsigned)limb >= RSP_NUM_LIMBS || family < 1 ||
        family > RSP_IK_NUM_FAMILIES || isinf(foot_yaw))
        return RSP_EINVAL;
    for (int j = 0; j < 7; j++)
        if (!isfinite(q_seed[j]))
            return RSP_EINVAL;
    if (!isfinite(pose->j7[0]) || !isfinite(pose->j7[1]) || !isfinite(pose->j7[2]) ||
        !isfinite(pose->yaw) || !isfinite(pose->pitch) || !isfinite(pose->roll))
        return RSP_EINVAL;
    double seed[7], q[7];
    for (int j = 0; j < 7; j++)
        seed[j] = q[j] = q_seed[j];
    /* q7 for the heading: the limb-specific sign comes from the mirror rule,
     * exactly as rsp_ik_solve computes it. */
    double q7;
    {
        rsp_foot_pose_t pf;
        rsp_mirror_pose(limb, pose, &pf);
        const double q7f = isnan(foot_yaw) ? 0.0 : wrap_pi(pf.yaw - rsp_mirror_yaw(limb, foot_yaw));
        double a[7] = {0, 0, 0, 0, 0, 0, q7f}, b[7];
        rsp_mirror_joints(limb, a, b);
        q7 = b[6];
    }
    if (ik_newton_pose(model, limb, pose, q, TRACK_MAX_IT) == 0) {
        double step = 0.0;
        for (int j = 0; j < 6; j++)
            step = fmax(step, fabs(q[j] - seed[j]));
        if (step <= RSP_IK_TRACK_MAX_STEP && rsp_ik_family(model, limb, q) == family) {
            q[6] = q7;
            unwrap_near(q, seed);
            for (int j = 0; j < 7; j++)
                q_out[j] = q[j];
            return RSP_OK;
        }
    }
    rsp_ik_result_t r;
    const int rc = rsp_ik_solve_raw(model, limb, pose, foot_yaw, &r);
    if (rc)
        return rc;
    int best = -1;
    double best_d = INFINITY;
    for (int i = 0; i < r.count; i++) {
        if (r.sol[i].family != family)
            continue;
        double d = 0.0;
        for (int j = 0; j < 6; j++)
            d = fmax(d, fabs(wrap_pi(r.sol[i].q[j] - seed[j])));
        if (d < best_d) {
            best_d = d;
            best = i;
        }
    }
    if (best < 0)
        return RSP_EUNREACHABLE;
    for (int j = 0; j < 7; j++)
        q[j] = r.sol[best].q[j];
    unwrap_near(q, seed);
    for (int j = 0; j < 7; j++)
        q_out[j] = q[j];
    return RSP_OK;
}
