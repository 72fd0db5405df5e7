/* The moving-body crawl cycle (rsp_crawl.h, swing_advance > 0): the body
 * advances b during each swing, the stride is D + b and eq. (4) runs over
 * it; the stance feet stay fixed in the world while the body moves; the
 * cycle is periodic; at 1 ms (this test's own check) every joint keeps
 * v_max and a_max and the true ZMP stays inside the support, which without
 * the balance constraint it leaves; no shift at all (b = D / 3) is refused
 * by the timing at the rest point between two swings; b past D / 3 is bad
 * input; the boxes the FR swing sees sweep by b. */
#include "rsp/rsp_crawl.h"
#include "rsp/rsp_crawl_planner.h"
#include "rsp/rsp_ik.h"
#include "rsp_test.h"
#include "support/crawl_paths.h"
#include "support/default_model.h"
#include "support/timed_motion.h"

#include <string.h>

/* Over two cycles at 2 ms: the worst stance-sole drift in the world while
 * a phase keeps the foot down, and the body's least and largest advance
 * within the FR swing (phase 1). */
static void walk(const rsp_model_t *m, const rsp_crawl_plan_t *plan, double T, double *drift, double *swing_dx)
{
    double fixed[4][3], x0 = NAN;
    int prev_phase = -1;
    unsigned prev_mask = 0;
    *drift = 0.0;
    *swing_dx = 0.0;
    for (int k = 0; k * 0.002 <= 2.0 * T; k++) {
        double q[28], b[4];
        int ph;
        unsigned mask;
        CHECK_EQ_INT(rsp_crawl_plan_sample(plan, k * 0.002, q, b, &ph, &mask), 0);
        if (ph == 1 && prev_phase != 1)
            x0 = b[0];
        if (ph == 1)
            *swing_dx = fmax(*swing_dx, b[0] - x0);
        for (int l = 0; l < 4; l++) {
            if (!(mask >> l & 1u))
                continue;
            rsp_limb_frames_t f;
            rsp_limb_fk(m, (rsp_limb_t)l, &q[7 * l], &f);
            const double s[3] = {f.sole[0] + b[0], f.sole[1] + b[1], f.sole[2] + b[2]};
            if (k == 0 || ph != prev_phase || !(prev_mask >> l & 1u)) {
                memcpy(fixed[l], s, sizeof s);
                continue;
            }
            const double d = sqrt((s[0] - fixed[l][0]) * (s[0] - fixed[l][0]) +
                                  (s[1] - fixed[l][1]) * (s[1] - fixed[l][1]) + s[2] * s[2]);
            *drift = fmax(*drift, d);
        }
        prev_phase = ph;
        prev_mask = mask;
    }
}

int main(void)
{
    rsp_model_t *m = test_default_model();
    CHECK(m != NULL);
    if (!m)
        return rsp_test_finish("test_crawl_moving");
    rsp_err_t err;
    rsp_crawl_plan_t *plan = NULL;
    CHECK_EQ_INT(rsp_crawl_plan_create(m, 1 << 15, &plan, &err), 0);
    rsp_swing_path_t path;
    rsp_crawl_params_t P;
    double D, b;
    test_moving_setup(&path, &P, &D, &b);

    /* The paper's cycle at the same limits, for comparison. */
    rsp_crawl_report_t rp, r;
    CHECK_EQ_INT(rsp_crawl_plan_build(m, &P, &path, NULL, plan, &rp, &err), 0);
    CHECK_MSG(rp.feasible, "%s", rp.reason);
    CHECK(rp.swing_advance == 0.0 && rp.stride == rp.step_length);

    P.swing_advance = b;
    CHECK_EQ_INT(rsp_crawl_plan_build(m, &P, &path, NULL, plan, &r, &err), 0);
    CHECK_MSG(r.feasible, "%s", r.reason);
    printf("D %.3f m, b %.4f m: stride %.4f m, swing %.3f s, shifts %.3f s, cycle %.3f s, %.2f ft/min "
           "(paper's cycle %.2f ft/min, shifts %.3f s); ZMP %.4f m inside\n",
           r.step_length, r.swing_advance, r.stride, r.t_swing, r.t_shift_total, r.cycle_time, r.speed_ftmin,
           rp.speed_ftmin, rp.t_shift_total, r.min_zmp_margin);
    CHECK_NEAR(r.step_length, D, 1e-12);
    CHECK_NEAR(r.stride, D + b, 1e-12);
    CHECK_NEAR(r.speed_mps, r.stride / r.cycle_time, 1e-12);
    CHECK_NEAR(rsp_crawl_plan_step_length(plan), r.stride, 1e-12);
    CHECK(r.t_shift_total < 0.2 * rp.t_shift_total);
    CHECK(r.speed_mps > 1.3 * rp.speed_mps);
    CHECK(r.timed_checked && r.min_zmp_margin >= 0.99 * RSP_CRAWL_MOVING_ZMP_MARGIN);
    CHECK_NEAR(r.zmp_margin, RSP_CRAWL_MOVING_ZMP_MARGIN, 0.0);

    /* Periodic, the body a stride on per cycle and b on in the FR swing,
     * the stance feet fixed in the world and on the ground. */
    const double T = r.cycle_time;
    double advance = NAN;
    CHECK(test_crawl_period_gap(plan, T, &advance) < 1e-6);
    CHECK_NEAR(advance, r.stride, 1e-12);
    double drift, swing_dx;
    walk(m, plan, T, &drift, &swing_dx);
    printf("stance sole drift %.2e m, body advance in the FR swing %.4f m\n", drift, swing_dx);
    CHECK_MSG(drift < 1e-4, "stance sole drift %.3g m", drift);
    CHECK_NEAR(swing_dx, b, 0.002);

    /* This test's own 1 ms check: limits and the true ZMP. */
    double vpk, apk, zmin;
    test_check_1ms(m, test_sample_crawl, plan, T, 3.0 * T, &vpk, &apk, &zmin);
    printf("1 ms: %.4f rad/s, %.3f rad/s^2, ZMP %.4f m inside\n", vpk, apk, zmin);
    CHECK(vpk <= P.swing.v_max * (1 + 1e-9) && vpk > 0.99 * P.swing.v_max);
    CHECK(apk <= P.swing.a_max * (1 + 1e-9));
    CHECK(zmin > 0.5 * RSP_CRAWL_MOVING_ZMP_MARGIN);

    /* The check catches the bad case: without the balance constraint the
     * same moving cycle, timed by the limits alone, puts the ZMP outside. */
    rsp_crawl_params_t Q = P;
    Q.balance = 0;
    CHECK_EQ_INT(rsp_crawl_plan_build(m, &Q, &path, NULL, plan, &r, &err), 0);
    CHECK(r.feasible);
    test_check_1ms(m, test_sample_crawl, plan, r.cycle_time, 3.0 * r.cycle_time, &vpk, &apk, &zmin);
    printf("no balance constraint: cycle %.3f s, ZMP %.3f m %s\n", r.cycle_time, fabs(zmin),
           zmin < 0 ? "outside" : "inside");
    CHECK(isfinite(zmin) && zmin < -0.005);

    /* No shift at all: the rest point between two swings would need the
     * ZMP in both triangles; the timing says it cannot. */
    Q = P;
    Q.swing_advance = D / 3.0;
    CHECK_EQ_INT(rsp_crawl_plan_build(m, &Q, &path, NULL, plan, &r, &err), 0);
    CHECK(!r.feasible);
    CHECK_MSG(strstr(r.reason, "ZMP") != NULL, "%s", r.reason);
    CHECK(r.t_shift_total == 0.0);

    /* Bad input: an advance the shifts cannot make up, or negative. */
    Q.swing_advance = D / 3.0 + 1e-6;
    CHECK_EQ_INT(rsp_crawl_plan_build(m, &Q, &path, NULL, plan, &r, &err), RSP_EINVAL);
    CHECK_MSG(strstr(err.message, "swing advance") != NULL, "%s", err.message);
    Q.swing_advance = -0.01;
    CHECK_EQ_INT(rsp_crawl_plan_build(m, &Q, &path, NULL, plan, &r, &err), RSP_EINVAL);
    Q.swing_advance = NAN;
    CHECK_EQ_INT(rsp_crawl_plan_build(m, &Q, &path, NULL, plan, &r, &err), RSP_EINVAL);

    /* The boxes as the FR swing sees them: in the moving cycle a box sweeps
     * back by b over the swing, so its FR-frame copy is b longer in x. */
    {
        rsp_crawl_params_t B = P;
        B.n_boxes = 1;
        B.box_center[0][0] = 1.5;
        B.box_center[0][1] = -0.5;
        B.box_center[0][2] = 0.05;
        B.box_half[0][0] = B.box_half[0][1] = B.box_half[0][2] = 0.05;
        rsp_swing_obstacles_t o_still, o_moving;
        for (int moving = 0; moving < 2; moving++) {
            B.swing_advance = moving ? b : 0.0;
            B.timed_check = 0;
            rsp_crawl_report_t rb;
            CHECK_EQ_INT(rsp_crawl_plan_build(m, &B, &path, NULL, plan, &rb, &err), 0);
            rsp_swing_obstacles_t *o = moving ? &o_moving : &o_still;
            memset(o, 0, sizeof *o);
            CHECK_EQ_INT(rsp_crawl_fr_boxes(plan, &B, o, &err), 0);
            CHECK_EQ_INT(o->n_boxes, 4);
        }
        /* the FR swing (the first copy): still, the box as the body sees it
         * at x = D / 4; moving, the box from the swing's start (body at the
         * first shift's (D - 3 b) / 4) to its end, b further back */
        const double cx = B.box_center[0][0], h = B.box_half[0][0];
        CHECK_NEAR(o_still.box_center[0][0], cx - 0.25 * D, 1e-12);
        CHECK_NEAR(o_still.box_half[0][0], h, 0.0);
        const double front = o_moving.box_center[0][0] + o_moving.box_half[0][0];
        const double back = o_moving.box_center[0][0] - o_moving.box_half[0][0];
        CHECK_NEAR(front, cx - 0.25 * (D - 3.0 * b) + h, 1e-12);
        CHECK_NEAR(back, cx - 0.25 * (D - 3.0 * b) - b - h, 1e-12);
        CHECK_NEAR(o_moving.box_half[0][1], o_still.box_half[0][1], 0.0);
        CHECK_NEAR(o_moving.box_half[0][2], o_still.box_half[0][2], 0.0);
    }

    rsp_crawl_plan_destroy(plan);
    rsp_model_destroy(m);
    return rsp_test_finish("test_crawl_moving");
}
