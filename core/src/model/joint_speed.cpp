// Joint-speed analysis (Ha & Byl sec. II.C): joint rates from the 6x6
// link-6 Jacobian of joints 1-6, the joint-limited end-effector speed and the
// smallest singular value. See rsp/rsp_joint_speed.h.
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>

extern "C" {
#include "rsp/rsp_joint_speed.h"
#include "model_internal.h"
}

namespace {

using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

bool all_finite(const double *v, int n)
{
    for (int i = 0; i < n; i++)
        if (!std::isfinite(v[i]))
            return false;
    return true;
}

// First six columns of the 6x7 J7 Jacobian. Its angular rows are link 7's,
// which equal link 6's for qdot7 = 0.
Mat6 link6_jacobian(const rsp_model_t *model, rsp_limb_t limb, const double q[RSP_LIMB_JOINTS])
{
    double J[6 * RSP_LIMB_JOINTS];
    rsp_limb_jacobian(model, limb, q, RSP_POINT_J7, J);
    Mat6 M;
    for (int r = 0; r < 6; r++)
        for (int c = 0; c < 6; c++)
            M(r, c) = J[r * RSP_LIMB_JOINTS + c];
    return M;
}

bool valid_limb(rsp_limb_t limb) { return (int)limb >= 0 && (int)limb < RSP_NUM_LIMBS; }

// Solve J6 qdot = twist by SVD; false when singular (relative bound).
bool solve_rates(const rsp_model_t *model, rsp_limb_t limb, const double q[RSP_LIMB_JOINTS],
                 const Vec6 &twist, Vec6 &qdot)
{
    const Eigen::JacobiSVD<Mat6> svd(link6_jacobian(model, limb, q),
                                     Eigen::ComputeFullU | Eigen::ComputeFullV);
    const auto &s = svd.singularValues(); // sorted, decreasing
    if (!(s(0) > 0.0) || s(5) < RSP_JOINT_RATES_RCOND * s(0))
        return false;
    qdot = svd.solve(twist);
    return qdot.allFinite();
}

} // namespace

extern "C" int rsp_joint_rates(const rsp_model_t *model, rsp_limb_t limb,
                               const double q[RSP_LIMB_JOINTS], const double ee_twist[6],
                               double qdot[RSP_LIMB_JOINTS])
{
    if (!model || !q || !ee_twist || !qdot || !valid_limb(limb))
        return RSP_EINVAL;
    for (int j = 0; j < RSP_LIMB_JOINTS; j++)
        qdot[j] = 0.0;
    if (!all_finite(q, RSP_LIMB_JOINTS) || !all_finite(ee_twist, 6))
        return RSP_EINVAL;
    Vec6 tw, qd;
    for (int i = 0; i < 6; i++)
        tw(i) = ee_twist[i];
    if (!solve_rates(model, limb, q, tw, qd))
        return RSP_EUNREACHABLE;
    for (int j = 0; j < 6; j++)
        qdot[j] = qd(j);
    return RSP_OK;
}

extern "C" double rsp_ee_speed_limit(const rsp_model_t *model, rsp_limb_t limb,
                                     const double q[RSP_LIMB_JOINTS], const double dir[3])
{
    if (!model || !q || !dir || !valid_limb(limb) || !all_finite(q, RSP_LIMB_JOINTS) ||
        !all_finite(dir, 3))
        return NAN;
    const double n = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
    if (!(n > 0.0) || !std::isfinite(n))
        return NAN;
    Vec6 tw = Vec6::Zero(), qd;
    for (int i = 0; i < 3; i++)
        tw(i) = dir[i] / n;
    if (!solve_rates(model, limb, q, tw, qd))
        return 0.0;
    // Joint rates are linear in the speed, so the fastest joint reaches
    // v_max at speed v_max / max|qdot| (the paper's timing rule).
    const double peak = qd.cwiseAbs().maxCoeff();
    if (!(peak > 0.0)) // cannot happen for a unit twist and a regular J6
        return 0.0;
    return model->p.v_max / peak;
}

extern "C" double rsp_limb_sigma_min(const rsp_model_t *model, rsp_limb_t limb,
                                     const double q[RSP_LIMB_JOINTS])
{
    if (!model || !q || !valid_limb(limb) || !all_finite(q, RSP_LIMB_JOINTS))
        return NAN;
    /* The smallest eigenvalue of J^T J gives sigma_min 3x faster than an SVD
     * (the smoothness check runs this at every dense sample of every path),
     * but squaring loses the small end: below 1e-4 the SVD decides, exact
     * to rounding even at a singularity. */
    const Mat6 J = link6_jacobian(model, limb, q);
    const Eigen::SelfAdjointEigenSolver<Mat6> es(J.transpose() * J, Eigen::EigenvaluesOnly);
    const double s = std::sqrt(std::max(0.0, es.eigenvalues()(0)));
    if (es.info() == Eigen::Success && s >= 1e-4)
        return s;
    const Eigen::JacobiSVD<Mat6> svd(J);
    return svd.singularValues()(5);
}
