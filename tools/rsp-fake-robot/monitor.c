/* The fake robot's judge of the setpoint stream (monitor.h). */
#include "monitor.h"

#include "rsp/rsp_support_polygon.h"

#include "rsp/rsp_ik.h"
#include "rsp/rsp_kinematics.h"
#include "rsp/rsp_time_scaling.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

static const char *const KIND_NAME[FR_V_COUNT] = {"velocity", "joint_limit", "slip", "support", "gaps", "accel"};

/* The last phase of a gait cycle: crawl 0..7, two-at-a-time 0..3. */
static int last_phase(int gait) { return gait == 1 ? 7 : 3; }

static void violation(fr_monitor_t *m, int kind, const rsp_joint_setpoint_t *sp, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static void violation(fr_monitor_t *m, int kind, const rsp_joint_setpoint_t *sp, const char *fmt, ...)
{
    const long long n = ++m->violations[kind];
    if (!m->p.report || n > m->p.report_max)
        return;
    fprintf(m->p.report, "rsp-fake-robot: %s violation at setpoint seq %lld (request %lld, plan time %.4f s): ",
            KIND_NAME[kind], (long long)sp->seq, (long long)sp->request_id, sp->plan_time);
    va_list ap;
    va_start(ap, fmt);
    vfprintf(m->p.report, fmt, ap);
    va_end(ap);
    if (n == m->p.report_max)
        fprintf(m->p.report, " (further %s violations are only counted)", KIND_NAME[kind]);
    fputc('\n', m->p.report);
}

int fr_monitor_init(fr_monitor_t *m, const rsp_model_t *model, const fr_params_t *p, rsp_err_t *err)
{
    memset(m, 0, sizeof *m);
    m->model = model;
    m->p = *p;
    if (!(m->p.joint_speed_limit > 0))
        m->p.joint_speed_limit = rsp_model_get_params(model)->v_max;
    if (!(m->p.joint_accel_limit > 0))
        m->p.joint_accel_limit = RSP_AMAX_DEFAULT;
    if (rsp_data_create(model, &m->data, err))
        return -1;
    if (rsp_zmp_work_create(model, &m->zw, err)) {
        rsp_data_destroy(m->data);
        m->data = NULL;
        return -1;
    }
    return 0;
}

void fr_monitor_free(fr_monitor_t *m)
{
    rsp_zmp_work_destroy(m->zw);
    rsp_data_destroy(m->data);
    free(m->cycle_speeds);
    memset(m, 0, sizeof *m);
}

static void config_of(const rsp_joint_setpoint_t *sp, rsp_config_t *c)
{
    memset(c, 0, sizeof *c);
    for (int i = 0; i < 3; i++)
        c->base_pos[i] = sp->body[i];
    const double cy = cos(sp->body[3]), sy = sin(sp->body[3]);
    const double R[9] = {cy, -sy, 0, sy, cy, 0, 0, 0, 1};
    memcpy(c->base_R, R, sizeof R);
    memcpy(c->q, sp->q, sizeof c->q);
}

/* Sole centres relative to the body, in world orientation: R(yaw) FK. */
static void soles_rel(const rsp_model_t *model, const rsp_joint_setpoint_t *sp, double rel[RSP_NUM_LIMBS][3])
{
    const double cy = cos(sp->body[3]), sy = sin(sp->body[3]);
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        rsp_limb_frames_t f;
        rsp_limb_fk(model, (rsp_limb_t)l, &sp->q[RSP_LIMB_JOINTS * l], &f);
        rel[l][0] = cy * f.sole[0] - sy * f.sole[1];
        rel[l][1] = sy * f.sole[0] + cy * f.sole[1];
        rel[l][2] = f.sole[2];
    }
}

static int finite_setpoint(const rsp_joint_setpoint_t *sp)
{
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        if (!isfinite(sp->q[j]))
            return 0;
    for (int i = 0; i < 4; i++)
        if (!isfinite(sp->body[i]))
            return 0;
    return isfinite(sp->vmax) && isfinite(sp->plan_time);
}

double fr_hull_signed_distance(const double (*pts)[2], int n, const double z[2])
{
    double s[8][2];
    if (n > 8)
        n = 8;
    if (n > 0)
        memcpy(s, pts, sizeof(double[2]) * (size_t)n);
    return rsp_hull_signed_distance(s, n, z);
}

static int cmp_i64(const void *a, const void *b)
{
    const int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* The setpoint period: the median of the recent steps between consecutive
 * seqs (a single short or long step does not move it); 0 before any. */
static int64_t recent_period(const fr_monitor_t *m)
{
    const int n = m->n_steps < FR_PERIOD_WINDOW ? (int)m->n_steps : FR_PERIOD_WINDOW;
    if (n == 0)
        return 0;
    int64_t v[FR_PERIOD_WINDOW];
    memcpy(v, m->steps_us, sizeof(int64_t) * (size_t)n);
    qsort(v, (size_t)n, sizeof v[0], cmp_i64);
    return v[n / 2];
}

static int consecutive(const rsp_joint_setpoint_t *a, const rsp_joint_setpoint_t *b) { return b->seq == a->seq + 1; }

/* Support check of hist[i] (i = 1 or 2): true ZMP from hist[i-1..i+1] when
 * use_zmp, else the COM. */
static void check_support(fr_monitor_t *m, int i, int use_zmp)
{
    const rsp_joint_setpoint_t *sp = &m->hist[i];
    /* A repositioning move (phase -1, no foot marked on the ground, inside a
     * plan) places the feet; it is not a walking motion and has no support
     * polygon to check: this robot is taken to be supported meanwhile. */
    if (sp->request_id != 0 && sp->phase == -1 && (sp->stance_mask & 0xf) == 0)
        return;
    /* The crawl is quasi-static (its plans keep the COM inside the support,
     * and its saturation timing has velocity steps at phase boundaries that
     * make the true ZMP meaningless there); the two-at-a-time gait is
     * dynamic: its true ZMP is what must stay inside. */
    if (sp->gait != 2)
        use_zmp = 0;
    double soles[RSP_NUM_LIMBS][2];
    int ns = 0;
    for (int l = 0; l < RSP_NUM_LIMBS; l++)
        if (sp->stance_mask & (1 << l)) {
            soles[ns][0] = sp->body[0] + m->rel[i][l][0];
            soles[ns][1] = sp->body[1] + m->rel[i][l][1];
            ns++;
        }
    if (ns < 2) {
        violation(m, FR_V_SUPPORT, sp, "%d stance foot/feet (stance mask 0x%x): no support polygon", ns,
                  (unsigned)(uint8_t)sp->stance_mask);
        return;
    }
    double pt[3];
    const char *what = use_zmp ? "true ZMP" : "COM";
    if (use_zmp) {
        rsp_config_t c[3];
        for (int k = 0; k < 3; k++)
            config_of(&m->hist[i - 1 + k], &c[k]);
        const double dt = 0.5e-6 * (double)(m->hist[i + 1].utime - m->hist[i - 1].utime);
        double zmp[2];
        if (rsp_true_zmp(m->model, m->zw, c, dt, zmp, NULL)) {
            violation(m, FR_V_SUPPORT, sp, "no upward ground force (the true ZMP is undefined)");
            return;
        }
        pt[0] = zmp[0];
        pt[1] = zmp[1];
    } else {
        rsp_config_t c;
        config_of(sp, &c);
        if (rsp_model_com(m->model, m->data, &c, pt)) {
            violation(m, FR_V_SUPPORT, sp, "the COM cannot be computed");
            return;
        }
    }
    const double margin =
        fr_hull_signed_distance((const double(*)[2])soles, ns, pt) + rsp_model_get_params(m->model)->foot_radius;
    if (!(margin >= m->p.zmp_margin))
        violation(m, FR_V_SUPPORT, sp, "%s (%.4f, %.4f) has margin %.4f m to the %d-foot support, below %.4f m", what,
                  pt[0], pt[1], margin, ns, m->p.zmp_margin);
}

static void close_cycle(fr_monitor_t *m, int64_t t_end, int complete)
{
    m->cycle_open = 0;
    const double T = 1e-6 * (double)(t_end - m->cycle_t0);
    if (!complete || !(T > 0))
        return;
    if (m->n_cycles == m->cap_cycles) {
        const int cap = m->cap_cycles ? 2 * m->cap_cycles : 64;
        double *v = realloc(m->cycle_speeds, sizeof(double) * (size_t)cap);
        if (!v)
            return;
        m->cycle_speeds = v;
        m->cap_cycles = cap;
    }
    m->cycle_speeds[m->n_cycles++] = (m->body[0] - m->cycle_x0) / T;
}

/* Joint limits: the first limb outside them, described by its first joint
 * out of range. */
static void check_joint_limits(fr_monitor_t *m, const rsp_joint_setpoint_t *cur)
{
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        const double *q = &cur->q[RSP_LIMB_JOINTS * l];
        if (!rsp_within_limits(m->model, q)) {
            const rsp_model_params_t *P = rsp_model_get_params(m->model);
            int j = 0;
            while (j < RSP_LIMB_JOINTS - 1 && q[j] >= P->q_min[j] && q[j] <= P->q_max[j])
                j++;
            violation(m, FR_V_JOINT_LIMIT, cur, "%s q%d = %.4f rad outside [%.4f, %.4f]",
                      rsp_limb_name((rsp_limb_t)l), j + 1, q[j], P->q_min[j], P->q_max[j]);
            break;
        }
    }
}

/* Gaps: a seq jump, a utime that does not increase, or a time step over the
 * limit while a plan runs; a step between consecutive seqs joins the period
 * window. */
static void check_gaps(fr_monitor_t *m, const rsp_joint_setpoint_t *prev, const rsp_joint_setpoint_t *cur,
                       int64_t dt_us, double dt, int cons)
{
    if (!cons)
        violation(m, FR_V_GAPS, cur, "seq jumps from %lld to %lld", (long long)prev->seq, (long long)cur->seq);
    else if (dt_us <= 0)
        violation(m, FR_V_GAPS, cur, "utime does not increase (%lld us after the previous setpoint)",
                  (long long)dt_us);
    else {
        const int64_t period = recent_period(m);
        if (m->p.max_gap_s > 0.0) {
            if (prev->request_id != 0 && cur->request_id != 0 && dt > m->p.max_gap_s)
                violation(m, FR_V_GAPS, cur, "%.4f s since the previous setpoint, over --max-gap-ms %.1f", dt,
                          1e3 * m->p.max_gap_s);
        } else if (prev->request_id != 0 && cur->request_id != 0 && period > 0 && dt_us > 3 * period)
            violation(m, FR_V_GAPS, cur, "%.4f s since the previous setpoint, over 3 periods of %.4f s", dt,
                      1e-6 * (double)period);
        m->steps_us[m->n_steps++ % FR_PERIOD_WINDOW] = dt_us;
    }
}

/* Joint speeds: the fastest joint against the setpoint's vmax. */
static void check_joint_speeds(fr_monitor_t *m, const rsp_joint_setpoint_t *prev, const rsp_joint_setpoint_t *cur,
                               int64_t dt_us, double dt)
{
    if (dt_us > 0) {
        double worst = 0.0;
        int wj = 0;
        for (int j = 0; j < RSP_NUM_JOINTS; j++) {
            const double v = fabs(cur->q[j] - prev->q[j]) / dt;
            if (v > worst) {
                worst = v;
                wj = j;
            }
        }
        const int own = isfinite(cur->vmax) && cur->vmax > 0 && cur->vmax < m->p.joint_speed_limit;
        const double v = own ? cur->vmax : m->p.joint_speed_limit;
        if (worst > v * (1 + 1e-3) + 1e-9)
            violation(m, FR_V_VELOCITY, cur, "%s q%d moves at %.4f rad/s, above %s %.4f rad/s",
                      rsp_limb_name((rsp_limb_t)(wj / RSP_LIMB_JOINTS)), wj % RSP_LIMB_JOINTS + 1, worst,
                      own ? "the setpoint's vmax" : "the robot's joint-speed limit", v);
    }
}

/* Slip and progress from the feet on the ground in both setpoints: the body
 * moves by minus their mean change relative to it (the planned displacement
 * without such a foot), and a plan's steps add to distance and duration. */
static void slip_and_progress(fr_monitor_t *m, const rsp_joint_setpoint_t *prev, const rsp_joint_setpoint_t *cur,
                              const double rel[RSP_NUM_LIMBS][3], int64_t dt_us, double dt, int cons)
{
    double d[3] = {0, 0, 0};
    const int common = cons ? (prev->stance_mask & cur->stance_mask) & 0xf : 0;
    int nc = 0;
    double worst = 0.0;
    int wl = 0;
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        if (!(common & (1 << l)))
            continue;
        double slip2 = 0.0;
        for (int i = 0; i < 3; i++) {
            const double dr = rel[l][i] - m->rel[2][l][i];
            d[i] -= dr;
            const double dw = (cur->body[i] + rel[l][i]) - (prev->body[i] + m->rel[2][l][i]);
            slip2 += dw * dw;
        }
        if (sqrt(slip2) > worst) {
            worst = sqrt(slip2);
            wl = l;
        }
        nc++;
    }
    if (worst > m->p.slip_tol)
        violation(m, FR_V_SLIP, cur, "the %s sole moves %.5f m on the ground (tolerance %.5f m)",
                  rsp_limb_name((rsp_limb_t)wl), worst, m->p.slip_tol);
    for (int i = 0; i < 3; i++)
        d[i] = nc ? d[i] / nc : cur->body[i] - prev->body[i];
    for (int i = 0; i < 3; i++)
        m->body[i] += d[i];
    if (prev->request_id != 0 && cur->request_id != 0 && dt_us > 0) {
        m->duration += dt;
        m->distance += d[0];
    }
}

/* Joint accelerations at hist[1] from the evenly spaced triple hist[0..2]. */
static void check_joint_accels(fr_monitor_t *m)
{
    const rsp_joint_setpoint_t *h = m->hist;
    /* a step between two holding setpoints is a resync, to where the robot is */
    if ((h[0].request_id == 0 && h[1].request_id == 0) || (h[1].request_id == 0 && h[2].request_id == 0))
        return;
    const double dt = 0.5e-6 * (double)(h[2].utime - h[0].utime);
    double worst = 0.0;
    int wj = 0;
    for (int j = 0; j < RSP_NUM_JOINTS; j++) {
        const double a = fabs(h[2].q[j] - 2.0 * h[1].q[j] + h[0].q[j]) / (dt * dt);
        if (a > worst) {
            worst = a;
            wj = j;
        }
    }
    m->peak_accel = fmax(m->peak_accel, worst);
    const int own = isfinite(h[1].amax) && h[1].amax > 0 && h[1].amax < m->p.joint_accel_limit;
    const double a = own ? h[1].amax : m->p.joint_accel_limit;
    if (worst > a * (1 + 1e-2))
        violation(m, FR_V_ACCEL, &h[1], "%s q%d accelerates at %.3f rad/s^2, above %s %.3f rad/s^2",
                  rsp_limb_name((rsp_limb_t)(wj / RSP_LIMB_JOINTS)), wj % RSP_LIMB_JOINTS + 1, worst,
                  own ? "the setpoint's amax" : "the robot's joint-acceleration limit", a);
}

/* Shifts the history; the support check of the previous setpoint runs now
 * that its successor is known (true ZMP over an evenly spaced consecutive
 * triple, else the COM). */
static void shift_history(fr_monitor_t *m, const rsp_joint_setpoint_t *cur, const double rel[RSP_NUM_LIMBS][3])
{
    if (m->n_hist) {
        memmove(&m->hist[0], &m->hist[1], 2 * sizeof m->hist[0]);
        memmove(&m->rel[0], &m->rel[1], 2 * sizeof m->rel[0]);
    }
    m->hist[2] = *cur;
    memcpy(m->rel[2], rel, sizeof m->rel[2]);
    const int had = m->n_hist;
    if (m->n_hist < 3)
        m->n_hist++;
    int even = 0;
    if (m->n_hist == 3 && consecutive(&m->hist[0], &m->hist[1]) && consecutive(&m->hist[1], &m->hist[2])) {
        const int64_t a = m->hist[1].utime - m->hist[0].utime, b = m->hist[2].utime - m->hist[1].utime;
        even = a > 0 && b > 0 && llabs((long long)(b - a)) <= 1;
    }
    if (even)
        check_joint_accels(m);
    if (had && m->support_pending)
        check_support(m, 1, even);
    m->support_pending = 1;
}

/* Gait cycles: closes the open cycle at the next start of its request or
 * when the plan leaves the gait's phases, and opens one where one starts. */
static void track_cycles(fr_monitor_t *m, const rsp_joint_setpoint_t *cur, int starts)
{
    if (m->cycle_open) {
        if (starts && cur->request_id == m->cycle_request)
            close_cycle(m, cur->utime, 1);
        else if (cur->request_id != m->cycle_request || cur->gait != m->cycle_gait || cur->phase < 0 ||
                 cur->phase > last_phase(m->cycle_gait))
            close_cycle(m, cur->utime, m->cycle_max_phase >= last_phase(m->cycle_gait));
        else if (cur->phase > m->cycle_max_phase)
            m->cycle_max_phase = cur->phase;
    }
    if (starts) {
        m->cycle_open = 1;
        m->cycle_request = cur->request_id;
        m->cycle_gait = cur->gait;
        m->cycle_max_phase = 0;
        m->cycle_t0 = cur->utime;
        m->cycle_x0 = m->body[0];
    }
}

void fr_monitor_add(fr_monitor_t *m, const rsp_joint_setpoint_t *cur)
{
    m->setpoints++;
    if (!finite_setpoint(cur)) {
        violation(m, FR_V_JOINT_LIMIT, cur, "non-finite joint, body or vmax value (setpoint ignored)");
        return;
    }
    check_joint_limits(m, cur);
    double rel[RSP_NUM_LIMBS][3];
    soles_rel(m->model, cur, rel);

    const rsp_joint_setpoint_t *prev = m->n_hist ? &m->hist[2] : NULL;
    if (!prev) {
        for (int i = 0; i < 3; i++)
            m->body[i] = cur->body[i];
    } else {
        const int64_t dt_us = cur->utime - prev->utime;
        const double dt = 1e-6 * (double)dt_us;
        const int cons = consecutive(prev, cur);
        check_gaps(m, prev, cur, dt_us, dt, cons);
        check_joint_speeds(m, prev, cur, dt_us, dt);
        slip_and_progress(m, prev, cur, (const double(*)[3])rel, dt_us, dt, cons);
    }

    /* A gait cycle starts here (read prev before the shift below). */
    const int starts = cur->request_id != 0 && cur->phase == 0 &&
                       (!prev || prev->phase != 0 || prev->request_id != cur->request_id);

    shift_history(m, cur, (const double(*)[3])rel);
    track_cycles(m, cur, starts);
}

void fr_monitor_finish(fr_monitor_t *m)
{
    if (m->n_hist && m->support_pending) {
        m->support_pending = 0;
        check_support(m, 2, 0); /* no successor: the COM */
    }
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

double fr_monitor_measured_speed(const fr_monitor_t *m)
{
    if (m->n_cycles == 0)
        return NAN;
    double *v = malloc(sizeof(double) * (size_t)m->n_cycles);
    if (!v)
        return NAN;
    memcpy(v, m->cycle_speeds, sizeof(double) * (size_t)m->n_cycles);
    qsort(v, (size_t)m->n_cycles, sizeof v[0], cmp_double);
    const int n = m->n_cycles;
    const double med = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    free(v);
    return med;
}

int fr_monitor_take(fr_monitor_t *m, const rsp_joint_setpoint_t *sp, int64_t own_id)
{
    if (sp->robot_id != own_id) {
        m->setpoints_other++; /* another robot's stream (or one before rspd follows this one) */
        return 0;
    }
    fr_monitor_add(m, sp);
    return 1;
}

void fr_monitor_add_status(fr_monitor_t *m, const rsp_plan_status_t *msg)
{
    if (msg->state != RSP_PLAN_STATUS_T_STATE_REJECTED && isfinite(msg->speed_mps) && msg->speed_mps > 0) {
        m->have_predicted = 1;
        m->predicted_speed = msg->speed_mps;
    }
}

void fr_monitor_write_fields(const fr_monitor_t *m, json_t *w)
{
    const double measured = fr_monitor_measured_speed(m);
    json_field_number(w, "distance", m->distance);
    json_field_number(w, "peak_joint_accel", m->peak_accel);
    json_field_number(w, "duration", m->duration);
    json_field_number_or_null(w, "measured_speed_mps", m->n_cycles > 0, measured);
    json_field_number_or_null(w, "average_speed_mps", m->duration > 0, m->duration > 0 ? m->distance / m->duration : 0.0);
    json_field_number_or_null(w, "predicted_speed_mps", m->have_predicted, m->predicted_speed);
    json_field_int(w, "cycles_measured", m->n_cycles);
    json_key(w, "cycle_speeds_mps");
    json_number_array(w, m->cycle_speeds, m->n_cycles);
    json_field_int(w, "setpoints", m->setpoints);
    json_field_int(w, "setpoints_for_other_robots", m->setpoints_other);
    json_key(w, "violations");
    json_begin_object(w);
    for (int k = 0; k < FR_V_COUNT; k++)
        json_field_int(w, KIND_NAME[k], m->violations[k]);
    json_end_object(w);
}

void fr_monitor_write_summary(const fr_monitor_t *m, json_t *w)
{
    json_begin_object(w);
    fr_monitor_write_fields(m, w);
    json_end_object(w);
    json_newline(w);
}
