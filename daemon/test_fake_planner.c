/* A stand-in for rspd-plan in test_rspd_planproc (built under that name in
 * the test's own directory, where rspd_planproc looks for it): it speaks
 * the records of rspd_plan_proto.h badly on purpose. RSPD_FAKE_PLAN picks
 * what it does:
 *   bad   - says ready, waits for a request, sends ten malformed records and
 *           one good PLANNING report for it, then SIGSEGVs itself;
 *   exit  - exits 5 at once.
 * Test-only: never installed, never next to rspd. */
#include "rspd_plan_proto.h"

#include <signal.h>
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

int main(void)
{
    const char *mode = getenv("RSPD_FAKE_PLAN");
    if (!mode || strcmp(mode, "bad"))
        return 5;
    static rspd_plan_msg_t m;
    msg(RSPD_PLAN_MSG_STATE, 0, &m);
    m.ready = 1;
    put(&m, sizeof m);
    rspd_plan_cmd_t c;
    for (;;) {
        const ssize_t k = recv(RSPD_PLAN_FD, &c, sizeof c, 0);
        if (k <= 0)
            return 1;
        if (k == (ssize_t)sizeof c && c.type == RSPD_PLAN_CMD_REQUEST)
            break;
    }
    const int64_t id = c.req.id;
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
