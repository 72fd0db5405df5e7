/* rspd's snapshots: a thread that takes the jobs the setpoint loop queues
 * (at plan start and at phase changes, per the request's policy), computes
 * each picture's scene from the plan slot (configuration, support, COM and
 * ZMP ground projections, the plan's foot path over the next cycle) and
 * hands it to a renderer process, rspd-render (rspd_render_main.c), which
 * draws it with OSMesa (core/render/snapshot.h) into a PNG in the log dir,
 * written atomically and named snap_<request>_<count>_<phase>.png.
 *
 * The renderer is a child process found next to rspd's own executable, fed
 * over a socket pair (rspd_render_proto.h) with non-blocking sends: when it
 * is busy (socket full) or restarting, the snapshot is dropped and counted;
 * nothing in the setpoint path waits on it. When it dies, its unanswered
 * jobs count as failed, the exit is logged, and it is started again after a
 * backoff (rspd_child.h's policy); after RSPD_CHILD_MAX_RESTARTS exits in
 * a row (each within RSPD_CHILD_STABLE_S of its start), or a renderer that
 * cannot make its context, snapshots are disabled with the reason logged. */
#ifndef RSPD_SNAPSHOTS_H
#define RSPD_SNAPSHOTS_H

#include "rspd_exec.h"
#include "rspd_status.h"

#include <sys/types.h>

/* Jobs sent and not yet answered, at most (more are dropped). */
#define RSPD_RENDER_INFLIGHT 16
/* At shutdown, queued jobs get this long to finish before the renderer is
 * killed. */
#define RSPD_RENDER_DRAIN_MS 5000

typedef struct rspd_snapshots rspd_snapshots_t;

/* The thread and the first renderer process (its executable: rspd-render in
 * the directory of rspd's own). */
int rspd_snapshots_start(const rsp_model_t *model, rspd_exec_t *exec, rspd_slot_t *slots, rspd_status_store_t *status,
                         const char *dir, int width, int height, rspd_snapshots_t **out, rsp_err_t *err);
/* Send what is queued, let the renderer finish it (RSPD_RENDER_DRAIN_MS at
 * most), then end the thread and the renderer; the counters stay readable
 * until rspd_snapshots_destroy (which stops first if need be). */
void rspd_snapshots_stop(rspd_snapshots_t *s);
void rspd_snapshots_destroy(rspd_snapshots_t *s);
/* Counters (any thread; 0 for NULL): PNGs written; jobs dropped before the
 * renderer took them (renderer busy, restarting or disabled); jobs the
 * renderer failed or died with; renderers started again after an exit. */
int64_t rspd_snapshots_written(const rspd_snapshots_t *s);
int64_t rspd_snapshots_dropped(const rspd_snapshots_t *s);
int64_t rspd_snapshots_failed(const rspd_snapshots_t *s);
int64_t rspd_snapshots_restarts(const rspd_snapshots_t *s);
/* The renderer's PID, 0 while none runs. */
pid_t rspd_snapshots_renderer_pid(const rspd_snapshots_t *s);

#endif
