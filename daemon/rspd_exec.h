/* rspd's setpoint streaming (the real-time path): one thread that, at the
 * configured rate on CLOCK_MONOTONIC with absolute deadlines, samples the
 * active plan and publishes joint_setpoint_t. It allocates nothing after
 * rspd_exec_create, every loop is bounded, and it never blocks on another
 * thread: plans arrive through slots (an atomic FREE -> PENDING -> ACTIVE
 * handshake with rspd's LCM thread, which copies each checked plan from the
 * planner process's staging slots, rspd_planproc.h), commands through
 * atomics, and events
 * (started, done, aborted, stop done) leave through a single-producer ring
 * that the main thread drains.
 *
 * Motion rules:
 *  - a new plan starts with a repositioning move from the current setpoint
 *    to the plan's first configuration (joint space, minimum-jerk, its peak
 *    joint speed and acceleration half the plan's limits; phase -1, stance
 *    mask 0: the feet are being placed, not walked on). The move starts as
 *    soon as the planner knows that configuration; the plan itself may be
 *    finished behind it, and the robot stands at the start until it is
 *    (stance mask 15). A plan that fails meanwhile leaves the robot standing
 *    there; one that starts elsewhere (a polished swing) gets a second move;
 *  - a stop (stop request, preemption by a new plan, shutdown) runs on to
 *    the plan's next braking stop and follows it to rest: a time-optimal
 *    braking along the plan's own path within the request's joint speed and
 *    acceleration limits, checked at 1 ms by the planner with the true ZMP
 *    inside the support (rspd_stops.h; the two-at-a-time's rest in a
 *    four-foot window, the crawl's anywhere in its cycle). Without a next
 *    stop the two-at-a-time runs to the plan's end (at rest, all feet down)
 *    and the crawl to its cycle's end (its timing is rest to rest there);
 *    the crawl without any stop ramps its clock rate linearly from 1 to 0 over its ramp
 *    time (the path kept, no joint faster than the plan's). The watchdog
 *    takes a braking stop (or the plan's or the crawl cycle's end) that is
 *    at rest within RSPD_WATCHDOG_STOP_WAIT of plan time, or lets one under
 *    way end, else that ramp over 0.3 s at once: a robot that does not
 *    report is not waited for long;
 *  - the end of a plan and every stop leave the robot holding the last
 *    setpoint (velocity 0);
 *  - a guard checks every setpoint of a plan before it goes out (joints
 *    finite and within their limits, a tick's step within the plan's speed
 *    limit, the body finite): one it refuses is not sent, and the robot
 *    brakes from its last setpoint, each joint at amax to rest, without the
 *    plan (M_BRAKE; also when a plan cannot be sampled); the plan is then
 *    ABORTED (RSPD_CAUSE_INTERNAL);
 *  - watchdog: while a plan moves, robot_state_t must arrive within the
 *    timeout, or the plan stops (fast ramp) and is reported aborted; the
 *    daemon then holds position. */
#ifndef RSPD_EXEC_H
#define RSPD_EXEC_H

#include "rsp/rsp_crawl_planner.h"
#include "rsp/rsp_flat_path.h"
#include "rsp/rsp_zmp_gait.h"
#include "rsp_gait_request_t.h"
#include "rspd_stops.h"

#include <lcm/lcm.h>
#include <stdatomic.h>
#include <stdint.h>

#define RSPD_SLOTS 2
/* The planner's capacities (rspd_planner.c): a two-at-a-time plan of
 * RSPD_ZMP_CAPACITY dense samples (150 s at 5 ms), timed on every second one
 * with a grid of twice that (core/src/two_at_a_time: ZMP_TIMED_STRIDE,
 * ZMP_TIMED_GRID_CAPACITY), and a crawl cycle of RSPD_CRAWL_CAPACITY dense
 * samples (grid at most CRAWL_GRID_CAPACITY 8192); their timed paths take
 * at most RSPD_PATH_SAMPLES samples and RSPD_PATH_PROFILE points of the
 * time scaling, so a slot's flat path (rsp_flat_path.h) holds either (a
 * plan that did not fit would be refused, RSP_ERANGE, never cut). */
#define RSPD_ZMP_CAPACITY 30000
#define RSPD_CRAWL_CAPACITY (1 << 14)
#define RSPD_PATH_SAMPLES (RSPD_ZMP_CAPACITY / 2 + 2)
#define RSPD_PATH_PROFILE (2 * RSPD_PATH_SAMPLES)
#define RSPD_PATH_BYTES RSP_FLAT_PATH_BYTES(RSPD_PATH_SAMPLES, RSPD_PATH_PROFILE)
#define RSPD_EVENTS 64
/* Holding, a robot this far from the held setpoint in any joint (rad) takes
 * the hold with it (rspd_exec.c, hold_at_robot): well above a stiff servo's
 * sag under load (5 mrad in rsp-sim-robot), far below a restarted robot. */
#define RSPD_RESYNC_TOL 0.05
/* A robot that leaves the hold again within this long of a resync does not
 * hold its setpoint (a servo sagging under load): the hold is not moved
 * again until the robot comes back within the tolerance or a plan starts,
 * since chasing it would lower the setpoint without end (rspd_exec.c). */
#define RSPD_RESYNC_SETTLE_S 2.0
/* s of plan time within which the watchdog lets a stop come to rest: the
 * next stop window of the two-at-a-time gait at the study speeds and its
 * braking (checked; a fast ramp in a swing is not). */
#define RSPD_WATCHDOG_STOP_WAIT 1.0
/* s: the linear stop ramp of a plan (a stopped move to the start, a crawl
 * without braking stops). */
#define RSPD_RAMP_TIME 1.0
#define RSPD_SNAP_JOBS 16
#define RSPD_LAT_BINS 20000 /* wake-up latency histogram, 1 us bins */

enum { RSPD_SLOT_FREE = 0, RSPD_SLOT_PENDING = 1, RSPD_SLOT_ACTIVE = 2 };
/* A slot's plan: its start is known at PENDING, the plan itself may follow
 * (the robot moves to the start meanwhile, rspd_exec.c take_pending). */
enum { RSPD_PLAN_FINISHING = 0, RSPD_PLAN_READY = 1, RSPD_PLAN_FAILED = 2 };

/* A plan to stream, with the storage it lives in. The same layout serves
 * the planner process's staging slots in shared memory and rspd's own,
 * which only rspd writes (rspd_planproc.h): nothing in them points
 * anywhere, the plan itself is a flat path. */
typedef struct rspd_slot {
    atomic_int state;
    atomic_int readers;            /* snapshot jobs still reading the plan */
    atomic_int plan;               /* RSPD_PLAN_*, set by the planner in staging, by rspd in its own (release) */
    /* filled by the planner before PENDING */
    int gait;                      /* RSP_GAIT_REQUEST_T_GAIT_CRAWL or _TWO_AT_A_TIME */
    int64_t request_id;
    double q_start[RSP_NUM_JOINTS], body_start[4]; /* the plan's first configuration */
    double vmax;                   /* rad/s */
    double amax;                   /* rad/s^2 */
    double ramp_time;              /* s, the stop ramp */
    int snapshots;
    /* filled by the planner before RSPD_PLAN_READY */
    double duration;               /* s of plan time to run */
    double cycle;                  /* s: the crawl's cycle (its stops are in cycle time), 0 two-at-a-time */
    rspd_stops_t stops;            /* the braking stops the loop may take (rspd_stops.h) */
    /* for the snapshots: the two-at-a-time's true ZMP at its dense samples
     * (zmp_dt apart) */
    int n_zmp;
    double zmp_dt;
    double zmp_true[RSPD_ZMP_CAPACITY][2];
    /* the plan: the crawl cycle or the two-at-a-time plan, timed
     * (rsp_flat_path_sample) */
    _Alignas(8) unsigned char path[RSPD_PATH_BYTES];
} rspd_slot_t;

/* The plan of slot s at plan time t (the two-at-a-time's clamped to its
 * duration): rsp_flat_path_sample over the slot. */
static inline int rspd_slot_sample(const rspd_slot_t *s, double t, double q[RSP_NUM_JOINTS], double body[4],
                                   int *phase, unsigned *mask)
{
    if (s->gait != RSP_GAIT_REQUEST_T_GAIT_CRAWL)
        t = t < s->duration ? t : s->duration;
    return rsp_flat_path_sample(s->path, sizeof s->path, t, body, q, mask, phase);
}

enum {
    RSPD_EV_STARTED = 1,   /* id: the plan's repositioning began */
    RSPD_EV_DONE = 2,      /* id ran to its end */
    RSPD_EV_ABORTED = 3,   /* id stopped early: cause, by */
    RSPD_EV_STOP_DONE = 4, /* the stop request id is complete (robot holding) */
    RSPD_EV_RESYNC = 5,    /* holding: the hold moved to the measured robot (progress: the gap, rad) */
    RSPD_EV_ROBOT_LOST = 6, /* holding without a live robot: streaming stops until one reports */
    RSPD_EV_RESYNC_REFUSED = 7 /* holding: a second resync within RSPD_RESYNC_SETTLE_S refused (progress: the gap) */
};
enum { RSPD_CAUSE_STOP = 1, RSPD_CAUSE_PREEMPT = 2, RSPD_CAUSE_WATCHDOG = 3, RSPD_CAUSE_SHUTDOWN = 4, RSPD_CAUSE_INTERNAL = 5,
       RSPD_CAUSE_PLAN_FAILED = 6 /* the plan failed after the move to its start began (status set by the planner) */ };

typedef struct rspd_event {
    int type, cause;
    int64_t id, by;        /* by: the stop or preempting request */
    double plan_time, progress;
} rspd_event_t;

/* A snapshot to render (rspd_snapshots.c), copied out of the loop. */
typedef struct rspd_snap_job {
    int slot;              /* plan slot (its readers count holds it), -1 none */
    int64_t request_id;
    int gait, phase;
    double plan_time;
    double q[RSP_NUM_JOINTS], body[4];
    unsigned stance_mask;
    double x_offset;       /* world x of the plan's origin */
} rspd_snap_job_t;

/* Lay out n slots (FREE, empty flat paths): 0 or RSP_EINVAL. */
int rspd_slots_init(rspd_slot_t *slots, int n, rsp_err_t *err);

typedef struct rspd_exec rspd_exec_t;

int rspd_exec_create(const rsp_model_t *model, const char *lcm_url, double rate, int watchdog_ms,
                     rspd_slot_t *slots, rspd_exec_t **out, rsp_err_t *err);
void rspd_exec_destroy(rspd_exec_t *e);
/* The CPU the thread pins itself to when it starts (-1: none, the default). */
void rspd_exec_set_cpu(rspd_exec_t *e, int cpu);
/* Start / join the thread (join after rspd_exec_quit and the final stop). */
int rspd_exec_start(rspd_exec_t *e, rsp_err_t *err);
void rspd_exec_join(rspd_exec_t *e);

/* Commands (any thread). */
void rspd_exec_request_stop(rspd_exec_t *e, int64_t stop_id);
void rspd_exec_robot_state(rspd_exec_t *e, int64_t robot_id, const double q[RSP_NUM_JOINTS], const double body[4]);
void rspd_exec_quit(rspd_exec_t *e);           /* smooth stop, then the thread ends */
/* An operator's reset-robot: the hold follows the robot anew (a refused
 * resync is forgotten). */
void rspd_exec_reset_hold(rspd_exec_t *e);
/* 1 while a resync is refused (RSPD_RESYNC_SETTLE_S): the robot does not
 * hold its setpoint, and new plans are refused until reset-robot. */
int rspd_exec_resync_refused(const rspd_exec_t *e);
int rspd_exec_finished(const rspd_exec_t *e);  /* the thread has ended */
/* 1 while the loop holds (or waits for a robot): no plan moving or stopping. */
int rspd_exec_holding(const rspd_exec_t *e);
/* 1 if a robot state arrived within the watchdog timeout. */
int rspd_exec_robot_alive(const rspd_exec_t *e);
/* Sequence number of the last setpoint published (0 before the first), and
 * the first of the current stream (-1 while nothing is streamed: before the
 * first robot state, and after the robot was lost while holding). */
int64_t rspd_exec_last_seq(const rspd_exec_t *e);
int64_t rspd_exec_stream_start(const rspd_exec_t *e);

/* Events and snapshot jobs (one consumer thread each). 1 if one was taken. */
int rspd_exec_next_event(rspd_exec_t *e, rspd_event_t *ev);
int rspd_exec_next_snapshot(rspd_exec_t *e, rspd_snap_job_t *job);

typedef struct rspd_exec_stats {
    int64_t setpoints, missed_deadlines, snapshot_drops;
    int state;             /* heartbeat_t STATE_* */
    int64_t request_id;    /* the plan streamed last */
    double progress;       /* 0..1 of its duration */
    int realtime;          /* the loop runs under SCHED_FIFO */
    int pinned_cpu;        /* the CPU it is pinned to, -1 none */
    double lat_p50_us, lat_p99_us, lat_max_us; /* wake-up latency after the deadline */
    double step_max_us, publish_max_us;        /* longest plan step and publish */
    int64_t plan_faults;   /* plans ended by the plan-independent brake (unsamplable, or refused by the guard) */
} rspd_exec_stats_t;
/* Counters any time; the latency percentiles only after the thread ended. */
void rspd_exec_get_stats(const rspd_exec_t *e, rspd_exec_stats_t *s);

#endif
