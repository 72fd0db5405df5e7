/* The two-at-a-time gait (rsp_zmp_gait.h; Ha & Byl sec. II.B, Fig. 4, eq. (2)):
 * the plan's properties on our model at the calibrated timing: stance feet
 * fixed, flat and upright, swing feet lifted and lowered vertically by H, the
 * speed L / cycle, the nominal COB-to-COM map monotonic, the true ZMP close
 * to the cart-table ZMP (paper: bias under 1 mm, 1.8 cm standard deviation)
 * and inside the support, the steady cycle periodic, sampling consistent,
 * and every bad input refused. */
#include "rsp/rsp_kinematics.h"
#include "rsp/rsp_zmp_gait.h"
#include "rsp/rsp_zmp_reference.h"
#include "rsp_test.h"
#include "support/gait_table.h"

#include <stdlib.h>
#include <string.h>

static void sole_world(const rsp_model_t *m, const double body[2], double body_z, const double *q, int l,
                       double out[3], double axis[3])
{
    rsp_limb_frames_t f;
    rsp_limb_fk(m, (rsp_limb_t)l, &q[7 * l], &f);
    out[0] = f.sole[0] + body[0];
    out[1] = f.sole[1] + body[1];
    out[2] = f.sole[2] + body_z;
    axis[0] = f.R[6][0];
    axis[1] = f.R[6][3];
    axis[2] = f.R[6][6];
}

int main(void)
{
    test_gait_fixture_t fx;
    CHECK(test_gait_fixture_open(&fx) == 0);
    if (!fx.table)
        return rsp_test_finish("test_zmp_gait");
    rsp_model_t *m = fx.model;
    rsp_ik_table_t *T = fx.table;
    rsp_err_t err;
    rsp_zmp_plan_t *p = NULL;
    CHECK_EQ_INT(rsp_zmp_plan_create(m, T, 20000, &p, &err), 0);
    rsp_zmp_gait_params_t P;
    rsp_zmp_gait_params_default(&P);
    P.step_length = 0.11;
    P.legs.v_max = 1.2;
    rsp_zmp_gait_report_t r;
    CHECK_EQ_INT(rsp_zmp_plan_build(p, &P, &r, &err), 0);
    CHECK_MSG(r.feasible && r.within_limit, "plan: %s", r.reason);
    /* speed L / (2 (T_s + T_d)); ft/min */
    CHECK_NEAR(r.phases.cycle, 2.0 * (r.phases.t_swing + r.phases.t_transfer), 1e-12);
    CHECK_NEAR(r.speed_mps, 0.11 / r.phases.cycle, 1e-12);
    CHECK_NEAR(r.speed_ftmin, r.speed_mps * 60.0 / 0.3048, 1e-9);
    /* the calibrated rule: the need at L = 0.11 m is the paper's 1.1 rad/s */
    CHECK_NEAR(r.peak_joint_speed_steady, 1.10, 0.01);
    CHECK(r.peak_joint_speed >= r.peak_joint_speed_steady);
    /* the nominal map: monotonic, the COM about 1.5 cm ahead of the COB */
    CHECK(r.map_min_slope > 0.9);
    CHECK(r.map_off_min > 0.0 && r.map_off_max < 0.05);
    CHECK(r.z_c > 0.55 && r.z_c < 0.65);
    const double *mb;
    const double(*moff)[3];
    CHECK_EQ_INT(rsp_zmp_plan_map(p, &mb, &moff), RSP_ZMP_MAP_SAMPLES + 1);
    CHECK_NEAR(mb[RSP_ZMP_MAP_SAMPLES] - mb[0], 0.11, 1e-12);
    CHECK_NEAR(moff[RSP_ZMP_MAP_SAMPLES][0], moff[0][0], 1e-9); /* periodic */
    /* true ZMP vs cart-table: a few mm of bias, about 1 cm of spread, inside
     * the support (foot discs) with margin; the preview tracks the reference */
    CHECK(fabs(r.zmp_bias[0]) < 0.01 && fabs(r.zmp_bias[1]) < 0.005);
    CHECK(r.zmp_std[0] > 0.002 && r.zmp_std[0] < 0.025);
    CHECK(r.min_zmp_margin > 0.02);
    CHECK(r.preview_error < 0.002);
    CHECK(r.com_map_error_nominal < 0.03);
    CHECK(r.min_clearance > P.legs.coll_margin);
    CHECK(r.periodicity < 1e-4);

    /* Dense samples: stance feet fixed, flat (sole on z = 0) and upright;
     * swing feet go straight up by H and straight down. */
    rsp_zmp_dense_t d;
    const int n = rsp_zmp_plan_dense(p, &d);
    CHECK_EQ_INT(n, r.samples);
    double body_z = 0.0;
    {
        double q[RSP_NUM_JOINTS], body[4];
        CHECK_EQ_INT(rsp_zmp_plan_sample(p, 0.0, q, body, NULL, NULL), 0);
        body_z = body[2];
    }
    double slip = 0.0, flat = 0.0, tilt = 0.0, top = 0.0, lift_dx = 0.0;
    int swings = 0;
    for (int l = 0; l < 4; l++) {
        double prev[3] = {0, 0, 0}, liftoff[3] = {0, 0, 0};
        int prev_ground = 0;
        for (int k = 0; k < n; k++) {
            double s[3], ax[3];
            sole_world(m, d.body[k], body_z, d.q[k], l, s, ax);
            tilt = fmax(tilt, hypot(ax[0], ax[1]));
            unsigned mask = 0;
            double qk[RSP_NUM_JOINTS], bk[4];
            CHECK_EQ_INT(rsp_zmp_plan_sample(p, d.t[k], qk, bk, NULL, &mask), 0);
            const int ground = (mask >> l) & 1u;
            if (ground) {
                flat = fmax(flat, fabs(s[2]));
                if (prev_ground)
                    slip = fmax(slip, hypot(s[0] - prev[0], s[1] - prev[1]));
            } else {
                if (prev_ground) {
                    memcpy(liftoff, prev, sizeof liftoff);
                    swings++;
                }
                top = fmax(top, s[2]);
                /* below half height the foot is in its vertical lift or lower */
                if (s[2] < 0.5 * P.legs.step_height) {
                    const double dx = fabs(s[0] - liftoff[0]), dx2 = fabs(s[0] - liftoff[0] - 0.11);
                    lift_dx = fmax(lift_dx, fmin(dx, dx2));
                }
            }
            memcpy(prev, s, sizeof prev);
            prev_ground = ground;
        }
    }
    CHECK_MSG(slip < 1e-6, "stance slip %.3g m", slip);
    CHECK_MSG(flat < 1e-6, "stance sole height %.3g m", flat);
    CHECK_MSG(tilt < 1e-6, "foot axis tilt %.3g", tilt);
    CHECK_NEAR(top, P.legs.step_height, 1e-6);
    CHECK_MSG(lift_dx < 1e-6, "lift/lower not vertical: %.3g m", lift_dx);
    CHECK_EQ_INT(swings, 4 * P.cycles);
    /* phases and stance masks: pair A (FR, RL) up in swing A */
    int seen_a = 0;
    for (int k = 0; k < n; k++)
        if (d.phase[k] == RSP_ZMP_PHASE_SWING_A && d.t[k] > 2.0 && !seen_a) {
            unsigned mask;
            int ph;
            double q[RSP_NUM_JOINTS], body[4];
            CHECK_EQ_INT(rsp_zmp_plan_sample(p, d.t[k], q, body, &ph, &mask), 0);
            CHECK_EQ_INT(ph, RSP_ZMP_PHASE_SWING_A);
            seen_a = 1;
            /* pair A (FR, RL) is up: only FL and RR stand */
            CHECK_EQ_INT((int)mask, (1 << RSP_LIMB_FL) | (1 << RSP_LIMB_RR));
        }
    CHECK(seen_a);
    /* sampling: linear between samples, so no joint exceeds the plan's peak */
    double worst = 0.0, qa[RSP_NUM_JOINTS], qb[RSP_NUM_JOINTS], ba[4], bb[4];
    const double dur = rsp_zmp_plan_duration(p);
    CHECK_NEAR(dur, r.duration, 1e-12);
    CHECK_EQ_INT(rsp_zmp_plan_sample(p, 0.0, qa, ba, NULL, NULL), 0);
    for (int i = 1; i <= 4000; i++) {
        const double t = dur * i / 4000.0;
        CHECK_EQ_INT(rsp_zmp_plan_sample(p, t, qb, bb, NULL, NULL), 0);
        for (int j = 0; j < RSP_NUM_JOINTS; j++)
            worst = fmax(worst, fabs(qb[j] - qa[j]) / (dur / 4000.0));
        memcpy(qa, qb, sizeof qa);
    }
    CHECK(worst <= r.peak_joint_speed * (1.0 + 1e-9));
    CHECK_EQ_INT(rsp_zmp_plan_sample(p, -0.1, qa, ba, NULL, NULL), RSP_EINVAL);
    CHECK_EQ_INT(rsp_zmp_plan_sample(p, dur + 0.1, qa, ba, NULL, NULL), RSP_EINVAL);
    CHECK_EQ_INT(rsp_zmp_plan_sample(p, NAN, qa, ba, NULL, NULL), RSP_EINVAL);
    /* the body ends near cycles * L behind the COM's rest point */
    CHECK_NEAR(d.body[n - 1][0] + r.map_off_min, P.cycles * 0.11, 0.005);

    /* Deterministic: the same build gives the same bits. */
    double *q1 = malloc(sizeof(double) * RSP_NUM_JOINTS * (size_t)n);
    CHECK(q1 != NULL);
    if (q1) {
        memcpy(q1, d.q, sizeof(double) * RSP_NUM_JOINTS * (size_t)n);
        rsp_zmp_gait_report_t r2;
        CHECK_EQ_INT(rsp_zmp_plan_build(p, &P, &r2, &err), 0);
        rsp_zmp_plan_dense(p, &d);
        CHECK(!memcmp(q1, d.q, sizeof(double) * RSP_NUM_JOINTS * (size_t)n));
        free(q1);
    }

    /* COB corrections by the plan's own COM: the COM follows the preview and
     * the ZMP bias drops under the paper's 1 mm. */
    rsp_zmp_gait_params_t Pc = P;
    Pc.com_iterations = 2;
    Pc.legs.v_max = 2.0;
    CHECK_EQ_INT(rsp_zmp_plan_build(p, &Pc, &r, &err), 0);
    CHECK_MSG(r.feasible, "corrected plan: %s", r.reason);
    CHECK(r.com_map_error < 0.1 * r.com_map_error_nominal);
    CHECK(fabs(r.zmp_bias[0]) < 0.001);

    /* Infeasible and out-of-limit plans say why. */
    P.step_length = 0.40;
    CHECK_EQ_INT(rsp_zmp_plan_build(p, &P, &r, &err), 0);
    CHECK(!r.feasible && strstr(r.reason, "reach") != NULL);
    CHECK(isnan(rsp_zmp_plan_duration(p)));
    CHECK_EQ_INT(rsp_zmp_plan_sample(p, 0.0, qa, ba, NULL, NULL), RSP_EINVAL);
    P.step_length = 0.11;
    P.legs.v_max = 0.9;
    CHECK_EQ_INT(rsp_zmp_plan_build(p, &P, &r, &err), 0);
    CHECK(r.feasible && !r.within_limit && strstr(r.reason, "above the limit") != NULL);

    /* Bad input: refused with a message, the plan left unusable. */
    rsp_zmp_gait_params_t B;
#define REFUSE(stmt, word)                                                                                      \
    do {                                                                                                        \
        rsp_zmp_gait_params_default(&B);                                                                        \
        stmt;                                                                                                   \
        rsp_err_clear(&err);                                                                                    \
        CHECK_EQ_INT(rsp_zmp_plan_build(p, &B, &r, &err), RSP_EINVAL);                                          \
        CHECK_MSG(strstr(err.message, word) != NULL, "'%s' lacks '%s'", err.message, word);                     \
    } while (0)
    REFUSE(B.legs.v_max = 0.0, "v_max");
    REFUSE(B.legs.v_max = NAN, "v_max");
    REFUSE(B.step_length = 0.0, "step length");
    REFUSE(B.step_length = 2.0, "step length");
    REFUSE(B.step_length = NAN, "step length");
    REFUSE(B.legs.family = 3, "family");
    REFUSE(B.timing.step_height = 0.1, "step height");
    REFUSE(B.cycles = 0, "cycles");
    REFUSE(B.t_start = -1.0, "t_start");
    REFUSE(B.stance_y = 0.3, "stance_y");
    REFUSE(B.zmp_margin = NAN, "zmp_margin");
    REFUSE(B.com_iterations = 11, "com_iterations");
    REFUSE(B.preview.dt = 0.0, "dt");
    rsp_zmp_gait_params_default(&B);
    CHECK_EQ_INT(rsp_zmp_plan_build(p, NULL, &r, &err), RSP_EINVAL);
    /* capacity */
    rsp_zmp_plan_t *small = NULL;
    CHECK_EQ_INT(rsp_zmp_plan_create(m, T, 100, &small, &err), 0);
    CHECK_EQ_INT(rsp_zmp_plan_build(small, &B, &r, &err), RSP_ERANGE);
    CHECK(strstr(err.message, "capacity") != NULL);
    rsp_zmp_plan_destroy(small);
    CHECK_EQ_INT(rsp_zmp_plan_create(m, T, 1, &small, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_zmp_plan_create(NULL, T, 1000, &small, &err), RSP_EINVAL);

    rsp_zmp_plan_destroy(p);
    test_gait_fixture_close(&fx);
    return rsp_test_finish("test_zmp_gait");
}
