/* rsp-send: the operator tool of the daemon (rspd) over LCM.
 *   rsp-send --gait crawl|two-at-a-time|auto (--cycles N | --distance M) --vmax V
 *            [--amax A] [--step-height H] [--step-length L] [--family F] [--no-polish] [--cycle moving|paper]
 *            [--snapshots none|start|phases] [--timeout SEC] [--wait-ready SEC]
 *            [--lcm-url URL] [--json]
 *   rsp-send stop [--timeout SEC] [--wait-ready SEC] [--lcm-url URL] [--json]
 *   rsp-send reset-robot [--robot-id ID] [--timeout SEC] [--wait-ready SEC] [--lcm-url URL] [--json]
 *   rsp-send --watch [--timeout SEC] [--lcm-url URL] [--json]
 *
 * Protocol (lcmtypes/gait_request_t.lcm, plan_status_t.lcm): the request
 * goes out on RSP_GAIT_REQUEST with a fresh request_id, again every 0.5 s
 * until a plan_status_t with that id is heard on RSP_PLAN_STATUS (udpm is
 * lossy; the daemon ignores resends of an id it has seen and re-publishes the
 * latest status for it). Then every status of the id is printed until DONE
 * (exit 0), REJECTED or ABORTED (exit 1) or the timeout (exit 3). Readiness
 * (--wait-ready) is a heartbeat_t from process "rspd" on RSP_HEARTBEAT, never
 * a sleep. While it runs, rsp-send beats on RSP_HEARTBEAT itself (process
 * "rsp-send", 1 Hz) except in --watch, which only listens.
 * The value ranges are those rspd accepts (daemon/rspd_request.c), so a
 * request it would reject for its numbers fails here with exit 2; the one
 * exception is an --amax above the daemon's own limit (rspd --amax), which
 * only the daemon knows and rejects.
 * Exit codes: 0 ok, 1 runtime failure / rejected / aborted, 2 bad arguments,
 * 3 timeout. */
#include <errno.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <lcm/lcm.h>

#include "cli_args.h"
#include "rsp/rsp_clock.h"
#include "json_out.h"
#include "rsp/rsp_model.h"
#include "rsp/rsp_time_scaling.h"
#include "rsp_gait_request_t.h"
#include "rsp_heartbeat_t.h"
#include "rsp_plan_status_t.h"

static const char *PROG = "rsp-send";

#define CH_REQUEST "RSP_GAIT_REQUEST"
#define CH_STATUS "RSP_PLAN_STATUS"
#define CH_HEARTBEAT "RSP_HEARTBEAT"
#define EXIT_TIMEOUT 3
#define RESEND_US 500000

static void usage(FILE *o)
{
    fprintf(o,
            "usage: rsp-send --gait crawl|two-at-a-time|auto (--cycles N | --distance M) --vmax V\n"
            "                [--amax A] [--step-height H] [--step-length L] [--family F] [--no-polish]\n"
            "                [--cycle moving|paper] [--snapshots none|start|phases] [--timeout SEC] [--wait-ready SEC]\n"
            "                [--lcm-url URL] [--json]\n"
            "       rsp-send stop [--timeout SEC] [--wait-ready SEC] [--lcm-url URL] [--json]\n"
            "       rsp-send reset-robot [--robot-id ID] [--timeout SEC] [--wait-ready SEC] [--lcm-url URL] [--json]\n"
            "       rsp-send --watch [--timeout SEC] [--lcm-url URL] [--json]\n"
            "  Sends a gait request to rspd (RSP_GAIT_REQUEST): walk N (1..%d) gait cycles or\n"
            "  M (0, %g] metres forward under the joint-speed limit V in [%g, %g] rad/s\n"
            "  and the joint-acceleration limit A: 0 (default) for the daemon's own limit\n"
            "  (rspd --amax), else in [%g, %g] rad/s^2 and at most the daemon's limit.\n"
            "  H is the step height in [%g, %g] m (default the daemon's %g), L the step\n"
            "  length in (0, %g] m (default: the planner picks the fastest), F the IK family\n"
            "  1..8 (default the gait's), --no-polish skips the crawl's Ipopt polish,\n"
            "  --cycle the crawl's cycle: moving (default: the body moves during the swings\n"
            "  too) or paper (only with four feet down, the paper's Fig. 6),\n"
            "  --snapshots asks for PNG snapshots (default none).\n"
            "  The request is resent every 0.5 s until the daemon answers on RSP_PLAN_STATUS;\n"
            "  then every status of the request is printed (one line each, JSON lines with\n"
            "  --json) until it is DONE (exit 0), REJECTED or ABORTED (exit 1), or --timeout\n"
            "  SEC passes (default 120; exit 3). --wait-ready SEC first waits up to SEC for\n"
            "  a heartbeat of process \"rspd\" (exit 3 if none).\n"
            "  stop: ends the current plan with a smooth stop; exit 0 once the daemon\n"
            "  reports the stop request DONE.\n"
            "  reset-robot: rspd forgets the robot it follows (only while holding) and follows robot ID\n"
            "  (robot_state_t.robot_id, > 0: no other source can be latched meanwhile), or without\n"
            "  --robot-id the next plausible robot state it hears: after a robot restarted, or was replaced.\n"
            "  Requests carry the sender \"rsp-send@HOST:PID\" and the wall-clock utime, which rspd\n"
            "  checks for freshness (gait_request_t).\n"
            "  --watch: prints every heartbeat on RSP_HEARTBEAT (process, pid, state,\n"
            "  request, tables, counters) until --timeout SEC (default: until SIGINT); exit 0.\n"
            "  --lcm-url defaults to LCM's default (LCM_DEFAULT_URL).\n"
            "  Exit status: 0 ok, 1 runtime failure or rejected/aborted, 2 bad arguments,\n"
            "  3 timeout.\n",
            RSP_GAIT_REQUEST_T_CYCLES_MAX, RSP_GAIT_REQUEST_T_DISTANCE_MAX, RSP_GAIT_REQUEST_T_VMAX_MIN,
            RSP_GAIT_REQUEST_T_VMAX_MAX, RSP_AMAX_MIN, RSP_AMAX_MAX, RSP_GAIT_REQUEST_T_STEP_HEIGHT_MIN,
            RSP_GAIT_REQUEST_T_STEP_HEIGHT_MAX, RSP_GAIT_REQUEST_T_STEP_HEIGHT_DEFAULT,
            RSP_GAIT_REQUEST_T_STEP_LENGTH_MAX);
}

enum mode { MODE_SEND, MODE_STOP, MODE_RESET, MODE_WATCH };

typedef struct opts {
    enum mode mode;
    int gait;          /* RSP_GAIT_REQUEST_T_GAIT_* or 0 */
    int cycles;        /* 0 if not given */
    double distance;   /* 0 if not given */
    double vmax;       /* 0 if not given */
    double amax;       /* 0: the daemon's default */
    double step_height, step_length;
    int family;
    int polish, crawl_cycle;
    int snapshots;
    double timeout;    /* s; < 0: none given */
    double wait_ready; /* s; < 0: no wait */
    long long robot_id; /* reset-robot --robot-id, 0: none given */
    const char *url;
    int json;
    const char *gait_flag; /* first gait-only flag seen (for stop/--watch errors) */
} opts_t;

static volatile sig_atomic_t g_stop = 0;
static void on_signal(int sig)
{
    (void)sig;
    g_stop = 1;
}

/* A number > 0 and <= hi after the flag. */
static int take_positive(int argc, char **argv, int *i, double *out, double hi, const char *unit)
{
    const char *flag = argv[*i];
    double v;
    if (cli_take_double(PROG, argc, argv, i, &v))
        return -1;
    if (!(v > 0 && v <= hi)) {
        cli_error(PROG, "%s expects a value in (0, %g] %s, got %g", flag, hi, unit, v);
        return -1;
    }
    *out = v;
    return 0;
}

/* The request's own flags (gait and values) at argv[*i]: 1 when taken (and
 * *i advanced), 0 when argv[*i] is not one of them, -1 after an error. */
static int parse_request_flag(int argc, char **argv, int *i, opts_t *o, int *have_gait)
{
    const char *a = argv[*i];
    if (cli_is_flag(a, "--gait")) {
        const char *v;
        if (cli_take_string(PROG, argc, argv, i, &v))
            return -1;
        if (!strcmp(v, "crawl"))
            o->gait = RSP_GAIT_REQUEST_T_GAIT_CRAWL;
        else if (!strcmp(v, "two-at-a-time"))
            o->gait = RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME;
        else if (!strcmp(v, "auto"))
            o->gait = RSP_GAIT_REQUEST_T_GAIT_AUTO;
        else {
            cli_error(PROG, "--gait expects crawl, two-at-a-time or auto, got '%s'", v);
            return -1;
        }
        *have_gait = 1;
    } else if (cli_is_flag(a, "--cycles")) {
        if (cli_take_int_in(PROG, argc, argv, i, &o->cycles, 1, RSP_GAIT_REQUEST_T_CYCLES_MAX))
            return -1;
    } else if (cli_is_flag(a, "--distance")) {
        if (take_positive(argc, argv, i, &o->distance, RSP_GAIT_REQUEST_T_DISTANCE_MAX, "m"))
            return -1;
    } else if (cli_is_flag(a, "--vmax")) {
        if (cli_take_double_in(PROG, argc, argv, i, &o->vmax, RSP_GAIT_REQUEST_T_VMAX_MIN, RSP_GAIT_REQUEST_T_VMAX_MAX))
            return -1;
    } else if (cli_is_flag(a, "--amax")) {
        if (cli_take_double(PROG, argc, argv, i, &o->amax))
            return -1;
        if (!(o->amax == 0.0 || (o->amax >= RSP_AMAX_MIN && o->amax <= RSP_AMAX_MAX))) {
            cli_error(PROG, "--amax expects 0 (the daemon's limit) or a value in [%g, %g] rad/s^2, got %g",
                      RSP_AMAX_MIN, RSP_AMAX_MAX, o->amax);
            return -1;
        }
    } else if (cli_is_flag(a, "--step-height")) {
        if (cli_take_double_in(PROG, argc, argv, i, &o->step_height, RSP_GAIT_REQUEST_T_STEP_HEIGHT_MIN,
                               RSP_GAIT_REQUEST_T_STEP_HEIGHT_MAX))
            return -1;
    } else if (cli_is_flag(a, "--step-length")) {
        if (take_positive(argc, argv, i, &o->step_length, RSP_GAIT_REQUEST_T_STEP_LENGTH_MAX, "m"))
            return -1;
    } else if (cli_is_flag(a, "--family")) {
        if (cli_take_int_in(PROG, argc, argv, i, &o->family, 1, 8))
            return -1;
    } else if (cli_is_flag(a, "--no-polish")) {
        o->polish = 0;
        (*i)++;
    } else if (cli_is_flag(a, "--cycle")) {
        const char *v;
        if (cli_take_string(PROG, argc, argv, i, &v))
            return -1;
        if (!strcmp(v, "moving"))
            o->crawl_cycle = RSP_GAIT_REQUEST_T_CRAWL_CYCLE_MOVING;
        else if (!strcmp(v, "paper"))
            o->crawl_cycle = RSP_GAIT_REQUEST_T_CRAWL_CYCLE_PAPER;
        else {
            cli_error(PROG, "--cycle expects moving or paper, got '%s'", v);
            return -1;
        }
    } else if (cli_is_flag(a, "--snapshots")) {
        const char *v;
        if (cli_take_string(PROG, argc, argv, i, &v))
            return -1;
        if (!strcmp(v, "none"))
            o->snapshots = RSP_GAIT_REQUEST_T_SNAPSHOT_NONE;
        else if (!strcmp(v, "start"))
            o->snapshots = RSP_GAIT_REQUEST_T_SNAPSHOT_START;
        else if (!strcmp(v, "phases"))
            o->snapshots = RSP_GAIT_REQUEST_T_SNAPSHOT_PHASES;
        else {
            cli_error(PROG, "--snapshots expects none, start or phases, got '%s'", v);
            return -1;
        }
    } else {
        return 0;
    }
    return 1;
}

static int parse_args(int argc, char **argv, opts_t *o)
{
    memset(o, 0, sizeof *o);
    o->mode = MODE_SEND;
    o->polish = 1;
    o->crawl_cycle = RSP_GAIT_REQUEST_T_CRAWL_CYCLE_MOVING;
    o->timeout = -1;
    o->wait_ready = -1;
    int i = 1, have_gait = 0;
    if (argc > 1 && !strcmp(argv[1], "stop")) {
        o->mode = MODE_STOP;
        i = 2;
    } else if (argc > 1 && !strcmp(argv[1], "reset-robot")) {
        o->mode = MODE_RESET;
        i = 2;
    }
    while (i < argc) {
        const char *a = argv[i];
        const int taken = parse_request_flag(argc, argv, &i, o, &have_gait);
        if (taken < 0)
            return -1;
        if (taken && !o->gait_flag)
            o->gait_flag = a; /* for stop's and --watch's error */
        if (taken)
            continue;
        if (cli_is_flag(a, "--timeout")) {
            if (take_positive(argc, argv, &i, &o->timeout, 86400.0, "s"))
                return -1;
        } else if (cli_is_flag(a, "--wait-ready")) {
            if (take_positive(argc, argv, &i, &o->wait_ready, 86400.0, "s"))
                return -1;
        } else if (cli_is_flag(a, "--lcm-url")) {
            if (cli_take_string(PROG, argc, argv, &i, &o->url))
                return -1;
            if (!o->url[0]) {
                cli_error(PROG, "--lcm-url expects a non-empty URL");
                return -1;
            }
        } else if (cli_is_flag(a, "--robot-id")) {
            const char *v = NULL;
            if (cli_take_string(PROG, argc, argv, &i, &v))
                return -1;
            char *end = NULL;
            errno = 0;
            const long long id = strtoll(v, &end, 10);
            if (o->mode != MODE_RESET || errno || end == v || *end || id <= 0) {
                cli_error(PROG, "--robot-id takes a robot id > 0 and goes with reset-robot, got '%s'", v);
                return -1;
            }
            o->robot_id = id;
        } else if (cli_is_flag(a, "--json")) {
            o->json = 1;
            i++;
        } else if (cli_is_flag(a, "--watch")) {
            if (o->mode == MODE_STOP || o->mode == MODE_RESET) {
                cli_error(PROG, "%s and --watch are exclusive", o->mode == MODE_STOP ? "stop" : "reset-robot");
                return -1;
            }
            o->mode = MODE_WATCH;
            i++;
        } else if (!strcmp(a, "stop") || !strcmp(a, "reset-robot")) {
            cli_error(PROG, "'%s' must be the first argument", a);
            return -1;
        } else {
            cli_error(PROG, "unknown argument '%s' (see --help)", a);
            return -1;
        }
    }
    if (o->mode != MODE_SEND) {
        if (o->gait_flag) {
            cli_error(PROG, "%s does not take %s",
                      o->mode == MODE_STOP ? "stop" : o->mode == MODE_RESET ? "reset-robot" : "--watch", o->gait_flag);
            return -1;
        }
        if (o->mode == MODE_WATCH && o->wait_ready >= 0) {
            cli_error(PROG, "--watch does not take --wait-ready");
            return -1;
        }
        return 0;
    }
    if (!have_gait) {
        cli_error(PROG, "--gait crawl|two-at-a-time|auto is required (or 'stop', or --watch; see --help)");
        return -1;
    }
    if (o->cycles && o->distance > 0) {
        cli_error(PROG, "--cycles and --distance are exclusive: give one");
        return -1;
    }
    if (!o->cycles && !(o->distance > 0)) {
        cli_error(PROG, "--cycles N or --distance M is required");
        return -1;
    }
    if (!(o->vmax > 0)) {
        cli_error(PROG, "--vmax V (rad/s) is required");
        return -1;
    }
    return 0;
}

static const char *status_state_name(int s)
{
    static const char *const names[] = {"?", "ACCEPTED", "PLANNING", "EXECUTING", "DONE", "REJECTED", "ABORTED"};
    return s >= 1 && s <= 6 ? names[s] : "UNKNOWN";
}

static const char *beat_state_name(int s)
{
    static const char *const names[] = {"none", "IDLE", "PLANNING", "EXECUTING", "STOPPING", "HOLDING"};
    return s >= 0 && s <= 5 ? names[s] : "UNKNOWN";
}

static const char *gait_name(int g)
{
    switch (g) {
    case RSP_GAIT_REQUEST_T_GAIT_CRAWL:
        return "crawl";
    case RSP_GAIT_REQUEST_T_GAIT_TWO_AT_A_TIME:
        return "two-at-a-time";
    case RSP_GAIT_REQUEST_T_GAIT_AUTO:
        return "auto";
    case RSP_GAIT_REQUEST_T_GAIT_STOP:
        return "stop";
    case RSP_GAIT_REQUEST_T_GAIT_RESET_ROBOT:
        return "reset-robot";
    case 0:
        return "none";
    default:
        return "unknown";
    }
}

typedef struct session {
    opts_t *o;
    int64_t request_id;
    int heard;             /* a status of our id arrived */
    int final_state;       /* DONE/REJECTED/ABORTED once seen, else 0 */
    int last_state;
    int64_t last_utime;
    int printed;
    int io_error;
    /* readiness */
    int rspd_seen;
    int32_t rspd_pid;
    char rspd_hash[65];
} session_t;

static void print_status(session_t *s, const rsp_plan_status_t *m)
{
    if (s->o->json) {
        json_t w;
        json_init(&w, stdout);
        json_begin_object(&w);
        json_field_int(&w, "request_id", m->request_id);
        json_field_int(&w, "utime", m->utime);
        json_field_string(&w, "state", status_state_name(m->state));
        json_field_string(&w, "reason", m->reason);
        json_field_string(&w, "gait", gait_name(m->gait));
        json_field_number(&w, "speed_ftmin", m->speed_ftmin);
        json_field_number(&w, "speed_mps", m->speed_mps);
        json_field_number(&w, "step_length", m->step_length);
        json_field_number(&w, "stride", m->stride);
        json_field_int(&w, "cycles", m->cycles);
        json_field_number(&w, "duration", m->duration);
        json_key(&w, "phase_times");
        json_number_array(&w, m->phase_times, m->num_phases > 0 ? m->num_phases : 0);
        json_field_number(&w, "planning_time", m->planning_time);
        json_field_bool(&w, "polished", m->polished);
        json_field_number(&w, "peak_joint_speed", m->peak_joint_speed);
        json_field_number(&w, "amax", m->amax);
        json_field_number(&w, "limit_use", m->limit_use);
        json_field_number(&w, "progress", m->progress);
        json_field_int(&w, "snapshot_failures", m->snapshot_failures);
        json_field_int(&w, "log_records_lost", m->log_records_lost);
        json_end_object(&w);
        json_newline(&w);
    } else {
        printf("request %lld: %s", (long long)m->request_id, status_state_name(m->state));
        if (m->reason && m->reason[0])
            printf(" (%s)", m->reason);
        if (m->gait)
            printf(", gait %s", gait_name(m->gait));
        if (m->speed_mps > 0 || m->num_phases > 0) {
            printf(", speed %.2f ft/min (%.4f m/s), step %.3f m, stride %.3f m, %d cycles in %.2f s, phases",
                   m->speed_ftmin, m->speed_mps, m->step_length, m->stride, m->cycles, m->duration);
            for (int k = 0; k < m->num_phases; k++)
                printf(" %.3f", m->phase_times[k]);
            printf(" s, planning %.3f s, polished %s, peak %.3f rad/s, amax %g rad/s^2, limit use %.3f",
                   m->planning_time, m->polished ? "yes" : "no", m->peak_joint_speed, m->amax, m->limit_use);
        }
        printf(", progress %.0f%%", 100.0 * m->progress);
        if (m->snapshot_failures > 0 || m->log_records_lost > 0)
            printf(", snapshot failures %d, log records lost %d", (int)m->snapshot_failures, (int)m->log_records_lost);
        printf("\n");
    }
    if (fflush(stdout) != 0 || ferror(stdout))
        s->io_error = 1;
}

static void on_status(const lcm_recv_buf_t *rbuf, const char *channel, const rsp_plan_status_t *m, void *user)
{
    (void)rbuf;
    (void)channel;
    session_t *s = user;
    if (m->request_id != s->request_id || s->final_state)
        return;
    s->heard = 1;
    /* A re-published status (the answer to a resend) is not news. */
    if (s->printed && m->utime == s->last_utime && m->state == s->last_state)
        return;
    s->printed = 1;
    s->last_utime = m->utime;
    s->last_state = m->state;
    print_status(s, m);
    if (m->state == RSP_PLAN_STATUS_T_STATE_DONE || m->state == RSP_PLAN_STATUS_T_STATE_REJECTED ||
        m->state == RSP_PLAN_STATUS_T_STATE_ABORTED)
        s->final_state = m->state;
}

static void on_beat_ready(const lcm_recv_buf_t *rbuf, const char *channel, const rsp_heartbeat_t *m, void *user)
{
    (void)rbuf;
    (void)channel;
    session_t *s = user;
    if (s->rspd_seen || !m->process || strcmp(m->process, "rspd") != 0)
        return;
    s->rspd_seen = 1;
    s->rspd_pid = m->pid;
    snprintf(s->rspd_hash, sizeof s->rspd_hash, "%s", m->model_hash ? m->model_hash : "");
}

static void on_beat_watch(const lcm_recv_buf_t *rbuf, const char *channel, const rsp_heartbeat_t *m, void *user)
{
    (void)rbuf;
    (void)channel;
    session_t *s = user;
    if (s->o->json) {
        json_t w;
        json_init(&w, stdout);
        json_begin_object(&w);
        json_field_string(&w, "process", m->process);
        json_field_int(&w, "pid", m->pid);
        json_field_int(&w, "utime", m->utime);
        json_field_int(&w, "seq", m->seq);
        json_field_string(&w, "model_hash", m->model_hash);
        json_field_string(&w, "state", beat_state_name(m->state));
        json_field_int(&w, "request_id", m->request_id);
        json_key(&w, "tables");
        json_begin_array(&w);
        for (int k = 0; k < m->num_tables; k++) {
            json_begin_object(&w);
            json_field_string(&w, "name", m->table_names[k]);
            json_field_string(&w, "sha256", m->table_hashes[k]);
            json_end_object(&w);
        }
        json_end_array(&w);
        json_field_int(&w, "requests", m->requests);
        json_field_int(&w, "rejected", m->rejected);
        json_field_int(&w, "setpoints", m->setpoints);
        json_field_int(&w, "missed_deadlines", m->missed_deadlines);
        json_field_int(&w, "robot_states", m->robot_states);
        json_field_int(&w, "robot_id", m->robot_id);
        json_field_int(&w, "robot_states_refused", m->robot_states_refused);
        json_field_int(&w, "robot_alarms", m->robot_alarms);
        json_field_int(&w, "log_write_errors", m->log_write_errors);
        json_field_int(&w, "log_records_dropped", m->log_records_dropped);
        json_field_int(&w, "snapshot_failures", m->snapshot_failures);
        json_field_int(&w, "planner_restarts", m->planner_restarts);
        json_end_object(&w);
        json_newline(&w);
    } else {
        printf("%s pid %d seq %lld: state %s, request %lld, model %.12s, tables %d", m->process ? m->process : "?",
               (int)m->pid, (long long)m->seq, beat_state_name(m->state), (long long)m->request_id,
               m->model_hash ? m->model_hash : "", (int)m->num_tables);
        for (int k = 0; k < m->num_tables; k++)
            printf("%s%s (%.12s)", k ? ", " : " [", m->table_names[k], m->table_hashes[k]);
        printf("%s, requests %lld, rejected %lld, setpoints %lld, missed deadlines %lld, robot states %lld"
               " (robot %lld; refused %lld, alarms %lld), log write errors %lld (records dropped %lld),"
               " snapshot failures %lld, planner restarts %lld\n",
               m->num_tables > 0 ? "]" : "", (long long)m->requests, (long long)m->rejected, (long long)m->setpoints,
               (long long)m->missed_deadlines, (long long)m->robot_states, (long long)m->robot_id,
               (long long)m->robot_states_refused, (long long)m->robot_alarms, (long long)m->log_write_errors,
               (long long)m->log_records_dropped, (long long)m->snapshot_failures, (long long)m->planner_restarts);
    }
    if (fflush(stdout) != 0 || ferror(stdout))
        s->io_error = 1;
}

/* Waits up to timeout_us for one message and handles it. 0 = nothing (or
 * interrupted), 1 = handled, -1 = LCM failure. */
static int handle_for(lcm_t *lcm, int64_t timeout_us)
{
    if (timeout_us < 0)
        timeout_us = 0;
    struct pollfd pfd = {.fd = lcm_get_fileno(lcm), .events = POLLIN};
    const int rc = poll(&pfd, 1, (int)((timeout_us + 999) / 1000));
    if (rc < 0)
        return errno == EINTR ? 0 : -1;
    if (rc == 0)
        return 0;
    return lcm_handle(lcm) == 0 ? 1 : -1;
}

typedef struct beat {
    char process[16];
    char hash[65];
    int64_t seq, next_us, request_id;
} beat_t;

static int maybe_beat(lcm_t *lcm, beat_t *b)
{
    const int64_t now = rsp_clock_us();
    if (now < b->next_us)
        return 0;
    rsp_heartbeat_t hb;
    memset(&hb, 0, sizeof hb);
    hb.utime = now;
    hb.seq = ++b->seq;
    hb.process = b->process;
    hb.pid = (int32_t)getpid();
    hb.model_hash = b->hash;
    hb.state = RSP_HEARTBEAT_T_STATE_NONE;
    hb.request_id = b->request_id;
    b->next_us = now + 1000000;
    return rsp_heartbeat_t_publish(lcm, CH_HEARTBEAT, &hb);
}

static const char *url_shown(const opts_t *o)
{
    if (o->url)
        return o->url;
    const char *e = getenv("LCM_DEFAULT_URL");
    return e && e[0] ? e : "LCM's default URL";
}

static int run_watch(lcm_t *lcm, opts_t *o)
{
    session_t s;
    memset(&s, 0, sizeof s);
    s.o = o;
    rsp_heartbeat_t_subscription_t *sub = rsp_heartbeat_t_subscribe(lcm, CH_HEARTBEAT, on_beat_watch, &s);
    if (!sub) {
        cli_error(PROG, "cannot subscribe to %s", CH_HEARTBEAT);
        return 1;
    }
    rsp_heartbeat_t_subscription_set_queue_capacity(sub, 100);
    const int64_t end = o->timeout > 0 ? rsp_clock_us() + (int64_t)llround(o->timeout * 1e6) : INT64_MAX;
    int status = 0;
    while (!g_stop && !s.io_error) {
        const int64_t now = rsp_clock_us();
        if (now >= end)
            break;
        const int64_t wait = end - now < 200000 ? end - now : 200000;
        if (handle_for(lcm, wait) < 0) {
            cli_error(PROG, "LCM receive failed");
            status = 1;
            break;
        }
    }
    if (s.io_error) {
        cli_error(PROG, "cannot write to stdout");
        status = 1;
    }
    rsp_heartbeat_t_unsubscribe(lcm, sub);
    return status;
}

/* CLOCK_REALTIME in us: a request's utime (LCM's convention, which rspd
 * checks against its own clock). */
static int64_t epoch_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (int64_t)ts.tv_sec * 1000000 + ts.tv_nsec / 1000;
}

static int64_t make_request_id(void)
{
    int64_t id = ((int64_t)getpid() << 24) ^ rsp_clock_us();
    id &= INT64_MAX;
    return id > 0 ? id : 1;
}

/* --wait-ready: a heartbeat of rspd within o->wait_ready s, beating
 * meanwhile. 0, 1 (LCM failure) or EXIT_TIMEOUT. */
static int wait_for_rspd(lcm_t *lcm, const opts_t *o, session_t *s, beat_t *beat, const char *model_hash)
{
    rsp_heartbeat_t_subscription_t *hsub = rsp_heartbeat_t_subscribe(lcm, CH_HEARTBEAT, on_beat_ready, s);
    if (!hsub) {
        cli_error(PROG, "cannot subscribe to %s", CH_HEARTBEAT);
        return 1;
    }
    rsp_heartbeat_t_subscription_set_queue_capacity(hsub, 100);
    const int64_t end = rsp_clock_us() + (int64_t)llround(o->wait_ready * 1e6);
    while (!s->rspd_seen) {
        const int64_t now = rsp_clock_us();
        if (now >= end)
            break;
        if (maybe_beat(lcm, beat) != 0 || handle_for(lcm, (end - now) < 100000 ? end - now : 100000) < 0) {
            cli_error(PROG, "LCM failed while waiting for rspd");
            rsp_heartbeat_t_unsubscribe(lcm, hsub);
            return 1;
        }
    }
    rsp_heartbeat_t_unsubscribe(lcm, hsub);
    if (!s->rspd_seen) {
        cli_error(PROG, "timed out: no heartbeat from rspd within %g s on %s (is the daemon running?)",
                  o->wait_ready, url_shown(o));
        return EXIT_TIMEOUT;
    }
    fprintf(stderr, "%s: rspd is up (pid %d)\n", PROG, (int)s->rspd_pid);
    if (s->rspd_hash[0] && strcmp(s->rspd_hash, model_hash) != 0)
        fprintf(stderr, "%s: warning: rspd runs robot model %.12s, this tool %.12s\n", PROG, s->rspd_hash,
                model_hash);
    return 0;
}

static int run_request(lcm_t *lcm, opts_t *o, const char *model_hash)
{
    session_t s;
    memset(&s, 0, sizeof s);
    s.o = o;
    beat_t beat;
    memset(&beat, 0, sizeof beat);
    snprintf(beat.process, sizeof beat.process, "rsp-send");
    snprintf(beat.hash, sizeof beat.hash, "%s", model_hash);
    int status = 0;
    rsp_plan_status_t_subscription_t *psub = NULL;

    if (o->wait_ready > 0 && (status = wait_for_rspd(lcm, o, &s, &beat, model_hash)))
        return status;

    psub = rsp_plan_status_t_subscribe(lcm, CH_STATUS, on_status, &s);
    if (!psub) {
        cli_error(PROG, "cannot subscribe to %s", CH_STATUS);
        return 1;
    }
    rsp_plan_status_t_subscription_set_queue_capacity(psub, 100);

    rsp_gait_request_t rq;
    memset(&rq, 0, sizeof rq);
    s.request_id = rq.request_id = beat.request_id = make_request_id();
    /* who sends: one identity per process, so its ids only need to increase
     * within it (gait_request_t) */
    char sender[RSP_GAIT_REQUEST_T_SENDER_MAX + 1], host[32] = "host";
    if (gethostname(host, sizeof host - 1) != 0)
        snprintf(host, sizeof host, "host");
    host[sizeof host - 1] = '\0';
    snprintf(sender, sizeof sender, "rsp-send@%s:%d", host, (int)getpid());
    rq.sender = sender;
    if (o->mode == MODE_STOP) {
        rq.gait = RSP_GAIT_REQUEST_T_GAIT_STOP;
    } else if (o->mode == MODE_RESET) {
        rq.gait = RSP_GAIT_REQUEST_T_GAIT_RESET_ROBOT;
        rq.robot_id = o->robot_id;
    } else {
        rq.gait = (int8_t)o->gait;
        rq.cycles = o->cycles;
        rq.distance = o->distance;
        rq.vmax = o->vmax;
        rq.amax = o->amax;
        rq.step_height = o->step_height;
        rq.step_length = o->step_length;
        rq.ik_family = (int8_t)o->family;
        rq.polish = (int8_t)o->polish;
        rq.crawl_cycle = (int8_t)o->crawl_cycle;
        rq.snapshots = (int8_t)o->snapshots;
    }
    const double timeout = o->timeout > 0 ? o->timeout : 120.0;
    const int64_t t0 = rsp_clock_us(), end = t0 + (int64_t)llround(timeout * 1e6);
    int64_t next_send = t0;
    int sends = 0;
    while (!s.final_state && !s.io_error) {
        const int64_t now = rsp_clock_us();
        if (now >= end)
            break;
        if (!s.heard && now >= next_send) {
            rq.utime = epoch_us();
            if (rsp_gait_request_t_publish(lcm, CH_REQUEST, &rq) != 0) {
                cli_error(PROG, "cannot publish on %s", CH_REQUEST);
                status = 1;
                break;
            }
            sends++;
            next_send += RESEND_US;
        }
        if (maybe_beat(lcm, &beat) != 0) {
            cli_error(PROG, "cannot publish on %s", CH_HEARTBEAT);
            status = 1;
            break;
        }
        int64_t wake = end < beat.next_us ? end : beat.next_us;
        if (!s.heard && next_send < wake)
            wake = next_send;
        if (handle_for(lcm, wake - rsp_clock_us()) < 0) {
            cli_error(PROG, "LCM receive failed");
            status = 1;
            break;
        }
    }
    rsp_plan_status_t_unsubscribe(lcm, psub);
    if (status)
        return status;
    if (s.io_error) {
        cli_error(PROG, "cannot write to stdout");
        return 1;
    }
    if (s.final_state == RSP_PLAN_STATUS_T_STATE_DONE)
        return 0;
    if (s.final_state)
        return 1; /* REJECTED or ABORTED: the status line says why */
    if (!s.heard)
        cli_error(PROG, "timed out: no daemon answered request %lld within %g s (%d sends on %s; is rspd running?)",
                  (long long)s.request_id, timeout, sends, url_shown(o));
    else
        cli_error(PROG, "timed out after %g s waiting for request %lld to finish (last state %s)", timeout,
                  (long long)s.request_id, status_state_name(s.last_state));
    return EXIT_TIMEOUT;
}

int main(int argc, char **argv)
{
    if (cli_version(PROG, argc, argv))
        return 0;
    for (int i = 1; i < argc; i++)
        if (cli_is_flag(argv[i], "--help") || cli_is_flag(argv[i], "-h")) {
            usage(stdout);
            return 0;
        }
    opts_t o;
    if (parse_args(argc, argv, &o))
        return CLI_EXIT_USAGE;
    char hash[65] = "";
    if (o.mode != MODE_WATCH) {
        rsp_model_t *model = cli_default_model(PROG);
        if (!model)
            return 1;
        rsp_model_hash_hex(model, hash);
        rsp_model_destroy(model);
    }
    if (o.mode == MODE_WATCH) {
        if (cli_on_stop_signals(on_signal)) {
            cli_error(PROG, "cannot install the SIGINT/SIGTERM handlers");
            return 1;
        }
    }
    lcm_t *lcm = lcm_create(o.url);
    if (!lcm) {
        cli_error(PROG, "cannot create an LCM instance for %s (lcm_create failed: check the URL; udpm:// "
                  "also needs an interface that is up with a multicast route)", url_shown(&o));
        return 1;
    }
    const int status = o.mode == MODE_WATCH ? run_watch(lcm, &o) : run_request(lcm, &o, hash);
    lcm_destroy(lcm);
    return status;
}
