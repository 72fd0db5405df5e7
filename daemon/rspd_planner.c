/* The planning thread (rspd_planner.h). */
#include "rspd_planner.h"
#include "rsp/rsp_clock.h"
#include "rspd_memory.h"

#include "rspd_shape_cache.h"
#include "rspd_log.h"
#include "rspd_stops.h"

#include "rsp/rsp_ik.h"
#include "rsp/rsp_zmp_optimal.h"
#include "rsp/rsp_zmp_reference.h"
#include "rsp_gait_request_t.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* Samples per plan: 150 s of nominal path at 5 ms (at 1.3 rad/s, 142
 * cycles, 44 m); a longer walk is several requests. The planner builds in
 * its own heap, samples and timing grid (a point per timed sample,
 * zmp_gait.c), about 1.5 MB per 1000 samples (scripts/memory-daemon.sh),
 * and copies the timed plan into the slot's flat path (rspd_exec.h sizes it
 * for these capacities). */
#define ZMP_CAPACITY RSPD_ZMP_CAPACITY
#define SEARCH_CAPACITY 40000 /* a search candidate: 3 cycles of at most 2 x 3 s x 2.5 (rsp_zmp_optimal.h
                                 bounds) and the standing start and stop, under 10000 samples */
/* Dense samples of one crawl cycle: set by the path's geometry, not by its
 * timing (under 5000 with the default tables). */
#define CRAWL_CAPACITY RSPD_CRAWL_CAPACITY

struct rspd_planner {
    const rsp_model_t *model;
    const rspd_tables_t *tables;
    rspd_slot_t *slots;
    rspd_planner_io_t io;             /* statuses, the log and the setpoint loop's state */
    /* plans are built here, one request at a time, then flattened into the
     * request's slot: a slot's plan needs nothing of them afterwards */
    rsp_crawl_planner_t *crawl_planner;
    rsp_zmp_plan_t *zmp_plan;
    double budget;
    rspd_limits_t limits;             /* the robot's (rspd_config.h) */
    pthread_t th;
    int started;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    int quit, has_req, busy;
    atomic_llong own_stop[2];         /* stop generation and stop id, unless the caller shares its own */
    atomic_llong *stop_gen, *stop_by; /* bumped by every stop (rspd_planner_io_t) */
    rspd_request_t req;
    atomic_int ready;
    rsp_zmp_plan_t *scratch;          /* shape search candidates */
    rspd_stop_finder_t *stops;        /* the braking stops' solves */
    rspd_stops_t *trot_stops;         /* a two-at-a-time plan's stops until it is committed (auto keeps the
                                         crawl's in the slot if it fails) */
    rspd_shape_cache_t shapes;        /* searches done, by limits and step */
    rspd_shape_cache_t crawl_lengths; /* the crawl's step-length scans, by limits, step height and family */
    int fault;                        /* the last plan failed by a planner fault, not the request */
    atomic_int quitting;              /* set by rspd_planner_destroy: long solves end early */
    long long plan_gen;               /* stop_gen when the current request's planning began */
};

/* One request being planned. A staged slot is with the setpoint thread:
 * the robot moves to the plan's start while the plan is finished. */
typedef struct job {
    const rspd_request_t *r;
    rspd_slot_t *s;
    int slot;
    long long gen;   /* stop generation at its start */
    int may_stage;   /* 0: the slot goes out only with the whole plan (auto) */
    int staged;
} job_t;

static void st_report(rspd_planner_t *p, int64_t id, int state, const char *reason, const rspd_status_info_t *info)
{
    p->io.report(p->io.ctx, id, state, reason, info);
}

static int st_refresh(rspd_planner_t *p, int64_t id, const char *reason, const rspd_status_info_t *info)
{
    return p->io.refresh(p->io.ctx, id, reason, info);
}

static void st_log(rspd_planner_t *p, const char *event, const char *fields) { p->io.log(p->io.ctx, event, fields); }

/* The in-process io (rspd_planner_io_direct). */
static void direct_report(void *ctx, int64_t id, int state, const char *reason, const rspd_status_info_t *info)
{
    rspd_status_report(((rspd_planner_direct_t *)ctx)->status, id, state, reason, info);
}

static int direct_refresh(void *ctx, int64_t id, const char *reason, const rspd_status_info_t *info)
{
    return rspd_status_refresh(((rspd_planner_direct_t *)ctx)->status, id, reason, info);
}

static void direct_log(void *ctx, const char *event, const char *fields)
{
    rspd_status_log(((rspd_planner_direct_t *)ctx)->status, event, fields);
}

static int direct_holding(void *ctx) { return rspd_exec_holding(((rspd_planner_direct_t *)ctx)->exec); }
static int direct_alive(void *ctx) { return rspd_exec_robot_alive(((rspd_planner_direct_t *)ctx)->exec); }

void rspd_planner_io_direct(rspd_planner_io_t *io, rspd_planner_direct_t *d)
{
    memset(io, 0, sizeof *io);
    io->ctx = d;
    io->report = direct_report;
    io->refresh = direct_refresh;
    io->log = direct_log;
    io->holding = direct_holding;
    io->robot_alive = direct_alive;
}

/* Polled by the polish between Ipopt iterations: the daemon is shutting
 * down, or a stop came in while planning (the plan would be aborted anyway). */
static int planner_cancelled(void *ctx)
{
    rspd_planner_t *p = ctx;
    return atomic_load(&p->quitting) || atomic_load(p->stop_gen) != p->plan_gen;
}

/* Error codes that mean the planner could not finish (a table that breaks
 * its own checks, a method that did not converge, no memory or I/O): the
 * request is ABORTED. Any other failure is the request's (no feasible
 * gait at its limits, a step length outside the table): REJECTED. */
static int planner_fault(int code)
{
    return code == RSP_EFORMAT || code == RSP_ENOCONVERGE || code == RSP_ENOMEM || code == RSP_EIO;
}

/* Why a request was stopped: by a stop request, or (stop id 0, which no
 * request has) by the daemon's shutdown. */
static void stop_reason(char *out, size_t n, long long stop_id, const char *when)
{
    if (stop_id == 0)
        snprintf(out, n, "the daemon is shutting down (%s)", when);
    else
        snprintf(out, n, "stopped by request %lld %s", stop_id, when);
}

static void sleep_ms(int ms)
{
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

static void zmp_params(const rspd_request_t *r, int family, rsp_zmp_gait_params_t *P)
{
    rsp_zmp_gait_params_default(P);
    P->legs.family = family;
    P->legs.v_max = r->vmax;
    P->legs.a_max = r->amax;
    P->legs.step_height = r->step_height;
    P->timing.step_height = P->legs.step_height;
}

/* A slot to build into: a free one, or the pending one taken back (its
 * request is superseded). Waits for snapshot readers; bounded (10 s). */
static int claim_slot(rspd_planner_t *p, int64_t for_id)
{
    for (int tries = 0; tries < 10000; tries++) {
        for (int i = 0; i < RSPD_SLOTS; i++)
            if (atomic_load(&p->slots[i].state) == RSPD_SLOT_FREE && atomic_load(&p->slots[i].readers) == 0)
                return i;
        for (int i = 0; i < RSPD_SLOTS; i++) {
            int expect = RSPD_SLOT_PENDING;
            if (atomic_compare_exchange_strong(&p->slots[i].state, &expect, RSPD_SLOT_FREE)) {
                char why[96];
                snprintf(why, sizeof why, "superseded by request %lld before it started", (long long)for_id);
                st_report(p, p->slots[i].request_id, RSP_PLAN_STATUS_T_STATE_ABORTED, why, NULL);
            }
        }
        sleep_ms(1);
    }
    return -1;
}

static int cycles_for(const rspd_request_t *r, double L)
{
    if (r->cycles > 0)
        return r->cycles;
    const double c = ceil(r->distance / L - 1e-9);
    return c < 1.0 ? 1 : (c > 10000.0 ? 10000 : (int)c);
}

#define STAGED_NOTE "moving to the start while the plan is finished"

/* Hand the slot to the setpoint thread with the plan's first configuration
 * (rspd_exec.h). Returns 0, or -1 with why when a stop came meanwhile. */
static int stage(rspd_planner_t *p, job_t *j, int gait, const double q[RSP_NUM_JOINTS], const double body[4],
                 int plan, const char *reason, const rspd_status_info_t *info, char *why, size_t n)
{
    rspd_slot_t *s = j->s;
    s->gait = gait;
    memcpy(s->q_start, q, sizeof s->q_start);
    memcpy(s->body_start, body, sizeof s->body_start);
    atomic_store(&s->plan, plan);
    /* the status goes out before the slot can start */
    st_report(p, j->r->id, RSP_PLAN_STATUS_T_STATE_PLANNING, reason, info);
    /* a stop either comes before (seen here) or finds the slot PENDING
     * (rspd_planner_cancel bumps stop_gen under the same lock) */
    pthread_mutex_lock(&p->mu);
    int stopped = atomic_load(p->stop_gen) != j->gen;
    if (!stopped) {
        atomic_store(&s->state, RSPD_SLOT_PENDING);
        /* a stop generation shared with rspd (rspd_planproc.c) is bumped
         * outside this lock, before rspd takes pending slots back: seen
         * here, or the slot was PENDING for rspd to take (or the setpoint
         * loop took it first and serves the stop itself) */
        int expect = RSPD_SLOT_PENDING;
        if (atomic_load(p->stop_gen) != j->gen &&
            (atomic_compare_exchange_strong(&s->state, &expect, RSPD_SLOT_FREE) || expect == RSPD_SLOT_FREE))
            stopped = 1;
    }
    pthread_mutex_unlock(&p->mu);
    if (stopped) {
        stop_reason(why, n, atomic_load(p->stop_by), "while planning");
        return -1;
    }
    j->staged = plan == RSPD_PLAN_FINISHING;
    return 0;
}

/* The crawl's parameters on table vi at the given limits, in the cycle
 * crawl_cycle (RSP_GAIT_REQUEST_T_CRAWL_CYCLE_*). */
static void crawl_setup(rspd_planner_t *p, const rsp_vi_table_t *vi, int polish, int crawl_cycle, double vmax,
                        double amax, double step_length, rsp_crawl_params_t *base, rsp_crawl_request_t *rq)
{
    rsp_crawl_params_default(base);
    base->swing.family = rsp_vi_table_family(vi);
    base->swing.step_height = rsp_vi_table_step_height(vi);
    base->swing.ground_z = rsp_vi_table_ground_z(vi);
    rsp_crawl_request_default(rq);
    rq->method = polish ? RSP_CRAWL_VI_POLISH : RSP_CRAWL_VI;
    rq->v_max = vmax;
    rq->a_max = amax;
    rq->step_length = step_length;
    rq->cycle = crawl_cycle == RSP_GAIT_REQUEST_T_CRAWL_CYCLE_PAPER ? RSP_CRAWL_CYCLE_PAPER : RSP_CRAWL_CYCLE_MOVING;
    rq->polish.max_cpu_time = p->budget;
    rq->polish.cancel = planner_cancelled;
    rq->polish.cancel_ctx = p;
}

/* The braking stops of the plan in slot s (rspd_stops.h), logged. Returns
 * 0, or -1 with why (a solve or check that could not run). */
static int find_stops(rspd_planner_t *p, const rspd_request_t *r, const rsp_timed_path_t *tp, int periodic,
                      rsp_ts_limits_t *L, rspd_stops_t *out, const char *gait, char *why, size_t n)
{
    L->zmp_check_margin = RSPD_STOP_ZMP_MARGIN;
    L->clearance = NAN; /* the path is the plan's, checked with it */
    rspd_stops_report_t sr;
    rsp_err_t err;
    if (rspd_stops_find(p->stops, tp, periodic, L, out, &sr, &err)) {
        p->fault = planner_fault(err.code);
        snprintf(why, n, "%s stops: %.200s", gait, err.message);
        return -1;
    }
    char reason[200];
    if (rspd_log_quote(sr.verified == sr.windows ? "" : sr.last_reason, reason, sizeof reason) < 0)
        reason[0] = '\0';
    char f[600];
    snprintf(f, sizeof f,
             "\"request_id\": %lld, \"gait\": \"%s\", \"windows\": %d, \"stops\": %d, \"solves\": %d, "
             "\"checks\": %d, \"brake_min\": %.3f, \"brake_max\": %.3f, \"lead_max\": %.3f, \"peak_accel\": %.4g, "
             "\"amax\": %.9g, \"pool_full\": %s, \"seconds\": %.4f, \"last_reason\": %s",
             (long long)r->id, gait, sr.windows, sr.verified, sr.solves, sr.checks, sr.brake_min, sr.brake_max,
             sr.lead_max, sr.peak_accel, r->amax, sr.pool_full ? "true" : "false", sr.seconds, reason);
    st_log(p, "stops", f);
    return 0;
}

/* Crawl into slot s. Returns 0, or -1 with the reason. */
static int plan_crawl(rspd_planner_t *p, job_t *j, const rspd_request_t *r, rspd_slot_t *s, rspd_status_info_t *info,
                      char *why, size_t n)
{
    const int family = r->family ? r->family : RSPD_CRAWL_FAMILY;
    const rsp_vi_table_t *vi = rspd_tables_vi(p->tables, family, r->step_height);
    if (!vi) {
        snprintf(why, n, "no crawl VI table for family %d at step height %.3f m", family, r->step_height);
        return -1;
    }
    rsp_crawl_params_t base;
    rsp_crawl_request_t rq;
    crawl_setup(p, vi, r->polish, r->crawl_cycle, r->vmax, r->amax, r->step_length, &base, &rq);
    /* A free step length: the scan's choice at these limits, if made before
     * (the same plan results, the scan being deterministic). */
    const rspd_shape_key_t key = {r->vmax, r->amax, r->step_height, NAN, family, r->crawl_cycle};
    const rsp_zmp_optimal_result_t *known = isnan(r->step_length) ? rspd_shape_cache_find(&p->crawl_lengths, &key)
                                                                   : NULL;
    if (known)
        rq.step_length = known->step_length;
    rsp_err_t err;
    if (j->may_stage) {
        /* the start (and a free step length) first: the robot moves there
         * while the cycle is checked at 1 ms and polished */
        double L0, q0[RSP_NUM_JOINTS], b0[4];
        if (rsp_crawl_planner_start(p->crawl_planner, vi, &base, &rq, &L0, q0, b0, &err)) {
            p->fault = planner_fault(err.code);
            snprintf(why, n, "%s: %.200s", p->fault ? "crawl planner stopped" : "no crawl plan", err.message);
            return -1;
        }
        rq.step_length = L0;
        if (stage(p, j, RSP_GAIT_REQUEST_T_GAIT_CRAWL, q0, b0, RSPD_PLAN_FINISHING, STAGED_NOTE, NULL, why, n))
            return -1;
    }
    rsp_crawl_result_t res;
    if (rsp_crawl_planner_run(p->crawl_planner, vi, &base, &rq, &res, &err)) {
        p->fault = planner_fault(err.code);
        snprintf(why, n, "%s: %.200s", p->fault ? "crawl planner stopped" : "no crawl plan", err.message);
        return -1;
    }
    if (isnan(r->step_length)) {
        char f[200];
        snprintf(f, sizeof f, "\"vmax\": %.9g, \"amax\": %.9g, \"step_height\": %.9g, \"family\": %d, "
                              "\"step_length\": %.9g, \"cached\": %s",
                 r->vmax, r->amax, r->step_height, family, res.report.step_length, known ? "true" : "false");
        st_log(p, "crawl_length", f);
        if (!known) {
            rsp_zmp_optimal_result_t chosen;
            memset(&chosen, 0, sizeof chosen);
            chosen.found = 1;
            chosen.step_length = res.report.step_length;
            chosen.speed_mps = res.report.speed_mps;
            rspd_shape_cache_put(&p->crawl_lengths, &key, &chosen);
        }
    }
    const rsp_crawl_report_t *c = &res.report;
    if (!j->staged)
        s->gait = RSP_GAIT_REQUEST_T_GAIT_CRAWL;
    if (rsp_crawl_plan_flatten(rsp_crawl_planner_plan(p->crawl_planner), s->path, sizeof s->path, &err)) {
        p->fault = 1;
        snprintf(why, n, "crawl plan: %.200s", err.message);
        return -1;
    }
    s->n_zmp = 0;
    const int cycles = cycles_for(r, c->stride); /* the body's advance per cycle, not the swing's span */
    s->duration = cycles * c->cycle_time;
    s->cycle = c->cycle_time;
    rsp_ts_limits_t L; /* the cycle's own, at the request's limits (crawl_gait.c, cycle_limits) */
    rsp_ts_limits_default(&L);
    L.v_max = r->vmax;
    L.a_max = r->amax;
    L.balance = base.balance;
    L.zmp_margin = c->zmp_margin; /* the moving cycle's is wider than base's */
    L.mu = base.mu;
    if (find_stops(p, r, rsp_crawl_plan_timed_path(rsp_crawl_planner_plan(p->crawl_planner)), 1, &L,
                   &s->stops, "crawl", why, n))
        return -1;
    memset(info, 0, sizeof *info);
    info->gait = RSP_GAIT_REQUEST_T_GAIT_CRAWL;
    info->speed_mps = c->speed_mps;
    info->step_length = c->step_length;
    info->stride = c->stride;
    info->cycles = cycles;
    info->duration = s->duration;
    info->polished = r->polish && res.polish.polished;
    info->peak_joint_speed = c->peak_speed; /* the timed cycle's, at the 1 ms check */
    info->amax = r->amax;
    info->limit_use = c->limit_use;
    info->n_phases = 8;
    for (int k = 0; k < 4; k++) { /* each swing is timed on its own path: their times differ */
        info->phases[2 * k] = c->t_shift[k];
        info->phases[2 * k + 1] = c->t_swing_leg[k];
    }
    return 0;
}

/* The fastest two-at-a-time shape for r's limits, step height and step
 * length: cached; else, for a free step length, from the shape table at
 * the grid point at or below the limits (rsp_zmp_shape_table.h); else
 * searched on the scratch plan (warm started from the nearest cached shape,
 * when there is one). Table and search results are cached. 0 with *res
 * (res->found: a shape exists) and *searched set, or -1 with why. */
static int trot_shape(rspd_planner_t *p, const rspd_request_t *r, rsp_zmp_optimal_result_t *res, int *searched,
                      int *tabled, char *why, size_t n)
{
    *tabled = 0;
    const rspd_shape_key_t k = {r->vmax, r->amax, r->step_height, r->step_length, 0, 0};
    const rsp_zmp_optimal_result_t *hit = rspd_shape_cache_find(&p->shapes, &k);
    *searched = 0;
    if (hit) {
        *res = *hit;
        return 0;
    }
    const rsp_zmp_shape_table_t *tab = rspd_tables_shapes(p->tables, RSPD_TWO_AT_A_TIME_FAMILY, r->step_height);
    char f[400];
    if (tab && isnan(r->step_length)) {
        rsp_zmp_gait_params_t Q;
        zmp_params(r, RSPD_TWO_AT_A_TIME_FAMILY, &Q);
        double gv = NAN, ga = NAN;
        rsp_err_t e;
        rsp_err_clear(&e);
        const int trc = rsp_zmp_shape_table_lookup(tab, &Q, res, &gv, &ga, &e);
        snprintf(f, sizeof f,
                 "\"vmax\": %.9g, \"amax\": %.9g, \"step_height\": %.9g, \"used\": %s, \"grid_vmax\": %.9g, "
                 "\"grid_amax\": %.9g, \"tabulated_speed_mps\": %.9g",
                 r->vmax, r->amax, r->step_height, !trc && res->found ? "true" : "false", trc ? 0.0 : gv,
                 trc ? 0.0 : ga, !trc && res->found ? res->speed_mps : 0.0);
        st_log(p, "shape_table", f);
        if (!trc && res->found) {
            rspd_shape_cache_put(&p->shapes, &k, res);
            *tabled = 1;
            return 0;
        }
    }
    *searched = 1;
    const rspd_shape_entry_t *warm = rspd_shape_cache_nearest(&p->shapes, &k);
    char warm_vmax[32] = "null";
    if (warm)
        snprintf(warm_vmax, sizeof warm_vmax, "%.9g", warm->key.vmax);
    rsp_zmp_optimal_params_t o;
    rspd_shape_search_params(&k, warm, &o);
    rsp_zmp_gait_params_t P;
    zmp_params(r, RSPD_TWO_AT_A_TIME_FAMILY, &P);
    rsp_err_t err;
    if (rsp_zmp_optimal_search(p->scratch, &P, &o, res, &err)) {
        p->fault = planner_fault(err.code);
        snprintf(why, n, "two-at-a-time shape search failed: %.200s", err.message);
        return -1;
    }
    rspd_shape_cache_put(&p->shapes, &k, res);
    snprintf(f, sizeof f,
             "\"vmax\": %.9g, \"amax\": %.9g, \"step_height\": %.9g, \"step_length_given\": %s, \"warm_from_vmax\": "
             "%s, \"evaluations\": %d, \"seconds\": %.4f, \"found\": %s, \"speed_mps\": %.9g, \"shape\": "
             "[%.9g, %.9g, %.9g, %.9g]",
             r->vmax, r->amax, r->step_height, isnan(r->step_length) ? "false" : "true", warm_vmax, res->evals, res->seconds, res->found ? "true" : "false", res->speed_mps,
             res->shape[0], res->shape[1], res->shape[2], res->shape[3]);
    st_log(p, "shape_search", f);
    return 0;
}

/* The built two-at-a-time plan into slot s, with its braking stops, and
 * the status info. Returns 0, or -1 with why. */
static int trot_commit(rspd_planner_t *p, const job_t *j, const rspd_request_t *r, const rsp_zmp_gait_params_t *P,
                       const rsp_zmp_gait_report_t *rep, rspd_slot_t *s, rspd_status_info_t *info, char *why, size_t n)
{
    /* braked within the limits the plan was timed at (zmp_gait_timed.c) */
    rsp_zmp_plan_t *zp = p->zmp_plan;
    rsp_ts_limits_t L;
    rsp_ts_limits_default(&L);
    L.v_max = P->legs.v_max;
    L.a_max = P->legs.a_max;
    L.zmp_margin = P->ts_zmp_margin;
    L.mu = P->mu;
    if (find_stops(p, r, rsp_zmp_plan_timed_path(zp), 0, &L, p->trot_stops, "two-at-a-time", why, n))
        return -1;
    /* the plan into the slot: its flat path, and the true ZMP for the
     * snapshots (the slot keeps its old plan until here: plan_auto) */
    rsp_err_t err;
    if (rsp_zmp_plan_flatten(zp, s->path, sizeof s->path, &err)) {
        p->fault = 1;
        snprintf(why, n, "two-at-a-time plan: %.200s", err.message);
        return -1;
    }
    rspd_stops_copy(&s->stops, p->trot_stops);
    rsp_zmp_dense_t dense;
    const int nd = rsp_zmp_plan_dense(zp, &dense);
    s->n_zmp = nd < RSPD_ZMP_CAPACITY ? nd : RSPD_ZMP_CAPACITY;
    /* the mean spacing: the dense samples' first two may share a time */
    s->zmp_dt = nd > 1 ? (dense.t[nd - 1] - dense.t[0]) / (nd - 1) : 0.0;
    if (s->n_zmp > 0)
        memcpy(s->zmp_true, dense.zmp_true, sizeof s->zmp_true[0] * (size_t)s->n_zmp);
    s->cycle = 0.0;
    if (!j->staged)
        s->gait = RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME;
    s->duration = rsp_zmp_plan_duration(zp);
    memset(info, 0, sizeof *info);
    info->gait = RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME;
    info->speed_mps = rep->speed_mps;
    info->step_length = rep->step_length;
    info->stride = rep->step_length; /* the body advances one step per cycle (both pairs swing once) */
    info->cycles = P->cycles;
    info->duration = s->duration;
    info->peak_joint_speed = rep->peak_joint_speed;
    info->amax = r->amax;
    info->limit_use = rep->limit_use;
    info->n_phases = 4;
    info->phases[0] = info->phases[2] = rep->phases.t_swing; /* as re-timed */
    info->phases[1] = info->phases[3] = rep->phases.t_transfer;
    return 0;
}

/* The two-at-a-time path's start as the plan build reports it (before its
 * timing): the slot is staged there. */
typedef struct trot_stage {
    rspd_planner_t *p;
    job_t *j;
    char *why;
    size_t n;
    int failed;
} trot_stage_t;

static int trot_path_ready(void *ctx, const double q0[RSP_NUM_JOINTS], const double body0[4])
{
    trot_stage_t *t = ctx;
    if (t->j->staged)
        return 0;
    t->failed = stage(t->p, t->j, RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME, q0, body0, RSPD_PLAN_FINISHING, STAGED_NOTE,
                      NULL, t->why, t->n) != 0;
    return t->failed ? RSP_EINVAL : 0;
}

/* Two-at-a-time into slot s: the (cached) fastest shape at the request's
 * limits, re-timed over the requested cycles and checked at 1 ms. */
static int plan_trot(rspd_planner_t *p, job_t *j, const rspd_request_t *r, rspd_slot_t *s, rspd_status_info_t *info,
                     char *note, size_t nn, char *why, size_t n)
{
    rsp_zmp_optimal_result_t res;
    int searched = 0;
    int tabled = 0;
    if (trot_shape(p, r, &res, &searched, &tabled, why, n))
        return -1;
    if (!res.found) {
        snprintf(why, n, "no feasible two-at-a-time gait at %.3f rad/s, %g rad/s^2, H %.3f m: %.160s", r->vmax, r->amax,
                 r->step_height, res.reason);
        return -1;
    }
    rsp_zmp_gait_params_t P;
    zmp_params(r, r->family ? r->family : RSPD_TWO_AT_A_TIME_FAMILY, &P);
    const rspd_shape_key_t k = {r->vmax, r->amax, r->step_height, r->step_length, 0, 0};
    rsp_zmp_optimal_params_t o;
    rspd_shape_search_params(&k, NULL, &o);
    rsp_zmp_optimal_apply(&res, &o, &P);
    P.cycles = cycles_for(r, res.step_length);
    rsp_zmp_phases_t ph;
    rsp_err_t err;
    if (rsp_zmp_timing_eval(&P.timing, P.step_length, &ph, &err)) {
        snprintf(why, n, "two-at-a-time timing: %.200s", err.message);
        return -1;
    }
    /* the nominal path fills the plan's samples; its re-timed version fewer */
    const double samples = (P.t_start + P.cycles * ph.cycle + P.t_stop) / P.preview.dt + 8.0;
    if (samples > ZMP_CAPACITY) {
        snprintf(why, n, "%d two-at-a-time cycles (L %.3f m) exceed the plan's capacity: at most %d cycles at these "
                 "limits", P.cycles, P.step_length,
                 (int)((ZMP_CAPACITY - 8.0 - (P.t_start + P.t_stop) / P.preview.dt) * P.preview.dt / ph.cycle));
        return -1;
    }
    /* a repeated request moves to its start at once; any other once its
     * path holds (its start depends on every cycle of the reference), its
     * timing, the 1 ms check and the stops being done behind the move */
    double q0[RSP_NUM_JOINTS], b0[4];
    if (j->may_stage && rspd_shape_cache_start(&p->shapes, &k, P.cycles, q0, b0) &&
        stage(p, j, RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME, q0, b0, RSPD_PLAN_FINISHING, STAGED_NOTE, NULL, why, n))
        return -1;
    rsp_zmp_gait_report_t rep;
    trot_stage_t ts = {p, j, why, n, 0};
    if (j->may_stage)
        rsp_zmp_plan_on_path(p->zmp_plan, trot_path_ready, &ts);
    const int built = rsp_zmp_plan_build(p->zmp_plan, &P, &rep, &err);
    rsp_zmp_plan_on_path(p->zmp_plan, NULL, NULL);
    if (ts.failed)
        return -1;
    if (built) {
        p->fault = planner_fault(err.code);
        snprintf(why, n, "two-at-a-time plan: %.200s", err.message);
        return -1;
    }
    if (!rep.feasible || !rep.within_limit || !rep.timed) {
        snprintf(why, n, "two-at-a-time at L = %.3f m: %.190s", P.step_length, rep.reason);
        return -1;
    }
    if (rsp_zmp_plan_sample(p->zmp_plan, 0.0, q0, b0, NULL, NULL)) {
        snprintf(why, n, "two-at-a-time plan: cannot be sampled at its start");
        return -1;
    }
    rspd_shape_cache_set_start(&p->shapes, &k, P.cycles, q0, b0);
    if (j->may_stage && !j->staged &&
        stage(p, j, RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME, q0, b0, RSPD_PLAN_FINISHING, STAGED_NOTE, NULL, why, n))
        return -1;
    if (trot_commit(p, j, r, &P, &rep, s, info, why, n))
        return -1;
    snprintf(note, nn, "planned; two-at-a-time shape %s (%d candidates, %.2f s), plan built in %.2f s, %d stops",
             searched ? "searched" : tabled ? "from the shape table" : "cached", res.evals,
             searched ? res.seconds : 0.0, rep.plan_seconds, s->stops.n);
    return 0;
}

/* Auto: the crawl planned, the two-at-a-time's speed from its (cached)
 * shape search; the faster one goes into slot s. */
static int plan_auto(rspd_planner_t *p, job_t *j, const rspd_request_t *r, rspd_slot_t *s,
                     rspd_status_info_t *info, char *note, size_t nn, char *why, size_t n)
{
    rspd_request_t c = *r;
    c.gait = RSP_GAIT_REQUEST_T_GAIT_CRAWL;
    j->may_stage = 0; /* the faster gait is known only at the end */
    int rc = plan_crawl(p, j, &c, s, info, why, n);
    const double crawl_mps = rc ? 0.0 : info->speed_mps;
    rsp_zmp_optimal_result_t res;
    int searched;
    char twhy[256] = "";
    int tabled;
    const double trot_mps =
        !trot_shape(p, r, &res, &searched, &tabled, twhy, sizeof twhy) && res.found ? res.speed_mps : 0.0;
    char tnote[200] = "";
    if (trot_mps > crawl_mps) {
        rspd_request_t t = *r;
        t.gait = RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME;
        char tw[256];
        /* plan_trot touches the slot and info only once its plan holds, so
         * the crawl planned above stays ready if it fails */
        const int trc = plan_trot(p, j, &t, s, info, tnote, sizeof tnote, tw, sizeof tw);
        if (trc && !rc)
            snprintf(tnote, sizeof tnote, "the two-at-a-time plan failed, the crawl kept: %.150s", tw);
        else if (trc)
            snprintf(why, n, "%s", tw);
        rc = rc && trc;
    } else if (rc && twhy[0]) {
        snprintf(why + strlen(why), n - strlen(why), "; %s", twhy);
    }
    snprintf(note, nn, "auto: crawl %.2f ft/min, two-at-a-time %.2f ft/min at %.2f rad/s, %g rad/s^2%s%s",
             crawl_mps * RSP_FTMIN_PER_MPS, trot_mps * RSP_FTMIN_PER_MPS, r->vmax, r->amax, tnote[0] ? "; " : "",
             tnote);
    return rc;
}

/* The first configuration of the finished plan in slot s; 0 or -1. */
static int plan_start(const rspd_slot_t *s, double q[RSP_NUM_JOINTS], double body[4])
{
    return rspd_slot_sample(s, 0.0, q, body, NULL, NULL) ? -1 : 0;
}

/* The outcome of a staged plan. Taken by the setpoint thread, the slot's
 * outcome is that thread's to report: a failure leaves the reason for its
 * RSPD_PLAN_FAILED event (the robot stands at the start), a stop is its own
 * stop. Still PENDING, the slot is taken back and reported here; freed by
 * a stop, it was reported by rspd_planner_cancel. */
static void finish_staged(rspd_planner_t *p, job_t *j, int rc, const char *why, const char *note,
                          const rspd_status_info_t *info)
{
    const rspd_request_t *r = j->r;
    const int stopped = atomic_load(p->stop_gen) != j->gen;
    if (rc || stopped) {
        int expect = RSPD_SLOT_PENDING;
        const int taken_back = atomic_compare_exchange_strong(&j->s->state, &expect, RSPD_SLOT_FREE);
        char w[320];
        if (stopped)
            stop_reason(w, sizeof w, atomic_load(p->stop_by), "while planning");
        else
            snprintf(w, sizeof w, "%s: %.250s", taken_back ? "planning failed" :
                     "planning failed after the move to the start began", why);
        if (taken_back)
            st_report(p, r->id, RSP_PLAN_STATUS_T_STATE_ABORTED, w, info);
        else if (!stopped && expect == RSPD_SLOT_ACTIVE)
            (void)st_refresh(p, r->id, w, info);
        atomic_store_explicit(&j->s->plan, RSPD_PLAN_FAILED, memory_order_release);
        return;
    }
    /* how far the finished plan starts from the staged start (0 unless a
     * polished swing moved it: the setpoint thread then moves again) */
    double q[RSP_NUM_JOINTS], b[4], gap = -1.0;
    if (!plan_start(j->s, q, b)) {
        gap = 0.0;
        for (int i = 0; i < RSP_NUM_JOINTS; i++)
            gap = fmax(gap, fabs(q[i] - j->s->q_start[i]));
        for (int i = 0; i < 4; i++)
            gap = fmax(gap, fabs(b[i] - j->s->body_start[i]));
    }
    char f[160];
    snprintf(f, sizeof f, "\"request_id\": %lld, \"start_gap\": %.3g, \"planning_time\": %.4f", (long long)r->id, gap,
             info->planning_time);
    st_log(p, "staged_plan", f);
    /* the info before READY: DONE reports it */
    st_refresh(p, r->id, note[0] ? note : "planned", info);
    if (p->io.planned)
        p->io.planned(p->io.ctx, j->slot, r->id);
    atomic_store_explicit(&j->s->plan, RSPD_PLAN_READY, memory_order_release);
}

static void handle(rspd_planner_t *p, const rspd_request_t *r)
{
    const double t0 = rsp_clock_s();
    rspd_status_info_t info;
    memset(&info, 0, sizeof info);
    info.gait = r->gait;
    st_report(p, r->id, RSP_PLAN_STATUS_T_STATE_PLANNING, "", &info);
    char why[256] = "";
    if (!p->io.robot_alive(p->io.ctx)) {
        st_report(p, r->id, RSP_PLAN_STATUS_T_STATE_REJECTED,
                           "the robot is not reporting (no robot_state_t within the watchdog timeout)", &info);
        return;
    }
    /* staged only onto a holding robot: a running plan is preempted by one
     * that is known to hold, never by one that may yet fail */
    job_t j = {r, NULL, -1, atomic_load(p->stop_gen), p->io.holding(p->io.ctx), 0};
    p->plan_gen = j.gen;
    const int slot = claim_slot(p, r->id);
    if (slot < 0) {
        st_report(p, r->id, RSP_PLAN_STATUS_T_STATE_REJECTED, "no plan slot became free", &info);
        return;
    }
    rspd_slot_t *s = j.s = &p->slots[slot];
    j.slot = slot;
    /* what the setpoint thread reads from the start move on */
    s->request_id = r->id;
    s->snapshots = r->snapshots;
    s->vmax = r->vmax;
    s->amax = r->amax;
    s->ramp_time = RSPD_RAMP_TIME;
    int rc;
    char note[256] = "";
    p->fault = 0;
    if (r->gait == RSP_GAIT_REQUEST_T_GAIT_CRAWL)
        rc = plan_crawl(p, &j, r, s, &info, why, sizeof why);
    else if (r->gait == RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME)
        rc = plan_trot(p, &j, r, s, &info, note, sizeof note, why, sizeof why);
    else
        rc = plan_auto(p, &j, r, s, &info, note, sizeof note, why, sizeof why);
    info.planning_time = rsp_clock_s() - t0;
    if (j.staged) {
        finish_staged(p, &j, rc, why, note, &info);
        return;
    }
    if (rc) {
        const int stopped = atomic_load(p->stop_gen) != j.gen;
        st_report(p, r->id,
                           p->fault || stopped ? RSP_PLAN_STATUS_T_STATE_ABORTED : RSP_PLAN_STATUS_T_STATE_REJECTED,
                           why, &info);
        return;
    }
    double q0[RSP_NUM_JOINTS], b0[4];
    if (plan_start(s, q0, b0)) {
        st_report(p, r->id, RSP_PLAN_STATUS_T_STATE_REJECTED, "the plan cannot be sampled at its "
                           "start", &info);
        return;
    }
    if (p->io.planned)
        p->io.planned(p->io.ctx, j.slot, r->id);
    if (stage(p, &j, s->gait, q0, b0, RSPD_PLAN_READY, note[0] ? note : "planned", &info, why, sizeof why))
        st_report(p, r->id, RSP_PLAN_STATUS_T_STATE_ABORTED, why, &info);
}

/* The crawl's free step length at the robot's own limits (and at the
 * model's joint-speed limit, when lower), for every crawl table: choosing it
 * scans every length of the table (one timed cycle each, most of a first
 * request's planning), and the robot mostly walks at its limits. Other
 * limits scan on first use and are cached the same way; two-at-a-time
 * shapes come from the shape table or a search on demand. */
static void warm_up(rspd_planner_t *p)
{
    const double speeds[2] = {p->limits.vmax, fmin(p->limits.vmax, rsp_model_get_params(p->model)->v_max)};
    for (int k = 0; k < p->tables->n_vi; k++)
        for (int v = 0; v < 2; v++) {
            if (v == 1 && speeds[1] == speeds[0])
                continue;
            const rsp_vi_table_t *vi = p->tables->vi[k];
            rsp_crawl_params_t base;
            rsp_crawl_request_t rq;
            crawl_setup(p, vi, 0, RSP_GAIT_REQUEST_T_CRAWL_CYCLE_MOVING, speeds[v], p->limits.amax, NAN, &base, &rq);
            double L, q[RSP_NUM_JOINTS], body[4];
            rsp_err_t err;
            const double t0 = rsp_clock_s();
            const int rc = rsp_crawl_planner_start(p->crawl_planner, vi, &base, &rq, &L, q, body, &err);
            char f[300];
            snprintf(f, sizeof f, "\"vmax\": %.9g, \"amax\": %.9g, \"step_height\": %.9g, \"family\": %d, "
                                  "\"step_length\": %.9g, \"seconds\": %.4f%s",
                     speeds[v], p->limits.amax, rsp_vi_table_step_height(vi), rsp_vi_table_family(vi),
                     rc ? 0.0 : L, rsp_clock_s() - t0, rc ? ", \"found\": false" : "");
            st_log(p, "crawl_length_warm", f);
            if (rc)
                continue;
            const rspd_shape_key_t key = {speeds[v], p->limits.amax, rsp_vi_table_step_height(vi), NAN,
                                          rsp_vi_table_family(vi), RSP_GAIT_REQUEST_T_CRAWL_CYCLE_MOVING};
            rsp_zmp_optimal_result_t chosen;
            memset(&chosen, 0, sizeof chosen);
            chosen.found = 1;
            chosen.step_length = L;
            rspd_shape_cache_put(&p->crawl_lengths, &key, &chosen);
        }
}

static void *thread_main(void *arg)
{
    rspd_planner_t *p = arg;
    warm_up(p);
    atomic_store(&p->ready, 1);
    for (;;) {
        pthread_mutex_lock(&p->mu);
        while (!p->quit && !p->has_req)
            pthread_cond_wait(&p->cv, &p->mu);
        if (p->quit) {
            pthread_mutex_unlock(&p->mu);
            break;
        }
        rspd_request_t r = p->req;
        p->has_req = 0;
        p->busy = 1;
        pthread_mutex_unlock(&p->mu);
        handle(p, &r);
        pthread_mutex_lock(&p->mu);
        p->busy = 0;
        pthread_mutex_unlock(&p->mu);
    }
    return NULL;
}

int rspd_planner_create(const rsp_model_t *model, const rspd_tables_t *tables, rspd_slot_t *slots,
                        const rspd_planner_io_t *io, double polish_budget, const rspd_limits_t *limits,
                        rspd_planner_t **out, rsp_err_t *err)
{
    rspd_planner_t *p = calloc(1, sizeof *p);
    if (!p)
        return rsp_err_set(err, RSP_ENOMEM, "rspd: out of memory");
    p->model = model;
    p->tables = tables;
    p->slots = slots;
    p->io = *io;
    p->stop_gen = io->stop ? &io->stop[0] : &p->own_stop[0];
    p->stop_by = io->stop ? &io->stop[1] : &p->own_stop[1];
    p->budget = polish_budget;
    p->limits = *limits;
    pthread_mutex_init(&p->mu, NULL);
    pthread_cond_init(&p->cv, NULL);
    rspd_shape_cache_init(&p->shapes);
    rspd_shape_cache_init(&p->crawl_lengths);
    int rc = rsp_zmp_plan_create(model, tables->ik[RSPD_TWO_AT_A_TIME_FAMILY], SEARCH_CAPACITY, &p->scratch, err);
    if (!rc)
        rc = rspd_stop_finder_create(model, &p->stops, err);
    if (!rc && !(p->trot_stops = calloc(1, sizeof *p->trot_stops)))
        rc = rsp_err_set(err, RSP_ENOMEM, "rspd: out of memory for the stops");
    if (!rc)
        rc = rsp_crawl_planner_create(model, CRAWL_CAPACITY, &p->crawl_planner, err);
    if (!rc)
        rc = rsp_zmp_plan_create(model, tables->ik[RSPD_TWO_AT_A_TIME_FAMILY], ZMP_CAPACITY, &p->zmp_plan, err);
    if (!rc && rspd_thread_create(&p->th, RSPD_STACK_PLANNER, thread_main, p))
        rc = rsp_err_set(err, RSP_ENOMEM, "rspd: cannot start the planner thread");
    if (rc) {
        rspd_planner_destroy(p);
        return rc;
    }
    p->started = 1;
    *out = p;
    return RSP_OK;
}

void rspd_planner_destroy(rspd_planner_t *p)
{
    if (!p)
        return;
    if (p->started) {
        atomic_store(&p->quitting, 1);
        pthread_mutex_lock(&p->mu);
        p->quit = 1;
        pthread_cond_signal(&p->cv);
        pthread_mutex_unlock(&p->mu);
        pthread_join(p->th, NULL);
    }
    rsp_crawl_planner_destroy(p->crawl_planner);
    rsp_zmp_plan_destroy(p->zmp_plan);
    rsp_zmp_plan_destroy(p->scratch);
    rspd_stop_finder_destroy(p->stops);
    free(p->trot_stops);
    pthread_cond_destroy(&p->cv);
    pthread_mutex_destroy(&p->mu);
    free(p);
}

void rspd_planner_submit(rspd_planner_t *p, const rspd_request_t *r)
{
    pthread_mutex_lock(&p->mu);
    if (p->has_req) {
        char why[96];
        snprintf(why, sizeof why, "superseded by request %lld before planning", (long long)r->id);
        st_report(p, p->req.id, RSP_PLAN_STATUS_T_STATE_ABORTED, why, NULL);
    }
    p->req = *r;
    p->has_req = 1;
    pthread_cond_signal(&p->cv);
    pthread_mutex_unlock(&p->mu);
}

void rspd_planner_cancel(rspd_planner_t *p, int64_t stop_id)
{
    pthread_mutex_lock(&p->mu);
    atomic_store(p->stop_by, stop_id);
    atomic_fetch_add(p->stop_gen, 1);
    if (p->has_req) {
        char why[96];
        stop_reason(why, sizeof why, stop_id, "before planning");
        st_report(p, p->req.id, RSP_PLAN_STATUS_T_STATE_ABORTED, why, NULL);
        p->has_req = 0;
    }
    pthread_mutex_unlock(&p->mu);
    for (int i = 0; i < RSPD_SLOTS; i++) {
        int expect = RSPD_SLOT_PENDING;
        if (atomic_compare_exchange_strong(&p->slots[i].state, &expect, RSPD_SLOT_FREE)) {
            char why[96];
            stop_reason(why, sizeof why, stop_id, "before it started");
            st_report(p, p->slots[i].request_id, RSP_PLAN_STATUS_T_STATE_ABORTED, why, NULL);
        }
    }
}

int rspd_planner_busy(rspd_planner_t *p)
{
    pthread_mutex_lock(&p->mu);
    const int b = p->busy || p->has_req;
    pthread_mutex_unlock(&p->mu);
    return b;
}

int rspd_planner_ready(rspd_planner_t *p) { return atomic_load(&p->ready); }
