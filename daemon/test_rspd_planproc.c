/* Unit test of rspd's side of the planner process (rspd_planproc.h) against
 * a fake rspd-plan (test_fake_planner.c, built next to this test under that
 * name): the record check itself (each kind of bad record refused with a
 * reason, good ones taken), then the whole path: ten malformed records from
 * the child are refused and counted, never acted on, the good one is
 * taken; the child's SIGSEGV ABORTs the request it held with "planner
 * process died (signal 11)" and logs the exit; a new child is started after
 * the backoff; a child that keeps exiting disables planning, after which a
 * request is REJECTED at once. A child that scribbles on the shared slots
 * without a record (fake "stage") reaches nothing the setpoint loop reads:
 * a NaN start is refused, rspd's own copy of a taken start keeps its
 * checked values and the request's limits whatever the child writes over
 * its staging copy, a plan that is no flat path is refused, and a late
 * report cannot move the ended request. While the child works on one
 * request, 40 more wait in rspd, newest wins (fake "late"): the child
 * holds one at a time, and its records for it stay accepted; at shutdown
 * the one it holds and the one waiting are counted unsettled and ended
 * ABORTED, and so is a start taken into rspd's own slots that the setpoint
 * loop never took. Nothing here waits on the child:
 * each step polls as rspd's LCM thread does. */
#include "rspd_planproc.h"
#include "rspd_child.h"

#include "rsp/rsp_clock.h"
#include "rsp_gait_request_t.h"
#include "rsp_plan_status_t.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static int failures;

#define CHECK(c)                                                                          \
    do {                                                                                  \
        if (!(c)) {                                                                       \
            fprintf(stderr, "test_rspd_planproc:%d: check failed: %s\n", __LINE__, #c); \
            failures++;                                                                   \
        }                                                                                 \
    } while (0)

static void good(rspd_plan_msg_t *m, int type, int64_t id)
{
    memset(m, 0, sizeof *m);
    m->magic = RSPD_PLAN_MAGIC;
    m->type = type;
    m->id = id;
    m->state = RSP_PLAN_STATUS_T_STATE_PLANNING;
}

static void test_check(void)
{
    const int64_t known[2] = {7, 9};
    static rspd_plan_msg_t m;
    char why[120];
    const long n = (long)sizeof m;
    good(&m, RSPD_PLAN_MSG_REPORT, 7);
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == 0);
    CHECK(rspd_planproc_check(&m, n - 1, known, 2, 3, why, sizeof why) == -1 && strstr(why, "size"));
    CHECK(rspd_planproc_check(&m, n, known, 1, 3, why, sizeof why) == 0);
    m.id = 9;
    CHECK(rspd_planproc_check(&m, n, known, 1, 3, why, sizeof why) == -1 && strstr(why, "id"));
    m.id = 0;
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == -1);
    good(&m, RSPD_PLAN_MSG_REPORT, 7);
    m.state = RSP_PLAN_STATUS_T_STATE_EXECUTING;
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == -1 && strstr(why, "state"));
    good(&m, RSPD_PLAN_MSG_REFRESH, 7);
    m.has_info = 1;
    m.info.step_length = NAN; /* a free step length is NAN: allowed */
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == 0);
    m.info.duration = NAN;
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == -1 && strstr(why, "finite"));
    m.info.duration = -1.0;
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == -1);
    m.info.duration = 1.0;
    m.info.progress = 1.5;
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == -1);
    m.info.progress = 0.0;
    m.info.n_phases = 9;
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == -1);
    m.info.n_phases = 2;
    m.has_info = 2;
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == -1);
    good(&m, RSPD_PLAN_MSG_REPORT, 7);
    m.reason[0] = '\n';
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == -1 && strstr(why, "printable"));
    good(&m, RSPD_PLAN_MSG_LOG, 0);
    strcpy(m.event, "stops");
    strcpy(m.fields, "\"a\": [1, 2], \"b\": \"x}\\\"\"");
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == 0);
    strcpy(m.fields, "\"a\": 1}, {\"b\": 2");
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == -1 && strstr(why, "JSON"));
    strcpy(m.fields, "\"a\": \"open");
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == -1);
    strcpy(m.fields, "\"a\": 1, \"event\": \"planning_disabled\"");
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == -1 && strstr(why, "JSON"));
    strcpy(m.fields, "\"wall_us\" : 5");
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == -1);
    strcpy(m.fields, "\"a\": {\"event\": 1}, \"b\": \"event\"");
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == 0);
    strcpy(m.fields, "\"a\": 1");
    strcpy(m.event, "exit");
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == -1 && strstr(why, "event"));
    good(&m, RSPD_PLAN_MSG_PLANNED, 9);
    m.slot = RSPD_SLOTS - 1;
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == 0);
    m.slot = -1;
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == -1 && strstr(why, "slot"));
    good(&m, RSPD_PLAN_MSG_STATE, 0);
    m.seq = 3;
    m.ready = 1;
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == 0);
    m.seq = 4;
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == -1);
    m.seq = 1;
    m.busy = 7;
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == -1);
    good(&m, 0, 7);
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == -1 && strstr(why, "type"));
    good(&m, RSPD_PLAN_MSG_REPORT, 7);
    m.magic++;
    CHECK(rspd_planproc_check(&m, n, known, 2, 3, why, sizeof why) == -1 && strstr(why, "magic"));
}

static const rspd_status_entry_t *entry(rspd_status_store_t *s, int64_t id)
{
    for (int i = 0; i < RSPD_RECENT; i++)
        if (s->recent[i].id == id)
            return &s->recent[i];
    return NULL;
}

/* Poll as rspd's LCM thread does until done() or seconds pass. */
static int poll_until(rspd_planproc_t *pp, int (*done)(rspd_planproc_t *, void *), void *arg, double seconds)
{
    const double until = rsp_clock_s() + seconds;
    while (rsp_clock_s() < until) {
        rspd_planproc_poll(pp);
        if (done(pp, arg))
            return 1;
        nanosleep(&(struct timespec){0, 10 * 1000000L}, NULL);
    }
    return 0;
}

typedef struct want {
    rspd_status_store_t *st;
    int64_t id;
    int state;
    pid_t pid;
} want_t;

static int state_is(rspd_planproc_t *pp, void *arg)
{
    (void)pp;
    want_t *w = arg;
    return rspd_status_state(w->st, w->id) == w->state;
}

static int new_child(rspd_planproc_t *pp, void *arg)
{
    want_t *w = arg;
    return rspd_planproc_pid(pp) > 0 && rspd_planproc_pid(pp) != w->pid && rspd_planproc_ready(pp);
}

static int is_disabled(rspd_planproc_t *pp, void *arg)
{
    (void)arg;
    return rspd_planproc_restarts(pp) == RSPD_CHILD_MAX_RESTARTS && rspd_planproc_pid(pp) == 0 &&
           rspd_planproc_ready(pp) && !rspd_planproc_busy(pp);
}

static void test_child(void)
{
    char dir[] = "/tmp/test_rspd_pp_XXXXXX", path[128], why[200] = "";
    CHECK(mkdtemp(dir) != NULL);
    snprintf(path, sizeof path, "%s/requests.jsonl", dir);
    rsp_model_params_t mp;
    rsp_model_params_default(&mp);
    rsp_model_t *model = NULL;
    rsp_err_t err;
    lcm_t *lcm = lcm_create("memq://");
    static rspd_status_store_t st;
    static rspd_tables_t tables; /* no files: the fake loads nothing */
    CHECK(lcm && rsp_model_create(&mp, &model, &err) == 0 && rspd_status_init(&st, lcm, path, why, sizeof why) == 0);
    if (!lcm || !model)
        return;
    setenv("RSPD_FAKE_PLAN", "bad", 1);
    const rspd_limits_t limits = {1.0, 20.0};
    rspd_planproc_t *pp = NULL;
    CHECK(rspd_planproc_start(model, &tables, dir, 1.0, &limits, &st, &pp, &err) == 0);
    if (!pp)
        return;
    CHECK(rspd_planproc_shared_bytes() > (size_t)RSPD_SLOTS * RSPD_PATH_BYTES);
    const pid_t first = rspd_planproc_pid(pp);
    CHECK(first > 0);
    rspd_request_t r;
    memset(&r, 0, sizeof r);
    r.id = 42;
    r.gait = 1;
    r.cycles = 1;
    r.vmax = 1.0;
    r.amax = 20.0;
    rspd_status_report(&st, 42, RSP_PLAN_STATUS_T_STATE_ACCEPTED, "crawl", NULL);
    rspd_planproc_submit(pp, &r);
    CHECK(rspd_planproc_busy(pp));
    want_t w = {&st, 42, RSP_PLAN_STATUS_T_STATE_ABORTED, first};
    CHECK(poll_until(pp, state_is, &w, 10.0));
    const rspd_status_entry_t *e = entry(&st, 42);
    CHECK(e && strstr(e->reason, "planner process died (signal 11)"));
    CHECK(rspd_planproc_bad_records(pp) == 10);
    CHECK(rspd_planproc_pid(pp) == 0 && !rspd_planproc_ready(pp));
    /* the good record was taken before the death: PLANNING "fake planning"
     * is in the log, the bad ones' payloads nowhere */
    FILE *f = fopen(path, "r");
    static char text[200000];
    const size_t k = f ? fread(text, 1, sizeof text - 1, f) : 0;
    text[k] = 0;
    if (f)
        fclose(f);
    CHECK(strstr(text, "fake planning") && strstr(text, "\"event\": \"planner_exited\""));
    CHECK(strstr(text, "\"event\": \"planner_bad_record\"") && !strstr(text, "injected"));
    CHECK(strstr(text, "xxxxxxxx") == NULL);
    /* a new child after the backoff */
    CHECK(poll_until(pp, new_child, &w, 5.0));
    CHECK(rspd_planproc_restarts(pp) == 1);
    /* children that exit at once: planning disabled, then refused */
    setenv("RSPD_FAKE_PLAN", "exit", 1);
    r.id = 43;
    rspd_status_report(&st, 43, RSP_PLAN_STATUS_T_STATE_ACCEPTED, "crawl", NULL);
    rspd_planproc_submit(pp, &r); /* the fake that is up dies on it */
    CHECK(poll_until(pp, is_disabled, NULL, 30.0));
    w.id = 43;
    CHECK(rspd_status_state(&st, 43) == RSP_PLAN_STATUS_T_STATE_ABORTED ||
          rspd_status_state(&st, 43) == RSP_PLAN_STATUS_T_STATE_REJECTED);
    r.id = 44;
    rspd_planproc_submit(pp, &r);
    CHECK(rspd_status_state(&st, 44) == RSP_PLAN_STATUS_T_STATE_REJECTED);
    e = entry(&st, 44);
    CHECK(e && strstr(e->reason, "disabled"));
    rspd_planproc_destroy(pp);
    rspd_status_close(&st);
    lcm_destroy(lcm);
    rsp_model_destroy(model);
    unlink(path);
    rmdir(dir);
}

typedef struct scribble {
    rspd_status_store_t *st;
} scribble_t;

static int took_a(rspd_planproc_t *pp, void *arg)
{
    scribble_t *w = arg;
    const rspd_slot_t *P = &rspd_planproc_slots(pp)[0];
    return atomic_load(&P->state) == RSPD_SLOT_PENDING && P->request_id == 50 &&
           rspd_status_state(w->st, 51) == RSP_PLAN_STATUS_T_STATE_ABORTED;
}

static int a_ended(rspd_planproc_t *pp, void *arg)
{
    (void)pp;
    scribble_t *w = arg;
    return rspd_status_state(w->st, 50) == RSP_PLAN_STATUS_T_STATE_ABORTED;
}

static int is_idle(rspd_planproc_t *pp, void *arg)
{
    (void)arg;
    return rspd_planproc_ready(pp) && !rspd_planproc_busy(pp);
}

static int never(rspd_planproc_t *pp, void *arg)
{
    (void)pp;
    (void)arg;
    return 0;
}

/* A status store in a temporary directory and rspd's side of a fake
 * planner in mode (RSPD_FAKE_PLAN). */
typedef struct fixture {
    char dir[64], path[128];
    rspd_status_store_t st;
    lcm_t *lcm;
    rspd_planproc_t *pp;
} fixture_t;

static int fixture_open(fixture_t *f, rsp_model_t *model, const char *mode)
{
    static rspd_tables_t tables; /* no files: the fake loads nothing */
    char why[200] = "";
    snprintf(f->dir, sizeof f->dir, "/tmp/test_rspd_ppf_XXXXXX");
    CHECK(mkdtemp(f->dir) != NULL);
    snprintf(f->path, sizeof f->path, "%s/requests.jsonl", f->dir);
    f->lcm = lcm_create("memq://");
    CHECK(f->lcm && rspd_status_init(&f->st, f->lcm, f->path, why, sizeof why) == 0);
    setenv("RSPD_FAKE_PLAN", mode, 1);
    const rspd_limits_t limits = {1.0, 20.0};
    rsp_err_t err;
    f->pp = NULL;
    CHECK(rspd_planproc_start(model, &tables, f->dir, 1.0, &limits, &f->st, &f->pp, &err) == 0);
    return f->pp ? 0 : -1;
}

static void fixture_close(fixture_t *f)
{
    rspd_planproc_destroy(f->pp);
    rspd_status_close(&f->st);
    lcm_destroy(f->lcm);
    unlink(f->path);
    rmdir(f->dir);
}

/* The log the store wrote so far. */
static const char *log_text(const fixture_t *f)
{
    static char text[200000];
    FILE *fp = fopen(f->path, "r");
    const size_t k = fp ? fread(text, 1, sizeof text - 1, fp) : 0;
    text[k] = 0;
    if (fp)
        fclose(fp);
    return text;
}

static rspd_request_t crawl_request(rspd_status_store_t *st, int64_t id)
{
    rspd_request_t r;
    memset(&r, 0, sizeof r);
    r.id = id;
    r.gait = RSP_GAIT_REQUEST_T_GAIT_CRAWL;
    r.cycles = 1;
    r.vmax = 1.0;
    r.amax = 20.0;
    rspd_status_report(st, id, RSP_PLAN_STATUS_T_STATE_ACCEPTED, "crawl", NULL);
    return r;
}

/* The fake "stage" child with requests 50 and 51 sent one after the
 * other: it stages both starts (51's not finite). 0, or -1 if the fixture
 * did not open. */
static int stage_two(fixture_t *f, rsp_model_t *model)
{
    if (fixture_open(f, model, "stage"))
        return -1;
    rspd_request_t a = crawl_request(&f->st, 50), b = crawl_request(&f->st, 51);
    CHECK(poll_until(f->pp, is_idle, NULL, 5.0));
    rspd_planproc_submit(f->pp, &a);
    CHECK(poll_until(f->pp, is_idle, NULL, 5.0));
    rspd_planproc_submit(f->pp, &b);
    return 0;
}

static void test_scribble(rsp_model_t *model)
{
    static fixture_t f;
    if (stage_two(&f, model))
        return;
    rspd_planproc_t *pp = f.pp;
    scribble_t w = {&f.st};
    CHECK(poll_until(pp, took_a, &w, 5.0));
    const rspd_slot_t *P = rspd_planproc_slots(pp);
    const rspd_status_entry_t *e = entry(&f.st, 51);
    CHECK(e && strstr(e->reason, "start failed rspd's check: a start joint is not finite"));
    CHECK(atomic_load(&P[1].state) == RSPD_SLOT_FREE);
    /* the child's writes over its staging copy after rspd took it */
    CHECK(poll_until(pp, never, NULL, 0.45) == 0);
    int finite = 1;
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        finite &= isfinite(P[0].q_start[j]);
    CHECK(finite && P[0].vmax == 1.0 && P[0].amax == 20.0 && P[0].ramp_time == RSPD_RAMP_TIME);
    CHECK(P[0].stops.n == 0 && atomic_load(&P[0].plan) == RSPD_PLAN_FINISHING);
    /* READY over no flat path: refused, never READY in rspd's slot */
    CHECK(poll_until(pp, a_ended, &w, 5.0));
    e = entry(&f.st, 50);
    CHECK(e && strstr(e->reason, "plan failed rspd's check"));
    CHECK(atomic_load(&P[0].state) == RSPD_SLOT_FREE && atomic_load(&P[0].plan) == RSPD_PLAN_FAILED);
    CHECK(rspd_planproc_bad_plans(pp) == 2);
    /* the late PLANNING report leaves the ended request ended */
    CHECK(poll_until(pp, never, NULL, 0.8) == 0);
    CHECK(rspd_status_state(&f.st, 50) == RSP_PLAN_STATUS_T_STATE_ABORTED);
    CHECK(rspd_planproc_bad_records(pp) == 0);
    fixture_close(&f);
}

static int first_refreshed(rspd_planproc_t *pp, void *arg)
{
    (void)pp;
    scribble_t *w = arg;
    const rspd_status_entry_t *e = entry(w->st, 60);
    return e && strstr(e->reason, "still planning the first");
}

static int pending_a(rspd_planproc_t *pp, void *arg)
{
    (void)arg;
    const rspd_slot_t *P = &rspd_planproc_slots(pp)[0];
    return atomic_load(&P->state) == RSPD_SLOT_PENDING && P->request_id == 50;
}

/* rspd's shutdown with a start in its own slots that the setpoint loop (gone
 * by then) never took: ABORTED, the slot freed. */
static void test_shutdown_pending(rsp_model_t *model)
{
    static fixture_t f;
    if (stage_two(&f, model))
        return;
    rspd_planproc_t *pp = f.pp;
    CHECK(poll_until(pp, pending_a, NULL, 5.0));
    rspd_planproc_abort_unsettled(pp, "the daemon is shutting down (while planning)");
    const rspd_status_entry_t *e = entry(&f.st, 50);
    CHECK(e && e->state == RSP_PLAN_STATUS_T_STATE_ABORTED && strstr(e->reason, "shutting down"));
    CHECK(atomic_load(&rspd_planproc_slots(pp)[0].state) == RSPD_SLOT_FREE);
    fixture_close(&f);
}

static void test_late(rsp_model_t *model)
{
    static fixture_t f;
    if (fixture_open(&f, model, "late"))
        return;
    rspd_planproc_t *pp = f.pp;
    CHECK(poll_until(pp, is_idle, NULL, 5.0));
    for (int i = 0; i <= 40; i++) {
        rspd_request_t r = crawl_request(&f.st, 60 + i);
        rspd_planproc_submit(pp, &r);
        rspd_planproc_poll(pp); /* one at a time through the socket */
    }
    scribble_t w = {&f.st};
    int e_ok;
    CHECK(poll_until(pp, first_refreshed, &w, 5.0));
    CHECK(rspd_planproc_bad_records(pp) == 0);
    /* 61..99 superseded in rspd's queue, 100 waiting there */
    e_ok = 1;
    for (int i = 61; i < 100; i++) {
        const rspd_status_entry_t *e = entry(&f.st, i);
        e_ok &= !e || (e->state == RSP_PLAN_STATUS_T_STATE_ABORTED && strstr(e->reason, "superseded") != NULL);
    }
    CHECK(e_ok && rspd_status_state(&f.st, 100) == RSP_PLAN_STATUS_T_STATE_ACCEPTED && rspd_planproc_busy(pp));
    /* rspd's shutdown: 60 (the child's) and 100 (rspd's queue) have no
     * answer yet; each ends ABORTED with rspd's reason, nothing else moves */
    CHECK(rspd_planproc_unsettled(pp) == 2);
    rspd_planproc_abort_unsettled(pp, "the daemon is shutting down (while planning)");
    CHECK(rspd_planproc_unsettled(pp) == 0);
    for (int id = 60; id <= 100; id += 40) {
        const rspd_status_entry_t *e = entry(&f.st, id);
        CHECK(e && e->state == RSP_PLAN_STATUS_T_STATE_ABORTED && strstr(e->reason, "shutting down (while planning)"));
    }
    const rspd_status_entry_t *e61 = entry(&f.st, 61);
    CHECK(!e61 || strstr(e61->reason, "superseded") != NULL);
    fixture_close(&f);
}

static int restarted(rspd_planproc_t *pp, void *arg)
{
    (void)arg;
    return rspd_planproc_restarts(pp) >= 1;
}

/* A child that says it is ready and then nothing (fake "hang"): killed as
 * hung after RSPD_PLAN_SILENT_MS, logged, and restarted. */
static void test_hang(rsp_model_t *model)
{
    static fixture_t f;
    if (fixture_open(&f, model, "hang"))
        return;
    CHECK(!poll_until(f.pp, restarted, NULL, RSPD_PLAN_SILENT_MS / 1000.0 - 1.0)); /* not before */
    CHECK(poll_until(f.pp, restarted, NULL, 4.0));
    const char *text = log_text(&f);
    CHECK(strstr(text, "\"event\": \"planner_hung\"") && strstr(text, "\"signal\": 9"));
    fixture_close(&f);
}

int main(void)
{
    test_check();
    test_child();
    rsp_model_params_t mp;
    rsp_model_params_default(&mp);
    rsp_model_t *model = NULL;
    rsp_err_t err;
    CHECK(rsp_model_create(&mp, &model, &err) == 0);
    if (model) {
        test_scribble(model);
        test_late(model);
        test_shutdown_pending(model);
        test_hang(model);
        rsp_model_destroy(model);
    }
    if (failures) {
        fprintf(stderr, "test_rspd_planproc: %d checks failed\n", failures);
        return 1;
    }
    printf("test_rspd_planproc: all checks passed\n");
    return 0;
}
