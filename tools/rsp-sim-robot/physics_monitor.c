/* The simulated robot's verdict (physics_monitor.h). */
#include "physics_monitor.h"

#include <math.h>
#include <string.h>

#include "rsp/rsp_kinematics.h"
#include "rsp/rsp_support_polygon.h"

int pm_init(phys_monitor_t *m, const rsp_model_t *model, const pm_params_t *p, rsp_err_t *err)
{
    memset(m, 0, sizeof *m);
    m->model = model;
    m->p = *p;
    int rc = rsp_data_create(model, &m->data, err);
    if (!rc)
        rc = rsp_zmp_work_create(model, &m->zw, err);
    if (rc) {
        pm_free(m);
        return rc;
    }
    m->slip_limb = -1;
    m->early_limb = -1;
    m->min_height = INFINITY;
    m->cop_min_margin = INFINITY;
    return RSP_OK;
}

void pm_free(phys_monitor_t *m)
{
    rsp_zmp_work_destroy(m->zw);
    rsp_data_destroy(m->data);
    m->zw = NULL;
    m->data = NULL;
}

static void sample_config(const pm_plan_sample_t *s, rsp_config_t *c)
{
    memset(c, 0, sizeof *c);
    memcpy(c->base_pos, s->body, 3 * sizeof(double));
    const double cy = cos(s->body[3]), sy = sin(s->body[3]);
    const double R[9] = {cy, -sy, 0, sy, cy, 0, 0, 0, 1};
    memcpy(c->base_R, R, sizeof R);
    memcpy(c->q, s->q, sizeof c->q);
}

/* The planned sole heights above the floor and the stance mask. */
static void plan_soles(phys_monitor_t *m, const pm_plan_sample_t *s)
{
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        rsp_limb_frames_t f;
        rsp_limb_fk(m->model, (rsp_limb_t)l, &s->q[RSP_LIMB_JOINTS * l], &f);
        const double z = s->body[2] + f.sole[2];
        m->plan_sole_falling[l] = m->have_plan && z < m->plan_sole_z[l] - 1e-9;
        m->plan_sole_z[l] = z;
    }
}

/* The true ZMP at the middle of the last three samples when they are evenly
 * spaced (within 1 us); otherwise the previous one stays. */
static void plan_zmp(phys_monitor_t *m)
{
    if (m->n_hist < 3)
        return;
    const double dt = m->hist[1].t - m->hist[0].t, dt2 = m->hist[2].t - m->hist[1].t;
    if (!(dt > 0) || fabs(dt2 - dt) > 1e-6)
        return;
    rsp_config_t c[3];
    for (int i = 0; i < 3; i++)
        sample_config(&m->hist[i], &c[i]);
    double z[2];
    if (rsp_true_zmp(m->model, m->zw, c, dt, z, NULL) == RSP_OK) {
        m->zmp[0] = z[0];
        m->zmp[1] = z[1];
        m->have_zmp = 1;
    }
}

static void close_stretch(phys_monitor_t *m)
{
    if (!m->in_stretch)
        return;
    m->plan_advance += m->plan_x_last - m->stretch_plan_x0;
    m->sim_advance += m->sim_x_last - m->stretch_sim_x0;
    m->in_stretch = 0;
    m->stretches++;
}

void pm_add_plan(phys_monitor_t *m, const pm_plan_sample_t *s)
{
    if (m->n_hist == 3) {
        m->hist[0] = m->hist[1];
        m->hist[1] = m->hist[2];
        m->n_hist = 2;
    }
    m->hist[m->n_hist++] = *s;
    plan_zmp(m);
    plan_soles(m, s);
    if (s->in_plan) {
        if (!m->in_stretch) {
            m->in_stretch = 1;
            m->stretch_plan_x0 = s->body[0];
            m->stretch_sim_x0 = m->sim_x_last;
        } else {
            m->plan_time += s->t - m->plan.t;
        }
        m->plan_x_last = s->body[0];
    } else {
        close_stretch(m);
    }
    m->plan = *s;
    m->have_plan = 1;
}

static void mark_fall(phys_monitor_t *m, const char *why)
{
    if (m->fell)
        return;
    m->fell = 1;
    m->fell_time = m->sim_time;
    m->fell_reason = why;
}

static void track_slip(phys_monitor_t *m, const sim_state_t *st)
{
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        const int planned = m->have_plan && m->plan.in_plan && (m->plan.stance_mask & (1 << l));
        const int touching = (st->contact_mask >> l) & 1;
        /* early touchdown: the swing sole comes down on the floor before the
         * plan does (a sole still touching while the plan lifts it is a late
         * lift-off: a stance leg's sag springing back) */
        if (m->have_plan && m->plan.in_plan && !planned && touching && m->plan_sole_falling[l] &&
            m->plan_sole_z[l] > m->early_touchdown) {
            m->early_touchdown = m->plan_sole_z[l];
            m->early_limb = l;
        }
        if (!planned || !touching) {
            m->slip_open[l] = 0;
            continue;
        }
        if (!m->slip_open[l]) {
            m->slip_open[l] = 1;
            m->slip_ref[l][0] = st->sole[l][0];
            m->slip_ref[l][1] = st->sole[l][1];
            continue;
        }
        const double d = hypot(st->sole[l][0] - m->slip_ref[l][0], st->sole[l][1] - m->slip_ref[l][1]);
        if (d > m->slip_max) {
            m->slip_max = d;
            m->slip_limb = l;
            m->slip_time = st->t;
        }
    }
}

/* The support a correct execution stands on: the soles the plan has on the
 * ground, and those touching the floor while the plan has them within
 * touchdown_tol of it (lift-off and touch-down: a compressed leg unloads over
 * a few steps, and a compliant robot lands a little early). A swing foot that touches down early, a link or the chassis
 * carrying load put the CoP outside it. */
static int support_soles(const phys_monitor_t *m, const sim_state_t *st, double pts[RSP_NUM_LIMBS][2])
{
    int n = 0;
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        const int planned = (m->plan.stance_mask >> l) & 1;
        const int near = ((st->contact_mask >> l) & 1) && m->plan_sole_z[l] < m->p.touchdown_tol;
        if (planned || near) {
            pts[n][0] = st->sole[l][0];
            pts[n][1] = st->sole[l][1];
            n++;
        }
    }
    return n;
}

static void track_cop(phys_monitor_t *m, const sim_state_t *st)
{
    if (!st->have_cop || !m->have_plan || !m->plan.in_plan)
        return;
    if (m->have_zmp) {
        const double e = hypot(st->cop[0] - m->zmp[0], st->cop[1] - m->zmp[1]);
        m->cop_err.sum += e;
        m->cop_err.sum2 += e * e;
        m->cop_err.n++;
        if (e > m->cop_err.max)
            m->cop_err.max = e;
    }
    double pts[RSP_NUM_LIMBS][2];
    const int n = support_soles(m, st, pts);
    const double d = n ? rsp_hull_signed_distance(pts, n, st->cop) + rsp_model_get_params(m->model)->foot_radius
                       : -INFINITY;
    m->cop_samples++;
    if (d < m->cop_min_margin)
        m->cop_min_margin = d;
    if (d < 0)
        m->cop_outside++;
}

void pm_add_state(phys_monitor_t *m, const sim_state_t *st)
{
    m->steps++;
    m->sim_time = st->t;
    m->sim_x_last = st->body_pos[0];
    if (fabs(st->roll) > m->max_roll)
        m->max_roll = fabs(st->roll);
    if (fabs(st->pitch) > m->max_pitch)
        m->max_pitch = fabs(st->pitch);
    if (st->body_pos[2] < m->min_height)
        m->min_height = st->body_pos[2];
    if (st->chassis_floor)
        mark_fall(m, "chassis on the floor");
    else if (st->body_pos[2] < m->p.fall_height)
        mark_fall(m, "chassis below the fall height");
    else if (fabs(st->roll) > m->p.fall_tilt || fabs(st->pitch) > m->p.fall_tilt)
        mark_fall(m, "tilt beyond the fall limit");
    m->link_floor |= st->link_floor;
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        if (fabs(st->tau[j]) > m->tau_peak[j]) {
            m->tau_peak[j] = fabs(st->tau[j]);
            if (m->tau_peak[j] > m->tau_peak_max) {
                m->tau_peak_max = m->tau_peak[j];
                m->tau_peak_time = st->t;
                m->tau_peak_in_plan = m->have_plan && m->plan.in_plan;
            }
        }
    if (st->saturated && m->saturated_steps++ == 0)
        m->saturated_first = st->t;
    track_slip(m, st);
    track_cop(m, st);
}

void pm_finish(phys_monitor_t *m) { close_stretch(m); }

static double deg(double r) { return r * 180.0 / M_PI; }


static void write_cop(const phys_monitor_t *m, json_t *w)
{
    json_key(w, "cop");
    json_begin_object(w);
    const pm_running_t *e = &m->cop_err;
    json_field_int(w, "samples", m->cop_samples);
    json_field_int(w, "zmp_samples", e->n);
    const double mean = e->n ? e->sum / (double)e->n : 0.0;
    const double var = e->n ? e->sum2 / (double)e->n - mean * mean : 0.0;
    json_field_number_or_null(w, "error_mean_m", e->n > 0, mean);
    json_field_number_or_null(w, "error_std_m", e->n > 0, sqrt(var > 0 ? var : 0));
    json_field_number_or_null(w, "error_max_m", e->n > 0, e->max);
    /* -inf: a step with no support at all */
    json_field_number_or_null(w, "min_support_margin_m", m->cop_samples > 0, m->cop_min_margin);
    json_field_number_or_null(w, "max_excursion_m", m->cop_samples > 0,
                  m->cop_min_margin < 0 ? (isfinite(m->cop_min_margin) ? -m->cop_min_margin : 1e9) : 0.0);
    json_field_int(w, "outside_steps", m->cop_outside);
    json_end_object(w);
}

void pm_write_summary(const phys_monitor_t *m, json_t *w)
{
    json_begin_object(w);
    json_field_bool(w, "fell", m->fell);
    json_field_number_or_null(w, "fell_time_s", m->fell, m->fell_time);
    json_field_string(w, "fell_reason", m->fell ? m->fell_reason : NULL);
    json_field_number(w, "sim_time_s", m->sim_time);
    json_field_int(w, "steps", m->steps);
    json_field_int(w, "plan_stretches", m->stretches);
    json_field_number(w, "plan_time_s", m->plan_time);
    json_field_number(w, "advance_planned_m", m->plan_advance);
    json_field_number(w, "advance_simulated_m", m->sim_advance);
    json_field_number_or_null(w, "advance_error", fabs(m->plan_advance) > 1e-9, m->sim_advance / m->plan_advance - 1);
    json_field_number(w, "max_roll_deg", deg(m->max_roll));
    json_field_number(w, "max_pitch_deg", deg(m->max_pitch));
    json_field_number_or_null(w, "min_height_m", m->steps > 0, m->min_height);
    json_field_number(w, "stance_slip_max_m", m->slip_max);
    json_field_string(w, "stance_slip_limb", m->slip_limb >= 0 ? rsp_limb_name((rsp_limb_t)m->slip_limb) : NULL);
    json_field_number_or_null(w, "stance_slip_time_s", m->slip_limb >= 0, m->slip_time);
    json_field_number(w, "early_touchdown_max_m", m->early_touchdown);
    json_field_string(w, "early_touchdown_limb", m->early_limb >= 0 ? rsp_limb_name((rsp_limb_t)m->early_limb) : NULL);
    json_field_number(w, "peak_torque_nm", m->tau_peak_max);
    json_field_number_or_null(w, "peak_torque_time_s", m->tau_peak_max > 0, m->tau_peak_time);
    json_field_bool(w, "peak_torque_in_plan", m->tau_peak_in_plan);
    json_key(w, "peak_torque_per_joint_nm");
    json_number_array(w, m->tau_peak, RSP_NUM_JOINTS);
    json_field_int(w, "torque_saturated_steps", m->saturated_steps);
    json_field_number_or_null(w, "torque_saturated_first_s", m->saturated_steps > 0, m->saturated_first);
    json_field_bool(w, "link_floor_contact", m->link_floor);
    write_cop(m, w);
    json_end_object(w);
}
