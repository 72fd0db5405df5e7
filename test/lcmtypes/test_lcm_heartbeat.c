/* The lcmtypes wiring: lcm-gen output for package rsp compiles, links and
 * round-trips through LCM's in-process memq:// transport (no network). */
#include "rsp_heartbeat_t.h"
#include "rsp_joint_setpoint_t.h"
#include "rsp_test.h"

#include <lcm/lcm.h>
#include <string.h>

static int received = 0;
static rsp_heartbeat_t last;
static char last_process[64];

static void on_beat(const lcm_recv_buf_t *rbuf, const char *channel, const rsp_heartbeat_t *msg,
                    void *user)
{
    (void)rbuf;
    (void)channel;
    (void)user;
    last = *msg;
    snprintf(last_process, sizeof last_process, "%s", msg->process);
    received++;
}

int main(void)
{
    lcm_t *lcm = lcm_create("memq://");
    CHECK(lcm != NULL);
    if (!lcm)
        return rsp_test_finish("test_lcm_heartbeat");
    rsp_heartbeat_t_subscription_t *sub = rsp_heartbeat_t_subscribe(lcm, "RSP_HEARTBEAT", on_beat, NULL);
    CHECK(sub != NULL);
    char name[] = "rsp-test", hash[] = "ae0c8da0";
    for (int i = 0; i < 3; i++) {
        rsp_heartbeat_t msg = {.utime = 1000 + i, .seq = i, .process = name, .pid = 42, .model_hash = hash};
        CHECK_EQ_INT(rsp_heartbeat_t_publish(lcm, "RSP_HEARTBEAT", &msg), 0);
    }
    for (int i = 0; i < 3; i++)
        CHECK(lcm_handle_timeout(lcm, 100) > 0);
    CHECK_EQ_INT(received, 3);
    CHECK_EQ_INT(last.seq, 2);
    CHECK_EQ_INT(last.utime, 1002);
    CHECK_EQ_INT(last.pid, 42);
    CHECK(strcmp(last_process, "rsp-test") == 0);
    /* Encoded size is fixed by the schema: a change to the message shows here. */
    rsp_heartbeat_t msg = {.utime = 1, .seq = 1, .process = name, .pid = 1, .model_hash = hash};
    /* hash, utime, seq, process, pid, model_hash, state, request_id,
     * num_tables (0 tables), 5 counters, 3 of the robot, 3 of the log and snapshots, the planner's restarts */
    CHECK_EQ_INT(rsp_heartbeat_t_encoded_size(&msg),
                 8 + 8 + 8 + (4 + 9) + 4 + (4 + 9) + 1 + 8 + 4 + 5 * 8 + 3 * 8 + 3 * 8 + 8);
    /* A joint setpoint must fit one UDP datagram (issue: under 1400 bytes). */
    rsp_joint_setpoint_t sp;
    memset(&sp, 0, sizeof sp);
    CHECK_EQ_INT(rsp_joint_setpoint_t_encoded_size(&sp), 8 + 5 * 8 + 2 * 28 * 8 + 4 * 8 + 3 + 2 * 8);
    CHECK(rsp_joint_setpoint_t_encoded_size(&sp) < 1400);
    rsp_heartbeat_t_unsubscribe(lcm, sub);
    lcm_destroy(lcm);
    return rsp_test_finish("test_lcm_heartbeat");
}
