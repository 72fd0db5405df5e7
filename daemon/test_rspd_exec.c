/* Unit test of the setpoint thread's staged start (rspd_exec.h): a plan
 * handed over with only its first configuration known starts the move
 * there at once; the robot then stands at the start until the plan is
 * finished, and a plan that fails or a stop meanwhile ends the request
 * there (ABORTED) with the robot held. And the resync of a held robot
 * moved by hand (RSPD_RESYNC_TOL), and of a robot that does not hold its
 * setpoint (RSPD_RESYNC_SETTLE_S: not chased). And the guard: a start past
 * a joint limit (a plan rspd's checks would refuse, put straight into the
 * slot) ends in the plan-independent brake, ABORTED for an internal cause,
 * counted, the robot held. The thread runs for real (500 Hz,
 * an in-process memq:// LCM); the checks wait for its events, bounded. */
#include "rspd_exec.h"
#include "rsp/rsp_clock.h"

#include "rsp_gait_request_t.h"
#include "rsp_heartbeat_t.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

static int failures;

#define CHECK(c)                                                                      \
    do {                                                                              \
        if (!(c)) {                                                                   \
            fprintf(stderr, "test_rspd_exec:%d: check failed: %s\n", __LINE__, #c); \
            failures++;                                                               \
        }                                                                             \
    } while (0)

static double robot_q[RSP_NUM_JOINTS];
static const double robot_body[4] = {0.0, 0.0, 0.5, 0.0};

/* Report the robot (as the LCM handler does) for s seconds of wall time,
 * collecting the thread's events into ev (at most n); their count. */
static int run_for(rspd_exec_t *e, double s, rspd_event_t *ev, int n)
{
    int k = 0;
    const double t_end = rsp_clock_s() + s;
    while (rsp_clock_s() < t_end) {
        rspd_exec_robot_state(e, 7, robot_q, robot_body);
        rspd_event_t x;
        while (rspd_exec_next_event(e, &x))
            if (k < n)
                ev[k++] = x;
        const struct timespec ts = {0, 5000000};
        nanosleep(&ts, NULL);
    }
    return k;
}

/* run_for until an event of type for id arrived (at most 5 s); its count. */
static int run_until(rspd_exec_t *e, int type, int64_t id, rspd_event_t *ev, int n)
{
    int k = 0;
    for (int i = 0; i < 100; i++) {
        k += run_for(e, 0.05, ev + k, n - k);
        for (int j = 0; j < k; j++)
            if (ev[j].type == type && ev[j].id == id)
                return k;
    }
    return k;
}

static const rspd_event_t *find(const rspd_event_t *ev, int n, int type, int64_t id)
{
    for (int i = 0; i < n; i++)
        if (ev[i].type == type && ev[i].id == id)
            return &ev[i];
    return NULL;
}

/* A slot handed over with its start only (the planner's stage()). */
static void stage(rspd_slot_t *s, int64_t id, double dq)
{
    s->gait = RSP_GAIT_REQUEST_T_GAIT_CRAWL;
    s->request_id = id;
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        s->q_start[j] = robot_q[j] + dq;
    memcpy(s->body_start, robot_body, sizeof s->body_start);
    s->vmax = 1.0;
    s->amax = 20.0;
    s->ramp_time = 1.0;
    s->snapshots = RSP_GAIT_REQUEST_T_SNAPSHOT_NONE;
    atomic_store(&s->plan, RSPD_PLAN_FINISHING);
    atomic_store(&s->state, RSPD_SLOT_PENDING);
}

int main(void)
{
    static rspd_slot_t slots[RSPD_SLOTS];
    rsp_model_params_t mp;
    rsp_model_params_default(&mp);
    rsp_model_t *model = NULL;
    rsp_err_t err;
    rspd_exec_t *e = NULL;
    if (rsp_model_create(&mp, &model, &err) || rspd_exec_create(model, "memq://", 500.0, 500, slots, &e, &err) ||
        rspd_exec_start(e, &err)) {
        fprintf(stderr, "test_rspd_exec: %s\n", err.message);
        return 1;
    }
    rspd_event_t ev[64];
    rspd_exec_stats_t st;
    int n = run_for(e, 0.1, ev, 64); /* the first state: holding */
    rspd_exec_get_stats(e, &st);
    CHECK(st.state == RSP_HEARTBEAT_T_STATE_IDLE && st.setpoints > 0);

    /* 1. the move starts before the plan exists; the robot then stands at
     * the start; the plan fails: ABORTED for that cause, held, no move */
    stage(&slots[0], 11, 0.1); /* a 0.1 rad move: 0.375 s at half of 1 rad/s */
    n = run_for(e, 0.6, ev, 64);   /* the move's end, or the move if the host is slow */
    CHECK(find(ev, n, RSPD_EV_STARTED, 11) != NULL);
    CHECK(find(ev, n, RSPD_EV_ABORTED, 11) == NULL);
    rspd_exec_get_stats(e, &st);
    CHECK(st.state == RSP_HEARTBEAT_T_STATE_EXECUTING && st.request_id == 11 && st.progress == 0.0);
    atomic_store(&slots[0].plan, RSPD_PLAN_FAILED);
    n = run_until(e, RSPD_EV_ABORTED, 11, ev, 64);
    const rspd_event_t *a = find(ev, n, RSPD_EV_ABORTED, 11);
    CHECK(a && a->cause == RSPD_CAUSE_PLAN_FAILED && a->progress == 0.0);
    rspd_exec_get_stats(e, &st);
    CHECK(st.state == RSP_HEARTBEAT_T_STATE_IDLE);

    /* 2. a stop while standing at the start of a plan being finished */
    stage(&slots[1], 12, -0.05);
    n = run_for(e, 0.5, ev, 64);
    CHECK(find(ev, n, RSPD_EV_STARTED, 12) != NULL);
    rspd_exec_request_stop(e, 13);
    n = run_until(e, RSPD_EV_STOP_DONE, 13, ev, 64);
    a = find(ev, n, RSPD_EV_ABORTED, 12);
    CHECK(a && a->cause == RSPD_CAUSE_STOP && a->by == 13);
    CHECK(find(ev, n, RSPD_EV_STOP_DONE, 13) != NULL);
    /* the plan finishing after the stop starts nothing */
    atomic_store(&slots[1].plan, RSPD_PLAN_FAILED);
    n = run_for(e, 0.1, ev, 64);
    CHECK(n == 0);
    rspd_exec_get_stats(e, &st);
    CHECK(st.state == RSP_HEARTBEAT_T_STATE_IDLE);

    /* 3. moved by hand while held: within RSPD_RESYNC_TOL the hold stays,
     * beyond it the hold goes to where the robot is (never the robot back) */
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        robot_q[j] -= 0.05; /* the held start of 2 */
    n = run_for(e, 0.2, ev, 64);
    CHECK(find(ev, n, RSPD_EV_RESYNC, 0) == NULL);
    robot_q[3] += 0.04;
    n = run_for(e, 0.2, ev, 64);
    CHECK(find(ev, n, RSPD_EV_RESYNC, 0) == NULL);
    robot_q[3] += 0.3;
    n = run_until(e, RSPD_EV_RESYNC, 0, ev, 64);
    a = find(ev, n, RSPD_EV_RESYNC, 0);
    CHECK(a && fabs(a->progress - 0.34) < 1e-9);
    n = run_for(e, 0.2, ev, 64); /* held there now: no second resync */
    CHECK(find(ev, n, RSPD_EV_RESYNC, 0) == NULL);
    /* 4. a robot that sags away again at once (a weak servo) is not chased:
     * the second resync within RSPD_RESYNC_SETTLE_S is refused, once */
    robot_q[3] -= 0.2;
    n = run_until(e, RSPD_EV_RESYNC_REFUSED, 0, ev, 64);
    a = find(ev, n, RSPD_EV_RESYNC_REFUSED, 0);
    CHECK(a && fabs(a->progress - 0.2) < 1e-9);
    CHECK(find(ev, n, RSPD_EV_RESYNC, 0) == NULL);
    robot_q[3] -= 0.2;
    n = run_for(e, 0.2, ev, 64);
    CHECK(find(ev, n, RSPD_EV_RESYNC, 0) == NULL && find(ev, n, RSPD_EV_RESYNC_REFUSED, 0) == NULL);
    CHECK(rspd_exec_resync_refused(e));
    /* back within the tolerance, the latch clears */
    robot_q[3] += 0.4;
    n = run_for(e, 0.1, ev, 64);
    CHECK(n == 0 && !rspd_exec_resync_refused(e));
    /* refused again; the operator's reset-robot follows the robot at once */
    robot_q[3] -= 0.2;
    n = run_until(e, RSPD_EV_RESYNC_REFUSED, 0, ev, 64);
    CHECK(find(ev, n, RSPD_EV_RESYNC_REFUSED, 0) != NULL && rspd_exec_resync_refused(e));
    rspd_exec_reset_hold(e);
    n = run_until(e, RSPD_EV_RESYNC, 0, ev, 64);
    a = find(ev, n, RSPD_EV_RESYNC, 0);
    CHECK(a && fabs(a->progress - 0.2) < 1e-9 && !rspd_exec_resync_refused(e));
    /* after the settle time a robot moved again is followed */
    n = run_for(e, RSPD_RESYNC_SETTLE_S, ev, 64);
    robot_q[3] += 0.3;
    n = run_until(e, RSPD_EV_RESYNC, 0, ev, 64);
    a = find(ev, n, RSPD_EV_RESYNC, 0);
    CHECK(a && fabs(a->progress - 0.3) < 1e-9);

    /* 5. the guard: the move towards a start beyond a joint limit is cut
     * where it crosses it, braked, ABORTED internal */
    rsp_model_params_t lim;
    rsp_model_params_default(&lim);
    n = run_for(e, RSPD_RESYNC_SETTLE_S, ev, 64);
    robot_q[1] = lim.q_max[1] - 0.1; /* held there (a resync) */
    n = run_until(e, RSPD_EV_RESYNC, 0, ev, 64);
    CHECK(find(ev, n, RSPD_EV_RESYNC, 0) != NULL);
    stage(&slots[0], 21, 0.0);
    slots[0].q_start[1] = lim.q_max[1] + 0.2;
    n = run_until(e, RSPD_EV_ABORTED, 21, ev, 64);
    a = find(ev, n, RSPD_EV_ABORTED, 21);
    CHECK(a && a->cause == RSPD_CAUSE_INTERNAL);
    rspd_exec_get_stats(e, &st);
    CHECK(st.plan_faults == 1 && st.state == RSP_HEARTBEAT_T_STATE_IDLE);
    /* a start within the limits passes the same guard */
    stage(&slots[1], 22, 0.02);
    atomic_store(&slots[1].plan, RSPD_PLAN_FAILED);
    n = run_until(e, RSPD_EV_ABORTED, 22, ev, 64);
    a = find(ev, n, RSPD_EV_ABORTED, 22);
    CHECK(a && a->cause == RSPD_CAUSE_PLAN_FAILED);
    rspd_exec_get_stats(e, &st);
    CHECK(st.plan_faults == 1);

    rspd_exec_quit(e);
    n = run_for(e, 0.1, ev, 64);
    rspd_exec_join(e);
    CHECK(rspd_exec_finished(e));
    rspd_exec_destroy(e);
    rsp_model_destroy(model);
    if (failures) {
        fprintf(stderr, "test_rspd_exec: %d checks failed\n", failures);
        return 1;
    }
    printf("test_rspd_exec: ok\n");
    return 0;
}
