/* Time scaling by reachability analysis (rsp_time_scaling.h, rsp_timed_path.h)
 * on paths with known optimal timings, and the 1 ms re-check catching each
 * kind of violation. */
#include "rsp/rsp_time_scaling.h"
#include "rsp/rsp_timed_path.h"
#include "rsp_test.h"
#include "support/timed_motion.h"

#include <math.h>
#include <string.h>

static rsp_model_t *model;

/* One joint (FR q1) moving by `span` rad linearly in s, the rest at N1, the
 * body still at height z: n samples. */
static void one_joint_path(rsp_timed_path_t *p, int n, double span)
{
    rsp_config_t c;
    rsp_model_nominal_config(model, &c);
    const double body[4] = {0.0, 0.0, 0.6, 0.0};
    rsp_timed_path_clear(p);
    for (int i = 0; i < n; i++) {
        double q[RSP_NUM_JOINTS];
        memcpy(q, c.q, sizeof q);
        q[0] += span * i / (n - 1);
        CHECK(rsp_timed_path_add(p, body, q, 0xF, 0, 0) == 0);
    }
}

/* The body translating along x by dist with the joints fixed at N1 (feet
 * carried along: the support moves with the body), n samples. */
static void body_path(rsp_timed_path_t *p, int n, double dist)
{
    rsp_config_t c;
    rsp_model_nominal_config(model, &c);
    rsp_timed_path_clear(p);
    for (int i = 0; i < n; i++) {
        const double body[4] = {dist * i / (n - 1), 0.0, 0.6, 0.0};
        CHECK(rsp_timed_path_add(p, body, c.q, 0xF, 0, 0) == 0);
    }
}

static rsp_ts_limits_t limits(double V, double A, int balance)
{
    rsp_ts_limits_t L;
    rsp_ts_limits_default(&L);
    L.v_max = V;
    L.a_max = A;
    L.balance = balance;
    return L;
}

int main(void)
{
    rsp_model_params_t mp;
    rsp_model_params_default(&mp);
    rsp_err_t err;
    CHECK(rsp_model_create(&mp, &model, &err) == 0);
    rsp_timed_path_t *p = NULL;
    CHECK(rsp_timed_path_create(model, 4096, 2048, &p, &err) == 0);
    rsp_ts_result_t res;
    rsp_timed_check_report_t chk;

    /* 1. Saturation: no acceleration limit, no balance: T = span / V. */
    one_joint_path(p, 201, 1.0);
    rsp_ts_limits_t L = limits(0.8, INFINITY, 0);
    CHECK(rsp_timed_path_solve(p, &L, RSP_TS_REST_TO_REST, 1, 0.0, &res, &err) == 0);
    CHECK_NEAR(res.duration, 1.0 / (0.8 * (1.0 - L.v_margin)), 1e-9);

    /* 2. Bang-coast-bang: T = span / V + V / A (with the solver's margins). */
    L = limits(1.0, 4.0, 0);
    CHECK(rsp_timed_path_solve(p, &L, RSP_TS_REST_TO_REST, 1, 0.0, &res, &err) == 0);
    const double Ve = 1.0 * (1 - L.v_margin), Ae = 4.0 * (1 - L.a_margin);
    CHECK_NEAR(res.duration, 1.0 / Ve + Ve / Ae, 2e-3);
    CHECK(res.bind_count[RSP_TS_BIND_SPEED] > 100);
    CHECK(res.bind_count[RSP_TS_BIND_ACCEL] > 20);
    CHECK(rsp_timed_check(model, rsp_timed_path_sampler, p, 0.0, res.duration, 1e-3, &L, &chk, &err) == 0);
    CHECK_MSG(chk.ok, "%s", chk.reason);
    CHECK(chk.peak_speed <= 1.0 && chk.peak_speed > 0.99);
    CHECK(chk.peak_accel <= 4.0 && chk.peak_accel > 3.8);
    CHECK(chk.limit_use > 0.6);
    /* The check catches a speed and an acceleration above the limit. */
    rsp_ts_limits_t tight = L;
    tight.v_max = 0.95;
    CHECK(rsp_timed_check(model, rsp_timed_path_sampler, p, 0.0, res.duration, 1e-3, &tight, &chk, &err) == 0);
    CHECK(!chk.ok && strstr(chk.reason, "rad/s >"));
    tight = L;
    tight.a_max = 3.5;
    CHECK(rsp_timed_check(model, rsp_timed_path_sampler, p, 0.0, res.duration, 1e-3, &tight, &chk, &err) == 0);
    CHECK(!chk.ok && strstr(chk.reason, "accelerates"));

    /* The check also sees the geometry between samples: a joint beyond its
     * limit (FR q2 from 1.88 past 2.6 rad). */
    {
        rsp_config_t c;
        rsp_model_nominal_config(model, &c);
        const double body[4] = {0.0, 0.0, 0.6, 0.0};
        rsp_timed_path_clear(p);
        for (int i = 0; i <= 50; i++) {
            double q[RSP_NUM_JOINTS];
            memcpy(q, c.q, sizeof q);
            q[1] += 0.9 * i / 50;
            CHECK(rsp_timed_path_add(p, body, q, 0xF, 0, 0) == 0);
        }
        CHECK(rsp_timed_path_solve(p, &L, RSP_TS_REST_TO_REST, 1, 0.0, &res, &err) == 0);
        CHECK(rsp_timed_check(model, rsp_timed_path_sampler, p, 0.0, res.duration, 1e-3, &L, &chk, &err) == 0);
        CHECK(!chk.ok && strstr(chk.reason, "joint limit"));
        /* and the capsules: FR q1 turned by -0.9 rad hits the chassis */
        rsp_timed_path_clear(p);
        for (int i = 0; i <= 50; i++) {
            double q[RSP_NUM_JOINTS];
            memcpy(q, c.q, sizeof q);
            q[0] -= 0.9 * i / 50;
            CHECK(rsp_timed_path_add(p, body, q, 0xF, 0, 0) == 0);
        }
        CHECK(rsp_timed_path_solve(p, &L, RSP_TS_REST_TO_REST, 1, 0.0, &res, &err) == 0);
        CHECK(rsp_timed_check(model, rsp_timed_path_sampler, p, 0.0, res.duration, 1e-3, &L, &chk, &err) == 0);
        CHECK(!chk.ok && strstr(chk.reason, "clearance") && chk.min_clearance < 0.0);
        CHECK_NEAR(chk.min_clearance, test_min_clearance(model, rsp_timed_path_sampler, p, 0.0, res.duration, 1e-3),
                   1e-12);
    }

    /* Braking the bang-coast-bang motion in its coast: to rest at s_stop it
     * coasts, then decelerates at A; too close a stop is refused. */
    {
        one_joint_path(p, 201, 1.0);
        CHECK(rsp_timed_path_solve(p, &L, RSP_TS_REST_TO_REST, 1, 0.0, &res, &err) == 0);
        rsp_time_scaling_t *stop = NULL;
        CHECK(rsp_time_scaling_create(model, 512, &stop, &err) == 0);
        static rsp_ts_point_t buf[512];
        double s0, sd0;
        CHECK(rsp_time_scaling_eval(rsp_timed_path_scaling(p), 0.5, &s0, &sd0, NULL) == 0);
        CHECK_NEAR(sd0, Ve, 1e-6);
        rsp_ts_result_t sr;
        CHECK(rsp_timed_path_stop(p, stop, buf, 512, &L, 0.5, s0 + 0.2, &sr, &err) == 0);
        const double brake = Ve * Ve / (2.0 * Ae);
        CHECK_NEAR(sr.duration, (0.2 - brake) / Ve + Ve / Ae, 3e-3);
        CHECK_NEAR(sr.sd_start, Ve, 1e-6);
        CHECK(sr.sd_end == 0.0);
        double se;
        CHECK(rsp_time_scaling_eval(stop, sr.duration, &se, NULL, NULL) == 0);
        CHECK_NEAR(se, s0 + 0.2, 1e-9);
        /* the stopping motion holds the limits at 1 ms (joint 0 moves by s) */
        double qk[3] = {0, 0, 0}, amax = 0, vmax = 0;
        for (double tau = 0.0; tau <= sr.duration; tau += 1e-3) {
            double sv[3], body[4], q[RSP_NUM_JOINTS];
            for (int k = 0; k < 3; k++) {
                CHECK(rsp_time_scaling_eval(stop, tau + (k - 1) * 1e-3, &sv[k], NULL, NULL) == 0);
                CHECK(rsp_timed_path_sample_s(p, sv[k], body, q, NULL, NULL) == 0);
                qk[k] = q[0];
            }
            if (tau > 1e-3) { /* the first window reaches back before the stop */
                vmax = fmax(vmax, fabs(qk[2] - qk[0]) / 2e-3);
                amax = fmax(amax, fabs(qk[2] - 2 * qk[1] + qk[0]) / 1e-6);
            }
        }
        CHECK(vmax <= 1.0 && amax <= 4.0 && amax > 3.8);
        CHECK(rsp_timed_path_stop(p, stop, buf, 512, &L, 0.5, s0 + 0.5 * brake, &sr, &err) == RSP_EUNREACHABLE);
        CHECK(strstr(err.message, "no stop") != NULL);
        CHECK(rsp_timed_path_stop(p, stop, buf, 512, &L, 0.5, s0 - 0.1, &sr, &err) == RSP_EINVAL);
        rsp_time_scaling_destroy(stop);
    }

    /* 3. Triangle profile when the span is short: T = 2 sqrt(span / A). */
    one_joint_path(p, 201, 0.1);
    CHECK(rsp_timed_path_solve(p, &L, RSP_TS_REST_TO_REST, 1, 0.0, &res, &err) == 0);
    CHECK_NEAR(res.duration, 2.0 * sqrt(0.1 / Ae), 2e-3);

    /* 4. Periodic: a path that is all coast keeps s' at the speed limit. */
    one_joint_path(p, 201, 1.0);
    CHECK(rsp_timed_path_solve(p, &L, RSP_TS_PERIODIC, 1, 0.0, &res, &err) == 0);
    CHECK_NEAR(res.duration, 1.0 / Ve, 1e-9);
    CHECK_NEAR(res.sd_start, res.sd_end, 1e-9);

    /* Periodic with a slow point near the start (a bump of joint 1 where
     * the acceleration limit binds): the ends still meet at one s'. */
    {
        rsp_config_t c;
        rsp_model_nominal_config(model, &c);
        const double body[4] = {0.0, 0.0, 0.6, 0.0};
        rsp_timed_path_clear(p);
        for (int i = 0; i <= 400; i++) {
            double q[RSP_NUM_JOINTS];
            memcpy(q, c.q, sizeof q);
            const double u = i / 400.0, b = (u - 0.1) / 0.02;
            q[0] += u;
            q[1] -= 0.05 * exp(-b * b);
            CHECK(rsp_timed_path_add(p, body, q, 0xF, 0, 0) == 0);
        }
        rsp_ts_limits_t Lp = limits(1.0, 1.0, 0);
        CHECK(rsp_timed_path_solve(p, &Lp, RSP_TS_PERIODIC, 1, 0.0, &res, &err) == 0);
        CHECK_NEAR(res.sd_start, res.sd_end, 1e-6 * res.sd_end);
        CHECK(res.bind_count[RSP_TS_BIND_ACCEL] > 10);
    }

    /* 5. A corner: joint 0 forward, then joint 1: both stop at the corner,
     * so two bang-coast-bang segments. */
    {
        rsp_config_t c;
        rsp_model_nominal_config(model, &c);
        const double body[4] = {0.0, 0.0, 0.6, 0.0};
        rsp_timed_path_clear(p);
        for (int i = 0; i <= 100; i++) {
            double q[RSP_NUM_JOINTS];
            memcpy(q, c.q, sizeof q);
            q[0] += 1.0 * i / 100;
            CHECK(rsp_timed_path_add(p, body, q, 0xF, 0, 0) == 0);
        }
        for (int i = 1; i <= 100; i++) {
            double q[RSP_NUM_JOINTS];
            memcpy(q, c.q, sizeof q);
            q[0] += 1.0;
            q[1] -= 1.0 * i / 100;
            CHECK(rsp_timed_path_add(p, body, q, 0xF, 1, i == 1) == 0);
        }
        CHECK(rsp_timed_path_solve(p, &L, RSP_TS_REST_TO_REST, 1, 0.0, &res, &err) == 0);
        CHECK_NEAR(res.duration, 2.0 * (1.0 / Ve + Ve / Ae), 4e-3);
        CHECK(rsp_timed_check(model, rsp_timed_path_sampler, p, 0.0, res.duration, 1e-3, &L, &chk, &err) == 0);
        CHECK_MSG(chk.ok, "%s", chk.reason);
        /* Without the corner the joints would turn at speed: the same path
         * with one segment is timed faster and its check fails. */
        rsp_timed_path_clear(p);
        for (int i = 0; i <= 200; i++) {
            double q[RSP_NUM_JOINTS];
            memcpy(q, c.q, sizeof q);
            q[0] += fmin(i, 100) / 100.0;
            q[1] -= fmax(i - 100, 0) / 100.0;
            CHECK(rsp_timed_path_add(p, body, q, 0xF, 0, 0) == 0);
        }
        /* An undeclared corner: the grid sees a large q'' at one sample only
         * and the joints turn at speed between samples; the 1 ms check
         * catches the acceleration there. */
        CHECK(rsp_timed_path_solve(p, &L, RSP_TS_REST_TO_REST, 1, 0.0, &res, &err) == 0);
        CHECK(rsp_timed_check(model, rsp_timed_path_sampler, p, 0.0, res.duration, 1e-3, &L, &chk, &err) == 0);
        CHECK(!chk.ok && strstr(chk.reason, "accelerates"));
    }

    /* 6. Balance binds: the body shifted 0.8 m with no joint limit in play
     * (s' capped) is held by the ZMP: the support ends 0.655 m ahead of the
     * COM, so the body may accelerate at about g 0.645 / z_com. */
    body_path(p, 401, 0.8);
    L = limits(1.0, INFINITY, 1);
    L.sd_max = 5.0;
    L.mu = INFINITY; /* friction (mu 0.6) would bind first */
    CHECK(rsp_timed_path_solve(p, &L, RSP_TS_REST_TO_REST, 1, 0.0, &res, &err) == 0);
    const double T_zmp = res.duration;
    CHECK(res.bind_count[RSP_TS_BIND_ZMP] > 20);
    CHECK(rsp_timed_check(model, rsp_timed_path_sampler, p, 0.0, res.duration, 1e-3, &L, &chk, &err) == 0);
    CHECK_MSG(chk.ok, "%s", chk.reason);
    CHECK(chk.min_zmp_margin > 0.0 && chk.min_zmp_margin < 0.02);
    /* Without the constraint the same path is faster, and the check finds
     * its ZMP outside the support. */
    rsp_ts_limits_t nob = L;
    nob.balance = 0;
    nob.a_max = 1e6; /* finite, so rest-to-rest still holds */
    CHECK(rsp_timed_path_solve(p, &nob, RSP_TS_REST_TO_REST, 1, 0.0, &res, &err) == 0);
    CHECK(res.duration < T_zmp - 0.05);
    CHECK(rsp_timed_check(model, rsp_timed_path_sampler, p, 0.0, res.duration, 1e-3, &L, &chk, &err) == 0);
    CHECK(!chk.ok && strstr(chk.reason, "(outside)"));
    /* Friction binds when mu is small, and the check sees the cone. */
    L.mu = 0.05;
    CHECK(rsp_timed_path_solve(p, &L, RSP_TS_REST_TO_REST, 1, 0.0, &res, &err) == 0);
    CHECK(res.bind_count[RSP_TS_BIND_FRICTION] > 20);
    CHECK(res.duration > T_zmp);
    CHECK(rsp_timed_check(model, rsp_timed_path_sampler, p, 0.0, res.duration, 1e-3, &L, &chk, &err) == 0);
    CHECK_MSG(chk.ok, "%s", chk.reason);
    CHECK(chk.max_friction <= 0.05 && chk.max_friction > 0.03);
    L.mu = 0.03;
    CHECK(rsp_timed_check(model, rsp_timed_path_sampler, p, 0.0, res.duration, 1e-3, &L, &chk, &err) == 0);
    CHECK(!chk.ok && strstr(chk.reason, "friction"));

    /* 7. An infeasible path: the body 0.9 m outside its feet at rest. */
    {
        rsp_config_t c;
        rsp_model_nominal_config(model, &c);
        rsp_timed_path_clear(p);
        for (int i = 0; i <= 50; i++) {
            const double body[4] = {0.0, 0.0, 0.6, 0.0};
            double q[RSP_NUM_JOINTS];
            memcpy(q, c.q, sizeof q);
            q[0] += 0.2 * i / 50;
            CHECK(rsp_timed_path_add(p, body, q, 1u << RSP_LIMB_FR, 0, 0) == 0);
        }
        L = limits(1.0, 4.0, 1);
        CHECK(rsp_timed_path_solve(p, &L, RSP_TS_REST_TO_REST, 1, 0.0, &res, &err) == RSP_EUNREACHABLE);
        CHECK(strstr(err.message, "ZMP") != NULL);
    }

    /* 8. Bad input is refused. */
    L = limits(NAN, 4.0, 0);
    CHECK(rsp_timed_path_solve(p, &L, RSP_TS_REST_TO_REST, 1, 0.0, &res, &err) == RSP_EINVAL);
    L = limits(1.0, -1.0, 0);
    CHECK(rsp_timed_path_solve(p, &L, RSP_TS_REST_TO_REST, 1, 0.0, &res, &err) == RSP_EINVAL);
    {
        const double body[4] = {NAN, 0, 0, 0};
        double q[RSP_NUM_JOINTS] = {0};
        CHECK(rsp_timed_path_add(p, body, q, 0xF, 0, 0) == RSP_EINVAL);
    }

    rsp_timed_path_destroy(p);
    rsp_model_destroy(model);
    return rsp_test_finish("test_time_scaling");
}
