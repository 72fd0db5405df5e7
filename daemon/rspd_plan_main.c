/* rspd-plan: rspd's planner, a process of its own so that a crash while
 * planning (Ipopt, MUMPS, the table code) cannot end the setpoint stream
 * (rspd_planproc.h). rspd spawns it with its end of a SOCK_SEQPACKET pair
 * on fd 3 and the shared plan slots on fd 4 (rspd_plan_proto.h); it loads
 * the model and the tables itself (refusing to run when a table's hash is
 * not the one rspd validated), runs the planner (rspd_planner.c) on the
 * shared slots, and turns each of the planner's status, refresh and log
 * calls into a record for rspd. It exits when rspd closes the pair. Not
 * meant to be run by hand:
 *   rspd-plan TABLES_DIR POLISH_BUDGET VMAX AMAX MODEL_HASH [NAME=SHA256 ...] */
#define _GNU_SOURCE /* close_range */
#include "rspd_plan_proto.h"
#include "rspd_planner.h"

#include "rsp/rsp_clock.h"

#include <errno.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#define PROG "rspd-plan"

typedef struct child {
    int fd;
    pthread_mutex_t mu;         /* the planner thread and main both send */
    rspd_plan_shared_t *sh;
    int broken;                 /* a send failed: rspd is gone */
} child_t;

static void send_msg(child_t *c, rspd_plan_msg_t *m)
{
    m->magic = RSPD_PLAN_MAGIC;
    pthread_mutex_lock(&c->mu);
    for (;;) {
        const ssize_t k = send(c->fd, m, sizeof *m, MSG_NOSIGNAL);
        if (k == (ssize_t)sizeof *m)
            break;
        if (k < 0 && errno == EINTR)
            continue;
        c->broken = 1;
        break;
    }
    pthread_mutex_unlock(&c->mu);
}

/* Records are big (1.6 KB): one per call, off the stack of neither thread's
 * hot path; the calls are a few per request. */
static void io_report(void *ctx, int64_t id, int state, const char *reason, const rspd_status_info_t *info)
{
    rspd_plan_msg_t m;
    memset(&m, 0, sizeof m);
    m.type = RSPD_PLAN_MSG_REPORT;
    m.id = id;
    m.state = state;
    snprintf(m.reason, sizeof m.reason, "%s", reason ? reason : "");
    if (info) {
        m.has_info = 1;
        m.info = *info;
    }
    send_msg(ctx, &m);
}

static int io_refresh(void *ctx, int64_t id, const char *reason, const rspd_status_info_t *info)
{
    rspd_plan_msg_t m;
    memset(&m, 0, sizeof m);
    m.type = RSPD_PLAN_MSG_REFRESH;
    m.id = id;
    snprintf(m.reason, sizeof m.reason, "%s", reason ? reason : "");
    if (info) {
        m.has_info = 1;
        m.info = *info;
    }
    send_msg(ctx, &m);
    return 1;
}

static void io_log(void *ctx, const char *event, const char *fields)
{
    rspd_plan_msg_t m;
    memset(&m, 0, sizeof m);
    m.type = RSPD_PLAN_MSG_LOG;
    snprintf(m.event, sizeof m.event, "%s", event);
    snprintf(m.fields, sizeof m.fields, "%s", fields);
    send_msg(ctx, &m);
}

static void io_planned(void *ctx, int slot, int64_t id)
{
    rspd_plan_msg_t m;
    memset(&m, 0, sizeof m);
    m.type = RSPD_PLAN_MSG_PLANNED;
    m.id = id;
    m.slot = slot;
    send_msg(ctx, &m);
}

static int io_holding(void *ctx) { return atomic_load(&((child_t *)ctx)->sh->holding); }
static int io_alive(void *ctx) { return atomic_load(&((child_t *)ctx)->sh->robot_alive); }

static int parse_double(const char *s, double *out)
{
    char *end;
    errno = 0;
    const double v = strtod(s, &end);
    if (errno || end == s || *end || !(v == v))
        return -1;
    *out = v;
    return 0;
}

/* Every table rspd validated, with the hash rspd saw: what this process
 * loaded must be the same, file by file. */
static int same_tables(const rspd_tables_t *t, int n, char **args, char *why, size_t wn)
{
    if (t->n_files != n) {
        snprintf(why, wn, "%d table files here, %d in rspd", t->n_files, n);
        return -1;
    }
    for (int i = 0; i < n; i++) {
        char want[200];
        snprintf(want, sizeof want, "%s=%s", t->names[i], t->hashes[i]);
        if (strcmp(want, args[i])) {
            snprintf(why, wn, "table %s changed since rspd validated it", t->names[i]);
            return -1;
        }
    }
    return 0;
}

int main(int argc, char **argv)
{
    double budget = 0.0;
    rspd_limits_t limits;
    if (argc < 6 || parse_double(argv[2], &budget) || parse_double(argv[3], &limits.vmax) ||
        parse_double(argv[4], &limits.amax)) {
        fprintf(stderr, "usage: " PROG " TABLES_DIR POLISH_BUDGET VMAX AMAX MODEL_HASH [NAME=SHA256 ...] (spawned by "
                        "rspd: fd 3 its socket, fd 4 the plan slots)\n");
        return 2;
    }
    int type = 0;
    socklen_t tl = sizeof type;
    struct stat st;
    if (getsockopt(RSPD_PLAN_FD, SOL_SOCKET, SO_TYPE, &type, &tl) || type != SOCK_SEQPACKET ||
        fstat(RSPD_PLAN_SHM_FD, &st) || st.st_size != (off_t)sizeof(rspd_plan_shared_t)) {
        fprintf(stderr, PROG ": fd %d is not rspd's socket or fd %d not its %zu-byte plan slots\n", RSPD_PLAN_FD,
                RSPD_PLAN_SHM_FD, sizeof(rspd_plan_shared_t));
        return 2;
    }
    /* rspd's fds are close-on-exec; this is the second line */
    if (close_range(RSPD_PLAN_SHM_FD + 1, ~0u, 0))
        for (int k = RSPD_PLAN_SHM_FD + 1; k < 1024; k++)
            (void)close(k);
    /* rspd ends it by closing the pair: a stop signal to the process group
     * must not end a plan rspd is about to stream */
    signal(SIGINT, SIG_IGN);
    signal(SIGTERM, SIG_IGN);
    static child_t c;
    c.fd = RSPD_PLAN_FD;
    pthread_mutex_init(&c.mu, NULL);
    void *m = mmap(NULL, sizeof(rspd_plan_shared_t), PROT_READ | PROT_WRITE, MAP_SHARED, RSPD_PLAN_SHM_FD, 0);
    if (m == MAP_FAILED) {
        fprintf(stderr, PROG ": cannot map the plan slots: %s\n", strerror(errno));
        return 1;
    }
    c.sh = m;
    if (c.sh->magic != RSPD_PLAN_SHM_MAGIC || c.sh->bytes != sizeof(rspd_plan_shared_t)) {
        fprintf(stderr, PROG ": the plan slots are not laid out by this build of rspd\n");
        return 1;
    }
    rsp_model_params_t mp;
    rsp_model_params_default(&mp);
    rsp_model_t *model = NULL;
    rsp_err_t err;
    char hash[65], why[300];
    if (rsp_model_create(&mp, &model, &err)) {
        fprintf(stderr, PROG ": cannot build the robot model: %s\n", err.message);
        return 1;
    }
    rsp_model_hash_hex(model, hash);
    if (strcmp(hash, argv[5])) {
        fprintf(stderr, PROG ": its model (%.16s) is not rspd's (%.16s)\n", hash, argv[5]);
        return 3;
    }
    static rspd_tables_t tables;
    if (rspd_tables_load(model, argv[1], &tables, &err)) {
        fprintf(stderr, PROG ": tables: %s\n", err.message);
        return 3;
    }
    if (same_tables(&tables, argc - 6, argv + 6, why, sizeof why)) {
        fprintf(stderr, PROG ": refusing to plan: %s\n", why);
        return 3;
    }
    rspd_planner_io_t io = {.ctx = &c,
                            .report = io_report,
                            .refresh = io_refresh,
                            .log = io_log,
                            .holding = io_holding,
                            .robot_alive = io_alive,
                            .planned = io_planned,
                            .stop = c.sh->stop};
    rspd_planner_t *p = NULL;
    if (rspd_planner_create(model, &tables, c.sh->slots, &io, budget, &limits, &p, &err)) {
        fprintf(stderr, PROG ": %s\n", err.message);
        return 1;
    }
    static rspd_plan_cmd_t cmd;
    int64_t taken = 0, sent_taken = -1;
    int sent_ready = -1, sent_busy = -1, status = 0;
    int64_t sent_us = 0;
    for (;;) {
        struct pollfd pf = {.fd = c.fd, .events = POLLIN};
        (void)poll(&pf, 1, 10);
        int end = 0;
        for (;;) {
            const ssize_t k = recv(c.fd, &cmd, sizeof cmd, MSG_DONTWAIT);
            if (k == 0) {
                end = 1; /* rspd closed the pair */
                break;
            }
            if (k < 0) {
                if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
                    end = 1;
                    status = errno == ECONNRESET ? 0 : 1;
                }
                break;
            }
            /* rspd's records: checked anyway (a stray writer on the pair
             * cannot reach the planner) */
            if (k != (ssize_t)sizeof cmd || cmd.magic != RSPD_PLAN_MAGIC || cmd.seq <= taken)
                continue;
            taken = cmd.seq;
            if (cmd.type == RSPD_PLAN_CMD_REQUEST && cmd.req.id > 0)
                rspd_planner_submit(p, &cmd.req);
            else if (cmd.type == RSPD_PLAN_CMD_CANCEL)
                rspd_planner_cancel(p, cmd.stop_id);
        }
        if (end || c.broken)
            break;
        const int ready = rspd_planner_ready(p), busy = rspd_planner_busy(p);
        const int64_t now = rsp_clock_us();
        if (ready != sent_ready || busy != sent_busy || taken != sent_taken ||
            now - sent_us >= (int64_t)RSPD_PLAN_STATE_MS * 1000) { /* also as a sign of life */
            rspd_plan_msg_t s;
            memset(&s, 0, sizeof s);
            s.type = RSPD_PLAN_MSG_STATE;
            s.ready = ready;
            s.busy = busy;
            s.seq = taken;
            send_msg(&c, &s);
            sent_ready = ready;
            sent_busy = busy;
            sent_taken = taken;
            sent_us = now;
        }
    }
    rspd_planner_destroy(p); /* ends a long solve early, joins the thread */
    rspd_tables_close(&tables);
    rsp_model_destroy(model);
    return status;
}
