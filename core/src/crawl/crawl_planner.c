/* The crawl planning pipeline (rsp_crawl_planner.h). */
#include "rsp/rsp_crawl_planner.h"
#include "rsp/rsp_clock.h"
#include "rsp/rsp_collision.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

struct rsp_crawl_planner {
    const rsp_model_t *model;
    rsp_crawl_plan_t *plan;
    rsp_polish_work_t *polish;
    rsp_cycle_polish_work_t *cycle;
    rsp_swing_obstacles_t obs; /* what the last polished swing had to clear */
    rsp_rrt_work_t *rrt;
    rsp_swing_work_t *sw; /* a polish's start checked against what it must clear */
};

static const char *NAMES[RSP_CRAWL_METHODS] = {"vi", "gradient-vi", "gradient-heuristic", "polish", "vi-polish", "rrt"};

const char *rsp_crawl_method_name(rsp_crawl_method_t m)
{
    return ((unsigned)m < (unsigned)RSP_CRAWL_METHODS) ? NAMES[m] : "unknown";
}

int rsp_crawl_method_from_name(const char *name, rsp_crawl_method_t *m)
{
    for (int i = 0; name && m && i < RSP_CRAWL_METHODS; i++)
        if (!strcmp(name, NAMES[i])) {
            *m = (rsp_crawl_method_t)i;
            return RSP_OK;
        }
    return RSP_EINVAL;
}

static const char *CYCLE_NAMES[2] = {"paper", "moving"};

const char *rsp_crawl_cycle_name(rsp_crawl_cycle_t c) { return (unsigned)c < 2u ? CYCLE_NAMES[c] : "unknown"; }

int rsp_crawl_cycle_from_name(const char *name, rsp_crawl_cycle_t *c)
{
    for (int i = 0; name && c && i < 2; i++)
        if (!strcmp(name, CYCLE_NAMES[i])) {
            *c = (rsp_crawl_cycle_t)i;
            return RSP_OK;
        }
    return RSP_EINVAL;
}

/* The moving cycle's shares of b_max tried, largest first: the speed grows
 * with the share (the shifts shrink and the stance legs move alongside the
 * swing leg, which bounds the time), so the largest feasible one is kept. */
static const double ADVANCE_SHARES[RSP_CRAWL_ADVANCE_SHARE_COUNT] = {1.0, 0.75, 0.5, 0.25};

void rsp_crawl_request_default(rsp_crawl_request_t *r)
{
    if (!r)
        return;
    memset(r, 0, sizeof *r);
    r->method = RSP_CRAWL_POLISH;
    r->v_max = 1.0;
    r->a_max = RSP_AMAX_DEFAULT;
    r->step_length = NAN;
    r->cycle = RSP_CRAWL_CYCLE_MOVING;
    r->swing_advance = NAN;
    rsp_gradient_params_default(&r->gradient);
    rsp_polish_params_default(&r->polish);
    rsp_cycle_polish_params_default(&r->cycle_polish);
    rsp_rrt_params_default(&r->rrt, RSP_RRT_CONNECT);
}

int rsp_crawl_planner_create(const rsp_model_t *model, int capacity, rsp_crawl_planner_t **out, rsp_err_t *err)
{
    if (!model || !out)
        return rsp_err_set(err, RSP_EINVAL, "crawl planner: NULL argument");
    *out = NULL;
    rsp_crawl_planner_t *p = calloc(1, sizeof *p);
    if (!p)
        return rsp_err_set(err, RSP_ENOMEM, "crawl planner: out of memory");
    p->model = model;
    int rc = rsp_crawl_plan_create(model, capacity, &p->plan, err);
    if (!rc)
        rc = rsp_polish_work_create(capacity, &p->polish, err);
    if (!rc)
        rc = rsp_cycle_polish_work_create(capacity, &p->cycle, err);
    if (!rc)
        rc = rsp_rrt_work_create(capacity, &p->rrt, err);
    if (!rc)
        rc = rsp_swing_work_create(capacity, &p->sw, err);
    if (rc) {
        rsp_crawl_planner_destroy(p);
        return rc;
    }
    *out = p;
    return RSP_OK;
}

void rsp_crawl_planner_destroy(rsp_crawl_planner_t *p)
{
    if (!p)
        return;
    rsp_crawl_plan_destroy(p->plan);
    rsp_polish_work_destroy(p->polish);
    rsp_cycle_polish_work_destroy(p->cycle);
    rsp_rrt_work_destroy(p->rrt);
    rsp_swing_work_destroy(p->sw);
    free(p);
}

const rsp_crawl_plan_t *rsp_crawl_planner_plan(const rsp_crawl_planner_t *p) { return p ? p->plan : NULL; }

/* The capsules of limb l at dense sample q, mirrored in x by sx and in y
 * by sy (the frame of a swing that runs FR's path mirrored). */
static void mirrored_capsules(const rsp_model_t *m, const double q[RSP_NUM_JOINTS], int l, double sx, double sy,
                              rsp_limb_capsules_t *c)
{
    rsp_limb_frames_t f;
    rsp_limb_fk(m, (rsp_limb_t)l, &q[RSP_LIMB_JOINTS * l], &f);
    rsp_limb_capsules(m, &f, c);
    for (int s = 0; s < RSP_LIMB_CAPSULES; s++) {
        c->a[s][0] *= sx;
        c->b[s][0] *= sx;
        c->a[s][1] *= sy;
        c->b[s][1] *= sy;
    }
}

/* Stance legs of another swing within this of the FR leg (at its own
 * swing's start, middle or end) are what FR's path must also clear. */
#define NEIGHBOUR_RANGE 0.30

/* What the FR swing must clear of the stance legs, for the polish and the
 * RRT: its own neighbours FL, RR and RL at its start; and, since every other
 * swing runs FR's path mirrored, each other swing's stance legs at its
 * first and last sample (the moving body's stance legs move in between)
 * mirrored into FR's frame, those within NEIGHBOUR_RANGE. So the NLP and
 * the tree keep every leg's swing clear, not the FR swing's alone. */
static void fr_neighbours(const rsp_model_t *m, const rsp_crawl_plan_t *plan, rsp_swing_obstacles_t *obs)
{
    const double(*q)[RSP_NUM_JOINTS];
    const int *ph;
    const int n = rsp_crawl_plan_dense(plan, NULL, NULL, &q, &ph);
    obs->n = 0;
    obs->n_boxes = 0;
    int first[4] = {-1, -1, -1, -1}, last[4] = {-1, -1, -1, -1};
    for (int i = 0; i < n; i++)
        if (ph[i] & 1) {
            if (first[ph[i] / 2] < 0)
                first[ph[i] / 2] = i;
            last[ph[i] / 2] = i;
        }
    if (first[0] < 0)
        return;
    for (int l = 1; l < RSP_NUM_LIMBS; l++)
        mirrored_capsules(m, q[first[0]], l, 1.0, 1.0, &obs->limb[obs->n++]);
    rsp_limb_capsules_t fr[3];
    const int at[3] = {first[0], (first[0] + last[0]) / 2, last[0]};
    for (int k = 0; k < 3; k++)
        mirrored_capsules(m, q[at[k]], RSP_LIMB_FR, 1.0, 1.0, &fr[k]);
    for (int w = 1; w < 4; w++) {
        const rsp_limb_t leg = rsp_crawl_swing_leg(w);
        const double sx = (leg == RSP_LIMB_RR || leg == RSP_LIMB_RL) ? -1.0 : 1.0;
        const double sy = (leg == RSP_LIMB_FL || leg == RSP_LIMB_RL) ? -1.0 : 1.0;
        for (int e = 0; e < 2 && first[w] >= 0; e++)
            for (int l = 0; l < RSP_NUM_LIMBS; l++) {
                if (l == (int)leg || obs->n >= RSP_SWING_MAX_NEIGHBOURS)
                    continue;
                rsp_limb_capsules_t *c = &obs->limb[obs->n];
                mirrored_capsules(m, q[e ? last[w] : first[w]], l, sx, sy, c);
                double d = INFINITY;
                for (int k = 0; k < 3; k++)
                    d = fmin(d, rsp_limb_limb_distance(&fr[k], c));
                if (d < NEIGHBOUR_RANGE)
                    obs->n++;
            }
    }
}

/* Polish one swing path against its FR stance neighbours and build its
 * cycle into the planner's plan; a polished swing that fails the whole
 * cycle (another leg's mirrored swing) falls back to the unpolished one. */
static int polish_cycle(rsp_crawl_planner_t *P, const rsp_crawl_params_t *C, const rsp_swing_path_t *path,
                        const rsp_polish_params_t *pp, rsp_polish_report_t *pr, rsp_crawl_report_t *cr,
                        rsp_swing_obstacles_t *obs_out, rsp_err_t *err)
{
    const rsp_model_t *m = P->model;
    /* The unpolished cycle gives the other legs' poses, which the timing
     * does not change: no 1 ms check for it. */
    rsp_crawl_params_t Cu = *C;
    Cu.timed_check = 0;
    int rc = rsp_crawl_plan_build(m, &Cu, path, NULL, P->plan, cr, err);
    if (rc)
        return rc;
    rsp_swing_obstacles_t obs;
    fr_neighbours(m, P->plan, &obs);
    if ((rc = rsp_crawl_fr_boxes(P->plan, C, &obs, err)))
        return rc;
    /* A start the cycle accepts may still meet a box as the FR frame sees
     * it (in the moving cycle swept over the swing): nothing to polish. */
    rsp_swing_report_t sr;
    if ((rc = rsp_swing_evaluate(m, &C->swing, path, NULL, &obs, P->sw, &sr, err)))
        return rc;
    if (!sr.feasible) {
        memset(pr, 0, sizeof *pr);
        snprintf(pr->message, sizeof pr->message, "not polished: the start swing meets an obstacle: %.140s",
                 sr.reason);
        pr->t_before = pr->t_after = sr.t_total;
        return rsp_crawl_plan_build(m, C, path, NULL, P->plan, cr, err);
    }
    if ((rc = rsp_swing_polish(m, &C->swing, path, NULL, &obs, pp, P->polish, pr, err)))
        return rc;
    const double(*q)[RSP_LIMB_JOINTS];
    const int *part;
    const int n = rsp_polish_samples(P->polish, &q, &part, NULL);
    if ((rc = rsp_crawl_plan_build_samples(m, C, path, n, q, part, P->plan, cr, err)))
        return rc;
    if (!cr->feasible && pr->polished) {
        snprintf(pr->message, sizeof pr->message, "polished swing failed the cycle check (%.100s); unpolished kept",
                 cr->reason);
        pr->polished = 0;
        if ((rc = rsp_crawl_plan_build(m, C, path, NULL, P->plan, cr, err)))
            return rc;
        pr->t_after = cr->t_swing;
    }
    if (obs_out)
        *obs_out = obs;
    return RSP_OK;
}

/* Rejects a request the planner cannot serve: unknown method, speed or
 * acceleration limits out of range, or a table for another swing. */
static int planner_check_request(const rsp_vi_table_t *T, const rsp_crawl_params_t *base,
                                 const rsp_crawl_request_t *rq, rsp_err_t *err)
{
    if ((unsigned)rq->method >= (unsigned)RSP_CRAWL_METHODS)
        return rsp_err_set(err, RSP_EINVAL, "crawl planner: unknown method %d", (int)rq->method);
    if (!(rq->v_max > 0.0 && rq->v_max <= 100.0))
        return rsp_err_set(err, RSP_EINVAL, "crawl planner: v_max %g outside (0, 100] rad/s", rq->v_max);
    if (base->swing.family != rsp_vi_table_family(T) ||
        fabs(base->swing.step_height - rsp_vi_table_step_height(T)) > 1e-9 ||
        fabs(base->swing.ground_z - rsp_vi_table_ground_z(T)) > 1e-9)
        return rsp_err_set(err, RSP_EINVAL,
                           "crawl planner: the table is for family %d, H %.3f m, ground_z %.3f m, not family %d, "
                           "H %.3f m, ground_z %.3f m",
                           rsp_vi_table_family(T), rsp_vi_table_step_height(T), rsp_vi_table_ground_z(T),
                           base->swing.family, base->swing.step_height, base->swing.ground_z);
    if (!(rq->a_max > 0.0) || isnan(rq->a_max))
        return rsp_err_set(err, RSP_EINVAL, "crawl planner: a_max %g must be > 0 rad/s^2 (inf: none)", rq->a_max);
    if ((unsigned)rq->cycle > (unsigned)RSP_CRAWL_CYCLE_MOVING)
        return rsp_err_set(err, RSP_EINVAL, "crawl planner: unknown cycle %d", (int)rq->cycle);
    if (!isnan(rq->swing_advance) &&
        (!(rq->swing_advance >= 0.0 && rq->swing_advance <= 1.0) ||
         (rq->cycle == RSP_CRAWL_CYCLE_PAPER && rq->swing_advance != 0.0)))
        return rsp_err_set(err, RSP_EINVAL,
                           "crawl planner: swing advance %g m (0..1 m, only for the moving cycle; NAN: the "
                           "largest feasible)",
                           rq->swing_advance);
    return RSP_OK;
}

/* The moving cycle's largest advance per swing for a swing path: every
 * shift keeps RSP_CRAWL_MIN_SHIFT. */
static double advance_max(const rsp_swing_path_t *path)
{
    return (path->w[path->n - 1][0] - path->w[0][0] - 4.0 * RSP_CRAWL_MIN_SHIFT) / 3.0;
}

/* The cycle's parameters on C: the advance b, and the true ZMP's margin,
 * base_margin, at least RSP_CRAWL_MOVING_ZMP_MARGIN when the body moves in
 * the swings (rsp_crawl_planner.h). */
static void cycle_set(rsp_crawl_params_t *C, double b, double base_margin)
{
    C->swing_advance = b;
    C->zmp_margin = b > 0.0 ? fmax(base_margin, RSP_CRAWL_MOVING_ZMP_MARGIN) : base_margin;
}

/* The body's advance per swing for rq's cycle around a swing path into
 * *b: 0 for the paper's cycle; the request's (RSP_EINVAL past
 * advance_max); or the largest share of advance_max at which the path's
 * cycle (timed by Cs, without boxes, like the step length) is feasible,
 * else 0. *in_plan = 1 when that feasible cycle is in P->plan, its report
 * in *rep: the caller need not build it again (a crawl's start is on the
 * request's critical path). */
static int planner_advance(rsp_crawl_planner_t *P, const rsp_crawl_params_t *Cs, const rsp_crawl_request_t *rq,
                           const rsp_swing_path_t *path, double *b, int *in_plan, rsp_crawl_report_t *rep,
                           rsp_err_t *err)
{
    *b = 0.0;
    *in_plan = 0;
    if (rq->cycle == RSP_CRAWL_CYCLE_PAPER)
        return RSP_OK;
    const double b_max = advance_max(path);
    if (!isnan(rq->swing_advance)) {
        if (rq->swing_advance > b_max)
            return rsp_err_set(err, RSP_EINVAL,
                               "crawl planner: swing advance %.6g m past %.6g m at L = %.3f m (each shift keeps "
                               "%g m)",
                               rq->swing_advance, b_max, path->w[path->n - 1][0] - path->w[0][0],
                               RSP_CRAWL_MIN_SHIFT);
        *b = rq->swing_advance;
        return RSP_OK;
    }
    rsp_crawl_params_t Cb = *Cs;
    Cb.n_boxes = 0;
    for (int i = 0; i < RSP_CRAWL_ADVANCE_SHARE_COUNT && b_max > 0.0; i++) {
        cycle_set(&Cb, ADVANCE_SHARES[i] * b_max, Cs->zmp_margin);
        const int rc = rsp_crawl_plan_build(P->model, &Cb, path, NULL, P->plan, rep, err);
        if (rc)
            return rc;
        if (rep->feasible) {
            *b = Cb.swing_advance;
            *in_plan = Cs->n_boxes == 0;
            return RSP_OK;
        }
    }
    return RSP_OK;
}

/* The step length: requested, or the table's fastest VI crawl (timed by
 * the search parameters Cs). */
static int planner_step_length(rsp_crawl_planner_t *P, const rsp_vi_table_t *T, const rsp_crawl_params_t *Cs_in,
                               const rsp_crawl_request_t *rq, int *k_out, rsp_err_t *err)
{
    /* ranked without the boxes: a length is the VI's whatever the swing
     * must clear (the methods then plan around them, or say they cannot) */
    rsp_crawl_params_t Cnb = *Cs_in;
    Cnb.n_boxes = 0;
    rsp_crawl_report_t rep;
    int rc;
    int k = -1;
    if (isnan(rq->step_length)) {
        double best = 0.0;
        for (int i = 0; i < rsp_vi_table_length_count(T); i++) {
            rsp_swing_path_t sw;
            if (!rsp_vi_table_has_path(T, i))
                continue;
            if ((rc = rsp_vi_table_swing(T, i, rq->v_max, &sw, NULL)) == RSP_EFORMAT)
                return rsp_err_set(err, RSP_EFORMAT,
                                   "crawl planner: the table's policy for L = %.3f m does not reach its goal (a loop)",
                                   rsp_vi_table_length(T, i));
            if (rc)
                continue;
            /* a given advance only where its shifts keep their least */
            if (rq->cycle == RSP_CRAWL_CYCLE_MOVING && rq->swing_advance > advance_max(&sw))
                continue;
            double b;
            int in_plan;
            cycle_set(&Cnb, 0.0, Cs_in->zmp_margin);
            if ((rc = planner_advance(P, &Cnb, rq, &sw, &b, &in_plan, &rep, err)))
                return rc;
            cycle_set(&Cnb, b, Cs_in->zmp_margin);
            if (!in_plan && (rc = rsp_crawl_plan_build(P->model, &Cnb, &sw, NULL, P->plan, &rep, err)))
                return rc;
            if (rep.feasible && rep.speed_mps > best) {
                best = rep.speed_mps;
                k = i;
            }
        }
        if (k < 0 && !isnan(rq->swing_advance) && rq->cycle == RSP_CRAWL_CYCLE_MOVING)
            return rsp_err_set(err, RSP_EUNREACHABLE,
                               "crawl planner: no step length of the table gives a feasible crawl with a swing "
                               "advance of %.6g m",
                               rq->swing_advance);
        if (k < 0)
            return rsp_err_set(err, RSP_EUNREACHABLE, "crawl planner: no step length of the table gives a feasible crawl");
    } else {
        k = rsp_vi_table_find_length(T, rq->step_length);
        if (k < 0)
            return rsp_err_set(err, RSP_EINVAL, "crawl planner: step length %.3f m is not in the table (%.3f..%.3f m)",
                               rq->step_length, rsp_vi_table_length(T, 0),
                               rsp_vi_table_length(T, rsp_vi_table_length_count(T) - 1));
        if (!rsp_vi_table_has_path(T, k))
            return rsp_err_set(err, RSP_EUNREACHABLE, "crawl planner: the table has no feasible pair for L = %.3f m",
                               rsp_vi_table_length(T, k));
    }
    *k_out = k;
    return RSP_OK;
}

/* RSP_CRAWL_VI: the 1 ms-checked VI cycle is the result. */
static int planner_finish_vi(const rsp_swing_path_t *vi_path, const rsp_crawl_report_t *rep, double L, double t0,
                             rsp_crawl_result_t *res, rsp_err_t *err)
{
    res->path = *vi_path;
    res->report = *rep;
    res->seconds = rsp_clock_s() - t0;
    if (!rep->feasible)
        return rsp_err_set(err, RSP_EUNREACHABLE, "crawl planner: the VI path of L = %.3f m is infeasible: %s", L,
                           rep->reason);
    return RSP_OK;
}

/* RSP_CRAWL_VI_POLISH: the VI path polished, when its cycle is feasible. */
static int planner_vi_polish(rsp_crawl_planner_t *P, const rsp_crawl_params_t *C, const rsp_crawl_request_t *rq,
                             const rsp_swing_path_t *vi_path, const rsp_crawl_report_t *rep, double L, double t0,
                             rsp_crawl_result_t *res, rsp_err_t *err)
{
    int rc;
    if (!rep->feasible)
        return rsp_err_set(err, RSP_EUNREACHABLE, "crawl planner: the VI path of L = %.3f m is infeasible: %s", L,
                           rep->reason);
    res->polish_from = RSP_CRAWL_VI;
    res->path = *vi_path;
    if ((rc = polish_cycle(P, C, vi_path, &rq->polish, &res->polish, &res->report, NULL, err)))
        return rc;
    res->seconds = rsp_clock_s() - t0;
    if (!res->report.feasible)
        return rsp_err_set(err, RSP_EUNREACHABLE, "crawl planner: vi-polish produced no feasible cycle: %s",
                           res->report.reason);
    return RSP_OK;
}

/* RSP_CRAWL_RRT: a swing planned by OMPL between the VI path's footholds
 * against the FR swing's stance neighbours in the VI cycle (plan), as a
 * cycle. No feasible swing is an error naming why. */
static int planner_rrt(rsp_crawl_planner_t *P, const rsp_crawl_params_t *C, const rsp_crawl_request_t *rq,
                       const rsp_swing_path_t *vi_path, double L, double t0, rsp_crawl_result_t *res, rsp_err_t *err)
{
    const rsp_model_t *m = P->model;
    /* the cycle's poses (stance legs, body at each swing) from the VI
     * cycle without the boxes: they do not depend on the swing's shape */
    rsp_crawl_params_t Cp = *C;
    Cp.n_boxes = 0;
    Cp.timed_check = 0;
    rsp_crawl_report_t vr;
    int rc = rsp_crawl_plan_build(m, &Cp, vi_path, NULL, P->plan, &vr, err);
    if (rc)
        return rc;
    if (!vr.feasible)
        return rsp_err_set(err, RSP_EUNREACHABLE,
                           "crawl planner: the VI cycle of L = %.3f m, whose stance legs the rrt swing clears, "
                           "is infeasible: %s", L, vr.reason);
    rsp_swing_obstacles_t obs;
    fr_neighbours(m, P->plan, &obs);
    if ((rc = rsp_crawl_fr_boxes(P->plan, C, &obs, err)))
        return rc;
    rc = rsp_swing_rrt(m, &C->swing, vi_path, NULL, &obs, &rq->rrt, P->rrt, &res->rrt, err);
    if (rc)
        return rc;
    res->path = *vi_path;
    if (!res->rrt.verified.feasible) {
        res->seconds = rsp_clock_s() - t0;
        return rsp_err_set(err, RSP_EUNREACHABLE, "crawl planner: rrt found no swing at L = %.3f m: %s", L,
                           res->rrt.message);
    }
    const double(*q)[RSP_LIMB_JOINTS];
    const int *part;
    const int n = rsp_rrt_samples(P->rrt, &q, &part, NULL);
    if ((rc = rsp_crawl_plan_build_samples(m, C, vi_path, n, q, part, P->plan, &res->report, err)))
        return rc;
    res->seconds = rsp_clock_s() - t0;
    if (!res->report.feasible)
        return rsp_err_set(err, RSP_EUNREACHABLE, "crawl planner: the rrt swing fails the cycle at L = %.3f m: %s", L,
                           res->report.reason);
    return RSP_OK;
}

/* The heuristic gradient search's start: the paper's zero-yaw path relative
 * to the stance headings, the fastest of its bulges; when none is
 * feasible, the scan's best over start x, constant yaw and bulge, or the
 * best linear-yaw scan. */
static int planner_heuristic_start(rsp_crawl_planner_t *P, const rsp_crawl_params_t *Cs, double L,
                                   const rsp_swing_path_t *vi_path, rsp_crawl_result_t *res,
                                   rsp_swing_path_t *start, rsp_err_t *err)
{
    const rsp_model_t *m = P->model;
    int rc;
    double best = -1.0;
    *start = *vi_path;
    static const double bulges[3] = {0.0, 0.05, 0.10};
    /* The paper's start (sec. III.C): zero yaw and pitch, constant z, curved
     * y, x increasing. Its yaw zero is the foot's heading at the stance, so
     * "zero yaw" is read as no turn relative to the stance headings: the yaw
     * runs linearly from the lift's stance heading to the landing's (the VI
     * path's end yaws, which the stance yaw rule gives those footholds) with
     * the VI path's sole heading, so the stance legs, and with them the body
     * shifts, are those of the VI cycle. */
    static const double stance_bulges[4] = {0.0, 0.02, 0.05, 0.10};
    const int nv = vi_path->n;
    for (int b = 0; b < 4; b++) {
        rsp_swing_path_t h;
        if (rsp_heuristic_swing(&Cs->swing, vi_path->w[0][0], vi_path->w[nv - 1][0], vi_path->w[0][1],
                                stance_bulges[b], vi_path->w[0][3], vi_path->w[nv - 1][3], 7, &h))
            continue;
        h.foot_yaw = vi_path->foot_yaw;
        rsp_crawl_report_t r;
        if ((rc = rsp_crawl_plan_build(m, Cs, &h, NULL, P->plan, &r, err)))
            return rc;
        if (r.feasible && r.speed_mps > best) {
            best = r.speed_mps;
            *start = h;
        }
    }
    res->heuristic_stance_yaw = best > 0.0;
    for (int b = 0; b < 3 && best <= 0.0; b++) {
        rsp_swing_path_t h;
        double v;
        if ((rc = rsp_heuristic_swing_scan(m, Cs, L, -0.10, 0.40, 0.02, vi_path->w[0][1], bulges[b], 7, 24, P->plan,
                                           &h, &v, err)))
            return rc;
        if (v > best) {
            best = v;
            *start = h;
        }
    }
    for (int b = 0; b < 3 && best <= 0.0; b++) {
        rsp_swing_path_t h;
        double v;
        if ((rc = rsp_heuristic_swing_linear_scan(m, Cs, L, vi_path->w[0][0], vi_path->w[0][1], bulges[b], 7, 24,
                                                  P->plan, &h, &v, err)))
            return rc;
        if (v > 0.0 && v > best) {
            best = v;
            *start = h;
            res->heuristic_linear_yaw = 1;
        }
    }
    return RSP_OK;
}

/* RSP_CRAWL_GRADIENT_VI and RSP_CRAWL_GRADIENT_HEURISTIC: the gradient
 * result rebuilt with the 1 ms check. */
static int planner_finish_gradient(rsp_crawl_planner_t *P, const rsp_crawl_params_t *C,
                                   const rsp_crawl_request_t *rq, const rsp_swing_path_t *g_vi,
                                   const rsp_swing_path_t *g_h, double L, double t0, rsp_crawl_result_t *res,
                                   rsp_err_t *err)
{
    int rc;
    const int h = rq->method == RSP_CRAWL_GRADIENT_HEURISTIC;
    res->path = h ? *g_h : *g_vi;
    if ((rc = rsp_crawl_plan_build(P->model, C, &res->path, NULL, P->plan, &res->report, err)))
        return rc;
    res->seconds = rsp_clock_s() - t0;
    if (!res->report.feasible)
        return rsp_err_set(err, RSP_EUNREACHABLE, "crawl planner: %s found no feasible cycle at L = %.3f m%s",
                           NAMES[rq->method], L, h ? " (no feasible heuristic start)" : "");
    return RSP_OK;
}

/* The whole-cycle polish of the polished winner (rsp_cycle_polish.h),
 * timed as the searches time; its result rebuilt with the 1 ms check and
 * kept only when that passes and is faster, else the polished cycle is
 * rebuilt. */
static int planner_cycle_polish(rsp_crawl_planner_t *P, const rsp_crawl_params_t *C, const rsp_crawl_request_t *rq,
                                rsp_crawl_result_t *res, rsp_err_t *err)
{
    const rsp_model_t *m = P->model;
    const double(*q)[RSP_LIMB_JOINTS];
    const int *part;
    const int n = rsp_polish_samples(P->polish, &q, &part, NULL);
    /* a search that fails (out of memory, a refused start) costs the
     * polished cycle nothing: it is rebuilt and kept, and the failure said */
    rsp_err_t e2;
    int rc = rsp_cycle_polish(m, C, &res->path, &P->obs, n, q, part, &rq->cycle_polish, P->cycle, P->plan,
                              &res->cycle_polish, &e2);
    if (rc == RSP_OK) {
        const double(*qc)[RSP_LIMB_JOINTS];
        const int *pc;
        const int nc = rsp_cycle_polish_samples(P->cycle, &qc, &pc);
        rsp_crawl_params_t Cp = *C;
        Cp.swing_pace = res->cycle_polish.pace;
        rsp_crawl_report_t cr;
        rc = rsp_crawl_plan_build_samples(m, &Cp, &res->path, nc, qc, pc, P->plan, &cr, &e2);
        if (rc == RSP_OK && cr.feasible && cr.speed_mps > res->report.speed_mps) {
            res->report = cr;
            res->cycle_polished = 1;
            return RSP_OK;
        }
    }
    if (rc)
        snprintf(res->cycle_polish_failed, sizeof res->cycle_polish_failed, "%.190s", e2.message);
    return rsp_crawl_plan_build_samples(m, C, &res->path, n, q, part, P->plan, &res->report, err);
}

/* RSP_CRAWL_POLISH: polish the paths found (both gradient results and the
 * VI path: the faster one unpolished need not be the faster one polished;
 * a polish costs under 0.1 s) and keep the fastest feasible cycle; the
 * winner is rebuilt at the end so the plan holds it. */
static int planner_polish_best(rsp_crawl_planner_t *P, const rsp_crawl_params_t *C, const rsp_crawl_request_t *rq,
                               const rsp_swing_path_t *const cand[3], const double cand_v[3], double t0,
                               rsp_crawl_result_t *res, rsp_err_t *err)
{
    int rc;
    double v_best = 0.0;
    int have = 0, last = -1;
    const int cand_from[3] = {RSP_CRAWL_GRADIENT_VI, RSP_CRAWL_GRADIENT_HEURISTIC, RSP_CRAWL_VI};
    for (int which = 0; which < 3; which++) {
        if (cand_v[which] <= 0.0)
            continue;
        last = which;
        rsp_polish_report_t pr;
        rsp_crawl_report_t cr;
        if ((rc = polish_cycle(P, C, cand[which], &rq->polish, &pr, &cr, &P->obs, err)))
            return rc;
        if (cr.feasible && cr.speed_mps > v_best) {
            v_best = cr.speed_mps;
            have = which;
            res->polish_from = cand_from[which];
            res->path = *cand[which];
            res->polish = pr;
            res->report = cr;
        }
    }
    /* Leave the winner in the plan (the polish is deterministic), with
     * its obstacles and its swing in the polish work. */
    if (v_best > 0.0 && have != last) {
        rsp_polish_report_t pr;
        rsp_crawl_report_t cr;
        if ((rc = polish_cycle(P, C, cand[have], &rq->polish, &pr, &cr, &P->obs, err)))
            return rc;
    }
    if (v_best > 0.0 && res->polish.polished && rq->cycle_polish.iterations > 0 &&
        (rc = planner_cycle_polish(P, C, rq, res, err)))
        return rc;
    res->seconds = rsp_clock_s() - t0;
    if (!res->report.feasible)
        return rsp_err_set(err, RSP_EUNREACHABLE, "crawl planner: polish produced no feasible cycle: %s",
                           res->report.reason);
    return RSP_OK;
}

/* The request's limits on base (C), and the searches' copy, which times its
 * candidates without the 1 ms re-check (Cs). */
static void request_params(const rsp_crawl_params_t *base, const rsp_crawl_request_t *rq, rsp_crawl_params_t *C,
                           rsp_crawl_params_t *Cs)
{
    *C = *base;
    C->swing.v_max = rq->v_max;
    C->swing.a_max = rq->a_max;
    C->swing_advance = 0.0; /* the request's cycle sets it (planner_advance, cycle_set) */
    *Cs = *C;
    Cs->timed_check = 0;
}

int rsp_crawl_planner_start(rsp_crawl_planner_t *P, const rsp_vi_table_t *T, const rsp_crawl_params_t *base,
                            const rsp_crawl_request_t *rq, double *step_length, double q[RSP_NUM_JOINTS],
                            double body[4], rsp_err_t *err)
{
    if (!P || !T || !base || !rq || !step_length || !q || !body)
        return rsp_err_set(err, RSP_EINVAL, "crawl planner: NULL argument");
    int rc = planner_check_request(T, base, rq, err);
    if (rc)
        return rc;
    rsp_crawl_params_t C, Cs;
    request_params(base, rq, &C, &Cs);
    int k = -1;
    if ((rc = planner_step_length(P, T, &Cs, rq, &k, err)))
        return rc;
    rsp_swing_path_t vi_path;
    if ((rc = rsp_vi_table_swing(T, k, rq->v_max, &vi_path, NULL)))
        return rsp_err_set(err, rc, "crawl planner: table path of L = %.3f m unusable", rsp_vi_table_length(T, k));
    double b;
    int in_plan;
    rsp_crawl_report_t rep;
    if ((rc = planner_advance(P, &Cs, rq, &vi_path, &b, &in_plan, &rep, err)))
        return rc;
    cycle_set(&Cs, b, base->zmp_margin);
    if (!in_plan && (rc = rsp_crawl_plan_build(P->model, &Cs, &vi_path, NULL, P->plan, &rep, err)))
        return rc;
    if (!rep.feasible)
        return rsp_err_set(err, RSP_EUNREACHABLE, "crawl planner: the VI path of L = %.3f m is infeasible: %s",
                           rsp_vi_table_length(T, k), rep.reason);
    if ((rc = rsp_crawl_plan_sample(P->plan, 0.0, q, body, NULL, NULL)))
        return rsp_err_set(err, rc, "crawl planner: the cycle of L = %.3f m cannot be sampled at its start",
                           rsp_vi_table_length(T, k));
    *step_length = rsp_vi_table_length(T, k);
    return RSP_OK;
}

static int planner_run_at(rsp_crawl_planner_t *P, const rsp_vi_table_t *T, const rsp_crawl_params_t *base,
                          const rsp_crawl_request_t *rq, rsp_crawl_result_t *res, rsp_err_t *err);

/* RSP_CRAWL_POLISH with no step length: vi-polish at every table length
 * ranks them cheaply; the whole method at the best RSP_CRAWL_POLISH_LENGTHS
 * of those; the fastest result kept (and left in the plan). */
static int planner_polish_lengths(rsp_crawl_planner_t *P, const rsp_vi_table_t *T, const rsp_crawl_params_t *base,
                                  const rsp_crawl_request_t *rq, rsp_crawl_result_t *res, rsp_err_t *err)
{
    const double t0 = rsp_clock_s();
    rsp_crawl_length_search_t S;
    memset(&S, 0, sizeof S);
    rsp_crawl_request_t r = *rq;
    rsp_crawl_result_t tmp;
    rsp_err_t e2;
    const int nl = rsp_vi_table_length_count(T);
    for (int i = 0; i < nl && S.n < RSP_CRAWL_VI_MAX_LENGTHS; i++) {
        if (!rsp_vi_table_has_path(T, i))
            continue;
        S.length[S.n] = rsp_vi_table_length(T, i);
        S.polish[S.n] = NAN;
        r.method = RSP_CRAWL_VI_POLISH;
        r.step_length = S.length[S.n];
        const int rc = planner_run_at(P, T, base, &r, &tmp, &e2);
        if (rc && rc != RSP_EUNREACHABLE)
            return rsp_err_set(err, rc, "%s", e2.message);
        S.vi_polish[S.n++] = rc ? 0.0 : tmp.report.speed_mps;
    }
    int best = -1, last = -1;
    for (int round = 0; round < RSP_CRAWL_POLISH_LENGTHS; round++) {
        int k = -1; /* the fastest vi-polish not yet tried in full */
        for (int i = 0; i < S.n; i++)
            if (isnan(S.polish[i]) && S.vi_polish[i] > 0.0 && (k < 0 || S.vi_polish[i] > S.vi_polish[k]))
                k = i;
        if (k < 0)
            break;
        r.method = RSP_CRAWL_POLISH;
        r.step_length = S.length[k];
        const int rc = planner_run_at(P, T, base, &r, &tmp, &e2);
        if (rc && rc != RSP_EUNREACHABLE)
            return rsp_err_set(err, rc, "%s", e2.message);
        S.polish[k] = rc ? 0.0 : tmp.report.speed_mps;
        last = k;
        if (!rc && (best < 0 || S.polish[k] > S.polish[best])) {
            best = k;
            *res = tmp;
        }
    }
    if (best < 0)
        return rsp_err_set(err, RSP_EUNREACHABLE, "crawl planner: polish found no feasible crawl at any length");
    /* the plan holds the last run: the fastest again if it was not that
     * (the method is deterministic) */
    if (last != best) {
        r.step_length = S.length[best];
        const int rc = planner_run_at(P, T, base, &r, res, err);
        if (rc)
            return rc;
    }
    res->length_search = S;
    res->seconds = rsp_clock_s() - t0;
    return RSP_OK;
}

/* One request in its cycle: the polish's length search or one length. */
static int planner_run_cycle(rsp_crawl_planner_t *P, const rsp_vi_table_t *T, const rsp_crawl_params_t *base,
                             const rsp_crawl_request_t *rq, rsp_crawl_result_t *res, rsp_err_t *err)
{
    if (P && T && base && rq && res && rq->method == RSP_CRAWL_POLISH && isnan(rq->step_length)) {
        const int rc = planner_check_request(T, base, rq, err);
        if (rc)
            return rc;
        return planner_polish_lengths(P, T, base, rq, res, err);
    }
    return planner_run_at(P, T, base, rq, res, err);
}

int rsp_crawl_planner_run(rsp_crawl_planner_t *P, const rsp_vi_table_t *T, const rsp_crawl_params_t *base,
                          const rsp_crawl_request_t *rq, rsp_crawl_result_t *res, rsp_err_t *err)
{
    rsp_err_t e1;
    rsp_err_clear(&e1);
    const int rc = planner_run_cycle(P, T, base, rq, res, &e1);
    if (rc != RSP_EUNREACHABLE || rq->cycle != RSP_CRAWL_CYCLE_MOVING || !isnan(rq->swing_advance)) {
        if (rc && err)
            *err = e1;
        return rc;
    }
    /* the moving cycle found nothing: the paper's, which may (its body
     * stands still through each swing) */
    rsp_crawl_request_t r2 = *rq;
    r2.cycle = RSP_CRAWL_CYCLE_PAPER;
    rsp_err_t e2;
    rsp_err_clear(&e2);
    const int rc2 = planner_run_cycle(P, T, base, &r2, res, &e2);
    if (rc2 == RSP_EUNREACHABLE)
        return rsp_err_set(err, rc2, "%.400s; in the paper's cycle: %.400s", e1.message, e2.message);
    if (rc2) {
        if (err)
            *err = e2;
        return rc2;
    }
    res->cycle_fallback = 1;
    snprintf(res->cycle_reason, sizeof res->cycle_reason, "%.199s", e1.message);
    return RSP_OK;
}

/* One run at the request's step length (or the fastest VI length). */
static int planner_run_at(rsp_crawl_planner_t *P, const rsp_vi_table_t *T, const rsp_crawl_params_t *base,
                          const rsp_crawl_request_t *rq, rsp_crawl_result_t *res, rsp_err_t *err)
{
    const double t0 = rsp_clock_s();
    if (!P || !T || !base || !rq || !res)
        return rsp_err_set(err, RSP_EINVAL, "crawl planner: NULL argument");
    memset(res, 0, sizeof *res);
    res->method = rq->method;
    res->cycle = rq->cycle;
    int rc = planner_check_request(T, base, rq, err);
    if (rc)
        return rc;
    rsp_crawl_params_t C, Cs;
    request_params(base, rq, &C, &Cs);
    const rsp_model_t *m = P->model;
    rsp_crawl_report_t rep;
    int k = -1;
    if ((rc = planner_step_length(P, T, &Cs, rq, &k, err)))
        return rc;
    res->length_index = k;
    rsp_swing_path_t vi_path;
    if ((rc = rsp_vi_table_swing(T, k, rq->v_max, &vi_path, &res->vi_value)))
        return rsp_err_set(err, rc, "crawl planner: table path of L = %.3f m unusable", rsp_vi_table_length(T, k));
    double b;
    int in_plan;
    if ((rc = planner_advance(P, &Cs, rq, &vi_path, &b, &in_plan, &rep, err)))
        return rc;
    cycle_set(&Cs, b, base->zmp_margin);
    cycle_set(&C, b, base->zmp_margin);
    if (b == 0.0)
        res->cycle = RSP_CRAWL_CYCLE_PAPER; /* a moving cycle with no advance is the paper's */
    if (rq->cycle == RSP_CRAWL_CYCLE_MOVING && b == 0.0 && isnan(rq->swing_advance)) {
        res->cycle_fallback = 1;
        snprintf(res->cycle_reason, sizeof res->cycle_reason,
                 "no share of the moving cycle gives a feasible VI cycle at L = %.3f m", rsp_vi_table_length(T, k));
    }
    /* The VI cycle is the result of RSP_CRAWL_VI (1 ms-checked); the other
     * methods start from it and check what they end with. */
    if ((rq->method == RSP_CRAWL_VI || !in_plan) &&
        (rc = rsp_crawl_plan_build(m, rq->method == RSP_CRAWL_VI ? &C : &Cs, &vi_path, NULL, P->plan, &rep, err)))
        return rc;
    res->speed_vi = rep.feasible ? rep.speed_mps : 0.0;
    const double L = rsp_vi_table_length(T, k);
    if (rq->method == RSP_CRAWL_VI)
        return planner_finish_vi(&vi_path, &rep, L, t0, res, err);
    if (rq->method == RSP_CRAWL_VI_POLISH)
        return planner_vi_polish(P, &C, rq, &vi_path, &rep, L, t0, res, err);
    if (rq->method == RSP_CRAWL_RRT)
        return planner_rrt(P, &C, rq, &vi_path, L, t0, res, err);
    rsp_swing_path_t g_vi = vi_path, g_h = vi_path;
    double v_gvi = 0.0, v_gh = 0.0;
    if (rq->method == RSP_CRAWL_GRADIENT_VI || rq->method == RSP_CRAWL_POLISH) {
        if ((rc = rsp_gradient_search(m, &Cs, &vi_path, &rq->gradient, P->plan, &g_vi, &res->grad_vi, err)))
            return rc;
        v_gvi = res->grad_vi.speed_best;
    }
    if (rq->method == RSP_CRAWL_GRADIENT_HEURISTIC || rq->method == RSP_CRAWL_POLISH) {
        rsp_swing_path_t start;
        if ((rc = planner_heuristic_start(P, &Cs, L, &vi_path, res, &start, err)))
            return rc;
        if ((rc = rsp_gradient_search(m, &Cs, &start, &rq->gradient, P->plan, &g_h, &res->grad_heuristic, err)))
            return rc;
        v_gh = res->grad_heuristic.speed_best;
    }
    if (rq->method == RSP_CRAWL_GRADIENT_VI || rq->method == RSP_CRAWL_GRADIENT_HEURISTIC)
        return planner_finish_gradient(P, &C, rq, &g_vi, &g_h, L, t0, res, err);
    if (v_gvi <= 0.0 && v_gh <= 0.0)
        return rsp_err_set(err, RSP_EUNREACHABLE, "crawl planner: nothing feasible to polish at L = %.3f m", L);
    const rsp_swing_path_t *const cand[3] = {&g_vi, &g_h, &vi_path};
    const double cand_v[3] = {v_gvi, v_gh, res->speed_vi};
    return planner_polish_best(P, &C, rq, cand, cand_v, t0, res, err);
}
