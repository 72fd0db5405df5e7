/* The crawl gait cycle from one FR swing: stance legs, body shifts, eq. (4)
 * and the whole-cycle checks (rsp_crawl.h; Ha & Byl sec. III intro, Fig. 6). */
#include "rsp/rsp_crawl.h"
#include "rsp/rsp_collision.h"
#include "rsp/rsp_ik.h"
#include "rsp/rsp_ik_track.h"
#include "rsp/rsp_timed_path.h"
#include "rsp/rsp_flat_path.h"

#include "model_internal.h"
#include "timed_path_internal.h"
#include "rsp_math.h"
#include "rsp/rsp_support_polygon.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct rsp_crawl_plan {
    const rsp_model_t *model;
    int cap, n, feasible;
    double *t, *bx;
    double (*q)[RSP_NUM_JOINTS];
    int *phase;
    double T, L, b, body_z;                       /* L the stride, b the advance in a swing */
    rsp_swing_work_t *sw;
    rsp_data_t *data;
    double (*sq)[RSP_NUM_LIMBS][RSP_LIMB_JOINTS]; /* shift samples (FR-equivalent joints) */
    double (*leg)[RSP_LIMB_JOINTS];               /* one leg's path for the smoothness check */
    double (*swq)[RSP_LIMB_JOINTS];               /* a swing given as samples, and its times */
    double *swt;
    double *swprog;                               /* the FR swing's progress 0..1 (moving body) */
    int *swpart;
    rsp_timed_path_t *tp;                         /* the cycle as one path, timed */
    int *tpi;                                     /* dense sample -> timed path sample */
    int fr_part_end[3];                           /* dense index ending the FR swing's parts */
    rsp_clearance_tracker_t clr;                  /* verify's clearance scratch */
};

/* Grid points of the time scaling: every CRAWL_GRID_STEP-th dense sample
 * (the swings' samples are 1 cm or less apart in the foot, the shifts'
 * 5 mm or less in the body). */
#define CRAWL_GRID_STEP 1
#define CRAWL_GRID_CAPACITY 8192

/* Swing order and, per limb, whether it is a rear leg. */
static const rsp_limb_t SWING_LEG[4] = {RSP_LIMB_FR, RSP_LIMB_RL, RSP_LIMB_FL, RSP_LIMB_RR};
static int is_rear(int limb) { return limb == RSP_LIMB_RR || limb == RSP_LIMB_RL; }

rsp_limb_t rsp_crawl_swing_leg(int k) { return SWING_LEG[k & 3]; }

void rsp_crawl_params_default(rsp_crawl_params_t *p)
{
    if (!p)
        return;
    memset(p, 0, sizeof *p);
    rsp_swing_params_default(&p->swing);
    p->com_margin = 0.02;
    p->shift_step = 0.005;
    p->swing_pace = 1.0;
    p->balance = 1;
    p->zmp_margin = RSP_TS_ZMP_MARGIN_DEFAULT;
    p->mu = RSP_TS_MU_DEFAULT;
    p->timed_check = 1;
    p->box_cycles = 1;
}

void rsp_crawl_params_saturation(rsp_crawl_params_t *p)
{
    if (!p)
        return;
    p->swing.a_max = INFINITY;
    p->balance = 0;
}

int rsp_crawl_plan_create(const rsp_model_t *model, int capacity, rsp_crawl_plan_t **out,
                          rsp_err_t *err)
{
    if (!model || !out || capacity < 64 || capacity > (1 << 22))
        return rsp_err_set(err, RSP_EINVAL, "crawl plan: NULL model or capacity %d outside 64..4194304",
                           capacity);
    *out = NULL;
    rsp_crawl_plan_t *p = calloc(1, sizeof *p);
    if (!p)
        return rsp_err_set(err, RSP_ENOMEM, "crawl plan: out of memory");
    p->model = model;
    p->cap = capacity;
    p->t = malloc(sizeof *p->t * (size_t)capacity);
    p->bx = malloc(sizeof *p->bx * (size_t)capacity);
    p->q = malloc(sizeof *p->q * (size_t)capacity);
    p->phase = malloc(sizeof *p->phase * (size_t)capacity);
    p->sq = malloc(sizeof *p->sq * (size_t)capacity);
    p->leg = malloc(sizeof *p->leg * (size_t)capacity);
    p->swq = malloc(sizeof *p->swq * (size_t)capacity);
    p->swt = malloc(sizeof *p->swt * (size_t)capacity);
    p->swpart = malloc(sizeof *p->swpart * (size_t)capacity);
    p->swprog = malloc(sizeof *p->swprog * (size_t)capacity);
    p->tpi = malloc(sizeof *p->tpi * (size_t)capacity);
    int rc = RSP_OK;
    if (!p->t || !p->bx || !p->q || !p->phase || !p->sq || !p->leg || !p->swq || !p->swt || !p->swpart || !p->swprog ||
        !p->tpi)
        rc = rsp_err_set(err, RSP_ENOMEM, "crawl plan: out of memory (%d samples)", capacity);
    /* Corners add a sample each: 8 phase boundaries and 8 swing corners. */
    if (!rc)
        rc = rsp_timed_path_create(model, capacity + 64,
                                   capacity + 64 < CRAWL_GRID_CAPACITY ? capacity + 64 : CRAWL_GRID_CAPACITY, &p->tp,
                                   err);
    if (!rc)
        rc = rsp_swing_work_create(capacity, &p->sw, err);
    if (!rc)
        rc = rsp_data_create(model, &p->data, err);
    if (rc) {
        rsp_crawl_plan_destroy(p);
        return rc;
    }
    *out = p;
    return RSP_OK;
}

void rsp_crawl_plan_destroy(rsp_crawl_plan_t *p)
{
    if (!p)
        return;
    free(p->t);
    free(p->bx);
    free(p->q);
    free(p->phase);
    free(p->sq);
    free(p->leg);
    free(p->swq);
    free(p->swt);
    free(p->swpart);
    free(p->swprog);
    free(p->tpi);
    rsp_timed_path_destroy(p->tp);
    rsp_swing_work_destroy(p->sw);
    rsp_data_destroy(p->data);
    free(p);
}

rsp_timed_path_t *rsp_crawl_plan_path(rsp_crawl_plan_t *p) { return p ? p->tp : NULL; }
const rsp_timed_path_t *rsp_crawl_plan_timed_path(const rsp_crawl_plan_t *p) { return p ? p->tp : NULL; }

double rsp_crawl_plan_cycle_time(const rsp_crawl_plan_t *p) { return p && p->feasible ? p->T : NAN; }
double rsp_crawl_plan_step_length(const rsp_crawl_plan_t *p) { return p && p->feasible ? p->L : NAN; }

int rsp_crawl_plan_dense(const rsp_crawl_plan_t *p, const double **t, const double **bx,
                         const double (**q)[RSP_NUM_JOINTS], const int **phase)
{
    if (!p || !p->feasible)
        return 0;
    if (t)
        *t = p->t;
    if (bx)
        *bx = p->bx;
    if (q)
        *q = (const double(*)[RSP_NUM_JOINTS])p->q;
    if (phase)
        *phase = p->phase;
    return p->n;
}

/* ---- building --------------------------------------------------------- */

typedef struct gait {
    const rsp_model_t *m;
    const rsp_crawl_params_t *P;
    const rsp_swing_path_t *path;
    double xs, xe, ys, psi_s, psi_e;
    double D, b, s, L; /* swing span, body advance per swing, per shift, stride D + b */
} gait_t;

static void stance_pose(const gait_t *g, double X, rsp_foot_pose_t *pose)
{
    const double f = (X - g->xs) / (g->xe - g->xs);
    pose->j7[0] = X;
    pose->j7[1] = g->ys;
    pose->j7[2] = g->P->swing.ground_z;
    pose->yaw = g->psi_s + (g->psi_e - g->psi_s) * f;
    pose->pitch = 0.0;
    pose->roll = 0.0;
}

/* Stance joints (FR-equivalent) at X by continuation from q (at X0) in
 * steps of at most 5 mm. Returns 0 or RSP_EUNREACHABLE. */
static int stance_track(const gait_t *g, double X0, double X, double q[RSP_LIMB_JOINTS])
{
    const int steps = 1 + (int)ceil(fabs(X - X0) / 0.005);
    for (int i = 1; i <= steps; i++) {
        rsp_foot_pose_t pose;
        stance_pose(g, X0 + (X - X0) * i / steps, &pose);
        if (rsp_ik_track(g->m, RSP_LIMB_FR, &pose, g->P->swing.family, q, g->path->foot_yaw, q))
            return RSP_EUNREACHABLE;
    }
    return RSP_OK;
}

static unsigned stance_of(int phase) { return (phase & 1) ? (0xFu & ~(1u << SWING_LEG[phase / 2])) : 0xFu; }

/* A dense sample, also appended to the timed path (corner: the path may turn
 * at the previous sample). */
static int append(rsp_crawl_plan_t *p, double t, double bx, const double qf[RSP_NUM_LIMBS][RSP_LIMB_JOINTS],
                  int phase, int corner)
{
    if (p->n >= p->cap)
        return RSP_ERANGE;
    p->t[p->n] = t;
    p->bx[p->n] = bx;
    for (int l = 0; l < RSP_NUM_LIMBS; l++)
        rsp_mirror_joints((rsp_limb_t)l, qf[l], &p->q[p->n][RSP_LIMB_JOINTS * l]);
    p->phase[p->n] = phase;
    const double body[4] = {bx, 0.0, p->body_z, 0.0};
    const int rc = rsp_timed_path_add(p->tp, body, p->q[p->n], stance_of(phase), phase, corner);
    if (rc)
        return rc == RSP_EINVAL ? RSP_EINVAL : RSP_ERANGE;
    p->tpi[p->n] = rsp_timed_path_count(p->tp) - 1;
    p->n++;
    return RSP_OK;
}

static double max_step(const double a[RSP_NUM_LIMBS][RSP_LIMB_JOINTS],
                       const double b[RSP_NUM_LIMBS][RSP_LIMB_JOINTS])
{
    double d = 0.0;
    for (int l = 0; l < RSP_NUM_LIMBS; l++)
        for (int j = 0; j < RSP_LIMB_JOINTS; j++)
            d = fmax(d, fabs(a[l][j] - b[l][j]));
    return d;
}

/* Shift the body by L/4 from legs at X[4] (FR-equivalent) with joints
 * qf: samples into p->sq[0..N], refined until the time converges. On
 * success X and qf hold the end state and *count the samples. */
static int shift_samples(const gait_t *g, rsp_crawl_plan_t *p, double X[4],
                         double qf[RSP_NUM_LIMBS][RSP_LIMB_JOINTS], int *count, double *time)
{
    const double d = g->s, tol = g->P->swing.time_rel_tol;
    int N = (int)ceil(d / g->P->shift_step);
    if (N < 4)
        N = 4;
    double t_prev = -1.0;
    for (int level = 0; level < 12; level++, N *= 2) {
        if (N + 1 > p->cap)
            return RSP_ERANGE;
        memcpy(p->sq[0], qf, sizeof p->sq[0]);
        double t = 0.0;
        for (int i = 1; i <= N; i++) {
            const double lam = d * i / N;
            for (int l = 0; l < RSP_NUM_LIMBS; l++) {
                memcpy(p->sq[i][l], p->sq[i - 1][l], sizeof p->sq[i][l]);
                const double Xl = X[l] + (is_rear(l) ? lam : -lam);
                rsp_foot_pose_t pose;
                stance_pose(g, Xl, &pose);
                if (rsp_ik_track(g->m, RSP_LIMB_FR, &pose, g->P->swing.family, p->sq[i][l],
                                 g->path->foot_yaw, p->sq[i][l]))
                    return RSP_EUNREACHABLE;
            }
            t += max_step(p->sq[i], p->sq[i - 1]) / g->P->swing.v_max;
        }
        if (t_prev >= 0.0 && fabs(t - t_prev) <= tol * t) {
            for (int l = 0; l < RSP_NUM_LIMBS; l++)
                X[l] += is_rear(l) ? d : -d;
            memcpy(qf, p->sq[N], sizeof p->sq[N]);
            *count = N;
            *time = t;
            return RSP_OK;
        }
        t_prev = t;
    }
    return RSP_ENOCONVERGE;
}

/* An infeasible cycle: the verdict and its reason (printf-style). */
static int fail(rsp_crawl_report_t *r, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static int fail(rsp_crawl_report_t *r, const char *fmt, ...)
{
    r->feasible = 0;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(r->reason, sizeof r->reason, fmt, ap);
    va_end(ap);
    return RSP_OK;
}

/* Each leg's joint path over the whole cycle passes the smoothness check;
 * 0 with the verdict in r when one does not. */
static int verify_smooth_legs(const gait_t *g, rsp_crawl_plan_t *p, rsp_crawl_report_t *r)
{
    const rsp_model_t *m = g->m;
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        for (int k = 0; k < p->n; k++)
            memcpy(p->leg[k], &p->q[k][RSP_LIMB_JOINTS * l], sizeof p->leg[k]);
        rsp_smoothness_report_t sm;
        if (rsp_check_joint_path(m, (rsp_limb_t)l, (const double(*)[RSP_LIMB_JOINTS])p->leg, p->n, NULL,
                                 &g->P->swing.smooth, &sm)) {
            fail(r, "the smoothness check rejected its parameters or the %s path", rsp_limb_name((rsp_limb_t)l));
            return 0;
        }
        if (!sm.ok) {
            r->feasible = 0;
            snprintf(r->reason, sizeof r->reason, "%s joint path not smooth at t = %.3f s: %s",
                     rsp_limb_name((rsp_limb_t)l), p->t[sm.first_bad_index], sm.reason);
            return 0;
        }
    }
    return 1;
}

/* The checks over the assembled cycle (rsp_crawl.h). */
static int verify(const gait_t *g, rsp_crawl_plan_t *p, rsp_crawl_report_t *r)
{
    const rsp_model_t *m = g->m;
    r->min_com_margin = INFINITY;
    r->min_clearance = INFINITY;
    rsp_clearance_tracker_reset(&p->clr);
    for (int k = 0; k < p->n; k++) {
        rsp_config_t cfg;
        memset(&cfg, 0, sizeof cfg);
        cfg.base_pos[0] = p->bx[k];
        cfg.base_pos[2] = p->body_z;
        m3_identity(cfg.base_R);
        memcpy(cfg.q, p->q[k], sizeof cfg.q);
        for (int l = 0; l < RSP_NUM_LIMBS; l++)
            if (!rsp_within_limits(m, &cfg.q[RSP_LIMB_JOINTS * l])) {
                r->feasible = 0;
                snprintf(r->reason, sizeof r->reason, "%s joint limit exceeded at t = %.3f s",
                         rsp_limb_name((rsp_limb_t)l), p->t[k]);
                return RSP_OK;
            }
        rsp_collision_report_t cr;
        if (rsp_clearance_track(m, &p->clr, cfg.q, g->P->swing.coll_margin, &cr))
            return fail(r, "collision check failed at t = %.3f s (non-finite joints)", p->t[k]);
        r->min_clearance = p->clr.least;
        if (!(rsp_collision_report_min(&cr) > g->P->swing.coll_margin)) {
            char d[160];
            rsp_collision_report_describe(&cr, d, sizeof d);
            return fail(r, "%s at t = %.3f s", d, p->t[k]);
        }
        /* the boxes, in this sample's body frame, for every cycle checked */
        for (int c = 0; c < g->P->box_cycles; c++)
            for (int b = 0; b < g->P->n_boxes; b++) {
                const double *cw = g->P->box_center[b];
                const double cb[3] = {cw[0] - cfg.base_pos[0] - c * g->L, cw[1] - cfg.base_pos[1],
                                      cw[2] - cfg.base_pos[2]};
                for (int l = 0; l < RSP_NUM_LIMBS; l++)
                    for (int s = 0; s < RSP_LIMB_CAPSULES; s++) {
                        const rsp_limb_capsules_t *lc = &p->clr.now[l];
                        const double d =
                            rsp_segment_box_distance(lc->a[s], lc->b[s], cb, g->P->box_half[b]) - lc->radius[s];
                        r->min_clearance = fmin(r->min_clearance, d);
                        if (!(d > g->P->swing.coll_margin))
                            return fail(r, "capsule clearance %.4f m between %s and obstacle box %d at t = %.3f s "
                                        "of cycle %d", d, rsp_limb_name((rsp_limb_t)l), b, p->t[k], c + 1);
                    }
            }
        const int ph = p->phase[k];
        const int swing = (ph & 1) ? (int)SWING_LEG[ph / 2] : -1;
        double soles[4][2];
        int ns = 0;
        for (int l = 0; l < RSP_NUM_LIMBS; l++) {
            if (l == swing)
                continue;
            rsp_limb_frames_t f;
            rsp_limb_fk(m, (rsp_limb_t)l, &cfg.q[RSP_LIMB_JOINTS * l], &f);
            soles[ns][0] = f.sole[0] + cfg.base_pos[0];
            soles[ns][1] = f.sole[1] + cfg.base_pos[1];
            ns++;
        }
        double com[3];
        if (rsp_model_com(m, p->data, &cfg, com))
            return fail(r, "COM evaluation failed at t = %.3f s (non-finite configuration)", p->t[k]);
        /* The support polygon is the convex hull of the foot discs, i.e.
         * the sole centres' polygon widened by the foot radius. */
        const double mg = rsp_support_margin((const double(*)[2])soles, ns, com) + m->p.foot_radius;
        if (swing >= 0)
            r->min_com_margin = fmin(r->min_com_margin, mg);
        if (mg < g->P->com_margin)
            return fail(r, "COM %.4f m from the support polygon edge at t = %.3f s", mg, p->t[k]);
    }
    if (!verify_smooth_legs(g, p, r))
        return RSP_OK;
    r->feasible = 1;
    return RSP_OK;
}

/* Common input checks; fills g. */
static int prepare(const rsp_model_t *model, const rsp_crawl_params_t *P, const rsp_swing_path_t *path,
                   rsp_crawl_plan_t *p, rsp_crawl_report_t *r, gait_t *gout, rsp_err_t *err)
{
    if (!model || !P || !path || !p || !r)
        return rsp_err_set(err, RSP_EINVAL, "crawl: NULL argument");
    if (model != p->model)
        return rsp_err_set(err, RSP_EINVAL, "crawl: the plan was created for another model");
    memset(r, 0, sizeof *r);
    p->feasible = 0;
    p->n = 0;
    if (!(P->com_margin >= 0.0 && P->com_margin < 0.5) || !(P->shift_step > 0.0 && P->shift_step <= 0.1))
        return rsp_err_set(err, RSP_EINVAL, "crawl: com_margin %g or shift_step %g out of range",
                           P->com_margin, P->shift_step);
    if (path->n < 2 || path->n > RSP_SWING_MAX_WAYPOINTS)
        return rsp_err_set(err, RSP_EINVAL, "crawl: %d waypoints", path->n);
    if (P->n_boxes < 0 || P->n_boxes > RSP_CRAWL_MAX_BOXES || P->box_cycles < 1 || P->box_cycles > 100)
        return rsp_err_set(err, RSP_EINVAL, "crawl: %d boxes (0..%d) over %d cycles (1..100)", P->n_boxes,
                           RSP_CRAWL_MAX_BOXES, P->box_cycles);
    for (int b = 0; b < P->n_boxes; b++)
        for (int k = 0; k < 3; k++)
            if (!isfinite(P->box_center[b][k]) || !(P->box_half[b][k] > 0.0 && P->box_half[b][k] < 100.0))
                return rsp_err_set(err, RSP_EINVAL, "crawl: box %d is not finite or not of a positive size", b);
    gait_t g = {model, P, path, path->w[0][0], path->w[path->n - 1][0], path->w[0][1], path->w[0][3],
                path->w[path->n - 1][3], 0.0, 0.0, 0.0, 0.0};
    g.D = g.xe - g.xs;
    if (!(g.D > 0.01) || !(g.D < 2.0))
        return rsp_err_set(err, RSP_EINVAL, "crawl: step length x_e - x_s = %.4f m outside (0.01, 2)", g.D);
    g.b = P->swing_advance;
    if (!(g.b >= 0.0 && g.b <= g.D / 3.0))
        return rsp_err_set(err, RSP_EINVAL,
                           "crawl: swing advance %.6g m outside 0..%.6g m (a third of the swing's span: the "
                           "shifts cannot move the body back)",
                           g.b, g.D / 3.0);
    if (!(P->swing_pace >= RSP_CRAWL_PACE_MIN && P->swing_pace <= RSP_CRAWL_PACE_MAX))
        return rsp_err_set(err, RSP_EINVAL, "crawl: swing pace %g outside [%g, %g]", P->swing_pace,
                           RSP_CRAWL_PACE_MIN, RSP_CRAWL_PACE_MAX);
    g.s = 0.25 * (g.D - 3.0 * g.b);
    g.L = g.D + g.b;
    if (fabs(path->w[path->n - 1][1] - g.ys) > 1e-9)
        return rsp_err_set(err, RSP_EINVAL,
                           "crawl: the swing must land at the y it lifted from (%.6f vs %.6f): the "
                           "body moves in x only",
                           g.ys, path->w[path->n - 1][1]);
    r->step_length = g.D;
    r->swing_advance = g.b;
    r->swing_pace = P->swing_pace;
    r->stride = g.L;
    r->psi_s = g.psi_s;
    r->psi_e = g.psi_e;
    *gout = g;
    return RSP_OK;
}

static int time_cycle(const gait_t *g, rsp_crawl_plan_t *p, rsp_crawl_report_t *r, rsp_err_t *err);

/* The cycle being assembled around a checked FR swing: the swing samples,
 * the legs' stance x and joints (FR-equivalent), the time and body x so far. */
typedef struct cycle {
    const gait_t *g;
    rsp_crawl_plan_t *p;
    const double (*swq)[RSP_LIMB_JOINTS];
    const double *swt;
    const int *part;
    int nsw;
    double X[4], qf[RSP_NUM_LIMBS][RSP_LIMB_JOINTS];
    double t, bx;
} cycle_t;

/* The legs' stance x and joints at the start of the cycle, by continuation
 * from the swing's first sample; 0 with r->reason when the stance IK fails. */
static int cycle_stance_start(cycle_t *c, rsp_crawl_report_t *r)
{
    const gait_t *g = c->g;
    /* Each leg's body-frame x at the start is where it lifts plus the body's
     * advance until then: shift 0, swing FR, shift 1, ... (rsp_crawl.h). */
    c->X[RSP_LIMB_FR] = g->xs + g->s;
    c->X[RSP_LIMB_RL] = g->xe - (2.0 * g->s + g->b);
    c->X[RSP_LIMB_FL] = g->xs + (3.0 * g->s + 2.0 * g->b);
    c->X[RSP_LIMB_RR] = g->xs;
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        memcpy(c->qf[l], c->swq[0], sizeof c->qf[l]);
        if (stance_track(g, g->xs, c->X[l], c->qf[l])) {
            snprintf(r->reason, sizeof r->reason, "no stance IK of family %d along x %.3f..%.3f",
                     g->P->swing.family, g->xs, c->X[l]);
            return 0;
        }
    }
    return 1;
}

/* Shift k: the body moves L/4 on all four legs, its samples appended.
 * Nonzero when the plan is full; *ok = 0 with r->reason when the stance
 * IK or the time fails. */
static int cycle_shift(cycle_t *c, int k, rsp_crawl_report_t *r, int *ok)
{
    const gait_t *g = c->g;
    rsp_crawl_plan_t *p = c->p;
    int rc;
    int ns = 0;
    double ts = 0.0;
    *ok = 0;
    if (g->s <= 0.0) { /* b = D / 3: the body moves only during swings */
        r->t_shift[k] = 0.0;
        *ok = 1;
        return RSP_OK;
    }
    rc = shift_samples(g, p, c->X, c->qf, &ns, &ts);
    if (rc == RSP_ERANGE)
        return rc;
    if (rc) {
        snprintf(r->reason, sizeof r->reason,
                 "shift %d: no continuous stance IK of family %d (or no time convergence)", k, g->P->swing.family);
        return RSP_OK;
    }
    r->t_shift[k] = ts;
    r->t_shift_total += ts;
    double tt = c->t;
    for (int i = 1; i <= ns; i++) {
        tt += max_step(p->sq[i], p->sq[i - 1]) / g->P->swing.v_max;
        if ((rc = append(p, tt, c->bx + g->s * i / ns, (const double(*)[RSP_LIMB_JOINTS])p->sq[i], 2 * k,
                         i == 1)))
            return rc;
    }
    c->t = tt;
    c->bx += g->s;
    *ok = 1;
    return RSP_OK;
}

/* Swing k: front legs run the FR path forward, rear legs backward, its
 * samples appended. Nonzero when the plan is full; *ok = 0 with r->reason
 * when the swing does not start where the leg's stance ended. */
static int cycle_swing(cycle_t *c, int k, rsp_crawl_report_t *r, int *ok)
{
    rsp_crawl_plan_t *p = c->p;
    const double(*swq)[RSP_LIMB_JOINTS] = c->swq;
    const double *swt = c->swt;
    const int *part = c->part, nsw = c->nsw;
    int rc;
    *ok = 0;
    const int leg = (int)SWING_LEG[k], rev = is_rear(leg);
    const double *first = rev ? swq[nsw - 1] : swq[0];
    double jump = 0.0;
    for (int j = 0; j < RSP_LIMB_JOINTS; j++)
        jump = fmax(jump, fabs(first[j] - c->qf[leg][j]));
    if (jump > 1e-6) {
        r->feasible = 0;
        snprintf(r->reason, sizeof r->reason, "%s swing does not start where its stance ended (joint gap %.2e rad)",
                 rsp_limb_name((rsp_limb_t)leg), jump);
        return RSP_OK;
    }
    const gait_t *g = c->g;
    const double Tsw = swt[nsw - 1];
    double X0[4], f_prev = 0.0;
    memcpy(X0, c->X, sizeof X0);
    for (int i = 1; i < nsw; i++) {
        const int si = rev ? nsw - 1 - i : i;
        memcpy(c->qf[leg], swq[si], sizeof c->qf[leg]);
        /* Moving body: the body's share of the swing follows the swing
         * foot's progress, and the stance feet stay put in the world. */
        const double f = g->b > 0.0 ? (rev ? 1.0 - p->swprog[si] : p->swprog[si]) : 0.0;
        if (f != f_prev)
            for (int l = 0; l < RSP_NUM_LIMBS; l++) {
                if (l == leg)
                    continue;
                c->X[l] = X0[l] + (is_rear(l) ? g->b * f : -g->b * f);
                rsp_foot_pose_t pose;
                stance_pose(g, c->X[l], &pose);
                if (rsp_ik_track(g->m, RSP_LIMB_FR, &pose, g->P->swing.family, c->qf[l], g->path->foot_yaw,
                                 c->qf[l])) {
                    snprintf(r->reason, sizeof r->reason,
                             "%s swing: no continuous stance IK of family %d for %s as the body moves",
                             rsp_limb_name((rsp_limb_t)leg), g->P->swing.family, rsp_limb_name((rsp_limb_t)l));
                    return RSP_OK;
                }
            }
        f_prev = f;
        const double ti = rev ? Tsw - swt[si] : swt[si];
        const int prev = rev ? si + 1 : si - 1;
        if ((rc = append(p, c->t + ti, c->bx + g->b * f, (const double(*)[RSP_LIMB_JOINTS])c->qf, 2 * k + 1,
                         i == 1 || part[si] != part[prev])))
            return rc;
        if (k == 0 && (i == nsw - 1 || part[si + 1] != part[si]))
            p->fr_part_end[part[si]] = p->n - 1;
    }
    c->t += Tsw;
    c->bx += g->b;
    c->X[leg] = rev ? g->xs : g->xe;
    *ok = 1;
    return RSP_OK;
}

/* The assembled cycle of duration t: its totals, the whole-cycle checks,
 * periodicity and the timing. */
static int cycle_finish(const gait_t *g, rsp_crawl_plan_t *p, double t, rsp_crawl_report_t *r, rsp_err_t *err)
{
    int rc;
    r->cycle_time = t;
    r->samples = p->n;
    r->speed_mps = g->L / t;
    r->speed_ftmin = r->speed_mps * RSP_FTMIN_PER_MPS;
    p->T = t;
    rc = verify(g, p, r);
    if (rc)
        return rc;
    /* Periodicity: the cycle ends where it began (shifted by L). */
    if (r->feasible) {
        double gap = 0.0;
        for (int j = 0; j < RSP_NUM_JOINTS; j++)
            gap = fmax(gap, fabs(p->q[p->n - 1][j] - p->q[0][j]));
        if (gap > 1e-6) {
            r->feasible = 0;
            snprintf(r->reason, sizeof r->reason, "cycle is not periodic (joint gap %.2e rad)", gap);
        }
    }
    if (r->feasible && (rc = time_cycle(g, p, r, err)))
        return rc;
    p->feasible = r->feasible;
    return RSP_OK;
}

/* The FR swing's progress for the moving body (rsp_crawl.h) into
 * p->swprog: 0 through the lift, the free part's foot travel in x so far
 * (|dx| summed, so it never runs back) over its whole raised to the
 * swing_pace, 1 through the lower. 0 with r->reason when the free part
 * does not travel. */
static int swing_progress(const gait_t *g, rsp_crawl_plan_t *p, const double (*swq)[RSP_LIMB_JOINTS],
                          const int *part, int nsw, rsp_crawl_report_t *r)
{
    double x_prev = 0.0, sum = 0.0;
    for (int i = 0; i < nsw; i++) {
        rsp_foot_pose_t pose;
        rsp_limb_fk_pose(g->m, RSP_LIMB_FR, swq[i], &pose, NULL);
        if (part[i] == 1)
            sum += fabs(pose.j7[0] - x_prev);
        x_prev = pose.j7[0];
        p->swprog[i] = part[i] == 0 ? 0.0 : sum;
    }
    if (!(sum > 1e-3)) {
        snprintf(r->reason, sizeof r->reason, "the swing's free part travels %.4f m in x: no body motion to pace",
                 sum);
        return 0;
    }
    for (int i = 0; i < nsw; i++)
        p->swprog[i] = part[i] == 2 ? 1.0 : pow(p->swprog[i] / sum, g->P->swing_pace);
    return 1;
}

/* The cycle around a checked FR swing (samples swq, times swt, q_start =
 * swq[0]): stance legs, shifts, swings of all four legs, then verify. */
static int assemble(const gait_t *gp, rsp_crawl_plan_t *p, const double (*swq)[RSP_LIMB_JOINTS],
                    const double *swt, const int *part, int nsw, rsp_crawl_report_t *r, rsp_err_t *err)
{
    const gait_t g = *gp;
    cycle_t c = {.g = &g, .p = p, .swq = swq, .swt = swt, .part = part, .nsw = nsw};
    int rc, ok;
    if (!cycle_stance_start(&c, r))
        return RSP_OK;
    if (g.b > 0.0 && !swing_progress(&g, p, swq, part, nsw, r))
        return RSP_OK;
    p->body_z = g.m->p.foot_length - g.P->swing.ground_z;
    p->L = g.L;
    p->b = g.b;
    rsp_timed_path_clear(p->tp);
    for (int k = 0; k < 3; k++)
        p->fr_part_end[k] = -1;
    c.t = 0.0;
    c.bx = 0.0;
    if ((rc = append(p, c.t, c.bx, c.qf, 0, 0)))
        goto range;
    for (int k = 0; k < 4; k++) {
        if ((rc = cycle_shift(&c, k, r, &ok)))
            goto range;
        if (!ok)
            return RSP_OK;
        if ((rc = cycle_swing(&c, k, r, &ok)))
            goto range;
        if (!ok)
            return RSP_OK;
    }
    return cycle_finish(&g, p, c.t, r, err);
range:
    p->n = 0;
    return rsp_err_set(err, RSP_ERANGE, "crawl: more than %d dense samples per cycle", p->cap);
}


static void swing_times(rsp_crawl_report_t *r, const rsp_swing_report_t *sr)
{
    r->t_swing = sr->t_total;
    r->t_lift = sr->t_lift;
    r->t_free = sr->t_free;
    r->t_lower = sr->t_lower;
}

int rsp_crawl_plan_build(const rsp_model_t *model, const rsp_crawl_params_t *P,
                         const rsp_swing_path_t *path, const double *q_hint, rsp_crawl_plan_t *p,
                         rsp_crawl_report_t *r, rsp_err_t *err)
{
    gait_t g;
    int rc = prepare(model, P, path, p, r, &g, err);
    if (rc)
        return rc;
    rsp_swing_report_t sr;
    rc = rsp_swing_evaluate(model, &P->swing, path, q_hint, NULL, p->sw, &sr, err);
    if (rc)
        return rc;
    swing_times(r, &sr);
    if (!sr.feasible) {
        snprintf(r->reason, sizeof r->reason, "swing: %s", sr.reason);
        return RSP_OK;
    }
    const double(*swq)[RSP_LIMB_JOINTS];
    const double *swt;
    const int nsw = rsp_swing_samples(p->sw, &swq, &swt, NULL, NULL);
    /* swq/swt point into the swing work, which nothing below overwrites. */
    const int *part;
    rsp_swing_samples(p->sw, NULL, NULL, &part, NULL);
    return assemble(&g, p, swq, swt, part, nsw, r, err);
}

int rsp_crawl_plan_build_samples(const rsp_model_t *model, const rsp_crawl_params_t *P,
                                 const rsp_swing_path_t *ends, int n, const double (*q)[RSP_LIMB_JOINTS],
                                 const int *part, rsp_crawl_plan_t *p, rsp_crawl_report_t *r, rsp_err_t *err)
{
    gait_t g;
    int rc = prepare(model, P, ends, p, r, &g, err);
    if (rc)
        return rc;
    if (!q || !part || n < 3 || n > p->cap)
        return rsp_err_set(err, RSP_EINVAL, "crawl: %d swing samples (3..%d) or NULL", n, p->cap);
    for (int i = 0; i < n; i++) {
        memcpy(p->swq[i], q[i], sizeof p->swq[i]);
        p->swpart[i] = part[i];
    }
    rsp_swing_report_t sr;
    rc = rsp_swing_verify_samples(model, &P->swing, NULL, n, (const double(*)[RSP_LIMB_JOINTS])p->swq, p->swpart,
                                  p->swt, &sr, err);
    if (rc)
        return rc;
    swing_times(r, &sr);
    /* The samples must start and end at the ends the stance legs use. */
    rsp_foot_pose_t a, b;
    rsp_limb_fk_pose(model, RSP_LIMB_FR, q[0], &a, NULL);
    rsp_limb_fk_pose(model, RSP_LIMB_FR, q[n - 1], &b, NULL);
    if (fabs(a.j7[0] - g.xs) > 1e-6 || fabs(a.j7[1] - g.ys) > 1e-6 || fabs(wrap_pi(a.yaw - g.psi_s)) > 1e-6 ||
        fabs(b.j7[0] - g.xe) > 1e-6 || fabs(b.j7[1] - g.ys) > 1e-6 || fabs(wrap_pi(b.yaw - g.psi_e)) > 1e-6)
        return rsp_err_set(err, RSP_EINVAL, "crawl: the swing samples do not start and end at the path's footholds");
    if (!sr.feasible) {
        snprintf(r->reason, sizeof r->reason, "swing: %s", sr.reason);
        return RSP_OK;
    }
    return assemble(&g, p, (const double(*)[RSP_LIMB_JOINTS])p->swq, p->swt, p->swpart, n, r, err);
}

/* The crawl cycle's view: its timed path wrapped by the cycle. */
static int crawl_view(const rsp_crawl_plan_t *p, tp_view_t *v)
{
    if (tp_view_of(p->tp, v))
        return RSP_EINVAL;
    v->cycle_T = p->T;
    v->cycle_L = p->L;
    return RSP_OK;
}

/* The timed cycle at t >= 0, periodic (no feasibility check: the 1 ms check
 * samples a cycle before it is declared feasible). */
static int sample_at(const rsp_crawl_plan_t *p, double t, double q[RSP_NUM_JOINTS], double body[4], int *phase,
                     unsigned *stance_mask)
{
    tp_view_t v;
    if (crawl_view(p, &v))
        return RSP_EINVAL;
    return tp_view_sample(&v, t, body, q, stance_mask, phase);
}

int rsp_crawl_plan_flatten(const rsp_crawl_plan_t *p, void *mem, size_t bytes, rsp_err_t *err)
{
    tp_view_t v;
    if (!p || !p->feasible || crawl_view(p, &v))
        return rsp_err_set(err, RSP_EINVAL, "crawl flatten: no feasible timed cycle");
    v.t_lo = 0.0; /* rsp_crawl_plan_sample's range of t */
    return tp_flatten(&v, mem, bytes, err);
}

int rsp_crawl_plan_sample(const rsp_crawl_plan_t *p, double t, double q[RSP_NUM_JOINTS], double body[4],
                          int *phase, unsigned *stance_mask)
{
    if (!p || !p->feasible || !q || !body || !(t >= 0.0) || !isfinite(t))
        return RSP_EINVAL;
    return sample_at(p, t, q, body, phase, stance_mask);
}

/* The time-scaling limits of the crawl into L (also reported in r);
 * returns the grid step over the dense samples. */
static int cycle_limits(const rsp_crawl_params_t *P, rsp_crawl_report_t *r, rsp_ts_limits_t *L)
{
    rsp_ts_limits_default(L);
    L->v_max = P->swing.v_max;
    L->a_max = P->swing.a_max;
    L->balance = P->balance;
    L->zmp_margin = P->zmp_margin;
    L->mu = P->mu;
    r->v_max = L->v_max;
    r->a_max = L->a_max;
    r->zmp_margin = L->zmp_margin;
    /* The saturation rule (no u constraints) times every sample, as the
     * paper's rule does. */
    const int saturation = !isfinite(L->a_max) && !L->balance;
    const int step = saturation ? 1 : CRAWL_GRID_STEP;
    if (saturation)
        L->v_margin = 0.0; /* exact: the joints are linear between samples */
    return step;
}

/* Phase times: from the last sample of the previous phase to the last
 * of this one. */
static void cycle_phase_times(const rsp_crawl_plan_t *p, rsp_crawl_report_t *r)
{
    double start = 0.0;
    r->t_shift_total = 0.0;
    for (int k = 0; k < p->n; k++)
        if (k == p->n - 1 || p->phase[k + 1] != p->phase[k]) {
            const int ph = p->phase[k];
            const double d = p->t[k] - start;
            if (ph & 1)
                r->t_swing_leg[ph / 2] = d;
            else {
                r->t_shift[ph / 2] = d;
                r->t_shift_total += d;
            }
            start = p->t[k];
        }
}

/* The timing of a checked cycle (rsp_crawl.h): the time scaling over the
 * dense samples, the phase times, then the 1 ms check. */
static int time_cycle(const gait_t *g, rsp_crawl_plan_t *p, rsp_crawl_report_t *r, rsp_err_t *err)
{
    const rsp_crawl_params_t *P = g->P;
    rsp_ts_limits_t L;
    const int step = cycle_limits(P, r, &L);
    rsp_err_t e;
    rsp_err_clear(&e);
    rsp_timed_check_report_t ck;
    memset(&ck, 0, sizeof ck);
    int rc = P->timed_check ? rsp_timed_path_solve_checked(p->tp, &L, RSP_TS_REST_TO_REST, step, 0.0, &r->timing, &ck, &e)
                            : rsp_timed_path_solve(p->tp, &L, RSP_TS_REST_TO_REST, step, 0.0, &r->timing, &e);
    if (rc == RSP_EUNREACHABLE)
        return fail(r, "timing: %.180s", e.message);
    if (rc) {
        if (err)
            *err = e;
        return rc;
    }
    const double *tt;
    rsp_timed_path_samples(p->tp, &tt, NULL, NULL);
    for (int k = 0; k < p->n; k++)
        p->t[k] = tt[p->tpi[k]];
    p->T = rsp_timed_path_duration(p->tp);
    cycle_phase_times(p, r);
    r->t_swing = r->t_swing_leg[0];
    const int e0 = p->fr_part_end[0], e1 = p->fr_part_end[1], e2 = p->fr_part_end[2];
    if (e0 < 0 || e1 < e0 || e2 < e1) /* verify_samples requires all three parts */
        return rsp_err_set(err, RSP_EINVAL, "crawl: the FR swing lacks a lift, free or lower part");
    r->t_lift = p->t[e0] - (p->t[e2] - r->t_swing);
    r->t_free = p->t[e1] - p->t[e0];
    r->t_lower = p->t[e2] - p->t[e1];
    r->cycle_time = p->T;
    r->speed_mps = g->L / p->T;
    r->speed_ftmin = r->speed_mps * RSP_FTMIN_PER_MPS;
    if (!P->timed_check)
        return RSP_OK;
    r->timed_checked = 1;
    r->limit_use = ck.limit_use;
    r->peak_speed = ck.peak_speed;
    r->peak_accel = ck.peak_accel;
    r->min_zmp_margin = ck.min_zmp_margin;
    r->max_friction = ck.max_friction;
    if (!ck.ok)
        return fail(r, "1 ms check of the timed cycle: %.160s", ck.reason);
    return RSP_OK;
}

int rsp_crawl_fr_boxes(const rsp_crawl_plan_t *p, const rsp_crawl_params_t *P, rsp_swing_obstacles_t *obs,
                       rsp_err_t *err)
{
    if (!p || !P || !obs || p->n < 1)
        return rsp_err_set(err, RSP_EINVAL, "crawl boxes: NULL argument or a plan not built");
    int found[4] = {0, 0, 0, 0};
    double bx[4] = {0, 0, 0, 0};
    for (int k = 0; k < p->n; k++)
        if ((p->phase[k] & 1) && !found[p->phase[k] / 2]) {
            found[p->phase[k] / 2] = 1;
            bx[p->phase[k] / 2] = p->bx[k]; /* where the body starts the swing */
        }
    for (int w = 0; w < 4; w++) {
        if (!found[w])
            return rsp_err_set(err, RSP_EINVAL, "crawl boxes: the plan has no swing %d", w);
        const rsp_limb_t l = SWING_LEG[w];
        const double sx = is_rear(l) ? -1.0 : 1.0, sy = (l == RSP_LIMB_FL || l == RSP_LIMB_RL) ? -1.0 : 1.0;
        for (int c = 0; c < P->box_cycles; c++)
            for (int b = 0; b < P->n_boxes; b++) {
                if (obs->n_boxes >= RSP_SWING_MAX_BOXES)
                    return rsp_err_set(err, RSP_ERANGE, "crawl boxes: more than %d as the FR swing sees them",
                                       RSP_SWING_MAX_BOXES);
                const double *cw = P->box_center[b];
                /* A body moving by p->b through the swing sees the box
                 * sweep back by p->b: the FR swing avoids the swept box. */
                const double cb[3] = {cw[0] - bx[w] - c * p->L - 0.5 * p->b, cw[1], cw[2] - p->body_z};
                double *o = obs->box_center[obs->n_boxes];
                o[0] = sx * cb[0];
                o[1] = sy * cb[1];
                o[2] = cb[2];
                memcpy(obs->box_half[obs->n_boxes], P->box_half[b], sizeof obs->box_half[0]);
                obs->box_half[obs->n_boxes][0] += 0.5 * p->b;
                obs->n_boxes++;
            }
    }
    return RSP_OK;
}
