/* rspd: the onboard gait planner daemon (issue 5; README "The daemon").
 * Threads: this one (LCM: requests, robot states, statuses, heartbeats, the
 * planner process's records), the setpoint loop (rspd_exec.c, the
 * real-time path) and the snapshots (rspd_snapshots.c), which feed the
 * renderer process rspd-render. The planner runs in the process rspd-plan
 * (rspd_planproc.h, rspd_planner.c), on plan slots in shared memory. */
#define _GNU_SOURCE /* sched_getaffinity, pthread_setaffinity_np */
#include "cli_args.h"
#include "json_out.h"
#include "rsp/rsp_clock.h"
#include "rspd_config.h"
#include "rspd_exec.h"
#include "rspd_guard.h"
#include "rspd_lcm_filter.h"
#include "rspd_memory.h"
#include "rspd_planproc.h"
#include "rspd_request.h"
#include "rspd_snapshots.h"
#include "rspd_status.h"
#include "rspd_tables.h"

#include "rsp_gait_request_t.h"
#include "rsp_heartbeat_t.h"
#include "rsp_robot_state_t.h"

#include <errno.h>
#include <pthread.h>
#include <sched.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

static volatile sig_atomic_t g_quit = 0;
static void on_signal(int sig) { (void)sig; g_quit = 1; }

typedef struct daemon_ctx {
    rspd_config_t cfg;
    rsp_model_t *model;
    rspd_tables_t tables;
    rspd_exec_t *exec;
    rspd_planproc_t *planner;  /* the planner process and the shared plan slots */
    rspd_snapshots_t *snaps;
    rspd_status_store_t status;
    lcm_t *lcm;
    char model_hash[65];
    int64_t requests, rejected, robot_states, hb_seq;
    rspd_senders_t senders;    /* request freshness (LCM thread) */
    rspd_robot_guard_t robot;  /* robot-state trust (LCM thread) */
    long long alarm_logged_at[RSPD_KINDS]; /* per kind, its count when last logged */
    int locked;                /* mlockall succeeded */
} daemon_ctx_t;

/* Wall clock, us since the epoch: what requests' utime is measured against. */
static int64_t epoch_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

/* Answered always; logged by the flood rule (rspd_status.h). */
static void reject(daemon_ctx_t *d, const rsp_gait_request_t *m, const char *reason)
{
    d->rejected++;
    rspd_status_reject(&d->status, m->request_id, m->sender, m->gait, reason);
}

static void reset_robot(daemon_ctx_t *d, const rspd_request_t *r);

static void on_request(const lcm_recv_buf_t *rb, const char *ch, const rsp_gait_request_t *m, void *user)
{
    (void)rb;
    (void)ch;
    daemon_ctx_t *d = user;
    rspd_status_info_t seen;
    if (m->gait == RSP_GAIT_REQUEST_T_GAIT_STOP && m->request_id > 0 && rspd_status_info(&d->status, m->request_id, &seen) &&
        seen.gait == RSP_GAIT_REQUEST_T_GAIT_STOP) {
        /* a stop resent: answered again, and asked again (the loop ignores a
         * stop id it has handled), so a colliding id still stops the robot */
        rspd_status_resend(&d->status, m->request_id);
        rspd_exec_request_stop(d->exec, m->request_id);
        return;
    }
    char fresh_why[256];
    const int fresh = rspd_senders_check(&d->senders, m, epoch_us(), fresh_why, sizeof fresh_why);
    if (fresh == RSPD_REQ_RESEND) {
        /* answered again, never acted on twice; one whose status has left the
         * recent store is answered as handled */
        if (!rspd_status_resend(&d->status, m->request_id)) {
            char why[160];
            snprintf(why, sizeof why, "request %lld was already handled (a resend or a replay)",
                     (long long)m->request_id);
            rspd_status_reject(&d->status, m->request_id, m->sender, m->gait, why);
        }
        return;
    }
    if (fresh == RSPD_REQ_REJECT) {
        d->requests++;
        d->rejected++;
        rspd_status_reject(&d->status, m->request_id, m->sender, m->gait, fresh_why);
        return;
    }
    d->requests++;
    rspd_request_t r;
    char reason[256];
    const rspd_limits_t limits = {.vmax = d->cfg.vmax, .amax = d->cfg.amax};
    if (rspd_request_validate(m, &d->tables, &limits, &r, reason, sizeof reason)) {
        reject(d, m, reason);
        return;
    }
    if (g_quit && r.gait != RSP_GAIT_REQUEST_T_GAIT_STOP) {
        /* while it waits for the planner's last answers: nothing new to plan */
        reject(d, m, "the daemon is shutting down");
        return;
    }
    if (r.gait == RSP_GAIT_REQUEST_T_GAIT_RESET_ROBOT) {
        reset_robot(d, &r);
        return;
    }
    if (r.gait != RSP_GAIT_REQUEST_T_GAIT_STOP && rspd_exec_resync_refused(d->exec)) {
        reject(d, m, "the robot does not hold its setpoint (it left the hold again within 2 s of a resync); "
                     "rsp-send reset-robot once it stands still");
        return;
    }
    rspd_status_info_t info;
    memset(&info, 0, sizeof info);
    info.gait = r.gait;
    char note[160];
    if (r.gait == RSP_GAIT_REQUEST_T_GAIT_STOP)
        snprintf(note, sizeof note, "stop");
    else
        snprintf(note, sizeof note, "%s at %.3f rad/s, %g rad/s^2", rspd_gait_name(r.gait), r.vmax, r.amax);
    rspd_status_report(&d->status, r.id, RSP_PLAN_STATUS_T_STATE_ACCEPTED, note, &info);
    if (r.gait == RSP_GAIT_REQUEST_T_GAIT_STOP) {
        rspd_planproc_cancel(d->planner, r.id);
        rspd_exec_request_stop(d->exec, r.id);
    } else {
        rspd_planproc_submit(d->planner, &r);
    }
}

/* Requests arrive raw and are decoded by rspd_request_decode, which frees
 * what a truncated message allocated (lcm-gen's stub leaks it); one that
 * does not decode is dropped, as the stub drops it. */
static void on_request_raw(const lcm_recv_buf_t *rb, const char *ch, void *user)
{
    rsp_gait_request_t m;
    if (rspd_request_decode(rb->data, rb->data_size, &m))
        return;
    on_request(rb, ch, &m, user);
    rsp_gait_request_t_decode_cleanup(&m);
}

/* Only a plausible state of the robot rspd follows, echoing a recent
 * setpoint, is a sign of life; anything else is counted and logged (the
 * first of each kind, then one in every 1000, so a flood cannot fill the
 * log). */
static void on_robot_state(const lcm_recv_buf_t *rb, const char *ch, const rsp_robot_state_t *m, void *user)
{
    (void)rb;
    (void)ch;
    daemon_ctx_t *d = user;
    char why[200];
    const int64_t window = (int64_t)(d->cfg.rate * 1e-3 * d->cfg.watchdog_ms) + 1;
    const rspd_stream_seq_t stream = {rspd_exec_last_seq(d->exec), rspd_exec_stream_start(d->exec)};
    const int v = rspd_robot_guard_check(&d->robot, d->model, m, stream, window, why, sizeof why);
    if (v != RSPD_STATE_LIVE) {
        const int k = d->robot.last_kind;
        const long long bad = d->robot.by_kind[k];
        if (bad == 1 || bad - d->alarm_logged_at[k] >= 1000) {
            char fields[400], q[300];
            json_quote(why, q, sizeof q);
            snprintf(fields, sizeof fields, "\"kind\": \"%s\", \"reason\": %s, \"refused\": %lld, \"alarms\": %lld",
                     v == RSPD_STATE_ALARM ? "alarm" : "refused", q, (long long)d->robot.refused,
                     (long long)d->robot.alarms);
            rspd_status_log(&d->status, "robot_state", fields);
            d->alarm_logged_at[k] = bad;
        }
        return;
    }
    d->robot_states++;
    rspd_exec_robot_state(d->exec, m->robot_id, m->q, m->body);
}

/* An operator's reset of the robot identity: only while nothing moves. */
static void reset_robot(daemon_ctx_t *d, const rspd_request_t *r)
{
    rspd_exec_stats_t st;
    rspd_exec_get_stats(d->exec, &st);
    if ((st.state != RSP_HEARTBEAT_T_STATE_IDLE && st.state != RSP_HEARTBEAT_T_STATE_HOLDING) ||
        rspd_planproc_busy(d->planner)) {
        d->rejected++;
        rspd_status_report(&d->status, r->id, RSP_PLAN_STATUS_T_STATE_REJECTED,
                           "the robot identity can be reset only while holding with nothing planned", NULL);
        return;
    }
    char fields[120];
    snprintf(fields, sizeof fields, "\"previous_robot_id\": %lld, \"robot_id\": %lld", (long long)d->robot.robot_id,
             (long long)r->robot_id);
    rspd_robot_guard_reset(&d->robot, r->robot_id);
    rspd_exec_reset_hold(d->exec);
    rspd_status_log(&d->status, "robot_reset", fields);
    char note[120];
    if (r->robot_id)
        snprintf(note, sizeof note, "robot identity reset: robot %lld is followed", (long long)r->robot_id);
    else
        snprintf(note, sizeof note, "robot identity reset: the next plausible robot state is followed");
    rspd_status_report(&d->status, r->id, RSP_PLAN_STATUS_T_STATE_DONE, note, NULL);
}

static void heartbeat(daemon_ctx_t *d)
{
    rspd_exec_stats_t st;
    rspd_exec_get_stats(d->exec, &st);
    rsp_heartbeat_t hb;
    memset(&hb, 0, sizeof hb);
    hb.utime = rsp_clock_us();
    hb.seq = ++d->hb_seq;
    char proc[] = "rspd";
    hb.process = proc;
    hb.pid = (int32_t)getpid();
    hb.model_hash = d->model_hash;
    /* planning also until the planner process is ready (requests wait for it) */
    hb.state = (int8_t)(st.state == RSP_HEARTBEAT_T_STATE_IDLE &&
                                (rspd_planproc_busy(d->planner) || !rspd_planproc_ready(d->planner))
                            ? RSP_HEARTBEAT_T_STATE_PLANNING
                            : st.state);
    if (st.state == RSP_HEARTBEAT_T_STATE_IDLE && !rspd_exec_robot_alive(d->exec) && st.setpoints > 0)
        hb.state = RSP_HEARTBEAT_T_STATE_HOLDING;
    hb.request_id = st.request_id;
    hb.num_tables = d->tables.n_files;
    char *names[RSPD_MAX_TABLE_FILES], *hashes[RSPD_MAX_TABLE_FILES];
    for (int i = 0; i < d->tables.n_files; i++) {
        names[i] = d->tables.names[i];
        hashes[i] = d->tables.hashes[i];
    }
    hb.table_names = names;
    hb.table_hashes = hashes;
    hb.requests = d->requests;
    hb.rejected = d->rejected;
    hb.setpoints = st.setpoints;
    hb.robot_id = d->robot.robot_id;
    hb.robot_states_refused = d->robot.refused;
    hb.robot_alarms = d->robot.alarms;
    hb.missed_deadlines = st.missed_deadlines;
    hb.robot_states = d->robot_states;
    rspd_status_counters_t lc;
    rspd_status_get_counters(&d->status, &lc);
    hb.log_write_errors = lc.log_write_errors;
    hb.log_records_dropped = lc.log_dropped;
    hb.snapshot_failures = lc.snapshot_failures;
    hb.planner_restarts = rspd_planproc_restarts(d->planner);
    (void)rsp_heartbeat_t_publish(d->lcm, "RSP_HEARTBEAT", &hb);
    rspd_status_tick(&d->status, 0); /* a rejection summary that is due */
}

static const char *cause_text(const rspd_event_t *ev, char *buf, size_t n, int watchdog_ms)
{
    switch (ev->cause) {
    case RSPD_CAUSE_STOP: snprintf(buf, n, "stopped by request %lld", (long long)ev->by); break;
    case RSPD_CAUSE_PREEMPT: snprintf(buf, n, "preempted by request %lld", (long long)ev->by); break;
    case RSPD_CAUSE_WATCHDOG:
        snprintf(buf, n, "robot state lost (no robot_state_t for %d ms); holding position", watchdog_ms);
        break;
    case RSPD_CAUSE_SHUTDOWN: snprintf(buf, n, "the daemon is shutting down"); break;
    case RSPD_CAUSE_INTERNAL:
        snprintf(buf, n, "the plan could not be sampled or left the robot's limits; braked to rest within amax");
        break;
    case RSPD_CAUSE_PLAN_FAILED: snprintf(buf, n, "planning failed; standing at the plan's start"); break;
    default: snprintf(buf, n, "aborted"); break;
    }
    return buf;
}

static void drain_events(daemon_ctx_t *d, int64_t *executing_id)
{
    /* the planner's records first: a status it sent before its slot went
     * PENDING is in before the start that the slot led to */
    rspd_planproc_poll(d->planner);
    rspd_event_t ev;
    while (rspd_exec_next_event(d->exec, &ev)) {
        char why[160];
        switch (ev.type) {
        case RSPD_EV_STARTED: {
            rspd_planproc_poll(d->planner); /* sent before this event was made */
            *executing_id = ev.id;
            const int st = rspd_status_state(&d->status, ev.id);
            if (st != RSP_PLAN_STATUS_T_STATE_DONE && st != RSP_PLAN_STATUS_T_STATE_ABORTED &&
                st != RSP_PLAN_STATUS_T_STATE_REJECTED) /* never over a final state */
                rspd_status_report(&d->status, ev.id, RSP_PLAN_STATUS_T_STATE_EXECUTING, "", NULL);
            break;
        }
        case RSPD_EV_DONE:
        case RSPD_EV_ABORTED: {
            if (ev.cause == RSPD_CAUSE_PLAN_FAILED) { /* the planner left the reason */
                (void)rspd_status_finish(&d->status, ev.id, RSP_PLAN_STATUS_T_STATE_ABORTED);
                if (*executing_id == ev.id)
                    *executing_id = 0;
                break;
            }
            const int st = ev.type == RSPD_EV_DONE ? RSP_PLAN_STATUS_T_STATE_DONE : RSP_PLAN_STATUS_T_STATE_ABORTED;
            rspd_status_info_t info;
            const int have = rspd_status_info(&d->status, ev.id, &info);
            info.progress = ev.progress;
            rspd_status_report(&d->status, ev.id, st, st == RSP_PLAN_STATUS_T_STATE_DONE ? "completed"
                                                      : cause_text(&ev, why, sizeof why, d->cfg.watchdog_ms),
                               have ? &info : NULL);
            if (*executing_id == ev.id)
                *executing_id = 0;
            break;
        }
        case RSPD_EV_STOP_DONE:
            rspd_status_report(&d->status, ev.id, RSP_PLAN_STATUS_T_STATE_DONE, "stopped; holding", NULL);
            break;
        case RSPD_EV_ROBOT_LOST:
            rspd_status_log(&d->status, "robot_lost", "\"streaming\": false");
            break;
        case RSPD_EV_RESYNC:
            snprintf(why, sizeof why, "\"gap_rad\": %.4f", ev.progress);
            rspd_status_log(&d->status, "resync", why);
            break;
        case RSPD_EV_RESYNC_REFUSED:
            snprintf(why, sizeof why, "\"gap_rad\": %.4f, \"reason\": \"the robot left the hold again within %.1f s "
                     "of a resync: it does not hold its setpoint; the hold stays\"", ev.progress, RSPD_RESYNC_SETTLE_S);
            rspd_status_log(&d->status, "resync_refused", why);
            break;
        default:
            break;
        }
    }
}

/* The setpoint loop's CPU by --rt-cpu, -1 for none, -2 for a CPU rspd may
 * not use (start-up is refused: a named CPU is a decision): this thread, and with it
 * every thread and process started from here, is kept off it (the loop
 * pins itself there, rspd_exec_set_cpu). */
static int choose_rt_cpu(const rspd_config_t *c)
{
    cpu_set_t allowed;
    if (c->rt_cpu == RSPD_RT_CPU_NONE || sched_getaffinity(0, sizeof allowed, &allowed) != 0)
        return -1;
    int cpu = c->rt_cpu;
    if (cpu == RSPD_RT_CPU_AUTO) {
        if (CPU_COUNT(&allowed) < 2)
            return -1; /* one CPU: nothing to keep apart */
        for (int i = 0; i < CPU_SETSIZE; i++)
            if (CPU_ISSET(i, &allowed))
                cpu = i;
    } else if (cpu >= CPU_SETSIZE || !CPU_ISSET(cpu, &allowed)) {
        fprintf(stderr, "rspd: --rt-cpu %d is not a CPU this process may use\n", cpu);
        return -2;
    }
    cpu_set_t rest = allowed;
    CPU_CLR(cpu, &rest);
    if (CPU_COUNT(&rest) > 0 && pthread_setaffinity_np(pthread_self(), sizeof rest, &rest) != 0) {
        fprintf(stderr, "rspd: cannot keep the other threads off CPU %d; the setpoint loop is not pinned\n", cpu);
        return -1;
    }
    return cpu;
}

static int make_dir(const char *dir)
{
    if (mkdir(dir, 0775) == 0 || errno == EEXIST) {
        struct stat st;
        return stat(dir, &st) == 0 && S_ISDIR(st.st_mode) && access(dir, W_OK) == 0 ? 0 : -1;
    }
    return -1;
}

/* Memory lock, model, log dir, tables, LCM, status log, setpoint loop,
 * planner and snapshots, in that order. 0, or 1 after printing why. */
static int start_up(daemon_ctx_t *d)
{
    /* code, static data (the plan slots' metadata) locked and resident
     * before anything is allocated; later memory as it is touched
     * (rspd_memory.h; needs CAP_IPC_LOCK or a memlock limit) */
    d->locked = rspd_lock_memory() == 0;
    if (!d->cfg.lcm_url[0] && getenv("LCM_DEFAULT_URL"))
        snprintf(d->cfg.lcm_url, sizeof d->cfg.lcm_url, "%s", getenv("LCM_DEFAULT_URL"));
    rsp_model_params_t mp;
    rsp_model_params_default(&mp);
    rsp_err_t err;
    if (rsp_model_create(&mp, &d->model, &err)) {
        fprintf(stderr, "rspd: cannot build the robot model: %s\n", err.message);
        return 1;
    }
    rsp_model_hash_hex(d->model, d->model_hash);
    if (make_dir(d->cfg.log_dir)) {
        fprintf(stderr, "rspd: the log dir %s cannot be created or written\n", d->cfg.log_dir);
        return 1;
    }
    if (rspd_tables_load(d->model, d->cfg.tables, &d->tables, &err)) {
        fprintf(stderr, "rspd: refusing to start: %s\n", err.message);
        rsp_model_destroy(d->model);
        return 1;
    }
    /* validated and hashed: the planner process plans from its own copy,
     * checked against these hashes, and rspd keeps none (its peak memory is
     * the loading, before the plan slots are mapped) */
    rspd_tables_drop_data(&d->tables);
    d->lcm = lcm_create(d->cfg.lcm_url[0] ? d->cfg.lcm_url : NULL);
    if (!d->lcm) {
        fprintf(stderr, "rspd: LCM could not start on %s\n", d->cfg.lcm_url[0] ? d->cfg.lcm_url : "the default URL");
        rspd_tables_close(&d->tables);
        rsp_model_destroy(d->model);
        return 1;
    }
    char log_path[4200], why[300];
    snprintf(log_path, sizeof log_path, "%s/requests.jsonl", d->cfg.log_dir);
    if (rspd_status_init(&d->status, d->lcm, log_path, why, sizeof why)) {
        fprintf(stderr, "rspd: %s\n", why);
        return 1;
    }
    const rspd_limits_t limits = {.vmax = d->cfg.vmax, .amax = d->cfg.amax};
    const int rt_cpu = choose_rt_cpu(&d->cfg);
    if (rt_cpu == -2)
        return 1;
    /* the planner process first: spawned off this thread's CPUs, it loads
     * the tables while the rest starts */
    int rc = rspd_planproc_start(d->model, &d->tables, d->cfg.tables, d->cfg.polish_budget, &limits, &d->status,
                                 &d->planner, &err);
    rspd_slot_t *slots = rc ? NULL : rspd_planproc_slots(d->planner);
    if (!rc)
        rc = rspd_exec_create(d->model, d->cfg.lcm_url, d->cfg.rate, d->cfg.watchdog_ms, slots, &d->exec, &err);
    if (!rc) {
        rspd_exec_set_cpu(d->exec, rt_cpu);
        rspd_planproc_set_exec(d->planner, d->exec);
    }
    if (!rc)
        rc = rspd_snapshots_start(d->model, d->exec, slots, &d->status, d->cfg.log_dir, d->cfg.snapshot_width,
                                  d->cfg.snapshot_height, &d->snaps, &err);
    if (!rc)
        rc = rspd_exec_start(d->exec, &err);
    if (rc) {
        fprintf(stderr, "rspd: %s\n", err.message);
        return 1;
    }
    return 0;
}

/* The start record: the configuration and every table file's hash. The URL,
 * directory and file names are the operator's: escaped. */
static void log_start(daemon_ctx_t *d)
{
    static char fields[16000];
    char url[1100], dir[8300], name[140];
    json_quote(d->cfg.lcm_url, url, sizeof url);
    json_quote(d->cfg.tables, dir, sizeof dir);
    int off = snprintf(fields, sizeof fields, "\"pid\": %d, \"lcm_url\": %s, \"tables\": %s, \"rate\": %g, "
                                              "\"amax\": %g, \"model_hash\": \"%s\", \"files\": [",
                       (int)getpid(), url, dir, d->cfg.rate, d->cfg.amax, d->model_hash);
    for (int i = 0; i < d->tables.n_files && off < (int)sizeof fields - 300; i++) {
        json_quote(d->tables.names[i], name, sizeof name);
        off += snprintf(fields + off, sizeof fields - (size_t)off, "%s{\"name\": %s, \"sha256\": \"%s\"}",
                        i ? ", " : "", name, d->tables.hashes[i]);
    }
    snprintf(fields + off, sizeof fields - (size_t)off, "]");
    rspd_status_log(&d->status, "start", fields);
    fprintf(stderr, "rspd: running (pid %d, %d table files from %s, %.0f Hz, amax %g rad/s^2)\n", (int)getpid(),
            d->tables.n_files, d->cfg.tables, d->cfg.rate, d->cfg.amax);
}

/* The LCM thread's loop: messages, the setpoint loop's events, the 1 Hz
 * heartbeat and the executing plan's progress; on SIGINT/SIGTERM the stop,
 * until the setpoint loop has finished and every request has its answer
 * (15 s at most). */
static void run(daemon_ctx_t *d)
{
    int64_t next_hb = rsp_clock_us(), next_status = rsp_clock_us(), executing = 0, quit_at = 0;
    const int64_t status_period = (int64_t)(1e6 / d->cfg.status_hz);
    for (;;) {
        const int r = lcm_handle_timeout(d->lcm, rspd_planproc_poll_ms(d->planner));
        if (r < 0 && !g_quit && errno != EINTR) {
            fprintf(stderr, "rspd: LCM receive failed; shutting down\n");
            g_quit = 1;
        }
        drain_events(d, &executing);
        const int64_t now = rsp_clock_us();
        if (now >= next_hb) {
            heartbeat(d);
            next_hb += 1000000;
        }
        if (executing && now >= next_status) {
            rspd_exec_stats_t st;
            rspd_exec_get_stats(d->exec, &st);
            if (st.request_id == executing)
                (void)rspd_status_progress(&d->status, executing, st.progress);
            next_status = now + status_period;
        }
        if (g_quit && !quit_at) {
            quit_at = now;
            rspd_planproc_cancel(d->planner, 0);
            rspd_exec_quit(d->exec);
        }
        /* the child's answers to the cancel are awaited too (a request it
         * is planning ends ABORTED with its reason), RSPD_PLAN_QUIT_MS at most */
        if (quit_at && ((rspd_exec_finished(d->exec) &&
                         (!rspd_planproc_unsettled(d->planner) || now - quit_at > RSPD_PLAN_QUIT_MS * 1000LL)) ||
                        now - quit_at > 15000000))
            break;
    }
    rspd_exec_join(d->exec);
    drain_events(d, &executing);
    rspd_planproc_abort_unsettled(d->planner, "the daemon is shutting down (while planning)");
    heartbeat(d);
}

/* The exit record (the setpoint loop's statistics) and the teardown. */
static void shut_down(daemon_ctx_t *d)
{
    rspd_snapshots_stop(d->snaps); /* its counters final */
    const long long snaps_written = (long long)rspd_snapshots_written(d->snaps);
    const long long planner_restarts = (long long)rspd_planproc_restarts(d->planner),
                    planner_bad = (long long)rspd_planproc_bad_records(d->planner),
                    planner_bad_plans = (long long)rspd_planproc_bad_plans(d->planner);
    const int slots_locked = rspd_planproc_locked(d->planner);
    rspd_planproc_destroy(d->planner);
    rspd_exec_stats_t st;
    rspd_exec_get_stats(d->exec, &st);
    rspd_status_tick(&d->status, 1); /* the last rejection summary before the exit record */
    rspd_status_counters_t lc;
    rspd_status_get_counters(&d->status, &lc);
    char fields[2000];
    snprintf(fields, sizeof fields,
             "\"setpoints\": %lld, \"missed_deadlines\": %lld, \"latency_p50_us\": %.1f, \"latency_p99_us\": %.1f, "
             "\"latency_max_us\": %.1f, \"step_max_us\": %.1f, \"publish_max_us\": %.1f, \"snapshots\": %lld, "
             "\"snapshot_drops\": %lld, \"requests\": %lld, \"rejected\": %lld, \"robot_states\": %lld, "
             "\"sched_fifo\": %s, \"rt_cpu\": %d, \"mlockall\": %s, \"log_write_errors\": %lld, "
             "\"log_short_writes\": %lld, \"log_records_dropped\": %lld, \"rejections_aggregated\": %lld, "
             "\"snapshot_failures\": %lld, \"snapshots_dropped\": %lld, \"snapshots_failed\": %lld, "
             "\"renderer_restarts\": %lld, \"planner_restarts\": %lld, \"planner_records_refused\": %lld, "
             "\"planner_plans_refused\": %lld, \"plan_slots_bytes\": %zu, \"plan_slots_locked\": %s, "
             "\"plan_faults\": %lld",
             (long long)st.setpoints, (long long)st.missed_deadlines, st.lat_p50_us, st.lat_p99_us, st.lat_max_us,
             st.step_max_us, st.publish_max_us, snaps_written, (long long)st.snapshot_drops, (long long)d->requests,
             (long long)d->rejected, (long long)d->robot_states, st.realtime ? "true" : "false", st.pinned_cpu,
             d->locked ? "true" : "false", lc.log_write_errors, lc.log_short_writes, lc.log_dropped,
             lc.rejections_aggregated, lc.snapshot_failures, (long long)rspd_snapshots_dropped(d->snaps),
             (long long)rspd_snapshots_failed(d->snaps), (long long)rspd_snapshots_restarts(d->snaps), planner_restarts,
             planner_bad, planner_bad_plans, rspd_planproc_shared_bytes(), slots_locked ? "true" : "false",
             (long long)st.plan_faults);
    rspd_snapshots_destroy(d->snaps);
    rspd_status_log(&d->status, "exit", fields);
    fprintf(stderr, "rspd: exit {%s}\n", fields);
    rspd_exec_destroy(d->exec);
    rspd_status_close(&d->status);
}

int main(int argc, char **argv)
{
    if (cli_version("rspd", argc, argv))
        return 0;
    static daemon_ctx_t d; /* large (plan slots' metadata); zeroed */
    const int prc = rspd_config_parse(&d.cfg, argc, argv);
    if (prc)
        return prc > 0 ? 0 : 2;
    if (start_up(&d))
        return 1;
    lcm_subscription_t *sr = lcm_subscribe(d.lcm, "RSP_GAIT_REQUEST", on_request_raw, &d);
    rsp_robot_state_t_subscription_t *ss = rsp_robot_state_t_subscribe(d.lcm, "RSP_ROBOT_STATE", on_robot_state, &d);
    if (!sr || !ss) {
        fprintf(stderr, "rspd: LCM subscriptions failed\n");
        return 1;
    }
    lcm_subscription_set_queue_capacity(sr, 100);
    rsp_robot_state_t_subscription_set_queue_capacity(ss, 1000);
    /* liblcm's reassembly is bounded by what the kernel lets through */
    char why[300], fields[400];
    const int nf = rspd_lcm_filter_fragments(d.cfg.lcm_url, why, sizeof why);
    if (nf < 0) {
        fprintf(stderr, "rspd: %s\n", why);
        return 1;
    }
    snprintf(fields, sizeof fields, "\"sockets\": %d, \"max_message_bytes\": %d", nf, RSPD_LCM_MAX_MESSAGE);
    rspd_status_log(&d.status, "lcm_filter", fields);
    if (cli_on_stop_signals(on_signal)) {
        cli_error("rspd", "cannot install the SIGINT/SIGTERM handlers");
        return 1;
    }
    log_start(&d);
    run(&d);
    shut_down(&d);
    lcm_unsubscribe(d.lcm, sr);
    rsp_robot_state_t_unsubscribe(d.lcm, ss);
    lcm_destroy(d.lcm);
    rspd_tables_close(&d.tables);
    rsp_model_destroy(d.model);
    return 0;
}
