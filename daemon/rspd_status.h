/* Plan status messages and the request log of rspd. Every status change of a
 * request is written as one JSON line to <log-dir>/requests.jsonl (one
 * write(2) per record, rspd_log.h) and then published on RSP_PLAN_STATUS,
 * so the status says whether its own record was lost; the latest status of
 * recent requests is kept so a resent request (same id) is answered again
 * without being acted on twice, and a request still running keeps its entry
 * whatever comes after it. Thread-safe (the LCM, planner and snapshot
 * threads all report).
 *
 * Rejection floods: every rejection is published (the sender's answer), but
 * the log keeps, per window of RSPD_REJECT_WINDOW_US, the first rejection of
 * each (sender, reason kind) in full and counts the others in one
 * {"event": "rejections"} summary when the window closes. A reason's kind is
 * its text with the digits left out. The first record of a window is free;
 * the other full records and the summaries are paid from a byte credit each
 * rejection earns. So rejections grow the log by at most
 * RSPD_REJECT_BURST_BYTES + RSPD_REJECT_CREDIT_BYTES per rejection + one
 * record per RSPD_REJECT_WINDOW_US + one summary per
 * RSPD_REJECT_WINDOW_MAX_US, however the flood is shaped. */
#ifndef RSPD_STATUS_H
#define RSPD_STATUS_H

#include "rsp_plan_status_t.h"
#include "rspd_log.h"

#include <lcm/lcm.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>

#define RSPD_RECENT 64
#define RSPD_MAX_PHASES 8

/* The rejection flood rule (above). A window closes after
 * RSPD_REJECT_WINDOW_US once the credit pays for its summary, at the latest
 * after RSPD_REJECT_WINDOW_MAX_US. */
#define RSPD_REJECT_WINDOW_US 1000000
#define RSPD_REJECT_WINDOW_MAX_US 60000000
#define RSPD_REJECT_PAIRS 32          /* (sender, kind) pairs logged in full per window */
#define RSPD_REJECT_KINDS 8           /* kinds counted by name in a summary; the rest as other */
#define RSPD_REJECT_REASON_BYTES 160  /* a summary's reason text per kind, quoted, at most */
#define RSPD_REJECT_CREDIT_BYTES 24   /* log bytes each rejection earns */
#define RSPD_REJECT_BURST_BYTES 65536 /* the credit at start and at most */

typedef struct rspd_status_info {
    int gait;
    double speed_mps, step_length, duration, planning_time, peak_joint_speed, progress;
    double stride;      /* m, the body's advance per cycle */
    double amax;        /* rad/s^2, the limit the plan is timed at */
    double limit_use;   /* share of the steady cycle with a joint at >= 0.9 vmax */
    int cycles, n_phases, polished;
    double phases[RSPD_MAX_PHASES];
} rspd_status_info_t;

typedef struct rspd_status_entry {
    int64_t id;
    int state;
    char reason[256];
    rspd_status_info_t info;
    int snapshot_failures;      /* of this request's snapshots */
    int log_lost;               /* of this request's log records */
} rspd_status_entry_t;

/* A kind of rejection in the open window (rspd_status.c). */
typedef struct rspd_reject_kind {
    uint64_t kind;
    long long count;
    char reason[RSPD_REJECT_REASON_BYTES]; /* the first one's, quoted */
    char sender[72];                       /* the first one's, quoted */
} rspd_reject_kind_t;

typedef struct rspd_reject_window {
    int64_t start_us;           /* CLOCK_MONOTONIC; 0: no window open */
    long long suppressed, other;
    long long credit;           /* bytes; may be negative after a forced summary */
    int n_pairs, n_kinds;
    uint64_t pairs[RSPD_REJECT_PAIRS];
    rspd_reject_kind_t kinds[RSPD_REJECT_KINDS];
} rspd_reject_window_t;

/* Counters since start, for the heartbeat. */
typedef struct rspd_status_counters {
    long long log_records, log_write_errors, log_short_writes, log_dropped, log_truncated;
    long long rejections_aggregated; /* rejections counted in a summary instead of a record */
    long long snapshot_failures;
} rspd_status_counters_t;

typedef struct rspd_status_store {
    pthread_mutex_t mu;
    lcm_t *lcm;
    rspd_log_t log;
    int n;
    rspd_status_entry_t recent[RSPD_RECENT];
    rspd_reject_window_t rej;
    long long rejections_aggregated, snapshot_failures;
    char fields[RSPD_LOG_RECORD_MAX]; /* a record's fields, formatted under mu */
    char summary[RSPD_REJECT_KINDS * (RSPD_REJECT_REASON_BYTES + 160) + 300];
} rspd_status_store_t;

/* log_path: the JSON-lines file (appended). Returns 0 or RSP_EIO. */
int rspd_status_init(rspd_status_store_t *s, lcm_t *lcm, const char *log_path, char *why, int n);
void rspd_status_close(rspd_status_store_t *s);
/* Publish and log a state of request id (info may be NULL: the last one
 * kept for the id, or zeros). */
void rspd_status_report(rspd_status_store_t *s, int64_t id, int state, const char *reason,
                        const rspd_status_info_t *info);
/* Publish and log an answer for id without replacing the status the store
 * keeps for it (a replay or a reuse of the id of a real request must not
 * overwrite that request's status); stored as usual when id is unknown. */
void rspd_status_answer(rspd_status_store_t *s, int64_t id, int state, const char *reason, int gait);
/* 1 and republished if id was seen (a resend), 0 if new. */
int rspd_status_resend(rspd_status_store_t *s, int64_t id);
/* The last info of id into *info (zeros if unknown); 1 if known. */
int rspd_status_info(rspd_status_store_t *s, int64_t id, rspd_status_info_t *info);
/* The last state of id, 0 if unknown. */
int rspd_status_state(rspd_status_store_t *s, int64_t id);
/* Publish and log a new reason and info for id in the state it is in; 0 and
 * nothing sent when id is unknown or finished (a plan finished behind its
 * start move must not undo the stop that ended it). */
int rspd_status_refresh(rspd_status_store_t *s, int64_t id, const char *reason, const rspd_status_info_t *info);
/* A rejection of request id from sender (NULL if unknown): published as
 * REJECTED always, logged by the flood rule; like rspd_status_answer, the
 * status kept for a known id stays as it was. */
void rspd_status_reject(rspd_status_store_t *s, int64_t id, const char *sender, int gait, const char *reason);
/* Closes a rejection window that is due, or any open one with force (its
 * summary into the log): the daemon calls it once a second so a summary
 * never waits for the next rejection, and with force before its exit
 * record. */
void rspd_status_tick(rspd_status_store_t *s, int force);
/* A snapshot of request id that could not be rendered or written: counted
 * for the heartbeat and in the request's status. */
void rspd_status_snapshot_failed(rspd_status_store_t *s, int64_t id);
void rspd_status_get_counters(rspd_status_store_t *s, rspd_status_counters_t *c);
/* Progress of id while it is EXECUTING: published with the info kept for
 * it (one lock, so a refresh of the info is never undone); 0 otherwise. */
int rspd_status_progress(rspd_status_store_t *s, int64_t id, double progress);
/* id's final state with the reason and info kept for it, unless it is
 * final already; 1 if reported. */
int rspd_status_finish(rspd_status_store_t *s, int64_t id, int state);
/* A free-form log line {"event": ..., ...} (fields as a JSON fragment). */
void rspd_status_log(rspd_status_store_t *s, const char *event, const char *json_fields);
const char *rspd_state_name(int state);

#endif
