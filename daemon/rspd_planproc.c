/* rspd's side of the planner process (rspd_planproc.h). */
#define _GNU_SOURCE /* memfd_create */
#include "rspd_planproc.h"
#include "rspd_child.h"

#include "json_out.h"

#include "rsp/rsp_clock.h"
#include "rsp/rsp_ik.h"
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
    rspd_plan_shared_t *sh;    /* the child's staging slots and the stop generation */
    rspd_slot_t *slots;        /* rspd's own slots, the only ones the setpoint loop reads */
    int shm_fd, locked;
    int own[RSPD_SLOTS];       /* staging slot i is copied into slots[i] (ACTIVE for the child) */
    double vmax_limit, amax_limit;
    char exe[4096];
    char *argv[8 + RSPD_MAX_TABLE_FILES];
    char arg_budget[32], arg_vmax[32], arg_amax[32], model_hash[65], tables_dir[4096];
    char table_args[RSPD_MAX_TABLE_FILES][64 + 65 + 2];
    /* the child */
    pid_t pid;
    int fd;                    /* rspd's end of the pair, -1 while none */
    int closing;               /* its socket ended: waiting to reap it */
    int64_t closed_us, heard_us; /* heard_us: its last valid record */
    rspd_child_backoff_t backoff;
    int disabled;
    int ready, busy;
    int64_t seq, acked;        /* commands sent, the last one the child took */
    int64_t known[RSPD_PLAN_KNOWN_IDS];
    rspd_request_t known_req[RSPD_PLAN_KNOWN_IDS]; /* the request of each known id, as rspd validated it */
    int n_known;
    int cancel_pending;        /* a CANCEL not yet sent (socket full) */
    int64_t cancel_stop_id;
    int has_queued;            /* a request waiting for a child */
    rspd_request_t queued;
    int64_t restarts, bad_records, bad_plans;
    rspd_plan_msg_t msg;
};

size_t rspd_planproc_shared_bytes(void) { return sizeof(rspd_plan_shared_t); }
rspd_slot_t *rspd_planproc_slots(rspd_planproc_t *pp) { return pp->slots; }
int rspd_planproc_locked(const rspd_planproc_t *pp) { return pp->locked; }
void rspd_planproc_set_exec(rspd_planproc_t *pp, rspd_exec_t *exec) { pp->exec = exec; }
int64_t rspd_planproc_restarts(const rspd_planproc_t *pp) { return pp ? pp->restarts : 0; }
int64_t rspd_planproc_bad_records(const rspd_planproc_t *pp) { return pp ? pp->bad_records : 0; }
int64_t rspd_planproc_bad_plans(const rspd_planproc_t *pp) { return pp ? pp->bad_plans : 0; }
pid_t rspd_planproc_pid(const rspd_planproc_t *pp) { return pp && pp->fd >= 0 ? pp->pid : 0; }

static void mirror_slots(rspd_planproc_t *pp, int take_new);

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
 * no braces or brackets closed that were not opened, and no top-level key
 * that rspd writes itself ("event", "wall_us"): a duplicate would fake the
 * record for most readers. */
static int json_fragment_ok(const char *s)
{
    int depth = 0, in_str = 0;
    const char *str = NULL; /* the top-level string being read */
    for (const char *c = s; *c; c++) {
        if (in_str) {
            if (*c == '\\') {
                if (!c[1])
                    return 0;
                c++;
            } else if (*c == '"') {
                in_str = 0;
                if (str) {
                    const char *after = c + 1;
                    while (*after == ' ')
                        after++;
                    const size_t len = (size_t)(c - str);
                    if (*after == ':' && ((len == 5 && !memcmp(str, "event", 5)) ||
                                          (len == 7 && !memcmp(str, "wall_us", 7))))
                        return 0;
                    str = NULL;
                }
            }
            continue;
        }
        if (*c == '"') {
            in_str = 1;
            str = depth == 0 ? c + 1 : NULL;
        } else if (*c == '{' || *c == '[')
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
                        i->progress, i->amax, i->limit_use, i->stride};
    for (size_t k = 0; k < sizeof v / sizeof v[0]; k++) /* all of them >= 0; a length not yet chosen NAN */
        if ((!isfinite(v[k]) && !((k == 1 || k == 8) && isnan(v[k]))) || v[k] < 0.0)
            return 0;
    if (i->progress > 1.0)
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
    pp->backoff.started_us = pp->heard_us = rsp_clock_us();
    log_fields(pp, "planner_started", "\"pid\": %d", (int)pid);
    return 0;
}

static int is_final(int st)
{
    return st == RSP_PLAN_STATUS_T_STATE_DONE || st == RSP_PLAN_STATUS_T_STATE_ABORTED ||
           st == RSP_PLAN_STATUS_T_STATE_REJECTED;
}

/* 1 if request id is in one of rspd's own slots. */
static int in_own_slot(const rspd_planproc_t *pp, int64_t id)
{
    for (int i = 0; i < RSPD_SLOTS; i++)
        if (pp->own[i] && pp->slots[i].request_id == id)
            return 1;
    return 0;
}

/* The request rspd sent as id, NULL if it is not known. */
static const rspd_request_t *known_request(const rspd_planproc_t *pp, int64_t id)
{
    for (int i = 0; i < pp->n_known; i++)
        if (id > 0 && pp->known[i] == id)
            return &pp->known_req[i];
    return NULL;
}

/* Keeps r among the known requests. A full store forgets the oldest one
 * that is over (final, in no slot of rspd's), else the oldest in no slot:
 * a request being planned or streamed keeps its records accepted however
 * many others come. */
static void remember(rspd_planproc_t *pp, const rspd_request_t *r)
{
    if (pp->n_known == RSPD_PLAN_KNOWN_IDS) {
        int drop = -1;
        for (int i = 0; i < pp->n_known && drop < 0; i++)
            if (is_final(rspd_status_state(pp->status, pp->known[i])) && !in_own_slot(pp, pp->known[i]))
                drop = i;
        for (int i = 0; i < pp->n_known && drop < 0; i++)
            if (!in_own_slot(pp, pp->known[i]))
                drop = i;
        if (drop < 0)
            drop = 0;
        memmove(pp->known + drop, pp->known + drop + 1, sizeof pp->known[0] * (size_t)(pp->n_known - drop - 1));
        memmove(pp->known_req + drop, pp->known_req + drop + 1,
                sizeof pp->known_req[0] * (size_t)(pp->n_known - drop - 1));
        pp->n_known--;
    }
    pp->known[pp->n_known] = r->id;
    pp->known_req[pp->n_known++] = *r;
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
    remember(pp, r);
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

/* The child takes a request only when it holds none: it then works on at
 * most one at a time, whose id rspd keeps known, and the newest of those
 * that came meanwhile waits here (as the planner's own queue would keep
 * it). */
static int child_idle(const rspd_planproc_t *pp)
{
    return pp->fd >= 0 && !pp->closing && pp->ready && !pp->busy && pp->acked == pp->seq && !pp->cancel_pending;
}

void rspd_planproc_submit(rspd_planproc_t *pp, const rspd_request_t *r)
{
    if (pp->disabled) {
        rspd_status_report(pp->status, r->id, RSP_PLAN_STATUS_T_STATE_REJECTED,
                           "planning is disabled: the planner process kept dying (see the log)", NULL);
        return;
    }
    if (pp->has_queued || !child_idle(pp) || send_request(pp, r))
        queue_request(pp, r); /* for when the child is free */
}

static void stop_text(char *out, size_t n, int64_t stop_id, const char *when)
{
    if (stop_id == 0)
        snprintf(out, n, "the daemon is shutting down (%s)", when);
    else
        snprintf(out, n, "stopped by request %lld %s", (long long)stop_id, when);
}

static void send_cancel(rspd_planproc_t *pp)
{
    rspd_plan_cmd_t c;
    memset(&c, 0, sizeof c);
    c.type = RSPD_PLAN_CMD_CANCEL;
    c.stop_id = pp->cancel_stop_id;
    if (send_cmd(pp, &c) == 0 || pp->fd < 0 || pp->closing)
        pp->cancel_pending = 0; /* sent, or no child to cancel in (a new one starts empty) */
    else
        pp->cancel_pending = 1; /* socket full: sent again on the next poll, before any request */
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
    stop_text(why, sizeof why, stop_id, "before it started");
    for (int i = 0; i < RSPD_SLOTS; i++) {
        int expect = RSPD_SLOT_PENDING;
        if (pp->own[i]) {
            if (atomic_compare_exchange_strong(&pp->slots[i].state, &expect, RSPD_SLOT_FREE))
                rspd_status_report(pp->status, pp->slots[i].request_id, RSP_PLAN_STATUS_T_STATE_ABORTED, why, NULL);
        } else if (atomic_compare_exchange_strong(&pp->sh->slots[i].state, &expect, RSPD_SLOT_FREE)) {
            /* staged and not yet taken: its id is the child's word, so only
             * a request rspd sent is reported */
            const int64_t id = pp->sh->slots[i].request_id;
            if (known_request(pp, id))
                rspd_status_report(pp->status, id, RSP_PLAN_STATUS_T_STATE_ABORTED, why, NULL);
        }
    }
    pp->cancel_stop_id = stop_id;
    send_cancel(pp);
}

/* 0 (no entry) is an id the store no longer holds, which it evicts only
 * once final: not live. */
static int unsettled(const rspd_planproc_t *pp, int64_t id)
{
    const int st = rspd_status_state(pp->status, id);
    return st != 0 && !is_final(st) && st != RSP_PLAN_STATUS_T_STATE_EXECUTING && !in_own_slot(pp, id);
}

int rspd_planproc_unsettled(const rspd_planproc_t *pp)
{
    int n = pp->has_queued;
    for (int k = 0; k < pp->n_known; k++)
        n += unsettled(pp, pp->known[k]);
    return n;
}

void rspd_planproc_abort_unsettled(rspd_planproc_t *pp, const char *why)
{
    if (pp->has_queued) {
        rspd_status_report(pp->status, pp->queued.id, RSP_PLAN_STATUS_T_STATE_ABORTED, why, NULL);
        pp->has_queued = 0;
    }
    for (int k = 0; k < pp->n_known; k++)
        if (unsettled(pp, pp->known[k]))
            rspd_status_report(pp->status, pp->known[k], RSP_PLAN_STATUS_T_STATE_ABORTED, why, NULL);
    /* a start taken into rspd's slots that the setpoint loop, gone now,
     * never took */
    for (int i = 0; i < RSPD_SLOTS; i++) {
        int expect = RSPD_SLOT_PENDING;
        if (pp->own[i] && atomic_compare_exchange_strong(&pp->slots[i].state, &expect, RSPD_SLOT_FREE))
            rspd_status_report(pp->status, pp->slots[i].request_id, RSP_PLAN_STATUS_T_STATE_ABORTED, why, NULL);
    }
}

int rspd_planproc_busy(rspd_planproc_t *pp) { return pp->busy || pp->has_queued || pp->acked < pp->seq; }
/* Disabled counts as ready: a request is answered at once (REJECTED). */
int rspd_planproc_ready(rspd_planproc_t *pp) { return pp->disabled || (pp->ready && pp->fd >= 0 && !pp->closing); }

/* No more children: logged, the queued request REJECTED, and every later
 * one. */
static void disable_planning(rspd_planproc_t *pp, const char *what)
{
    pp->disabled = 1;
    log_fields(pp, "planning_disabled", "\"reason\": \"%s %d times in a row, each within %d s of its start\"", what,
               pp->backoff.exits_in_row, RSPD_CHILD_STABLE_S);
    if (pp->has_queued) {
        rspd_status_report(pp->status, pp->queued.id, RSP_PLAN_STATUS_T_STATE_REJECTED,
                           "planning is disabled: the planner process kept dying (see the log)", NULL);
        pp->has_queued = 0;
    }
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
    /* what it finished before it went is checked and kept */
    mirror_slots(pp, 1);
    int aborted = 0, failed = 0, taken = 0;
    for (int i = 0; i < RSPD_SLOTS; i++) {
        rspd_slot_t *S = &pp->sh->slots[i], *P = &pp->slots[i];
        if (!pp->own[i]) {
            /* a staging slot rspd never took: the next child starts on it afresh */
            atomic_store(&S->plan, RSPD_PLAN_FAILED);
            atomic_store(&S->state, RSPD_SLOT_FREE);
            continue;
        }
        if (atomic_load(&P->plan) != RSPD_PLAN_FINISHING)
            continue; /* finished (runs on from rspd's copy) or failed already */
        (void)rspd_status_refresh(pp->status, P->request_id, why, NULL);
        atomic_store_explicit(&P->plan, RSPD_PLAN_FAILED, memory_order_release);
        int expect = RSPD_SLOT_PENDING;
        if (atomic_compare_exchange_strong(&P->state, &expect, RSPD_SLOT_FREE)) {
            rspd_status_report(pp->status, P->request_id, RSP_PLAN_STATUS_T_STATE_ABORTED, why, NULL);
            taken++;
        } else if (expect == RSPD_SLOT_ACTIVE) {
            failed++; /* moving to the start or standing there: the loop reports it with this reason */
        }
    }
    for (int k = 0; k < pp->n_known; k++) {
        const int64_t id = pp->known[k];
        if (unsettled(pp, id)) {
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
    if (rspd_child_backoff_exit(&pp->backoff, rsp_clock_us()))
        disable_planning(pp, "the planner process exited");
}

/* ---- rspd's own slots ------------------------------------------------------
 * The child writes its plans into staging slots in the shared mapping; the
 * setpoint loop reads only rspd's slots. A staged start is copied when the
 * child makes its staging slot PENDING (rspd then holds that slot ACTIVE, so
 * the child cannot take it back or reuse it), a finished plan when the child
 * makes it READY; each copy is checked before rspd itself makes its own slot
 * PENDING or READY. What the child writes afterwards reaches nothing the
 * loop reads, and the limits, ramp and snapshot policy come from rspd's own
 * record of the request. */

#define BODY_REACH 10.0 /* m: a body pose farther than this from the plan's origin is no plan of rspd's */

/* The braking stops as the setpoint loop reads them: NULL, or what is
 * wrong. end: the plan time they must start within. */
static const char *stops_invalid(const rspd_stops_t *st, double end)
{
    if (st->n < 0 || st->n > RSPD_MAX_STOPS)
        return "stop count out of range";
    for (int k = 0; k < st->n; k++) {
        if (!rspd_stop_in_bounds(st, k) || !isfinite(st->t0[k]) || (k > 0 && !(st->t0[k] >= st->t0[k - 1])))
            return "a stop out of its arrays, or its starts not ascending and finite";
        if (!(st->t0[k] >= 0.0 && st->t0[k] <= end))
            return "a stop starts outside the plan";
        for (int i = 0; i < st->len[k]; i++)
            if (!isfinite(st->plan[st->off[k] + i]))
                return "a stop's plan time is not finite";
    }
    return NULL;
}

/* A start rspd can move the robot to: NULL, or what is wrong. */
static const char *start_invalid(const rspd_planproc_t *pp, const rspd_slot_t *d, const rspd_request_t *r)
{
    if (!r)
        return "a request id rspd did not send";
    if (d->gait != RSP_GAIT_REQUEST_T_GAIT_CRAWL && d->gait != RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME)
        return "an unknown gait";
    if (r->gait != RSP_GAIT_REQUEST_T_GAIT_AUTO && d->gait != r->gait)
        return "not the gait of its request";
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        if (!isfinite(d->q_start[j]))
            return "a start joint is not finite";
    for (int l = 0; l < RSP_NUM_LIMBS; l++)
        if (!rsp_within_limits(pp->model, &d->q_start[RSP_LIMB_JOINTS * l]))
            return "a start joint is outside its limits";
    for (int k = 0; k < 4; k++)
        if (!isfinite(d->body_start[k]))
            return "the start body pose is not finite";
    if (fabs(d->body_start[0]) > BODY_REACH || fabs(d->body_start[1]) > BODY_REACH ||
        fabs(d->body_start[2]) > 2.0 || fabs(d->body_start[3]) > 2.0 * M_PI)
        return "the start body pose is out of reach";
    return NULL;
}

/* The plan in rspd's slot P, copied from staging: NULL, or what is wrong
 * (err holds the flat path's reason). */
static const char *copy_invalid(const rspd_slot_t *P, int n_zmp, rsp_err_t *err)
{
    if (rsp_flat_path_check(P->path, sizeof P->path, err))
        return err->message;
    if (!isfinite(P->duration) || !(P->duration > 0.0) || !isfinite(P->cycle) || !(P->cycle >= 0.0))
        return "duration or cycle out of range";
    const double path_T = rsp_flat_path_duration(P->path, sizeof P->path);
    if (P->gait == RSP_GAIT_REQUEST_T_GAIT_CRAWL) {
        const double c = rsp_flat_path_cycle_time(P->path, sizeof P->path);
        if (!(P->cycle > 0.0) || !(fabs(P->cycle - c) <= 1e-9 * c))
            return "the crawl's cycle is not its path's";
    } else if (P->cycle != 0.0 || !(P->duration <= path_T * (1.0 + 1e-12)))
        return "the two-at-a-time runs past its path, or has a cycle";
    const char *bad = stops_invalid(&P->stops, P->gait == RSP_GAIT_REQUEST_T_GAIT_CRAWL ? P->cycle : P->duration);
    if (bad)
        return bad;
    if (n_zmp < 0 || n_zmp > RSPD_ZMP_CAPACITY || !isfinite(P->zmp_dt) || !(P->zmp_dt >= 0.0) ||
        (n_zmp > 1 && !(P->zmp_dt > 0.0)))
        return "the true-ZMP samples are out of range";
    /* NAN marks a sample without a true ZMP (no normal force) */
    for (int i = 0; i < n_zmp; i++)
        if (fabs(P->zmp_true[i][0]) > BODY_REACH + 1e3 || fabs(P->zmp_true[i][1]) > BODY_REACH + 1e3)
            return "a true-ZMP sample is out of reach";
    return NULL;
}

static void log_bad_plan(rspd_planproc_t *pp, int64_t id, int slot, const char *why)
{
    pp->bad_plans++;
    char q[300];
    snprintf(q, sizeof q, "%s", why);
    for (char *c = q; *c; c++)
        if (*c == '"' || *c == '\\')
            *c = '\'';
    log_fields(pp, "planner_bad_plan", "\"request_id\": %lld, \"slot\": %d, \"reason\": \"%s\"", (long long)id, slot,
               q);
}

/* Copies the finished plan of staging slot i into rspd's slot and checks
 * the copy: 1 ready, 0 not finished yet, -1 refused (why), -2 the planner
 * failed it (and said so). */
static int take_plan(rspd_planproc_t *pp, int i, char *why, size_t n)
{
    const rspd_slot_t *S = &pp->sh->slots[i];
    rspd_slot_t *P = &pp->slots[i];
    const int st = atomic_load_explicit(&S->plan, memory_order_acquire);
    if (st == RSPD_PLAN_FINISHING)
        return 0;
    if (st != RSPD_PLAN_READY)
        return -2;
    P->duration = S->duration;
    P->cycle = S->cycle;
    P->stops = S->stops;
    const int nz = S->n_zmp; /* read once: what is checked is what bounds the copy */
    const int ok_nz = nz >= 0 && nz <= RSPD_ZMP_CAPACITY;
    P->n_zmp = ok_nz ? nz : 0;
    P->zmp_dt = S->zmp_dt;
    memcpy(P->zmp_true, S->zmp_true, sizeof P->zmp_true[0] * (size_t)P->n_zmp);
    memcpy(P->path, S->path, sizeof P->path);
    rsp_err_t err;
    const char *bad = copy_invalid(P, ok_nz ? nz : -1, &err);
    if (bad) {
        snprintf(why, n, "the planner's plan failed rspd's check: %s", bad);
        return -1;
    }
    return 1;
}

/* Gives staging slot i back to the child (FREE) with its start refused. */
static void refuse_start(rspd_planproc_t *pp, int i, int64_t id, const char *what)
{
    char why[200];
    snprintf(why, sizeof why, "the planner's start failed rspd's check: %s", what);
    log_bad_plan(pp, id, i, why);
    if (known_request(pp, id))
        rspd_status_report(pp->status, id, RSP_PLAN_STATUS_T_STATE_ABORTED, why, NULL);
    atomic_store(&pp->sh->slots[i].plan, RSPD_PLAN_FAILED);
    atomic_store(&pp->sh->slots[i].state, RSPD_SLOT_FREE);
}

/* A start the child staged in slot i: taken into rspd's slot i when that
 * is free of its last plan and its snapshot readers. */
static void take_staged(rspd_planproc_t *pp, int i)
{
    rspd_slot_t *S = &pp->sh->slots[i], *P = &pp->slots[i];
    if (atomic_load(&P->state) != RSPD_SLOT_FREE || atomic_load(&P->readers) != 0)
        return;
    int expect = RSPD_SLOT_PENDING;
    if (!atomic_compare_exchange_strong(&S->state, &expect, RSPD_SLOT_ACTIVE))
        return;
    P->request_id = S->request_id;
    P->gait = S->gait;
    memcpy(P->q_start, S->q_start, sizeof P->q_start);
    memcpy(P->body_start, S->body_start, sizeof P->body_start);
    const rspd_request_t *r = known_request(pp, P->request_id);
    const char *bad = start_invalid(pp, P, r);
    if (bad) {
        refuse_start(pp, i, P->request_id, bad);
        return;
    }
    P->vmax = r->vmax;
    P->amax = r->amax;
    P->ramp_time = RSPD_RAMP_TIME;
    P->snapshots = r->snapshots;
    atomic_store(&P->plan, RSPD_PLAN_FINISHING);
    char why[300];
    const int got = take_plan(pp, i, why, sizeof why);
    if (got == -1 || got == -2) {
        /* never started: ABORTED with rspd's reason, or with the one the
         * planner left (it could not take the slot back itself) */
        if (got == -1) {
            log_bad_plan(pp, P->request_id, i, why);
            rspd_status_report(pp->status, P->request_id, RSP_PLAN_STATUS_T_STATE_ABORTED, why, NULL);
        } else {
            (void)rspd_status_finish(pp->status, P->request_id, RSP_PLAN_STATUS_T_STATE_ABORTED);
        }
        atomic_store(&P->plan, RSPD_PLAN_FAILED);
        atomic_store(&S->state, RSPD_SLOT_FREE);
        return;
    }
    if (got == 1)
        atomic_store_explicit(&P->plan, RSPD_PLAN_READY, memory_order_release);
    pp->own[i] = 1;
    atomic_store_explicit(&P->state, RSPD_SLOT_PENDING, memory_order_release);
}

/* One turn over the slots: staged starts and finished plans taken, and
 * staging slots whose plan rspd has ended given back to the child. */
static void mirror_slots(rspd_planproc_t *pp, int take_new)
{
    for (int i = 0; i < RSPD_SLOTS; i++) {
        rspd_slot_t *S = &pp->sh->slots[i], *P = &pp->slots[i];
        if (!pp->own[i]) {
            if (take_new)
                take_staged(pp, i);
            continue;
        }
        if (atomic_load(&P->state) == RSPD_SLOT_FREE) {
            /* ended by the loop, or taken back by a stop */
            pp->own[i] = 0;
            atomic_store(&S->state, RSPD_SLOT_FREE);
            continue;
        }
        if (atomic_load(&P->plan) != RSPD_PLAN_FINISHING)
            continue;
        char why[300];
        const int got = take_plan(pp, i, why, sizeof why);
        if (got == 1) {
            atomic_store_explicit(&P->plan, RSPD_PLAN_READY, memory_order_release);
        } else if (got < 0) {
            if (got == -1) {
                log_bad_plan(pp, P->request_id, i, why);
                (void)rspd_status_refresh(pp->status, P->request_id, why, NULL);
            }
            /* the reason first, then the failure the loop reports */
            atomic_store_explicit(&P->plan, RSPD_PLAN_FAILED, memory_order_release);
            int expect = RSPD_SLOT_PENDING;
            if (atomic_compare_exchange_strong(&P->state, &expect, RSPD_SLOT_FREE)) /* not started yet */
                (void)rspd_status_finish(pp->status, P->request_id, RSP_PLAN_STATUS_T_STATE_ABORTED);
        }
    }
}

int rspd_planproc_poll_ms(const rspd_planproc_t *pp)
{
    int waiting = pp->busy || pp->acked < pp->seq;
    for (int i = 0; i < RSPD_SLOTS; i++)
        waiting |= pp->own[i] && atomic_load(&pp->slots[i].plan) == RSPD_PLAN_FINISHING;
    return waiting ? 2 : 20;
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
    case RSPD_PLAN_MSG_REPORT: {
        /* the planner's word never moves a request out of a final state
         * (a stop may have ended it before this record was read) nor out
         * of EXECUTING, and a plan rspd holds is ended by rspd alone */
        const int st = rspd_status_state(pp->status, m->id);
        if (!is_final(st) && st != RSP_PLAN_STATUS_T_STATE_EXECUTING &&
            (m->state == RSP_PLAN_STATUS_T_STATE_PLANNING || !in_own_slot(pp, m->id)))
            rspd_status_report(pp->status, m->id, m->state, m->reason, m->has_info ? &m->info : NULL);
        break;
    }
    case RSPD_PLAN_MSG_REFRESH: /* a reason or info for a live request (refresh leaves final ones be) */
        (void)rspd_status_refresh(pp->status, m->id, m->reason, m->has_info ? &m->info : NULL);
        break;
    case RSPD_PLAN_MSG_LOG:
        rspd_status_log(pp->status, m->event, m->fields);
        break;
    case RSPD_PLAN_MSG_PLANNED:
        mirror_slots(pp, 1); /* the plan itself is taken from its READY, record or not */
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
        pp->heard_us = rsp_clock_us();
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
        } else if (!pp->closing && rsp_clock_us() - pp->heard_us > (int64_t)RSPD_PLAN_SILENT_MS * 1000) {
            /* alive and silent (it states itself every second): hung */
            log_fields(pp, "planner_hung", "\"pid\": %d, \"silent_ms\": %lld", (int)pp->pid,
                       (long long)((rsp_clock_us() - pp->heard_us) / 1000));
            (void)kill(pp->pid, SIGKILL);
            pp->heard_us = rsp_clock_us(); /* once: reaped on a later poll */
        }
        if (pp->pid > 0 && pp->fd >= 0 && !pp->closing) {
            if (pp->cancel_pending)
                send_cancel(pp);
            if (pp->has_queued && child_idle(pp) && send_request(pp, &pp->queued) == 0)
                pp->has_queued = 0;
        }
        mirror_slots(pp, pp->pid > 0 && pp->fd >= 0 && !pp->closing);
        return;
    }
    mirror_slots(pp, 0);
    if (!pp->disabled && rsp_clock_us() >= pp->backoff.next_spawn_us) {
        if (spawn_child(pp) == 0) {
            pp->restarts++; /* a queued request goes once the child says it is ready */
        } else {
            /* a start that fails counts as an exit: backoff, then given up */
            pp->backoff.started_us = rsp_clock_us();
            if (rspd_child_backoff_exit(&pp->backoff, pp->backoff.started_us))
                disable_planning(pp, "the planner process could not be started");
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
        pp->sh->magic = RSPD_PLAN_SHM_MAGIC;
        pp->sh->bytes = bytes;
        rc = rspd_slots_init(pp->sh->slots, RSPD_SLOTS, err);
    }
    if (!rc) {
        /* rspd's own slots: the setpoint loop reads any page of a plan, so
         * all resident and locked now, never faulted in the loop */
        void *m = mmap(NULL, sizeof(rspd_slot_t) * RSPD_SLOTS, PROT_READ | PROT_WRITE,
                       MAP_PRIVATE | MAP_ANONYMOUS | MAP_POPULATE, -1, 0);
        if (m == MAP_FAILED)
            rc = rsp_err_set(err, RSP_ENOMEM, "rspd: no memory for the plan slots: %s", strerror(errno));
        else
            pp->slots = m;
    }
    if (!rc) {
        pp->locked = mlock(pp->slots, sizeof(rspd_slot_t) * RSPD_SLOTS) == 0;
        if (!pp->locked)
            fprintf(stderr, "rspd: warning: the plan slots (%zu bytes) could not be locked in memory (%s): the "
                            "setpoint loop may page-fault (raise RLIMIT_MEMLOCK, or LimitMEMLOCK= in the unit)\n",
                    sizeof(rspd_slot_t) * RSPD_SLOTS, strerror(errno));
        rc = rspd_slots_init(pp->slots, RSPD_SLOTS, err);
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
    if (pp->slots)
        munmap(pp->slots, sizeof(rspd_slot_t) * RSPD_SLOTS);
    if (pp->shm_fd >= 0)
        close(pp->shm_fd);
    free(pp);
}
