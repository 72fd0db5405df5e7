/* rspd's snapshot thread: renders the jobs the setpoint loop queues (at plan
 * start and at phase changes, per the request's policy) into PNGs in the log
 * dir with OSMesa (core/render/snapshot.h), off the real-time path. Each image
 * shows the configuration, the support polygon, the COM and ZMP ground
 * projections and the plan's foot paths over the next cycle; files are
 * written atomically and named snap_<request>_<count>_<phase>.png. */
#ifndef RSPD_SNAPSHOTS_H
#define RSPD_SNAPSHOTS_H

#include "rspd_exec.h"
#include "rspd_status.h"

typedef struct rspd_snapshots rspd_snapshots_t;

int rspd_snapshots_start(const rsp_model_t *model, rspd_exec_t *exec, rspd_slot_t *slots, rspd_status_store_t *status,
                         const char *dir, int width, int height, rspd_snapshots_t **out, rsp_err_t *err);
/* Render what is queued, then end the thread. */
void rspd_snapshots_stop(rspd_snapshots_t *s);
int64_t rspd_snapshots_written(const rspd_snapshots_t *s);

#endif
