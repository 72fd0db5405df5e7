/* rsp-fake-robot: the stand-in for the robot in loopback tests and demos.
 *   rsp-fake-robot [--lcm-url URL] [--rate HZ] [--slip-tol M] [--zmp-margin M] [--max-gap-ms MS]
 *                  [--summary-out FILE]
 * It follows RSP_JOINT_SETPOINT (every joint moves toward the latest
 * setpoint at most at that setpoint's vmax), publishes robot_state_t on
 * RSP_ROBOT_STATE at --rate and heartbeat_t on RSP_HEARTBEAT at 1 Hz, judges
 * the setpoint stream (monitor.h) and, on SIGINT or SIGTERM, prints one JSON
 * summary. Exit codes: 0 ok, 1 runtime failure (LCM, model, I/O), 2 bad
 * arguments. */
#include <errno.h>
#include <math.h>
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
#include "monitor.h"
#include "robot_loop.h"
#include "rsp/rsp_kinematics.h"
#include "rsp/rsp_model.h"
#include "rsp_heartbeat_t.h"
#include "rsp_joint_setpoint_t.h"
#include "rsp_plan_status_t.h"
#include "rsp_robot_state_t.h"

static const char *PROG = "rsp-fake-robot";


static void usage(FILE *o)
{
    fprintf(o,
            "usage: rsp-fake-robot [--lcm-url URL] [--rate HZ] [--slip-tol M] [--zmp-margin M] [--max-gap-ms MS]\n"
            "                      [--joint-speed-limit V] [--joint-accel-limit A] [--summary-out FILE]\n"
            "  The stand-in for the robot. Follows the joint setpoints on RSP_JOINT_SETPOINT\n"
            "  (each joint moves toward the latest setpoint at most at the robot's joint-speed limit V,\n"
            "  default the model's, or the setpoint's vmax when lower), publishes\n"
            "  robot_state_t on RSP_ROBOT_STATE at HZ (default 200) and heartbeat_t\n"
            "  (process \"rsp-fake-robot\") on RSP_HEARTBEAT at 1 Hz, and listens to\n"
            "  RSP_PLAN_STATUS for the predicted speed. It judges every setpoint: joint\n"
            "  speed over V (or the setpoint's lower vmax: a setpoint cannot raise V), joint acceleration\n"
            "  over the robot's limit A (default 20 rad/s^2, or the setpoint's lower amax), joint limits,\n"
            "  a stance sole slipping more than --slip-tol\n"
            "  (default 0.001 m), the true ZMP (or the COM) closer than --zmp-margin\n"
            "  (default 0 m) to the edge of the support (stance soles' hull widened by the\n"
            "  foot radius), and gaps in the stream (a lost setpoint, or a time gap over\n"
            "  3 setpoint periods, or over --max-gap-ms MS when given); the first few of each are described\n"
            "  on stderr. The body's progress is integrated from the stance feet.\n"
            "  On SIGINT or SIGTERM it prints one JSON object to stdout (and to --summary-out\n"
            "  FILE): distance (m), duration (s), measured_speed_mps (median over complete\n"
            "  gait cycles, null if none), average_speed_mps (distance / duration over the\n"
            "  setpoints of a plan), predicted_speed_mps (last plan_status_t speed, null if\n"
            "  none heard), cycles_measured, cycle_speeds_mps, setpoints, setpoints_for_other_robots\n"
            "  (streams addressed to another robot_id, ignored), peak_joint_accel (rad/s^2), violations\n"
            "  {velocity, joint_limit, slip, support, gaps, accel}; then exits 0.\n"
            "  --lcm-url defaults to LCM's default (LCM_DEFAULT_URL).\n"
            "  Exit status: 0 ok, 1 runtime failure (LCM, model, I/O), 2 bad arguments.\n");
}

typedef struct robot {
    const rsp_model_t *model;
    fr_monitor_t mon;
    double q[RSP_NUM_JOINTS], qd[RSP_NUM_JOINTS]; /* tracked joints */
    int have_target;
    rsp_joint_setpoint_t target; /* latest setpoint */
    long long setpoints_in;
} robot_t;

static void on_setpoint(const lcm_recv_buf_t *rbuf, const char *channel, const rsp_joint_setpoint_t *msg, void *user)
{
    (void)rbuf;
    (void)channel;
    robot_t *r = user;
    if (!fr_monitor_take(&r->mon, msg, robot_loop_identity()))
        return;
    r->setpoints_in++;
    r->target = *msg;
    r->have_target = 1;
}

static void on_status(const lcm_recv_buf_t *rbuf, const char *channel, const rsp_plan_status_t *msg, void *user)
{
    (void)rbuf;
    (void)channel;
    robot_t *r = user;
    fr_monitor_add_status(&r->mon, msg);
}

static int64_t ts_us(const struct timespec *t) { return (int64_t)t->tv_sec * 1000000 + t->tv_nsec / 1000; }
static struct timespec ns_ts(int64_t ns)
{
    struct timespec t = {.tv_sec = (time_t)(ns / 1000000000), .tv_nsec = (long)(ns % 1000000000)};
    return t;
}
/* Moves every joint toward the latest setpoint, at most at its vmax (the
 * model's v_max when the setpoint carries none). */
static void track(robot_t *r, double dt)
{
    if (!r->have_target) {
        memset(r->qd, 0, sizeof r->qd);
        return;
    }
    /* the robot's own limit, or the setpoint's vmax when lower */
    double v = r->mon.p.joint_speed_limit;
    if (isfinite(r->target.vmax) && r->target.vmax > 0 && r->target.vmax < v)
        v = r->target.vmax;
    for (int j = 0; j < RSP_NUM_JOINTS; j++) {
        const double goal = r->target.q[j];
        if (!isfinite(goal)) {
            r->qd[j] = 0;
            continue;
        }
        double step = goal - r->q[j];
        const double lim = v * dt;
        if (step > lim)
            step = lim;
        else if (step < -lim)
            step = -lim;
        r->q[j] += step;
        r->qd[j] = dt > 0 ? step / dt : 0.0;
    }
}

/* The command line's settings. */
typedef struct fake_robot_opts {
    const char *url, *summary_out;
    double rate;
    fr_params_t fp;
} fake_robot_opts_t;

/* Reads the command line into *o: -1 to go on, else the exit status (0 after --help). */
static int fake_robot_parse_args(int argc, char **argv, fake_robot_opts_t *o)
{
    o->url = NULL;
    o->summary_out = NULL;
    o->rate = 200.0;
    o->fp = (fr_params_t){.slip_tol = 0.001, .zmp_margin = 0.0, .report_max = 5, .report = stderr};
    for (int i = 1; i < argc;) {
        const char *a = argv[i];
        if (cli_is_flag(a, "--help") || cli_is_flag(a, "-h")) {
            usage(stdout);
            return 0;
        } else if (cli_is_flag(a, "--lcm-url") || cli_is_flag(a, "--summary-out")) {
            const char *v;
            if (cli_take_string(PROG, argc, argv, &i, &v))
                return CLI_EXIT_USAGE;
            if (!v[0]) {
                cli_error(PROG, "%s expects a non-empty value", a);
                return CLI_EXIT_USAGE;
            }
            if (cli_is_flag(a, "--lcm-url"))
                o->url = v;
            else
                o->summary_out = v;
        } else if (cli_is_flag(a, "--rate")) {
            if (cli_take_double_in(PROG, argc, argv, &i, &o->rate, 1.0, 5000.0))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--slip-tol")) {
            if (cli_take_double_in(PROG, argc, argv, &i, &o->fp.slip_tol, 0.0, 1.0))
                return CLI_EXIT_USAGE;
            if (!(o->fp.slip_tol > 0)) {
                cli_error(PROG, "--slip-tol must be > 0 m, got %g", o->fp.slip_tol);
                return CLI_EXIT_USAGE;
            }
        } else if (cli_is_flag(a, "--zmp-margin")) {
            if (cli_take_double_in(PROG, argc, argv, &i, &o->fp.zmp_margin, -1.0, 1.0))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--joint-speed-limit")) {
            if (cli_take_double_in(PROG, argc, argv, &i, &o->fp.joint_speed_limit, 0.01, 100.0))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--joint-accel-limit")) {
            if (cli_take_double_in(PROG, argc, argv, &i, &o->fp.joint_accel_limit, 0.01, 1000.0))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(a, "--max-gap-ms")) {
            double ms = 0.0;
            if (cli_take_double_in(PROG, argc, argv, &i, &ms, 0.0, 10000.0))
                return CLI_EXIT_USAGE;
            o->fp.max_gap_s = 1e-3 * ms;
        } else {
            cli_error(PROG, "unknown argument '%s' (see --help)", a);
            return CLI_EXIT_USAGE;
        }
    }
    return -1;
}

/* Opens the summary file and builds the model (and its hash) and the
 * monitor; on failure cleans up what it made and returns 1. */
static int fake_robot_setup(const fake_robot_opts_t *o, robot_t *r, FILE **summary, rsp_model_t **model,
                            char hash[65])
{
    *summary = NULL;
    if (o->summary_out && !(*summary = fopen(o->summary_out, "w"))) {
        cli_error(PROG, "cannot write %s: %s", o->summary_out, strerror(errno));
        return 1;
    }
    *model = cli_default_model(PROG);
    if (!*model) {
        if (*summary)
            fclose(*summary);
        return 1;
    }
    rsp_model_hash_hex(*model, hash);

    memset(r, 0, sizeof *r);
    r->model = *model;
    rsp_err_t err;
    if (fr_monitor_init(&r->mon, *model, &o->fp, &err)) {
        cli_error(PROG, "%s", err.message);
        rsp_model_destroy(*model);
        if (*summary)
            fclose(*summary);
        return 1;
    }
    return 0;
}

/* Before the first setpoint the robot stands in the nominal stance N1 with
 * its soles on the ground (z = 0): sets the tracked joints and returns the
 * body's height. */
static double fake_robot_stand_nominal(robot_t *r, const rsp_model_t *model)
{
    rsp_config_t nominal;
    rsp_model_nominal_config(model, &nominal);
    memcpy(r->q, nominal.q, sizeof r->q);
    double body0_z = 0.0;
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        rsp_limb_frames_t f;
        rsp_limb_fk(model, (rsp_limb_t)l, &nominal.q[RSP_LIMB_JOINTS * l], &f);
        body0_z -= f.sole[2] / RSP_NUM_LIMBS;
    }
    return body0_z;
}

/* Creates the LCM instance, saying why on failure (NULL). */
static lcm_t *fake_robot_open_lcm(const char *url)
{
    lcm_t *lcm = lcm_create(url);
    if (!lcm) {
        const char *shown = url ? url : getenv("LCM_DEFAULT_URL");
        cli_error(PROG,
                  "cannot create an LCM instance for %s (lcm_create failed: check the URL; udpm:// "
                  "also needs an interface that is up with a multicast route)",
                  shown && shown[0] ? shown : "LCM's default URL");
    }
    return lcm;
}

/* Subscribes to the setpoints and the plan status; returns the exit status
 * (1 when either subscription fails). */
static int fake_robot_subscribe(lcm_t *lcm, robot_t *r, rsp_joint_setpoint_t_subscription_t **ssub,
                                rsp_plan_status_t_subscription_t **psub)
{
    *ssub = rsp_joint_setpoint_t_subscribe(lcm, CH_SETPOINT, on_setpoint, r);
    *psub = rsp_plan_status_t_subscribe(lcm, CH_STATUS, on_status, r);
    if (!*ssub || !*psub) {
        cli_error(PROG, "cannot subscribe to %s / %s", CH_SETPOINT, CH_STATUS);
        return 1;
    }
    rsp_joint_setpoint_t_subscription_set_queue_capacity(*ssub, 1000);
    rsp_plan_status_t_subscription_set_queue_capacity(*psub, 100);
    return 0;
}

/* The loop's LCM link and counters. */
typedef struct fake_robot_loop {
    lcm_t *lcm;
    robot_t *r;
    double body0_z;
    char *hash;
    long long state_seq, beat_seq, missed;
} fake_robot_loop_t;

/* Publishes the tracked joints and the body's pose as one robot_state_t. */
static int fake_robot_publish_state(fake_robot_loop_t *L, const struct timespec *ts)
{
    const robot_t *r = L->r;
    rsp_robot_state_t st;
    memset(&st, 0, sizeof st);
    st.utime = ts_us(ts);
    st.seq = ++L->state_seq;
    st.robot_id = robot_loop_identity();
    st.setpoint_seq = r->have_target ? r->target.seq : 0;
    memcpy(st.q, r->q, sizeof st.q);
    memcpy(st.qd, r->qd, sizeof st.qd);
    if (r->mon.n_hist) {
        for (int i = 0; i < 3; i++)
            st.body[i] = r->mon.body[i];
        st.body[3] = r->target.body[3];
    } else {
        st.body[2] = L->body0_z;
    }
    st.stance_mask = r->have_target ? r->target.stance_mask : 0xf;
    if (rsp_robot_state_t_publish(L->lcm, CH_STATE, &st) != 0) {
        cli_error(PROG, "cannot publish on %s", CH_STATE);
        return -1;
    }
    return 0;
}

/* Publishes the 1 Hz heartbeat with the fake robot's counters. */
static int fake_robot_publish_heartbeat(fake_robot_loop_t *L, const struct timespec *ts)
{
    const robot_t *r = L->r;
    char proc[] = "rsp-fake-robot";
    rsp_heartbeat_t hb;
    memset(&hb, 0, sizeof hb);
    hb.utime = ts_us(ts);
    hb.seq = ++L->beat_seq;
    hb.process = proc;
    hb.pid = (int32_t)getpid();
    hb.model_hash = L->hash;
    hb.state = RSP_HEARTBEAT_T_STATE_NONE;
    hb.request_id = r->have_target ? r->target.request_id : 0;
    hb.num_tables = 0;
    /* The fake robot's counters: setpoints received, robot states
     * published, loop deadlines missed. */
    hb.setpoints = r->setpoints_in;
    hb.robot_states = L->state_seq;
    hb.missed_deadlines = L->missed;
    if (rsp_heartbeat_t_publish(L->lcm, CH_HEARTBEAT, &hb) != 0) {
        cli_error(PROG, "cannot publish on %s", CH_HEARTBEAT);
        return -1;
    }
    return 0;
}

/* The fixed-rate loop until SIGINT/SIGTERM: handle messages, track, publish
 * the state (and the heartbeat), wait for the next deadline. Returns the
 * exit status. */
static int fake_robot_run(fake_robot_loop_t *L, int fd, double rate)
{
    const int64_t period = (int64_t)llround(1e9 / rate);
    int64_t deadline = rsp_clock_ns(), last_tick = deadline, next_beat = deadline;
    int status = 0;
    while (!status && !robot_loop_stop) {
        if (robot_loop_drain(L->lcm, fd)) {
            cli_error(PROG, "LCM receive failed");
            status = 1;
            break;
        }
        const int64_t t = rsp_clock_ns();
        track(L->r, 1e-9 * (double)(deadline - last_tick));
        last_tick = deadline;

        struct timespec ts = ns_ts(t);
        if (fake_robot_publish_state(L, &ts)) {
            status = 1;
            break;
        }
        if (t >= next_beat) {
            if (fake_robot_publish_heartbeat(L, &ts)) {
                status = 1;
                break;
            }
            next_beat += 1000000000;
            if (next_beat <= t)
                next_beat = t + 1000000000;
        }
        deadline += period;
        const int64_t after = rsp_clock_ns();
        if (after > deadline) {
            L->missed++;
            if (after > deadline + period)
                deadline = after; /* fell behind: resynchronise rather than burst */
        }
        if (robot_loop_wait_until(L->lcm, fd, deadline, &robot_loop_stop)) {
            cli_error(PROG, "LCM receive failed");
            status = 1;
        }
    }
    return status;
}

/* Writes the JSON summary to stdout and to *summary (closed here and set to
 * NULL). Returns the exit status. */
static int fake_robot_write_summaries(const fr_monitor_t *mon, FILE **summary, const char *summary_out)
{
    int status = 0;
    json_t w;
    json_init(&w, stdout);
    fr_monitor_write_summary(mon, &w);
    fflush(stdout);
    if (json_status(&w)) {
        cli_error(PROG, "cannot write the summary to stdout");
        status = 1;
    }
    if (*summary) {
        json_init(&w, *summary);
        fr_monitor_write_summary(mon, &w);
        if (json_status(&w) | (fclose(*summary) != 0)) {
            cli_error(PROG, "cannot write %s", summary_out);
            status = 1;
        }
        *summary = NULL;
    }
    return status;
}

int main(int argc, char **argv)
{
    if (cli_version(PROG, argc, argv))
        return 0;
    fake_robot_opts_t o;
    const int parsed = fake_robot_parse_args(argc, argv, &o);
    if (parsed >= 0)
        return parsed;

    FILE *summary;
    rsp_model_t *model;
    char hash[65];
    static robot_t r; /* the monitor's history is large-ish: keep it off the stack */
    if (fake_robot_setup(&o, &r, &summary, &model, hash))
        return 1;
    const double body0_z = fake_robot_stand_nominal(&r, model);

    if (robot_loop_on_stop_signals()) {
        cli_error(PROG, "cannot install the SIGINT/SIGTERM handlers");
        return 1;
    }

    lcm_t *lcm = fake_robot_open_lcm(o.url);
    if (!lcm) {
        fr_monitor_free(&r.mon);
        rsp_model_destroy(model);
        if (summary)
            fclose(summary);
        return 1;
    }
    rsp_joint_setpoint_t_subscription_t *ssub;
    rsp_plan_status_t_subscription_t *psub;
    int status = fake_robot_subscribe(lcm, &r, &ssub, &psub);
    const int fd = lcm_get_fileno(lcm);

    fake_robot_loop_t loop = {.lcm = lcm, .r = &r, .body0_z = body0_z, .hash = hash};
    if (!status)
        status = fake_robot_run(&loop, fd, o.rate);
    if (!status)
        robot_loop_flush(lcm, fd);
    fr_monitor_finish(&r.mon);
    if (ssub)
        rsp_joint_setpoint_t_unsubscribe(lcm, ssub);
    if (psub)
        rsp_plan_status_t_unsubscribe(lcm, psub);
    lcm_destroy(lcm);

    if (!status)
        status = fake_robot_write_summaries(&r.mon, &summary, o.summary_out);
    if (summary)
        fclose(summary);
    fr_monitor_free(&r.mon);
    rsp_model_destroy(model);
    return status;
}
