/* Geometric IK of the 6-DOF sub-chain, all eight families (Ha & Byl sec.
 * I.B, Fig. 3; docs/model.md sec. 6).
 *
 * The link-6 pose fixes the wrist W = J7 - R6 b and the joint-6 axis y6; the
 * body fixes the shoulder S and the joint-1 axis x_A. The elbow E lies on the
 * circle where the spheres |E-S| = |E-W| = |a| meet (the paper's blue and red
 * spheres and magenta arc), E(phi) = c + rho (cos phi u + sin phi v).
 * Choice 1 (shoulder): y2 is a unit vector in span(y_A, z_A) with
 * (E-S).y2 = a_y: two solutions. Choice 2 (wrist): x4 is a unit vector in
 * span(x6, z6) with (W-E).x4 = a_x: two solutions. Choice 3 (elbow): the
 * blue and red links meet orthogonally, f(phi) = x2.y4 = 0, usually two roots
 * per (choice 1, choice 2) branch.
 *
 * Everything in f reduces to 2-D projections: h^2 k^2 f = A0 + s r1 A1 +
 * w r2 A2 + s w r1 r2 A3 with trigonometric polynomials A_i and r1, r2 the
 * square roots of the discriminants h^2 - a_y^2, k^2 - a_x^2, so one
 * evaluation of all four branches (f and df/dphi, analytic) costs ~200
 * flops, two square roots and one division (ik_branch_eval.c, four phi
 * samples per vector step with AVX2, two with AVX2's 128-bit form on Zen 1
 * or on the SSE2 baseline; identical results on all three, checked by
 * test_ik_kernel_paths).
 *
 * Root search (ik_root_search.c):
 *  - f is sampled on a uniform phi grid. The discriminants are clamped at 0
 *    so f stays continuous; a root where a branch does not exist is
 *    rejected, and where none exists f is not evaluated.
 *  - At a branch edge f behaves like g +- c sqrt(|phi - phi_edge|), so each
 *    edge is located (Newton on the smooth discriminant from the linear
 *    interpolate). In t = sqrt(|phi - phi_edge|) the two branches that meet
 *    there form one smooth curve, and the kernel reports dF/dt at the edge:
 *    a cubic model in t decides whether roots may hide between the edge and
 *    the regular sample, and only then are samples clustered quadratically
 *    towards the edge (always so for an interval with two edges or a small
 *    second discriminant). Intervals close to an edge without crossing it
 *    (a discriminant below a tenth of its scale) are sampled two or four
 *    times finer, by the distance to that edge (edge_far), when their end
 *    samples give a reason: a sign change, a zero, |f| falling into the
 *    interval from both ends, or from one end so steeply that the tangent
 *    reaches zero inside (tangent_reach; 3 of the 7 such intervals per
 *    pose; in 4 x 100 000 stress poses the finer samples of the others
 *    showed no root).
 *  - A sign change is refined by safeguarded Newton (bisection fallback)
 *    started at the root of the cubic Hermite interpolant of the bracket
 *    (where it and its inverse are monotone, the inverse's value at 0;
 *    for a bracket ending at a branch edge, Newton in t = sqrt|phi -
 *    phi_edge|, where f is smooth), stopped on a step below 1e-13 rad or
 *    once the curvature estimate puts the last step's error below 1e-15
 *    rad; all refinements of a search advance together and share vector
 *    evaluations. Without a sign change,
 *    the Hermite model (values and slopes) flags an interior minimum of |f|
 *    that may reach zero; it is minimised (golden section) to split a close
 *    root pair or accept a tangential (double) root.
 *  - Roots come in pairs along each closed branch loop, so an odd count, or
 *    a pose grazing a branch edge, triggers a search on a 4x finer grid.
 * Validated by test_ik (10 000 random poses against a multi-start numeric
 * solver, no miss) and 100 000-pose stress runs (random joints, all limbs:
 * about 2 in 100 000 originals missed, clusters of roots within one sample
 * interval at near-singular poses; 6-10 solutions per 100 000 poses missed
 * against the same search on a 5x finer grid).
 *
 * The branch kernel is bound by its loads and stores (pose constants,
 * spills; ymm split in halves), not by its arithmetic, so the order of its
 * statements matters (GCC keeps the source order on x86) and its 128-bit
 * form is the faster;
 * atan2 is bound by its latency chain (two passes, one division).
 * Measured stage costs: docs/ik.md. */
#include "rsp/rsp_ik.h"
#include "rsp/rsp_collision.h"

#include "model_internal.h"
#include "ik_newton.h"
#include "rsp_math.h"

#include "ik_branch_eval.h"

/* q2 or q5 within this of 0 or +-pi (|sin q| below it, about): the
 * solution is polished by Newton. Joints from atan2 lie in [-pi, pi], so
 * two comparisons replace a sin per joint. */
#define NEAR_SINGULAR 1e-3
static inline int near_singular(double q)
{
    const double a = fabs(q);
    return a < NEAR_SINGULAR || M_PI - a < NEAR_SINGULAR;
}

static int setup(const rsp_model_t *m, const rsp_foot_pose_t *pose, ik_setup_t *k)
{
    const rsp_model_params_t *p = &m->p;
    double R6[9], t[3];
    rsp_link6_rotation(pose->yaw, pose->pitch, pose->roll, R6);
    m3_col(k->x6, R6, 0);
    m3_col(k->y6, R6, 1);
    m3_col(k->z6, R6, 2);
    m3_vmul(t, R6, p->link_b);
    v3_sub(k->W, pose->j7, t);
    v3_copy(k->S, m->base_origin[RSP_LIMB_FR]);
    m3_col(k->xA, m->base_R[RSP_LIMB_FR], 0);
    m3_col(k->yA, m->base_R[RSP_LIMB_FR], 1);
    m3_col(k->zA, m->base_R[RSP_LIMB_FR], 2);
    k->ax = p->link_a[0];
    k->ay = p->link_a[1];
    k->ax2 = k->ax * k->ax;
    k->ell2 = k->ay * k->ay;
    k->axay = k->ax * k->ay;
    k->ax2ay = k->ax2 * k->ay;
    k->axell2 = k->ax * k->ell2;
    k->ax2ell2 = k->ax2 * k->ell2;
    const double r2 = k->ax2 + k->ell2;
    v3_sub(k->w, k->W, k->S);
    const double D2 = v3_dot(k->w, k->w), D = sqrt(D2);
    if (!(D > 1e-9) || D2 > 4.0 * r2)
        return 0;
    const double rho = sqrt(r2 - 0.25 * D2);
    double wh[3], ax[3] = {1, 0, 0}, u[3], v[3];
    v3_scale(wh, k->w, 1.0 / D);
    /* Any unit u perpendicular to w parameterises the circle; take the
     * coordinate axis least aligned with w for conditioning. */
    const double aw[3] = {fabs(wh[0]), fabs(wh[1]), fabs(wh[2])};
    ax[0] = 0;
    ax[(aw[0] <= aw[1] && aw[0] <= aw[2]) ? 0 : (aw[1] <= aw[2] ? 1 : 2)] = 1;
    v3_cross(u, wh, ax);
    v3_scale(u, u, 1.0 / v3_norm(u));
    v3_cross(v, wh, u);
    v3_axpy(k->c, k->S, 0.5, k->w);
    v3_scale(k->U, u, rho);
    v3_scale(k->V, v, rho);
    double h0[3];
    v3_scale(h0, k->w, 0.5);
    /* d = h0 + cos U + sin V; e = w - d = h0 - cos U - sin V. */
    k->P0[0] = v3_dot(h0, k->yA);
    k->P0[1] = v3_dot(h0, k->zA);
    k->P1[0] = v3_dot(k->U, k->yA);
    k->P1[1] = v3_dot(k->U, k->zA);
    k->P2[0] = v3_dot(k->V, k->yA);
    k->P2[1] = v3_dot(k->V, k->zA);
    k->Q0[0] = v3_dot(h0, k->x6);
    k->Q0[1] = v3_dot(h0, k->z6);
    k->Q1[0] = v3_dot(k->U, k->x6);
    k->Q1[1] = v3_dot(k->U, k->z6);
    k->Q2[0] = v3_dot(k->V, k->x6);
    k->Q2[1] = v3_dot(k->V, k->z6);
    k->wA[0] = v3_dot(k->w, k->yA);
    k->wA[1] = v3_dot(k->w, k->zA);
    k->w6[0] = v3_dot(k->w, k->x6);
    k->w6[1] = v3_dot(k->w, k->z6);
    k->C[0] = v3_dot(k->x6, k->yA);
    k->C[1] = v3_dot(k->x6, k->zA);
    k->C[2] = v3_dot(k->z6, k->yA);
    k->C[3] = v3_dot(k->z6, k->zA);
    k->de = 0.5 * D2 - r2;
    ik_setup_vectors(k);
    return 1;
}

int ik_setup_pose(const rsp_model_t *m, const rsp_foot_pose_t *pose, ik_setup_t *k)
{
    return setup(m, pose, k);
}

/* Family of an FR solution on branch br with elbow slope df at its root. */
static int family_of(int br, double df)
{
    const int bs = br >> 1, bw = br & 1, be = df < 0.0;
    return 1 + 4 * bs + 2 * be + bw;
}

int rsp_ik_family(const rsp_model_t *model, rsp_limb_t limb, const double q[RSP_LIMB_JOINTS])
{
    double qf[RSP_LIMB_JOINTS];
    rsp_mirror_joints(limb, q, qf); /* FR equivalent (the map is an involution) */
    rsp_limb_frames_t f;
    rsp_limb_fk(model, RSP_LIMB_FR, qf, &f);
    rsp_foot_pose_t pose;
    v3_copy(pose.j7, f.j7);
    rsp_link6_angles(f.R[5], &pose.yaw, &pose.pitch, &pose.roll);
    ik_setup_t k;
    if (!setup(model, &pose, &k))
        return 0; /* degenerate circle: no family */
    double d[3], y2[3], x4[3];
    v3_sub(d, f.elbow, k.S);
    m3_col(y2, f.R[1], 1);
    m3_col(x4, f.R[3], 0);
    const double dA0 = v3_dot(d, k.yA), dA1 = v3_dot(d, k.zA);
    double e[3];
    v3_sub(e, k.W, f.elbow);
    const double e60 = v3_dot(e, k.x6), e61 = v3_dot(e, k.z6);
    /* Branch signs: the component of y2 along perp(d_A) is +-r1, of x4 along perp(e_6) is +-r2. */
    const int bs = (-v3_dot(y2, k.yA) * dA1 + v3_dot(y2, k.zA) * dA0) < 0.0;
    const int bw = (-v3_dot(x4, k.x6) * e61 + v3_dot(x4, k.z6) * e60) < 0.0;
    double c[3];
    v3_sub(c, f.elbow, k.c);
    const double phi = atan2(v3_dot(c, k.V), v3_dot(c, k.U));
    ik_eval_t ev;
    ik_eval_at(&k, cos(phi), sin(phi), &ev);
    return family_of(2 * bs + bw, ev.df[2 * bs + bw]);
}

int rsp_within_limits(const rsp_model_t *model, const double q[RSP_LIMB_JOINTS])
{
    for (int j = 0; j < RSP_LIMB_JOINTS; j++)
        if (!(q[j] >= model->p.q_min[j] && q[j] <= model->p.q_max[j]))
            return 0;
    return 1;
}

int rsp_ik_solve_raw(const rsp_model_t *model, rsp_limb_t limb, const rsp_foot_pose_t *pose,
                     double foot_yaw, rsp_ik_result_t *out)
{
    out->count = 0;
    if (!model || !pose || (unsigned)limb >= RSP_NUM_LIMBS)
        return RSP_EINVAL;
    if (!isfinite(pose->j7[0]) || !isfinite(pose->j7[1]) || !isfinite(pose->j7[2]) ||
        !isfinite(pose->yaw) || !isfinite(pose->pitch) || !isfinite(pose->roll) ||
        isinf(foot_yaw))
        return RSP_EINVAL;
    rsp_foot_pose_t pf;
    rsp_mirror_pose(limb, pose, &pf); /* the mirror maps are involutions */
    ik_setup_t k;
    if (!setup(model, &pf, &k))
        return RSP_OK;
    ik_root_list_t rl;
    ik_find_all_roots(&k, &rl);
    const double q7 = isnan(foot_yaw) ? 0.0 : wrap_pi(pf.yaw - rsp_mirror_yaw(limb, foot_yaw));
    /* All solutions' joints at once, vectorised: qa[j n + i] is joint j of root i. */
    double ya[6 * RSP_IK_MAX_SOLUTIONS], xa[6 * RSP_IK_MAX_SOLUTIONS], qa[6 * RSP_IK_MAX_SOLUTIONS];
    ik_joint_args_n(&k, rl.n, rl.c, rl.s, rl.branch, ya, xa);
    ik_atan2_n(6 * rl.n, ya, xa, qa);
    for (int i = 0; i < rl.n; i++) {
        double qf[RSP_LIMB_JOINTS];
        for (int j = 0; j < 6; j++)
            qf[j] = qa[j * rl.n + i];
        qf[6] = q7;
        rsp_ik_solution_t *s = &out->sol[out->count++];
        rsp_mirror_joints(limb, qf, s->q);
        if (near_singular(qf[4]) || near_singular(qf[1])) {
            /* Next to the wrist (q5) or shoulder (q2) singularity the joints
             * on either side come from atan2 of arguments of size sin q5
             * (sin q2) and lose digits (7e-8 m seen at q5 = 2e-5): a few
             * Newton steps restore the 1e-9 exactness. Rare, so the median
             * time does not see it; a polish that fails or moves a joint by
             * more than 1e-4 rad is not taken. */
            double qp[RSP_LIMB_JOINTS];
            memcpy(qp, s->q, sizeof qp);
            if (ik_newton_pose(model, limb, pose, qp, 4) == 0) {
                double step = 0.0;
                for (int j = 0; j < 6; j++)
                    step = fmax(step, fabs(qp[j] - s->q[j]));
                if (step < 1e-4)
                    memcpy(s->q, qp, sizeof qp);
            }
        }
        s->family = family_of(rl.branch[i], rl.slope[i]);
        s->elbow_phi = rl.phi[i];
        s->within_limits = -1;
        s->collision_free = -1;
    }
    return RSP_OK;
}

int rsp_ik_solve(const rsp_model_t *model, rsp_limb_t limb, const rsp_foot_pose_t *pose,
                 double foot_yaw, rsp_ik_result_t *out)
{
    int rc = rsp_ik_solve_raw(model, limb, pose, foot_yaw, out);
    if (rc)
        return rc;
    for (int i = 0; i < out->count; i++) {
        rsp_ik_solution_t *s = &out->sol[i];
        s->within_limits = rsp_within_limits(model, s->q);
        s->collision_free = rsp_limb_collision_free(model, limb, s->q, 0.0);
    }
    return RSP_OK;
}
