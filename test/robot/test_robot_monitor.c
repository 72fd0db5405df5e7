/* Unit test of the fake robot's judge of joint acceleration
 * (tools/rsp-fake-robot/monitor.h): a 500 Hz stream of one joint braking
 * from 1 rad/s is judged against the robot's limit and the setpoint's own
 * lower amax; a braking above either is counted, one within is not, and a
 * hold that jumps (a resync) is not judged. */
#include "monitor.h"
#include "rsp_test.h"

#include <math.h>
#include <string.h>

#define DT 0.002

/* A stream for request id: joint 0 at 1 rad/s, braking at decel from step
 * 50 to rest, holding after; amax carried by every setpoint. */
static long long brake_stream(const rsp_model_t *m, double robot_limit, double decel, double amax, int64_t id)
{
    fr_params_t p;
    memset(&p, 0, sizeof p);
    p.slip_tol = 1.0;
    p.zmp_margin = -10.0;
    p.joint_accel_limit = robot_limit;
    fr_monitor_t mon;
    rsp_err_t err;
    if (fr_monitor_init(&mon, m, &p, &err))
        return -1;
    rsp_config_t c;
    rsp_model_nominal_config(m, &c);
    double q = c.q[0], v = 1.0;
    for (int k = 0; k < 200; k++) {
        rsp_joint_setpoint_t sp;
        memset(&sp, 0, sizeof sp);
        sp.utime = 1000000 + 2000 * k;
        sp.seq = k + 1;
        sp.request_id = id;
        memcpy(sp.q, c.q, sizeof sp.q);
        sp.q[0] = q;
        memcpy(sp.body, c.base_pos, 3 * sizeof(double));
        sp.stance_mask = 0xf;
        sp.vmax = 2.0;
        sp.amax = amax;
        fr_monitor_add(&mon, &sp);
        if (k >= 50)
            v = fmax(0.0, v - decel * DT);
        q += v * DT * 0.1; /* a tenth of the speed: stays inside the joint limits */
    }
    const long long n = mon.violations[FR_V_ACCEL];
    fr_monitor_free(&mon);
    return n;
}

int main(void)
{
    rsp_model_params_t mp;
    rsp_model_params_default(&mp);
    rsp_model_t *m = NULL;
    rsp_err_t err;
    CHECK_EQ_INT(rsp_model_create(&mp, &m, &err), 0);
    /* the joint moves at 0.1 rad/s braking at decel / 10 */
    CHECK_EQ_INT((int)brake_stream(m, 20.0, 150.0, 0.0, 7), 0);  /* 15 rad/s^2 < 20 */
    CHECK(brake_stream(m, 20.0, 250.0, 0.0, 7) > 0);            /* 25 > 20: the robot's limit */
    CHECK(brake_stream(m, 20.0, 150.0, 10.0, 7) > 0);           /* 15 > the setpoint's amax 10 */
    CHECK(brake_stream(m, 20.0, 250.0, 30.0, 7) > 0);           /* a setpoint's amax 30 cannot raise 20 */
    CHECK_EQ_INT((int)brake_stream(m, 20.0, 5000.0, 0.0, 0), 0); /* holding (request 0): a resync's jump */
    rsp_model_destroy(m);
    return rsp_test_finish("test_robot_monitor");
}
