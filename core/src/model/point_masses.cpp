// Six equivalent point masses per rigid body (Ha & Byl sec. II.B, eq. (2):
// 33 bodies x 6 = 198 point masses). Construction of docs/model.md sec. 3:
// diagonalise the centroidal inertia (principal moments I_k, axes e_k) and
// put m/6 at c +- a_k e_k with a_k^2 = 3 (I_sum - 2 I_k) / (2 m). Each pair
// adds (m/3) a_k^2 to the two moments about the other axes, which gives
// exactly I_k back; the pairs are symmetric about c, so mass and COM hold.
#include <Eigen/Eigenvalues>

#include <cmath>

extern "C" {
#include "model_internal.h"
}

static Eigen::Matrix3d to_eigen(const double I[9])
{
    Eigen::Matrix3d M;
    M << I[0], I[1], I[2], I[3], I[4], I[5], I[6], I[7], I[8];
    return M;
}

extern "C" int rsp_inertia_check(const double I[9], double *min_eig, double *min_slack)
{
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(to_eigen(I));
    if (es.info() != Eigen::Success)
        return RSP_ENOCONVERGE;
    const Eigen::Vector3d ev = es.eigenvalues();
    *min_eig = ev.minCoeff();
    const double sum = ev.sum();
    // Triangle inequality I_j + I_k >= I_i for every i.
    *min_slack = (sum - 2.0 * ev.array()).minCoeff();
    return RSP_OK;
}

extern "C" int rsp_point_masses_from_inertia(const rsp_body_inertia_t *b, double mass[6],
                                             double pos[6][3])
{
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(to_eigen(b->inertia));
    if (es.info() != Eigen::Success || !(b->mass > 0.0))
        return RSP_EINVAL;
    const Eigen::Vector3d ev = es.eigenvalues();
    const Eigen::Matrix3d E = es.eigenvectors();
    const double sum = ev.sum();
    for (int k = 0; k < 3; k++) {
        double a2 = 3.0 * (sum - 2.0 * ev(k)) / (2.0 * b->mass);
        if (a2 < 0.0) {
            if (a2 < -1e-15 * sum)
                return RSP_EINVAL; // violates the triangle inequality
            a2 = 0.0;             // flat body within rounding
        }
        const double a = std::sqrt(a2);
        for (int s = 0; s < 2; s++) {
            const int i = 2 * k + s;
            const double sg = s ? -1.0 : 1.0;
            mass[i] = b->mass / 6.0;
            for (int d = 0; d < 3; d++)
                pos[i][d] = b->com[d] + sg * a * E(d, k);
        }
    }
    return RSP_OK;
}
