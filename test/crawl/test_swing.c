/* Swing path: spline, path IK tracking, the saturation timing rule, its
 * convergence, and every feasibility check (rsp_swing.h). */
#include "rsp/rsp_ik.h"
#include "rsp/rsp_ik_track.h"
#include "rsp/rsp_swing.h"
#include "rsp_test.h"
#include "support/default_model.h"

#include <string.h>

/* A feasible family-3 swing found by a coarse scan: 0.72 m forward, bulging
 * outward in y (the shape of the paper's Fig. 9). */
static void good_path(const rsp_swing_params_t *p, rsp_swing_path_t *path)
{
    memset(path, 0, sizeof *path);
    const double z = p->ground_z + p->step_height;
    const double ya = -10.0 * M_PI / 180.0, yb = 50.0 * M_PI / 180.0;
    const double w[3][5] = {{0.05, -0.45, z, ya, 0.0},
                            {0.41, -0.65, z + 0.04, 0.5 * (ya + yb), 0.0},
                            {0.77, -0.45, z, yb, 0.0}};
    path->n = 3;
    memcpy(path->w, w, sizeof w);
    path->foot_yaw = 0.5 * (ya + yb);
}

int main(void)
{
    rsp_model_t *m = test_default_model();
    CHECK(m != NULL);
    if (!m)
        return rsp_test_finish("test_swing");
    rsp_err_t err;
    rsp_swing_params_t p;
    rsp_swing_params_default(&p);
    p.family = 3;
    rsp_swing_work_t *w = NULL;
    CHECK_EQ_INT(rsp_swing_work_create(8192, &w, &err), 0);

    /* 1. Spline: interpolates the knots, C1 at interior knots, and never
     * leaves the range of two neighbouring knots (shape preserving). */
    rsp_swing_path_t path;
    good_path(&p, &path);
    path.n = 5;
    const double extra[2][5] = {{0.9, -0.4, -0.5, 1.0, 0.1}, {1.2, -0.3, -0.6, 0.5, 0.0}};
    memcpy(path.w[3], extra, sizeof extra);
    rsp_swing_spline_t sp;
    CHECK_EQ_INT(rsp_swing_spline_init(&sp, &path), 0);
    for (int i = 0; i < path.n; i++) {
        double y[5];
        rsp_swing_spline_eval(&sp, i, y, NULL);
        for (int d = 0; d < 5; d++)
            CHECK_NEAR(y[d], path.w[i][d], 1e-14);
    }
    for (int i = 1; i < path.n - 1; i++) {
        double a[5], b[5], da[5], db[5];
        rsp_swing_spline_eval(&sp, i - 1e-9, a, da);
        rsp_swing_spline_eval(&sp, i + 1e-9, b, db);
        for (int d = 0; d < 5; d++)
            CHECK_NEAR(da[d], db[d], 1e-7);
    }
    {
        int within = 1;
        for (int i = 0; i < path.n - 1; i++)
            for (int j = 1; j < 50; j++) {
                double y[5];
                rsp_swing_spline_eval(&sp, i + j / 50.0, y, NULL);
                for (int d = 0; d < 5; d++) {
                    const double lo = fmin(path.w[i][d], path.w[i + 1][d]),
                                 hi = fmax(path.w[i][d], path.w[i + 1][d]);
                    within &= y[d] >= lo - 1e-12 && y[d] <= hi + 1e-12;
                }
            }
        CHECK(within);
    }
    { /* derivative against a central difference */
        double a[5], b[5], d[5], y[5];
        rsp_swing_spline_eval(&sp, 1.3 - 1e-6, a, NULL);
        rsp_swing_spline_eval(&sp, 1.3 + 1e-6, b, NULL);
        rsp_swing_spline_eval(&sp, 1.3, y, d);
        for (int k = 0; k < 5; k++)
            CHECK_NEAR(d[k], (b[k] - a[k]) / 2e-6, 1e-6);
    }
    path.n = 1;
    CHECK_EQ_INT(rsp_swing_spline_init(&sp, &path), RSP_EINVAL);

    /* 2. Path IK tracking: stays in the family, follows the seed, exact. */
    {
        const rsp_foot_pose_t a = {{0.40, -0.50, -0.62}, 0.2, 0.0, 0.0};
        rsp_ik_result_t r;
        CHECK_EQ_INT(rsp_ik_solve_raw(m, RSP_LIMB_FR, &a, NAN, &r), 0);
        int got = 0;
        for (int i = 0; i < r.count; i++) {
            if (r.sol[i].family != 3)
                continue;
            double q[7];
            const rsp_foot_pose_t b = {{0.41, -0.505, -0.618}, 0.22, 0.01, 0.0};
            CHECK_EQ_INT(rsp_ik_track(m, RSP_LIMB_FR, &b, 3, r.sol[i].q, NAN, q), 0);
            CHECK_EQ_INT(rsp_ik_family(m, RSP_LIMB_FR, q), 3);
            rsp_foot_pose_t fp;
            rsp_limb_fk_pose(m, RSP_LIMB_FR, q, &fp, NULL);
            CHECK_NEAR(fp.j7[0], 0.41, 1e-9);
            CHECK_NEAR(fp.yaw, 0.22, 1e-9);
            CHECK_NEAR(fp.pitch, 0.01, 1e-9);
            double dq = 0;
            for (int j = 0; j < 6; j++)
                dq = fmax(dq, fabs(q[j] - r.sol[i].q[j]));
            CHECK(dq < 0.2);
            got = 1;
        }
        CHECK(got);
        double q[7];
        const rsp_foot_pose_t far = {{3.0, 0.0, 0.0}, 0.0, 0.0, 0.0};
        CHECK_EQ_INT(rsp_ik_track(m, RSP_LIMB_FR, &far, 3, r.sol[0].q, NAN, q), RSP_EUNREACHABLE);
        CHECK_EQ_INT(rsp_ik_track(m, RSP_LIMB_FR, &a, 9, r.sol[0].q, NAN, q), RSP_EINVAL);
    }

    /* 3. A feasible swing: parts, timing rule, convergence, vmax scaling. */
    good_path(&p, &path);
    rsp_swing_report_t rep;
    CHECK_EQ_INT(rsp_swing_evaluate(m, &p, &path, NULL, NULL, w, &rep, &err), 0);
    CHECK_MSG(rep.feasible, "%s", rep.reason);
    CHECK_NEAR(rep.t_lift + rep.t_free + rep.t_lower, rep.t_total, 1e-12);
    CHECK(rep.t_lift > 0.0 && rep.t_lower > 0.0 && rep.t_free > rep.t_lift);
    CHECK(rep.min_standoff >= -p.standoff_tol);
    CHECK(rep.min_clearance > p.coll_margin);
    {
        /* The time is at least the largest total joint change / v_max and
         * the samples' times are the saturation rule itself. */
        const double(*q)[7];
        const double *t;
        const int *part;
        const int n = rsp_swing_samples(w, &q, &t, &part, NULL);
        CHECK_EQ_INT(n, rep.samples);
        double lower = 0.0;
        for (int j = 0; j < 7; j++)
            lower = fmax(lower, fabs(q[n - 1][j] - q[0][j]));
        CHECK(rep.t_total >= lower / p.v_max);
        int ok = 1;
        for (int i = 1; i < n; i++) {
            double dq = 0.0;
            for (int j = 0; j < 7; j++)
                dq = fmax(dq, fabs(q[i][j] - q[i - 1][j]));
            ok &= fabs(t[i] - t[i - 1] - dq / p.v_max) < 1e-12;
        }
        CHECK(ok);
        CHECK(part[0] == 0 && part[n - 1] == 2);
        /* Ground contact at both ends, J7 at ground_z. */
        rsp_foot_pose_t a, b;
        rsp_limb_fk_pose(m, RSP_LIMB_FR, q[0], &a, NULL);
        rsp_limb_fk_pose(m, RSP_LIMB_FR, q[n - 1], &b, NULL);
        CHECK_NEAR(a.j7[2], p.ground_z, 1e-9);
        CHECK_NEAR(b.j7[2], p.ground_z, 1e-9);
        CHECK_NEAR(b.j7[0], 0.77, 1e-9);
    }
    const double t1 = rep.t_total;
    rsp_swing_params_t pf = p;
    pf.time_rel_tol = 1e-5;
    CHECK_EQ_INT(rsp_swing_evaluate(m, &pf, &path, NULL, NULL, w, &rep, &err), 0);
    CHECK(rep.feasible);
    CHECK_MSG(fabs(rep.t_total - t1) <= 1e-3 * rep.t_total, "%.6f vs %.6f", t1, rep.t_total);
    const double t_exact = rep.t_total;
    pf = p;
    pf.v_max = 2.0;
    CHECK_EQ_INT(rsp_swing_evaluate(m, &pf, &path, NULL, NULL, w, &rep, &err), 0);
    CHECK_NEAR(rep.t_total, 0.5 * t1, 1e-12);
    printf("swing time %.4f s (converged %.4f s), %d samples\n", t1, t_exact, rep.samples);

    /* 4. Infeasible paths are reported with the reason. */
    rsp_swing_path_t bad = path;
    bad.w[1][2] = p.ground_z + p.step_height - 0.03; /* dips below the standoff */
    CHECK_EQ_INT(rsp_swing_evaluate(m, &p, &bad, NULL, NULL, w, &rep, &err), 0);
    CHECK(!rep.feasible);
    CHECK_MSG(strstr(rep.reason, "standoff") != NULL, "%s", rep.reason);
    bad = path;
    bad.w[1][0] = 1.6; /* out of reach */
    CHECK_EQ_INT(rsp_swing_evaluate(m, &p, &bad, NULL, NULL, w, &rep, &err), 0);
    CHECK(!rep.feasible);
    CHECK_MSG(strstr(rep.reason, "no continuous IK") != NULL, "%s", rep.reason);
    pf = p;
    pf.coll_margin = 0.2; /* more clearance than the limb has anywhere */
    CHECK_EQ_INT(rsp_swing_evaluate(m, &pf, &path, NULL, NULL, w, &rep, &err), 0);
    CHECK(!rep.feasible);
    CHECK_MSG(strstr(rep.reason, "clearance") != NULL, "%s", rep.reason);
    /* A stance leg in the way. */
    {
        rsp_swing_obstacles_t obs = {0};
        obs.n = 1;
        for (int k = 0; k < 7; k++) {
            const double a[3] = {0.41, -0.65 + 0.01 * k, -0.62}, b[3] = {0.41, -0.65 + 0.01 * k, -0.5};
            memcpy(obs.limb[0].a[k], a, sizeof a);
            memcpy(obs.limb[0].b[k], b, sizeof b);
            obs.limb[0].radius[k] = 0.05;
        }
        CHECK_EQ_INT(rsp_swing_evaluate(m, &p, &path, NULL, &obs, w, &rep, &err), 0);
        CHECK(!rep.feasible);
        CHECK_MSG(strstr(rep.reason, "stance leg") != NULL, "%s", rep.reason);
    }
    /* Bad input: a clear error, not a verdict. */
    bad = path;
    bad.w[0][2] += 0.01;
    CHECK_EQ_INT(rsp_swing_evaluate(m, &p, &bad, NULL, NULL, w, &rep, &err), RSP_EINVAL);
    CHECK(strstr(err.message, "first waypoint") != NULL);
    bad = path;
    bad.w[1][3] = NAN;
    CHECK_EQ_INT(rsp_swing_evaluate(m, &p, &bad, NULL, NULL, w, &rep, &err), RSP_EINVAL);
    pf = p;
    pf.v_max = 0.0;
    CHECK_EQ_INT(rsp_swing_evaluate(m, &pf, &path, NULL, NULL, w, &rep, &err), RSP_EINVAL);
    pf = p;
    pf.family = 0;
    CHECK_EQ_INT(rsp_swing_evaluate(m, &pf, &path, NULL, NULL, w, &rep, &err), RSP_EINVAL);
    rsp_swing_work_t *tiny = NULL;
    CHECK_EQ_INT(rsp_swing_work_create(16, &tiny, &err), 0);
    CHECK_EQ_INT(rsp_swing_evaluate(m, &p, &path, NULL, NULL, tiny, &rep, &err), RSP_ERANGE);
    rsp_swing_work_destroy(tiny);
    CHECK_EQ_INT(rsp_swing_work_create(3, &tiny, &err), RSP_EINVAL);

    rsp_swing_work_destroy(w);
    rsp_model_destroy(m);
    return rsp_test_finish("test_swing");
}
