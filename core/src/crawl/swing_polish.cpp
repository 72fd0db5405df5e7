// Ipopt-polished swing: joint-space B-spline and span durations, minimum
// time under joint-speed, limit, standoff, clearance and family constraints
// (rsp_swing_polish.h). C++17 only inside; the API is the C header.
#include "rsp/rsp_swing_polish.h"
#include "rsp/rsp_collision.h"
#include "rsp/rsp_ik.h"

#include "model_internal.h"

#include <Eigen/Dense>
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

namespace {

constexpr int NJ = RSP_LIMB_JOINTS;
constexpr double SOLE_EPS = 2e-3;       // smoothing of the lowest-sole-point kink, m
constexpr double STANDOFF_EXTRA = 1e-3; // beyond the smoothing's conservative error and the dip between nodes, m
constexpr double SIN_MIN = 0.02;
// The NLP holds the clearance at its nodes; between them a binding one dips
// below (0.3 mm past a box in test_crawl_obstacles), and the dense re-check
// would then throw the polish away: keep this much beyond the margin, m.
constexpr double CLEARANCE_EXTRA = 2e-3;
constexpr double FD_STEP = 1e-7;

// Clamped uniform cubic B-spline on [0, M]: knots 0,0,0,0,1,...,M-1,M,M,M,M.
struct Spline {
    int M = 0;
    double knot(int i) const { return std::fmin(std::fmax(i - 3, 0), M); }
    // Basis functions of degree p at u in knot span i (NURBS book A2.2).
    void basis(int i, double u, int p, double *N) const
    {
        double left[4], right[4];
        N[0] = 1.0;
        for (int j = 1; j <= p; j++) {
            left[j] = u - knot(i + 1 - j);
            right[j] = knot(i + j) - u;
            double saved = 0.0;
            for (int r = 0; r < j; r++) {
                const double den = right[r + 1] + left[j - r];
                const double tmp = den != 0.0 ? N[r] / den : 0.0;
                N[r] = saved + right[r + 1] * tmp;
                saved = left[j - r] * tmp;
            }
            N[j] = saved;
        }
    }
    // Nonzero cubic basis values and u-derivatives at u: control points s..s+3.
    void eval(double u, int *s_out, double N[4], double dN[4]) const
    {
        int s = (int)std::floor(u);
        if (s > M - 1)
            s = M - 1;
        if (s < 0)
            s = 0;
        const int i = s + 3;
        basis(i, u, 3, N);
        double N2[3];
        basis(i, u, 2, N2); // degree 2, control points s+1..s+3
        auto n2 = [&](int j) { return (j >= s + 1 && j <= s + 3) ? N2[j - s - 1] : 0.0; };
        for (int a = 0; a < 4; a++) {
            const int j = s + a;
            const double d1 = knot(j + 3) - knot(j), d2 = knot(j + 4) - knot(j + 1);
            dN[a] = (d1 > 0.0 ? 3.0 / d1 * n2(j) : 0.0) - (d2 > 0.0 ? 3.0 / d2 * n2(j + 1) : 0.0);
        }
        *s_out = s;
    }
};

struct Colloc {
    double u;
    int span, s;
    double N[4], dN[4];
    int na = 4; // control points s..s+na-1 carry the coefficients
};

// Joint axis and origin of joint k (the convention of rsp_limb_jacobian).
static void joint_axis(const rsp_limb_frames_t &f, int k, double a[3])
{
    const int c = (k & 1) ? 1 : 0;
    for (int r = 0; r < 3; r++)
        a[r] = f.R[k][3 * r + c] * ((k & 1) ? -1.0 : 1.0);
}

static void cross(const double a[3], const double b[3], double r[3])
{
    r[0] = a[1] * b[2] - a[2] * b[1];
    r[1] = a[2] * b[0] - a[0] * b[2];
    r[2] = a[0] * b[1] - a[1] * b[0];
}

// det J6 and its gradient over q1..q6 (d det = det tr(J^-1 dJ)).
static double det_j6(const rsp_model_t *m, const double q[NJ], double grad[NJ])
{
    rsp_limb_frames_t f;
    rsp_limb_fk(m, RSP_LIMB_FR, q, &f);
    double a[6][3], o[6][3], d[6][3];
    Eigen::Matrix<double, 6, 6> J;
    for (int j = 0; j < 6; j++) {
        joint_axis(f, j, a[j]);
        for (int r = 0; r < 3; r++) {
            o[j][r] = f.p[j][r];
            d[j][r] = f.j7[r] - o[j][r];
        }
        double v[3];
        cross(a[j], d[j], v);
        for (int r = 0; r < 3; r++) {
            J(r, j) = v[r];
            J(3 + r, j) = a[j][r];
        }
    }
    Eigen::PartialPivLU<Eigen::Matrix<double, 6, 6>> lu(J);
    const double det = lu.determinant();
    if (grad) {
        const Eigen::Matrix<double, 6, 6> Ji = lu.inverse();
        for (int k = 0; k < NJ; k++) {
            grad[k] = 0.0;
            if (k >= 6)
                continue; // joint 7 moves neither J7 nor the link-6 axes
            Eigen::Matrix<double, 6, 6> dJ;
            for (int j = 0; j < 6; j++) {
                double da[3] = {0, 0, 0}, dd[3], t1[3], t2[3], col[3];
                if (k <= j) {
                    cross(a[k], a[j], da);
                    cross(a[k], d[j], dd); // p - o_j rotates with joint k
                    cross(da, d[j], t1);
                    cross(a[j], dd, t2);
                } else {
                    double pk[3];
                    for (int r = 0; r < 3; r++)
                        pk[r] = f.j7[r] - o[k][r];
                    cross(a[k], pk, dd); // only the point moves
                    t1[0] = t1[1] = t1[2] = 0.0;
                    cross(a[j], dd, t2);
                }
                for (int r = 0; r < 3; r++) {
                    col[r] = t1[r] + t2[r];
                    dJ(r, j) = col[r];
                    dJ(3 + r, j) = da[r];
                }
            }
            grad[k] = det * (Ji * dJ).trace();
        }
    }
    return det;
}

// Smooth conservative lowest sole point and its gradient.
static double sole_low(const rsp_model_t *m, const double q[NJ], double grad[NJ])
{
    rsp_limb_frames_t f;
    rsp_limb_fk(m, RSP_LIMB_FR, q, &f);
    const double r = m->p.foot_radius;
    const double x7[3] = {f.R[6][0], f.R[6][3], f.R[6][6]};
    const double s = std::sqrt(std::fmax(0.0, 1.0 - x7[2] * x7[2]) + SOLE_EPS * SOLE_EPS);
    const double v = f.sole[2] - r * s + r * SOLE_EPS;
    if (grad) {
        double J[6 * NJ];
        rsp_limb_jacobian(m, RSP_LIMB_FR, q, RSP_POINT_SOLE, J);
        for (int k = 0; k < NJ; k++) {
            const double ak[3] = {J[3 * NJ + k], J[4 * NJ + k], J[5 * NJ + k]};
            const double dx7z = ak[0] * x7[1] - ak[1] * x7[0];
            grad[k] = J[2 * NJ + k] + r * x7[2] * dx7z / s;
        }
    }
    return v;
}

// The swing checks' own clearance (stance legs and boxes included).
static double clearance(const rsp_model_t *m, const double q[NJ], const rsp_swing_obstacles_t *obs)
{
    return rsp_swing_clearance(m, obs, q, nullptr);
}

class PolishNLP : public Ipopt::TNLP {
  public:
    const rsp_model_t *m;
    const rsp_swing_params_t *sp;
    const rsp_swing_obstacles_t *obs;
    Spline B;
    int C;
    double qa[NJ], qb[NJ]; // fixed end control points
    std::vector<Colloc> vel, nl; // velocity collocation (per span, both ends) and interior points
    double sgn2 = 1, sgn5 = 1, sgnd = 1, det_min = 1e-4;
    std::vector<double> x0, xbest;
    int status = -100;
    double obj = 0;
    // Wall-clock end of the solve: Ipopt's max_cpu_time counts the process's
    // CPU time, which falls behind the wall clock when the process waits for
    // a CPU, so the budget is also enforced here, once per iteration.
    std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
    bool past_deadline = false, cancelled = false;
    int (*cancel)(void *) = nullptr;
    void *cancel_ctx = nullptr;

    int n_free() const { return B.M + 1; } // P_1..P_{M+1}
    int nvar() const { return NJ * n_free() + B.M; }
    int hidx(int k) const { return NJ * n_free() + k; }
    // Control point j (0..M+2), joint i.
    double P(const double *x, int j, int i) const
    {
        if (j == 0)
            return qa[i];
        if (j == B.M + 2)
            return qb[i];
        return x[NJ * (j - 1) + i];
    }
    int pidx(int j, int i) const { return (j == 0 || j == B.M + 2) ? -1 : NJ * (j - 1) + i; }
    void qat(const double *x, const Colloc &c, double q[NJ], double dq[NJ]) const
    {
        for (int i = 0; i < NJ; i++) {
            double v = 0, d = 0;
            for (int a = 0; a < c.na; a++) {
                const double p = P(x, c.s + a, i);
                v += c.N[a] * p;
                d += c.dN[a] * p;
            }
            q[i] = v;
            if (dq)
                dq[i] = d;
        }
    }
    int n_vel_con() const { return (int)vel.size() * NJ * 2; }
    int n_nl_con() const { return (int)nl.size() * 5; }

    bool get_nlp_info(Ipopt::Index &n, Ipopt::Index &mm, Ipopt::Index &nnz, Ipopt::Index &nnzh,
                      IndexStyleEnum &style) override
    {
        n = nvar();
        mm = n_vel_con() + n_nl_con();
        nnz = 0;
        for (const Colloc &c : vel)
            for (int a = 0; a < c.na; a++)
                if (pidx(c.s + a, 0) >= 0)
                    nnz += 2 * NJ;
        nnz += (int)vel.size() * 2 * NJ; // h
        for (const Colloc &c : nl)
            for (int a = 0; a < 4; a++)
                if (pidx(c.s + a, 0) >= 0)
                    nnz += 5 * NJ;
        nnzh = 0;
        style = C_STYLE;
        return true;
    }
    bool get_bounds_info(Ipopt::Index n, Ipopt::Number *xl, Ipopt::Number *xu, Ipopt::Index mm,
                         Ipopt::Number *gl, Ipopt::Number *gu) override
    {
        for (int j = 1; j <= B.M + 1; j++)
            for (int i = 0; i < NJ; i++) {
                xl[pidx(j, i)] = m->p.q_min[i] + 1e-6;
                xu[pidx(j, i)] = m->p.q_max[i] - 1e-6;
            }
        for (int k = 0; k < B.M; k++) {
            xl[hidx(k)] = 1e-4;
            xu[hidx(k)] = 100.0;
        }
        (void)n;
        int r = 0;
        for (size_t c = 0; c < vel.size(); c++)
            for (int i = 0; i < NJ; i++) {
                gl[r] = -2e19;
                gu[r++] = 0.0; // dq/du - v h <= 0
                gl[r] = 0.0;
                gu[r++] = 2e19; // dq/du + v h >= 0
            }
        const double zg = sp->ground_z - m->p.foot_length;
        for (size_t c = 0; c < nl.size(); c++) {
            gl[r] = zg + sp->step_height + STANDOFF_EXTRA;
            gu[r++] = 2e19;
            gl[r] = sp->coll_margin + CLEARANCE_EXTRA;
            gu[r++] = 2e19;
            gl[r] = SIN_MIN;
            gu[r++] = 2e19;
            gl[r] = SIN_MIN;
            gu[r++] = 2e19;
            gl[r] = det_min;
            gu[r++] = 2e19;
        }
        (void)mm;
        return true;
    }
    bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number *x, bool, Ipopt::Number *, Ipopt::Number *,
                            Ipopt::Index, bool, Ipopt::Number *) override
    {
        if (init_x)
            for (int k = 0; k < n; k++)
                x[k] = x0[k];
        return true;
    }
    bool eval_f(Ipopt::Index, const Ipopt::Number *x, bool, Ipopt::Number &f) override
    {
        f = 0;
        for (int k = 0; k < B.M; k++)
            f += x[hidx(k)];
        return true;
    }
    bool eval_grad_f(Ipopt::Index n, const Ipopt::Number *, bool, Ipopt::Number *g) override
    {
        for (int k = 0; k < n; k++)
            g[k] = 0.0;
        for (int k = 0; k < B.M; k++)
            g[hidx(k)] = 1.0;
        return true;
    }
    bool eval_g(Ipopt::Index, const Ipopt::Number *x, bool, Ipopt::Index, Ipopt::Number *g) override
    {
        int r = 0;
        const double v = sp->v_max;
        for (const Colloc &c : vel) {
            double q[NJ], dq[NJ];
            qat(x, c, q, dq);
            const double h = x[hidx(c.span)];
            for (int i = 0; i < NJ; i++) {
                g[r++] = dq[i] - v * h;
                g[r++] = dq[i] + v * h;
            }
        }
        for (const Colloc &c : nl) {
            double q[NJ];
            qat(x, c, q, nullptr);
            g[r++] = sole_low(m, q, nullptr);
            g[r++] = clearance(m, q, obs);
            g[r++] = sgn2 * std::sin(q[1]);
            g[r++] = sgn5 * std::sin(q[4]);
            g[r++] = sgnd * det_j6(m, q, nullptr);
        }
        return true;
    }
    bool eval_jac_g(Ipopt::Index, const Ipopt::Number *x, bool, Ipopt::Index, Ipopt::Index, Ipopt::Index *iRow,
                    Ipopt::Index *jCol, Ipopt::Number *val) override
    {
        int e = 0, r = 0;
        const double v = sp->v_max;
        for (const Colloc &c : vel) {
            for (int i = 0; i < NJ; i++)
                for (int sign = 0; sign < 2; sign++, r++) {
                    for (int a = 0; a < c.na; a++) {
                        const int col = pidx(c.s + a, i);
                        if (col < 0)
                            continue;
                        if (iRow) {
                            iRow[e] = r;
                            jCol[e] = col;
                        } else {
                            val[e] = c.dN[a];
                        }
                        e++;
                    }
                    if (iRow) {
                        iRow[e] = r;
                        jCol[e] = hidx(c.span);
                    } else {
                        val[e] = sign == 0 ? -v : v;
                    }
                    e++;
                }
        }
        for (const Colloc &c : nl) {
            double gq[5][NJ];
            if (!iRow) {
                double q[NJ];
                qat(x, c, q, nullptr);
                sole_low(m, q, gq[0]);
                const double c0 = clearance(m, q, obs);
                for (int k = 0; k < NJ; k++) {
                    double qp[NJ];
                    std::memcpy(qp, q, sizeof qp);
                    qp[k] += FD_STEP;
                    gq[1][k] = (clearance(m, qp, obs) - c0) / FD_STEP;
                    gq[2][k] = gq[3][k] = 0.0;
                }
                gq[2][1] = sgn2 * std::cos(q[1]);
                gq[3][4] = sgn5 * std::cos(q[4]);
                det_j6(m, q, gq[4]);
                for (int k = 0; k < NJ; k++)
                    gq[4][k] *= sgnd;
            }
            for (int kind = 0; kind < 5; kind++, r++)
                for (int a = 0; a < 4; a++) {
                    if (pidx(c.s + a, 0) < 0)
                        continue;
                    for (int i = 0; i < NJ; i++) {
                        if (iRow) {
                            iRow[e] = r;
                            jCol[e] = pidx(c.s + a, i);
                        } else {
                            val[e] = c.N[a] * gq[kind][i];
                        }
                        e++;
                    }
                }
        }
        return true;
    }
    bool intermediate_callback(Ipopt::AlgorithmMode, Ipopt::Index, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                               Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                               Ipopt::Index, const Ipopt::IpoptData *, Ipopt::IpoptCalculatedQuantities *) override
    {
        past_deadline = std::chrono::steady_clock::now() >= deadline;
        cancelled = cancel && cancel(cancel_ctx);
        return !past_deadline && !cancelled; // false: Ipopt stops with User_Requested_Stop
    }
    void finalize_solution(Ipopt::SolverReturn st, Ipopt::Index n, const Ipopt::Number *x, const Ipopt::Number *,
                           const Ipopt::Number *, Ipopt::Index, const Ipopt::Number *, const Ipopt::Number *,
                           Ipopt::Number f, const Ipopt::IpoptData *, Ipopt::IpoptCalculatedQuantities *) override
    {
        status = (int)st;
        obj = f;
        xbest.assign(x, x + n);
    }
};

// The unpolished swing: the fallback, the start, and the free part the polish replaces.
struct PolishStart {
    std::chrono::steady_clock::time_point t_start;
    rsp_swing_report_t sr;
    const double (*sq)[NJ];
    const double *st;
    const int *spart;
    int ns, a, b; // sample count; first and last free-part sample indices (the tops of lift and lower)
};

} // namespace

struct rsp_polish_work {
    int cap = 0, n = 0;
    std::vector<double> q, t;
    std::vector<int> part;
    rsp_swing_work_t *sw = nullptr;
};

// Evaluates the unpolished swing and finds the tops of its lift and lower.
static int polish_start(const rsp_model_t *model, const rsp_swing_params_t *sp, const rsp_swing_path_t *path,
                        const double *q_hint, const rsp_swing_obstacles_t *obs, rsp_polish_work_t *w,
                        PolishStart *s, rsp_err_t *err)
{
    const int rc = rsp_swing_evaluate(model, sp, path, q_hint, obs, w->sw, &s->sr, err);
    if (rc)
        return rc;
    if (!s->sr.feasible)
        return rsp_err_set(err, RSP_EINVAL, "polish: the start path is infeasible (%s)", s->sr.reason);
    s->ns = rsp_swing_samples(w->sw, &s->sq, &s->st, &s->spart, nullptr);
    const int ns = s->ns;
    int a = 0, b = ns - 1;
    while (a < ns && s->spart[a] == 0)
        a++;
    a--; // the top of the lift is the last lift sample
    while (b > 0 && s->spart[b] == 2)
        b--;
    s->a = a;
    s->b = b;
    return RSP_OK;
}

// Keeps the unpolished swing as the result, with the reason why.
static int polish_fallback(const PolishStart &s, rsp_polish_work_t *w, rsp_polish_report_t *rep, const char *why)
{
    for (int i = 0; i < s.ns; i++) {
        std::memcpy(&w->q[(size_t)i * NJ], s.sq[i], sizeof(double) * NJ);
        w->part[i] = s.spart[i];
        w->t[i] = s.st[i];
    }
    w->n = s.ns;
    rep->polished = 0;
    rep->t_after = s.sr.t_total;
    rep->verified = s.sr;
    std::snprintf(rep->message, sizeof rep->message, "%s", why);
    rep->total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - s.t_start).count();
    return RSP_OK;
}

// Places the linear speed collocation and the interior nonlinear-constraint points.
static void polish_collocation(PolishNLP &nlp, int M, int C)
{
    /* Speed: dq/du is a quadratic B-spline with control points
     * Q_j = 3 (P_{j+1} - P_j) / (t_{j+4} - t_{j+1}), and on span k it stays in
     * the convex hull of Q_k, Q_{k+1}, Q_{k+2}; bounding those by v_max h_k
     * bounds |dq/dt| everywhere, not only at sample points (linear). */
    for (int k = 0; k < M; k++)
        for (int j = k; j <= k + 2; j++) {
            Colloc cc;
            cc.u = k;
            cc.span = k;
            cc.s = j;
            cc.na = 2;
            const double c = 3.0 / (nlp.B.knot(j + 4) - nlp.B.knot(j + 1));
            cc.dN[0] = -c;
            cc.dN[1] = c;
            cc.dN[2] = cc.dN[3] = 0.0;
            cc.N[0] = cc.N[1] = cc.N[2] = cc.N[3] = 0.0;
            nlp.vel.push_back(cc);
        }
    for (int j = 1; j < M * C; j++) {
        Colloc cc;
        cc.u = (double)j / C;
        cc.span = std::min((int)std::floor(cc.u), M - 1);
        nlp.B.eval(cc.u, &cc.s, cc.N, cc.dN);
        nlp.nl.push_back(cc);
    }
}

// Least-squares start: u proportional to the unpolished free-part time.
static void polish_fit_start(PolishNLP &nlp, const rsp_model_t *model, const PolishStart &s, int M)
{
    const int a = s.a, b = s.b;
    const double(*sq)[NJ] = s.sq;
    const double T0 = s.st[b] - s.st[a];
    const int nf = nlp.n_free();
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(nf, nf), R = Eigen::MatrixXd::Zero(nf, NJ);
    for (int i = a; i <= b; i++) {
        const double u = M * (s.st[i] - s.st[a]) / T0;
        int span;
        double N[4], dN[4];
        nlp.B.eval(u, &span, N, dN);
        double rhs[NJ];
        for (int k = 0; k < NJ; k++)
            rhs[k] = sq[i][k];
        for (int x = 0; x < 4; x++) {
            const int jx = span + x;
            if (jx == 0 || jx == M + 2) { // fixed: move to the right-hand side
                for (int k = 0; k < NJ; k++)
                    rhs[k] -= N[x] * (jx == 0 ? nlp.qa[k] : nlp.qb[k]);
            }
        }
        for (int x = 0; x < 4; x++) {
            const int jx = span + x;
            if (jx == 0 || jx == M + 2)
                continue;
            for (int y = 0; y < 4; y++) {
                const int jy = span + y;
                if (jy == 0 || jy == M + 2)
                    continue;
                A(jx - 1, jy - 1) += N[x] * N[y];
            }
            for (int k = 0; k < NJ; k++)
                R(jx - 1, k) += N[x] * rhs[k];
        }
    }
    A.diagonal().array() += 1e-9; // spans without samples stay well-posed
    const Eigen::MatrixXd Pfit = A.ldlt().solve(R);
    nlp.x0.assign(nlp.nvar(), 0.0);
    for (int j = 0; j < nf; j++)
        for (int k = 0; k < NJ; k++)
            nlp.x0[NJ * j + k] =
                std::fmin(std::fmax(Pfit(j, k), model->p.q_min[k] + 2e-6), model->p.q_max[k] - 2e-6);
    for (int k = 0; k < M; k++)
        nlp.x0[nlp.hidx(k)] = T0 / M;
}

// Family signs and the det bound from the start.
static void polish_family_signs(PolishNLP &nlp, const rsp_model_t *model, const PolishStart &s)
{
    double q[NJ];
    double dmin = INFINITY;
    nlp.qat(nlp.x0.data(), nlp.nl[nlp.nl.size() / 2], q, nullptr);
    nlp.sgn2 = std::sin(q[1]) >= 0 ? 1.0 : -1.0;
    nlp.sgn5 = std::sin(q[4]) >= 0 ? 1.0 : -1.0;
    nlp.sgnd = det_j6(model, q, nullptr) >= 0 ? 1.0 : -1.0;
    for (int i = s.a; i <= s.b; i++)
        dmin = std::fmin(dmin, std::fabs(det_j6(model, s.sq[i], nullptr)));
    nlp.det_min = std::fmax(1e-6, std::fmin(1e-4, 0.5 * dmin));
}

// Runs Ipopt on the NLP and records its statistics; false when Ipopt does not initialise.
static bool polish_solve(const Ipopt::SmartPtr<PolishNLP> &nlp, const rsp_polish_params_t *pp,
                         rsp_polish_report_t *rep, Ipopt::ApplicationReturnStatus *status_out)
{
    using clk = std::chrono::steady_clock;
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    app->Options()->SetIntegerValue("print_level", 0);
    app->Options()->SetStringValue("sb", "yes");
    app->Options()->SetIntegerValue("max_iter", pp->max_iter);
    app->Options()->SetNumericValue("max_cpu_time", pp->max_cpu_time);
    app->Options()->SetNumericValue("tol", pp->tol);
    app->Options()->SetNumericValue("acceptable_tol", 1e-4);
    app->Options()->SetStringValue("mu_strategy", "adaptive");
    app->Options()->SetStringValue("hessian_approximation", "limited-memory");
    app->Options()->SetStringValue("linear_solver", "mumps");
    const auto t_solve = clk::now();
    nlp->deadline = t_solve + std::chrono::duration_cast<clk::duration>(std::chrono::duration<double>(pp->max_cpu_time));
    nlp->cancel = pp->cancel;
    nlp->cancel_ctx = pp->cancel_ctx;
    Ipopt::ApplicationReturnStatus status = app->Initialize();
    if (status != Ipopt::Solve_Succeeded)
        return false;
    status = app->OptimizeTNLP(nlp);
    rep->solve_seconds = std::chrono::duration<double>(clk::now() - t_solve).count();
    rep->ipopt_status = (int)status;
    if (Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics(); Ipopt::IsValid(stats))
        rep->iterations = stats->IterationCount();
    rep->nlp_objective = nlp->obj;
    *status_out = status;
    return true;
}

// Dense samples of the polished free part, refined until its saturation time
// converges; lift and lower kept.
static int polish_dense_samples(const PolishNLP &nlp, const PolishStart &s, const rsp_swing_params_t *sp, int M,
                                rsp_polish_work_t *w, rsp_err_t *err)
{
    const int a = s.a, b = s.b, ns = s.ns;
    const int nlift = a + 1, nlower = ns - 1 - b;
    double t_prev = -1.0;
    int per = 8, n_total = 0;
    for (int level = 0; level < 10; level++, per *= 2) {
        const int nfree = M * per;
        n_total = nlift + nfree + nlower;
        if (n_total > w->cap)
            return rsp_err_set(err, RSP_ERANGE, "polish: more than %d samples needed", w->cap);
        int k = 0;
        for (int i = 0; i <= a; i++, k++) {
            std::memcpy(&w->q[(size_t)k * NJ], s.sq[i], sizeof(double) * NJ);
            w->part[k] = 0;
        }
        for (int i = 1; i <= nfree; i++, k++) {
            Colloc cc;
            cc.u = (double)i * M / nfree;
            nlp.B.eval(cc.u, &cc.s, cc.N, cc.dN);
            nlp.qat(nlp.xbest.data(), cc, &w->q[(size_t)k * NJ], nullptr);
            w->part[k] = 1;
        }
        for (int i = b + 1; i < ns; i++, k++) {
            std::memcpy(&w->q[(size_t)k * NJ], s.sq[i], sizeof(double) * NJ);
            w->part[k] = 2;
        }
        double t = 0.0;
        for (int i = 1; i < k; i++) {
            double dq = 0.0;
            for (int j = 0; j < NJ; j++)
                dq = std::fmax(dq, std::fabs(w->q[(size_t)i * NJ + j] - w->q[(size_t)(i - 1) * NJ + j]));
            t += dq / sp->v_max;
        }
        if (t_prev >= 0.0 && std::fabs(t - t_prev) <= sp->time_rel_tol * t)
            break;
        t_prev = t;
    }
    w->n = n_total;
    return RSP_OK;
}

// Independent re-verification, time by the saturation rule; the polish is kept only if it passes and is faster.
static int polish_verify(const rsp_model_t *model, const rsp_swing_params_t *sp, const rsp_swing_obstacles_t *obs,
                         const PolishStart &s, rsp_polish_work_t *w, rsp_polish_report_t *rep, rsp_err_t *err)
{
    rsp_swing_report_t vr;
    const int rc =
        rsp_swing_verify_samples(model, sp, obs, w->n, reinterpret_cast<const double(*)[NJ]>(w->q.data()),
                                 w->part.data(), w->t.data(), &vr, err);
    if (rc)
        return rc;
    if (!vr.feasible) {
        char why[200];
        std::snprintf(why, sizeof why, "polished swing failed the dense re-check (%.120s); unpolished kept", vr.reason);
        return polish_fallback(s, w, rep, why);
    }
    if (!(vr.t_total < s.sr.t_total)) {
        char why[200];
        std::snprintf(why, sizeof why, "polished swing not faster (%.4f s vs %.4f s); unpolished kept", vr.t_total,
                      s.sr.t_total);
        return polish_fallback(s, w, rep, why);
    }
    rep->polished = 1;
    rep->t_after = vr.t_total;
    rep->verified = vr;
    std::snprintf(rep->message, sizeof rep->message, "polished");
    rep->total_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - s.t_start).count();
    return RSP_OK;
}

extern "C" {

void rsp_polish_params_default(rsp_polish_params_t *p)
{
    if (!p)
        return;
    p->spans = 10;
    p->colloc = 2;
    p->max_iter = 300;
    p->max_cpu_time = 1.0;
    p->tol = 1e-6;
    p->cancel = nullptr;
    p->cancel_ctx = nullptr;
}

int rsp_polish_work_create(int capacity, rsp_polish_work_t **out, rsp_err_t *err)
{
    if (!out || capacity < 64 || capacity > (1 << 22))
        return rsp_err_set(err, RSP_EINVAL, "polish work: capacity %d outside 64..4194304", capacity);
    *out = nullptr;
    rsp_polish_work_t *w = new (std::nothrow) rsp_polish_work_t;
    if (!w)
        return rsp_err_set(err, RSP_ENOMEM, "polish work: out of memory");
    try {
        w->q.resize((size_t)capacity * NJ);
        w->t.resize((size_t)capacity);
        w->part.resize((size_t)capacity);
    } catch (...) {
        delete w;
        return rsp_err_set(err, RSP_ENOMEM, "polish work: out of memory");
    }
    w->cap = capacity;
    const int rc = rsp_swing_work_create(capacity, &w->sw, err);
    if (rc) {
        delete w;
        return rc;
    }
    *out = w;
    return RSP_OK;
}

void rsp_polish_work_destroy(rsp_polish_work_t *w)
{
    if (!w)
        return;
    rsp_swing_work_destroy(w->sw);
    delete w;
}

int rsp_polish_samples(const rsp_polish_work_t *w, const double (**q)[RSP_LIMB_JOINTS], const int **part,
                       const double **t)
{
    if (!w)
        return 0;
    if (q)
        *q = reinterpret_cast<const double(*)[RSP_LIMB_JOINTS]>(w->q.data());
    if (part)
        *part = w->part.data();
    if (t)
        *t = w->t.data();
    return w->n;
}

static int check_params(const rsp_polish_params_t *p, rsp_err_t *err)
{
    if (p->spans < 2 || p->spans > 64 || p->colloc < 1 || p->colloc > 32)
        return rsp_err_set(err, RSP_EINVAL, "polish: spans %d (2..64) or colloc %d (1..32) out of range", p->spans,
                           p->colloc);
    if (p->max_iter < 1 || p->max_iter > 100000 || !(p->max_cpu_time > 0.0 && p->max_cpu_time <= 3600.0) ||
        !(p->tol > 0.0 && p->tol < 1.0))
        return rsp_err_set(err, RSP_EINVAL, "polish: max_iter %d, max_cpu_time %g or tol %g out of range",
                           p->max_iter, p->max_cpu_time, p->tol);
    return RSP_OK;
}

int rsp_swing_polish(const rsp_model_t *model, const rsp_swing_params_t *sp, const rsp_swing_path_t *path,
                     const double *q_hint, const rsp_swing_obstacles_t *obs, const rsp_polish_params_t *pp,
                     rsp_polish_work_t *w, rsp_polish_report_t *rep, rsp_err_t *err)
{
    PolishStart s;
    s.t_start = std::chrono::steady_clock::now();
    if (!model || !sp || !path || !pp || !w || !rep)
        return rsp_err_set(err, RSP_EINVAL, "polish: NULL argument");
    *rep = rsp_polish_report_t{};
    w->n = 0;
    int rc = check_params(pp, err);
    if (rc)
        return rc;
    // 1. The unpolished swing: the fallback and the start.
    rc = polish_start(model, sp, path, q_hint, obs, w, &s, err);
    if (rc)
        return rc;
    rep->t_before = s.sr.t_total;
    // 2. The NLP.
    Ipopt::SmartPtr<PolishNLP> nlp = new PolishNLP();
    nlp->m = model;
    nlp->sp = sp;
    nlp->obs = obs;
    nlp->B.M = pp->spans;
    nlp->C = pp->colloc;
    const int M = pp->spans, C = pp->colloc;
    std::memcpy(nlp->qa, s.sq[s.a], sizeof nlp->qa);
    std::memcpy(nlp->qb, s.sq[s.b], sizeof nlp->qb);
    polish_collocation(*nlp, M, C);
    polish_fit_start(*nlp, model, s, M);
    polish_family_signs(*nlp, model, s);
    rep->variables = nlp->nvar();
    rep->constraints = nlp->n_vel_con() + nlp->n_nl_con();
    Ipopt::ApplicationReturnStatus status;
    if (!polish_solve(nlp, pp, rep, &status))
        return polish_fallback(s, w, rep, "Ipopt did not initialise");
    if (status != Ipopt::Solve_Succeeded && status != Ipopt::Solved_To_Acceptable_Level) {
        char why[200];
        if (nlp->cancelled)
            std::snprintf(why, sizeof why, "polish cancelled after %d iterations; unpolished swing kept",
                          rep->iterations);
        else if (nlp->past_deadline || status == Ipopt::Maximum_CpuTime_Exceeded)
            std::snprintf(why, sizeof why,
                          "polish budget of %.3g s used up after %d iterations (Ipopt status %d); unpolished swing kept",
                          pp->max_cpu_time, rep->iterations, (int)status);
        else
            std::snprintf(why, sizeof why, "Ipopt returned status %d after %d iterations; unpolished swing kept",
                          (int)status, rep->iterations);
        return polish_fallback(s, w, rep, why);
    }
    // 3. Dense samples of the polished free part; lift and lower kept.
    rc = polish_dense_samples(*nlp, s, sp, M, w, err);
    if (rc)
        return rc;
    // 4. Independent re-verification, time by the saturation rule.
    return polish_verify(model, sp, obs, s, w, rep, err);
}

} // extern "C"
