/* Crawl gait cycle (rsp_crawl.h): eq. (4) bookkeeping, the plan's sampling
 * (periodic, joint speeds within v_max, stance feet fixed in the world,
 * mirror symmetry of the four swings), the COM check, and bad input, under
 * the paper's saturation rule; then the cycle timed under the acceleration
 * limit and the true ZMP, checked here at 1 ms independently of the core's
 * own check, and the ZMP constraint shown to bind. */
#include "rsp/rsp_crawl.h"
#include "rsp/rsp_ik.h"
#include "rsp_test.h"
#include "support/crawl_paths.h"
#include "support/default_model.h"
#include "support/timed_motion.h"

#include <string.h>

static void sole_world(const rsp_model_t *m, int limb, const double q[28], const double body[4], double out[3])
{
    rsp_limb_frames_t f;
    rsp_limb_fk(m, (rsp_limb_t)limb, &q[7 * limb], &f);
    out[0] = f.sole[0] + body[0];
    out[1] = f.sole[1] + body[1];
    out[2] = f.sole[2] + body[2];
}

/* Two cycles from t = T (so the samples 1 ms before the first exist). */
static void check_1ms(const rsp_model_t *m, rsp_crawl_plan_t *plan, double T, double *vpk, double *apk,
                      double *zmin)
{
    test_check_1ms(m, test_sample_crawl, plan, T, 3.0 * T, vpk, apk, zmin);
}

int main(void)
{
    rsp_model_t *m = test_default_model();
    CHECK(m != NULL);
    if (!m)
        return rsp_test_finish("test_crawl");
    rsp_err_t err;
    rsp_crawl_params_t P;
    rsp_crawl_params_default(&P);
    rsp_crawl_params_saturation(&P);
    P.swing.family = 3;
    rsp_crawl_plan_t *plan = NULL;
    CHECK_EQ_INT(rsp_crawl_plan_create(m, 1 << 15, &plan, &err), 0);
    rsp_swing_path_t path;
    test_vi_path_056(&path);
    rsp_crawl_report_t r;
    CHECK_EQ_INT(rsp_crawl_plan_build(m, &P, &path, NULL, plan, &r, &err), 0);
    CHECK_MSG(r.feasible, "%s", r.reason);
    printf("L %.3f m: swing %.3f s (lift %.3f, free %.3f, lower %.3f), shifts %.3f %.3f %.3f %.3f s, "
           "cycle %.3f s, %.4f m/s = %.2f ft/min, COM margin %.3f m, clearance %.3f m\n",
           r.step_length, r.t_swing, r.t_lift, r.t_free, r.t_lower, r.t_shift[0], r.t_shift[1], r.t_shift[2],
           r.t_shift[3], r.cycle_time, r.speed_mps, r.speed_ftmin, r.min_com_margin, r.min_clearance);
    /* Eq. (4) and units. */
    CHECK_NEAR(r.step_length, 0.56, 1e-12);
    CHECK_NEAR(r.cycle_time, 4.0 * r.t_swing + r.t_shift_total, 1e-9);
    CHECK_NEAR(r.t_shift_total, r.t_shift[0] + r.t_shift[1] + r.t_shift[2] + r.t_shift[3], 1e-12);
    CHECK_NEAR(r.speed_ftmin, r.speed_mps * 60.0 / 0.3048, 1e-9);
    CHECK_NEAR(50.0 / RSP_FTMIN_PER_MPS, 0.254, 1e-12);
    CHECK(r.min_com_margin >= P.com_margin);
    CHECK(r.min_clearance > P.swing.coll_margin);
    CHECK_NEAR(rsp_crawl_plan_cycle_time(plan), r.cycle_time, 0.0);
    /* The saturation rule through the time scaling is the rule's polygonal
     * sum over the dense samples (the paper's timing, reproduced). */
    {
        const double *t;
        const double(*q)[28];
        const int n = rsp_crawl_plan_dense(plan, &t, NULL, &q, NULL);
        double sum = 0.0;
        for (int k = 1; k < n; k++) {
            double dq = 0.0;
            for (int j = 0; j < 28; j++)
                dq = fmax(dq, fabs(q[k][j] - q[k - 1][j]));
            sum += dq / P.swing.v_max;
        }
        CHECK_NEAR(r.cycle_time, sum, 1e-9 * sum);
    }
    /* Opposite shifts see mirrored leg layouts: shifts 0/2 and 1/3 agree. */
    CHECK_NEAR(r.t_shift[0], r.t_shift[2], 1e-3 * r.t_shift[0]);
    CHECK_NEAR(r.t_shift[1], r.t_shift[3], 1e-3 * r.t_shift[1]);

    /* Sampling: periodic, body advances L per cycle, joint speeds <= v_max,
     * stance feet fixed in the world. */
    const double T = r.cycle_time, dt = 0.002;
    double advance = NAN, q0[28], b0[4];
    CHECK(test_crawl_period_gap(plan, T, &advance) < 1e-6);
    CHECK_NEAR(advance, r.step_length, 1e-12);
    CHECK_EQ_INT(rsp_crawl_plan_sample(plan, 0.0, q0, b0, NULL, NULL), 0);
    CHECK_NEAR(b0[2], 0.15 + 0.70, 1e-12); /* foot_length - ground_z: the soles on the ground */
    double prev[28], pb[4], fixed[4][3];
    int prev_phase = -1, speed_ok = 1, fixed_ok = 1, phases_seen = 0;
    unsigned prev_mask = 0;
    double worst_drift = 0.0, worst_rate = 0.0;
    for (int k = 0; k * dt <= 2.0 * T; k++) {
        double q[28], b[4];
        int ph;
        unsigned mask;
        CHECK_EQ_INT(rsp_crawl_plan_sample(plan, k * dt, q, b, &ph, &mask), 0);
        if (k > 0) {
            for (int j = 0; j < 28; j++) {
                const double rate = fabs(q[j] - prev[j]) / dt;
                worst_rate = fmax(worst_rate, rate);
                speed_ok &= rate <= P.swing.v_max * (1.0 + 1e-6);
            }
        }
        if (ph != prev_phase)
            phases_seen++;
        for (int l = 0; l < 4; l++) {
            double s[3];
            sole_world(m, l, q, b, s);
            if (!(mask >> l & 1u))
                continue;
            if (k == 0 || ph != prev_phase || !(prev_mask >> l & 1u)) {
                memcpy(fixed[l], s, sizeof s);
                continue;
            }
            const double d = sqrt((s[0] - fixed[l][0]) * (s[0] - fixed[l][0]) + (s[1] - fixed[l][1]) * (s[1] - fixed[l][1]) +
                                  (s[2] - fixed[l][2]) * (s[2] - fixed[l][2]));
            /* Joints are linear between dense samples (a few mm of foot
             * travel apart), so the feet are exact at the samples and
             * within microns in between. */
            worst_drift = fmax(worst_drift, fmax(d, fabs(s[2])));
            fixed_ok &= d < 1e-5 && fabs(s[2]) < 1e-5; /* fixed, on the ground */
        }
        memcpy(prev, q, sizeof prev);
        memcpy(pb, b, sizeof pb);
        prev_phase = ph;
        prev_mask = mask;
    }
    CHECK_MSG(speed_ok, "worst joint rate %.6f rad/s", worst_rate);
    CHECK(worst_rate > 0.9 * P.swing.v_max); /* the fastest joint is saturated */
    CHECK_MSG(fixed_ok, "stance sole drift %.3g m", worst_drift);
    CHECK(phases_seen >= 16);
    /* Mirror symmetry: FL's swing is FR's mirrored in y, same duration. */
    {
        const double *t, *bx;
        const double(*q)[28];
        const int *ph;
        const int n = rsp_crawl_plan_dense(plan, &t, &bx, &q, &ph);
        CHECK(n == r.samples && n > 100);
        double d1 = 0, d5 = 0;
        int a = -1, c = -1;
        for (int i = 0; i < n; i++) {
            if (ph[i] == 1 && a < 0)
                a = i;
            if (ph[i] == 5 && c < 0)
                c = i;
        }
        CHECK(a > 0 && c > 0);
        for (int i = a; i < n && ph[i] == 1; i++)
            d1 = t[i] - t[a - 1];
        for (int i = c; i < n && ph[i] == 5; i++)
            d5 = t[i] - t[c - 1];
        CHECK_NEAR(d1, r.t_swing, 1e-9);
        CHECK_NEAR(d5, r.t_swing, 1e-9);
        double qm[7];
        rsp_mirror_joints(RSP_LIMB_FL, &q[a + 10][7 * RSP_LIMB_FR], qm);
        double md = 0;
        for (int j = 0; j < 7; j++)
            md = fmax(md, fabs(qm[j] - q[c + 10][7 * RSP_LIMB_FL + j]));
        CHECK(md < 1e-9);
    }

    /* Timed under the defaults (a_max 5 rad/s^2, true ZMP in the support):
     * slower than the rule, and within every limit at 1 ms, by the core's
     * check and by this test's own. */
    const double T_sat = r.cycle_time;
    {
        rsp_crawl_params_t D;
        rsp_crawl_params_default(&D);
        D.swing.family = 3;
        rsp_crawl_report_t rd;
        CHECK_EQ_INT(rsp_crawl_plan_build(m, &D, &path, NULL, plan, &rd, &err), 0);
        CHECK_MSG(rd.feasible, "%s", rd.reason);
        CHECK(rd.timed_checked);
        CHECK_NEAR(rd.cycle_time,
                   rd.t_swing_leg[0] + rd.t_swing_leg[1] + rd.t_swing_leg[2] + rd.t_swing_leg[3] + rd.t_shift_total,
                   1e-9);
        CHECK(rd.cycle_time > T_sat * 1.1);
        CHECK(rd.peak_speed <= D.swing.v_max && rd.peak_accel <= D.swing.a_max);
        CHECK(rd.limit_use > 0.1 && rd.limit_use < 1.0);
        CHECK(rd.min_zmp_margin >= D.zmp_margin * 0.5);
        double vpk, apk, zmin;
        check_1ms(m, plan, rd.cycle_time, &vpk, &apk, &zmin);
        printf("timed: cycle %.3f s (rule %.3f s), %.2f ft/min; 1 ms: %.4f rad/s, %.3f rad/s^2, ZMP %.4f m inside; "
               "limit use %.2f\n",
               rd.cycle_time, T_sat, rd.speed_ftmin, vpk, apk, zmin, rd.limit_use);
        CHECK(vpk <= D.swing.v_max * (1 + 1e-9) && vpk > 0.99 * D.swing.v_max);
        CHECK(apk <= D.swing.a_max * (1 + 1e-9) && apk > 0.9 * D.swing.a_max);
        CHECK(zmin > 0.0);
        /* No acceleration limit but the true ZMP: the ZMP binds, and holds. */
        D.swing.a_max = INFINITY;
        CHECK_EQ_INT(rsp_crawl_plan_build(m, &D, &path, NULL, plan, &rd, &err), 0);
        CHECK_MSG(rd.feasible, "%s", rd.reason);
        CHECK(rd.timing.bind_count[RSP_TS_BIND_ZMP] > 10);
        CHECK(rd.cycle_time > T_sat * 1.01);
        check_1ms(m, plan, rd.cycle_time, &vpk, &apk, &zmin);
        printf("a_max inf, ZMP: cycle %.3f s, ZMP %.4f m inside\n", rd.cycle_time, zmin);
        CHECK(zmin > 0.0);
        /* Dropped, the same cycle's true ZMP leaves the support. */
        D.balance = 0;
        CHECK_EQ_INT(rsp_crawl_plan_build(m, &D, &path, NULL, plan, &rd, &err), 0);
        CHECK(rd.feasible);
        CHECK_NEAR(rd.cycle_time, T_sat, 1e-9 * T_sat);
        check_1ms(m, plan, rd.cycle_time, &vpk, &apk, &zmin);
        printf("a_max inf, no ZMP constraint: ZMP %.3f m %s\n", fabs(zmin), zmin < 0 ? "outside" : "inside");
        CHECK(zmin < -0.05);
    }

    /* A stricter COM margin than the gait has makes it infeasible, named. */
    rsp_crawl_params_t Q = P;
    Q.com_margin = r.min_com_margin + 0.01;
    CHECK_EQ_INT(rsp_crawl_plan_build(m, &Q, &path, NULL, plan, &r, &err), 0);
    CHECK(!r.feasible);
    CHECK_MSG(strstr(r.reason, "COM") != NULL, "%s", r.reason);
    double qq[28], bb[4];
    CHECK_EQ_INT(rsp_crawl_plan_sample(plan, 0.0, qq, bb, NULL, NULL), RSP_EINVAL); /* no plan now */
    /* Bad input. */
    rsp_swing_path_t bad = path;
    bad.w[9][1] += 0.01; /* lands at another y */
    CHECK_EQ_INT(rsp_crawl_plan_build(m, &P, &bad, NULL, plan, &r, &err), RSP_EINVAL);
    CHECK(strstr(err.message, "y it lifted") != NULL);
    bad = path;
    bad.w[9][0] = bad.w[0][0];
    CHECK_EQ_INT(rsp_crawl_plan_build(m, &P, &bad, NULL, plan, &r, &err), RSP_EINVAL);
    Q = P;
    Q.com_margin = -1;
    CHECK_EQ_INT(rsp_crawl_plan_build(m, &Q, &path, NULL, plan, &r, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_crawl_plan_build(m, &P, &path, NULL, plan, &r, &err), 0);
    CHECK(r.feasible);
    CHECK_EQ_INT(rsp_crawl_plan_sample(plan, -1.0, qq, bb, NULL, NULL), RSP_EINVAL);
    CHECK_EQ_INT(rsp_crawl_plan_sample(plan, NAN, qq, bb, NULL, NULL), RSP_EINVAL);
    rsp_crawl_plan_destroy(plan);
    rsp_model_destroy(m);
    return rsp_test_finish("test_crawl");
}
