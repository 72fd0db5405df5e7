/* Validation of gait requests (rspd): every field of gait_request_t is
 * checked against its range and against the tables loaded; a bad request
 * gets a reason for its REJECTED status and never reaches the planner. */
#ifndef RSPD_REQUEST_H
#define RSPD_REQUEST_H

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
    double step_height;  /* m (0 in the message: 0.06) */
    double step_length;  /* m, NAN: the planner chooses */
    int family;          /* 1..8, 0: the gait's default */
    int polish;
    int snapshots;       /* RSP_GAIT_REQUEST_T_SNAPSHOT_* */
} rspd_request_t;

#define RSPD_VMAX_MIN 0.05
#define RSPD_VMAX_MAX 20.0

/* 0 and *out filled, or -1 with the reason. */
int rspd_request_validate(const rsp_gait_request_t *m, const rspd_tables_t *t, rspd_request_t *out, char *reason,
                          size_t n);
const char *rspd_gait_name(int gait); /* "crawl", "two-at-a-time", "auto", "stop", "?" */

#endif
