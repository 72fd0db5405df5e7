/* Plan status and request log (rspd_status.h). */
#include "rspd_status.h"

#include "json_out.h"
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
    pthread_mutex_init(&s->mu, NULL);
    s->lcm = lcm;
    s->log = fopen(log_path, "a");
    if (!s->log) {
        snprintf(why, (size_t)n, "cannot open the request log %s for appending", log_path);
        pthread_mutex_destroy(&s->mu);
        return RSP_EIO;
    }
    return RSP_OK;
}

void rspd_status_close(rspd_status_store_t *s)
{
    if (s->log) {
        fflush(s->log);
        fclose(s->log);
    }
    s->log = NULL;
    pthread_mutex_destroy(&s->mu);
}

static void json_num(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, "%.9g", v);
    else
        fputs("null", f);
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
    (void)rsp_plan_status_t_publish(s->lcm, "RSP_PLAN_STATUS", &m);
}

/* The status as one JSON line of the request log. */
static void log_locked(rspd_status_store_t *s, int i)
{
    if (!s->log)
        return;
    const rspd_status_info_t *in = &s->recent[i].info;
    fprintf(s->log, "{\"wall_us\": %lld, \"request_id\": %lld, \"state\": ", (long long)wall_us(),
            (long long)s->recent[i].id);
    json_write_string(s->log, rspd_state_name(s->recent[i].state));
    fputs(", \"reason\": ", s->log);
    json_write_string(s->log, s->recent[i].reason);
    fprintf(s->log, ", \"gait\": %d, \"speed_mps\": ", in->gait);
    json_num(s->log, in->speed_mps);
    fputs(", \"speed_ftmin\": ", s->log);
    json_num(s->log, in->speed_mps * 60.0 / 0.3048);
    fputs(", \"step_length\": ", s->log);
    json_num(s->log, in->step_length);
    fprintf(s->log, ", \"cycles\": %d, \"duration\": ", in->cycles);
    json_num(s->log, in->duration);
    fputs(", \"planning_time\": ", s->log);
    json_num(s->log, in->planning_time);
    fprintf(s->log, ", \"polished\": %s, \"peak_joint_speed\": ", in->polished ? "true" : "false");
    json_num(s->log, in->peak_joint_speed);
    fputs(", \"amax\": ", s->log);
    json_num(s->log, in->amax);
    fputs(", \"limit_use\": ", s->log);
    json_num(s->log, in->limit_use);
    fputs(", \"progress\": ", s->log);
    json_num(s->log, in->progress);
    fputs("}\n", s->log);
    fflush(s->log);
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

void rspd_status_report(rspd_status_store_t *s, int64_t id, int state, const char *reason,
                        const rspd_status_info_t *info)
{
    pthread_mutex_lock(&s->mu);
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
    publish_locked(s, i);
    log_locked(s, i);
    pthread_mutex_unlock(&s->mu);
}

void rspd_status_answer(rspd_status_store_t *s, int64_t id, int state, const char *reason, int gait)
{
    pthread_mutex_lock(&s->mu);
    const int i = find(s, id);
    pthread_mutex_unlock(&s->mu);
    if (i < 0) {
        rspd_status_info_t info;
        memset(&info, 0, sizeof info);
        info.gait = gait;
        rspd_status_report(s, id, state, reason, &info);
        return;
    }
    pthread_mutex_lock(&s->mu);
    const int j = find(s, id); /* the store may have moved meanwhile */
    if (j >= 0) {
        const rspd_status_entry_t kept = s->recent[j];
        s->recent[j].state = state;
        snprintf(s->recent[j].reason, sizeof s->recent[j].reason, "%s", reason ? reason : "");
        memset(&s->recent[j].info, 0, sizeof s->recent[j].info);
        s->recent[j].info.gait = gait;
        publish_locked(s, j);
        log_locked(s, j);
        s->recent[j] = kept;
    }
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
    pthread_mutex_lock(&s->mu);
    if (s->log) {
        fprintf(s->log, "{\"wall_us\": %lld, \"event\": ", (long long)wall_us());
        json_write_string(s->log, event);
        if (json_fields && json_fields[0])
            fprintf(s->log, ", %s", json_fields);
        fputs("}\n", s->log);
        fflush(s->log);
    }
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
        publish_locked(s, i);
        log_locked(s, i);
    }
    pthread_mutex_unlock(&s->mu);
    return live;
}
