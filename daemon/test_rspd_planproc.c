/* Unit test of rspd's side of the planner process (rspd_planproc.h) against
 * a fake rspd-plan (test_fake_planner.c, built next to this test under that
 * name): the record check itself (each kind of bad record refused with a
 * reason, good ones taken), then the whole path: ten malformed records from
 * the child are refused and counted, never acted on, the good one is
 * taken; the child's SIGSEGV ABORTs the request it held with "planner
 * process died (signal 11)" and logs the exit; a new child is started after
 * the backoff; a child that keeps exiting disables planning, after which a
 * request is REJECTED at once. Nothing here waits on the child: each step
 * polls as rspd's LCM thread does. */
#include "rspd_planproc.h"
#include "rspd_child.h"

#include "rsp/rsp_clock.h"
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
    m.info.duration = 1.0;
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

int main(void)
{
    test_check();
    test_child();
    if (failures) {
        fprintf(stderr, "test_rspd_planproc: %d checks failed\n", failures);
        return 1;
    }
    printf("test_rspd_planproc: all checks passed\n");
    return 0;
}
