/* rsp-sim-robot: RoboSimian in MuJoCo as a drop-in for rsp-fake-robot.
 *   rsp-sim-robot [--lcm-url URL] [--rate HZ] [--model FILE.xml] [--summary-out FILE] [judging flags]
 *   rsp-sim-robot --replay FILE.csv [--json] [--speedup S] [--settle S] [--hold S] [--model FILE.xml]
 * On LCM it steps the simulation at 1 kHz in real time, servos the joints to
 * RSP_JOINT_SETPOINT, publishes robot_state_t from the simulated state and
 * its heartbeat, and on SIGINT/SIGTERM prints the fake robot's summary plus
 * the physics verdict (physics_monitor.h). --replay runs a trajectory CSV
 * without LCM, as fast as it computes. Exit codes: 0 ok, 1 runtime failure
 * (LCM, model, a diverged simulation), 2 bad arguments. */
#include <errno.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <lcm/lcm.h>

#include "cli_args.h"
#include "json_out.h"
#include "monitor.h"
#include "physics_monitor.h"
#include "replay.h"
#include "robot_loop.h"
#include "rsp/rsp_clock.h"
#include "rsp/rsp_kinematics.h"
#include "rsp/rsp_model.h"
#include "rsp/rsp_physics.h"
#include "rsp_heartbeat_t.h"
#include "rsp_joint_setpoint_t.h"
#include "rsp_plan_status_t.h"
#include "rsp_robot_state_t.h"
#include "sim.h"

static const char *PROG = "rsp-sim-robot";


typedef struct options {
    const char *url, *summary_out, *model_path, *replay_path;
    double rate;
    int json;
    double speedup, settle, hold;
    fr_params_t fp;
    pm_params_t pp;
    rsp_physics_params_t phys;
} options_t;

static void usage(FILE *o)
{
    fprintf(o,
            "usage: rsp-sim-robot [--lcm-url URL] [--rate HZ] [--model FILE.xml] [--physics NAME=VALUE]... [--summary-out FILE]\n"
            "                     [--slip-tol M] [--zmp-margin M] [--max-gap-ms MS] [--fall-height M] [--fall-tilt DEG]\n"
            "                     [--touchdown-tol M] [--joint-speed-limit V] [--joint-accel-limit A]\n"
            "       rsp-sim-robot --replay FILE.csv [--json] [--speedup S] [--settle S] [--hold S] [--model FILE.xml]\n"
            "  RoboSimian in MuJoCo (the model of `rsp-model mjcf`, or --model FILE.xml with the\n"
            "  same joint, motor, site and floor names), a drop-in for rsp-fake-robot. It steps\n"
            "  the physics at 1 kHz in real time, servos every joint to the latest setpoint on\n"
            "  RSP_JOINT_SETPOINT (tau = kp (q_sp - q) + kd (qd_sp - qd), saturated; docs/physics.md),\n"
            "  publishes robot_state_t on RSP_ROBOT_STATE at HZ (default 200) from the simulated\n"
            "  joints, chassis pose and sole contacts, and heartbeat_t (process \"rsp-sim-robot\")\n"
            "  at 1 Hz. --physics NAME=VALUE overrides one simulation parameter (rsp_physics.h,\n"
            "  docs/physics.md: timestep, kp, kd, torque_limit, armature, joint_damping, friction_slide, friction_torsion,\n"
            "  friction_roll, sole_thickness, solref_timeconst, solref_dampratio).\n"
            "  Before the first setpoint it stands in N1. A setpoint with a non-finite\n"
            "  value is refused (the servo keeps the previous one) and counted.\n"
            "  On SIGINT or SIGTERM it prints one JSON object to stdout (and --summary-out FILE):\n"
            "  the fields of rsp-fake-robot's summary (the same judge of the setpoint stream;\n"
            "  --slip-tol, --zmp-margin, --max-gap-ms, --joint-speed-limit, --joint-accel-limit as there), setpoints_refused,\n"
            "  missed_deadlines (1 ms rounds that had to catch up), dropped_steps (a backlog over\n"
            "  50 ms given up to overload), real_time_factor (simulated / wall time), and \"physics\": fell (a chassis box on the floor, the chassis\n"
            "  below --fall-height M, default 0.3, or roll/pitch over --fall-tilt DEG, default 30),\n"
            "  advance simulated against planned, max roll/pitch, stance-foot slip, peak torque\n"
            "  per joint, torque saturation, and the centre of pressure against the plan's true\n"
            "  ZMP and support (the simulated soles the plan has down, and those touching while\n"
            "  the plan has them within --touchdown-tol M of the floor, default 0.02), and the\n"
            "  early touchdown (the highest planned swing sole that touches).\n"
            "  --replay runs FILE.csv (rsp-crawl/rsp-zmp --trajectory-out) without LCM: it starts\n"
            "  at rest in the first row, holds it for --settle S (default 0.5), follows the rows\n"
            "  (time divided by --speedup S, default 1; stance = a planned sole within 1 mm of\n"
            "  the floor), holds the last row for --hold S (default 1), and prints the physics\n"
            "  verdict (--json: the physics object plus rows, duration_s, speedup,\n"
            "  real_time_factor).\n"
            "  Exit status: 0 ok (also when the robot fell: that is the verdict), 1 runtime failure\n"
            "  (LCM, a model that does not load, a diverged simulation, I/O), 2 bad arguments.\n");
}

static int take_nonempty(int argc, char **argv, int *i, const char **out)
{
    const char *flag = argv[*i];
    if (cli_take_string(PROG, argc, argv, i, out))
        return 1;
    if (!(*out)[0]) {
        cli_error(PROG, "%s expects a non-empty value", flag);
        return 1;
    }
    return 0;
}

/* The judging flags shared with rsp-fake-robot and the fall limits; 1 if a
 * is one of them (consumed, *bad set on a bad value). */
static int parse_judge_flag(options_t *o, int argc, char **argv, int *i, int *bad)
{
    const char *a = argv[*i];
    double v = 0;
    if (cli_is_flag(a, "--slip-tol")) {
        *bad = cli_take_double_in(PROG, argc, argv, i, &o->fp.slip_tol, 1e-9, 1.0);
    } else if (cli_is_flag(a, "--zmp-margin")) {
        *bad = cli_take_double_in(PROG, argc, argv, i, &o->fp.zmp_margin, -1.0, 1.0);
    } else if (cli_is_flag(a, "--joint-speed-limit")) {
        *bad = cli_take_double_in(PROG, argc, argv, i, &o->fp.joint_speed_limit, 0.01, 100.0);
    } else if (cli_is_flag(a, "--joint-accel-limit")) {
        *bad = cli_take_double_in(PROG, argc, argv, i, &o->fp.joint_accel_limit, 0.01, 1000.0);
    } else if (cli_is_flag(a, "--max-gap-ms")) {
        *bad = cli_take_double_in(PROG, argc, argv, i, &v, 0.0, 10000.0);
        o->fp.max_gap_s = 1e-3 * v;
    } else if (cli_is_flag(a, "--fall-height")) {
        *bad = cli_take_double_in(PROG, argc, argv, i, &o->pp.fall_height, 0.0, 2.0);
    } else if (cli_is_flag(a, "--touchdown-tol")) {
        *bad = cli_take_double_in(PROG, argc, argv, i, &o->pp.touchdown_tol, 0.0, 0.2);
    } else if (cli_is_flag(a, "--fall-tilt")) {
        *bad = cli_take_double_in(PROG, argc, argv, i, &v, 1.0, 90.0);
        o->pp.fall_tilt = v * M_PI / 180.0;
    } else {
        return 0;
    }
    return 1;
}

static int parse_replay_flag(options_t *o, int argc, char **argv, int *i, int *bad)
{
    const char *a = argv[*i];
    if (cli_is_flag(a, "--replay"))
        *bad = cli_take_path(PROG, argc, argv, i, &o->replay_path);
    else if (cli_is_flag(a, "--json")) {
        o->json = 1;
        (*i)++;
    } else if (cli_is_flag(a, "--speedup"))
        *bad = cli_take_double_in(PROG, argc, argv, i, &o->speedup, 0.01, 100.0);
    else if (cli_is_flag(a, "--settle"))
        *bad = cli_take_double_in(PROG, argc, argv, i, &o->settle, 0.0, 60.0);
    else if (cli_is_flag(a, "--hold"))
        *bad = cli_take_double_in(PROG, argc, argv, i, &o->hold, 0.0, 60.0);
    else
        return 0;
    return 1;
}

/* --physics NAME=VALUE: one simulation parameter of rsp_physics.h. */
static int parse_physics(options_t *o, int argc, char **argv, int *i)
{
    const char *v;
    if (cli_take_string(PROG, argc, argv, i, &v))
        return 1;
    const char *eq = strchr(v, '=');
    char name[64];
    double x;
    if (!eq || eq == v || (size_t)(eq - v) >= sizeof name || cli_parse_double(eq + 1, &x)) {
        cli_error(PROG, "--physics expects NAME=VALUE (a number), got '%s'", v);
        return 1;
    }
    memcpy(name, v, (size_t)(eq - v));
    name[eq - v] = '\0';
    rsp_err_t err;
    if (rsp_physics_params_set(&o->phys, name, x, &err)) {
        cli_error(PROG, "--physics %s: %s", v, err.message);
        return 1;
    }
    return 0;
}

/* 0 ok, 1 exit 0 (help), 2 usage error. */
static int parse_args(int argc, char **argv, options_t *o)
{
    memset(o, 0, sizeof *o);
    o->rate = 200.0;
    o->speedup = 1.0;
    o->settle = 0.5;
    o->hold = 1.0;
    rsp_physics_params_default(&o->phys);
    o->fp = (fr_params_t){.slip_tol = 0.001, .zmp_margin = 0.0, .report_max = 5, .report = stderr};
    o->pp = (pm_params_t){.fall_height = 0.3, .fall_tilt = 30.0 * M_PI / 180.0, .touchdown_tol = 0.02};
    for (int i = 1; i < argc;) {
        const char *a = argv[i];
        int bad = 0;
        if (cli_is_flag(a, "--help") || cli_is_flag(a, "-h")) {
            usage(stdout);
            return 1;
        } else if (cli_is_flag(a, "--lcm-url")) {
            bad = take_nonempty(argc, argv, &i, &o->url);
        } else if (cli_is_flag(a, "--summary-out")) {
            bad = take_nonempty(argc, argv, &i, &o->summary_out);
        } else if (cli_is_flag(a, "--model")) {
            bad = cli_take_path(PROG, argc, argv, &i, &o->model_path);
        } else if (cli_is_flag(a, "--physics")) {
            bad = parse_physics(o, argc, argv, &i);
        } else if (cli_is_flag(a, "--rate")) {
            bad = cli_take_double_in(PROG, argc, argv, &i, &o->rate, 1.0, 1000.0);
        } else if (!parse_judge_flag(o, argc, argv, &i, &bad) && !parse_replay_flag(o, argc, argv, &i, &bad)) {
            cli_error(PROG, "unknown argument '%s' (see --help)", a);
            return 2;
        }
        if (bad)
            return 2;
    }
    if (!o->replay_path && (o->json || o->speedup != 1.0)) {
        cli_error(PROG, "--json and --speedup apply to --replay only");
        return 2;
    }
    return 0;
}

/* ---- replay -------------------------------------------------------------- */

static pm_plan_sample_t replay_row_sample(const rsp_model_t *model, const double *row, double speedup, double t0)
{
    pm_plan_sample_t s;
    memset(&s, 0, sizeof s);
    s.t = t0 + row[0] / speedup;
    memcpy(s.body, &row[1], sizeof s.body);
    memcpy(s.q, &row[5], sizeof s.q);
    s.in_plan = 1;
    /* Stance: the planned sole within 1 mm of the floor. */
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        rsp_limb_frames_t f;
        rsp_limb_fk(model, (rsp_limb_t)l, &s.q[RSP_LIMB_JOINTS * l], &f);
        if (s.body[2] + f.sole[2] <= 1e-3)
            s.stance_mask |= 1 << l;
    }
    return s;
}

/* Steps until sim time t_end with the servo target from the trajectory
 * (held at its ends), feeding every row whose time has come to the monitor. */
static int replay_steps(sim_t *s, phys_monitor_t *pm, const rsp_model_t *model, replay_t *r, const options_t *o,
                        double t0, double t_end, int *next_row, rsp_err_t *err)
{
    const double dt = sim_timestep(s);
    int cursor = 0;
    sim_state_t st;
    sim_read(s, &st);
    while (st.t < t_end - 0.5 * dt) {
        const double tp = (st.t - t0) * o->speedup; /* trajectory time */
        double q[RSP_NUM_JOINTS], qd[RSP_NUM_JOINTS];
        replay_sample(r, tp < 0 ? 0 : tp, &cursor, q, qd);
        for (int j = 0; j < RSP_NUM_JOINTS; j++)
            qd[j] = tp < 0 ? 0.0 : qd[j] * o->speedup;
        while (*next_row < r->n && t0 + r->row[*next_row][0] / o->speedup <= st.t + 1e-12) {
            const pm_plan_sample_t ps = replay_row_sample(model, r->row[*next_row], o->speedup, t0);
            pm_add_plan(pm, &ps);
            (*next_row)++;
        }
        int rc = sim_set_target(s, q, qd, err);
        if (!rc)
            rc = sim_step(s, err);
        if (rc)
            return rc;
        sim_read(s, &st);
        pm_add_state(pm, &st);
    }
    return RSP_OK;
}

static int write_replay_json(const phys_monitor_t *pm, const replay_t *r, const options_t *o, double rtf)
{
    json_t w;
    json_init(&w, stdout);
    json_begin_object(&w);
    json_field_string(&w, "replay", o->replay_path);
    json_field_int(&w, "rows", r->n);
    json_field_number(&w, "duration_s", r->row[r->n - 1][0] / o->speedup);
    json_field_number(&w, "speedup", o->speedup);
    json_field_number(&w, "real_time_factor", rtf);
    json_key(&w, "physics");
    pm_write_summary(pm, &w);
    json_end_object(&w);
    json_newline(&w);
    fflush(stdout);
    return json_status(&w);
}

static void print_replay_text(const phys_monitor_t *pm, double rtf)
{
    printf("%s: %s", PROG, pm->fell ? "FELL" : "stood");
    if (pm->fell)
        printf(" at t = %.3f s (%s)", pm->fell_time, pm->fell_reason);
    printf("\n  advance %.4f m simulated against %.4f m planned (%+.2f %%)\n", pm->sim_advance, pm->plan_advance,
           fabs(pm->plan_advance) > 1e-9 ? 100.0 * (pm->sim_advance / pm->plan_advance - 1) : 0.0);
    printf("  max roll %.2f deg, max pitch %.2f deg, stance slip %.2f mm\n", pm->max_roll * 180 / M_PI,
           pm->max_pitch * 180 / M_PI, 1e3 * pm->slip_max);
    printf("  CoP: min margin to the planned support %.1f mm, %lld steps outside\n", 1e3 * pm->cop_min_margin,
           pm->cop_outside);
    printf("  real-time factor %.1f\n", rtf);
}

static int run_replay(const options_t *o, const rsp_model_t *model, const rsp_physics_params_t *phys)
{
    rsp_err_t err;
    replay_t r;
    if (replay_load(o->replay_path, &r, &err)) {
        cli_error(PROG, "%s", err.message);
        return err.code == RSP_EIO ? 1 : 2;
    }
    sim_t *s = NULL;
    phys_monitor_t pm;
    int rc = sim_create(model, phys, o->model_path, &s, &err);
    if (!rc)
        rc = pm_init(&pm, model, &o->pp, &err);
    else
        memset(&pm, 0, sizeof pm);
    if (!rc)
        rc = sim_reset(s, &r.row[0][1], &r.row[0][5], &err);
    const double t_start = rsp_clock_s();
    double sim_end = 0;
    if (!rc) {
        int next_row = 0;
        const double t0 = o->settle, t_plan_end = t0 + r.row[r.n - 1][0] / o->speedup;
        rc = replay_steps(s, &pm, model, &r, o, t0, t_plan_end, &next_row, &err);
        if (!rc) {
            /* The plan ends with its last row; the hold after it is no plan. */
            for (; next_row < r.n; next_row++) {
                const pm_plan_sample_t ps = replay_row_sample(model, r.row[next_row], o->speedup, t0);
                pm_add_plan(&pm, &ps);
            }
            pm_plan_sample_t hold = pm.plan;
            hold.in_plan = 0;
            pm_add_plan(&pm, &hold);
            rc = replay_steps(s, &pm, model, &r, o, t0, t_plan_end + o->hold, &next_row, &err);
        }
        pm_finish(&pm);
        sim_end = t_plan_end + o->hold;
    }
    const double wall = rsp_clock_s() - t_start;
    const double rtf = wall > 0 ? sim_end / wall : INFINITY;
    int status = 0;
    if (rc) {
        cli_error(PROG, "%s", err.message);
        status = 1;
    } else if (o->json) {
        status = write_replay_json(&pm, &r, o, rtf) ? 1 : 0;
    } else {
        print_replay_text(&pm, rtf);
    }
    pm_free(&pm);
    sim_destroy(s);
    replay_free(&r);
    return status;
}

/* ---- LCM ------------------------------------------------------------------ */

typedef struct robot {
    const rsp_model_t *model;
    sim_t *sim;
    fr_monitor_t fr;
    phys_monitor_t pm;
    int have_target, new_target;
    rsp_joint_setpoint_t target;
    double target_time; /* sim time when the target arrived */
    long long setpoints_in, refused;
} robot_t;

static void on_setpoint(const lcm_recv_buf_t *rbuf, const char *channel, const rsp_joint_setpoint_t *msg, void *user)
{
    (void)rbuf;
    (void)channel;
    robot_t *r = user;
    if (!fr_monitor_take(&r->fr, msg, robot_loop_identity()))
        return;
    r->setpoints_in++;
    for (int j = 0; j < RSP_NUM_JOINTS + 4; j++) {
        const double v = j < RSP_NUM_JOINTS ? msg->q[j] : msg->body[j - RSP_NUM_JOINTS];
        const double vd = j < RSP_NUM_JOINTS ? msg->qd[j] : 0.0;
        if (!isfinite(v) || !isfinite(vd)) {
            if (r->refused++ < 5)
                cli_error(PROG, "refused setpoint seq %lld: value %d (joints, then the body pose) is not finite", (long long)msg->seq, j);
            return;
        }
    }
    pm_plan_sample_t s;
    memset(&s, 0, sizeof s);
    s.t = 1e-6 * (double)msg->utime;
    memcpy(s.body, msg->body, sizeof s.body);
    memcpy(s.q, msg->q, sizeof s.q);
    s.stance_mask = msg->stance_mask;
    /* The gait proper: a plan's phases (the reposition before it and holds
     * have phase -1). */
    s.in_plan = msg->request_id != 0 && msg->phase >= 0;
    pm_add_plan(&r->pm, &s);
    r->target = *msg;
    r->have_target = r->new_target = 1;
}

static void on_status(const lcm_recv_buf_t *rbuf, const char *channel, const rsp_plan_status_t *msg, void *user)
{
    (void)rbuf;
    (void)channel;
    robot_t *r = user;
    fr_monitor_add_status(&r->fr, msg);
}

static int publish_state(lcm_t *lcm, const robot_t *r, const sim_state_t *st, long long seq)
{
    rsp_robot_state_t m;
    memset(&m, 0, sizeof m);
    m.utime = rsp_clock_us();
    m.seq = seq;
    m.robot_id = robot_loop_identity();
    m.setpoint_seq = r->have_target ? r->target.seq : 0;
    memcpy(m.q, st->q, sizeof m.q);
    memcpy(m.qd, st->qd, sizeof m.qd);
    memcpy(m.body, st->body_pos, 3 * sizeof(double));
    m.body[3] = st->yaw;
    m.stance_mask = (int8_t)st->contact_mask;
    return rsp_robot_state_t_publish(lcm, CH_STATE, &m);
}

static int publish_heartbeat(lcm_t *lcm, const robot_t *r, long long seq, long long states, long long missed,
                             char *hash)
{
    rsp_heartbeat_t hb;
    memset(&hb, 0, sizeof hb);
    char proc[] = "rsp-sim-robot";
    hb.utime = rsp_clock_us();
    hb.seq = seq;
    hb.process = proc;
    hb.pid = (int32_t)getpid();
    hb.model_hash = hash;
    hb.state = RSP_HEARTBEAT_T_STATE_NONE;
    hb.request_id = r->have_target ? r->target.request_id : 0;
    hb.setpoints = r->setpoints_in;
    hb.robot_states = states;
    hb.missed_deadlines = missed;
    return rsp_heartbeat_t_publish(lcm, CH_HEARTBEAT, &hb);
}

typedef struct loop_stats {
    long long steps, states, beats, missed, dropped;
    double wall_s;
} loop_stats_t;

/* One physics step with the latest setpoint as the servo target, carried
 * forward at its joint rates between setpoints (they come at the daemon's
 * rate, slower than the physics; a held step would make the servo see a
 * sawtooth), for at most EXTRAPOLATE_MAX_S after it arrived. */
#define EXTRAPOLATE_MAX_S 0.01

static int lcm_step(robot_t *r, sim_state_t *st, rsp_err_t *err)
{
    if (r->new_target) {
        r->new_target = 0;
        r->target_time = st->t;
    }
    if (r->have_target) {
        double h = st->t - r->target_time, q[RSP_NUM_JOINTS];
        h = h < EXTRAPOLATE_MAX_S ? h : EXTRAPOLATE_MAX_S;
        for (int j = 0; j < RSP_NUM_JOINTS; j++)
            q[j] = r->target.q[j] + h * r->target.qd[j];
        if (sim_set_target(r->sim, q, r->target.qd, err) != RSP_OK) {
            /* carried forward out of range: refused, the servo keeps the last target */
            if (r->refused++ < 5)
                cli_error(PROG, "refused setpoint seq %lld: %s", (long long)r->target.seq, err->message);
            r->have_target = 0;
        }
    }
    const int rc = sim_step(r->sim, err);
    if (rc)
        return rc;
    sim_read(r->sim, st);
    pm_add_state(&r->pm, st);
    return RSP_OK;
}

/* The simulation follows the wall clock: every 1 ms deadline it steps until
 * its time catches up with the time since start (normally one step), so the
 * setpoints, which arrive on the daemon's clock, meet the physics at the right
 * time. A backlog beyond MAX_CATCH_UP steps (the machine is overloaded) is
 * dropped and counted, and shows in the real-time factor. */
#define MAX_CATCH_UP 50

static int lcm_publish_due(lcm_t *lcm, robot_t *r, const sim_state_t *st, const options_t *o, char *hash,
                           loop_stats_t *ls, int64_t now, int64_t *next_state, int64_t *next_beat)
{
    if (now >= *next_state) {
        if (publish_state(lcm, r, st, ++ls->states) != 0) {
            cli_error(PROG, "cannot publish on %s", CH_STATE);
            return 1;
        }
        *next_state += (int64_t)llround(1e9 / o->rate);
        if (*next_state <= now)
            *next_state = now + (int64_t)llround(1e9 / o->rate);
    }
    if (now >= *next_beat) {
        if (publish_heartbeat(lcm, r, ++ls->beats, ls->states, ls->missed, hash) != 0) {
            cli_error(PROG, "cannot publish on %s", CH_HEARTBEAT);
            return 1;
        }
        *next_beat = now + 1000000000;
    }
    return 0;
}

static int lcm_loop(lcm_t *lcm, robot_t *r, const options_t *o, char *hash, loop_stats_t *ls)
{
    const int fd = lcm_get_fileno(lcm);
    const double dt = sim_timestep(r->sim);
    const int64_t period = (int64_t)llround(1e9 * dt);
    const int64_t start = rsp_clock_ns();
    int64_t deadline = start, next_beat = start, next_state = start;
    long long dropped = 0; /* steps given up to overload */
    rsp_err_t err;
    sim_state_t st;
    sim_read(r->sim, &st);
    while (!robot_loop_stop) {
        if (robot_loop_drain(lcm, fd)) {
            cli_error(PROG, "LCM receive failed");
            return 1;
        }
        const int64_t now = rsp_clock_ns();
        long long due = (now - start) / period + 1 - dropped - ls->steps;
        if (due > 1)
            ls->missed++;
        if (due > MAX_CATCH_UP) {
            dropped += due - 1;
            due = 1;
        }
        for (long long k = 0; k < due; k++) {
            if (lcm_step(r, &st, &err)) {
                cli_error(PROG, "%s", err.message);
                return 1;
            }
            ls->steps++;
        }
        if (lcm_publish_due(lcm, r, &st, o, hash, ls, rsp_clock_ns(), &next_state, &next_beat))
            return 1;
        deadline += period;
        if (rsp_clock_ns() > deadline + period)
            deadline = rsp_clock_ns(); /* late: the next round steps what is due */
        if (robot_loop_wait_until(lcm, fd, deadline, &robot_loop_stop)) {
            cli_error(PROG, "LCM receive failed");
            return 1;
        }
    }
    robot_loop_flush(lcm, fd);
    ls->wall_s = 1e-9 * (double)(rsp_clock_ns() - start);
    ls->dropped = dropped;
    return 0;
}

static int write_lcm_summary(FILE *f, const robot_t *r, const loop_stats_t *ls)
{
    json_t w;
    json_init(&w, f);
    json_begin_object(&w);
    fr_monitor_write_fields(&r->fr, &w);
    json_field_int(&w, "setpoints_refused", r->refused);
    json_field_int(&w, "missed_deadlines", ls->missed);
    json_field_int(&w, "dropped_steps", ls->dropped);
    json_field_number(&w, "real_time_factor", ls->wall_s > 0 ? (double)ls->steps * sim_timestep(r->sim) / ls->wall_s : 0);
    json_key(&w, "physics");
    pm_write_summary(&r->pm, &w);
    json_end_object(&w);
    json_newline(&w);
    fflush(f);
    return json_status(&w);
}

static int open_lcm(const options_t *o, robot_t *r, lcm_t **out, rsp_joint_setpoint_t_subscription_t **ssub,
                    rsp_plan_status_t_subscription_t **psub)
{
    lcm_t *lcm = lcm_create(o->url);
    if (!lcm) {
        const char *shown = o->url ? o->url : getenv("LCM_DEFAULT_URL");
        cli_error(PROG, "cannot create an LCM instance for %s (check the URL; udpm:// also needs an interface "
                  "that is up with a multicast route)", shown && shown[0] ? shown : "LCM's default URL");
        return 1;
    }
    *ssub = rsp_joint_setpoint_t_subscribe(lcm, CH_SETPOINT, on_setpoint, r);
    *psub = rsp_plan_status_t_subscribe(lcm, CH_STATUS, on_status, r);
    if (!*ssub || !*psub) {
        cli_error(PROG, "cannot subscribe to %s / %s", CH_SETPOINT, CH_STATUS);
        lcm_destroy(lcm);
        return 1;
    }
    rsp_joint_setpoint_t_subscription_set_queue_capacity(*ssub, 1000);
    rsp_plan_status_t_subscription_set_queue_capacity(*psub, 100);
    *out = lcm;
    return 0;
}

static int write_summaries(const options_t *o, const robot_t *r, const loop_stats_t *ls)
{
    int status = write_lcm_summary(stdout, r, ls) ? 1 : 0;
    if (status)
        cli_error(PROG, "cannot write the summary to stdout");
    if (o->summary_out) {
        FILE *f = fopen(o->summary_out, "w");
        if (!f || write_lcm_summary(f, r, ls) | (fclose(f) != 0)) {
            cli_error(PROG, "cannot write %s", o->summary_out);
            status = 1;
        }
    }
    return status;
}

static int run_lcm(const options_t *o, const rsp_model_t *model, const rsp_physics_params_t *phys)
{
    static robot_t r; /* the monitors' histories are large-ish: off the stack */
    memset(&r, 0, sizeof r);
    r.model = model;
    rsp_err_t err;
    if (sim_create(model, phys, o->model_path, &r.sim, &err)) {
        cli_error(PROG, "%s", err.message);
        return 1;
    }
    int status = 0;
    if (fr_monitor_init(&r.fr, model, &o->fp, &err)) {
        cli_error(PROG, "%s", err.message);
        sim_destroy(r.sim);
        return 1;
    }
    if (pm_init(&r.pm, model, &o->pp, &err)) {
        cli_error(PROG, "%s", err.message);
        fr_monitor_free(&r.fr);
        sim_destroy(r.sim);
        return 1;
    }
    char hash[65];
    rsp_model_hash_hex(model, hash);
    lcm_t *lcm = NULL;
    rsp_joint_setpoint_t_subscription_t *ssub = NULL;
    rsp_plan_status_t_subscription_t *psub = NULL;
    loop_stats_t ls = {0};
    if (robot_loop_on_stop_signals()) {
        cli_error(PROG, "cannot install the SIGINT/SIGTERM handlers");
        status = 1;
    } else if (open_lcm(o, &r, &lcm, &ssub, &psub)) {
        status = 1;
    } else {
        status = lcm_loop(lcm, &r, o, hash, &ls);
        rsp_joint_setpoint_t_unsubscribe(lcm, ssub);
        rsp_plan_status_t_unsubscribe(lcm, psub);
        lcm_destroy(lcm);
    }
    fr_monitor_finish(&r.fr);
    pm_finish(&r.pm);
    if (!status)
        status = write_summaries(o, &r, &ls);
    pm_free(&r.pm);
    fr_monitor_free(&r.fr);
    sim_destroy(r.sim);
    return status;
}

int main(int argc, char **argv)
{
    if (cli_version(PROG, argc, argv))
        return 0;
    options_t o;
    const int pa = parse_args(argc, argv, &o);
    if (pa)
        return pa == 1 ? 0 : CLI_EXIT_USAGE;
    rsp_model_t *model = cli_default_model(PROG);
    if (!model)
        return 1;
    const int status = o.replay_path ? run_replay(&o, model, &o.phys) : run_lcm(&o, model, &o.phys);
    rsp_model_destroy(model);
    return status;
}
