/* Validation of gait requests (rspd): every field of gait_request_t is
 * checked against its range and against the tables loaded; a bad request
 * gets a reason for its REJECTED status and never reaches the planner. */
#ifndef RSPD_REQUEST_H
#define RSPD_REQUEST_H

#include "rsp/rsp_ik.h"
#include "rsp/rsp_time_scaling.h"
#include "rsp_gait_request_t.h"
#include "rspd_tables.h"

#include <stddef.h>
#include <stdint.h>

typedef struct rspd_request {
    int64_t id;
    int gait;            /* RSP_GAIT_REQUEST_T_GAIT_* */
    int cycles;          /* >= 1, or 0 with distance */
    double distance;     /* m, or 0 with cycles */
    double vmax;         /* rad/s */
    double amax;         /* rad/s^2 (0 in the message: the daemon's configured limit) */
    double step_height;  /* m (0 in the message: 0.06) */
    double step_length;  /* m, NAN: the planner chooses */
    int family;          /* 1..8, 0: the gait's default */
    int polish;
    int crawl_cycle;     /* RSP_GAIT_REQUEST_T_CRAWL_CYCLE_* */
    int snapshots;       /* RSP_GAIT_REQUEST_T_SNAPSHOT_* */
    int64_t robot_id;    /* reset-robot: the robot named, 0: the next plausible one */
} rspd_request_t;

/* The request contract: its ranges are constants of gait_request_t
 * (lcmtypes/gait_request_t.lcm), which rsp-send quotes too. The acceleration limit is the robot's: the daemon's --amax, within
 * [RSPD_AMAX_MIN, RSPD_AMAX_MAX], is both the default of a request that
 * sends 0 and the bound of every request, since a plan timed for a larger
 * acceleration than the robot's would demand more torque than it has. */
#define RSPD_VMAX_MIN RSP_GAIT_REQUEST_T_VMAX_MIN
#define RSPD_VMAX_MAX RSP_GAIT_REQUEST_T_VMAX_MAX
#define RSPD_AMAX_DEFAULT RSP_AMAX_DEFAULT
#define RSPD_AMAX_MIN RSP_AMAX_MIN
#define RSPD_AMAX_MAX RSP_AMAX_MAX
#define RSPD_STEP_HEIGHT_DEFAULT RSP_GAIT_REQUEST_T_STEP_HEIGHT_DEFAULT
/* The gaits' default IK families (rsp_ik.h names them by the paper). */
#define RSPD_CRAWL_FAMILY RSP_IK_PAPER_8TH_FAMILY
#define RSPD_TWO_AT_A_TIME_FAMILY RSP_IK_PAPER_3RD_FAMILY

/* The robot's own limits (rspd --max-joint-speed, --max-joint-accel): they
 * bound every request, whatever it asks for. */
typedef struct rspd_limits {
    double vmax; /* rad/s */
    double amax; /* rad/s^2 */
} rspd_limits_t;

/* Decodes a gait_request_t from the bus: 0 with *m filled (release it with
 * rsp_gait_request_t_decode_cleanup), or -1 with *m zeroed and nothing held.
 * lcm-gen's decoder alone is not safe on hostile bytes: it trusts the sender
 * string's length field (negative: a copy to a failed malloc, a crash; no
 * NUL at the end: an unterminated string), and it keeps the string when a
 * later field is cut short, which its subscription stub then leaks. */
int rspd_request_decode(const void *buf, size_t len, rsp_gait_request_t *m);

/* 0 and *out filled, or -1 with the reason. */
int rspd_request_validate(const rsp_gait_request_t *m, const rspd_tables_t *t, const rspd_limits_t *limits,
                          rspd_request_t *out, char *reason, size_t n);
const char *rspd_gait_name(int gait); /* "crawl", "two-at-a-time", "auto", "stop", "?" */

#endif
