/* The setpoint thread (rspd_exec.h). Everything the loop touches is
 * allocated in rspd_exec_create; the loop's work per tick is bounded (28
 * joints, a plan sample, one encode and one publish; at a stop, one scan of
 * the plan's stops, at most RSPD_MAX_STOPS). */
#define _GNU_SOURCE /* pthread_setaffinity_np */
#include "rspd_exec.h"
#include "rsp/rsp_clock.h"
#include "rsp/rsp_ik.h"
#include "rspd_memory.h"

#include "rspd_stops.h"

#include "rsp_gait_request_t.h"
#include "rsp_heartbeat_t.h"
#include "rsp_joint_setpoint_t.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <sched.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* M_START_WAIT: standing at a plan's start while the planner finishes it. */
/* M_BRAKE: the plan-independent stop (a plan that cannot be sampled, or a
 * setpoint the guard refuses): every joint decelerated at amax to rest. */
enum { M_WAIT = 0, M_HOLD, M_REPOSITION, M_START_WAIT, M_PLAY, M_STOP_WAIT, M_STOPPING, M_BRAKE };

/* The guard's bound on a tick's joint step: the plan's speed limit times
 * this (the 1 ms-checked plans stay within 1.0; the margin absorbs the
 * chord of a tick and rounding). */
#define RSPD_GUARD_SPEED_FACTOR 1.2

/* A finished plan that starts farther than this from where the move to its
 * announced start ended (rad in any joint, m of body) gets a second move. */
#define RSPD_START_TOL 1e-9

struct rspd_exec {
    const rsp_model_t *model;
    lcm_t *lcm;                  /* publish-only instance of this thread */
    double rate, dt;
    int64_t period_ns, watchdog_ns;
    rspd_slot_t *slots;
    pthread_t thread;
    int started;

    /* commands */
    atomic_llong stop_id;        /* latest stop request (0 none) */
    atomic_llong last_state_ns;  /* receipt of the last robot state */
    atomic_int quit, finished;
    atomic_int hold_reset;       /* an operator's reset-robot: follow the robot anew */
    atomic_int resync_latched;   /* resync_refused, for other threads */
    atomic_uint robot_seq;       /* seqlock over robot_q / robot_body */
    /* the doubles' bits, each an atomic read and written relaxed: the
     * seqlock's data then races with nothing (Boehm 2012, "Can seqlocks get
     * along with programming language memory models?") */
    atomic_uint_least64_t robot_q[RSP_NUM_JOINTS], robot_body[4];

    /* events and snapshot rings (single producer: this thread) */
    rspd_event_t ev[RSPD_EVENTS];
    atomic_uint ev_head, ev_tail;
    rspd_snap_job_t snap[RSPD_SNAP_JOBS];
    atomic_uint snap_head, snap_tail;

    /* counters */
    atomic_llong setpoints, missed, snap_drops, cur_id, progress_ppm;
    atomic_llong published_seq;  /* seq of the last setpoint sent (for the robot's echo) */
    atomic_llong robot_id;       /* the robot followed: the setpoints are addressed to it */
    atomic_llong stream_start_seq; /* first seq of the current stream, -1 while not streaming */
    atomic_int hb_state, realtime;
    int cpu;                     /* the CPU to pin the loop to, -1 none */
    atomic_int pinned_cpu;       /* where it runs pinned, -1 not pinned */
    uint32_t lat[RSPD_LAT_BINS + 1];
    double lat_max_us, step_max_us, publish_max_us;

    /* loop state (this thread only) */
    int mode, cur;               /* cur: active slot or -1 */
    int64_t handled_stop, stop_for; /* stop request being served */
    int cause;
    int64_t cause_by;
    double t, tau, ramp, rep_T, rep_tau, x_off;
    double ramp_t0, ramp_r0;     /* a plan's stop ramp: its start (plan time) and clock rate */
    int stop_rep;                /* the stop ramps a repositioning move */
    int64_t resync_ns;           /* when the hold last moved to the robot, 0 none in this hold */
    int resync_refused;          /* latched: the robot does not hold the setpoint */
    int next_stop;               /* two-at-a-time: the first stop not yet passed */
    int stop_k;                  /* the braking stop awaited or followed, -1: none (a linear ramp) */
    double stop_base;            /* plan time of its cycle's start (crawl), 0 */
    double stop_end;             /* without one: the plan time of the rest awaited (plan or cycle end) */
    int last_phase;
    double q[RSP_NUM_JOINTS], q_prev[RSP_NUM_JOINTS], q_prev2[RSP_NUM_JOINTS], body[4], body_prev[4];
    double brake_v[RSP_NUM_JOINTS], brake_a; /* M_BRAKE: joint velocities, deceleration */
    atomic_llong plan_faults;    /* plans ended by M_BRAKE */
    double q_from[RSP_NUM_JOINTS], body_from[4], q0[RSP_NUM_JOINTS], body0[4];
    unsigned mask;
    int phase;
    int64_t seq;
    uint8_t buf[2048];
};

int rspd_slots_init(rspd_slot_t *slots, int n, rsp_err_t *err)
{
    for (int i = 0; i < n; i++) {
        rspd_slot_t *s = &slots[i];
        atomic_store(&s->state, RSPD_SLOT_FREE);
        atomic_store(&s->readers, 0);
        atomic_store(&s->plan, RSPD_PLAN_FAILED);
        s->request_id = 0;
        s->stops.n = 0;
        s->n_zmp = 0;
        if (rsp_flat_path_init(s->path, sizeof s->path, RSPD_PATH_SAMPLES, RSPD_PATH_PROFILE, err))
            return RSP_EINVAL;
    }
    return RSP_OK;
}

int rspd_exec_create(const rsp_model_t *model, const char *lcm_url, double rate, int watchdog_ms,
                     rspd_slot_t *slots, rspd_exec_t **out, rsp_err_t *err)
{
    rspd_exec_t *e = calloc(1, sizeof *e);
    if (!e)
        return rsp_err_set(err, RSP_ENOMEM, "rspd: out of memory");
    if (!atomic_is_lock_free(&e->robot_q[0])) {
        free(e);
        return rsp_err_set(err, RSP_EINVAL, "rspd: 64-bit atomics are not lock-free here (the setpoint loop must not lock)");
    }
    e->cpu = -1;
    atomic_store(&e->pinned_cpu, -1);
    e->model = model;
    e->rate = rate;
    e->dt = 1.0 / rate;
    e->period_ns = (int64_t)llround(1e9 / rate);
    e->watchdog_ns = (int64_t)watchdog_ms * 1000000LL;
    e->slots = slots;
    e->cur = -1;
    e->last_phase = -2;
    atomic_store(&e->stream_start_seq, -1);
    /* calloc's pages are untouched: fault the loop's state in now */
    rspd_prefault(e, sizeof *e);
    e->lcm = lcm_create(lcm_url && lcm_url[0] ? lcm_url : NULL);
    if (!e->lcm) {
        free(e);
        return rsp_err_set(err, RSP_EIO, "rspd: LCM (setpoint publisher) could not start on %s",
                           lcm_url && lcm_url[0] ? lcm_url : "the default URL");
    }
    *out = e;
    return RSP_OK;
}

void rspd_exec_destroy(rspd_exec_t *e)
{
    if (!e)
        return;
    if (e->lcm)
        lcm_destroy(e->lcm);
    free(e);
}

void rspd_exec_request_stop(rspd_exec_t *e, int64_t stop_id) { atomic_store(&e->stop_id, stop_id); }
void rspd_exec_quit(rspd_exec_t *e) { atomic_store(&e->quit, 1); }
void rspd_exec_reset_hold(rspd_exec_t *e) { atomic_store(&e->hold_reset, 1); }
int rspd_exec_resync_refused(const rspd_exec_t *e) { return atomic_load(&e->resync_latched); }
int rspd_exec_finished(const rspd_exec_t *e) { return atomic_load(&e->finished); }

static uint_least64_t bits_of(double d)
{
    uint_least64_t u;
    memcpy(&u, &d, sizeof u);
    return u;
}

static double double_of(uint_least64_t u)
{
    double d;
    memcpy(&d, &u, sizeof d);
    return d;
}

static void put_bits(atomic_uint_least64_t *dst, const double *src, int n)
{
    for (int i = 0; i < n; i++)
        atomic_store_explicit(&dst[i], bits_of(src[i]), memory_order_relaxed);
}

static void get_bits(double *dst, const atomic_uint_least64_t *src, int n)
{
    for (int i = 0; i < n; i++)
        dst[i] = double_of(atomic_load_explicit(&src[i], memory_order_relaxed));
}

void rspd_exec_robot_state(rspd_exec_t *e, int64_t robot_id, const double q[RSP_NUM_JOINTS], const double body[4])
{
    atomic_store(&e->robot_id, robot_id);
    /* one writer (the LCM thread); the loop reads with the seqlock */
    atomic_fetch_add_explicit(&e->robot_seq, 1, memory_order_relaxed);
    atomic_thread_fence(memory_order_release); /* the odd count is visible before the copy */
    put_bits(e->robot_q, q, RSP_NUM_JOINTS);
    put_bits(e->robot_body, body, 4);
    atomic_fetch_add_explicit(&e->robot_seq, 1, memory_order_release);
    atomic_store(&e->last_state_ns, rsp_clock_ns());
}

int64_t rspd_exec_last_seq(const rspd_exec_t *e) { return atomic_load(&e->published_seq); }
int64_t rspd_exec_stream_start(const rspd_exec_t *e) { return atomic_load(&e->stream_start_seq); }

int rspd_exec_holding(const rspd_exec_t *e) { return atomic_load(&e->hb_state) == RSP_HEARTBEAT_T_STATE_IDLE; }

int rspd_exec_robot_alive(const rspd_exec_t *e)
{
    const int64_t last = atomic_load(&e->last_state_ns);
    return last > 0 && rsp_clock_ns() - last <= e->watchdog_ns;
}

static void push_event(rspd_exec_t *e, int type, int64_t id, int cause, int64_t by, double progress)
{
    const unsigned h = atomic_load(&e->ev_head), t = atomic_load(&e->ev_tail);
    if (h - t >= RSPD_EVENTS)
        return; /* the main thread drains every 50 ms; 64 events cannot fill in that time */
    rspd_event_t *v = &e->ev[h % RSPD_EVENTS];
    v->type = type;
    v->id = id;
    v->cause = cause;
    v->by = by;
    v->plan_time = e->t;
    v->progress = progress;
    atomic_store(&e->ev_head, h + 1);
}

int rspd_exec_next_event(rspd_exec_t *e, rspd_event_t *ev)
{
    const unsigned t = atomic_load(&e->ev_tail);
    if (t == atomic_load(&e->ev_head))
        return 0;
    *ev = e->ev[t % RSPD_EVENTS];
    atomic_store(&e->ev_tail, t + 1);
    return 1;
}

int rspd_exec_next_snapshot(rspd_exec_t *e, rspd_snap_job_t *job)
{
    const unsigned t = atomic_load(&e->snap_tail);
    if (t == atomic_load(&e->snap_head))
        return 0;
    *job = e->snap[t % RSPD_SNAP_JOBS];
    atomic_store(&e->snap_tail, t + 1);
    return 1;
}

static void push_snapshot(rspd_exec_t *e)
{
    const unsigned h = atomic_load(&e->snap_head), t = atomic_load(&e->snap_tail);
    if (h - t >= RSPD_SNAP_JOBS) {
        atomic_fetch_add(&e->snap_drops, 1);
        return;
    }
    rspd_snap_job_t *j = &e->snap[h % RSPD_SNAP_JOBS];
    rspd_slot_t *s = &e->slots[e->cur];
    atomic_fetch_add(&s->readers, 1);
    j->slot = e->cur;
    j->request_id = s->request_id;
    j->gait = s->gait;
    j->phase = e->phase;
    j->plan_time = e->t;
    memcpy(j->q, e->q, sizeof j->q);
    memcpy(j->body, e->body, sizeof j->body);
    j->stance_mask = e->mask;
    j->x_offset = e->x_off;
    atomic_store(&e->snap_head, h + 1);
}

/* The active plan at plan time t into e->q, body, phase, mask. */
static int sample(rspd_exec_t *e, double t)
{
    const rspd_slot_t *s = &e->slots[e->cur];
    int ph = 0;
    unsigned mk = 0;
    int rc;
    rc = rspd_slot_sample(s, t, e->q, e->body, &ph, &mk);
    if (rc)
        return rc;
    e->body[0] += e->x_off;
    e->phase = ph;
    e->mask = mk;
    return 0;
}

static void finish_stop(rspd_exec_t *e);

/* The plan-independent stop from the last setpoint published: each joint
 * keeps its velocity of the last two setpoints and loses amax of it per
 * second until all rest (M_BRAKE); the plan is then aborted (cause
 * RSPD_CAUSE_INTERNAL). Joint limits are not re-checked on the way: the
 * braking distance is v^2 / 2 amax, at most 25 mm of joint travel at 1
 * rad/s and 20 rad/s^2. */
static void start_brake(rspd_exec_t *e)
{
    const rspd_slot_t *s = e->cur >= 0 ? &e->slots[e->cur] : NULL;
    memcpy(e->q, e->q_prev, sizeof e->q);
    memcpy(e->body, e->body_prev, sizeof e->body);
    for (int j = 0; j < RSP_NUM_JOINTS; j++) {
        const double v = (e->q_prev[j] - e->q_prev2[j]) / e->dt;
        e->brake_v[j] = isfinite(v) ? v : 0.0;
    }
    e->brake_a = s && isfinite(s->amax) && s->amax > 0.0 ? s->amax : RSP_AMAX_DEFAULT;
    e->cause = RSPD_CAUSE_INTERNAL;
    e->cause_by = 0;
    e->mode = M_BRAKE;
    atomic_fetch_add(&e->plan_faults, 1);
}

/* One tick of M_BRAKE; at rest, the plan ends. */
static void brake_step(rspd_exec_t *e)
{
    const double dv = e->brake_a * e->dt;
    int moving = 0;
    for (int j = 0; j < RSP_NUM_JOINTS; j++) {
        const double v = e->brake_v[j];
        e->brake_v[j] = fabs(v) <= dv ? 0.0 : v - copysign(dv, v);
        e->q[j] += e->brake_v[j] * e->dt;
        moving |= e->brake_v[j] != 0.0;
    }
    if (!moving)
        finish_stop(e);
}

/* sample() for the loop: a checked plan cannot fail to sample, but if it
 * does the robot brakes from its last setpoint (start_brake). */
static void sample_or_hold(rspd_exec_t *e, double t)
{
    if (sample(e, t) == 0)
        return;
    start_brake(e);
}

/* The last check before a plan's setpoint goes out: every joint finite and
 * within its limits, its step within the plan's speed limit, the body pose
 * finite. 0, or -1: the setpoint is not sent, the robot brakes. */
static int guard(const rspd_exec_t *e)
{
    const rspd_slot_t *s = &e->slots[e->cur];
    const double step = s->vmax * e->dt * RSPD_GUARD_SPEED_FACTOR + 1e-9;
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        if (!isfinite(e->q[j]) || !(fabs(e->q[j] - e->q_prev[j]) <= step))
            return -1;
    for (int l = 0; l < RSP_NUM_LIMBS; l++)
        if (!rsp_within_limits(e->model, &e->q[RSP_LIMB_JOINTS * l]))
            return -1;
    for (int k = 0; k < 4; k++)
        if (!isfinite(e->body[k]))
            return -1;
    return 0;
}

static double progress(const rspd_exec_t *e)
{
    const rspd_slot_t *s = &e->slots[e->cur];
    if (e->stop_rep || e->mode == M_REPOSITION || e->mode == M_START_WAIT)
        return 0.0; /* not walking yet */
    return s->duration > 0.0 ? fmin(1.0, e->t / s->duration) : 1.0;
}

/* Plan time along a linear ramp of the clock rate that starts at plan time
 * t0 with rate r0 and reaches rest after R s. */
static double ramp_plan_time(double t0, double r0, double R, double tau)
{
    const double u = tau < R ? tau : R;
    return t0 + r0 * (u - u * u / (2.0 * R));
}

/* A ramp of the plan's clock from plan time t0 at rate r0 to rest in R s. */
static void start_ramp(rspd_exec_t *e, double t0, double r0, double R)
{
    e->ramp_t0 = t0;
    e->ramp_r0 = r0;
    e->ramp = R;
    e->tau = 0.0;
    e->stop_k = -1;
    e->mode = M_STOPPING;
}

/* The next braking stop that leaves the plan at or after its clock e->t
 * into stop_k / stop_base (-1: none before the plan's end). Bounded by the
 * stop count. */
static void find_next_stop(rspd_exec_t *e, const rspd_slot_t *s)
{
    const rspd_stops_t *st = &s->stops;
    e->stop_k = -1;
    e->stop_base = 0.0;
    e->stop_end = s->duration;
    /* the count and each stop bounded: the planner process wrote them */
    const int n_st = st->n < 0 ? 0 : (st->n > RSPD_MAX_STOPS ? RSPD_MAX_STOPS : st->n);
    if (s->cycle > 0.0) {
        /* the crawl's stops repeat every cycle: this cycle's next one, or
         * the cycle's end, where its rest-to-rest timing is at rest */
        const double c = floor(e->t / s->cycle);
        for (int k = 0; k < n_st && e->stop_k < 0; k++)
            if (c * s->cycle + st->t0[k] >= e->t) {
                e->stop_k = k;
                e->stop_base = c * s->cycle;
            }
        e->stop_end = fmin(s->duration, (c + 1.0) * s->cycle);
    } else {
        while (e->next_stop < n_st && st->t0[e->next_stop] < e->t)
            e->next_stop++;
        if (e->next_stop < n_st)
            e->stop_k = e->next_stop;
    }
    if (e->stop_k >= 0 && !rspd_stop_in_bounds(st, e->stop_k))
        e->stop_k = -1;
    /* one that would rest past the plan's end is no stop: the end is at rest */
    if (e->stop_k >= 0 && e->stop_base + st->plan[st->off[e->stop_k] + st->len[e->stop_k] - 1] > s->duration)
        e->stop_k = -1;
}

/* Plan time at which the awaited stop is at rest. */
static double stop_rest(const rspd_exec_t *e, const rspd_slot_t *s)
{
    if (e->stop_k < 0)
        return e->stop_end;
    const rspd_stops_t *st = &s->stops;
    return e->stop_base + st->plan[st->off[e->stop_k] + st->len[e->stop_k] - 1];
}

/* Plan time tau s into the braking stop followed. */
static double stop_plan_time(const rspd_exec_t *e, const rspd_slot_t *s)
{
    const rspd_stops_t *st = &s->stops;
    return e->stop_base + rspd_stop_plan_time(st->plan + st->off[e->stop_k], st->len[e->stop_k], e->tau);
}

static void begin_stop(rspd_exec_t *e, int cause, int64_t by, double ramp)
{
    if (e->mode != M_PLAY && e->mode != M_REPOSITION && e->mode != M_STOP_WAIT && e->mode != M_START_WAIT)
        return;
    e->cause = cause;
    e->cause_by = by;
    e->stop_rep = e->mode == M_REPOSITION || e->mode == M_START_WAIT;
    if (e->mode == M_START_WAIT) {
        finish_stop(e); /* standing at the start already */
        return;
    }
    if (e->stop_rep) {
        /* not walking yet: the placement move's own clock ramps down */
        e->ramp = ramp;
        e->tau = 0.0;
        e->mode = M_STOPPING;
        return;
    }
    const rspd_slot_t *s = &e->slots[e->cur];
    find_next_stop(e, s);
    /* run on to the next braking stop (rspd_stops.h), or to the rest at the
     * plan's (the crawl's cycle's) end; the watchdog only if that rest
     * comes soon, else at once along a fast ramp */
    if (cause != RSPD_CAUSE_WATCHDOG || stop_rest(e, s) - e->t <= RSPD_WATCHDOG_STOP_WAIT)
        e->mode = M_STOP_WAIT;
    else
        start_ramp(e, e->t, 1.0, ramp);
}

static void to_hold(rspd_exec_t *e)
{
    e->mode = M_HOLD;
    e->phase = -1;
}

static void finish_stop(rspd_exec_t *e)
{
    const rspd_slot_t *s = &e->slots[e->cur];
    /* a repositioning move runs between two standing poses and claims no
     * stance while it moves; stopped, the robot stands on its four feet */
    if (e->stop_rep)
        e->mask = 15u;
    push_event(e, RSPD_EV_ABORTED, s->request_id, e->cause, e->cause_by, progress(e));
    if (e->stop_for) { /* the stop request is done too, whatever ended the plan */
        push_event(e, RSPD_EV_STOP_DONE, e->stop_for, 0, 0, 1.0);
        e->stop_for = 0;
    }
    to_hold(e);
}

static double min_jerk(double s)
{
    s = s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);
    return s * s * s * (10.0 + s * (-15.0 + 6.0 * s));
}

/* A repositioning move from q_from/body_from to q0/body0 (minimum jerk),
 * timed by the slot's limits. */
static void begin_move(rspd_exec_t *e, const rspd_slot_t *s)
{
    double dq = 0.0;
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        dq = fmax(dq, fabs(e->q0[j] - e->q_from[j]));
    dq = fmax(dq, fabs(e->body0[1] - e->body_from[1]) / 0.3);
    /* minimum jerk peaks at 1.875 x the mean speed and at 10 / sqrt(3)
     * dq / T^2 in acceleration: half of each limit */
    e->rep_T = fmax(0.2, fmax(1.875 * dq / (0.5 * s->vmax), sqrt(5.7735 * dq / (0.5 * s->amax))));
    e->rep_tau = 0.0;
    e->mode = M_REPOSITION;
    memcpy(e->q, e->q_from, sizeof e->q);
    memcpy(e->body, e->body_from, sizeof e->body);
    e->phase = -1;
    e->mask = 0;
}

/* The latest robot state, read under the seqlock; 0 if the writer kept
 * interfering (bounded: it holds the lock for a 256-byte copy). */
static int read_robot(rspd_exec_t *e, double q[RSP_NUM_JOINTS], double body[4])
{
    for (int tries = 0; tries < 100; tries++) {
        const unsigned a = atomic_load_explicit(&e->robot_seq, memory_order_acquire);
        get_bits(q, e->robot_q, RSP_NUM_JOINTS);
        get_bits(body, e->robot_body, 4);
        /* the copies must complete before the second read of the sequence */
        atomic_thread_fence(memory_order_acquire);
        const unsigned b = atomic_load_explicit(&e->robot_seq, memory_order_relaxed);
        if (a == b && !(a & 1u))
            return 1;
    }
    return 0;
}

/* Take a pending plan (the robot is holding): move to its announced start,
 * whether or not the plan itself is finished yet. */
static void take_pending(rspd_exec_t *e)
{
    for (int i = 0; i < RSPD_SLOTS; i++) {
        int expect = RSPD_SLOT_PENDING;
        if (i == e->cur || !atomic_compare_exchange_strong(&e->slots[i].state, &expect, RSPD_SLOT_ACTIVE))
            continue;
        if (e->cur >= 0)
            atomic_store(&e->slots[e->cur].state, RSPD_SLOT_FREE);
        e->cur = i;
        const rspd_slot_t *s = &e->slots[i];
        /* a robot that did not hold the setpoint moves from where it is */
        double rq[RSP_NUM_JOINTS], rb[4];
        if (e->resync_refused && read_robot(e, rq, rb)) {
            memcpy(e->q, rq, sizeof e->q);
            memcpy(e->q_prev, rq, sizeof e->q_prev);
            memcpy(e->q_prev2, rq, sizeof e->q_prev2);
            memcpy(e->body, rb, sizeof e->body);
        }
        memcpy(e->q_from, e->q, sizeof e->q_from);
        memcpy(e->body_from, e->body, sizeof e->body_from);
        /* the plan continues from where the body is */
        e->x_off = e->body_from[0] - s->body_start[0];
        memcpy(e->q0, s->q_start, sizeof e->q0);
        memcpy(e->body0, s->body_start, sizeof e->body0);
        e->body0[0] += e->x_off;
        e->t = 0.0;
        e->stop_rep = 0;
        e->next_stop = 0;
        e->stop_k = -1;
        e->resync_ns = 0; /* a new hold after this plan */
        e->resync_refused = 0;
        e->last_phase = -2;
        begin_move(e, s);
        atomic_store(&e->cur_id, s->request_id);
        push_event(e, RSPD_EV_STARTED, s->request_id, 0, 0, 0.0);
        return;
    }
}

/* At the end of the move to the plan's start: walk once the plan is ready
 * (after a second move if it starts elsewhere), stand there while it is
 * being finished, and for good if it failed. */
static void start_or_wait(rspd_exec_t *e, const rspd_slot_t *s)
{
    const int st = atomic_load_explicit(&s->plan, memory_order_acquire);
    if (st == RSPD_PLAN_FINISHING) {
        e->mode = M_START_WAIT;
        e->mask = 15u; /* standing on the placed feet */
        return;
    }
    if (st != RSPD_PLAN_READY) {
        e->mask = 15u;
        e->stop_rep = 1;
        push_event(e, RSPD_EV_ABORTED, s->request_id, RSPD_CAUSE_PLAN_FAILED, 0, 0.0);
        to_hold(e);
        return;
    }
    double q[RSP_NUM_JOINTS], body[4];
    memcpy(q, e->q, sizeof q);
    memcpy(body, e->body, sizeof body);
    e->t = 0.0;
    if (sample(e, 0.0)) {
        /* cannot happen for a checked plan; refuse it rather than move */
        memcpy(e->q, q, sizeof q);
        memcpy(e->body, body, sizeof body);
        e->mask = 15u;
        e->stop_rep = 1;
        push_event(e, RSPD_EV_ABORTED, s->request_id, RSPD_CAUSE_INTERNAL, 0, 0.0);
        to_hold(e);
        return;
    }
    double gap = 0.0;
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        gap = fmax(gap, fabs(e->q[j] - q[j]));
    for (int k = 0; k < 4; k++)
        gap = fmax(gap, fabs(e->body[k] - body[k]));
    if (gap > RSPD_START_TOL) {
        memcpy(e->q0, e->q, sizeof e->q0);
        memcpy(e->body0, e->body, sizeof e->body0);
        memcpy(e->q_from, q, sizeof e->q_from);
        memcpy(e->body_from, body, sizeof e->body_from);
        begin_move(e, s);
        return;
    }
    e->mode = M_PLAY;
    if (s->snapshots != RSP_GAIT_REQUEST_T_SNAPSHOT_NONE)
        push_snapshot(e); /* at plan start */
    e->last_phase = e->phase;
}

static int pending_exists(const rspd_exec_t *e)
{
    for (int i = 0; i < RSPD_SLOTS; i++)
        if (i != e->cur && atomic_load(&e->slots[i].state) == RSPD_SLOT_PENDING)
            return 1;
    return 0;
}

static int64_t pending_id(const rspd_exec_t *e)
{
    for (int i = 0; i < RSPD_SLOTS; i++)
        if (i != e->cur && atomic_load(&e->slots[i].state) == RSPD_SLOT_PENDING)
            return e->slots[i].request_id;
    return 0;
}

/* The repositioning move at its clock rep_tau (minimum jerk). */
static void reposition_at(rspd_exec_t *e)
{
    const double f = min_jerk(e->rep_tau / e->rep_T);
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        e->q[j] = e->q_from[j] + f * (e->q0[j] - e->q_from[j]);
    for (int k = 0; k < 4; k++)
        e->body[k] = e->body_from[k] + f * (e->body0[k] - e->body_from[k]);
    e->phase = -1;
    e->mask = 0;
}

/* Holding: the first robot state becomes the hold pose, and afterwards the
 * hold follows the robot whenever it is more than RSPD_RESYNC_TOL away from
 * the held setpoint in any joint (restarted, moved by hand): the setpoint
 * goes to where the robot is, never the robot to a stale setpoint, and the
 * next plan starts from there. */
static void hold_at_robot(rspd_exec_t *e, int64_t now)
{
    double q[RSP_NUM_JOINTS], body[4];
    if (!read_robot(e, q, body))
        return;
    if (e->mode == M_WAIT || atomic_exchange(&e->hold_reset, 0)) {
        /* a new stream, or the operator's reset: follow this robot anew */
        if (e->mode == M_WAIT)
            atomic_store(&e->stream_start_seq, e->seq + 1);
        e->resync_ns = 0;
        e->resync_refused = 0;
        atomic_store(&e->resync_latched, 0);
    }
    if (e->mode == M_HOLD) {
        double worst = 0.0;
        for (int j = 0; j < RSP_NUM_JOINTS; j++)
            worst = fmax(worst, fabs(q[j] - e->q[j]));
        if (worst <= RSPD_RESYNC_TOL) {
            e->resync_refused = 0; /* it holds the setpoint again */
            atomic_store(&e->resync_latched, 0);
            return;
        }
        if (e->resync_refused)
            return;
        if (e->resync_ns && now - e->resync_ns < (int64_t)(RSPD_RESYNC_SETTLE_S * 1e9)) {
            e->resync_refused = 1;
            atomic_store(&e->resync_latched, 1);
            push_event(e, RSPD_EV_RESYNC_REFUSED, 0, 0, 0, worst);
            return;
        }
        e->resync_ns = now;
        push_event(e, RSPD_EV_RESYNC, 0, 0, 0, worst);
    }
    memcpy(e->q, q, sizeof e->q);
    memcpy(e->q_prev, q, sizeof e->q_prev);
    memcpy(e->q_prev2, q, sizeof e->q_prev2);
    memcpy(e->body, body, sizeof e->body);
    e->mask = 15u; /* standing */
    to_hold(e);
}

/* A tick's commands: the first robot state, stops, shutdown, preemption,
 * the watchdog and a pending plan. */
static void step_commands(rspd_exec_t *e, int64_t now)
{
    const int moving = e->mode == M_PLAY || e->mode == M_REPOSITION || e->mode == M_STOP_WAIT ||
                       e->mode == M_START_WAIT;
    const rspd_slot_t *s = e->cur >= 0 ? &e->slots[e->cur] : NULL;
    const double ramp = s ? s->ramp_time : 0.5;
    const int alive = atomic_load(&e->last_state_ns) > 0 && now - atomic_load(&e->last_state_ns) <= e->watchdog_ns;
    if (e->mode == M_HOLD && !alive) {
        /* nobody to hold: stop streaming, so that a robot started next is not
         * sent to where this one stood (the next live state holds anew) */
        e->mode = M_WAIT;
        atomic_store(&e->stream_start_seq, -1);
        push_event(e, RSPD_EV_ROBOT_LOST, 0, 0, 0, 0.0);
    }
    if ((e->mode == M_WAIT || e->mode == M_HOLD) && alive)
        hold_at_robot(e, now);
    /* stop requests */
    const int64_t sid = atomic_load(&e->stop_id);
    if (sid && sid != e->handled_stop) {
        e->handled_stop = sid;
        if (moving) {
            e->stop_for = sid;
            begin_stop(e, RSPD_CAUSE_STOP, sid, ramp);
        } else if (e->mode == M_STOPPING || e->mode == M_BRAKE) {
            e->stop_for = sid; /* answered when the current ramp or braking ends */
        } else {
            push_event(e, RSPD_EV_STOP_DONE, sid, 0, 0, 1.0);
        }
    }
    if (atomic_load(&e->quit) && moving)
        begin_stop(e, RSPD_CAUSE_SHUTDOWN, 0, ramp);
    if (moving && pending_exists(e) && e->mode != M_STOP_WAIT && e->mode != M_STOPPING)
        begin_stop(e, RSPD_CAUSE_PREEMPT, pending_id(e), ramp);
    /* watchdog: the robot must report while anything moves */
    if ((e->mode == M_PLAY || e->mode == M_REPOSITION || e->mode == M_STOP_WAIT || e->mode == M_START_WAIT ||
         (e->mode == M_STOPPING && e->cause != RSPD_CAUSE_WATCHDOG)) &&
        now - atomic_load(&e->last_state_ns) > e->watchdog_ns) {
        if (e->mode == M_STOPPING) {
            e->cause = RSPD_CAUSE_WATCHDOG;
            if (e->stop_rep)
                e->ramp = fmin(e->ramp, 0.3);
            else if (e->stop_k < 0 && e->ramp - e->tau > 0.3) /* the rest of the ramp in 0.3 s, from the rate it has */
                start_ramp(e, e->t, e->ramp_r0 * (1.0 - e->tau / e->ramp), 0.3);
            /* a braking stop ends in its own time, within the limits */
        } else if (e->mode != M_STOP_WAIT || e->cause != RSPD_CAUSE_WATCHDOG) {
            begin_stop(e, RSPD_CAUSE_WATCHDOG, 0, 0.3); /* once: it waits for a near rest, or ramps */
        }
    }
    if (e->mode == M_HOLD && !atomic_load(&e->quit) && pending_exists(e) &&
        atomic_load(&e->last_state_ns) > 0 && now - atomic_load(&e->last_state_ns) <= e->watchdog_ns)
        take_pending(e);
}

/* A tick's motion in the current mode, and the snapshots at phase changes. */
static void step_motion(rspd_exec_t *e)
{
    const rspd_slot_t *s = e->cur >= 0 ? &e->slots[e->cur] : NULL;
    switch (e->mode) {
    case M_REPOSITION:
        e->rep_tau += e->dt;
        reposition_at(e);
        if (e->rep_tau >= e->rep_T)
            start_or_wait(e, s);
        break;
    case M_START_WAIT:
        start_or_wait(e, s);
        break;
    case M_PLAY:
        e->t += e->dt;
        if (e->t >= s->duration) {
            e->t = s->duration;
            sample_or_hold(e, e->t);
            push_event(e, RSPD_EV_DONE, s->request_id, 0, 0, 1.0);
            to_hold(e);
        } else {
            sample_or_hold(e, e->t);
        }
        break;
    case M_STOP_WAIT:
        if (e->stop_k >= 0 && e->t + e->dt >= e->stop_base + s->stops.t0[e->stop_k]) {
            /* the braking starts exactly where it was checked, within this step */
            e->tau = e->t + e->dt - (e->stop_base + s->stops.t0[e->stop_k]);
            e->ramp = (s->stops.len[e->stop_k] - 1) * RSPD_STOP_DT;
            e->mode = M_STOPPING;
            e->t = fmin(s->duration, stop_plan_time(e, s));
            sample_or_hold(e, e->t);
            if (e->mode == M_STOPPING && e->tau >= e->ramp)
                finish_stop(e);
            break;
        }
        e->t += e->dt;
        const double rest = e->stop_k < 0 ? e->stop_end : s->duration;
        if (e->t >= rest) {
            e->t = rest;
            sample_or_hold(e, e->t);
            if (e->mode == M_STOP_WAIT)
                finish_stop(e);
            break;
        }
        sample_or_hold(e, e->t);
        break;
    case M_BRAKE:
        brake_step(e);
        break;
    case M_STOPPING:
        if (e->stop_rep) {
            const double r = fmax(0.0, 1.0 - e->tau / e->ramp);
            e->tau += e->dt;
            e->rep_tau = fmin(e->rep_T, e->rep_tau + r * e->dt);
            reposition_at(e);
        } else {
            e->tau += e->dt;
            e->t = fmin(s->duration, e->stop_k >= 0 ? stop_plan_time(e, s)
                                                     : ramp_plan_time(e->ramp_t0, e->ramp_r0, e->ramp, e->tau));
            sample_or_hold(e, e->t);
        }
        if (e->tau >= e->ramp || (!e->stop_rep && e->t >= s->duration))
            finish_stop(e);
        break;
    default:
        break;
    }
    /* snapshots at phase changes */
    if (s && (e->mode == M_PLAY || e->mode == M_STOP_WAIT || e->mode == M_STOPPING) && e->phase != e->last_phase) {
        if (e->last_phase != -2 && s->snapshots == RSP_GAIT_REQUEST_T_SNAPSHOT_PHASES)
            push_snapshot(e);
        e->last_phase = e->phase;
    }
}

/* One tick: the command checks, the motion, and the guard over a plan's
 * setpoint. */
static void step(rspd_exec_t *e, int64_t now)
{
    step_commands(e, now);
    step_motion(e);
    const int m = e->mode;
    if (e->cur >= 0 && (m == M_REPOSITION || m == M_START_WAIT || m == M_PLAY || m == M_STOP_WAIT || m == M_STOPPING) &&
        guard(e)) {
        start_brake(e);
        brake_step(e);
    }
}

static void publish(rspd_exec_t *e, int64_t deadline)
{
    rsp_joint_setpoint_t m;
    memset(&m, 0, sizeof m);
    m.utime = deadline / 1000;
    m.seq = ++e->seq;
    m.robot_id = atomic_load(&e->robot_id);
    const int playing = e->mode == M_PLAY || e->mode == M_STOP_WAIT || e->mode == M_STOPPING || e->mode == M_BRAKE ||
                        e->mode == M_REPOSITION || e->mode == M_START_WAIT;
    m.request_id = playing && e->cur >= 0 ? e->slots[e->cur].request_id : 0;
    m.plan_time = e->t;
    for (int j = 0; j < RSP_NUM_JOINTS; j++) {
        m.q[j] = e->q[j];
        m.qd[j] = (e->q[j] - e->q_prev[j]) / e->dt;
    }
    memcpy(m.body, e->body, sizeof m.body);
    m.stance_mask = (int8_t)e->mask;
    m.phase = (int8_t)(playing && e->mode != M_REPOSITION && e->mode != M_START_WAIT ? e->phase : -1);
    m.gait = (int8_t)(playing && e->cur >= 0 ? e->slots[e->cur].gait : 0);
    m.vmax = e->cur >= 0 ? e->slots[e->cur].vmax : 0.0;
    m.amax = e->cur >= 0 ? e->slots[e->cur].amax : 0.0;
    memcpy(e->q_prev2, e->q_prev, sizeof e->q_prev2);
    memcpy(e->q_prev, e->q, sizeof e->q_prev);
    memcpy(e->body_prev, e->body, sizeof e->body_prev);
    /* encode into the preallocated buffer: the generated _publish mallocs */
    const int n = rsp_joint_setpoint_t_encode(e->buf, 0, (int)sizeof e->buf, &m);
    /* before the send: a fast echo must not find its seq ahead of this */
    atomic_store(&e->published_seq, e->seq);
    if (n > 0 && lcm_publish(e->lcm, "RSP_JOINT_SETPOINT", e->buf, (unsigned)n) == 0)
        atomic_fetch_add(&e->setpoints, 1);
}

static void *loop(void *arg)
{
    rspd_exec_t *e = arg;
    /* Real-time priority where the system allows it (root or CAP_SYS_NICE);
     * otherwise the loop runs at normal priority and says so in the log. */
    struct sched_param sp = {.sched_priority = 40};
    atomic_store(&e->realtime, pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0);
    /* Its own CPU, the other threads kept off it (rspd_main.c): no planner
     * or renderer shares its caches, and it does not migrate. */
    if (e->cpu >= 0) {
        cpu_set_t one;
        CPU_ZERO(&one);
        CPU_SET(e->cpu, &one);
        if (pthread_setaffinity_np(pthread_self(), sizeof one, &one) == 0)
            atomic_store(&e->pinned_cpu, e->cpu);
    }
    int64_t deadline = rsp_clock_ns() + e->period_ns;
    for (;;) {
        struct timespec ts = {(time_t)(deadline / 1000000000LL), (long)(deadline % 1000000000LL)};
        int rc;
        do
            rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL);
        while (rc == EINTR);
        const int64_t now = rsp_clock_ns();
        const int64_t late = now - deadline;
        const int64_t bin = late < 0 ? 0 : late / 1000;
        e->lat[bin < RSPD_LAT_BINS ? bin : RSPD_LAT_BINS]++;
        e->lat_max_us = fmax(e->lat_max_us, late / 1e3);
        step(e, now);
        if (e->cur >= 0)
            atomic_store(&e->progress_ppm, (long long)llround(1e6 * progress(e)));
        const int64_t t_step = rsp_clock_ns();
        e->step_max_us = fmax(e->step_max_us, (t_step - now) / 1e3);
        if (e->mode != M_WAIT)
            publish(e, deadline);
        e->publish_max_us = fmax(e->publish_max_us, (rsp_clock_ns() - t_step) / 1e3);
        const int m = e->mode;
        atomic_store(&e->hb_state, m == M_WAIT || m == M_HOLD ? RSP_HEARTBEAT_T_STATE_IDLE
                                   : m == M_STOPPING || m == M_STOP_WAIT || m == M_BRAKE ? RSP_HEARTBEAT_T_STATE_STOPPING
                                                                         : RSP_HEARTBEAT_T_STATE_EXECUTING);
        if (atomic_load(&e->quit) && (m == M_WAIT || m == M_HOLD))
            break;
        deadline += e->period_ns;
        const int64_t after = rsp_clock_ns();
        if (after > deadline) {
            /* the next deadline already passed: count the periods lost and
             * keep the schedule aligned instead of bursting */
            const int64_t lost = (after - deadline) / e->period_ns + 1;
            atomic_fetch_add(&e->missed, lost);
            deadline += lost * e->period_ns;
        }
    }
    atomic_store(&e->finished, 1);
    return NULL;
}

void rspd_exec_set_cpu(rspd_exec_t *e, int cpu) { e->cpu = cpu; }

/* The loop with its stack faulted in first (rspd_memory.h). */
static void *loop_prefaulted(void *arg)
{
    rspd_prefault_stack(RSPD_STACK_RT_PREFAULT);
    return loop(arg);
}

int rspd_exec_start(rspd_exec_t *e, rsp_err_t *err)
{
    if (rspd_thread_create(&e->thread, RSPD_STACK_RT, loop_prefaulted, e))
        return rsp_err_set(err, RSP_ENOMEM, "rspd: cannot start the setpoint thread");
    e->started = 1;
    return RSP_OK;
}

void rspd_exec_join(rspd_exec_t *e)
{
    if (e->started)
        pthread_join(e->thread, NULL);
    e->started = 0;
}

static double percentile(const rspd_exec_t *e, double q)
{
    uint64_t total = 0;
    for (int i = 0; i <= RSPD_LAT_BINS; i++)
        total += e->lat[i];
    if (!total)
        return NAN;
    const uint64_t want = (uint64_t)ceil(q * total);
    uint64_t acc = 0;
    for (int i = 0; i <= RSPD_LAT_BINS; i++) {
        acc += e->lat[i];
        if (acc >= want)
            return i + 0.5;
    }
    return RSPD_LAT_BINS;
}

void rspd_exec_get_stats(const rspd_exec_t *e, rspd_exec_stats_t *s)
{
    memset(s, 0, sizeof *s);
    s->setpoints = atomic_load(&e->setpoints);
    s->missed_deadlines = atomic_load(&e->missed);
    s->snapshot_drops = atomic_load(&e->snap_drops);
    s->state = atomic_load(&e->hb_state);
    s->pinned_cpu = atomic_load(&e->pinned_cpu);
    s->request_id = atomic_load(&e->cur_id);
    s->progress = atomic_load(&e->progress_ppm) * 1e-6;
    s->realtime = atomic_load(&e->realtime);
    s->plan_faults = atomic_load(&e->plan_faults);
    if (atomic_load(&e->finished)) {
        s->lat_p50_us = percentile(e, 0.5);
        s->lat_p99_us = percentile(e, 0.99);
        s->lat_max_us = e->lat_max_us;
        s->step_max_us = e->step_max_us;
        s->publish_max_us = e->publish_max_us;
    } else {
        s->lat_p50_us = s->lat_p99_us = s->lat_max_us = NAN;
    }
}
