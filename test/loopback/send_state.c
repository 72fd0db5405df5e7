/* Test helper for the loopback tests: publishes robot_state_t as a rogue or
 * broken robot would, for the daemon's trust checks.
 *   rsp_test_send_state [--url URL] [--rate HZ] [--seconds S] [--robot-id N] [--q RAD] [--echo N]
 * Joints: the nominal stance N1, or every joint at --q RAD; body at the
 * nominal height; setpoint_seq --echo N (default 0); robot_id --robot-id N
 * (default the pid). Publishes at --rate (default 20) for --seconds (default
 * 1), then exits 0. */
#include "rsp/rsp_model.h"
#include "rsp/rsp_physics.h"
#include "rsp_robot_state_t.h"

#include <lcm/lcm.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

int main(int argc, char **argv)
{
    const char *url = NULL;
    double rate = 20.0, seconds = 1.0, q = 0.0;
    int have_q = 0;
    long long id = getpid(), echo = 0;
    for (int i = 1; i + 1 < argc; i += 2) {
        const char *a = argv[i], *v = argv[i + 1];
        if (!strcmp(a, "--url"))
            url = v;
        else if (!strcmp(a, "--rate"))
            rate = strtod(v, NULL);
        else if (!strcmp(a, "--seconds"))
            seconds = strtod(v, NULL);
        else if (!strcmp(a, "--robot-id"))
            id = strtoll(v, NULL, 10);
        else if (!strcmp(a, "--q"))
            q = strtod(v, NULL), have_q = 1;
        else if (!strcmp(a, "--echo"))
            echo = strtoll(v, NULL, 10);
        else {
            fprintf(stderr, "send_state: unknown argument '%s'\n", a);
            return 2;
        }
    }
    rsp_model_params_t mp;
    rsp_model_params_default(&mp);
    rsp_model_t *model = NULL;
    rsp_err_t err;
    if (rsp_model_create(&mp, &model, &err))
        return 1;
    rsp_config_t c;
    rsp_model_nominal_config(model, &c);
    rsp_robot_state_t m;
    memset(&m, 0, sizeof m);
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        m.q[j] = have_q ? q : c.q[j];
    m.body[2] = rsp_model_nominal_height(model);
    m.robot_id = id;
    m.setpoint_seq = echo;
    m.stance_mask = 15;
    rsp_model_destroy(model);
    lcm_t *l = lcm_create(url);
    if (!l) {
        fprintf(stderr, "send_state: lcm_create failed\n");
        return 1;
    }
    const double end = now() + seconds;
    for (long long k = 1; now() < end; k++) {
        m.utime = (int64_t)(now() * 1e6);
        m.seq = k;
        if (rsp_robot_state_t_publish(l, "RSP_ROBOT_STATE", &m) != 0) {
            fprintf(stderr, "send_state: publish failed\n");
            lcm_destroy(l);
            return 1;
        }
        usleep((useconds_t)(1e6 / rate));
    }
    lcm_destroy(l);
    return 0;
}
