/* The snapshot thread (rspd_snapshots.h). */
#include "rspd_snapshots.h"

#include "snapshot.h"

#include "rsp/rsp_kinematics.h"
#include "rsp_gait_request_t.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define PATH_POINTS 800

struct rspd_snapshots {
    const rsp_model_t *model;
    rspd_exec_t *exec;
    rspd_slot_t *slots;
    rspd_status_store_t *status;
    char dir[4096];
    int width, height;
    pthread_t th;
    atomic_int quit;
    atomic_llong written;
    rsp_data_t *data;
    double path[PATH_POINTS][3];
};

/* The sole path over the next cycle (world) of the foot that swings next
 * from the job's time (the front one of a pair). */
static int foot_path(rspd_snapshots_t *s, const rspd_snap_job_t *j)
{
    const rspd_slot_t *sl = &s->slots[j->slot];
    const int crawl = sl->gait == RSP_GAIT_REQUEST_T_GAIT_CRAWL;
    const double T = crawl ? rsp_crawl_plan_cycle_time(sl->crawl) : fmin(sl->duration - j->plan_time, 8.0);
    if (!(T > 0.0))
        return 0;
    double q[RSP_NUM_JOINTS], body[4];
    unsigned mask = 15u;
    int limb = -1;
    for (int i = 0; i < PATH_POINTS && limb < 0; i++) { /* bounded scan for the next swing */
        const double t = j->plan_time + T * i / (PATH_POINTS - 1);
        const int rc = crawl ? rsp_crawl_plan_sample(sl->crawl, t, q, body, NULL, &mask)
                             : rsp_zmp_plan_sample(sl->zmp, fmin(t, sl->duration), q, body, NULL, &mask);
        if (rc)
            return 0;
        for (int l = 0; l < RSP_NUM_LIMBS && limb < 0; l++)
            if (!(mask & (1u << l)))
                limb = l;
    }
    if (limb < 0)
        return 0;
    int n = 0;
    for (int i = 0; i < PATH_POINTS; i++) {
        const double t = j->plan_time + T * i / (PATH_POINTS - 1);
        const int rc = crawl ? rsp_crawl_plan_sample(sl->crawl, t, q, body, NULL, NULL)
                             : rsp_zmp_plan_sample(sl->zmp, fmin(t, sl->duration), q, body, NULL, NULL);
        if (rc)
            break;
        rsp_limb_frames_t f;
        rsp_limb_fk(s->model, (rsp_limb_t)limb, &q[RSP_LIMB_JOINTS * limb], &f);
        const double c = cos(body[3]), sn = sin(body[3]);
        s->path[n][0] = body[0] + j->x_offset + c * f.sole[0] - sn * f.sole[1];
        s->path[n][1] = body[1] + sn * f.sole[0] + c * f.sole[1];
        s->path[n][2] = body[2] + f.sole[2];
        n++;
    }
    return n;
}

static void render(rspd_snapshots_t *s, rsp_snapshot_t *r, const rspd_snap_job_t *j, int64_t count)
{
    rsp_snapshot_scene_t sc;
    memset(&sc, 0, sizeof sc);
    const double c = cos(j->body[3]), sn = sin(j->body[3]);
    const double R[9] = {c, -sn, 0, sn, c, 0, 0, 0, 1};
    memcpy(sc.config.base_R, R, sizeof R);
    memcpy(sc.config.base_pos, j->body, 3 * sizeof(double));
    memcpy(sc.config.q, j->q, sizeof sc.config.q);
    sc.stance_mask = j->stance_mask;
    if (rsp_model_com(s->model, s->data, &sc.config, sc.com) == 0)
        sc.has_com = 1;
    const rspd_slot_t *sl = &s->slots[j->slot];
    if (sl->gait == RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME) {
        rsp_zmp_dense_t d;
        const int n = rsp_zmp_plan_dense(sl->zmp, &d);
        const int k = (int)lround(j->plan_time / (n > 1 ? d.t[1] - d.t[0] : 1.0));
        if (k > 0 && k < n - 1 && isfinite(d.zmp_true[k][0])) {
            sc.has_zmp = 1;
            sc.zmp[0] = d.zmp_true[k][0] + j->x_offset;
            sc.zmp[1] = d.zmp_true[k][1];
        }
    } else if (sc.has_com) {
        /* quasi-static crawl: the ZMP is the COM's ground projection */
        sc.has_zmp = 1;
        sc.zmp[0] = sc.com[0];
        sc.zmp[1] = sc.com[1];
    }
    sc.n_path = foot_path(s, j);
    sc.path = (const double(*)[3])s->path;
    char caption[160], path[4300];
    snprintf(caption, sizeof caption, "request %lld %s phase %d t %.2f s", (long long)j->request_id,
             j->gait == RSP_GAIT_REQUEST_T_GAIT_CRAWL ? "crawl" : "two-at-a-time", j->phase, j->plan_time);
    sc.caption = caption;
    snprintf(path, sizeof path, "%s/snap_%lld_%03lld_phase%d.png", s->dir, (long long)j->request_id,
             (long long)count, j->phase);
    rsp_err_t err;
    char fields[4600];
    if (rsp_snapshot_render(r, &sc, path, &err) == 0) {
        atomic_fetch_add(&s->written, 1);
        snprintf(fields, sizeof fields, "\"request_id\": %lld, \"path\": \"%s\", \"phase\": %d, \"plan_time\": %.3f",
                 (long long)j->request_id, path, j->phase, j->plan_time);
        rspd_status_log(s->status, "snapshot", fields);
    } else {
        /* the renderer's message, with quotes and backslashes made safe for JSON */
        for (char *c = err.message; *c; c++)
            if (*c == '"' || *c == '\\' || (unsigned char)*c < 0x20)
                *c = '\'';
        snprintf(fields, sizeof fields, "\"request_id\": %lld, \"error\": \"%.200s\"", (long long)j->request_id,
                 err.message);
        rspd_status_log(s->status, "snapshot_failed", fields);
        rspd_status_snapshot_failed(s->status, j->request_id);
    }
}

static void *thread_main(void *arg)
{
    rspd_snapshots_t *s = arg;
    rsp_snapshot_t *r = NULL;
    rsp_err_t err;
    /* the GL context belongs to this thread */
    if (rsp_snapshot_create(s->model, s->width, s->height, &r, &err)) {
        rspd_status_log(s->status, "snapshots_disabled", NULL);
        r = NULL;
    }
    int64_t count = 0;
    for (;;) {
        rspd_snap_job_t j;
        if (rspd_exec_next_snapshot(s->exec, &j)) {
            if (r && j.slot >= 0)
                render(s, r, &j, ++count);
            else if (j.slot >= 0)
                rspd_status_snapshot_failed(s->status, j.request_id); /* no renderer */
            if (j.slot >= 0)
                atomic_fetch_sub(&s->slots[j.slot].readers, 1);
            continue;
        }
        if (atomic_load(&s->quit))
            break;
        struct timespec ts = {0, 20 * 1000000L};
        nanosleep(&ts, NULL);
    }
    rsp_snapshot_destroy(r);
    return NULL;
}

int rspd_snapshots_start(const rsp_model_t *model, rspd_exec_t *exec, rspd_slot_t *slots, rspd_status_store_t *status,
                         const char *dir, int width, int height, rspd_snapshots_t **out, rsp_err_t *err)
{
    rspd_snapshots_t *s = calloc(1, sizeof *s);
    if (!s)
        return rsp_err_set(err, RSP_ENOMEM, "rspd: out of memory");
    s->model = model;
    s->exec = exec;
    s->slots = slots;
    s->status = status;
    snprintf(s->dir, sizeof s->dir, "%s", dir);
    s->width = width;
    s->height = height;
    int rc = rsp_data_create(model, &s->data, err);
    if (!rc && pthread_create(&s->th, NULL, thread_main, s))
        rc = rsp_err_set(err, RSP_ENOMEM, "rspd: cannot start the snapshot thread");
    if (rc) {
        rsp_data_destroy(s->data);
        free(s);
        return rc;
    }
    *out = s;
    return RSP_OK;
}

void rspd_snapshots_stop(rspd_snapshots_t *s)
{
    if (!s)
        return;
    atomic_store(&s->quit, 1);
    pthread_join(s->th, NULL);
    rsp_data_destroy(s->data);
    free(s);
}

int64_t rspd_snapshots_written(const rspd_snapshots_t *s) { return s ? atomic_load(&s->written) : 0; }
