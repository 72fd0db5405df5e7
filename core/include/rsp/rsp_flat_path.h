/* A timed path (rsp_timed_path.h) in flat form: the samples, the spline's
 * second derivatives and the time scaling's profile copied into memory the
 * caller provides, with no pointer inside, so that another process can map
 * and sample it (rspd's plan slots live in shared memory, written by its
 * planner process rspd-plan and sampled by its setpoint loop; docs/daemon.md).
 *
 * Sampling a flat path gives exactly what rsp_timed_path_sample (and
 * rsp_crawl_plan_sample, rsp_zmp_plan_sample) give: all of them evaluate
 * through one function over the same arrays. The layout of the memory is
 * fixed by the capacities written at init, not by anything the path's
 * counts say, and every read is bounded by the byte size the reader passes:
 * a flat path scribbled over by a failing writer samples to an error or to
 * wrong but finite values, never outside its memory. Output that is not
 * finite is an error (RSP_EINVAL).
 *
 * Layout (8-byte aligned, capacities cap samples and gcap profile points):
 * the header, then c[cap][32] (body x, y, z, yaw and the 28 joints), m[cap][32]
 * (spline second derivatives), s[cap], stance[cap], phase[cap], and the
 * profile's s, x = s'^2, u = s'', t [gcap] each. */
#ifndef RSP_FLAT_PATH_H
#define RSP_FLAT_PATH_H

#include "rsp/rsp_crawl.h"
#include "rsp/rsp_timed_path.h"
#include "rsp/rsp_zmp_gait.h"

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Bytes of a flat path with room for cap samples and gcap profile points
 * (0 if either is out of 2..4194304); the macro for static storage. */
size_t rsp_flat_path_bytes(int cap, int gcap);
#define RSP_FLAT_PATH_BYTES(cap, gcap)                                                                           \
    (88u + (size_t)(cap) * (2u * 32u * 8u + 8u) + 2u * (((size_t)(cap) * 4u + 7u) & ~(size_t)7u) +               \
     (size_t)(gcap) * 32u)

/* Lay out an empty flat path in mem (bytes long, 8-byte aligned, at least
 * rsp_flat_path_bytes(cap, gcap)). Returns 0 or RSP_EINVAL. */
int rsp_flat_path_init(void *mem, size_t bytes, int cap, int gcap, rsp_err_t *err);

/* Copy a solved timed path into the flat path at mem (sampled as
 * rsp_timed_path_sample samples it). Returns 0, RSP_EINVAL (not solved, not
 * a flat path), RSP_ERANGE (more samples or profile points than its
 * capacities). */
int rsp_timed_path_flatten(const rsp_timed_path_t *p, void *mem, size_t bytes, rsp_err_t *err);
/* The same for a feasible crawl cycle (sampled as rsp_crawl_plan_sample:
 * periodic, the body advancing by the step length per cycle, t >= 0) and a
 * built, timed two-at-a-time plan (as rsp_zmp_plan_sample: t in [0, T]). */
int rsp_crawl_plan_flatten(const rsp_crawl_plan_t *p, void *mem, size_t bytes, rsp_err_t *err);
int rsp_zmp_plan_flatten(const rsp_zmp_plan_t *p, void *mem, size_t bytes, rsp_err_t *err);

/* The flat path at time t, as the sampler of what was flattened: body and q
 * may not be NULL, stance and phase may. Beyond its duration a path gives
 * its last configuration (a crawl's time wraps by its cycles; a caller
 * clamps a two-at-a-time plan to its duration, rspd_slot_sample). Returns
 * 0, or RSP_EINVAL (empty, cleared or malformed memory, t outside what the
 * source accepts, or a value that is not finite). No allocation, no lock,
 * bounded work (two binary searches). It reads the memory as it is: a
 * writer racing it can make the result wrong, never an access outside
 * bytes; memory someone else may still write is copied, then checked,
 * before it is trusted (rspd_planproc.c). */
int rsp_flat_path_sample(const void *mem, size_t bytes, double t, double body[4], double q[RSP_NUM_JOINTS],
                         unsigned *stance, int *phase);

/* Duration of the flattened path (one cycle for a crawl), NAN if empty. */
double rsp_flat_path_duration(const void *mem, size_t bytes);
/* The crawl's cycle time and step length (NAN for other paths). */
double rsp_flat_path_cycle_time(const void *mem, size_t bytes);

/* A full check of a flat path read from memory someone else wrote: layout
 * and counts within the capacities, every number finite, the path
 * parameters and times non-decreasing, s'^2 >= 0, the profile running from
 * 0 to the duration within the path, the duration (1 ms to a day), cycle,
 * step and advance (within 100 m) in range, stance masks of four feet and
 * phases in range. Returns 0 or RSP_EFORMAT naming the first fault.
 * O(samples). */
int rsp_flat_path_check(const void *mem, size_t bytes, rsp_err_t *err);

/* Mark the flat path empty (it samples to RSP_EINVAL until the next
 * flatten). */
void rsp_flat_path_clear(void *mem, size_t bytes);

#ifdef __cplusplus
}
#endif
#endif
