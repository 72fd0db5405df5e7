/* Plan status messages and the request log of rspd. Every status change of a
 * request is published on RSP_PLAN_STATUS and written as one JSON line to
 * <log-dir>/requests.jsonl (flushed at once, so nothing is lost between
 * runs); the latest status of recent requests is kept so a resent request
 * (same id) is answered again without being acted on twice, and a request
 * still running keeps its entry whatever comes after it. Thread-safe
 * (the LCM thread and the planner thread both report). */
#ifndef RSPD_STATUS_H
#define RSPD_STATUS_H

#include "rsp_plan_status_t.h"

#include <lcm/lcm.h>
#include <pthread.h>
#include <stdio.h>

#define RSPD_RECENT 64
#define RSPD_MAX_PHASES 8

typedef struct rspd_status_info {
    int gait;
    double speed_mps, step_length, duration, planning_time, peak_joint_speed, progress;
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
} rspd_status_entry_t;

typedef struct rspd_status_store {
    pthread_mutex_t mu;
    lcm_t *lcm;
    FILE *log;
    int n;
    rspd_status_entry_t recent[RSPD_RECENT];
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
/* A free-form log line {"event": ..., ...} (fields as a JSON fragment). */
void rspd_status_log(rspd_status_store_t *s, const char *event, const char *json_fields);
const char *rspd_state_name(int state);

#endif
