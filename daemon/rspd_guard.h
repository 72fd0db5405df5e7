/* What rspd believes from the bus (LCM is unauthenticated). Requests: fresh
 * and never replayed, by per-sender high-water marks (gait_request_t's
 * contract). Robot states: a sign of life only when plausible (finite,
 * within the joint limits), from the one robot rspd follows, and echoing a
 * recent setpoint. Pure bookkeeping on the LCM thread; no clock of its own,
 * no allocation. */
#ifndef RSPD_GUARD_H
#define RSPD_GUARD_H

#include "rsp/rsp_model.h"
#include "rsp_gait_request_t.h"
#include "rsp_robot_state_t.h"

#include <stddef.h>
#include <stdint.h>

/* Senders remembered at once. An entry idle for longer than the utime
 * tolerance may be reused: any replay of its requests is stale by the clock
 * check, so a flood of new senders cannot flush a mark that still matters;
 * when every entry is recent, a new sender is refused instead. */
#define RSPD_SENDERS 64

typedef struct rspd_sender {
    char name[RSP_GAIT_REQUEST_T_SENDER_MAX + 1];
    int64_t last_utime;  /* of the highest request seen */
    int64_t last_id;     /* the high-water mark */
    uint64_t last_hash;  /* payload of last_id */
} rspd_sender_t;

typedef struct rspd_senders {
    int n;
    rspd_sender_t s[RSPD_SENDERS];
} rspd_senders_t;

enum { RSPD_REQ_REJECT = -1, RSPD_REQ_NEW = 0, RSPD_REQ_RESEND = 1 };

/* The payload's digest (every field but utime), to tell a resend from a reuse
 * of the id. */
uint64_t rspd_request_digest(const rsp_gait_request_t *m);
/* NEW (recorded as the sender's mark), RESEND (its last id, same payload) or
 * REJECT with the reason. now_us: the daemon's CLOCK_REALTIME. A STOP is
 * always NEW. */
int rspd_senders_check(rspd_senders_t *s, const rsp_gait_request_t *m, int64_t now_us, char *reason, size_t n);

/* Joint angles may exceed the model's limits by this much before a state is
 * implausible (encoder noise, compliance at a limit). */
#define RSPD_STATE_LIMIT_TOL 0.05

enum { RSPD_STATE_LIVE = 0, RSPD_STATE_REFUSED = 1, RSPD_STATE_ALARM = 2 };

/* What the last non-LIVE verdict was about (rspd_robot_guard_t.last_kind). */
enum { RSPD_KIND_IMPLAUSIBLE = 0, RSPD_KIND_SECOND_ROBOT = 1, RSPD_KIND_STALE_ECHO = 2, RSPD_KINDS = 3 };

typedef struct rspd_robot_guard {
    int64_t robot_id;          /* the robot followed; 0: none yet (the next plausible state latches) */
    long long refused, alarms;
    int last_kind;             /* RSPD_KIND_* of the last refusal or alarm */
    long long by_kind[RSPD_KINDS];
} rspd_robot_guard_t;

/* What the daemon streams, for the echo check: the last seq published and
 * the first of the current stream (-1: not streaming, so no echo to expect). */
typedef struct rspd_stream_seq {
    int64_t last, start;
} rspd_stream_seq_t;

/* LIVE, or REFUSED (implausible: non-finite, outside the limits, no id) or
 * ALARM (another robot; or a setpoint echo ahead of the last setpoint sent,
 * or, once the stream has run for echo_window setpoints, more than
 * echo_window behind it), with the reason. */
int rspd_robot_guard_check(rspd_robot_guard_t *g, const rsp_model_t *model, const rsp_robot_state_t *m,
                           rspd_stream_seq_t stream, int64_t echo_window, char *reason, size_t n);
/* An operator's reset: robot_id becomes the robot followed, or with 0 the
 * next plausible state latches its robot (a named robot leaves no window
 * in which another source could be latched). */
void rspd_robot_guard_reset(rspd_robot_guard_t *g, int64_t robot_id);

#endif
