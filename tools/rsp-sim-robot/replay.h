/* A trajectory CSV of the gait tools (trajectory_csv.h: t, body x y z yaw,
 * 28 joints) read back strictly for rsp-sim-robot --replay. */
#ifndef RSP_SIM_ROBOT_REPLAY_H
#define RSP_SIM_ROBOT_REPLAY_H

#include "rsp/rsp_error.h"
#include "rsp/rsp_model.h"

#define REPLAY_COLUMNS (5 + RSP_NUM_JOINTS)

typedef struct replay {
    int n;                          /* rows */
    double (*row)[REPLAY_COLUMNS];  /* t, body[4], q[28] */
} replay_t;

/* Reads FILE: the header line must name the 33 columns in order, every row
 * must hold 33 finite numbers, t must start at 0 and increase strictly, and
 * there must be at least 3 rows. RSP_EFORMAT with the line and column of the
 * first fault, RSP_EIO when the file cannot be read. */
int replay_load(const char *path, replay_t *out, rsp_err_t *err);
void replay_free(replay_t *r);
/* The commanded joints and joint rates at time t (linear between rows, rates
 * of the row interval; held at the last row, rates 0, after the end). */
void replay_sample(const replay_t *r, double t, int *cursor, double q[RSP_NUM_JOINTS], double qd[RSP_NUM_JOINTS]);

#endif
