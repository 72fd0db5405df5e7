/* The snapshot thread and its renderer process (rspd_snapshots.h). */
#include "rspd_snapshots.h"

#include "rspd_render_proto.h"
#include "rspd_child.h"
#include "rspd_memory.h"

#include "json_out.h"
#include "rsp/rsp_clock.h"
#include "rsp/rsp_kinematics.h"
#include "rsp_gait_request_t.h"

#include <errno.h>
#include <math.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#define RENDERER_EXE "rspd-render"

typedef struct inflight {
    int64_t seq, request_id;
    int phase;
    double plan_time;
    char name[RSPD_RENDER_NAME_LEN];
} inflight_t;

struct rspd_snapshots {
    const rsp_model_t *model;
    rspd_exec_t *exec;
    rspd_slot_t *slots;
    rspd_status_store_t *status;
    char dir[4096];
    char exe[4096];
    char model_hash[65];
    int width, height;
    pthread_t th;
    int stopped;
    atomic_int quit;
    atomic_llong written, dropped, failed, restarts;
    atomic_int pid;             /* the renderer, 0 while none runs */
    rsp_data_t *data;
    /* the snapshot thread's own */
    int fd;                     /* rspd's end of the pair, -1 while none */
    int disabled;
    rspd_child_backoff_t backoff;
    int64_t seq, count;
    inflight_t inflight[RSPD_RENDER_INFLIGHT];
    int n_inflight;
    rspd_render_job_t msg;
};

/* The sole path over the next cycle (world) of the foot that swings next
 * from the job's time (the front one of a pair). */
static int foot_path(rspd_snapshots_t *s, const rspd_snap_job_t *j, double (*path)[3])
{
    const rspd_slot_t *sl = &s->slots[j->slot];
    const int crawl = sl->gait == RSP_GAIT_REQUEST_T_GAIT_CRAWL;
    const double T = crawl ? sl->cycle : fmin(sl->duration - j->plan_time, 8.0);
    if (!(T > 0.0))
        return 0;
    double q[RSP_NUM_JOINTS], body[4];
    unsigned mask = 15u;
    int limb = -1;
    for (int i = 0; i < RSPD_RENDER_PATH_POINTS && limb < 0; i++) { /* bounded scan for the next swing */
        const double t = j->plan_time + T * i / (RSPD_RENDER_PATH_POINTS - 1);
        const int rc = rspd_slot_sample(sl, t, q, body, NULL, &mask);
        if (rc)
            return 0;
        for (int l = 0; l < RSP_NUM_LIMBS && limb < 0; l++)
            if (!(mask & (1u << l)))
                limb = l;
    }
    if (limb < 0)
        return 0;
    int n = 0;
    for (int i = 0; i < RSPD_RENDER_PATH_POINTS; i++) {
        const double t = j->plan_time + T * i / (RSPD_RENDER_PATH_POINTS - 1);
        const int rc = rspd_slot_sample(sl, t, q, body, NULL, NULL);
        if (rc)
            break;
        rsp_limb_frames_t f;
        rsp_limb_fk(s->model, (rsp_limb_t)limb, &q[RSP_LIMB_JOINTS * limb], &f);
        const double c = cos(body[3]), sn = sin(body[3]);
        path[n][0] = body[0] + j->x_offset + c * f.sole[0] - sn * f.sole[1];
        path[n][1] = body[1] + sn * f.sole[0] + c * f.sole[1];
        path[n][2] = body[2] + f.sole[2];
        n++;
    }
    return n;
}

/* The job's scene into s->msg (the slot is read here, not in the renderer). */
static void make_scene(rspd_snapshots_t *s, const rspd_snap_job_t *j, int64_t count)
{
    rspd_render_job_t *m = &s->msg;
    memset(m, 0, sizeof *m);
    m->magic = RSPD_RENDER_MAGIC;
    m->seq = ++s->seq;
    const double c = cos(j->body[3]), sn = sin(j->body[3]);
    const double R[9] = {c, -sn, 0, sn, c, 0, 0, 0, 1};
    memcpy(m->config.base_R, R, sizeof R);
    memcpy(m->config.base_pos, j->body, 3 * sizeof(double));
    memcpy(m->config.q, j->q, sizeof m->config.q);
    m->stance_mask = j->stance_mask;
    if (rsp_model_com(s->model, s->data, &m->config, m->com) == 0)
        m->has_com = 1;
    const rspd_slot_t *sl = &s->slots[j->slot];
    if (sl->gait == RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME) {
        const int n = sl->n_zmp > 0 && sl->n_zmp <= RSPD_ZMP_CAPACITY ? sl->n_zmp : 0;
        const double k_f = j->plan_time / (n > 1 && sl->zmp_dt > 0.0 ? sl->zmp_dt : 1.0);
        const int k = k_f >= 0.0 && k_f < RSPD_ZMP_CAPACITY ? (int)lround(k_f) : -1;
        if (k > 0 && k < n - 1 && isfinite(sl->zmp_true[k][0]) && isfinite(sl->zmp_true[k][1])) {
            m->has_zmp = 1;
            m->zmp[0] = sl->zmp_true[k][0] + j->x_offset;
            m->zmp[1] = sl->zmp_true[k][1];
        }
    } else if (m->has_com) {
        /* quasi-static crawl: the ZMP is the COM's ground projection */
        m->has_zmp = 1;
        m->zmp[0] = m->com[0];
        m->zmp[1] = m->com[1];
    }
    m->n_path = foot_path(s, j, m->path);
    snprintf(m->caption, sizeof m->caption, "request %lld %s phase %d t %.2f s", (long long)j->request_id,
             j->gait == RSP_GAIT_REQUEST_T_GAIT_CRAWL ? "crawl" : "two-at-a-time", j->phase, j->plan_time);
    snprintf(m->name, sizeof m->name, "snap_%lld_%03lld_phase%d.png", (long long)j->request_id, (long long)count,
             j->phase);
}

static void log_failed(rspd_snapshots_t *s, int64_t request_id, const char *message)
{
    char q[RSPD_RENDER_MESSAGE_LEN * 6 + 8], fields[RSPD_RENDER_MESSAGE_LEN * 6 + 64];
    json_quote(message, q, sizeof q);
    snprintf(fields, sizeof fields, "\"request_id\": %lld, \"error\": %s", (long long)request_id, q);
    rspd_status_log(s->status, "snapshot_failed", fields);
    rspd_status_snapshot_failed(s->status, request_id); /* the heartbeat's and the request's count */
}

static void log_dropped(rspd_snapshots_t *s, int64_t request_id, const char *why)
{
    atomic_fetch_add(&s->dropped, 1);
    char fields[200];
    snprintf(fields, sizeof fields, "\"request_id\": %lld, \"reason\": \"%s\"", (long long)request_id, why);
    rspd_status_log(s->status, "snapshot_dropped", fields);
}

static void disable(rspd_snapshots_t *s, const char *why)
{
    s->disabled = 1;
    char q[9000], fields[9100]; /* a path of up to 4 KB, escaped */
    json_quote(why, q, sizeof q);
    snprintf(fields, sizeof fields, "\"reason\": %s", q);
    rspd_status_log(s->status, "snapshots_disabled", fields);
}

/* A renderer process with its end of a new pair on RSPD_RENDER_FD; 0, or -1
 * (logged). */
static int spawn_renderer(rspd_snapshots_t *s)
{
    char size_w[16], size_h[16];
    snprintf(size_w, sizeof size_w, "%d", s->width);
    snprintf(size_h, sizeof size_h, "%d", s->height);
    char *argv[] = {RENDERER_EXE, s->dir, size_w, size_h, s->model_hash, NULL};
    static const int dfl[] = {SIGPIPE};
    const rspd_child_spec_t spec = {.exe = s->exe, .argv = argv, .sock_to = RSPD_RENDER_FD, .extra_fd = -1,
                                    .default_signals = dfl, .n_default_signals = 1};
    pid_t pid = 0;
    char why[4200 + 64];
    if (rspd_child_spawn(&spec, &pid, &s->fd, why, sizeof why)) {
        /* counted as an exit: tried again after the backoff, given up as a
         * renderer that keeps dying is */
        s->fd = -1;
        char q[9000], fields[9100];
        json_quote(why, q, sizeof q);
        snprintf(fields, sizeof fields, "\"reason\": %s", q);
        rspd_status_log(s->status, "renderer_spawn_failed", fields);
        s->backoff.started_us = rsp_clock_us();
        if (rspd_child_backoff_exit(&s->backoff, s->backoff.started_us)) {
            char reason[160];
            snprintf(reason, sizeof reason, "the renderer could not be started %d times in a row",
                     s->backoff.exits_in_row);
            disable(s, reason);
        }
        return -1;
    }
    atomic_store(&s->pid, (int)pid);
    s->backoff.started_us = rsp_clock_us();
    char fields[64];
    snprintf(fields, sizeof fields, "\"pid\": %d", (int)pid);
    rspd_status_log(s->status, "renderer_started", fields);
    return 0;
}

/* The renderer has gone (or is made to): reap it, fail its unanswered jobs,
 * log why, and plan the restart or disable snapshots. */
static void renderer_gone(rspd_snapshots_t *s, int status, int reaped, const char *why)
{
    const pid_t pid = (pid_t)atomic_load(&s->pid);
    if (!reaped)
        status = rspd_child_kill(pid);
    close(s->fd);
    s->fd = -1;
    atomic_store(&s->pid, 0);
    for (int i = 0; i < s->n_inflight; i++) {
        atomic_fetch_add(&s->failed, 1);
        log_failed(s, s->inflight[i].request_id, "the renderer exited before answering");
    }
    const int lost = s->n_inflight;
    s->n_inflight = 0;
    char how[48], fields[300];
    rspd_child_status_fields(status, how, sizeof how);
    snprintf(fields, sizeof fields, "\"pid\": %d, %s, \"unanswered\": %d, \"why\": \"%s\"", (int)pid, how, lost, why);
    rspd_status_log(s->status, "renderer_exited", fields);
    if (rspd_child_backoff_exit(&s->backoff, rsp_clock_us())) {
        char reason[160];
        snprintf(reason, sizeof reason, "the renderer exited %d times in a row, each within %d s of its start",
                 s->backoff.exits_in_row, RSPD_CHILD_STABLE_S);
        disable(s, reason);
    }
}

/* Every reply waiting on the socket: counted and logged. -1 when the
 * renderer has closed its end. */
static int take_replies(rspd_snapshots_t *s)
{
    for (int guard = 0; guard < 4 * RSPD_RENDER_INFLIGHT + 4; guard++) { /* bounded: more waits for the next poll */
        rspd_render_reply_t r;
        const ssize_t k = recv(s->fd, &r, sizeof r, 0);
        if (k == 0)
            return -1;
        if (k < 0)
            return errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR ? 0 : -1;
        r.message[sizeof r.message - 1] = 0;
        if (k != (ssize_t)sizeof r || r.magic != RSPD_RENDER_MAGIC)
            continue; /* not a reply: ignored */
        if (r.seq == 0) {
            if (r.rc) {
                char why[RSPD_RENDER_MESSAGE_LEN + 32];
                snprintf(why, sizeof why, "renderer: %s", r.message);
                disable(s, why);
                return -1;
            }
            continue;
        }
        int i = 0;
        while (i < s->n_inflight && s->inflight[i].seq != r.seq)
            i++;
        if (i == s->n_inflight)
            continue; /* no job of ours */
        const inflight_t job = s->inflight[i];
        s->inflight[i] = s->inflight[--s->n_inflight];
        if (r.rc == 0) {
            atomic_fetch_add(&s->written, 1);
            char q[4500], fields[4700];
            char path[4096 + RSPD_RENDER_NAME_LEN + 2];
            snprintf(path, sizeof path, "%s/%s", s->dir, job.name);
            json_quote(path, q, sizeof q);
            snprintf(fields, sizeof fields, "\"request_id\": %lld, \"path\": %s, \"phase\": %d, \"plan_time\": %.3f",
                     (long long)job.request_id, q, job.phase, job.plan_time);
            rspd_status_log(s->status, "snapshot", fields);
        } else {
            atomic_fetch_add(&s->failed, 1);
            log_failed(s, job.request_id, r.message);
        }
    }
    return 0;
}

/* Hand one job to the renderer, or count it dropped. */
static void submit(rspd_snapshots_t *s, const rspd_snap_job_t *j)
{
    const int64_t count = ++s->count;
    if (s->disabled || s->fd < 0) {
        log_dropped(s, j->request_id, s->disabled ? "snapshots disabled" : "renderer restarting");
        if (s->disabled) /* no renderer at all: a failure, not a momentary drop */
            rspd_status_snapshot_failed(s->status, j->request_id);
        return;
    }
    if (s->n_inflight == RSPD_RENDER_INFLIGHT) {
        log_dropped(s, j->request_id, "renderer busy");
        return;
    }
    make_scene(s, j, count);
    const ssize_t k = send(s->fd, &s->msg, sizeof s->msg, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (k == (ssize_t)sizeof s->msg) {
        inflight_t *f = &s->inflight[s->n_inflight++];
        f->seq = s->msg.seq;
        f->request_id = j->request_id;
        f->phase = j->phase;
        f->plan_time = j->plan_time;
        snprintf(f->name, sizeof f->name, "%s", s->msg.name);
    } else if (k < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        log_dropped(s, j->request_id, "renderer busy");
    } else {
        log_dropped(s, j->request_id, "renderer gone");
        renderer_gone(s, 0, 0, "its socket closed");
    }
}

/* The renderer's state: reaped if it has exited, restarted when due. */
static void tend_renderer(rspd_snapshots_t *s)
{
    if (s->disabled)
        return;
    if (s->fd >= 0) {
        int status = 0;
        const pid_t pid = (pid_t)atomic_load(&s->pid);
        const pid_t w = waitpid(pid, &status, WNOHANG);
        if (w == pid) {
            (void)take_replies(s); /* what it answered before it went */
            renderer_gone(s, status, 1, "exited");
        } else if (take_replies(s) < 0 && !s->disabled) {
            renderer_gone(s, 0, 0, "its socket closed");
        } else if (s->disabled) {
            renderer_gone(s, 0, 0, "it could not render");
        }
        return;
    }
    if (rsp_clock_us() >= s->backoff.next_spawn_us && spawn_renderer(s) == 0)
        atomic_fetch_add(&s->restarts, 1); /* the first one is started by rspd_snapshots_start */
}

static void *thread_main(void *arg)
{
    rspd_snapshots_t *s = arg;
    for (;;) {
        tend_renderer(s);
        rspd_snap_job_t j;
        if (rspd_exec_next_snapshot(s->exec, &j)) {
            if (j.slot >= 0) {
                submit(s, &j);
                atomic_fetch_sub(&s->slots[j.slot].readers, 1);
            }
            continue;
        }
        if (atomic_load(&s->quit))
            break;
        if (s->fd >= 0) {
            struct pollfd p = {.fd = s->fd, .events = POLLIN};
            (void)poll(&p, 1, 20);
        } else {
            struct timespec ts = {0, 20 * 1000000L};
            nanosleep(&ts, NULL);
        }
    }
    /* shutdown: the renderer finishes what it was sent, then sees the end */
    if (s->fd >= 0) {
        (void)shutdown(s->fd, SHUT_WR);
        const int64_t until = rsp_clock_us() + (int64_t)RSPD_RENDER_DRAIN_MS * 1000;
        while (s->fd >= 0 && s->n_inflight > 0 && rsp_clock_us() < until) {
            struct pollfd p = {.fd = s->fd, .events = POLLIN};
            (void)poll(&p, 1, 20);
            if (take_replies(s) < 0)
                break;
        }
        if (s->fd >= 0) {
            (void)rspd_child_reap_within((pid_t)atomic_load(&s->pid), 1000); /* a second for it to see the end */
            for (int i = 0; i < s->n_inflight; i++) {
                atomic_fetch_add(&s->failed, 1);
                log_failed(s, s->inflight[i].request_id, "not rendered before shutdown");
            }
            s->n_inflight = 0;
            close(s->fd);
            s->fd = -1;
            atomic_store(&s->pid, 0);
        }
    }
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
    s->fd = -1;
    snprintf(s->dir, sizeof s->dir, "%s", dir);
    s->width = width;
    s->height = height;
    rsp_model_hash_hex(model, s->model_hash);
    int rc = rsp_data_create(model, &s->data, err);
    if (!rc) {
        /* without a renderer rspd runs on, snapshots disabled (logged) */
        char why[4200];
        if (rspd_child_path(RENDERER_EXE, s->exe, sizeof s->exe))
            disable(s, "cannot find rspd's own executable, next to which " RENDERER_EXE " is");
        else if (access(s->exe, X_OK)) {
            snprintf(why, sizeof why, "no renderer: %s is not an executable", s->exe);
            disable(s, why);
        } else
            (void)spawn_renderer(s); /* a failure is logged and tried again after the backoff */
        if (s->disabled)
            fprintf(stderr, "rspd: snapshots disabled (see the log's snapshots_disabled record)\n");
        if (rspd_thread_create(&s->th, RSPD_STACK_SNAPSHOTS, thread_main, s))
            rc = rsp_err_set(err, RSP_ENOMEM, "rspd: cannot start the snapshot thread");
    }
    if (rc) {
        if (s->fd >= 0)
            renderer_gone(s, 0, 0, "rspd did not start");
        rsp_data_destroy(s->data);
        free(s);
        return rc;
    }
    *out = s;
    return RSP_OK;
}

void rspd_snapshots_stop(rspd_snapshots_t *s)
{
    if (!s || s->stopped)
        return;
    atomic_store(&s->quit, 1);
    pthread_join(s->th, NULL);
    s->stopped = 1;
}

void rspd_snapshots_destroy(rspd_snapshots_t *s)
{
    if (!s)
        return;
    rspd_snapshots_stop(s);
    rsp_data_destroy(s->data);
    free(s);
}

int64_t rspd_snapshots_written(const rspd_snapshots_t *s) { return s ? atomic_load(&s->written) : 0; }
int64_t rspd_snapshots_dropped(const rspd_snapshots_t *s) { return s ? atomic_load(&s->dropped) : 0; }
int64_t rspd_snapshots_failed(const rspd_snapshots_t *s) { return s ? atomic_load(&s->failed) : 0; }
int64_t rspd_snapshots_restarts(const rspd_snapshots_t *s) { return s ? atomic_load(&s->restarts) : 0; }
pid_t rspd_snapshots_renderer_pid(const rspd_snapshots_t *s) { return s ? (pid_t)atomic_load(&s->pid) : 0; }
