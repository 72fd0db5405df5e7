/* Swing time and feasibility of a swing path (rsp_swing.h; Ha & Byl sec.
 * II.C: "time was measured by always saturating the currently-fastest joint
 * at 1 rad/sec throughout a trajectory"; sec. II intro: lift and lower
 * straight up and down, the end effector never below the standoff). */
#include "rsp/rsp_swing.h"
#include "rsp/rsp_time_scaling.h"
#include "rsp/rsp_ik.h"
#include "rsp/rsp_ik_track.h"
#include "rsp/rsp_joint_speed.h"

#include "model_internal.h"
#include "rsp_math.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct rsp_swing_work {
    int cap, n;
    double (*q)[RSP_LIMB_JOINTS];
    double *t;
    int *part;
    double (*pose)[RSP_SWING_DIM];
};

void rsp_swing_params_default(rsp_swing_params_t *p)
{
    if (!p)
        return;
    memset(p, 0, sizeof *p);
    p->family = RSP_IK_PAPER_8TH_FAMILY;
    p->v_max = 1.0;
    p->a_max = RSP_AMAX_DEFAULT;
    p->step_height = 0.06;
    p->ground_z = -0.70;
    p->coll_margin = 0.01;
    p->standoff_tol = 1e-6;
    p->time_rel_tol = 1e-3;
    p->sample_step = 0.01;
    rsp_smoothness_params_default(&p->smooth);
}

int rsp_swing_work_create(int capacity, rsp_swing_work_t **out, rsp_err_t *err)
{
    if (!out || capacity < 16 || capacity > (1 << 22))
        return rsp_err_set(err, RSP_EINVAL, "swing work: capacity %d outside 16..4194304", capacity);
    *out = NULL;
    rsp_swing_work_t *w = calloc(1, sizeof *w);
    if (!w)
        return rsp_err_set(err, RSP_ENOMEM, "swing work: out of memory");
    w->cap = capacity;
    w->q = malloc(sizeof *w->q * (size_t)capacity);
    w->t = malloc(sizeof *w->t * (size_t)capacity);
    w->part = malloc(sizeof *w->part * (size_t)capacity);
    w->pose = malloc(sizeof *w->pose * (size_t)capacity);
    if (!w->q || !w->t || !w->part || !w->pose) {
        rsp_swing_work_destroy(w);
        return rsp_err_set(err, RSP_ENOMEM, "swing work: out of memory (%d samples)", capacity);
    }
    *out = w;
    return RSP_OK;
}

void rsp_swing_work_destroy(rsp_swing_work_t *w)
{
    if (!w)
        return;
    free(w->q);
    free(w->t);
    free(w->part);
    free(w->pose);
    free(w);
}

int rsp_swing_samples(const rsp_swing_work_t *w, const double (**q)[RSP_LIMB_JOINTS],
                      const double **t, const int **part, const double (**pose)[RSP_SWING_DIM])
{
    if (!w)
        return 0;
    if (q)
        *q = (const double(*)[RSP_LIMB_JOINTS])w->q;
    if (t)
        *t = w->t;
    if (part)
        *part = w->part;
    if (pose)
        *pose = (const double(*)[RSP_SWING_DIM])w->pose;
    return w->n;
}

static int check_params(const rsp_swing_params_t *p, rsp_err_t *err)
{
    if (p->family < 1 || p->family > RSP_IK_NUM_FAMILIES)
        return rsp_err_set(err, RSP_EINVAL, "swing: family %d outside 1..8", p->family);
    if (!(p->v_max > 0.0) || !isfinite(p->v_max))
        return rsp_err_set(err, RSP_EINVAL, "swing: v_max %g must be positive and finite", p->v_max);
    if (!(p->step_height > 0.0 && p->step_height <= 0.5))
        return rsp_err_set(err, RSP_EINVAL, "swing: step height %g outside (0, 0.5] m", p->step_height);
    if (!isfinite(p->ground_z))
        return rsp_err_set(err, RSP_EINVAL, "swing: ground_z is not finite");
    if (!(p->coll_margin >= 0.0 && p->coll_margin < 0.5) || !(p->standoff_tol >= 0.0 && p->standoff_tol < 0.1))
        return rsp_err_set(err, RSP_EINVAL, "swing: margins must be in [0, 0.5) and [0, 0.1) m");
    if (!(p->time_rel_tol > 0.0 && p->time_rel_tol <= 0.1))
        return rsp_err_set(err, RSP_EINVAL, "swing: time_rel_tol %g outside (0, 0.1]", p->time_rel_tol);
    if (!(p->sample_step > 0.0 && p->sample_step <= 0.1))
        return rsp_err_set(err, RSP_EINVAL, "swing: sample_step %g outside (0, 0.1] m", p->sample_step);
    return RSP_OK;
}

/* EE "length" of a pose step: translation plus rotation weighted as in the
 * smoothness check, so sampling resolves yaw and pitch turns too. */
static double pose_step(const double a[RSP_SWING_DIM], const double b[RSP_SWING_DIM])
{
    const double dx = b[0] - a[0], dy = b[1] - a[1], dz = b[2] - a[2];
    return sqrt(dx * dx + dy * dy + dz * dz) +
           RSP_SMOOTH_ROT_LENGTH * (fabs(b[3] - a[3]) + fabs(b[4] - a[4]));
}

typedef struct sampler {
    const rsp_model_t *m;
    const rsp_swing_params_t *p;
    const rsp_swing_path_t *path;
    rsp_swing_spline_t sp;
    int seg_count[RSP_SWING_MAX_WAYPOINTS]; /* base samples per free segment */
    int lift_count;
    double q0[RSP_LIMB_JOINTS];            /* liftoff joints */
} sampler_t;

/* Samples at refinement level `scale` into w; their IK and times. Returns
 * 0, RSP_ERANGE (capacity), or RSP_EUNREACHABLE with *bad = failing index. */
static int sample_path(const sampler_t *S, int scale, rsp_swing_work_t *w, int *bad)
{
    const int nl = S->lift_count * scale;
    int total = 2 * nl + 1;
    for (int i = 0; i < S->path->n - 1; i++)
        total += S->seg_count[i] * scale;
    if (total > w->cap)
        return RSP_ERANGE;
    const double *w0 = S->path->w[0], *wn = S->path->w[S->path->n - 1];
    const double H = S->p->step_height, z0 = S->p->ground_z;
    int k = 0;
    for (int i = 0; i <= nl; i++, k++) { /* lift, including both ends */
        double *ps = w->pose[k];
        ps[0] = w0[0];
        ps[1] = w0[1];
        ps[2] = z0 + H * (double)i / nl;
        ps[3] = w0[3];
        ps[4] = 0.0;
        w->part[k] = 0;
    }
    for (int s = 0; s < S->path->n - 1; s++) {
        const int c = S->seg_count[s] * scale;
        for (int i = 1; i <= c; i++, k++) {
            rsp_swing_spline_eval(&S->sp, s + (double)i / c, w->pose[k], NULL);
            w->part[k] = 1;
        }
    }
    for (int i = 1; i <= nl; i++, k++) {
        double *ps = w->pose[k];
        ps[0] = wn[0];
        ps[1] = wn[1];
        ps[2] = z0 + H * (1.0 - (double)i / nl);
        ps[3] = wn[3];
        ps[4] = 0.0;
        w->part[k] = 2;
    }
    w->n = k;
    const double vmax = S->p->v_max;
    for (int i = 0; i < k; i++) {
        const rsp_foot_pose_t fp = {{w->pose[i][0], w->pose[i][1], w->pose[i][2]},
                                    w->pose[i][3], w->pose[i][4], 0.0};
        const double *seed = i == 0 ? S->q0 : w->q[i - 1];
        const int rc = rsp_ik_track(S->m, RSP_LIMB_FR, &fp, S->p->family, seed,
                                    S->path->foot_yaw, w->q[i]);
        if (rc) {
            *bad = i;
            return RSP_EUNREACHABLE;
        }
        if (i == 0) {
            w->t[0] = 0.0;
        } else {
            double dq = 0.0;
            for (int j = 0; j < RSP_LIMB_JOINTS; j++)
                dq = fmax(dq, fabs(w->q[i][j] - w->q[i - 1][j]));
            w->t[i] = w->t[i - 1] + dq / vmax;
        }
    }
    return RSP_OK;
}

static const char *part_name(int part) { return part == 0 ? "lift" : part == 1 ? "free" : "lower"; }

/* Adds the time of a step ending in a sample of `part` to that part's total. */
static inline void add_part_time(rsp_swing_report_t *rep, int part, double dt)
{
    if (part == 0)
        rep->t_lift += dt;
    else if (part == 1)
        rep->t_free += dt;
    else
        rep->t_lower += dt;
}

/* Height of the sole's lowest point above the standoff height `top`. */
static inline double sole_standoff(const rsp_limb_frames_t *f, double rf, double top)
{
    const double x7z = f->R[6][6]; /* z component of the foot axis x7 */
    const double low = f->sole[2] - rf * sqrt(fmax(0.0, 1.0 - x7z * x7z));
    return low - top;
}

/* Clearance of the swing limb at frames f to itself, the chassis and the
 * stance legs and boxes of obs; *what names the nearest. */
static inline double sample_clearance(const rsp_model_t *model, const rsp_swing_obstacles_t *obs,
                                      const rsp_limb_frames_t *f, const char **what)
{
    rsp_limb_capsules_t c;
    rsp_limb_capsules(model, f, &c);
    double d = fmin(rsp_limb_self_distance(&c), rsp_limb_body_distance(model, &c));
    *what = "itself or the chassis";
    for (int o = 0; obs && o < obs->n; o++) {
        const double dl = rsp_limb_limb_distance(&c, &obs->limb[o]);
        if (dl < d) {
            d = dl;
            *what = "a stance leg";
        }
    }
    for (int b = 0; obs && b < obs->n_boxes; b++)
        for (int k = 0; k < RSP_LIMB_CAPSULES; k++) {
            const double db = rsp_segment_box_distance(c.a[k], c.b[k], obs->box_center[b], obs->box_half[b]) -
                              c.radius[k];
            if (db < d) {
                d = db;
                *what = "an obstacle box";
            }
        }
    return d;
}

int rsp_swing_obstacles_check(const rsp_swing_obstacles_t *obs, const char *who, rsp_err_t *err)
{
    if (obs && (obs->n < 0 || obs->n > RSP_SWING_MAX_NEIGHBOURS || obs->n_boxes < 0 ||
                obs->n_boxes > RSP_SWING_MAX_BOXES))
        return rsp_err_set(err, RSP_EINVAL, "%s: %d obstacle limbs (0..%d) or %d boxes (0..%d)", who, obs->n,
                           RSP_SWING_MAX_NEIGHBOURS, obs->n_boxes, RSP_SWING_MAX_BOXES);
    return RSP_OK;
}

double rsp_swing_clearance(const rsp_model_t *model, const rsp_swing_obstacles_t *obs,
                           const double q[RSP_LIMB_JOINTS], const char **what)
{
    const char *w;
    rsp_limb_frames_t f;
    rsp_limb_fk(model, RSP_LIMB_FR, q, &f);
    const double d = sample_clearance(model, obs, &f, &w);
    if (what)
        *what = w;
    return d;
}

int rsp_swing_free_state_ok(const rsp_model_t *model, const rsp_swing_params_t *p, const rsp_swing_obstacles_t *obs,
                            const double q[RSP_LIMB_JOINTS], char *why, size_t n)
{
    char none[1];
    if (!why) {
        why = none;
        n = sizeof none;
    }
    if (!rsp_within_limits(model, q)) {
        snprintf(why, n, "joint limit exceeded");
        return 0;
    }
    if (rsp_ik_family(model, RSP_LIMB_FR, q) != p->family) {
        snprintf(why, n, "not in family %d", p->family);
        return 0;
    }
    const double sigma = rsp_limb_sigma_min(model, RSP_LIMB_FR, q);
    if (!(sigma >= p->smooth.min_sigma)) {
        snprintf(why, n, "sigma_min %.2g below %.2g: near a singularity", sigma, p->smooth.min_sigma);
        return 0;
    }
    rsp_limb_frames_t f;
    rsp_limb_fk(model, RSP_LIMB_FR, q, &f);
    const double so = sole_standoff(&f, model->p.foot_radius, p->ground_z - model->p.foot_length + p->step_height);
    if (so < -p->standoff_tol) {
        snprintf(why, n, "sole %.4f m below the standoff height", -so);
        return 0;
    }
    const char *what;
    const double d = sample_clearance(model, obs, &f, &what);
    if (!(d > p->coll_margin)) {
        snprintf(why, n, "clearance %.4f m to %s, margin %.3f", d, what, p->coll_margin);
        return 0;
    }
    return 1;
}

/* Times per part and the checks at every sample of w. Returns 0 or an
 * error from the smoothness check's parameter validation. */
static int check_samples(const rsp_model_t *model, const rsp_swing_params_t *p,
                         const rsp_swing_obstacles_t *obs, int n, const double (*q)[RSP_LIMB_JOINTS],
                         const double *t, const int *part, rsp_swing_report_t *rep, rsp_err_t *err)
{
    int rc;
    rep->t_lift = rep->t_free = rep->t_lower = 0.0;
    rep->samples = n;
    rep->min_standoff = INFINITY;
    rep->min_clearance = INFINITY;
    const double zg = p->ground_z - model->p.foot_length, rf = model->p.foot_radius;
    int first_fail = -1;
    char why[160] = "";
    for (int i = 0; i < n; i++) {
        if (i > 0)
            add_part_time(rep, part[i], t[i] - t[i - 1]);
        rsp_limb_frames_t f;
        rsp_limb_fk(model, RSP_LIMB_FR, q[i], &f);
        if (part[i] == 1) {
            const double so = sole_standoff(&f, rf, zg + p->step_height);
            rep->min_standoff = fmin(rep->min_standoff, so);
            if (so < -p->standoff_tol && first_fail < 0) {
                first_fail = i;
                snprintf(why, sizeof why, "sole %.4f m below the standoff height at sample %d (J7 %.3f, %.3f, %.3f)",
                         -so, i, f.j7[0], f.j7[1], f.j7[2]);
            }
        }
        if (!rsp_within_limits(model, q[i]) && first_fail < 0) {
            first_fail = i;
            snprintf(why, sizeof why, "joint limit exceeded at sample %d (%s part)", i, part_name(part[i]));
        }
        const char *what;
        const double d = sample_clearance(model, obs, &f, &what);
        rep->min_clearance = fmin(rep->min_clearance, d);
        if (!(d > p->coll_margin) && first_fail < 0) {
            first_fail = i;
            snprintf(why, sizeof why, "clearance %.4f m to %s at sample %d (%s part), margin %.3f", d, what, i,
                     part_name(part[i]), p->coll_margin);
        }
    }
    rep->t_total = t[n - 1];
    memcpy(rep->q_start, q[0], sizeof rep->q_start);
    memcpy(rep->q_end, q[n - 1], sizeof rep->q_end);
    rsp_smoothness_report_t sm;
    rc = rsp_check_joint_path(model, RSP_LIMB_FR, q, n, NULL,
                              &p->smooth, &sm);
    if (rc)
        return rsp_err_set(err, rc, "swing: smoothness parameters rejected");
    rep->worst_ratio = sm.worst_ratio;
    if (!sm.ok && (first_fail < 0 || sm.first_bad_index < first_fail)) {
        first_fail = sm.first_bad_index;
        snprintf(why, sizeof why, "not smooth at sample %d: %s", sm.first_bad_index, sm.reason);
    }
    rep->feasible = first_fail < 0;
    rep->reason[0] = 0;
    if (!rep->feasible)
        snprintf(rep->reason, sizeof rep->reason, "%s", why);
    return RSP_OK;
}

/* Rejects parameters, obstacles, waypoints and a hint the evaluation
 * cannot use, and fits the spline through the waypoints into S. */
static int swing_check_inputs(const rsp_swing_params_t *p, const rsp_swing_path_t *path, const double *q_hint,
                              const rsp_swing_obstacles_t *obs, sampler_t *S, rsp_err_t *err)
{
    int rc = check_params(p, err);
    if (rc)
        return rc;
    if ((rc = rsp_swing_obstacles_check(obs, "swing", err)))
        return rc;
    if (rsp_swing_spline_init(&S->sp, path))
        return rsp_err_set(err, RSP_EINVAL, "swing: %d waypoints (2..%d) or a non-finite one",
                           path->n, RSP_SWING_MAX_WAYPOINTS);
    if (!isfinite(path->foot_yaw))
        return rsp_err_set(err, RSP_EINVAL, "swing: foot_yaw is not finite");
    const double ztop = p->ground_z + p->step_height;
    for (int e = 0; e < 2; e++) {
        const double *we = path->w[e ? path->n - 1 : 0];
        if (fabs(we[2] - ztop) > 1e-9 || fabs(we[4]) > 1e-12)
            return rsp_err_set(err, RSP_EINVAL,
                               "swing: the %s waypoint must be at z = ground_z + H = %.4f with pitch 0 "
                               "(has z %.6f, pitch %g)",
                               e ? "last" : "first", ztop, we[2], we[4]);
    }
    if (q_hint)
        for (int j = 0; j < RSP_LIMB_JOINTS; j++)
            if (!isfinite(q_hint[j]))
                return rsp_err_set(err, RSP_EINVAL, "swing: q_hint[%d] is not finite", j);
    return RSP_OK;
}

/* Liftoff joints: the family's solution on the ground (nearest q_hint).
 * *found = 0 with rep->reason set when the family has none. */
static int swing_liftoff(const rsp_model_t *model, const rsp_swing_params_t *p, const rsp_swing_path_t *path,
                         const double *q_hint, sampler_t *S, int *found, rsp_swing_report_t *rep, rsp_err_t *err)
{
    *found = 0;
    const rsp_foot_pose_t g = {{path->w[0][0], path->w[0][1], p->ground_z}, path->w[0][3], 0.0, 0.0};
    rsp_ik_result_t r;
    const int rc = rsp_ik_solve_raw(model, RSP_LIMB_FR, &g, path->foot_yaw, &r);
    if (rc)
        return rsp_err_set(err, rc, "swing: liftoff pose rejected by the IK");
    int best = -1;
    double bd = INFINITY;
    for (int i = 0; i < r.count; i++) {
        if (r.sol[i].family != p->family)
            continue;
        double d = 0.0;
        if (q_hint)
            for (int j = 0; j < 6; j++)
                d = fmax(d, fabs(wrap_pi(r.sol[i].q[j] - q_hint[j])));
        if (d < bd) {
            bd = d;
            best = i;
        }
    }
    if (best < 0) {
        rep->feasible = 0;
        snprintf(rep->reason, sizeof rep->reason,
                 "no IK solution of family %d at liftoff (%.3f, %.3f, %.3f, yaw %.3f)", p->family, g.j7[0], g.j7[1],
                 g.j7[2], g.yaw);
        return RSP_OK;
    }
    memcpy(S->q0, r.sol[best].q, sizeof S->q0);
    *found = 1;
    return RSP_OK;
}

/* Base samples of the lift (and of the lower): by height, sample_step apart. */
static int lift_count(const rsp_swing_params_t *p)
{
    const int c = (int)ceil(p->step_height / p->sample_step);
    return c < 2 ? 2 : c;
}

/* Base sample counts: the lift and lower by height, each free segment by
 * its pose length, at about sample_step apart. */
static void swing_base_counts(sampler_t *S)
{
    const rsp_swing_params_t *p = S->p;
    const double step = p->sample_step;
    S->lift_count = lift_count(p);
    for (int s = 0; s < S->path->n - 1; s++) {
        /* Segment length from 8 sub-chords (the spline may bulge). */
        double len = 0.0, a[RSP_SWING_DIM], b[RSP_SWING_DIM];
        rsp_swing_spline_eval(&S->sp, s, a, NULL);
        for (int i = 1; i <= 8; i++) {
            rsp_swing_spline_eval(&S->sp, s + i / 8.0, b, NULL);
            len += pose_step(a, b);
            memcpy(a, b, sizeof a);
        }
        int c = (int)ceil(len / step);
        S->seg_count[s] = c < 2 ? 2 : c;
    }
}

/* Reports a sampling that ran out of capacity (an error at the base level,
 * else a non-converging time) or lost the IK at sample `bad`. */
static int swing_sample_failure(const rsp_swing_params_t *p, rsp_swing_work_t *w, int rc, int level, int bad,
                                rsp_swing_report_t *rep, rsp_err_t *err)
{
    if (rc == RSP_ERANGE) {
        w->n = 0;
        if (level == 0)
            return rsp_err_set(err, RSP_ERANGE,
                               "swing: the path needs more than %d samples; "
                               "increase the work capacity",
                               w->cap);
        rep->feasible = 0;
        snprintf(rep->reason, sizeof rep->reason,
                 "swing time did not converge to %.2g within %d samples (near-singular path)", p->time_rel_tol,
                 w->cap);
        return RSP_OK;
    }
    rep->feasible = 0;
    const double *ps = w->pose[bad];
    snprintf(rep->reason, sizeof rep->reason,
             "no continuous IK of family %d at sample %d (%s part: %.3f, %.3f, %.3f, yaw %.3f, "
             "pitch %.3f)",
             p->family, bad, part_name(w->part[bad]), ps[0], ps[1], ps[2], ps[3], ps[4]);
    w->n = 0;
    return RSP_OK;
}

/* Check the base sampling first (a cheap rejection), then refine until
 * the time converges (the polygonal sum converges from below, so the
 * difference of two levels bounds the error closely) and check the
 * final sampling again. */
static int swing_refine(const sampler_t *S, const rsp_swing_obstacles_t *obs, rsp_swing_work_t *w,
                        rsp_swing_report_t *rep, rsp_err_t *err)
{
    const rsp_model_t *model = S->m;
    const rsp_swing_params_t *p = S->p;
    int rc;
    double t_prev = -1.0;
    int scale = 1, bad = -1;
    for (int level = 0;; level++) {
        rc = sample_path(S, scale, w, &bad);
        if (rc == RSP_ERANGE || rc == RSP_EUNREACHABLE)
            return swing_sample_failure(p, w, rc, level, bad, rep, err);
        const double t = w->t[w->n - 1];
        rep->refinements = level;
        if (level == 0) {
            rc = check_samples(model, p, obs, w->n, (const double(*)[RSP_LIMB_JOINTS])w->q, w->t, w->part, rep, err);
            if (rc || !rep->feasible)
                return rc;
        }
        if (t_prev >= 0.0 && fabs(t - t_prev) <= p->time_rel_tol * t)
            break;
        if (level >= 12) {
            rep->feasible = 0;
            snprintf(rep->reason, sizeof rep->reason, "swing time did not converge in 12 doublings");
            return RSP_OK;
        }
        t_prev = t;
        scale *= 2;
    }
    rc = check_samples(model, p, obs, w->n, (const double(*)[RSP_LIMB_JOINTS])w->q, w->t, w->part, rep, err);
    if (rc)
        return rc;
    return RSP_OK;
}

int rsp_swing_evaluate(const rsp_model_t *model, const rsp_swing_params_t *p,
                       const rsp_swing_path_t *path, const double *q_hint,
                       const rsp_swing_obstacles_t *obs, rsp_swing_work_t *w,
                       rsp_swing_report_t *rep, rsp_err_t *err)
{
    if (!model || !p || !path || !w || !rep)
        return rsp_err_set(err, RSP_EINVAL, "swing: NULL argument");
    memset(rep, 0, sizeof *rep);
    w->n = 0;
    sampler_t S;
    memset(&S, 0, sizeof S);
    S.m = model;
    S.p = p;
    S.path = path;
    int rc = swing_check_inputs(p, path, q_hint, obs, &S, err);
    if (rc)
        return rc;
    int found;
    rc = swing_liftoff(model, p, path, q_hint, &S, &found, rep, err);
    if (rc || !found)
        return rc;
    swing_base_counts(&S);
    return swing_refine(&S, obs, w, rep, err);
}

int rsp_swing_vertical(const rsp_model_t *model, const rsp_swing_params_t *p, const rsp_swing_path_t *ends,
                       const double *q_hint, int which, int cap, double (*q)[RSP_LIMB_JOINTS], char *why, size_t n)
{
    if (!model || !p || !ends || !q || !why || (which != 0 && which != 1) || ends->n < 2 ||
        ends->n > RSP_SWING_MAX_WAYPOINTS)
        return RSP_EINVAL;
    int rc = check_params(p, NULL);
    if (rc)
        return rc;
    /* one foothold's vertical line, as the lift of a path standing there */
    rsp_swing_path_t here = {.n = 2, .foot_yaw = ends->foot_yaw};
    memcpy(here.w[0], ends->w[which ? ends->n - 1 : 0], sizeof here.w[0]);
    memcpy(here.w[1], here.w[0], sizeof here.w[1]);
    sampler_t S;
    memset(&S, 0, sizeof S);
    S.m = model;
    S.p = p;
    S.path = &here;
    rsp_swing_report_t rep;
    memset(&rep, 0, sizeof rep);
    int found = 0;
    if ((rc = swing_liftoff(model, p, &here, q_hint, &S, &found, &rep, NULL)))
        return rc;
    if (!found) {
        snprintf(why, n, "%s", rep.reason);
        return 0;
    }
    const int k = lift_count(p) + 1;
    if (k > cap)
        return RSP_ERANGE;
    for (int i = 0; i < k; i++) {
        const rsp_foot_pose_t fp = {{here.w[0][0], here.w[0][1], p->ground_z + p->step_height * (double)i / (k - 1)},
                                    here.w[0][3], 0.0, 0.0};
        const int r = which ? k - 1 - i : i;
        const int prev = which ? r + 1 : r - 1;
        if (rsp_ik_track(model, RSP_LIMB_FR, &fp, p->family, i == 0 ? S.q0 : q[prev], here.foot_yaw, q[r])) {
            snprintf(why, n, "no continuous IK of family %d on the vertical line at %.3f, %.3f (z %.3f)", p->family,
                     fp.j7[0], fp.j7[1], fp.j7[2]);
            return 0;
        }
    }
    return k;
}

/* Independent of how the samples were made: the family at every sample,
 * the lift and lower vertical with the orientation fixed, both ends on
 * the ground, the top of the lift and of the lower at the standoff.
 * Returns the first failing sample (its reason in why) or -1. */
static int verify_vertical(const rsp_model_t *model, const rsp_swing_params_t *p, int n,
                           const double (*q)[RSP_LIMB_JOINTS], const int *part, char *why, size_t why_size)
{
    rsp_foot_pose_t first, last, ref;
    rsp_limb_fk_pose(model, RSP_LIMB_FR, q[0], &first, NULL);
    rsp_limb_fk_pose(model, RSP_LIMB_FR, q[n - 1], &last, NULL);
    int bad = -1;
    if (fabs(first.j7[2] - p->ground_z) > 1e-6 || fabs(last.j7[2] - p->ground_z) > 1e-6 || fabs(first.pitch) > 1e-6 ||
        fabs(last.pitch) > 1e-6 || fabs(first.roll) > 1e-6 || fabs(last.roll) > 1e-6) {
        bad = 0;
        snprintf(why, why_size, "the swing does not start and end with the foot flat on the ground");
    }
    for (int i = 0; i < n && bad < 0; i++) {
        if (rsp_ik_family(model, RSP_LIMB_FR, q[i]) != p->family) {
            bad = i;
            snprintf(why, why_size, "sample %d (%s part) is not in family %d", i, part_name(part[i]), p->family);
            break;
        }
        if (part[i] == 1)
            continue;
        rsp_foot_pose_t fp;
        rsp_limb_fk_pose(model, RSP_LIMB_FR, q[i], &fp, NULL);
        ref = part[i] == 0 ? first : last;
        if (fabs(fp.j7[0] - ref.j7[0]) > 1e-6 || fabs(fp.j7[1] - ref.j7[1]) > 1e-6 ||
            fabs(wrap_pi(fp.yaw - ref.yaw)) > 1e-6 || fabs(fp.pitch) > 1e-6 || fabs(fp.roll) > 1e-6 ||
            fp.j7[2] < p->ground_z - 1e-6 || fp.j7[2] > p->ground_z + p->step_height + 1e-6) {
            bad = i;
            snprintf(why, why_size, "sample %d of the %s is not on the vertical segment above the foothold", i,
                     part_name(part[i]));
        }
    }
    return bad;
}

int rsp_swing_verify_samples(const rsp_model_t *model, const rsp_swing_params_t *p,
                             const rsp_swing_obstacles_t *obs, int n, const double (*q)[RSP_LIMB_JOINTS],
                             const int *part, double *t, rsp_swing_report_t *rep, rsp_err_t *err)
{
    if (!model || !p || !q || !part || !t || !rep || n < 3)
        return rsp_err_set(err, RSP_EINVAL, "swing verify: NULL argument or %d samples", n);
    memset(rep, 0, sizeof *rep);
    int rc = check_params(p, err);
    if (rc)
        return rc;
    if ((rc = rsp_swing_obstacles_check(obs, "swing verify", err)))
        return rc;
    for (int i = 0; i < n; i++) {
        if (part[i] < 0 || part[i] > 2 || (i > 0 && part[i] < part[i - 1]))
            return rsp_err_set(err, RSP_EINVAL, "swing verify: parts must run lift, free, lower (sample %d)", i);
        for (int j = 0; j < RSP_LIMB_JOINTS; j++)
            if (!isfinite(q[i][j]))
                return rsp_err_set(err, RSP_EINVAL, "swing verify: joint %d of sample %d is not finite", j, i);
    }
    t[0] = 0.0;
    for (int i = 1; i < n; i++) {
        double dq = 0.0;
        for (int j = 0; j < RSP_LIMB_JOINTS; j++)
            dq = fmax(dq, fabs(q[i][j] - q[i - 1][j]));
        t[i] = t[i - 1] + dq / p->v_max;
    }
    char why[160] = "";
    const int bad = verify_vertical(model, p, n, q, part, why, sizeof why);
    rc = check_samples(model, p, obs, n, q, t, part, rep, err);
    if (rc)
        return rc;
    if (bad >= 0) {
        rep->feasible = 0;
        snprintf(rep->reason, sizeof rep->reason, "%s", why);
    }
    return RSP_OK;
}
