/* A stand-in for rspd-plan in test_rspd_planproc (built under that name in
 * the test's own directory, where rspd_planproc looks for it): it speaks
 * the records of rspd_plan_proto.h badly on purpose. RSPD_FAKE_PLAN picks
 * what it does:
 *   bad   - says ready, waits for a request, sends ten malformed records and
 *           one good PLANNING report for it, then SIGSEGVs itself;
 *   exit  - exits 5 at once;
 *   stage - scribbles on the shared slots as a broken planner would, with no
 *           record at all: for its first request a plausible start PENDING
 *           in slot 0, for its second a start with a NaN joint in slot 1;
 *           then, once rspd took slot 0, NaN and wild stop offsets over its
 *           staging copy, READY over a plan that is no flat path, and a
 *           late PLANNING report for the request rspd has ended;
 *   hang  - says it is ready, then nothing (reads nothing, sends nothing);
 *   late  - never says it took its first request; 0.5 s after it, a
 *           PLANNING report for it (which rspd must still know, however
 *           many requests came meanwhile).
 * Test-only: never installed, never next to rspd. */
#include "rspd_plan_proto.h"

#include <math.h>
#include <signal.h>
#include <sys/mman.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <unistd.h>

static void put(const void *m, size_t n) { (void)send(RSPD_PLAN_FD, m, n, MSG_NOSIGNAL); }

static void msg(int type, int64_t id, rspd_plan_msg_t *m)
{
    memset(m, 0, sizeof *m);
    m->magic = RSPD_PLAN_MAGIC;
    m->type = type;
    m->id = id;
}

/* The next request rspd sends (its id), or -1 once the pair is closed. */
static int64_t next_request(rspd_plan_cmd_t *c)
{
    for (;;) {
        const ssize_t k = recv(RSPD_PLAN_FD, c, sizeof *c, 0);
        if (k <= 0)
            return -1;
        if (k == (ssize_t)sizeof *c && c->type == RSPD_PLAN_CMD_REQUEST)
            return c->req.id;
    }
}

/* Says it took command seq and is idle again (so rspd sends the next). */
static void ack(int64_t seq)
{
    static rspd_plan_msg_t m;
    msg(RSPD_PLAN_MSG_STATE, 0, &m);
    m.ready = 1;
    m.seq = seq;
    put(&m, sizeof m);
}

static int idle(void)
{
    rspd_plan_cmd_t c;
    while (next_request(&c) >= 0) {
    }
    return 0;
}

static int stage_mode(void)
{
    rspd_plan_shared_t *sh =
        mmap(NULL, sizeof *sh, PROT_READ | PROT_WRITE, MAP_SHARED, RSPD_PLAN_SHM_FD, 0);
    if (sh == MAP_FAILED)
        return 1;
    rspd_plan_cmd_t c;
    const int64_t a = next_request(&c);
    ack(c.seq);
    const int64_t b = a < 0 ? -1 : next_request(&c);
    if (a < 0 || b < 0)
        return 1;
    ack(c.seq);
    const double body[4] = {0.0, 0.0, -0.7, 0.0};
    for (int i = 0; i < 2; i++) {
        rspd_slot_t *S = &sh->slots[i];
        S->request_id = i ? b : a;
        S->gait = RSP_GAIT_REQUEST_T_GAIT_CRAWL;
        memset(S->q_start, 0, sizeof S->q_start);
        if (i)
            S->q_start[3] = NAN;
        memcpy(S->body_start, body, sizeof S->body_start);
        atomic_store(&S->plan, RSPD_PLAN_FINISHING);
        atomic_store(&S->state, RSPD_SLOT_PENDING);
    }
    usleep(300000); /* rspd takes slot 0 and refuses slot 1 */
    rspd_slot_t *S = &sh->slots[0];
    S->q_start[0] = NAN;
    S->vmax = -1.0;
    S->stops.n = 1;
    S->stops.off[0] = 1 << 30;
    usleep(300000);
    atomic_store(&S->plan, RSPD_PLAN_READY); /* its path was never written */
    usleep(300000);
    static rspd_plan_msg_t m;
    msg(RSPD_PLAN_MSG_REPORT, a, &m);
    m.state = 2;
    strcpy(m.reason, "late planning");
    put(&m, sizeof m);
    return idle();
}

static int late_mode(void)
{
    rspd_plan_cmd_t c;
    const int64_t a = next_request(&c);
    if (a < 0)
        return 1;
    usleep(500000);
    static rspd_plan_msg_t m;
    msg(RSPD_PLAN_MSG_REPORT, a, &m);
    m.state = 2;
    strcpy(m.reason, "still planning the first");
    put(&m, sizeof m);
    return idle();
}

int main(void)
{
    const char *mode = getenv("RSPD_FAKE_PLAN");
    static rspd_plan_msg_t m;
    msg(RSPD_PLAN_MSG_STATE, 0, &m);
    m.ready = 1;
    if (mode && !strcmp(mode, "hang")) {
        put(&m, sizeof m);
        for (;;)
            pause();
    }
    if (mode && (!strcmp(mode, "stage") || !strcmp(mode, "late"))) {
        put(&m, sizeof m);
        return mode[0] == 's' ? stage_mode() : late_mode();
    }
    if (!mode || strcmp(mode, "bad"))
        return 5;
    put(&m, sizeof m);
    rspd_plan_cmd_t c;
    const int64_t id = next_request(&c);
    if (id < 0)
        return 1;
    msg(RSPD_PLAN_MSG_STATE, 0, &m);
    m.ready = 1;
    m.busy = 1;
    m.seq = c.seq;
    put(&m, sizeof m);
    /* 1 short */
    msg(RSPD_PLAN_MSG_REPORT, id, &m);
    m.state = 2;
    put(&m, sizeof m - 8);
    /* 2 bad magic */
    msg(RSPD_PLAN_MSG_REPORT, id, &m);
    m.magic = 0xdeadbeef;
    put(&m, sizeof m);
    /* 3 unknown type */
    msg(99, id, &m);
    put(&m, sizeof m);
    /* 4 an id rspd never sent */
    msg(RSPD_PLAN_MSG_REPORT, id + 1, &m);
    m.state = 2;
    put(&m, sizeof m);
    /* 5 a state the planner never reports (DONE) */
    msg(RSPD_PLAN_MSG_REPORT, id, &m);
    m.state = 4;
    put(&m, sizeof m);
    /* 6 info not finite */
    msg(RSPD_PLAN_MSG_REFRESH, id, &m);
    m.has_info = 1;
    m.info.speed_mps = 1.0 / 0.0;
    put(&m, sizeof m);
    /* 7 an unterminated reason */
    msg(RSPD_PLAN_MSG_REPORT, id, &m);
    m.state = 2;
    memset(m.reason, 'x', sizeof m.reason);
    put(&m, sizeof m);
    /* 8 log fields that are not a JSON fragment */
    msg(RSPD_PLAN_MSG_LOG, 0, &m);
    strcpy(m.event, "stops");
    strcpy(m.fields, "\"a\": 1}, \"injected\": {");
    put(&m, sizeof m);
    /* 9 a slot index out of range */
    msg(RSPD_PLAN_MSG_PLANNED, id, &m);
    m.slot = RSPD_SLOTS;
    put(&m, sizeof m);
    /* 10 a command it was never sent */
    msg(RSPD_PLAN_MSG_STATE, 0, &m);
    m.ready = 1;
    m.seq = c.seq + 100;
    put(&m, sizeof m);
    /* and one good record */
    msg(RSPD_PLAN_MSG_REPORT, id, &m);
    m.state = 2;
    strcpy(m.reason, "fake planning");
    put(&m, sizeof m);
    usleep(200000); /* rspd takes them before it sees the death */
    /* the default action set in the kernel itself: a sanitizer's handler
     * (installed behind libc's sigaction) would turn it into an abort */
    struct {
        void *handler;
        unsigned long flags;
        void *restorer;
        unsigned long mask;
    } dfl = {NULL, 0, NULL, 0};
    (void)syscall(SYS_rt_sigaction, SIGSEGV, &dfl, NULL, sizeof dfl.mask);
    (void)syscall(SYS_kill, getpid(), SIGSEGV);
    return 0;
}
