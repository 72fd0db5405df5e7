/* rspd's planner process (docs/daemon.md "Processes"): the planner
 * (rspd_planner.h) runs in a child, rspd-plan (rspd_plan_main.c), so that a
 * crash in planning (Ipopt, MUMPS, the table code) cannot end the setpoint
 * stream. rspd makes staging slots in shared memory (rspd_plan_proto.h)
 * for the child to build its plans in, and its own slots, locked, which it
 * alone writes: a staged start and a finished plan are copied over and
 * checked before the setpoint loop may play them, so nothing the child
 * writes afterwards reaches the loop. It spawns the child with posix_spawn (rspd is
 * multithreaded and mlockall'd: a fork would copy-on-write fault the
 * real-time thread) and talks to it over a socket pair of fixed-size
 * records. The same calls as the in-process planner's: submit, cancel,
 * busy, ready; rspd_planproc_poll, from the LCM thread, takes the child's
 * records, watches it and restarts it. Nothing here blocks on the child,
 * and the setpoint loop never sees it (it reads rspd's slots only).
 *
 * When the child dies (any signal or exit): what it finished is taken and
 * checked first; a request it was planning is ABORTED "planner process
 * died (signal N)" (or "exited (code N)"); a start rspd took whose plan is
 * unfinished is taken back if the loop has not started it (ABORTED the
 * same way), else marked RSPD_PLAN_FAILED (the robot stands at the start,
 * ABORTED with that reason); a finished plan, streaming or waiting, runs
 * to its end or its stop from rspd's copy. A child silent for
 * RSPD_PLAN_SILENT_MS is killed as hung. The child is started
 * again after RSPD_CHILD_BACKOFF_MS, doubling with each exit in a row (a
 * child that ran RSPD_CHILD_STABLE_S resets the count; rspd_child.h); after
 * RSPD_CHILD_MAX_RESTARTS exits in a row planning is disabled and every
 * request REJECTED. Requests that arrive while no child runs wait in rspd
 * (the newest wins, as in the planner's own queue) and go to the next
 * child. */
#ifndef RSPD_PLANPROC_H
#define RSPD_PLANPROC_H

#include "rspd_plan_proto.h"

#include <sys/types.h>

/* At shutdown, the child gets this long to end its solve and exit before
 * it is killed. */
#define RSPD_PLAN_QUIT_MS 3000
/* A child silent for RSPD_PLAN_SILENT_MS (it states itself every
 * RSPD_PLAN_STATE_MS, rspd_plan_proto.h) is hung: killed, and restarted as
 * a dead one is. */
#define RSPD_PLAN_SILENT_MS 5000
/* Requests sent to the child whose records rspd accepts; the ones in a
 * slot, or not yet over, are the last to be forgotten. */
#define RSPD_PLAN_KNOWN_IDS 32

typedef struct rspd_planproc rspd_planproc_t;

/* The shared slots (locked in rspd when the memory lock is allowed) and the
 * first child, which loads the model and tables_dir itself and refuses to
 * run when its table hashes differ from those of tables (validated by
 * rspd). exec may be set later (rspd_planproc_set_exec) but before the
 * first submit. */
int rspd_planproc_start(const rsp_model_t *model, const rspd_tables_t *tables, const char *tables_dir,
                        double polish_budget, const rspd_limits_t *limits, rspd_status_store_t *status,
                        rspd_planproc_t **out, rsp_err_t *err);
void rspd_planproc_set_exec(rspd_planproc_t *pp, rspd_exec_t *exec);
/* rspd's own slots, the setpoint loop's and the snapshots' (the child's
 * staging slots are copied into them, checked). */
rspd_slot_t *rspd_planproc_slots(rspd_planproc_t *pp);
/* 1 if rspd's slots are locked in memory. */
int rspd_planproc_locked(const rspd_planproc_t *pp);
size_t rspd_planproc_shared_bytes(void);

/* As rspd_planner_submit / _cancel / _busy / _ready (LCM thread); ready
 * also once planning is disabled (requests are then REJECTED at once). */
void rspd_planproc_submit(rspd_planproc_t *pp, const rspd_request_t *r);
void rspd_planproc_cancel(rspd_planproc_t *pp, int64_t stop_id);
int rspd_planproc_busy(rspd_planproc_t *pp);
int rspd_planproc_ready(rspd_planproc_t *pp);
/* The child's records, its exit, its restart when due (LCM thread; never
 * blocks). */
void rspd_planproc_poll(rspd_planproc_t *pp);
/* How soon (ms) the LCM thread should poll again: soon while a plan is on
 * its way (its start and its end are taken by polling), else 20. */
int rspd_planproc_poll_ms(const rspd_planproc_t *pp);
/* Requests rspd sent to the child that are neither final nor EXECUTING
 * nor in one of rspd's slots: the ones whose answer is the child's. At
 * shutdown rspd waits (bounded) for that count to reach 0 after its cancel,
 * then ends what is left ABORTED with why (LCM thread), with any start in
 * its own slots that the setpoint loop did not take, so that no request
 * goes unanswered when rspd exits. */
int rspd_planproc_unsettled(const rspd_planproc_t *pp);
void rspd_planproc_abort_unsettled(rspd_planproc_t *pp, const char *why);
/* End the child (RSPD_PLAN_QUIT_MS at most) and free everything. */
void rspd_planproc_destroy(rspd_planproc_t *pp);

/* Counters: children started again after one died; records refused; plans
 * whose flat path failed rspd's check. The child's PID, 0 while none runs. */
int64_t rspd_planproc_restarts(const rspd_planproc_t *pp);
int64_t rspd_planproc_bad_records(const rspd_planproc_t *pp);
int64_t rspd_planproc_bad_plans(const rspd_planproc_t *pp);
pid_t rspd_planproc_pid(const rspd_planproc_t *pp);

/* The check of one record from the child (len: what recv returned): 0, or
 * -1 with why. known: the request ids rspd sent (n_known of them); max_seq:
 * the last command rspd sent. Exposed for the unit test. */
int rspd_planproc_check(const rspd_plan_msg_t *m, long len, const int64_t *known, int n_known, int64_t max_seq,
                        char *why, size_t n);

#endif
