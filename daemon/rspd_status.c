/* Plan status and request log (rspd_status.h). */
#include "rspd_status.h"

#include "rsp/rsp_clock.h"

#include "rsp/rsp_error.h"

#include <math.h>
#include <string.h>
#include <time.h>

const char *rspd_state_name(int st)
{
    switch (st) {
    case RSP_PLAN_STATUS_T_STATE_ACCEPTED: return "accepted";
    case RSP_PLAN_STATUS_T_STATE_PLANNING: return "planning";
    case RSP_PLAN_STATUS_T_STATE_EXECUTING: return "executing";
    case RSP_PLAN_STATUS_T_STATE_DONE: return "done";
    case RSP_PLAN_STATUS_T_STATE_REJECTED: return "rejected";
    case RSP_PLAN_STATUS_T_STATE_ABORTED: return "aborted";
    default: return "?";
    }
}

static int64_t wall_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

int rspd_status_init(rspd_status_store_t *s, lcm_t *lcm, const char *log_path, char *why, int n)
{
    memset(s, 0, sizeof *s);
    s->lcm = lcm;
    s->rej.credit = RSPD_REJECT_BURST_BYTES;
    if (rspd_log_open(&s->log, log_path, why, n))
        return RSP_EIO;
    pthread_mutex_init(&s->mu, NULL);
    return RSP_OK;
}

static void close_window_locked(rspd_status_store_t *s, int64_t now, int force);

void rspd_status_close(rspd_status_store_t *s)
{
    pthread_mutex_lock(&s->mu);
    close_window_locked(s, rsp_clock_us(), 1);
    rspd_log_close(&s->log);
    pthread_mutex_unlock(&s->mu);
    pthread_mutex_destroy(&s->mu);
}

/* A number as JSON at b[off..n): %.9g, or null when not finite. */
static size_t put_num(char *b, size_t off, size_t n, const char *key, double v)
{
    if (off >= n)
        return off;
    const int k = isfinite(v) ? snprintf(b + off, n - off, ", \"%s\": %.9g", key, v)
                              : snprintf(b + off, n - off, ", \"%s\": null", key);
    return off + (k > 0 ? (size_t)k : 0);
}

static int find(const rspd_status_store_t *s, int64_t id)
{
    for (int i = 0; i < s->n; i++)
        if (s->recent[i].id == id)
            return i;
    return -1;
}

static void publish_locked(rspd_status_store_t *s, int i)
{
    rsp_plan_status_t m;
    memset(&m, 0, sizeof m);
    const rspd_status_info_t *in = &s->recent[i].info;
    m.utime = rsp_clock_us();
    m.request_id = s->recent[i].id;
    m.state = (int8_t)s->recent[i].state;
    m.reason = s->recent[i].reason;
    m.gait = (int8_t)in->gait;
    m.speed_mps = in->speed_mps;
    m.speed_ftmin = in->speed_mps * 60.0 / 0.3048;
    m.step_length = in->step_length;
    m.stride = in->stride;
    m.cycles = in->cycles;
    m.duration = in->duration;
    m.num_phases = in->n_phases;
    double ph[RSPD_MAX_PHASES];
    memcpy(ph, in->phases, sizeof ph);
    m.phase_times = ph;
    m.planning_time = in->planning_time;
    m.polished = in->polished ? 1 : 0;
    m.peak_joint_speed = in->peak_joint_speed;
    m.amax = in->amax;
    m.limit_use = in->limit_use;
    m.progress = in->progress;
    m.snapshot_failures = s->recent[i].snapshot_failures;
    m.log_records_lost = s->recent[i].log_lost;
    (void)rsp_plan_status_t_publish(s->lcm, "RSP_PLAN_STATUS", &m);
}

static uint64_t fnv1a(uint64_t h, const char *p, int skip_digits)
{
    for (; p && *p; p++) {
        if (skip_digits && *p >= '0' && *p <= '9')
            continue;
        h = (h ^ (unsigned char)*p) * 1099511628211ull;
    }
    return h;
}

/* The summary of the open window into s->summary; its length (0: nothing
 * was aggregated). */
static size_t format_summary_locked(rspd_status_store_t *s, int64_t now)
{
    const rspd_reject_window_t *w = &s->rej;
    if (w->suppressed == 0)
        return 0;
    char *b = s->summary;
    const size_t n = sizeof s->summary;
    size_t off = (size_t)snprintf(b, n, "\"event\": \"rejections\", \"window_s\": %.3f, \"aggregated\": %lld, \"kinds\": [",
                                  1e-6 * (double)(now - w->start_us), w->suppressed);
    for (int k = 0; k < w->n_kinds && off < n; k++) {
        const int m = snprintf(b + off, n - off, "%s{\"count\": %lld, \"reason\": %s, \"first_sender\": %s}",
                               k ? ", " : "", w->kinds[k].count, w->kinds[k].reason, w->kinds[k].sender);
        off += m > 0 ? (size_t)m : 0;
    }
    if (off < n) {
        const int m = snprintf(b + off, n - off, "], \"other_kinds_count\": %lld", w->other);
        off += m > 0 ? (size_t)m : 0;
    }
    return off < n ? off : n - 1;
}

/* Closes the window when it is due (or force): its summary is written if
 * anything was aggregated and the credit pays for it, or the window is at
 * its longest. */
static void close_window_locked(rspd_status_store_t *s, int64_t now, int force)
{
    rspd_reject_window_t *w = &s->rej;
    if (w->start_us == 0 || (!force && now - w->start_us < RSPD_REJECT_WINDOW_US))
        return;
    const size_t len = format_summary_locked(s, now);
    if (len > 0) {
        if (!force && w->credit < (long long)len && now - w->start_us < RSPD_REJECT_WINDOW_MAX_US)
            return; /* the window grows until the flood has paid for its summary */
        (void)rspd_log_record(&s->log, wall_us(), s->summary);
        w->credit -= (long long)len;
    }
    const long long credit = w->credit;
    memset(w, 0, sizeof *w);
    w->credit = credit;
}

/* 1 if this rejection is logged in full, 0 if it is counted in the
 * window's summary (the flood rule, rspd_status.h). */
static int reject_full_locked(rspd_status_store_t *s, const char *sender, const char *reason, size_t cost)
{
    const int64_t now = rsp_clock_us();
    rspd_reject_window_t *w = &s->rej;
    close_window_locked(s, now, 0);
    if (w->start_us == 0)
        w->start_us = now;
    w->credit = w->credit + RSPD_REJECT_CREDIT_BYTES > RSPD_REJECT_BURST_BYTES ? RSPD_REJECT_BURST_BYTES
                                                                                 : w->credit + RSPD_REJECT_CREDIT_BYTES;
    const uint64_t kind = fnv1a(14695981039346656037ull, reason, 1);
    const uint64_t pair = fnv1a(kind, sender ? sender : "", 0);
    int seen = 0;
    for (int i = 0; i < w->n_pairs && !seen; i++)
        seen = w->pairs[i] == pair;
    /* the first rejection of a window is free: rejections a second or more
     * apart are all logged in full, whatever the credit */
    const int first = w->n_pairs == 0 && w->suppressed == 0;
    if (!seen && w->n_pairs < RSPD_REJECT_PAIRS && (first || w->credit >= (long long)cost)) {
        w->pairs[w->n_pairs++] = pair;
        if (!first)
            w->credit -= (long long)cost;
        return 1;
    }
    w->suppressed++;
    s->rejections_aggregated++;
    for (int k = 0; k < w->n_kinds; k++)
        if (w->kinds[k].kind == kind) {
            w->kinds[k].count++;
            return 0;
        }
    if (w->n_kinds == RSPD_REJECT_KINDS) {
        w->other++;
        return 0;
    }
    rspd_reject_kind_t *k = &w->kinds[w->n_kinds++];
    k->kind = kind;
    k->count = 1;
    (void)rspd_log_quote(reason, k->reason, sizeof k->reason);
    (void)rspd_log_quote(sender ? sender : "", k->sender, sizeof k->sender);
    return 0;
}

/* The status as one JSON line of the request log (a rejection by the flood
 * rule); sender NULL when unknown. A record that cannot be written is
 * counted in the entry, so the status published next says so. */
static void log_locked(rspd_status_store_t *s, int i, const char *sender)
{
    rspd_status_entry_t *e = &s->recent[i];
    const rspd_status_info_t *in = &e->info;
    char reason[sizeof e->reason * 6 + 3], who[72];
    (void)rspd_log_quote(e->reason, reason, sizeof reason);
    char *b = s->fields;
    const size_t n = sizeof s->fields;
    size_t off = (size_t)snprintf(b, n, "\"request_id\": %lld, \"state\": \"%s\", \"reason\": %s", (long long)e->id,
                                  rspd_state_name(e->state), reason);
    if (sender && off < n) {
        (void)rspd_log_quote(sender, who, sizeof who);
        const int k = snprintf(b + off, n - off, ", \"sender\": %s", who);
        off += k > 0 ? (size_t)k : 0;
    }
    if (off < n) {
        const int k = snprintf(b + off, n - off, ", \"gait\": %d", in->gait);
        off += k > 0 ? (size_t)k : 0;
    }
    off = put_num(b, off, n, "speed_mps", in->speed_mps);
    off = put_num(b, off, n, "speed_ftmin", in->speed_mps * 60.0 / 0.3048);
    off = put_num(b, off, n, "step_length", in->step_length);
    off = put_num(b, off, n, "stride", in->stride);
    if (off < n) {
        const int k = snprintf(b + off, n - off, ", \"cycles\": %d", in->cycles);
        off += k > 0 ? (size_t)k : 0;
    }
    off = put_num(b, off, n, "duration", in->duration);
    off = put_num(b, off, n, "planning_time", in->planning_time);
    if (off < n) {
        const int k = snprintf(b + off, n - off, ", \"polished\": %s", in->polished ? "true" : "false");
        off += k > 0 ? (size_t)k : 0;
    }
    off = put_num(b, off, n, "peak_joint_speed", in->peak_joint_speed);
    off = put_num(b, off, n, "amax", in->amax);
    off = put_num(b, off, n, "limit_use", in->limit_use);
    off = put_num(b, off, n, "progress", in->progress);
    if (off < n)
        (void)snprintf(b + off, n - off, ", \"snapshot_failures\": %d, \"log_records_lost\": %d",
                       e->snapshot_failures, e->log_lost);
    if (e->state == RSP_PLAN_STATUS_T_STATE_REJECTED && !reject_full_locked(s, sender, e->reason, strlen(b) + 30))
        return;
    if (rspd_log_record(&s->log, wall_us(), b))
        e->log_lost++;
}

static int is_final(int state)
{
    return state == RSP_PLAN_STATUS_T_STATE_DONE || state == RSP_PLAN_STATUS_T_STATE_REJECTED ||
           state == RSP_PLAN_STATUS_T_STATE_ABORTED;
}

/* The entry to give up for a new one: the oldest finished request, so that
 * the statuses of requests still queued, planning or executing are never
 * evicted by a flood of others (their periodic statuses and their DONE's
 * progress and speed come from here); the oldest of all only if none is
 * finished, which at most two live requests (rspd_exec.h: RSPD_SLOTS) and
 * a planning one cannot cause. */
static int victim(const rspd_status_store_t *s)
{
    for (int i = 0; i < s->n; i++)
        if (is_final(s->recent[i].state))
            return i;
    return 0;
}

static void report_locked(rspd_status_store_t *s, int64_t id, int state, const char *reason,
                          const rspd_status_info_t *info, const char *sender)
{
    int i = find(s, id);
    if (i < 0) {
        if (s->n < RSPD_RECENT) {
            i = s->n++;
        } else {
            const int v = victim(s);
            memmove(&s->recent[v], &s->recent[v + 1], sizeof s->recent[0] * (size_t)(RSPD_RECENT - 1 - v));
            i = RSPD_RECENT - 1;
        }
        memset(&s->recent[i], 0, sizeof s->recent[i]);
        s->recent[i].id = id;
    }
    s->recent[i].state = state;
    snprintf(s->recent[i].reason, sizeof s->recent[i].reason, "%s", reason ? reason : "");
    if (info)
        s->recent[i].info = *info;
    log_locked(s, i, sender);
    publish_locked(s, i);
}

void rspd_status_report(rspd_status_store_t *s, int64_t id, int state, const char *reason,
                        const rspd_status_info_t *info)
{
    pthread_mutex_lock(&s->mu);
    report_locked(s, id, state, reason, info, NULL);
    pthread_mutex_unlock(&s->mu);
}

/* An answer that leaves the kept status of a known id as it was (only a
 * lost record of the answer is added to it). */
static void answer_locked(rspd_status_store_t *s, int64_t id, int state, const char *reason, int gait,
                          const char *sender)
{
    const int j = find(s, id);
    if (j < 0) {
        rspd_status_info_t info;
        memset(&info, 0, sizeof info);
        info.gait = gait;
        report_locked(s, id, state, reason, &info, sender);
        return;
    }
    const rspd_status_entry_t kept = s->recent[j];
    s->recent[j].state = state;
    snprintf(s->recent[j].reason, sizeof s->recent[j].reason, "%s", reason ? reason : "");
    memset(&s->recent[j].info, 0, sizeof s->recent[j].info);
    s->recent[j].info.gait = gait;
    log_locked(s, j, sender);
    publish_locked(s, j);
    const int lost = s->recent[j].log_lost - kept.log_lost;
    s->recent[j] = kept;
    s->recent[j].log_lost += lost;
}

void rspd_status_answer(rspd_status_store_t *s, int64_t id, int state, const char *reason, int gait)
{
    pthread_mutex_lock(&s->mu);
    answer_locked(s, id, state, reason, gait, NULL);
    pthread_mutex_unlock(&s->mu);
}

void rspd_status_reject(rspd_status_store_t *s, int64_t id, const char *sender, int gait, const char *reason)
{
    pthread_mutex_lock(&s->mu);
    answer_locked(s, id, RSP_PLAN_STATUS_T_STATE_REJECTED, reason, gait, sender ? sender : "");
    pthread_mutex_unlock(&s->mu);
}

void rspd_status_tick(rspd_status_store_t *s, int force)
{
    pthread_mutex_lock(&s->mu);
    close_window_locked(s, rsp_clock_us(), force);
    pthread_mutex_unlock(&s->mu);
}

void rspd_status_snapshot_failed(rspd_status_store_t *s, int64_t id)
{
    pthread_mutex_lock(&s->mu);
    s->snapshot_failures++;
    const int i = find(s, id);
    if (i >= 0)
        s->recent[i].snapshot_failures++;
    pthread_mutex_unlock(&s->mu);
}

void rspd_status_get_counters(rspd_status_store_t *s, rspd_status_counters_t *c)
{
    pthread_mutex_lock(&s->mu);
    c->log_records = s->log.records;
    c->log_write_errors = s->log.write_errors;
    c->log_short_writes = s->log.short_writes;
    c->log_dropped = s->log.dropped;
    c->log_truncated = s->log.truncated;
    c->rejections_aggregated = s->rejections_aggregated;
    c->snapshot_failures = s->snapshot_failures;
    pthread_mutex_unlock(&s->mu);
}

int rspd_status_resend(rspd_status_store_t *s, int64_t id)
{
    pthread_mutex_lock(&s->mu);
    const int i = find(s, id);
    if (i >= 0)
        publish_locked(s, i);
    pthread_mutex_unlock(&s->mu);
    return i >= 0;
}

int rspd_status_info(rspd_status_store_t *s, int64_t id, rspd_status_info_t *info)
{
    pthread_mutex_lock(&s->mu);
    const int i = find(s, id);
    if (i >= 0)
        *info = s->recent[i].info;
    else
        memset(info, 0, sizeof *info);
    pthread_mutex_unlock(&s->mu);
    return i >= 0;
}

int rspd_status_state(rspd_status_store_t *s, int64_t id)
{
    pthread_mutex_lock(&s->mu);
    const int i = find(s, id);
    const int st = i >= 0 ? s->recent[i].state : 0;
    pthread_mutex_unlock(&s->mu);
    return st;
}

void rspd_status_log(rspd_status_store_t *s, const char *event, const char *json_fields)
{
    char ev[200];
    pthread_mutex_lock(&s->mu);
    (void)rspd_log_quote(event, ev, sizeof ev);
    const int has = json_fields && json_fields[0];
    /* s->fields is as large as a record: what snprintf cuts off here is too
     * long for the record anyway, and the writer cuts it at a field boundary */
    (void)snprintf(s->fields, sizeof s->fields, "\"event\": %s%s%s", ev, has ? ", " : "", has ? json_fields : "");
    (void)rspd_log_record(&s->log, wall_us(), s->fields);
    pthread_mutex_unlock(&s->mu);
}

int rspd_status_refresh(rspd_status_store_t *s, int64_t id, const char *reason, const rspd_status_info_t *info)
{
    pthread_mutex_lock(&s->mu);
    const int i = find(s, id);
    const int live = i >= 0 && !is_final(s->recent[i].state);
    if (live) {
        snprintf(s->recent[i].reason, sizeof s->recent[i].reason, "%s", reason ? reason : "");
        if (info)
            s->recent[i].info = *info;
        log_locked(s, i, NULL);
        publish_locked(s, i);
    }
    pthread_mutex_unlock(&s->mu);
    return live;
}

int rspd_status_progress(rspd_status_store_t *s, int64_t id, double progress)
{
    pthread_mutex_lock(&s->mu);
    const int i = find(s, id);
    const int live = i >= 0 && s->recent[i].state == RSP_PLAN_STATUS_T_STATE_EXECUTING;
    if (live) {
        s->recent[i].reason[0] = 0;
        s->recent[i].info.progress = progress;
        log_locked(s, i, NULL);
        publish_locked(s, i);
    }
    pthread_mutex_unlock(&s->mu);
    return live;
}

int rspd_status_finish(rspd_status_store_t *s, int64_t id, int state)
{
    pthread_mutex_lock(&s->mu);
    const int i = find(s, id);
    const int live = i >= 0 && !is_final(s->recent[i].state);
    if (live) {
        s->recent[i].state = state;
        log_locked(s, i, NULL);
        publish_locked(s, i);
    }
    pthread_mutex_unlock(&s->mu);
    return live;
}
