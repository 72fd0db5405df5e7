/* rspd's side of the planner process (rspd_planproc.h). */
#define _GNU_SOURCE /* memfd_create */
#include "rspd_planproc.h"
#include "rspd_child.h"

#include "json_out.h"

#include "rsp/rsp_clock.h"
#include "rsp_gait_request_t.h"
#include "rsp_plan_status_t.h"

#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#define PLANNER_EXE "rspd-plan"
#define RECORDS_PER_POLL 256   /* a flooding child waits for the next poll */
#define LOGGED_BAD_RECORDS 10  /* then one in every 1000 */

struct rspd_planproc {
    const rsp_model_t *model;
    const rspd_tables_t *tables;
    rspd_status_store_t *status;
    rspd_exec_t *exec;
    rspd_plan_shared_t *sh;
    int shm_fd, locked;
    char exe[4096];
    char *argv[8 + RSPD_MAX_TABLE_FILES];
    char arg_budget[32], arg_vmax[32], arg_amax[32], model_hash[65], tables_dir[4096];
    char table_args[RSPD_MAX_TABLE_FILES][64 + 65 + 2];
    /* the child */
    pid_t pid;
    int fd;                    /* rspd's end of the pair, -1 while none */
    int closing;               /* its socket ended: waiting to reap it */
    int64_t closed_us;
    rspd_child_backoff_t backoff;
    int disabled;
    int ready, busy;
    int64_t seq, acked;        /* commands sent, the last one the child took */
    int64_t known[RSPD_PLAN_KNOWN_IDS];
    int n_known;
    int has_queued;            /* a request waiting for a child */
    rspd_request_t queued;
    int64_t restarts, bad_records, bad_plans;
    rspd_plan_msg_t msg;
};

size_t rspd_planproc_shared_bytes(void) { return sizeof(rspd_plan_shared_t); }
rspd_slot_t *rspd_planproc_slots(rspd_planproc_t *pp) { return pp->sh->slots; }
int rspd_planproc_locked(const rspd_planproc_t *pp) { return pp->locked; }
void rspd_planproc_set_exec(rspd_planproc_t *pp, rspd_exec_t *exec) { pp->exec = exec; }
int64_t rspd_planproc_restarts(const rspd_planproc_t *pp) { return pp ? pp->restarts : 0; }
int64_t rspd_planproc_bad_records(const rspd_planproc_t *pp) { return pp ? pp->bad_records : 0; }
int64_t rspd_planproc_bad_plans(const rspd_planproc_t *pp) { return pp ? pp->bad_plans : 0; }
pid_t rspd_planproc_pid(const rspd_planproc_t *pp) { return pp && pp->fd >= 0 ? pp->pid : 0; }

/* ---- the record check ---------------------------------------------------- */

static int bad(char *why, size_t n, const char *text)
{
    snprintf(why, n, "%s", text);
    return -1;
}

/* A NUL within n bytes and printable ASCII before it. */
static int text_ok(const char *s, size_t n, int may_be_empty)
{
    const void *z = memchr(s, 0, n);
    if (!z)
        return 0;
    const size_t len = (size_t)((const char *)z - s);
    if (!may_be_empty && len == 0)
        return 0;
    for (size_t i = 0; i < len; i++)
        if ((unsigned char)s[i] < 0x20 || (unsigned char)s[i] > 0x7e)
            return 0;
    return 1;
}

/* A JSON object's members without the braces, as rspd_status_log takes
 * them: strings closed (with escapes), brackets balanced outside strings,
 * no braces or brackets closed that were not opened. */
static int json_fragment_ok(const char *s)
{
    int depth = 0, in_str = 0;
    for (const char *c = s; *c; c++) {
        if (in_str) {
            if (*c == '\\') {
                if (!c[1])
                    return 0;
                c++;
            } else if (*c == '"') {
                in_str = 0;
            }
            continue;
        }
        if (*c == '"')
            in_str = 1;
        else if (*c == '{' || *c == '[')
            depth++;
        else if (*c == '}' || *c == ']') {
            if (--depth < 0)
                return 0;
        }
    }
    return !in_str && depth == 0;
}

/* The log events the planner writes (rspd_planner.c). */
static int event_ok(const char *e)
{
    static const char *known[] = {"crawl_length", "crawl_length_warm", "shape_table", "shape_search", "stops",
                                  "staged_plan"};
    for (size_t i = 0; i < sizeof known / sizeof known[0]; i++)
        if (!strcmp(e, known[i]))
            return 1;
    return 0;
}

static int info_ok(const rspd_status_info_t *i)
{
    const double v[] = {i->speed_mps, i->step_length, i->duration, i->planning_time, i->peak_joint_speed,
                        i->progress, i->amax, i->limit_use};
    for (size_t k = 0; k < sizeof v / sizeof v[0]; k++)
        if (!isfinite(v[k]) && !(k == 1 && isnan(v[k])))
            return 0;
    for (int k = 0; k < RSPD_MAX_PHASES; k++)
        if (!isfinite(i->phases[k]))
            return 0;
    return i->gait >= 0 && i->gait <= RSP_GAIT_REQUEST_T_GAIT_AUTO && i->n_phases >= 0 &&
           i->n_phases <= RSPD_MAX_PHASES && i->cycles >= 0 && (i->polished == 0 || i->polished == 1);
}

int rspd_planproc_check(const rspd_plan_msg_t *m, long len, const int64_t *known, int n_known, int64_t max_seq,
                        char *why, size_t n)
{
    if (len != (long)sizeof *m)
        return bad(why, n, "record of the wrong size");
    if (m->magic != RSPD_PLAN_MAGIC)
        return bad(why, n, "bad magic");
    if (m->type == RSPD_PLAN_MSG_STATE) {
        if ((m->ready != 0 && m->ready != 1) || (m->busy != 0 && m->busy != 1) || m->seq < 0 || m->seq > max_seq)
            return bad(why, n, "state record out of range (ready, busy, or a command never sent)");
        return 0;
    }
    if (m->type == RSPD_PLAN_MSG_LOG) {
        if (!text_ok(m->event, sizeof m->event, 0) || !event_ok(m->event))
            return bad(why, n, "log record of an unknown event");
        if (!text_ok(m->fields, sizeof m->fields, 1) || !json_fragment_ok(m->fields))
            return bad(why, n, "log record whose fields are not a printable JSON fragment");
        return 0;
    }
    if (m->type != RSPD_PLAN_MSG_REPORT && m->type != RSPD_PLAN_MSG_REFRESH && m->type != RSPD_PLAN_MSG_PLANNED)
        return bad(why, n, "unknown record type");
    int seen = 0;
    for (int i = 0; i < n_known && !seen; i++)
        seen = m->id > 0 && known[i] == m->id;
    if (!seen)
        return bad(why, n, "a request id rspd did not send");
    if (m->type == RSPD_PLAN_MSG_PLANNED)
        return m->slot >= 0 && m->slot < RSPD_SLOTS ? 0 : bad(why, n, "slot index out of range");
    if (m->type == RSPD_PLAN_MSG_REPORT && m->state != RSP_PLAN_STATUS_T_STATE_PLANNING &&
        m->state != RSP_PLAN_STATUS_T_STATE_REJECTED && m->state != RSP_PLAN_STATUS_T_STATE_ABORTED)
        return bad(why, n, "a state the planner does not report");
    if (!text_ok(m->reason, sizeof m->reason, 1))
        return bad(why, n, "reason not terminated or not printable");
    if (m->has_info != 0 && m->has_info != 1)
        return bad(why, n, "has_info out of range");
    if (m->has_info && !info_ok(&m->info))
        return bad(why, n, "info out of range or not finite");
    return 0;
}

/* ---- the child ----------------------------------------------------------- */

static void log_fields(rspd_planproc_t *pp, const char *event, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void log_fields(rspd_planproc_t *pp, const char *event, const char *fmt, ...)
{
    char f[600];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(f, sizeof f, fmt, ap);
    va_end(ap);
    rspd_status_log(pp->status, event, f);
}

static int spawn_child(rspd_planproc_t *pp)
{
    static const int dfl[] = {SIGPIPE, SIGINT, SIGTERM};
    const rspd_child_spec_t spec = {.exe = pp->exe, .argv = pp->argv, .sock_to = RSPD_PLAN_FD,
                                    .extra_fd = pp->shm_fd, .extra_to = RSPD_PLAN_SHM_FD,
                                    .default_signals = dfl, .n_default_signals = 3};
    pid_t pid = 0;
    int fd = -1;
    char why[4200 + 64];
    if (rspd_child_spawn(&spec, &pid, &fd, why, sizeof why)) {
        char q[9000], fields[9100]; /* a path of up to 4 KB, escaped */
        json_quote(why, q, sizeof q);
        snprintf(fields, sizeof fields, "\"reason\": %s", q);
        rspd_status_log(pp->status, "planner_spawn_failed", fields);
        return -1;
    }
    pp->fd = fd;
    pp->pid = pid;
    pp->closing = 0;
    pp->ready = pp->busy = 0;
    pp->acked = pp->seq;
    pp->backoff.started_us = rsp_clock_us();
    log_fields(pp, "planner_started", "\"pid\": %d", (int)pid);
    return 0;
}

static void remember(rspd_planproc_t *pp, int64_t id)
{
    if (pp->n_known == RSPD_PLAN_KNOWN_IDS) {
        memmove(pp->known, pp->known + 1, sizeof pp->known[0] * (RSPD_PLAN_KNOWN_IDS - 1));
        pp->n_known--;
    }
    pp->known[pp->n_known++] = id;
}

/* The exec's state as the planner asks about it (rspd_planner_io_t). */
static void mirror_exec(rspd_planproc_t *pp)
{
    if (!pp->exec)
        return;
    atomic_store(&pp->sh->holding, rspd_exec_holding(pp->exec));
    atomic_store(&pp->sh->robot_alive, rspd_exec_robot_alive(pp->exec));
}

static int send_cmd(rspd_planproc_t *pp, rspd_plan_cmd_t *c)
{
    if (pp->fd < 0 || pp->closing)
        return -1;
    c->magic = RSPD_PLAN_MAGIC;
    c->seq = pp->seq + 1;
    const ssize_t k = send(pp->fd, c, sizeof *c, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (k != (ssize_t)sizeof *c)
        return -1;
    pp->seq++;
    return 0;
}

static int send_request(rspd_planproc_t *pp, const rspd_request_t *r)
{
    rspd_plan_cmd_t c;
    memset(&c, 0, sizeof c);
    c.type = RSPD_PLAN_CMD_REQUEST;
    c.req = *r;
    mirror_exec(pp);
    if (send_cmd(pp, &c))
        return -1;
    remember(pp, r->id);
    return 0;
}

static void queue_request(rspd_planproc_t *pp, const rspd_request_t *r)
{
    if (pp->has_queued) {
        char why[96];
        snprintf(why, sizeof why, "superseded by request %lld before planning", (long long)r->id);
        rspd_status_report(pp->status, pp->queued.id, RSP_PLAN_STATUS_T_STATE_ABORTED, why, NULL);
    }
    pp->queued = *r;
    pp->has_queued = 1;
}

void rspd_planproc_submit(rspd_planproc_t *pp, const rspd_request_t *r)
{
    if (pp->disabled) {
        rspd_status_report(pp->status, r->id, RSP_PLAN_STATUS_T_STATE_REJECTED,
                           "planning is disabled: the planner process kept dying (see the log)", NULL);
        return;
    }
    if (pp->fd < 0 || pp->closing || pp->has_queued || send_request(pp, r))
        queue_request(pp, r); /* for the next child */
}

static void stop_text(char *out, size_t n, int64_t stop_id, const char *when)
{
    if (stop_id == 0)
        snprintf(out, n, "the daemon is shutting down (%s)", when);
    else
        snprintf(out, n, "stopped by request %lld %s", (long long)stop_id, when);
}

void rspd_planproc_cancel(rspd_planproc_t *pp, int64_t stop_id)
{
    /* the generation first (the child's polish sees it at once and a slot
     * it makes PENDING from now on is taken back by itself), then the
     * pending slots, as rspd_planner_cancel takes them */
    atomic_store(&pp->sh->stop[1], stop_id);
    atomic_fetch_add(&pp->sh->stop[0], 1);
    char why[96];
    if (pp->has_queued) {
        stop_text(why, sizeof why, stop_id, "before planning");
        rspd_status_report(pp->status, pp->queued.id, RSP_PLAN_STATUS_T_STATE_ABORTED, why, NULL);
        pp->has_queued = 0;
    }
    for (int i = 0; i < RSPD_SLOTS; i++) {
        int expect = RSPD_SLOT_PENDING;
        if (atomic_compare_exchange_strong(&pp->sh->slots[i].state, &expect, RSPD_SLOT_FREE)) {
            stop_text(why, sizeof why, stop_id, "before it started");
            rspd_status_report(pp->status, pp->sh->slots[i].request_id, RSP_PLAN_STATUS_T_STATE_ABORTED, why, NULL);
        }
    }
    rspd_plan_cmd_t c;
    memset(&c, 0, sizeof c);
    c.type = RSPD_PLAN_CMD_CANCEL;
    c.stop_id = stop_id;
    (void)send_cmd(pp, &c); /* no child: nothing of it to cancel */
}

int rspd_planproc_busy(rspd_planproc_t *pp) { return pp->busy || pp->has_queued || pp->acked < pp->seq; }
/* Disabled counts as ready: a request is answered at once (REJECTED). */
int rspd_planproc_ready(rspd_planproc_t *pp) { return pp->disabled || (pp->ready && pp->fd >= 0 && !pp->closing); }

static int is_final(int st)
{
    return st == RSP_PLAN_STATUS_T_STATE_DONE || st == RSP_PLAN_STATUS_T_STATE_ABORTED ||
           st == RSP_PLAN_STATUS_T_STATE_REJECTED;
}

/* What the dead child held: its requests ABORTED, its unfinished plans
 * taken back or failed (rspd_planproc.h). */
static void child_gone(rspd_planproc_t *pp, int status)
{
    char why[120];
    if (WIFSIGNALED(status))
        snprintf(why, sizeof why, "planner process died (signal %d)", WTERMSIG(status));
    else
        snprintf(why, sizeof why, "planner process exited (code %d)", WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    int aborted = 0, failed = 0, taken = 0;
    for (int i = 0; i < RSPD_SLOTS; i++) {
        rspd_slot_t *s = &pp->sh->slots[i];
        if (atomic_load(&s->plan) != RSPD_PLAN_FINISHING)
            continue;
        int expect = RSPD_SLOT_PENDING;
        if (atomic_compare_exchange_strong(&s->state, &expect, RSPD_SLOT_FREE)) {
            atomic_store(&s->plan, RSPD_PLAN_FAILED);
            rspd_status_report(pp->status, s->request_id, RSP_PLAN_STATUS_T_STATE_ABORTED, why, NULL);
            taken++;
        } else if (expect == RSPD_SLOT_ACTIVE) {
            /* moving to the start or standing there: the setpoint loop
             * reports the failure with the reason kept here */
            (void)rspd_status_refresh(pp->status, s->request_id, why, NULL);
            atomic_store_explicit(&s->plan, RSPD_PLAN_FAILED, memory_order_release);
            failed++;
        }
    }
    for (int k = 0; k < pp->n_known; k++) {
        const int64_t id = pp->known[k];
        const int st = rspd_status_state(pp->status, id);
        int in_slot = 0;
        for (int i = 0; i < RSPD_SLOTS; i++)
            in_slot |= pp->sh->slots[i].request_id == id && atomic_load(&pp->sh->slots[i].state) != RSPD_SLOT_FREE;
        if (!is_final(st) && st != RSP_PLAN_STATUS_T_STATE_EXECUTING && !in_slot) {
            rspd_status_report(pp->status, id, RSP_PLAN_STATUS_T_STATE_ABORTED, why, NULL);
            aborted++;
        }
    }
    pp->n_known = 0;
    char how[48];
    rspd_child_status_fields(status, how, sizeof how);
    log_fields(pp, "planner_exited",
               "\"pid\": %d, %s, \"reason\": \"%s\", \"requests_aborted\": %d, \"slots_taken_back\": %d, "
               "\"starts_failed\": %d",
               (int)pp->pid, how, why, aborted, taken, failed);
    if (pp->fd >= 0)
        close(pp->fd);
    pp->fd = -1;
    pp->pid = 0;
    pp->closing = 0;
    pp->ready = pp->busy = 0;
    pp->acked = pp->seq;
    if (rspd_child_backoff_exit(&pp->backoff, rsp_clock_us())) {
        pp->disabled = 1;
        log_fields(pp, "planning_disabled", "\"reason\": \"the planner process exited %d times in a row, each "
                   "within %d s of its start\"", pp->backoff.exits_in_row, RSPD_CHILD_STABLE_S);
        if (pp->has_queued) {
            rspd_status_report(pp->status, pp->queued.id, RSP_PLAN_STATUS_T_STATE_REJECTED,
                               "planning is disabled: the planner process kept dying (see the log)", NULL);
            pp->has_queued = 0;
        }
    }
}

/* The braking stops as the setpoint loop reads them: NULL, or what is
 * wrong. */
static const char *stops_invalid(const rspd_stops_t *st)
{
    if (st->n < 0 || st->n > RSPD_MAX_STOPS)
        return "stop count out of range";
    for (int k = 0; k < st->n; k++) {
        if (!rspd_stop_in_bounds(st, k) || !isfinite(st->t0[k]) || (k > 0 && !(st->t0[k] >= st->t0[k - 1])))
            return "a stop out of its arrays, or its starts not ascending and finite";
        for (int i = 0; i < st->len[k]; i++)
            if (!isfinite(st->plan[st->off[k] + i]))
                return "a stop's plan time is not finite";
    }
    return NULL;
}

/* A plan the child says it finished: its flat path and stops checked in
 * full. */
static void check_plan(rspd_planproc_t *pp, int slot, int64_t id)
{
    rspd_slot_t *s = &pp->sh->slots[slot];
    rsp_err_t err;
    snprintf(err.message, sizeof err.message, "duration or cycle out of range");
    const char *bad_stops = stops_invalid(&s->stops);
    if (s->request_id == id && rsp_flat_path_check(s->path, sizeof s->path, &err) == 0 && isfinite(s->duration) &&
        s->duration >= 0.0 && isfinite(s->cycle) && s->cycle >= 0.0 && !bad_stops)
        return;
    if (bad_stops)
        snprintf(err.message, sizeof err.message, "%s", bad_stops);
    pp->bad_plans++;
    char q[300];
    snprintf(q, sizeof q, "%s", s->request_id != id ? "the slot holds another request" : err.message);
    for (char *c = q; *c; c++)
        if (*c == '"' || *c == '\\')
            *c = '\'';
    log_fields(pp, "planner_bad_plan", "\"request_id\": %lld, \"slot\": %d, \"reason\": \"%s\"", (long long)id, slot,
               q);
    int expect = RSPD_SLOT_PENDING;
    if (atomic_compare_exchange_strong(&s->state, &expect, RSPD_SLOT_FREE))
        rspd_status_report(pp->status, id, RSP_PLAN_STATUS_T_STATE_ABORTED, "the planner's plan failed rspd's check",
                           NULL);
    atomic_store(&s->plan, RSPD_PLAN_FAILED);
}

static void take(rspd_planproc_t *pp, const rspd_plan_msg_t *m)
{
    switch (m->type) {
    case RSPD_PLAN_MSG_STATE:
        pp->ready = m->ready;
        pp->busy = m->busy;
        if (m->seq > pp->acked)
            pp->acked = m->seq;
        break;
    case RSPD_PLAN_MSG_REPORT:
        rspd_status_report(pp->status, m->id, m->state, m->reason, m->has_info ? &m->info : NULL);
        break;
    case RSPD_PLAN_MSG_REFRESH:
        (void)rspd_status_refresh(pp->status, m->id, m->reason, m->has_info ? &m->info : NULL);
        break;
    case RSPD_PLAN_MSG_LOG:
        rspd_status_log(pp->status, m->event, m->fields);
        break;
    case RSPD_PLAN_MSG_PLANNED:
        check_plan(pp, m->slot, m->id);
        break;
    default:
        break;
    }
}

/* Every record waiting (RECORDS_PER_POLL at most); -1 once the socket ended. */
static int take_records(rspd_planproc_t *pp)
{
    for (int i = 0; i < RECORDS_PER_POLL; i++) {
        memset(&pp->msg, 0, sizeof pp->msg);
        const ssize_t k = recv(pp->fd, &pp->msg, sizeof pp->msg, MSG_DONTWAIT | MSG_TRUNC);
        if (k == 0)
            return -1;
        if (k < 0)
            return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR ? 0 : -1;
        char why[120];
        if (rspd_planproc_check(&pp->msg, (long)k, pp->known, pp->n_known, pp->seq, why, sizeof why)) {
            pp->bad_records++;
            if (pp->bad_records <= LOGGED_BAD_RECORDS || pp->bad_records % 1000 == 0)
                log_fields(pp, "planner_bad_record", "\"pid\": %d, \"type\": %d, \"bytes\": %ld, \"reason\": \"%s\", "
                           "\"refused\": %lld", (int)pp->pid, (int)pp->msg.type, (long)k, why,
                           (long long)pp->bad_records);
            continue;
        }
        take(pp, &pp->msg);
    }
    return 0;
}

void rspd_planproc_poll(rspd_planproc_t *pp)
{
    mirror_exec(pp);
    if (pp->pid > 0) {
        if (pp->fd >= 0 && !pp->closing && take_records(pp) < 0) {
            pp->closing = 1; /* reaped below, or on a later poll */
            pp->closed_us = rsp_clock_us();
        }
        int status = 0;
        const pid_t w = waitpid(pp->pid, &status, WNOHANG);
        if (w == pp->pid) {
            if (pp->fd >= 0 && !pp->closing)
                (void)take_records(pp); /* what it said before it went */
            child_gone(pp, status);
        } else if (pp->closing && rsp_clock_us() - pp->closed_us > 2000000) {
            (void)kill(pp->pid, SIGKILL); /* its socket ended 2 s ago and it still runs: reaped next poll */
        }
        if (pp->fd >= 0 && !pp->closing && pp->has_queued && send_request(pp, &pp->queued) == 0)
            pp->has_queued = 0;
        return;
    }
    if (!pp->disabled && rsp_clock_us() >= pp->backoff.next_spawn_us) {
        if (spawn_child(pp) == 0) {
            pp->restarts++;
            if (pp->has_queued && send_request(pp, &pp->queued) == 0)
                pp->has_queued = 0;
        } else {
            pp->backoff.next_spawn_us = rsp_clock_us() + (int64_t)RSPD_CHILD_BACKOFF_MS * 1000;
        }
    }
}

int rspd_planproc_start(const rsp_model_t *model, const rspd_tables_t *tables, const char *tables_dir,
                        double polish_budget, const rspd_limits_t *limits, rspd_status_store_t *status,
                        rspd_planproc_t **out, rsp_err_t *err)
{
    rspd_planproc_t *pp = calloc(1, sizeof *pp);
    if (!pp)
        return rsp_err_set(err, RSP_ENOMEM, "rspd: out of memory");
    pp->model = model;
    pp->tables = tables;
    pp->status = status;
    pp->fd = -1;
    pp->shm_fd = -1;
    const size_t bytes = sizeof(rspd_plan_shared_t);
    int rc = RSP_OK;
    if (rspd_child_path(PLANNER_EXE, pp->exe, sizeof pp->exe) || access(pp->exe, X_OK))
        rc = rsp_err_set(err, RSP_EIO, "rspd: no planner %s next to rspd's own executable", PLANNER_EXE);
    if (!rc) {
        /* close-on-exec: only the child's dup of it survives its exec */
        pp->shm_fd = memfd_create("rspd-plan-slots", MFD_CLOEXEC);
        if (pp->shm_fd < 0 || ftruncate(pp->shm_fd, (off_t)bytes))
            rc = rsp_err_set(err, RSP_ENOMEM, "rspd: no shared memory for the plan slots (%zu bytes): %s", bytes,
                             strerror(errno));
    }
    if (!rc) {
        void *m = mmap(NULL, bytes, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_POPULATE, pp->shm_fd, 0);
        if (m == MAP_FAILED)
            rc = rsp_err_set(err, RSP_ENOMEM, "rspd: cannot map the plan slots: %s", strerror(errno));
        else
            pp->sh = m;
    }
    if (!rc) {
        /* the setpoint loop reads any page of a plan: all resident and
         * locked now, never faulted in the loop */
        pp->locked = mlock(pp->sh, bytes) == 0;
        pp->sh->magic = RSPD_PLAN_SHM_MAGIC;
        pp->sh->bytes = bytes;
        rc = rspd_slots_init(pp->sh->slots, RSPD_SLOTS, err);
    }
    if (rc) {
        rspd_planproc_destroy(pp);
        return rc;
    }
    snprintf(pp->tables_dir, sizeof pp->tables_dir, "%s", tables_dir);
    snprintf(pp->arg_budget, sizeof pp->arg_budget, "%.17g", polish_budget);
    snprintf(pp->arg_vmax, sizeof pp->arg_vmax, "%.17g", limits->vmax);
    snprintf(pp->arg_amax, sizeof pp->arg_amax, "%.17g", limits->amax);
    rsp_model_hash_hex(model, pp->model_hash);
    int a = 0;
    pp->argv[a++] = PLANNER_EXE;
    pp->argv[a++] = pp->tables_dir;
    pp->argv[a++] = pp->arg_budget;
    pp->argv[a++] = pp->arg_vmax;
    pp->argv[a++] = pp->arg_amax;
    pp->argv[a++] = pp->model_hash;
    for (int i = 0; i < tables->n_files; i++) {
        snprintf(pp->table_args[i], sizeof pp->table_args[i], "%s=%s", tables->names[i], tables->hashes[i]);
        pp->argv[a++] = pp->table_args[i];
    }
    pp->argv[a] = NULL;
    if (spawn_child(pp)) {
        rspd_planproc_destroy(pp);
        return rsp_err_set(err, RSP_EIO, "rspd: cannot start the planner process %s", pp->exe);
    }
    *out = pp;
    return RSP_OK;
}

void rspd_planproc_destroy(rspd_planproc_t *pp)
{
    if (!pp)
        return;
    if (pp->pid > 0) {
        /* the end of its socket is its signal to quit (its solve polls a
         * flag that the end sets) */
        if (pp->fd >= 0)
            (void)shutdown(pp->fd, SHUT_RDWR);
        (void)rspd_child_reap_within(pp->pid, RSPD_PLAN_QUIT_MS);
    }
    if (pp->fd >= 0)
        close(pp->fd);
    if (pp->sh)
        munmap(pp->sh, sizeof(rspd_plan_shared_t));
    if (pp->shm_fd >= 0)
        close(pp->shm_fd);
    free(pp);
}
