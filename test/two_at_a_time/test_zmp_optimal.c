/* The two-at-a-time gait re-timed by the time scaling (the OPTIMAL rule,
 * rsp_zmp_gait.h) and its shape search (rsp_zmp_optimal.h): at 1.62 rad/s
 * and the default acceleration limit the fastest plan uses the speed budget
 * (limit_use >= 0.5) and holds every limit at 1 ms by this test's own check
 * (finite differences of rsp_zmp_plan_sample, the true ZMP by rsp_true_zmp,
 * the support from FK), its steady cycle is periodic, it is faster than the
 * sqrt rule, and the ZMP constraint binds: timed without it, the same path's
 * true ZMP leaves the support. */
#include "rsp/rsp_timed_path.h"
#include "rsp/rsp_zmp_optimal.h"
#include "rsp/rsp_zmp_reference.h"
#include "rsp/rsp_zmp_sweep.h"
#include "rsp_test.h"
#include "support/gait_table.h"
#include "support/timed_motion.h"

#include <string.h>

static int sample_plan(void *ctx, double t, rsp_config_t *c, unsigned *stance)
{
    const rsp_zmp_plan_t *p = ctx;
    const double T = rsp_zmp_plan_duration(p);
    t = t < 0.0 ? 0.0 : (t > T ? T : t);
    double body[4];
    memset(c, 0, sizeof *c);
    c->base_R[0] = c->base_R[4] = c->base_R[8] = 1.0;
    if (rsp_zmp_plan_sample(p, t, c->q, body, NULL, stance))
        return -1;
    memcpy(c->base_pos, body, 3 * sizeof body[0]);
    return 0;
}

/* A stop's motion: the plan until t0, then the stop's profile gives s and
 * the path the configuration, held at rest after its end. */
typedef struct stop_motion {
    const rsp_timed_path_t *path;
    const rsp_time_scaling_t *stop;
    double t0;
} stop_motion_t;

static int stop_sampler(void *ctx, double tau, rsp_config_t *c, unsigned *stance)
{
    const stop_motion_t *sm = ctx;
    double sv, body[4];
    memset(c, 0, sizeof *c);
    c->base_R[0] = c->base_R[4] = c->base_R[8] = 1.0;
    if (tau < 0.0) {
        if (rsp_timed_path_sample(sm->path, sm->t0 + tau, body, c->q, stance, NULL))
            return -1;
    } else if (rsp_time_scaling_eval(sm->stop, tau, &sv, NULL, NULL) ||
               rsp_timed_path_sample_s(sm->path, sv, body, c->q, stance, NULL)) {
        return -1;
    }
    memcpy(c->base_pos, body, 3 * sizeof body[0]);
    return 0;
}

static void check_1ms(const rsp_model_t *m, test_sampler_fn f, void *ctx, double T, double *vpk, double *apk,
                      double *zmin)
{
    test_check_1ms(m, f, ctx, 0.0, T, vpk, apk, zmin);
}

int main(void)
{
    test_gait_fixture_t fx;
    CHECK(test_gait_fixture_open(&fx) == 0);
    if (!fx.table)
        return rsp_test_finish("test_zmp_optimal");
    rsp_model_t *m = fx.model;
    rsp_err_t err;
    rsp_zmp_plan_t *search = NULL, *p = NULL;
    CHECK_EQ_INT(rsp_zmp_plan_create(m, fx.table, 12000, &search, &err), 0);
    CHECK_EQ_INT(rsp_zmp_plan_create(m, fx.table, 12000, &p, &err), 0);
    rsp_zmp_gait_params_t P;
    rsp_zmp_gait_params_default(&P);
    P.legs.v_max = 1.62;
    rsp_zmp_optimal_params_t o;
    rsp_zmp_optimal_params_default(&o);
    rsp_zmp_optimal_result_t res;
    CHECK_EQ_INT(rsp_zmp_optimal_search(search, &P, &o, &res, &err), 0);
    CHECK_MSG(res.found, "%s", res.reason);
    printf("search: %d candidates, L %.3f m, T_s %.3f s, k %.3f, f %.3f: %.2f ft/min, limit use %.2f (%.2f s)\n",
           res.evals, res.shape[0], res.shape[1], res.shape[2], res.shape[3], res.speed_mps * 60 / 0.3048,
           res.limit_use, res.seconds);
    /* Deterministic: the same search finds the same shape. */
    rsp_zmp_optimal_result_t again;
    o.max_evals = 12;
    CHECK_EQ_INT(rsp_zmp_optimal_search(search, &P, &o, &again, &err), 0);
    rsp_zmp_optimal_result_t again2;
    CHECK_EQ_INT(rsp_zmp_optimal_search(search, &P, &o, &again2, &err), 0);
    CHECK(again.speed_mps == again2.speed_mps && again.shape[0] == again2.shape[0]);
    o.max_evals = 40;

    rsp_zmp_optimal_apply(&res, &o, &P);
    rsp_zmp_gait_report_t r;
    CHECK_EQ_INT(rsp_zmp_plan_build(p, &P, &r, &err), 0);
    CHECK_MSG(r.feasible && r.within_limit, "%s", r.reason);
    CHECK(r.timed);
    printf("plan: %.2f ft/min, cycle %.3f s (swing %.3f, transfer %.3f), limit use %.2f, peak %.3f rad/s, %.2f "
           "rad/s^2, ZMP %.4f m inside, periodicity %.2e rad\n",
           r.speed_ftmin, r.phases.cycle, r.phases.t_swing, r.phases.t_transfer, r.limit_use, r.peak_joint_speed,
           r.peak_joint_accel, r.min_zmp_margin_timed, r.periodicity);
    CHECK(r.limit_use >= 0.5);
    CHECK_NEAR(r.speed_mps, r.step_length / r.phases.cycle, 1e-12);
    CHECK(r.periodicity < 1e-3);
    CHECK(r.timing.bind_count[RSP_TS_BIND_ZMP] > 0);
    CHECK(r.timing.bind_count[RSP_TS_BIND_ACCEL] > 0 && r.timing.bind_count[RSP_TS_BIND_SPEED] > 0);
    /* This test's own 1 ms check over the whole plan. */
    const double T = rsp_zmp_plan_duration(p);
    double vpk, apk, zmin;
    check_1ms(m, sample_plan, p, T, &vpk, &apk, &zmin);
    printf("1 ms: %.4f rad/s, %.3f rad/s^2, ZMP %.4f m inside\n", vpk, apk, zmin);
    CHECK(vpk <= P.legs.v_max * (1 + 1e-9) && vpk > 0.99 * P.legs.v_max);
    CHECK(apk <= P.legs.a_max * (1 + 1e-9));
    CHECK(zmin > 0.0);

    /* Braking in mid-stride: from a swing of the steady cycle to rest in a
     * later four-foot transfer, time-optimal along the same path
     * (rsp_timed_path_stop); the stop keeps every limit at 1 ms. */
    {
        rsp_timed_path_t *tp = rsp_zmp_plan_path(p);
        const rsp_time_scaling_t *prof = rsp_timed_path_scaling(tp);
        const double *tt;
        const int *ph;
        const int n = rsp_timed_path_samples(tp, &tt, &ph, NULL);
        const double t0 = tt[n / 2];
        rsp_time_scaling_t *stop = NULL;
        CHECK_EQ_INT(rsp_time_scaling_create(m, 4096, &stop, &err), 0);
        static rsp_ts_point_t buf[4096];
        rsp_ts_limits_t L;
        rsp_ts_limits_default(&L);
        L.v_max = P.legs.v_max;
        L.a_max = P.legs.a_max;
        rsp_ts_result_t sr;
        int rc = RSP_EUNREACHABLE, windows = 0;
        for (int k = n / 2 + 1; k + 1 < n && rc == RSP_EUNREACHABLE && windows < 6; k++)
            if ((ph[k] == RSP_ZMP_PHASE_TRANSFER_1 || ph[k] == RSP_ZMP_PHASE_TRANSFER_2) && ph[k - 1] != ph[k]) {
                int e = k;
                while (e + 1 < n && ph[e + 1] == ph[k])
                    e++;
                double s_mid;
                CHECK_EQ_INT(rsp_time_scaling_eval(prof, 0.5 * (tt[k] + tt[e]), &s_mid, NULL, NULL), 0);
                rc = rsp_timed_path_stop(tp, stop, buf, 4096, &L, t0, s_mid, &sr, &err);
                windows++;
            }
        CHECK_MSG(rc == 0, "no stop within %d windows: %s", windows, err.message);
        if (rc == 0) {
            printf("stop from t = %.3f s: at rest after %.3f s, %d transfer(s) on\n", t0, sr.duration, windows);
            CHECK(sr.sd_end == 0.0 && sr.sd_start > 0.0);
            stop_motion_t sm = {tp, stop, t0};
            rsp_timed_check_report_t ck;
            CHECK_EQ_INT(rsp_timed_check(m, stop_sampler, &sm, 0.0, sr.duration, 1e-3, &L, &ck, &err), 0);
            CHECK_MSG(ck.ok, "%s", ck.reason);
            CHECK(ck.peak_accel <= P.legs.a_max);
        }
        rsp_time_scaling_destroy(stop);
    }

    /* Faster than the sqrt rule at the same limit (its fastest step length
     * whose need is within 1.62 rad/s). */
    {
        rsp_zmp_gait_params_t Q;
        rsp_zmp_gait_params_default(&Q);
        Q.legs.v_max = 1.62;
        double Ls[8];
        for (int i = 0; i < 8; i++)
            Ls[i] = 0.16 + 0.02 * i;
        rsp_zmp_sweep_point_t pts[8];
        CHECK_EQ_INT(rsp_zmp_need_sweep(search, &Q, Ls, 8, pts, &err), 0);
        const int b = rsp_zmp_best_at_limit(pts, 8, 1.62);
        CHECK(b >= 0);
        if (b >= 0) {
            printf("sqrt rule at 1.62 rad/s: %.2f ft/min (L %.2f m)\n", pts[b].speed_mps * 60 / 0.3048,
                   pts[b].step_length);
            CHECK(r.speed_mps > 2.0 * pts[b].speed_mps);
        }
    }

    /* The same path timed without the balance constraints (joint limits
     * only): faster, and its true ZMP leaves the support. */
    {
        rsp_zmp_dense_t d;
        const int n = rsp_zmp_plan_dense(p, &d);
        rsp_timed_path_t *tp = NULL;
        CHECK_EQ_INT(rsp_timed_path_create(m, n + 16, n + 16, &tp, &err), 0);
        rsp_config_t c;
        const double bz = rsp_model_get_params(m)->foot_length - P.legs.ground_z;
        for (int k = 0; k < n; k += 2) {
            unsigned st = 0;
            CHECK_EQ_INT(sample_plan(p, d.t[k], &c, &st), 0);
            const double body[4] = {d.body[k][0], d.body[k][1], bz, 0.0};
            /* the stance of the nominal sample: sample_plan at its timed time */
            CHECK_EQ_INT(rsp_timed_path_add(tp, body, d.q[k], st, d.phase[k], 0), 0);
        }
        rsp_ts_limits_t L;
        rsp_ts_limits_default(&L);
        L.v_max = P.legs.v_max;
        L.a_max = P.legs.a_max;
        L.balance = 0;
        rsp_ts_result_t tr;
        const int trc = rsp_timed_path_solve(tp, &L, RSP_TS_REST_TO_REST, 1, 0.0, &tr, &err);
        CHECK_MSG(trc == 0, "%s", err.message);
        printf("without the ZMP constraint: %.3f s against %.3f s\n", tr.duration, T);
        CHECK(tr.duration < T);
        check_1ms(m, rsp_timed_path_sampler, tp, tr.duration, &vpk, &apk, &zmin);
        printf("  its true ZMP: %.4f m %s the support\n", fabs(zmin), zmin < 0 ? "outside" : "inside");
        CHECK(zmin < -0.005);
        {
            /* the core's check (point-mass sums per body) sees the same ZMP
             * as the tests' own (rsp_true_zmp point by point) */
            rsp_timed_check_report_t c0;
            rsp_ts_limits_t Lb = L;
            Lb.balance = 1;
            CHECK_EQ_INT(rsp_timed_check(m, rsp_timed_path_sampler, tp, 0.0, tr.duration, 1e-3, &Lb, &c0, &err), 0);
            CHECK_MSG(fabs(c0.min_zmp_margin - zmin) < 1e-3, "%.6f against %.6f", c0.min_zmp_margin, zmin);
        }
        L.balance = 1; /* and with it, the same path holds */
        CHECK_EQ_INT(rsp_timed_path_solve(tp, &L, RSP_TS_REST_TO_REST, 1, 0.0, &tr, &err), 0);
        rsp_timed_check_report_t ck;
        CHECK_EQ_INT(rsp_timed_check(m, rsp_timed_path_sampler, tp, 0.0, tr.duration, 1e-3, &L, &ck, &err), 0);
        CHECK(ck.min_zmp_margin > -0.002);
        /* The check computes the clearance only where the capsules' motion
         * does not certify it; its least clearance is that of every sample. */
        const double clr = test_min_clearance(m, rsp_timed_path_sampler, tp, 0.0, tr.duration, 1e-3);
        CHECK_MSG(fabs(ck.min_clearance - clr) < 1e-12, "%.15g against %.15g", ck.min_clearance, clr);
        rsp_timed_path_destroy(tp);
    }

    /* A long plan keeps a grid point at every timed sample (the timing's
     * resolution does not fall with the plan's length; a coarser grid made
     * plans of more than about 37 cycles at 1.3 rad/s infeasible at their
     * first swing) and walks as fast as the short one. */
    {
        rsp_zmp_plan_t *lp = NULL;
        CHECK_EQ_INT(rsp_zmp_plan_create(m, fx.table, 16000, &lp, &err), 0);
        rsp_zmp_gait_params_t Pl = P;
        Pl.cycles = 60;
        rsp_zmp_gait_report_t rl;
        CHECK_EQ_INT(rsp_zmp_plan_build(lp, &Pl, &rl, &err), 0);
        CHECK_MSG(rl.feasible && rl.within_limit && rl.timed, "%s", rl.reason);
        const int samples = rsp_timed_path_count(rsp_zmp_plan_path(lp));
        printf("60 cycles: %d timed samples, %d grid points, %.2f ft/min (%d cycles: %.2f)\n", samples,
               rl.timing.points, rl.speed_ftmin, P.cycles, r.speed_ftmin);
        CHECK(samples > 4096 && rl.timing.points >= samples);
        CHECK(fabs(rl.speed_mps / r.speed_mps - 1.0) < 5e-3);
        rsp_zmp_plan_destroy(lp);
    }

    /* Bad shape parameters are refused. */
    rsp_zmp_optimal_params_t bad = o;
    bad.lo[RSP_ZMP_SHAPE_L] = -1.0;
    CHECK_EQ_INT(rsp_zmp_optimal_search(search, &P, &bad, &res, &err), RSP_EINVAL);
    bad = o;
    bad.max_evals = 0;
    CHECK_EQ_INT(rsp_zmp_optimal_search(search, &P, &bad, &res, &err), RSP_EINVAL);
    rsp_zmp_gait_params_t Pb = P;
    Pb.swing_overlap = 1.5;
    CHECK_EQ_INT(rsp_zmp_plan_build(p, &Pb, &r, &err), RSP_EINVAL);

    rsp_zmp_plan_destroy(p);
    rsp_zmp_plan_destroy(search);
    test_gait_fixture_close(&fx);
    return rsp_test_finish("test_zmp_optimal");
}
