/* Where and how the setpoint loop stops a plan (rspd_exec.h): braking
 * profiles along the plan's own path, time-optimal from the plan's state at
 * a start t0 to rest at a later path point within the request's joint speed
 * and acceleration limits and the balance rows (rsp_timed_path_stop, after
 * the time scaling's stop solve), each checked at 1 ms as the loop plays it.
 *  - two-at-a-time: one stop per four-foot window of the plan (a foot is
 *    down between two samples of the timed path only if it is down at both),
 *    at rest past the window's middle (away from the foot changes, where the
 *    sampled stance flips), all feet down; it leaves the plan as late as it
 *    can (t0 on a 1 ms grid, found by bisection: a stop reachable from t0 is
 *    reachable from any earlier start), earlier in steps when the check
 *    fails. A window without such a stop is left out: a stop waits for the
 *    next, or for the plan's end (at rest, all feet down).
 *  - crawl: statically stable at every instant, so a stop may rest anywhere:
 *    stops leave the cycle every RSPD_CRAWL_STOP_SPACING s of cycle time
 *    where it moves (its cycle is timed rest to rest: the cycle's end is a
 *    stop of its own, rspd_exec.c) and rest within the same cycle. Every
 *    cycle is the same motion shifted in x, so one cycle's stops serve all.
 * A stop is kept as the plan time at every RSPD_STOP_DT of its own time
 * (rspd_stop_plan_time interpolates linearly between). The check runs on
 * exactly that function, from just before t0 (the plan on its own clock) to
 * rest: joint limits, speed <= vmax, acceleration <= amax, the true ZMP at
 * least RSPD_STOP_ZMP_MARGIN inside the support, normal force and friction. */
#ifndef RSPD_STOPS_H
#define RSPD_STOPS_H

#include "rsp/rsp_timed_path.h"

#define RSPD_STOP_ZMP_MARGIN 0.005 /* m: what the 1 ms check keeps, for the setpoints' own sampling */
#define RSPD_STOP_DT 1e-3          /* s: a stop's plan times are kept at this step of its own time */
#define RSPD_MAX_STOPS 4096        /* per plan (two-at-a-time: 2 windows a cycle, 142 cycles in a slot) */
#define RSPD_STOP_POOL (1 << 18)   /* plan-time samples per plan, all stops (2 MB): 0.9 s each for 284 windows */
#define RSPD_CRAWL_STOP_SPACING 0.2 /* s of cycle time between the crawl's stop starts */

/* Plan time at tau s into a stop kept as len plan times (tau < 0: before
 * it, on the plan's own clock; past its end: at rest). */
static inline double rspd_stop_plan_time(const double *tab, int len, double tau)
{
    if (tau <= 0.0)
        return tab[0] + tau;
    const double k = tau / RSPD_STOP_DT;
    if (k >= (double)(len - 1))
        return tab[len - 1];
    const int i = (int)k;
    return tab[i] + (k - i) * (tab[i + 1] - tab[i]);
}

/* A plan's stops: start t0 (plan time; the crawl's: cycle time) ascending,
 * each with len plan times from off in plan[] (cycle times for the crawl). */
typedef struct rspd_stops {
    int n;
    double t0[RSPD_MAX_STOPS];
    int off[RSPD_MAX_STOPS], len[RSPD_MAX_STOPS];
    double plan[RSPD_STOP_POOL];
} rspd_stops_t;

/* Stop k of st lies within its arrays (off, len in range of the pool): the
 * setpoint loop asks before it follows one, since the slots are written by
 * another process (rspd_planproc.h). */
static inline int rspd_stop_in_bounds(const rspd_stops_t *st, int k)
{
    return k >= 0 && k < RSPD_MAX_STOPS && st->off[k] >= 0 && st->len[k] >= 1 &&
           st->len[k] <= RSPD_STOP_POOL - st->off[k];
}

typedef struct rspd_stops_report {
    int windows;       /* four-foot windows (crawl: stop starts tried) */
    int verified;      /* stops kept */
    int solves, checks; /* braking solves and 1 ms checks run */
    double brake_min, brake_max; /* s, the kept stops' durations */
    double lead_max;   /* s, the longest run from a stop's t0 to its rest (plan time) */
    double peak_accel; /* rad/s^2, the largest joint acceleration of a kept stop */
    int pool_full;     /* stops were left out for want of room */
    double seconds;    /* wall time */
    char last_reason[160]; /* why the last stop left out failed */
} rspd_stops_report_t;

/* The time scaling and grid the searches solve in (one per planner). */
typedef struct rspd_stop_finder rspd_stop_finder_t;
int rspd_stop_finder_create(const rsp_model_t *model, rspd_stop_finder_t **out, rsp_err_t *err);
void rspd_stop_finder_destroy(rspd_stop_finder_t *f);

/* The stops of a solved timed path at the limits L (v_max, a_max, balance,
 * margins: the plan's own): periodic 0 for a rest-to-rest plan (the
 * two-at-a-time's windows), 1 for a crawl cycle. Returns 0 (out->n may be
 * 0), or a negative code with err (a solve or check that could not run). */
int rspd_stops_find(rspd_stop_finder_t *f, const rsp_timed_path_t *tp, int periodic, const rsp_ts_limits_t *L,
                    rspd_stops_t *out, rspd_stops_report_t *rep, rsp_err_t *err);
/* src's stops into dst (only the part in use is copied). */
void rspd_stops_copy(rspd_stops_t *dst, const rspd_stops_t *src);

#endif
