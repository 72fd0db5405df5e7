/* The planning thread (rspd_planner.h). */
#include "rspd_planner.h"

#include "rsp/rsp_ik.h"
#include "rsp/rsp_zmp_reference.h"
#include "rsp/rsp_zmp_sweep.h"
#include "rsp_gait_request_t.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define SWEEP_N 17            /* 0.02 .. 0.34 m step 0.02 */
#define ZMP_CAPACITY 100000   /* samples per plan: 500 s at 5 ms */
#define CRAWL_CAPACITY (1 << 16)

struct rspd_planner {
    const rsp_model_t *model;
    const rspd_tables_t *tables;
    rspd_slot_t *slots;
    rspd_exec_t *exec;
    rspd_status_store_t *status;
    double budget;
    pthread_t th;
    int started;
    pthread_mutex_t mu;
    pthread_cond_t cv;
    int quit, has_req, busy;
    atomic_llong stop_gen, stop_by;   /* bumped by every stop */
    rspd_request_t req;
    atomic_int ready;
    rsp_zmp_plan_t *scratch;          /* sweeps */
    rsp_zmp_sweep_point_t sweep[SWEEP_N];
    int sweep_ok;                     /* the default sweep (family 6, H 0.06) is valid */
};

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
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
    P->legs.v_max = r ? r->vmax : 1.0;
    P->legs.step_height = r ? r->step_height : 0.06;
    P->timing.step_height = P->legs.step_height;
}

static int run_sweep(rspd_planner_t *p, const rsp_zmp_gait_params_t *P, rsp_zmp_sweep_point_t *out, rsp_err_t *err)
{
    double L[SWEEP_N];
    for (int i = 0; i < SWEEP_N; i++)
        L[i] = 0.02 * (i + 1);
    return rsp_zmp_need_sweep(p->scratch, P, L, SWEEP_N, out, err);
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
                rspd_status_report(p->status, p->slots[i].request_id, RSP_PLAN_STATUS_T_STATE_ABORTED, why, NULL);
            }
        }
        sleep_ms(1);
    }
    return -1;
}

static void plan_stop_times(rspd_slot_t *s)
{
    rsp_zmp_dense_t d;
    const int n = rsp_zmp_plan_dense(s->zmp, &d);
    s->n_stop = 0;
    for (int k = 0; k < n && s->n_stop < RSPD_MAX_STOP_TIMES; k++) {
        const int ph = d.phase[k];
        const int four = ph == RSP_ZMP_PHASE_TRANSFER_1 || ph == RSP_ZMP_PHASE_TRANSFER_2 || ph == RSP_ZMP_PHASE_STAND;
        const int prev = k > 0 && (d.phase[k - 1] == RSP_ZMP_PHASE_TRANSFER_1 ||
                                   d.phase[k - 1] == RSP_ZMP_PHASE_TRANSFER_2 || d.phase[k - 1] == RSP_ZMP_PHASE_STAND);
        if (four && !prev)
            s->stop_times[s->n_stop++] = d.t[k];
    }
}

static int cycles_for(const rspd_request_t *r, double L)
{
    if (r->cycles > 0)
        return r->cycles;
    const double c = ceil(r->distance / L - 1e-9);
    return c < 1.0 ? 1 : (c > 10000.0 ? 10000 : (int)c);
}

/* Crawl into slot s. Returns 0, or -1 with the reason. */
static int plan_crawl(rspd_planner_t *p, const rspd_request_t *r, rspd_slot_t *s, rspd_status_info_t *info,
                      char *why, size_t n)
{
    const int family = r->family ? r->family : 3;
    const rsp_vi_table_t *vi = rspd_tables_vi(p->tables, family, r->step_height);
    if (!vi) {
        snprintf(why, n, "no crawl VI table for family %d at step height %.3f m", family, r->step_height);
        return -1;
    }
    rsp_crawl_params_t base;
    rsp_crawl_params_default(&base);
    base.swing.family = rsp_vi_table_family(vi);
    base.swing.step_height = rsp_vi_table_step_height(vi);
    base.swing.ground_z = rsp_vi_table_ground_z(vi);
    rsp_crawl_request_t rq;
    rsp_crawl_request_default(&rq);
    rq.method = r->polish ? RSP_CRAWL_VI_POLISH : RSP_CRAWL_VI;
    rq.v_max = r->vmax;
    rq.step_length = r->step_length;
    rq.polish.max_cpu_time = p->budget;
    rsp_crawl_result_t res;
    rsp_err_t err;
    if (rsp_crawl_planner_run(s->crawl_planner, vi, &base, &rq, &res, &err)) {
        snprintf(why, n, "no crawl plan: %.200s", err.message);
        return -1;
    }
    const rsp_crawl_report_t *c = &res.report;
    s->gait = RSP_GAIT_REQUEST_T_GAIT_CRAWL;
    s->crawl = rsp_crawl_planner_plan(s->crawl_planner);
    s->zmp = NULL;
    const int cycles = cycles_for(r, c->step_length);
    s->duration = cycles * c->cycle_time;
    s->vmax = r->vmax;
    s->ramp_time = 1.0;
    s->n_stop = 0;
    memset(info, 0, sizeof *info);
    info->gait = RSP_GAIT_REQUEST_T_GAIT_CRAWL;
    info->speed_mps = c->speed_mps;
    info->step_length = c->step_length;
    info->cycles = cycles;
    info->duration = s->duration;
    info->polished = r->polish && res.polish.polished;
    info->peak_joint_speed = r->vmax; /* the saturation rule: the fastest joint at the limit */
    info->n_phases = 8;
    for (int k = 0; k < 4; k++) {
        info->phases[2 * k] = c->t_shift[k];
        info->phases[2 * k + 1] = c->t_swing;
    }
    return 0;
}

/* Two-at-a-time into slot s. */
static int plan_trot(rspd_planner_t *p, const rspd_request_t *r, rspd_slot_t *s, rspd_status_info_t *info,
                     char *why, size_t n)
{
    const int family = r->family ? r->family : RSP_IK_PAPER_3RD_FAMILY;
    rsp_zmp_gait_params_t P;
    zmp_params(r, family, &P);
    rsp_err_t err;
    rsp_zmp_sweep_point_t local[SWEEP_N];
    double cand[SWEEP_N];
    int nc = 0;
    if (isfinite(r->step_length)) {
        cand[nc++] = r->step_length;
    } else {
        const rsp_zmp_sweep_point_t *sw = p->sweep;
        if (!(p->sweep_ok && family == RSP_IK_PAPER_3RD_FAMILY && fabs(r->step_height - 0.06) < 1e-9)) {
            /* another family or height: sweep now (a few seconds) */
            rsp_zmp_plan_t *save = p->scratch;
            p->scratch = s->zmp_plan;
            const int rc = run_sweep(p, &P, local, &err);
            p->scratch = save;
            if (rc) {
                snprintf(why, n, "two-at-a-time sweep failed: %.200s", err.message);
                return -1;
            }
            sw = local;
        }
        /* candidates within the limit, fastest first */
        int used[SWEEP_N] = {0};
        for (;;) {
            int best = -1;
            for (int i = 0; i < SWEEP_N; i++)
                if (!used[i] && sw[i].feasible && sw[i].need <= r->vmax &&
                    (best < 0 || sw[i].speed_mps > sw[best].speed_mps))
                    best = i;
            if (best < 0)
                break;
            used[best] = 1;
            cand[nc++] = sw[best].step_length;
        }
        if (!nc) {
            const int k = rsp_zmp_min_need(sw, SWEEP_N);
            if (k >= 0)
                snprintf(why, n, "no step length is feasible at %.3f rad/s: the two-at-a-time gait needs at least "
                         "%.3f rad/s (at L = %.2f m)", r->vmax, sw[k].need, sw[k].step_length);
            else
                snprintf(why, n, "no feasible two-at-a-time step length for family %d, H %.3f m", family,
                         r->step_height);
            return -1;
        }
    }
    rsp_zmp_gait_report_t rep;
    for (int i = 0; i < nc; i++) {
        P.step_length = cand[i];
        P.cycles = cycles_for(r, cand[i]);
        const int rc = rsp_zmp_plan_build(s->zmp_plan, &P, &rep, &err);
        if (rc) {
            snprintf(why, n, "two-at-a-time plan: %.200s", err.message);
            return -1;
        }
        if (rep.feasible && rep.within_limit)
            break;
        snprintf(why, n, "two-at-a-time at L = %.2f m: %.190s", cand[i], rep.reason);
        if (i == nc - 1)
            return -1;
    }
    s->gait = RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME;
    s->zmp = s->zmp_plan;
    s->crawl = NULL;
    s->duration = rsp_zmp_plan_duration(s->zmp);
    s->vmax = r->vmax;
    s->ramp_time = fmin(1.0, 1.8 * rep.phases.t_transfer);
    plan_stop_times(s);
    memset(info, 0, sizeof *info);
    info->gait = RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME;
    info->speed_mps = rep.speed_mps;
    info->step_length = rep.step_length;
    info->cycles = P.cycles;
    info->duration = s->duration;
    info->peak_joint_speed = rep.peak_joint_speed;
    info->n_phases = 4;
    info->phases[0] = info->phases[2] = rep.phases.t_swing;
    info->phases[1] = info->phases[3] = rep.phases.t_transfer;
    return 0;
}

static void handle(rspd_planner_t *p, const rspd_request_t *r)
{
    const double t0 = now_s();
    const long long gen = atomic_load(&p->stop_gen);
    rspd_status_info_t info;
    memset(&info, 0, sizeof info);
    info.gait = r->gait;
    rspd_status_report(p->status, r->id, RSP_PLAN_STATUS_T_STATE_PLANNING, "", &info);
    char why[256] = "";
    if (!rspd_exec_robot_alive(p->exec)) {
        rspd_status_report(p->status, r->id, RSP_PLAN_STATUS_T_STATE_REJECTED,
                           "the robot is not reporting (no robot_state_t within the watchdog timeout)", &info);
        return;
    }
    const int slot = claim_slot(p, r->id);
    if (slot < 0) {
        rspd_status_report(p->status, r->id, RSP_PLAN_STATUS_T_STATE_REJECTED, "no plan slot became free", &info);
        return;
    }
    rspd_slot_t *s = &p->slots[slot];
    int rc;
    char note[256] = "";
    if (r->gait == RSP_GAIT_REQUEST_T_GAIT_CRAWL) {
        rc = plan_crawl(p, r, s, &info, why, sizeof why);
    } else if (r->gait == RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME) {
        rc = plan_trot(p, r, s, &info, why, sizeof why);
    } else {
        /* auto: the crawl planned, the two-at-a-time predicted from the sweep */
        rspd_request_t c = *r;
        c.gait = RSP_GAIT_REQUEST_T_GAIT_CRAWL;
        rc = plan_crawl(p, &c, s, &info, why, sizeof why);
        const double crawl_mps = rc ? 0.0 : info.speed_mps;
        double trot_mps = 0.0;
        if (p->sweep_ok && fabs(r->step_height - 0.06) < 1e-9) {
            const int b = rsp_zmp_best_at_limit(p->sweep, SWEEP_N, r->vmax);
            trot_mps = b >= 0 ? p->sweep[b].speed_mps : 0.0;
        }
        if (trot_mps > crawl_mps) {
            rspd_request_t t = *r;
            t.gait = RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME;
            rc = plan_trot(p, &t, s, &info, why, sizeof why);
        }
        snprintf(note, sizeof note, "auto: crawl %.2f ft/min, two-at-a-time %.2f ft/min at %.2f rad/s",
                 crawl_mps * 60.0 / 0.3048, trot_mps * 60.0 / 0.3048, r->vmax);
    }
    info.planning_time = now_s() - t0;
    if (rc) {
        rspd_status_report(p->status, r->id, RSP_PLAN_STATUS_T_STATE_REJECTED, why, &info);
        return;
    }
    if (atomic_load(&p->stop_gen) != gen) {
        char w[96];
        snprintf(w, sizeof w, "stopped by request %lld while planning", (long long)atomic_load(&p->stop_by));
        rspd_status_report(p->status, r->id, RSP_PLAN_STATUS_T_STATE_ABORTED, w, &info);
        return;
    }
    s->request_id = r->id;
    s->snapshots = r->snapshots;
    /* the status goes out before the slot can start */
    rspd_status_report(p->status, r->id, RSP_PLAN_STATUS_T_STATE_PLANNING, note[0] ? note : "planned", &info);
    atomic_store(&s->state, RSPD_SLOT_PENDING);
}

static void *thread_main(void *arg)
{
    rspd_planner_t *p = arg;
    /* the default two-at-a-time sweep, once */
    rsp_zmp_gait_params_t P;
    zmp_params(NULL, RSP_IK_PAPER_3RD_FAMILY, &P);
    rsp_err_t err;
    p->sweep_ok = run_sweep(p, &P, p->sweep, &err) == 0;
    if (!p->sweep_ok)
        rspd_status_log(p->status, "sweep_failed", NULL);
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
                        rspd_exec_t *exec, rspd_status_store_t *status, double polish_budget,
                        rspd_planner_t **out, rsp_err_t *err)
{
    rspd_planner_t *p = calloc(1, sizeof *p);
    if (!p)
        return rsp_err_set(err, RSP_ENOMEM, "rspd: out of memory");
    p->model = model;
    p->tables = tables;
    p->slots = slots;
    p->exec = exec;
    p->status = status;
    p->budget = polish_budget;
    pthread_mutex_init(&p->mu, NULL);
    pthread_cond_init(&p->cv, NULL);
    int rc = rsp_zmp_plan_create(model, tables->ik[RSP_IK_PAPER_3RD_FAMILY], 40000, &p->scratch, err);
    for (int i = 0; !rc && i < RSPD_SLOTS; i++) {
        rc = rsp_crawl_planner_create(model, CRAWL_CAPACITY, &slots[i].crawl_planner, err);
        if (!rc)
            rc = rsp_zmp_plan_create(model, tables->ik[RSP_IK_PAPER_3RD_FAMILY], ZMP_CAPACITY, &slots[i].zmp_plan,
                                     err);
    }
    if (!rc && pthread_create(&p->th, NULL, thread_main, p))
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
        pthread_mutex_lock(&p->mu);
        p->quit = 1;
        pthread_cond_signal(&p->cv);
        pthread_mutex_unlock(&p->mu);
        pthread_join(p->th, NULL);
    }
    for (int i = 0; i < RSPD_SLOTS; i++) {
        rsp_crawl_planner_destroy(p->slots[i].crawl_planner);
        rsp_zmp_plan_destroy(p->slots[i].zmp_plan);
        p->slots[i].crawl_planner = NULL;
        p->slots[i].zmp_plan = NULL;
    }
    rsp_zmp_plan_destroy(p->scratch);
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
        rspd_status_report(p->status, p->req.id, RSP_PLAN_STATUS_T_STATE_ABORTED, why, NULL);
    }
    p->req = *r;
    p->has_req = 1;
    pthread_cond_signal(&p->cv);
    pthread_mutex_unlock(&p->mu);
}

void rspd_planner_cancel(rspd_planner_t *p, int64_t stop_id)
{
    pthread_mutex_lock(&p->mu);
    atomic_store(&p->stop_by, stop_id);
    atomic_fetch_add(&p->stop_gen, 1);
    if (p->has_req) {
        char why[96];
        snprintf(why, sizeof why, "stopped by request %lld before planning", (long long)stop_id);
        rspd_status_report(p->status, p->req.id, RSP_PLAN_STATUS_T_STATE_ABORTED, why, NULL);
        p->has_req = 0;
    }
    pthread_mutex_unlock(&p->mu);
    for (int i = 0; i < RSPD_SLOTS; i++) {
        int expect = RSPD_SLOT_PENDING;
        if (atomic_compare_exchange_strong(&p->slots[i].state, &expect, RSPD_SLOT_FREE)) {
            char why[96];
            snprintf(why, sizeof why, "stopped by request %lld before it started", (long long)stop_id);
            rspd_status_report(p->status, p->slots[i].request_id, RSP_PLAN_STATUS_T_STATE_ABORTED, why, NULL);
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
