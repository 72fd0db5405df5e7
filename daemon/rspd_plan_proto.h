/* What rspd and its planner process (rspd-plan, rspd_plan_main.c) share
 * (docs/daemon.md "Processes"):
 *  - the staging slots, in one shared mapping rspd makes (memfd_create,
 *    ftruncate, mmap MAP_SHARED), passed to the child as RSPD_PLAN_SHM_FD:
 *    the FREE -> PENDING -> ACTIVE handshake and the RSPD_PLAN_* outcome
 *    are lock-free atomics, which work across processes (rspd takes a
 *    PENDING slot by making it ACTIVE, and gives it back FREE);
 *    the plans themselves are flat paths (rsp_flat_path.h), so nothing in
 *    the mapping points anywhere. Beside the slots: the stop generation the
 *    planner polls (bumped by rspd before it takes pending slots back) and
 *    the setpoint loop's state the planner asks about, mirrored by rspd;
 *  - an AF_UNIX SOCK_SEQPACKET pair, RSPD_PLAN_FD in the child, of
 *    fixed-size records, one per message (a message is whole or absent, no
 *    length is ever parsed): requests and cancels down, and up every status,
 *    refresh and log record the planner makes, its state (ready, busy, the
 *    last command taken) and each finished plan's slot.
 * rspd trusts nothing that comes up: every record is checked whole (size,
 * magic, type, ids it sent, slot index, finite numbers, terminated and
 * printable strings, a well-formed JSON fragment) before it is used, and a
 * bad one is counted and dropped (rspd_planproc_check). */
#ifndef RSPD_PLAN_PROTO_H
#define RSPD_PLAN_PROTO_H

#include "rspd_exec.h"
#include "rspd_request.h"
#include "rspd_status.h"

#include <stdatomic.h>
#include <stdint.h>

#define RSPD_PLAN_FD 3
#define RSPD_PLAN_SHM_FD 4
#define RSPD_PLAN_MAGIC 0x52535050u        /* "RSPP" */
#define RSPD_PLAN_SHM_MAGIC 0x4d48535050535255ull
#define RSPD_PLAN_REASON_LEN 256
#define RSPD_PLAN_EVENT_LEN 32
#define RSPD_PLAN_FIELDS_LEN 1024
/* The child sends its STATE at least this often, as a sign of life. */
#define RSPD_PLAN_STATE_MS 1000

/* Atomics shared between processes must be lock-free (address-free). */
_Static_assert(ATOMIC_INT_LOCK_FREE == 2 && ATOMIC_LLONG_LOCK_FREE == 2, "cross-process atomics need lock-free ints");

typedef struct rspd_plan_shared {
    uint64_t magic, bytes;          /* RSPD_PLAN_SHM_MAGIC, sizeof (rspd_plan_shared_t) */
    atomic_llong stop[2];           /* stop generation, stop id (rspd_planner_io_t.stop) */
    atomic_int holding, robot_alive; /* rspd_exec_holding, rspd_exec_robot_alive, as rspd last saw them */
    rspd_slot_t slots[RSPD_SLOTS];
} rspd_plan_shared_t;

/* Down: rspd -> rspd-plan. */
enum { RSPD_PLAN_CMD_REQUEST = 1, RSPD_PLAN_CMD_CANCEL = 2 };
typedef struct rspd_plan_cmd {
    uint32_t magic;
    int32_t type;
    int64_t seq;                    /* rspd's count of commands, > 0 */
    int64_t stop_id;                /* CANCEL: the stop request (0: shutdown) */
    rspd_request_t req;             /* REQUEST: validated by rspd */
} rspd_plan_cmd_t;

/* Up: rspd-plan -> rspd. */
enum {
    RSPD_PLAN_MSG_STATE = 1,        /* ready, busy, seq: the last command taken */
    RSPD_PLAN_MSG_REPORT = 2,       /* rspd_status_report(id, state, reason, info if has_info) */
    RSPD_PLAN_MSG_REFRESH = 3,      /* rspd_status_refresh(id, reason, info if has_info) */
    RSPD_PLAN_MSG_LOG = 4,          /* rspd_status_log(event, fields) */
    RSPD_PLAN_MSG_PLANNED = 5       /* the plan of request id is in slot (checked by rspd) */
};
typedef struct rspd_plan_msg {
    uint32_t magic;
    int32_t type;
    int64_t id;
    int64_t seq;
    int32_t state, has_info, ready, busy, slot, pad;
    rspd_status_info_t info;
    char reason[RSPD_PLAN_REASON_LEN];
    char event[RSPD_PLAN_EVENT_LEN];
    char fields[RSPD_PLAN_FIELDS_LEN];
} rspd_plan_msg_t;

#endif
