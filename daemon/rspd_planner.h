/* rspd's planning thread: takes validated requests (the newest wins: a
 * request still waiting when a newer one arrives is reported aborted,
 * superseded), plans them off the setpoint thread and hands the checked plan
 * to the streaming loop through a free slot (rspd_exec.h). Every plan is
 * timed at the request's joint speed and acceleration limits (vmax, amax).
 *  - crawl: the VI policy table's path for the step length (the table's
 *    fastest if none is given), Ipopt-polished under the configured CPU
 *    budget (method vi-polish; without polish, or when the polish fails or
 *    does not help, the unpolished spline, reported as not polished), timed
 *    by the time scaling (rsp_crawl.h);
 *  - two-at-a-time: ZMP preview control with the OPTIMAL timing rule: the
 *    fastest path shape at the limits (rsp_zmp_optimal.h; the request's
 *    step length fixes L when given), memoized by (vmax, amax, step height,
 *    step length) and warm started from the nearest cached shape
 *    (rspd_shape_cache.h), then the whole plan of the requested cycles
 *    re-timed and checked at 1 ms (rsp_zmp_gait.h), and the stops the
 *    setpoint loop may take in it checked too (rspd_stops.h);
 *  - auto: the crawl planned and the two-at-a-time's searched speed at the
 *    same limits, the faster planned.
 * Every plan is checked by its builder (joint limits, the speed and
 * acceleration limits, smoothness, true-ZMP support) before it can reach a
 * slot. */
#ifndef RSPD_PLANNER_H
#define RSPD_PLANNER_H

#include "rspd_exec.h"
#include "rspd_request.h"
#include "rspd_status.h"

typedef struct rspd_planner rspd_planner_t;

/* What the planner tells and asks: every status, refresh and log record it
 * makes, and whether the setpoint loop holds and the robot reports. In
 * rspd's planner process (rspd_plan_main.c) these are records to rspd and
 * flags in shared memory; in process (tests) the status store and the
 * setpoint loop themselves (rspd_planner_io_direct). stop: the stop
 * generation and stop id [2], shared with whoever cancels from outside the
 * planner (rspd, in shared memory), or NULL for the planner's own. */
typedef struct rspd_planner_io {
    void *ctx;
    void (*report)(void *ctx, int64_t id, int state, const char *reason, const rspd_status_info_t *info);
    int (*refresh)(void *ctx, int64_t id, const char *reason, const rspd_status_info_t *info);
    void (*log)(void *ctx, const char *event, const char *fields);
    int (*holding)(void *ctx);
    int (*robot_alive)(void *ctx);
    /* may be NULL: the plan of request id is whole in slot, about to be
     * marked RSPD_PLAN_READY (rspd checks it) */
    void (*planned)(void *ctx, int slot, int64_t id);
    atomic_llong *stop;
} rspd_planner_io_t;

typedef struct rspd_planner_direct {
    rspd_status_store_t *status;
    rspd_exec_t *exec;
} rspd_planner_direct_t;
/* The in-process io over d (which must outlive the planner). */
void rspd_planner_io_direct(rspd_planner_io_t *io, rspd_planner_direct_t *d);

/* limits: the robot's; the planner warms its caches at them before it is
 * ready (rspd_planner.c, warm_up). */
int rspd_planner_create(const rsp_model_t *model, const rspd_tables_t *tables, rspd_slot_t *slots,
                        const rspd_planner_io_t *io, double polish_budget, const rspd_limits_t *limits,
                        rspd_planner_t **out, rsp_err_t *err);
void rspd_planner_destroy(rspd_planner_t *p); /* stops and joins the thread */
/* Queue a validated request (the newest replaces one still waiting). */
void rspd_planner_submit(rspd_planner_t *p, const rspd_request_t *r);
/* A stop: the queued request (if any) is aborted, and a request being
 * planned now is aborted instead of handed over. */
void rspd_planner_cancel(rspd_planner_t *p, int64_t stop_id);
/* 1 while planning or a request is queued. */
int rspd_planner_busy(rspd_planner_t *p);
/* 1 once the planner thread runs and its caches are warm (requests are
 * accepted before, and wait). */
int rspd_planner_ready(rspd_planner_t *p);

#endif
