/* Path IK by continuation; see rsp_ik_track.h. */
#include "rsp/rsp_ik_track.h"
#include "rsp/rsp_error.h"
#include "rsp/rsp_ik.h"

#include "rsp_math.h"

#define TRACK_TOL 1e-10   /* m and rad, below the 1e-9 exactness of rsp_ik.h */
#define TRACK_MAX_IT 12

/* Solve the 6x6 system A x = b in place (Gaussian elimination with partial
 * pivoting). Returns 0, or -1 when a pivot is below tiny (singular). */
static int solve6(double A[36], double b[6])
{
    for (int c = 0; c < 6; c++) {
        int p = c;
        for (int r = c + 1; r < 6; r++)
            if (fabs(A[6 * r + c]) > fabs(A[6 * p + c]))
                p = r;
        if (!(fabs(A[6 * p + c]) > 1e-12))
            return -1;
        if (p != c) {
            for (int k = 0; k < 6; k++) {
                const double t = A[6 * c + k];
                A[6 * c + k] = A[6 * p + k];
                A[6 * p + k] = t;
            }
            const double t = b[c];
            b[c] = b[p];
            b[p] = t;
        }
        for (int r = c + 1; r < 6; r++) {
            const double f = A[6 * r + c] / A[6 * c + c];
            for (int k = c; k < 6; k++)
                A[6 * r + k] -= f * A[6 * c + k];
            b[r] -= f * b[c];
        }
    }
    for (int c = 5; c >= 0; c--) {
        double s = b[c];
        for (int k = c + 1; k < 6; k++)
            s -= A[6 * c + k] * b[k];
        b[c] = s / A[6 * c + c];
    }
    return 0;
}

/* Pose error (dJ7, rotation vector of R* R^T to first order) at q. */
static void pose_error(const rsp_model_t *m, rsp_limb_t limb, const double q[7], const double pt[3],
                       const double Rt[9], double e[6])
{
    rsp_limb_frames_t f;
    rsp_limb_fk(m, limb, q, &f);
    double RT[9], M[9];
    m3_transpose(RT, f.R[5]);
    m3_mul(M, Rt, RT); /* R* R^T = exp([w]x) for the rotation w still to go, in B */
    v3_sub(e, pt, f.j7);
    e[3] = 0.5 * (M[7] - M[5]);
    e[4] = 0.5 * (M[2] - M[6]);
    e[5] = 0.5 * (M[3] - M[1]);
}

static int newton(const rsp_model_t *m, rsp_limb_t limb, const rsp_foot_pose_t *pose, double q[7])
{
    double Rt[9];
    rsp_link6_rotation(pose->yaw, pose->pitch, pose->roll, Rt);
    for (int it = 0; it <= TRACK_MAX_IT; it++) {
        double e[6];
        pose_error(m, limb, q, pose->j7, Rt, e);
        if (fabs(e[0]) < TRACK_TOL && fabs(e[1]) < TRACK_TOL && fabs(e[2]) < TRACK_TOL &&
            fabs(e[3]) < TRACK_TOL && fabs(e[4]) < TRACK_TOL && fabs(e[5]) < TRACK_TOL)
            return 0;
        if (it == TRACK_MAX_IT)
            break;
        double J[6 * 7], A[36];
        rsp_limb_jacobian(m, limb, q, RSP_POINT_J7, J);
        for (int r = 0; r < 6; r++)
            for (int c = 0; c < 6; c++)
                A[6 * r + c] = J[7 * r + c];
        if (solve6(A, e) != 0)
            return -1;
        for (int k = 0; k < 6; k++) {
            if (!(fabs(e[k]) < 1.0))
                return -1; /* a wild step: far from the seed's basin */
            q[k] += e[k];
        }
    }
    return -1;
}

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
    if (newton(model, limb, pose, q) == 0) {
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
