/* Unit test of the braking stops (rspd_stops.h) of a two-at-a-time plan at
 * 1.3 rad/s and 20 rad/s^2. Every stop, played as the setpoint loop plays
 * it (the plan on its own clock up to t0, then the kept plan times), passes
 * the tests' own 1 ms check (test/support/timed_motion.h, not the core's):
 * joint speed <= vmax, acceleration <= amax, the true ZMP inside the
 * support; it ends at rest with four feet down, and the stops leave the
 * plan in order. The linear clock ramps the loop took before, to the same
 * rests, break the acceleration limit under the same check. */
#include "rspd_stops.h"

#include "rsp/rsp_zmp_optimal.h"
#include "rsp_test.h"
#include "support/gait_table.h"
#include "support/timed_motion.h"

#include <math.h>
#include <string.h>

#define VMAX 1.3
#define AMAX 20.0

typedef struct played {
    const rsp_zmp_plan_t *plan;
    const double *tab; /* NULL: a linear ramp of length R from t0 */
    int len;
    double t0, R;
} played_t;

static double played_time(const played_t *m, double tau)
{
    if (m->tab)
        return rspd_stop_plan_time(m->tab, m->len, tau);
    if (tau <= 0.0)
        return m->t0 + tau;
    const double u = fmin(tau, m->R);
    return m->t0 + u - u * u / (2.0 * m->R);
}

static int played_sampler(void *ctx, double tau, rsp_config_t *c, unsigned *stance)
{
    const played_t *m = ctx;
    double body[4];
    memset(c, 0, sizeof *c);
    c->base_R[0] = c->base_R[4] = c->base_R[8] = 1.0;
    const double T = rsp_zmp_plan_duration(m->plan);
    if (rsp_zmp_plan_sample(m->plan, fmin(fmax(played_time(m, tau), 0.0), T), c->q, body, NULL, stance))
        return -1;
    memcpy(c->base_pos, body, 3 * sizeof body[0]);
    return 0;
}

int main(void)
{
    test_gait_fixture_t fx;
    CHECK(test_gait_fixture_open(&fx) == 0);
    if (!fx.table)
        return rsp_test_finish("test_rspd_stops");
    rsp_err_t err;
    rsp_zmp_plan_t *search = NULL, *p = NULL;
    CHECK_EQ_INT(rsp_zmp_plan_create(fx.model, fx.table, 12000, &search, &err), 0);
    CHECK_EQ_INT(rsp_zmp_plan_create(fx.model, fx.table, 20000, &p, &err), 0);
    rsp_zmp_gait_params_t P;
    rsp_zmp_gait_params_default(&P);
    P.legs.v_max = VMAX;
    P.legs.a_max = AMAX;
    rsp_zmp_optimal_params_t o;
    rsp_zmp_optimal_params_default(&o);
    o.max_evals = 12;
    rsp_zmp_optimal_result_t res;
    CHECK_EQ_INT(rsp_zmp_optimal_search(search, &P, &o, &res, &err), 0);
    CHECK_MSG(res.found, "%s", res.reason);
    rsp_zmp_optimal_apply(&res, &o, &P);
    P.cycles = 3;
    rsp_zmp_gait_report_t r;
    CHECK_EQ_INT(rsp_zmp_plan_build(p, &P, &r, &err), 0);
    CHECK_MSG(r.feasible && r.within_limit && r.timed, "%s", r.reason);

    rspd_stop_finder_t *f = NULL;
    CHECK_EQ_INT(rspd_stop_finder_create(fx.model, &f, &err), 0);
    static rspd_stops_t st;
    rspd_stops_report_t rep;
    rsp_ts_limits_t L;
    rsp_ts_limits_default(&L);
    L.v_max = VMAX;
    L.a_max = AMAX;
    L.zmp_margin = P.ts_zmp_margin;
    L.mu = P.mu;
    L.zmp_check_margin = RSPD_STOP_ZMP_MARGIN;
    L.clearance = NAN;
    CHECK_EQ_INT(rspd_stops_find(f, rsp_zmp_plan_timed_path(p), 0, &L, &st, &rep, &err), 0);
    printf("%d windows, %d stops (%d solves, %d checks), braking %.3f-%.3f s, peak %.2f rad/s^2, %.3f s\n",
           rep.windows, rep.verified, rep.solves, rep.checks, rep.brake_min, rep.brake_max, rep.peak_accel,
           rep.seconds);
    CHECK(rep.windows >= 4);
    CHECK(st.n == rep.verified && st.n >= rep.windows - 1);
    CHECK(rep.peak_accel <= AMAX);

    double worst_a = 0.0, worst_v = 0.0, least_zmp = INFINITY;
    for (int k = 0; k < st.n; k++) {
        const double *tab = st.plan + st.off[k];
        const int len = st.len[k];
        CHECK(tab[0] == st.t0[k]);
        CHECK(k == 0 || st.t0[k] > st.t0[k - 1]);
        for (int j = 1; j < len; j++)
            CHECK(tab[j] >= tab[j - 1]);
        /* at rest: the last millisecond moves the plan by a hair */
        CHECK(len < 2 || tab[len - 1] - tab[len - 2] < 0.05 * RSPD_STOP_DT);
        double q[RSP_NUM_JOINTS], body[4];
        unsigned stance = 0;
        CHECK_EQ_INT(rsp_zmp_plan_sample(p, tab[len - 1], q, body, NULL, &stance), 0);
        CHECK_MSG((stance & 0xfu) == 0xfu, "stop %d rests with stance 0x%x", k, stance);
        played_t m = {p, tab, len, st.t0[k], 0.0};
        double vpk, apk, zmin;
        test_check_1ms(fx.model, played_sampler, &m, -0.01, (len - 1) * RSPD_STOP_DT + 0.01, &vpk, &apk, &zmin);
        worst_v = fmax(worst_v, vpk);
        worst_a = fmax(worst_a, apk);
        least_zmp = fmin(least_zmp, zmin);
    }
    printf("played stops: peak %.4f rad/s, %.3f rad/s^2, true ZMP %.4f m inside\n", worst_v, worst_a, least_zmp);
    CHECK(worst_v <= VMAX * (1 + 1e-3));
    CHECK(worst_a <= AMAX * (1 + 1e-2));
    CHECK(least_zmp > 0.0);

    /* The loop's former stop: the clock rate falling linearly to 0 over
     * 50 ms (one of its ramp lengths), ending at the same rests, breaks
     * a_max. */
    double ramp_a = 0.0;
    for (int k = 0; k < st.n; k++) {
        const double te = st.plan[st.off[k] + st.len[k] - 1], R = 0.05;
        played_t m = {p, NULL, 0, te - 0.5 * R, R};
        double vpk, apk, zmin;
        test_check_1ms(fx.model, played_sampler, &m, -0.01, R + 0.01, &vpk, &apk, &zmin);
        ramp_a = fmax(ramp_a, apk);
    }
    printf("linear 50 ms ramps to the same rests: peak %.3f rad/s^2\n", ramp_a);
    CHECK(ramp_a > AMAX * 1.05);

    rspd_stop_finder_destroy(f);
    rsp_zmp_plan_destroy(search);
    rsp_zmp_plan_destroy(p);
    test_gait_fixture_close(&fx);
    return rsp_test_finish("test_rspd_stops");
}
