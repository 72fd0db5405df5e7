/* Freshness of requests and plausibility of robot states (rspd_guard.h). */
#include "rspd_guard.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static int say(char *reason, size_t n, int verdict, const char *fmt, ...) __attribute__((format(printf, 4, 5)));
static int say(char *reason, size_t n, int verdict, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(reason, n, fmt, ap);
    va_end(ap);
    return verdict;
}

/* FNV-1a, 64 bit. */
static uint64_t fnv(uint64_t h, const void *p, size_t len)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < len; i++) {
        h ^= b[i];
        h *= 1099511628211ull;
    }
    return h;
}

uint64_t rspd_request_digest(const rsp_gait_request_t *m)
{
    uint64_t h = 14695981039346656037ull;
    h = fnv(h, &m->request_id, sizeof m->request_id);
    h = fnv(h, &m->gait, sizeof m->gait);
    h = fnv(h, &m->cycles, sizeof m->cycles);
    const double d[] = {m->distance, m->vmax, m->amax, m->step_height, m->step_length};
    h = fnv(h, d, sizeof d);
    const int8_t b[] = {m->ik_family, m->polish, m->snapshots, m->crawl_cycle};
    h = fnv(h, b, sizeof b);
    h = fnv(h, &m->robot_id, sizeof m->robot_id);
    if (m->sender)
        h = fnv(h, m->sender, strlen(m->sender));
    return h;
}

static rspd_sender_t *find_sender(rspd_senders_t *s, const char *name)
{
    for (int i = 0; i < s->n; i++)
        if (!strcmp(s->s[i].name, name))
            return &s->s[i];
    return NULL;
}

/* A slot for a new sender: a free one, else the longest idle one if it is
 * idle beyond the utime tolerance; NULL when every sender is recent. */
static rspd_sender_t *new_sender(rspd_senders_t *s, int64_t now_us)
{
    if (s->n < RSPD_SENDERS)
        return &s->s[s->n++];
    rspd_sender_t *oldest = &s->s[0];
    for (int i = 1; i < s->n; i++)
        if (s->s[i].last_utime < oldest->last_utime)
            oldest = &s->s[i];
    return now_us - oldest->last_utime > RSP_GAIT_REQUEST_T_UTIME_TOLERANCE_US ? oldest : NULL;
}

int rspd_senders_check(rspd_senders_t *s, const rsp_gait_request_t *m, int64_t now_us, char *reason, size_t n)
{
    const size_t len = m->sender ? strlen(m->sender) : 0;
    if (m->gait == RSP_GAIT_REQUEST_T_GAIT_STOP)
        return RSPD_REQ_NEW; /* stopping is always safe to honour */
    if (len == 0 || len > RSP_GAIT_REQUEST_T_SENDER_MAX)
        return say(reason, n, RSPD_REQ_REJECT, "sender must name the sender in 1..%d characters, got %zu",
                   RSP_GAIT_REQUEST_T_SENDER_MAX, len);
    /* in double: utime may be anything, and int64 subtraction could overflow */
    const double off_s = 1e-6 * ((double)m->utime - (double)now_us);
    if (m->utime <= 0 || fabs(off_s) * 1e6 > (double)RSP_GAIT_REQUEST_T_UTIME_TOLERANCE_US)
        return say(reason, n, RSPD_REQ_REJECT,
                   "stale request: utime %lld is %.3f s from the daemon's clock (tolerance %g s; utime is "
                   "microseconds since the epoch)",
                   (long long)m->utime, off_s, 1e-6 * (double)RSP_GAIT_REQUEST_T_UTIME_TOLERANCE_US);
    rspd_sender_t *e = find_sender(s, m->sender);
    /* an entry idle beyond the tolerance guards nothing (a replay of its
     * requests is stale by the clock): a sender of that name starts afresh,
     * e.g. a new process that got the same pid */
    if (e && now_us - e->last_utime > RSP_GAIT_REQUEST_T_UTIME_TOLERANCE_US)
        e->last_id = 0, e->last_utime = 0, e->last_hash = 0;
    const uint64_t digest = rspd_request_digest(m);
    if (e && m->request_id == e->last_id) {
        if (digest != e->last_hash)
            return say(reason, n, RSPD_REQ_REJECT, "request id %lld of %s reused with a different request",
                       (long long)m->request_id, m->sender);
        if (m->utime > e->last_utime)
            e->last_utime = m->utime; /* a sender still resending is not idle */
        return RSPD_REQ_RESEND;
    }
    if (e && m->request_id < e->last_id)
        return say(reason, n, RSPD_REQ_REJECT,
                   "replayed request: id %lld is behind %s's last request %lld (ids increase per sender)",
                   (long long)m->request_id, m->sender, (long long)e->last_id);
    if (e && m->utime < e->last_utime)
        return say(reason, n, RSPD_REQ_REJECT, "stale request: utime %lld is behind %s's last request (%lld)",
                   (long long)m->utime, m->sender, (long long)e->last_utime);
    if (!e && !(e = new_sender(s, now_us)))
        return say(reason, n, RSPD_REQ_REJECT, "too many senders within %g s (%d); %s is refused",
                   1e-6 * (double)RSP_GAIT_REQUEST_T_UTIME_TOLERANCE_US, RSPD_SENDERS, m->sender);
    snprintf(e->name, sizeof e->name, "%s", m->sender);
    e->last_id = m->request_id;
    e->last_utime = m->utime;
    e->last_hash = digest;
    return RSPD_REQ_NEW;
}

static int state_plausible(const rsp_model_t *model, const rsp_robot_state_t *m, char *reason, size_t n)
{
    const rsp_model_params_t *p = rsp_model_get_params(model);
    if (m->robot_id == 0)
        return say(reason, n, RSPD_STATE_REFUSED, "robot state without a robot_id");
    for (int j = 0; j < RSP_NUM_JOINTS; j++) {
        const int k = j % RSP_LIMB_JOINTS;
        if (!isfinite(m->q[j]) || !isfinite(m->qd[j]))
            return say(reason, n, RSPD_STATE_REFUSED, "robot state: joint %d is not finite", j);
        if (m->q[j] < p->q_min[k] - RSPD_STATE_LIMIT_TOL || m->q[j] > p->q_max[k] + RSPD_STATE_LIMIT_TOL)
            return say(reason, n, RSPD_STATE_REFUSED,
                       "robot state: %s q%d = %.4f rad is outside the joint limits [%.4f, %.4f]",
                       rsp_limb_name((rsp_limb_t)(j / RSP_LIMB_JOINTS)), k + 1, m->q[j], p->q_min[k], p->q_max[k]);
    }
    for (int i = 0; i < 4; i++)
        if (!isfinite(m->body[i]) || fabs(m->body[i]) > 1e4)
            return say(reason, n, RSPD_STATE_REFUSED, "robot state: body pose component %d is not plausible", i);
    return RSPD_STATE_LIVE;
}

int rspd_robot_guard_check(rspd_robot_guard_t *g, const rsp_model_t *model, const rsp_robot_state_t *m,
                           rspd_stream_seq_t stream, int64_t echo_window, char *reason, size_t n)
{
    if (state_plausible(model, m, reason, n) != RSPD_STATE_LIVE) {
        g->refused++;
        g->by_kind[g->last_kind = RSPD_KIND_IMPLAUSIBLE]++;
        return RSPD_STATE_REFUSED;
    }
    if (g->robot_id && m->robot_id != g->robot_id) {
        g->alarms++;
        g->by_kind[g->last_kind = RSPD_KIND_SECOND_ROBOT]++;
        return say(reason, n, RSPD_STATE_ALARM, "a second robot: state of robot %lld while following robot %lld",
                   (long long)m->robot_id, (long long)g->robot_id);
    }
    const int64_t last_seq = stream.last;
    /* not streaming, nothing to echo: a robot still echoing an earlier
     * daemon's setpoints is not judged by this one's numbers */
    const int streaming = stream.start >= 0;
    const int settled = streaming && last_seq - stream.start >= echo_window;
    if ((streaming && m->setpoint_seq > last_seq) || (settled && m->setpoint_seq < last_seq - echo_window)) {
        g->alarms++;
        g->by_kind[g->last_kind = RSPD_KIND_STALE_ECHO]++;
        return say(reason, n, RSPD_STATE_ALARM,
                   "stale setpoint echo: robot %lld applied setpoint %lld, the daemon last sent %lld",
                   (long long)m->robot_id, (long long)m->setpoint_seq, (long long)last_seq);
    }
    g->robot_id = m->robot_id;
    return RSPD_STATE_LIVE;
}

void rspd_robot_guard_reset(rspd_robot_guard_t *g, int64_t robot_id) { g->robot_id = robot_id > 0 ? robot_id : 0; }
