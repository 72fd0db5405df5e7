/* Unit test of rspd's threads together, in one process: the planner thread
 * (rspd_planner.h), the setpoint loop (rspd_exec.h) and the snapshot thread
 * (rspd_snapshots.h), driven from this thread as rspd_main.c's LCM thread
 * drives them (robot states, events, stats, status store), on LCM's
 * in-process memq:// transport. It is what `make test-tsan` runs under
 * ThreadSanitizer to see their handshakes; in the other builds it checks
 * the same sequence of events:
 *   crawl 1 planned and started -> crawl 2 preempts it -> crawl 2 started,
 *   walks, its start snapshot rendered -> stop 3 -> the loop holds while a
 *   second thread floods robot states (the seqlock's writer racing its
 *   reader) -> quit.
 * Usage: test_rspd_threads TABLE_DIR (the loopback fixture's tables). Waits
 * are bounded by a generous limit, never timed. */
#include "rspd_exec.h"
#include "rspd_planner.h"
#include "rspd_request.h"
#include "rspd_snapshots.h"
#include "rspd_status.h"
#include "rspd_tables.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* LeakSanitizer (make test-asan): OSMesa keeps the few hundred bytes it
 * allocates in OSMesaMakeCurrent after the snapshot thread destroys its
 * context (test/render/test_snapshot.c measured it); leaks whose stack
 * lies in libOSMesa are suppressed for this test, everything else is
 * checked. LSan's documented hook; a plain function in other builds. */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void) { return "leak:libOSMesa.so\n"; }
const char *__lsan_default_options(void);
const char *__lsan_default_options(void) { return "print_suppressions=0"; }

/* Liveness bound for every wait (ThreadSanitizer slows planning 5-15x). */
#define WAIT_LIMIT_S 600.0
#define TEST_VMAX 5.0 /* rad/s */

static int failures;

#define CHECK(c)                                                                         \
    do {                                                                                 \
        if (!(c)) {                                                                      \
            fprintf(stderr, "test_rspd_threads:%d: check failed: %s\n", __LINE__, #c); \
            failures++;                                                                  \
        }                                                                                \
    } while (0)

typedef struct rig {
    rsp_model_t *model;
    rspd_tables_t tables;
    lcm_t *lcm;
    rspd_status_store_t status;
    rspd_slot_t slots[RSPD_SLOTS];
    rspd_exec_t *exec;
    rspd_planner_t *planner;
    rspd_snapshots_t *snaps;
    rsp_config_t stance;
    int64_t robot_id;
    /* what the events said, in order */
    int n_ev;
    rspd_event_t ev[64];
} rig_t;

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* One turn of the main thread: a robot state (the robot stands still in
 * the nominal stance), the events, the stats, then 2 ms of sleep. */
static void turn(rig_t *r)
{
    const double body[4] = {0.0, 0.0, 0.7, 0.0};
    rspd_exec_robot_state(r->exec, r->robot_id, r->stance.q, body);
    rspd_event_t ev;
    while (rspd_exec_next_event(r->exec, &ev))
        if (r->n_ev < (int)(sizeof r->ev / sizeof r->ev[0]))
            r->ev[r->n_ev++] = ev;
    rspd_exec_stats_t st;
    rspd_exec_get_stats(r->exec, &st);
    (void)rspd_exec_last_seq(r->exec);
    (void)rspd_exec_stream_start(r->exec);
    (void)rspd_planner_busy(r->planner);
    lcm_handle_timeout(r->lcm, 0);
    nanosleep(&(struct timespec){0, 2000000}, NULL);
}

static int has_event(const rig_t *r, int type, int64_t id)
{
    for (int i = 0; i < r->n_ev; i++)
        if (r->ev[i].type == type && r->ev[i].id == id)
            return 1;
    return 0;
}

/* Turns until the event arrives; 0 if it did not within the limit. */
static int wait_event(rig_t *r, int type, int64_t id)
{
    const double t0 = now_s();
    while (!has_event(r, type, id)) {
        if (now_s() - t0 > WAIT_LIMIT_S)
            return 0;
        turn(r);
    }
    return 1;
}

static void submit_crawl(rig_t *r, int64_t id)
{
    rsp_gait_request_t m;
    memset(&m, 0, sizeof m);
    m.utime = 1;
    m.sender = "test_rspd_threads";
    m.request_id = id;
    m.gait = RSP_GAIT_REQUEST_T_GAIT_CRAWL;
    m.cycles = 1;
    m.amax = RSPD_AMAX_MAX;
    /* fast, so that the repositioning from the nominal stance (at half the
     * plan's limits) takes seconds, not tens of seconds */
    m.vmax = TEST_VMAX;
    m.snapshots = RSP_GAIT_REQUEST_T_SNAPSHOT_START;
    const rspd_limits_t lim = {.vmax = TEST_VMAX, .amax = RSPD_AMAX_MAX};
    rspd_request_t q;
    char why[256];
    const int rc = rspd_request_validate(&m, &r->tables, &lim, &q, why, sizeof why);
    CHECK(rc == 0);
    if (rc) {
        fprintf(stderr, "test_rspd_threads: request %lld: %s\n", (long long)id, why);
        return;
    }
    rspd_planner_submit(r->planner, &q);
}

static int start(rig_t *r, const char *tables, const char *log_dir)
{
    rsp_model_params_t mp;
    rsp_err_t err;
    rsp_model_params_default(&mp);
    if (rsp_model_create(&mp, &r->model, &err) || rspd_tables_load(r->model, tables, &r->tables, &err)) {
        fprintf(stderr, "test_rspd_threads: %s\n", err.message);
        return -1;
    }
    rsp_model_nominal_config(r->model, &r->stance);
    r->robot_id = 77;
    r->lcm = lcm_create("memq://");
    char path[4200], why[300];
    snprintf(path, sizeof path, "%s/requests.jsonl", log_dir);
    if (!r->lcm || rspd_status_init(&r->status, r->lcm, path, why, sizeof why)) {
        fprintf(stderr, "test_rspd_threads: LCM or status store: %s\n", r->lcm ? why : "memq://");
        return -1;
    }
    const rspd_limits_t limits = {.vmax = 2.0, .amax = 20.0};
    static rspd_planner_direct_t direct;
    rspd_planner_io_t io;
    if (rspd_slots_init(r->slots, RSPD_SLOTS, &err) ||
        rspd_exec_create(r->model, "memq://", 500.0, 500, r->slots, &r->exec, &err) ||
        (direct = (rspd_planner_direct_t){&r->status, r->exec}, rspd_planner_io_direct(&io, &direct),
         rspd_planner_create(r->model, &r->tables, r->slots, &io, 2.0, &limits, &r->planner, &err)) ||
        rspd_snapshots_start(r->model, r->exec, r->slots, &r->status, log_dir, 160, 120, &r->snaps, &err) ||
        rspd_exec_start(r->exec, &err)) {
        fprintf(stderr, "test_rspd_threads: %s\n", err.message);
        return -1;
    }
    return 0;
}

/* A robot-state writer with nothing else to do (no other synchronisation
 * with the loop), so that its copies overlap the loop's seqlock reads. */
typedef struct spam {
    rig_t *r;
    atomic_int stop;
    long long n;
} spam_t;

static void *spam_states(void *arg)
{
    spam_t *sp = arg;
    const double body[4] = {0.0, 0.0, 0.7, 0.0};
    while (!atomic_load_explicit(&sp->stop, memory_order_relaxed)) {
        rspd_exec_robot_state(sp->r->exec, sp->r->robot_id, sp->r->stance.q, body);
        sp->n++;
    }
    return NULL;
}

/* While the loop holds (it reads every robot state then), a writer thread
 * floods states for a while. */
static void flood_while_holding(rig_t *r)
{
    static spam_t sp;
    sp.r = r;
    atomic_store(&sp.stop, 0);
    pthread_t t;
    CHECK(pthread_create(&t, NULL, spam_states, &sp) == 0);
    nanosleep(&(struct timespec){0, 300000000}, NULL);
    atomic_store(&sp.stop, 1);
    pthread_join(t, NULL);
    CHECK(sp.n > 0);
}

int main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: test_rspd_threads TABLE_DIR\n");
        return 2;
    }
    setenv("LP_NUM_THREADS", "1", 0); /* as rspd: one llvmpipe thread */
    char log_dir[] = "/tmp/test_rspd_threads_XXXXXX";
    if (!mkdtemp(log_dir)) {
        perror("test_rspd_threads: mkdtemp");
        return 1;
    }
    static rig_t r;
    if (start(&r, argv[1], log_dir))
        return 1;
    while (!rspd_planner_ready(r.planner))
        turn(&r);
    submit_crawl(&r, 1);
    CHECK(wait_event(&r, RSPD_EV_STARTED, 1));
    for (int i = 0; i < 100; i++)
        turn(&r); /* stream crawl 1 for a while */
    submit_crawl(&r, 2);
    CHECK(wait_event(&r, RSPD_EV_ABORTED, 1));
    CHECK(wait_event(&r, RSPD_EV_STARTED, 2));
    /* its repositioning ends, the walk starts and its snapshot is rendered
     * while the loop streams the plan the snapshot reads */
    const double t1 = now_s();
    while (rspd_snapshots_written(r.snaps) < 1 && now_s() - t1 < WAIT_LIMIT_S)
        turn(&r);
    CHECK(rspd_snapshots_written(r.snaps) >= 1);
    rspd_planner_cancel(r.planner, 3);
    rspd_exec_request_stop(r.exec, 3);
    CHECK(wait_event(&r, RSPD_EV_STOP_DONE, 3));
    flood_while_holding(&r);
    CHECK(has_event(&r, RSPD_EV_ABORTED, 2));
    for (int i = 0; i < r.n_ev; i++)
        if (r.ev[i].type == RSPD_EV_ABORTED && r.ev[i].id == 1)
            CHECK(r.ev[i].cause == RSPD_CAUSE_PREEMPT && r.ev[i].by == 2);
    rspd_exec_quit(r.exec);
    const double t0 = now_s();
    while (!rspd_exec_finished(r.exec) && now_s() - t0 < WAIT_LIMIT_S)
        turn(&r);
    CHECK(rspd_exec_finished(r.exec));
    rspd_exec_join(r.exec);
    rspd_exec_stats_t st;
    rspd_exec_get_stats(r.exec, &st);
    CHECK(st.setpoints > 200);
    rspd_snapshots_stop(r.snaps);
    rspd_planner_destroy(r.planner);
    rspd_exec_destroy(r.exec);
    rspd_status_close(&r.status);
    lcm_destroy(r.lcm);
    rspd_tables_close(&r.tables);
    rsp_model_destroy(r.model);
    if (failures) {
        fprintf(stderr, "test_rspd_threads: %d check(s) failed; the log is in %s\n", failures, log_dir);
        return 1;
    }
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", log_dir);
    if (system(cmd) != 0)
        fprintf(stderr, "test_rspd_threads: could not remove %s\n", log_dir);
    printf("test_rspd_threads: OK (%lld setpoints, %d events)\n", (long long)st.setpoints, r.n_ev);
    return 0;
}
