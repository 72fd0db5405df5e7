// ZMP preview control: Riccati solution, gains and the control step
// (rsp_preview.h; Kajita et al. 2003, Katayama et al. 1985).
#include "rsp/rsp_preview.h"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include <chrono>
#include <cmath>
#include <new>
#include <vector>

namespace {
using Mat4 = Eigen::Matrix<double, 4, 4>;
using Vec4 = Eigen::Matrix<double, 4, 1>;

/* The preview servo's augmented system: the integrated ZMP error and the
 * cart-table state (x, xd, xdd), with the error weight Qe and jerk weight R. */
struct Augmented {
    Mat4 At;
    Vec4 Bt;
    Mat4 Qt;
    double R;
};
} // namespace

struct rsp_preview {
    rsp_preview_params_t p;
    int N = 0;
    double A[9], B[3], C[3];
    double gi = 0, gx[3] = {0, 0, 0};
    std::vector<double> gp; // Gp(1..N)
    rsp_preview_info_t info{};
};

extern "C" {

void rsp_preview_params_default(rsp_preview_params_t *p)
{
    if (!p)
        return;
    p->z_c = 0.5475;
    p->g = 9.81;
    p->dt = 0.005;
    p->q_e = 1.0;
    p->r = 1e-6;
    p->horizon = 1.6;
}

static int check(const rsp_preview_params_t *p, rsp_err_t *err)
{
    if (!(p->z_c > 0.01 && p->z_c <= 10.0))
        return rsp_err_set(err, RSP_EINVAL, "preview: z_c %g outside (0.01, 10] m", p->z_c);
    if (!(p->g > 0.1 && p->g <= 100.0))
        return rsp_err_set(err, RSP_EINVAL, "preview: g %g outside (0.1, 100] m/s^2", p->g);
    if (!(p->dt >= 1e-4 && p->dt <= 0.1))
        return rsp_err_set(err, RSP_EINVAL, "preview: dt %g outside [1e-4, 0.1] s", p->dt);
    if (!(p->q_e > 0.0 && p->q_e <= 1e12) || !(p->r > 0.0 && p->r <= 1e12))
        return rsp_err_set(err, RSP_EINVAL, "preview: weights Qe %g and R %g must be positive and finite", p->q_e,
                           p->r);
    if (!(p->horizon > 0.0 && p->horizon <= 20.0))
        return rsp_err_set(err, RSP_EINVAL, "preview: horizon %g outside (0, 20] s", p->horizon);
    const double n = p->horizon / p->dt;
    if (n < 1.0 || n > 200000.0)
        return rsp_err_set(err, RSP_EINVAL, "preview: horizon / dt = %.0f samples outside 1..200000", n);
    return RSP_OK;
}

/* DARE residual, max abs entry relative to max |P|, evaluated in long
 * double: the terms are ~10x larger than P and cancel, so a double
 * evaluation alone would report its own rounding. */
static double residual(const Mat4 &At, const Vec4 &Bt, const Mat4 &Qt, double R, const Mat4 &P)
{
    using MatL = Eigen::Matrix<long double, 4, 4>;
    using VecL = Eigen::Matrix<long double, 4, 1>;
    const MatL A = At.cast<long double>(), Pl = P.cast<long double>(), Q = Qt.cast<long double>();
    const VecL B = Bt.cast<long double>();
    const long double S = (long double)R + B.dot(Pl * B);
    const VecL K = (B.transpose() * Pl * A).transpose() / S;
    const MatL res = A.transpose() * Pl * A - (A.transpose() * Pl * B) * K.transpose() + Q - Pl;
    return (double)(res.cwiseAbs().maxCoeff() / std::fmax((long double)P.cwiseAbs().maxCoeff(), 1e-300L));
}

/* The cart-table model at dt: x_{k+1} = A x_k + B u_k, p_k = C x_k, and the
 * preview length N. */
static void cart_table_model(rsp_preview *pc, const rsp_preview_params_t *params)
{
    const double dt = params->dt, zc = params->z_c, g = params->g;
    pc->N = (int)std::lround(params->horizon / dt);
    const double A[9] = {1, dt, dt * dt / 2, 0, 1, dt, 0, 0, 1};
    const double B[3] = {dt * dt * dt / 6, dt * dt / 2, dt};
    const double C[3] = {1, 0, -zc / g};
    for (int i = 0; i < 9; i++)
        pc->A[i] = A[i];
    for (int i = 0; i < 3; i++) {
        pc->B[i] = B[i];
        pc->C[i] = C[i];
    }
}

/* The augmented system of the cart-table model in pc. */
static Augmented augmented_system(const rsp_preview *pc, const rsp_preview_params_t *params)
{
    const double *A = pc->A, *B = pc->B, *C = pc->C;
    Eigen::Matrix3d Am;
    Am << A[0], A[1], A[2], A[3], A[4], A[5], A[6], A[7], A[8];
    const Eigen::Vector3d Bm(B[0], B[1], B[2]);
    const Eigen::RowVector3d Cm(C[0], C[1], C[2]);
    Augmented s;
    s.At = Mat4::Zero();
    s.At(0, 0) = 1.0;
    s.At.block<1, 3>(0, 1) = Cm * Am;
    s.At.block<3, 3>(1, 1) = Am;
    s.Bt(0) = Cm.dot(Bm);
    s.Bt.tail<3>() = Bm;
    s.Qt = Mat4::Zero();
    s.Qt(0, 0) = params->q_e;
    s.R = params->r;
    return s;
}

/* The DARE's solution P by structure-preserving doubling: A_k, G_k, H_k ->
 * H_k converges to P. In long double: the DARE of this system is
 * ill-conditioned (P ~ 1e5 from a tiny R), and double precision stalls near
 * 1e-9 relative. *it: the doubling steps. Returns whether it converged. */
static bool riccati_doubling(const Augmented &s, Mat4 &P, int *it)
{
    using MatL = Eigen::Matrix<long double, 4, 4>;
    const MatL AtL = s.At.cast<long double>(), QtL = s.Qt.cast<long double>();
    const Eigen::Matrix<long double, 4, 1> BtL = s.Bt.cast<long double>();
    MatL Ak = AtL, Gk = BtL * BtL.transpose() / (long double)s.R, Hk = QtL;
    bool conv = false;
    for (*it = 0; *it < 60; (*it)++) {
        const MatL W = (MatL::Identity() + Gk * Hk).inverse();
        const MatL An = Ak * W * Ak;
        const MatL Gn = Gk + Ak * W * Gk * Ak.transpose();
        const MatL Hn = Hk + Ak.transpose() * Hk * W * Ak;
        const long double ch = (Hn - Hk).cwiseAbs().maxCoeff() / std::fmax(Hn.cwiseAbs().maxCoeff(), 1e-300L);
        Ak = An;
        Gk = 0.5L * (Gn + Gn.transpose());
        Hk = 0.5L * (Hn + Hn.transpose());
        if (!Hk.allFinite())
            break;
        if (ch < 1e-17L) {
            conv = true;
            (*it)++;
            break;
        }
    }
    P = Hk.cast<double>();
    return conv;
}

/* The preview gains Gp(1..N) along the closed loop Ac (S = R + Bt' P Bt). */
static int preview_gains(rsp_preview *pc, const Augmented &s, const Mat4 &P, const Mat4 &Ac, double S,
                         rsp_err_t *err)
{
    const Vec4 It(1, 0, 0, 0);
    try {
        pc->gp.resize((size_t)pc->N);
    } catch (...) {
        return rsp_err_set(err, RSP_ENOMEM, "preview: out of memory for %d gains", pc->N);
    }
    Vec4 X = -Ac.transpose() * P * It;
    pc->gp[0] = -pc->gi;
    for (int j = 2; j <= pc->N; j++) {
        pc->gp[(size_t)j - 1] = s.Bt.dot(X) / S;
        X = Ac.transpose() * X;
    }
    return RSP_OK;
}

int rsp_preview_create(const rsp_preview_params_t *params, rsp_preview_t **out, rsp_err_t *err)
{
    const auto t0 = std::chrono::steady_clock::now();
    if (!params || !out)
        return rsp_err_set(err, RSP_EINVAL, "preview: NULL argument");
    *out = nullptr;
    int rc = check(params, err);
    if (rc)
        return rc;
    rsp_preview *pc = new (std::nothrow) rsp_preview;
    if (!pc)
        return rsp_err_set(err, RSP_ENOMEM, "preview: out of memory");
    pc->p = *params;
    cart_table_model(pc, params);
    const Augmented s = augmented_system(pc, params);
    Mat4 P;
    int it = 0;
    const bool conv = riccati_doubling(s, P, &it);
    pc->info.riccati_iterations = it;
    pc->info.riccati_residual = residual(s.At, s.Bt, s.Qt, s.R, P);
    if (!conv || !(pc->info.riccati_residual < 1e-9)) {
        const double r = pc->info.riccati_residual;
        delete pc;
        return rsp_err_set(err, RSP_ENOCONVERGE, "preview: the Riccati iteration did not converge (residual %g)", r);
    }
    /* The state feedback [Gi Gx] and its closed loop. */
    const double S = s.R + s.Bt.dot(P * s.Bt);
    const Vec4 K = (s.Bt.transpose() * P * s.At).transpose() / S; /* [Gi Gx] */
    pc->gi = K(0);
    for (int i = 0; i < 3; i++)
        pc->gx[i] = K(1 + i);
    const Mat4 Ac = s.At - s.Bt * K.transpose();
    if ((rc = preview_gains(pc, s, P, Ac, S, err))) {
        delete pc;
        return rc;
    }
    Eigen::EigenSolver<Mat4> es(Ac, false);
    double mx = 0.0;
    for (int i = 0; i < 4; i++)
        mx = std::fmax(mx, std::abs(es.eigenvalues()(i)));
    pc->info.max_pole_abs = mx;
    pc->info.n_preview = pc->N;
    pc->info.gi = pc->gi;
    for (int i = 0; i < 3; i++)
        pc->info.gx[i] = pc->gx[i];
    pc->info.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    *out = pc;
    return RSP_OK;
}

void rsp_preview_destroy(rsp_preview_t *pc) { delete pc; }

void rsp_preview_get_info(const rsp_preview_t *pc, rsp_preview_info_t *info)
{
    if (pc && info)
        *info = pc->info;
}

const double *rsp_preview_gains(const rsp_preview_t *pc) { return pc ? pc->gp.data() : nullptr; }

void rsp_preview_model(const rsp_preview_t *pc, double A[9], double B[3], double C[3])
{
    for (int i = 0; pc && i < 9; i++)
        A[i] = pc->A[i];
    for (int i = 0; pc && i < 3; i++) {
        B[i] = pc->B[i];
        C[i] = pc->C[i];
    }
}

void rsp_preview_reset(const rsp_preview_t *pc, rsp_preview_state_t *s, double x0, const double *ref)
{
    if (!pc || !s)
        return;
    s->x[0] = x0;
    s->x[1] = s->x[2] = 0.0;
    s->e_sum = 0.0;
    /* u(k) - u(-1) = -Gi sum e - Gx (x(k) - x(-1)) - sum_j Gp(j) (p_ref(k+j) - p_ref(j-1)). */
    double c = pc->gx[0] * x0;
    for (int j = 1; j <= pc->N; j++)
        c += pc->gp[(size_t)j - 1] * (ref ? ref[j - 1] : x0);
    s->u0 = c;
}

double rsp_preview_step(const rsp_preview_t *pc, rsp_preview_state_t *s, const double *ref, double *zmp)
{
    const double p = pc->C[0] * s->x[0] + pc->C[1] * s->x[1] + pc->C[2] * s->x[2];
    if (zmp)
        *zmp = p;
    s->e_sum += p - ref[0];
    double u = s->u0 - pc->gi * s->e_sum - (pc->gx[0] * s->x[0] + pc->gx[1] * s->x[1] + pc->gx[2] * s->x[2]);
    const double *gp = pc->gp.data();
    for (int j = 1; j <= pc->N; j++)
        u -= gp[j - 1] * ref[j];
    const double x0 = s->x[0], x1 = s->x[1], x2 = s->x[2];
    s->x[0] = pc->A[0] * x0 + pc->A[1] * x1 + pc->A[2] * x2 + pc->B[0] * u;
    s->x[1] = pc->A[3] * x0 + pc->A[4] * x1 + pc->A[5] * x2 + pc->B[1] * u;
    s->x[2] = pc->A[6] * x0 + pc->A[7] * x1 + pc->A[8] * x2 + pc->B[2] * u;
    return u;
}

} // extern "C"
