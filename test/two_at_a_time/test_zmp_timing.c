/* Phase-timing rules of the two-at-a-time gait: each rule's formula, the
 * gait-speed bookkeeping v = L / (2 (T_s + T_d)), the Drake floor, the sqrt
 * rule's shrinking swing (lift and lower dominate at small steps), names and
 * bad parameters. */
#include "rsp/rsp_zmp_timing.h"
#include "rsp_test.h"

#include <string.h>

int main(void)
{
    rsp_err_t err;
    rsp_zmp_timing_t t;
    rsp_zmp_phases_t ph;
    /* fixed */
    rsp_zmp_timing_default(&t, RSP_ZMP_TIMING_FIXED);
    CHECK_EQ_INT(rsp_zmp_timing_eval(&t, 0.3, &ph, &err), 0);
    CHECK_NEAR(ph.t_swing, 1.0, 0.0);
    CHECK_NEAR(ph.t_transfer, 0.5, 0.0);
    CHECK_NEAR(ph.t_lift, 0.3, 1e-15);
    CHECK_NEAR(ph.cycle, 3.0, 1e-15);
    CHECK_NEAR(ph.speed, 0.1, 1e-15);
    /* foot speed: long steps follow the foot path, short ones the floor */
    rsp_zmp_timing_default(&t, RSP_ZMP_TIMING_FOOT_SPEED);
    CHECK_EQ_INT(rsp_zmp_timing_eval(&t, 0.6, &ph, &err), 0);
    const double up = sqrt(0.09 * 0.09 + 0.06 * 0.06) / 0.25;
    CHECK_NEAR(ph.t_swing, 2.0 * up + 0.42 / 0.25, 1e-12);
    CHECK_NEAR(ph.t_lift, up, 1e-12);
    CHECK_NEAR(ph.t_transfer, 1.0, 0.0);
    CHECK_EQ_INT(rsp_zmp_timing_eval(&t, 0.05, &ph, &err), 0);
    CHECK_NEAR(ph.t_swing, 0.75, 0.0);
    /* sqrt: T_s ~ sqrt(L), so the lift share of a fixed height shrinks */
    rsp_zmp_timing_default(&t, RSP_ZMP_TIMING_SQRT);
    rsp_zmp_phases_t a, b;
    CHECK_EQ_INT(rsp_zmp_timing_eval(&t, 0.04, &a, &err), 0);
    CHECK_EQ_INT(rsp_zmp_timing_eval(&t, 0.16, &b, &err), 0);
    CHECK_NEAR(b.t_swing / a.t_swing, 2.0, 1e-12);
    CHECK_NEAR(a.t_transfer, 0.5 * a.t_swing, 1e-15);
    CHECK_NEAR(a.t_lift, 0.3 * a.t_swing, 1e-15);
    /* the lift speed needed, H / t_lift, grows as L shrinks */
    CHECK(t.step_height / a.t_lift > 1.9 * t.step_height / b.t_lift);
    /* speed ~ sqrt(L) */
    CHECK_NEAR(b.speed / a.speed, 2.0, 1e-12);
    /* names */
    rsp_zmp_timing_rule_t r;
    CHECK_EQ_INT(rsp_zmp_timing_from_name("foot-speed", &r), 0);
    CHECK_EQ_INT((int)r, RSP_ZMP_TIMING_FOOT_SPEED);
    CHECK(!strcmp(rsp_zmp_timing_name(RSP_ZMP_TIMING_SQRT), "sqrt"));
    CHECK_EQ_INT(rsp_zmp_timing_from_name("drake", &r), RSP_EINVAL);
    char buf[160];
    rsp_zmp_timing_describe(&t, buf, sizeof buf);
    CHECK(strstr(buf, "sqrt") != NULL && strstr(buf, "3.698") != NULL);
    /* bad input */
    CHECK_EQ_INT(rsp_zmp_timing_eval(&t, 0.0, &ph, &err), RSP_EINVAL);
    CHECK_EQ_INT(rsp_zmp_timing_eval(&t, NAN, &ph, &err), RSP_EINVAL);
    t.share = 0.6;
    CHECK_EQ_INT(rsp_zmp_timing_eval(&t, 0.1, &ph, &err), RSP_EINVAL);
    CHECK(strstr(err.message, "share") != NULL);
    rsp_zmp_timing_default(&t, RSP_ZMP_TIMING_FIXED);
    t.rule = (rsp_zmp_timing_rule_t)7;
    CHECK_EQ_INT(rsp_zmp_timing_eval(&t, 0.1, &ph, &err), RSP_EINVAL);
    return rsp_test_finish("test_zmp_timing");
}
