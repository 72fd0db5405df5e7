/* The two-at-a-time gait: timing, ZMP reference, preview control, COB from
 * the COM through the nominal map, and the 28 joint trajectories
 * (rsp_zmp_gait.h; Ha & Byl sec. II.B, Fig. 4). */
#include "zmp_gait_internal.h"
#include "rsp/rsp_clock.h"

#include "model_internal.h"
#include "timed_path_internal.h"
#include "rsp/rsp_flat_path.h"
#include "rsp/rsp_ik.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

void rsp_zmp_gait_params_default(rsp_zmp_gait_params_t *p)
{
    if (!p)
        return;
    memset(p, 0, sizeof *p);
    rsp_swing_params_default(&p->legs);
    p->legs.family = RSP_IK_PAPER_3RD_FAMILY; /* the in-house table family (N1); see the header */
    p->step_length = 0.1;
    p->stance_x = 0.60;
    p->stance_y = -0.45;
    rsp_zmp_timing_default(&p->timing, RSP_ZMP_TIMING_SQRT);
    p->timing.step_height = p->legs.step_height;
    rsp_preview_params_default(&p->preview);
    p->preview.z_c = NAN;
    p->cycles = 4;
    p->t_start = 1.6;
    p->t_stop = 1.6;
    p->zmp_margin = 0.0;
    p->ts_zmp_margin = RSP_TS_ZMP_MARGIN_DEFAULT;
    p->mu = RSP_TS_MU_DEFAULT;
    p->com_iterations = 0;
}

int rsp_zmp_plan_create(const rsp_model_t *model, const rsp_ik_table_t *table, int capacity,
                        rsp_zmp_plan_t **out, rsp_err_t *err)
{
    if (!model || !table || !out || capacity < 16 || capacity > (1 << 22))
        return rsp_err_set(err, RSP_EINVAL, "zmp plan: NULL model or table, or capacity %d outside 16..4194304",
                           capacity);
    *out = NULL;
    rsp_zmp_plan_t *p = calloc(1, sizeof *p);
    if (!p)
        return rsp_err_set(err, RSP_ENOMEM, "zmp plan: out of memory");
    p->model = model;
    p->table = table;
    p->cap = capacity;
    const size_t n = (size_t)capacity;
    p->t = malloc(sizeof *p->t * n);
    p->body = malloc(sizeof *p->body * n);
    p->q = malloc(sizeof *p->q * n);
    p->phase = malloc(sizeof *p->phase * n);
    p->stance = malloc(sizeof *p->stance * n);
    p->com_x = malloc(sizeof *p->com_x * n);
    p->com_v = malloc(sizeof *p->com_v * n);
    p->zmp_pm = malloc(sizeof *p->zmp_pm * n);
    p->zmp_ref = malloc(sizeof *p->zmp_ref * n);
    p->zmp_true = malloc(sizeof *p->zmp_true * n);
    p->leg = malloc(sizeof *p->leg * n);
    p->aux = malloc(sizeof *p->aux * n);
    p->tpi = malloc(sizeof *p->tpi * n);
    int rc = RSP_OK;
    if (!p->t || !p->body || !p->q || !p->phase || !p->stance || !p->com_x || !p->com_v || !p->zmp_pm ||
        !p->zmp_ref || !p->zmp_true || !p->leg || !p->aux || !p->tpi)
        rc = rsp_err_set(err, RSP_ENOMEM, "zmp plan: out of memory for %d samples", capacity);
    if (!rc)
        rc = rsp_data_create(model, &p->data, err);
    if (!rc)
        rc = rsp_zmp_work_create(model, &p->zw, err);
    if (!rc) {
        /* The grid: every timed-path sample and room to refine. */
        const int tcap = capacity / ZMP_TIMED_STRIDE + 2, gcap = 2 * tcap;
        rc = rsp_timed_path_create(model, tcap, gcap < ZMP_TIMED_GRID_CAPACITY ? gcap : ZMP_TIMED_GRID_CAPACITY,
                                   &p->tp, err);
    }
    if (rc) {
        rsp_zmp_plan_destroy(p);
        return rc;
    }
    *out = p;
    return RSP_OK;
}

void rsp_zmp_plan_destroy(rsp_zmp_plan_t *p)
{
    if (!p)
        return;
    free(p->t);
    free(p->body);
    free(p->q);
    free(p->phase);
    free(p->stance);
    free(p->com_x);
    free(p->com_v);
    free(p->zmp_pm);
    free(p->zmp_ref);
    free(p->zmp_true);
    free(p->leg);
    free(p->aux);
    free(p->tpi);
    rsp_data_destroy(p->data);
    rsp_zmp_work_destroy(p->zw);
    rsp_timed_path_destroy(p->tp);
    free(p);
}

double rsp_zmp_plan_duration(const rsp_zmp_plan_t *p)
{
    if (!p || !p->feasible)
        return NAN;
    return p->timed ? p->T : (p->n - 1) * p->dt;
}

int rsp_zmp_plan_dense(const rsp_zmp_plan_t *p, rsp_zmp_dense_t *o)
{
    if (!p || !o)
        return 0;
    o->t = p->t;
    o->body = (const double(*)[2])p->body;
    o->q = (const double(*)[RSP_NUM_JOINTS])p->q;
    o->phase = p->phase;
    o->com_x = p->com_x;
    o->zmp_pm = p->zmp_pm;
    o->zmp_ref = p->zmp_ref;
    o->zmp_true = (const double(*)[2])p->zmp_true;
    return p->n;
}

rsp_timed_path_t *rsp_zmp_plan_path(rsp_zmp_plan_t *p) { return p ? p->tp : NULL; }

void rsp_zmp_plan_on_path(rsp_zmp_plan_t *p, rsp_zmp_path_fn fn, void *ctx)
{
    if (!p)
        return;
    p->on_path = fn;
    p->on_path_ctx = ctx;
}
const rsp_timed_path_t *rsp_zmp_plan_timed_path(const rsp_zmp_plan_t *p) { return p ? p->tp : NULL; }

int rsp_zmp_plan_map(const rsp_zmp_plan_t *p, const double **b, const double (**off)[3])
{
    if (!p || !p->have_map)
        return 0;
    if (b)
        *b = p->map.b;
    if (off)
        *off = (const double(*)[3])p->map.off;
    return p->map.n;
}

static int bad(rsp_err_t *err, const char *what) { return rsp_err_set(err, RSP_EINVAL, "zmp gait: %s", what); }

static int validate(const rsp_zmp_plan_t *p, const rsp_zmp_gait_params_t *P, rsp_err_t *err)
{
    const rsp_swing_params_t *s = &P->legs;
    if (!(s->v_max > 0.0) || !isfinite(s->v_max))
        return bad(err, "v_max must be a positive finite joint speed (rad/s)");
    if (!(s->step_height > 0.0 && s->step_height <= 0.3))
        return bad(err, "step height must be in (0, 0.3] m");
    if (!isfinite(s->ground_z) || !(s->coll_margin >= 0.0) || !isfinite(s->coll_margin))
        return bad(err, "ground_z must be finite and coll_margin finite and >= 0");
    if (s->family != rsp_ik_table_family(p->table))
        return rsp_err_set(err, RSP_EINVAL, "zmp gait: family %d requested but the IK table is family %d",
                           s->family, rsp_ik_table_family(p->table));
    if (!(P->step_length > 0.0 && P->step_length <= 1.0))
        return bad(err, "step length must be in (0, 1] m");
    if (!(P->stance_x > 0.0 && P->stance_x <= 1.5) || !(P->stance_y < 0.0 && P->stance_y >= -1.5))
        return bad(err, "stance_x must be in (0, 1.5] m and stance_y in [-1.5, 0) m");
    if (P->timing.step_height != s->step_height)
        return rsp_err_set(err, RSP_EINVAL,
                           "zmp gait: the timing rule's step height %.4f m differs from the legs' %.4f m",
                           P->timing.step_height, s->step_height);
    if (P->cycles < 1 || P->cycles > 10000)
        return bad(err, "cycles must be in 1..10000");
    if (!(P->t_start >= 0.0 && P->t_start <= 60.0) || !(P->t_stop >= 0.0 && P->t_stop <= 60.0))
        return bad(err, "t_start and t_stop must be in [0, 60] s");
    if (!(P->zmp_margin >= 0.0 && P->zmp_margin < 0.1))
        return bad(err, "zmp_margin must be in [0, 0.1) m");
    if (!(P->swing_overlap >= 0.0 && P->swing_overlap <= 1.0))
        return bad(err, "swing_overlap must be in [0, 1]");
    if (!(P->ts_zmp_margin >= 0.0 && P->ts_zmp_margin < 0.05) || !(P->mu > 0.0) || isnan(P->mu))
        return bad(err, "ts_zmp_margin must be in [0, 0.05) m and mu > 0");
    if (P->steady_only != 0 && P->steady_only != 1)
        return bad(err, "steady_only must be 0 or 1");
    if (P->com_iterations < 0 || P->com_iterations > 10)
        return bad(err, "com_iterations must be in 0..10");
    if (!rsp_ik_table_yaw_law(p->table)->valid)
        return bad(err, "the IK table has no yaw law");
    return RSP_OK;
}

/* ZMP reference x at gait time tg (the standing phases hold it). */
static double ref_at(const zmp_geom_t *g, double tg, int *phase)
{
    if (tg < 0.0) {
        *phase = RSP_ZMP_PHASE_STAND;
        return 0.0;
    }
    if (tg >= g->cycles * g->ph.cycle) {
        *phase = RSP_ZMP_PHASE_STAND;
        return g->cycles * g->L;
    }
    return rsp_zmp_reference_x(g->L, &g->ph, tg, phase, NULL);
}

/* Feet at sample k from the schedule, the joints for the body at
 * p->body[k] from the table, unwrapped against sample k - 1. */
static int solve_joints(rsp_zmp_plan_t *p, const zmp_geom_t *g, const rsp_zmp_gait_params_t *P, int k, int *limb,
                        rsp_err_t *e)
{
    const double tg = (k + p->k_offset) * p->dt - P->t_start;
    double foot[4][3];
    unsigned mask = 0;
    for (int l = 0; l < RSP_NUM_LIMBS; l++)
        if (zmp_foot_world(g, l, tg, foot[l]))
            mask |= 1u << l;
    p->stance[k] = mask;
    const int rc = zmp_legs_ik(g, p->body[k][0], p->body[k][1], (const double(*)[3])foot, p->q[k], limb, e);
    if (rc)
        return rc;
    /* The table wraps angles; a motor does not: keep every joint within
     * pi of its previous sample (the limit check sees the real angle). */
    if (k > 0)
        for (int j = 0; j < RSP_NUM_JOINTS; j++)
            p->q[k][j] += 2.0 * M_PI * round((p->q[k - 1][j] - p->q[k][j]) / (2.0 * M_PI));
    return RSP_OK;
}

/* The state one build carries from stage to stage. */
typedef struct plan_build {
    rsp_zmp_plan_t *p;
    const rsp_zmp_gait_params_t *P;
    rsp_zmp_gait_report_t *r;
    rsp_zmp_phases_t ph;
    zmp_geom_t g;
    rsp_err_t e;   /* why the plan is infeasible, for the report's reason */
    double t0, dt; /* the build's start (wall clock), the sample spacing */
    int n;         /* samples */
    int stopped;   /* a verdict ended the build early (the report says why) */
} plan_build_t;

/* Ends the build at a verdict: the build ran, the report holds why. */
static int plan_stop(plan_build_t *b)
{
    b->r->plan_seconds = rsp_clock_s() - b->t0;
    b->stopped = 1;
    return RSP_OK;
}

/* The parameters, the phase times and the geometry; the report's step
 * length, phases and speed. */
static int plan_setup(plan_build_t *b, rsp_err_t *err)
{
    rsp_zmp_plan_t *p = b->p;
    const rsp_zmp_gait_params_t *P = b->P;
    rsp_zmp_gait_report_t *r = b->r;
    int rc = validate(p, P, err);
    if (rc)
        return rc;
    if ((rc = rsp_zmp_timing_eval(&P->timing, P->step_length, &b->ph, err)))
        return rc;
    if (!(2.0 * b->ph.t_lift < b->ph.t_swing))
        return rsp_err_set(err, RSP_EINVAL, "zmp gait: lift and lower (%.3f s each) fill the %.3f s swing",
                           b->ph.t_lift, b->ph.t_swing);
    zmp_geom_init(&b->g, p->model, p->table, P, &b->ph);
    p->body_z = b->g.body_z;
    r->step_length = b->g.L;
    r->phases = b->ph;
    r->speed_mps = b->ph.speed;
    r->speed_ftmin = b->ph.speed * 60.0 / 0.3048;
    r->min_zmp_margin = r->min_zmp_margin_steady = r->min_clearance = INFINITY;
    return RSP_OK;
}

/* The nominal COB-to-COM map, which must be monotonic to be inverted. */
static int plan_map(plan_build_t *b)
{
    rsp_zmp_plan_t *p = b->p;
    const zmp_geom_t *g = &b->g;
    rsp_zmp_gait_report_t *r = b->r;
    /* The map depends on the geometry alone: a search that varies only the
     * timing reuses it. */
    const double key[5] = {g->L, g->X, g->ys, g->zg, g->H};
    if (!(p->map_cached && !memcmp(key, p->map_key, sizeof key))) {
        p->map_cached = 0;
        if (zmp_map_build(g, p->data, &p->map, &b->e)) {
            snprintf(r->reason, sizeof r->reason, "%.230s", b->e.message);
            return plan_stop(b);
        }
        memcpy(p->map_key, key, sizeof key);
        p->map_cached = 1;
    }
    p->have_map = 1;
    r->map_min_slope = p->map.min_slope;
    r->map_off_min = p->map.off_min;
    r->map_off_max = p->map.off_max;
    if (!(p->map.min_slope > 0.0)) {
        snprintf(r->reason, sizeof r->reason,
                 "the COB-to-COM map of the nominal motion is not monotonic (min slope %.4f)", p->map.min_slope);
        return plan_stop(b);
    }
    return RSP_OK;
}

/* The ZMP reference over the plan and the preview horizon past its end,
 * and the preview controller's COM and cart-table ZMP along it. */
static int plan_preview(plan_build_t *b, rsp_err_t *err)
{
    rsp_zmp_plan_t *p = b->p;
    const rsp_zmp_gait_params_t *P = b->P;
    rsp_preview_params_t pp = P->preview;
    if (isnan(pp.z_c))
        pp.z_c = p->map.z_mean;
    b->r->z_c = pp.z_c;
    rsp_preview_t *pc = NULL;
    int rc;
    if ((rc = rsp_preview_create(&pp, &pc, err)))
        return rc;
    rsp_preview_info_t info;
    rsp_preview_get_info(pc, &info);
    const double dt = pp.dt;
    const double total = P->t_start + P->cycles * b->ph.cycle + P->t_stop;
    const double nd = floor(total / dt + 1e-9) + 1.0;
    if (nd > p->cap) {
        rsp_preview_destroy(pc);
        return rsp_err_set(err, RSP_ERANGE, "zmp gait: the plan needs %.0f samples, capacity %d", nd, p->cap);
    }
    const int n = (int)nd;
    const int N = info.n_preview;
    double *ref = malloc(sizeof *ref * (size_t)(n + N + 1));
    if (!ref) {
        rsp_preview_destroy(pc);
        return rsp_err_set(err, RSP_ENOMEM, "zmp gait: out of memory for the reference");
    }
    p->dt = dt;
    p->t_start = P->t_start;
    for (int k = 0; k < n + N + 1; k++) {
        int ph_k;
        ref[k] = ref_at(&b->g, k * dt - P->t_start, &ph_k);
        if (k < n) {
            p->phase[k] = ph_k;
            p->zmp_ref[k] = ref[k];
        }
    }
    rsp_preview_state_t st;
    rsp_preview_reset(pc, &st, 0.0, ref);
    for (int k = 0; k < n; k++) {
        p->com_x[k] = st.x[0];
        p->com_v[k] = st.x[1];
        rsp_preview_step(pc, &st, ref + k, &p->zmp_pm[k]);
    }
    free(ref);
    rsp_preview_destroy(pc);
    b->dt = dt;
    b->n = n;
    return RSP_OK;
}

/* steady_only: the feet's reach over the whole plan (every fourth sample:
 * the start and stop reach farther than the steady cycle). Returns 1 (the
 * reason in the report) when a foot leaves the table, else 0. */
static int steady_reach_fails(plan_build_t *b)
{
    rsp_zmp_plan_t *p = b->p;
    const double dt = b->dt;
    for (int k = 0; k < b->n; k += 4) {
        double off[3], foot[4][3], q[RSP_NUM_JOINTS];
        const double bx = zmp_map_invert(&p->map, p->com_x[k]);
        zmp_map_offset(&p->map, bx, off);
        for (int l = 0; l < RSP_NUM_LIMBS; l++)
            zmp_foot_world(&b->g, l, k * dt - b->P->t_start, foot[l]);
        int limb = 0;
        if (zmp_legs_ik(&b->g, bx, -off[1], (const double(*)[3])foot, q, &limb, &b->e)) {
            snprintf(b->r->reason, sizeof b->r->reason,
                     "%s foot outside the IK table's reach at t = %.3f s: %.150s", rsp_limb_name((rsp_limb_t)limb),
                     k * dt, b->e.message);
            return 1;
        }
    }
    return 0;
}

/* steady_only: only the steady cycle (and a sample on each side) gets its
 * legs and checks: the samples move to the front of the arrays. */
static void steady_to_front(plan_build_t *b)
{
    rsp_zmp_plan_t *p = b->p;
    rsp_zmp_gait_report_t *r = b->r;
    const int n = b->n;
    const int k0 = r->steady_first > 0 ? r->steady_first - 1 : 0;
    const int k1 = r->steady_last + 1 < n ? r->steady_last + 1 : n - 1;
    const int m = k1 - k0 + 1;
    memmove(p->com_x, p->com_x + k0, sizeof *p->com_x * (size_t)m);
    memmove(p->com_v, p->com_v + k0, sizeof *p->com_v * (size_t)m);
    memmove(p->zmp_pm, p->zmp_pm + k0, sizeof *p->zmp_pm * (size_t)m);
    memmove(p->zmp_ref, p->zmp_ref + k0, sizeof *p->zmp_ref * (size_t)m);
    memmove(p->phase, p->phase + k0, sizeof *p->phase * (size_t)m);
    p->k_offset = k0;
    r->steady_first -= k0;
    r->steady_last -= k0;
    b->n = m;
}

/* The steady cycle (the middle one); with steady_only the reach over the
 * whole plan, then the steady cycle alone. */
static int plan_steady(plan_build_t *b)
{
    const rsp_zmp_gait_params_t *P = b->P;
    rsp_zmp_gait_report_t *r = b->r;
    const int cs = P->cycles / 2;
    r->steady_first = (int)ceil((P->t_start + cs * b->ph.cycle) / b->dt - 1e-9);
    r->steady_last = (int)floor((P->t_start + (cs + 1) * b->ph.cycle) / b->dt + 1e-9);
    if (r->steady_last > b->n - 1)
        r->steady_last = b->n - 1;
    b->p->k_offset = 0;
    if (P->steady_only) {
        if (steady_reach_fails(b))
            return plan_stop(b);
        steady_to_front(b);
    }
    return RSP_OK;
}

/* The COB from the COM through the nominal map (COM y = 0: the
 * reference's y is 0). */
static void plan_cob_from_com(plan_build_t *b)
{
    rsp_zmp_plan_t *p = b->p;
    for (int k = 0; k < b->n; k++) {
        double off[3];
        const double bx = zmp_map_invert(&p->map, p->com_x[k]);
        zmp_map_offset(&p->map, bx, off);
        p->t[k] = (k + p->k_offset) * b->dt;
        p->body[k][0] = bx;
        p->body[k][1] = -off[1];
        p->zmp_true[k][0] = p->zmp_true[k][1] = NAN;
    }
}

/* One COM correction's running figures: the sensitivity dCOM/dCOB in use,
 * the sums of its least-squares secant, the worst COM error. */
typedef struct com_fit {
    double sens, sxy, sxx, worst;
} com_fit_t;

/* Sample k's whole-body COM against the preview's: the error, the secant's
 * sums and, while corrections remain, the Newton step on the COB. */
static int com_correct_sample(plan_build_t *b, int k, int it, com_fit_t *f, rsp_err_t *err)
{
    rsp_zmp_plan_t *p = b->p;
    rsp_config_t cfg;
    memset(&cfg, 0, sizeof cfg);
    cfg.base_pos[0] = p->body[k][0];
    cfg.base_pos[1] = p->body[k][1];
    cfg.base_pos[2] = b->g.body_z;
    cfg.base_R[0] = cfg.base_R[4] = cfg.base_R[8] = 1.0;
    memcpy(cfg.q, p->q[k], sizeof cfg.q);
    double com[3];
    if (rsp_model_com(p->model, p->data, &cfg, com))
        return rsp_err_set(err, RSP_EINVAL, "zmp gait: COM failed at t = %.3f s", k * b->dt);
    const double ex = p->com_x[k] - com[0], ey = -com[1];
    f->worst = fmax(f->worst, fabs(ex));
    if (it > 0) {
        const double db = p->body[k][0] - p->aux[k][0], dc = com[0] - p->aux[k][1];
        f->sxy += db * dc;
        f->sxx += db * db;
    }
    if (it < b->P->com_iterations) {
        /* A Newton step with one sensitivity dCOM/dCOB (feet
         * fixed) for the whole plan, so the correction stays as
         * smooth as the error (per-sample secants add noise that the
         * true ZMP's second differences amplify): first the share of
         * the mass that moves with the body, 0.7, then the least-
         * squares secant of the last two iterations. */
        p->aux[k][0] = p->body[k][0];
        p->aux[k][1] = com[0];
        p->body[k][0] += ex / f->sens;
        p->body[k][1] += ey / f->sens;
    }
    return RSP_OK;
}

/* The feet from the schedule and the joints from the table, then
 * com_iterations corrections of the COB by the plan's own whole-body COM. */
static int plan_legs(plan_build_t *b, rsp_err_t *err)
{
    rsp_zmp_plan_t *p = b->p;
    const rsp_zmp_gait_params_t *P = b->P;
    rsp_zmp_gait_report_t *r = b->r;
    com_fit_t f = {0.7, 0.0, 0.0, 0.0};
    for (int it = 0; it <= P->com_iterations; it++) {
        f.worst = 0.0;
        if (it > 1 && f.sxx > 0.0 && f.sxy / f.sxx > 0.2 && f.sxy / f.sxx < 1.5)
            f.sens = f.sxy / f.sxx;
        f.sxy = f.sxx = 0.0;
        for (int k = 0; k < b->n; k++) {
            int limb = 0;
            if (solve_joints(p, &b->g, P, k, &limb, &b->e)) {
                p->n = k;
                snprintf(r->reason, sizeof r->reason, "%s foot outside the IK table's reach at t = %.3f s: %.150s",
                         rsp_limb_name((rsp_limb_t)limb), k * b->dt, b->e.message);
                r->samples = k;
                return plan_stop(b);
            }
            const int rc = com_correct_sample(b, k, it, &f, err);
            if (rc)
                return rc;
        }
        if (it == 0)
            r->com_map_error_nominal = f.worst;
    }
    return RSP_OK;
}

int rsp_zmp_plan_build(rsp_zmp_plan_t *p, const rsp_zmp_gait_params_t *P, rsp_zmp_gait_report_t *r,
                       rsp_err_t *err)
{
    if (!p || !P || !r)
        return rsp_err_set(err, RSP_EINVAL, "zmp gait: NULL argument");
    plan_build_t b;
    memset(&b, 0, sizeof b);
    b.p = p;
    b.P = P;
    b.r = r;
    b.t0 = rsp_clock_s();
    memset(r, 0, sizeof *r);
    p->feasible = 0;
    p->timed = 0;
    p->n = 0;
    p->have_map = 0;
    int rc = plan_setup(&b, err);
    if (rc)
        return rc;
    rsp_err_clear(&b.e);
    if ((rc = plan_map(&b)) || b.stopped)
        return rc;
    if ((rc = plan_preview(&b, err)))
        return rc;
    if ((rc = plan_steady(&b)) || b.stopped)
        return rc;
    plan_cob_from_com(&b);
    if ((rc = plan_legs(&b, err)) || b.stopped)
        return rc;
    const int n = b.n;
    p->n = n;
    r->samples = n;
    r->duration = (n - 1) * b.dt;
    if ((rc = zmp_plan_check(p, P, r, err)))
        return rc;
    if (r->feasible && !P->steady_only && p->on_path) {
        /* the timed path's first sample is this one (zmp_gait_timed.c, add_sample) */
        const double body0[4] = {p->body[0][0], p->body[0][1], p->body_z, 0.0};
        if ((rc = p->on_path(p->on_path_ctx, p->q[0], body0)))
            return rc < 0 ? rc : RSP_EINVAL;
    }
    if (P->timing.rule == RSP_ZMP_TIMING_OPTIMAL && r->feasible && (rc = zmp_plan_retime(p, P, r, err)))
        return rc;
    /* A steady-only evaluation cannot be sampled. */
    p->feasible = r->feasible && !P->steady_only;
    r->plan_seconds = rsp_clock_s() - b.t0;
    return RSP_OK;
}

int rsp_zmp_plan_sample(const rsp_zmp_plan_t *p, double t, double q[RSP_NUM_JOINTS], double body[4], int *phase,
                        unsigned *stance_mask)
{
    if (!p || !p->feasible || !q || !body || !isfinite(t) || t < 0.0 ||
        t > rsp_zmp_plan_duration(p) * (1 + 1e-12))
        return RSP_EINVAL;
    if (p->timed) {
        tp_view_t v;
        if (tp_view_of(p->tp, &v))
            return RSP_EINVAL;
        return tp_view_sample(&v, t, body, q, stance_mask, phase);
    }
    const double s = t / p->dt;
    int k = (int)floor(s);
    if (k > p->n - 2)
        k = p->n - 2;
    const double f = s - k;
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        q[j] = p->q[k][j] + f * (p->q[k + 1][j] - p->q[k][j]);
    body[0] = p->body[k][0] + f * (p->body[k + 1][0] - p->body[k][0]);
    body[1] = p->body[k][1] + f * (p->body[k + 1][1] - p->body[k][1]);
    body[2] = p->body_z;
    body[3] = 0.0;
    const int kk = f > 0.5 ? k + 1 : k;
    if (phase)
        *phase = p->phase[kk];
    if (stance_mask)
        *stance_mask = p->stance[kk];
    return RSP_OK;
}

int rsp_zmp_plan_flatten(const rsp_zmp_plan_t *p, void *mem, size_t bytes, rsp_err_t *err)
{
    tp_view_t v;
    if (!p || !p->feasible || !p->timed || tp_view_of(p->tp, &v))
        return rsp_err_set(err, RSP_EINVAL, "zmp flatten: no feasible timed plan");
    /* rsp_zmp_plan_sample's range of t */
    v.t_lo = 0.0;
    v.t_hi = rsp_zmp_plan_duration(p) * (1 + 1e-12);
    return tp_flatten(&v, mem, bytes, err);
}
