/* Step-length sweep of the crawl from value iteration (rsp_crawl_vi.h;
 * Ha & Byl sec. III.B, Fig. 8). */
#include "rsp/rsp_crawl_vi.h"
#include "rsp/rsp_collision.h"
#include "rsp/rsp_ik.h"

#include "rsp_math.h"
#include "vi_internal.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_CANDIDATES 32
#define MAX_PATH_STATES 512
#define PER_START_X 3 /* candidates kept per start x, for diversity */

void rsp_crawl_vi_params_default(rsp_crawl_vi_params_t *p)
{
    if (!p)
        return;
    memset(p, 0, sizeof *p);
    p->n_stance_y = 2;
    p->stance_y[0] = -0.45;
    p->stance_y[1] = -0.41;
    p->length_min = 0.32;
    p->length_step = 0.04;
    p->length_count = 17;
    p->candidates = 24;
    p->max_iterations = 100000;
}

void rsp_crawl_vi_params_quick(rsp_vi_params_t *vp, rsp_crawl_vi_params_t *sp)
{
    if (vp) {
        vp->x = (rsp_vi_axis_t){0.0, 0.04, 21};
        vp->y = (rsp_vi_axis_t){-0.49, 0.04, 3};
        vp->z.count = 2;
    }
    if (sp) {
        sp->length_min = 0.56;
        sp->length_step = 0.04;
        sp->length_count = 3;
        sp->candidates = 8;
    }
}

int vi_states_to_swing(const rsp_vi_params_t *p, const int32_t *states, int n, int n_states,
                       rsp_swing_path_t *path)
{
    if (!p || !states || !path || n < 2)
        return RSP_EINVAL;
    const int k = n <= RSP_SWING_MAX_WAYPOINTS ? n : RSP_SWING_MAX_WAYPOINTS;
    memset(path, 0, sizeof *path);
    path->n = k;
    double prev = 0.0, lo = INFINITY, hi = -INFINITY;
    for (int i = 0; i < k; i++) {
        const int idx = (int)lround((double)i * (n - 1) / (k - 1));
        if (states[idx] < 0 || states[idx] >= n_states)
            return RSP_EINVAL;
        double c[4];
        vi_coords(p, states[idx], c);
        const double yaw = i == 0 ? c[3] : prev + wrap_pi(c[3] - prev);
        prev = yaw;
        lo = fmin(lo, yaw);
        hi = fmax(hi, yaw);
        path->w[i][0] = c[0];
        path->w[i][1] = c[1];
        path->w[i][2] = c[2];
        path->w[i][3] = yaw;
        path->w[i][4] = 0.0;
    }
    if (fabs(path->w[0][2] - p->z.min) > 1e-9 || fabs(path->w[k - 1][2] - p->z.min) > 1e-9)
        return RSP_EINVAL;
    path->foot_yaw = 0.5 * (lo + hi); /* keeps q7 = yaw - foot_yaw centred */
    return RSP_OK;
}

int rsp_crawl_vi_path_to_swing(const rsp_vi_mesh_t *m, const int32_t *states, int n,
                               rsp_swing_path_t *path)
{
    if (!m)
        return RSP_EINVAL;
    return vi_states_to_swing(&m->p, states, n, m->n, path);
}

typedef struct candidate {
    double v;
    int32_t start, goal;
    int iterations, n;
    int32_t states[MAX_PATH_STATES];
} candidate_t;

/* Insert into the sorted top-K list (ties: smaller goal, then start). */
static void offer(candidate_t *list, int *count, int K, double v, int32_t start, int32_t goal,
                  const rsp_vi_solution_t *sol)
{
    int pos = *count;
    while (pos > 0) {
        const candidate_t *c = &list[pos - 1];
        if (c->v < v || (c->v == v && (c->goal < goal || (c->goal == goal && c->start < start))))
            break;
        pos--;
    }
    if (pos >= K)
        return;
    const int n = *count < K ? *count + 1 : K;
    for (int i = n - 1; i > pos; i--)
        list[i] = list[i - 1];
    candidate_t *c = &list[pos];
    c->v = v;
    c->start = start;
    c->goal = goal;
    c->iterations = sol->iterations;
    c->n = rsp_vi_extract_path(sol, start, c->states, MAX_PATH_STATES);
    *count = n;
}

/* The sweep's inputs, mesh indices and work arrays, shared by its stages. */
typedef struct vi_search {
    const rsp_model_t *model;
    const rsp_crawl_params_t *crawl;
    const rsp_vi_mesh_t *mesh;
    const rsp_crawl_vi_params_t *P;
    int iys[RSP_CRAWL_VI_MAX_STANCE_Y]; /* mesh y index of each stance y */
    int dx[RSP_CRAWL_VI_MAX_LENGTHS];   /* mesh x steps of each step length */
    int nx, ny, ncol;
    candidate_t *cand;
    int *ncand;
    unsigned char *ground;
    const candidate_t **order;
    rsp_vi_solution_t *sol;
} vi_search_t;

/* Checks that the mesh is for the crawl's swing and that the stance y
 * values and step lengths lie on it, and finds their mesh indices. */
static int vi_search_indices(vi_search_t *S, rsp_err_t *err)
{
    const rsp_crawl_params_t *crawl = S->crawl;
    const rsp_crawl_vi_params_t *P = S->P;
    const rsp_vi_params_t *vp = &S->mesh->p;
    if (vp->family != crawl->swing.family || fabs(vp->step_height - crawl->swing.step_height) > 1e-12 ||
        fabs(vp->ground_z - crawl->swing.ground_z) > 1e-12 || fabs(vp->v_max - crawl->swing.v_max) > 1e-12)
        return rsp_err_set(err, RSP_EINVAL,
                           "crawl vi: the mesh (family %d, H %.3f, ground_z %.3f, v_max %.3f) does not "
                           "match the crawl parameters (family %d, H %.3f, ground_z %.3f, v_max %.3f)",
                           vp->family, vp->step_height, vp->ground_z, vp->v_max, crawl->swing.family,
                           crawl->swing.step_height, crawl->swing.ground_z, crawl->swing.v_max);
    if (P->n_stance_y < 1 || P->n_stance_y > RSP_CRAWL_VI_MAX_STANCE_Y)
        return rsp_err_set(err, RSP_EINVAL, "crawl vi: %d stance y values (1..%d)", P->n_stance_y,
                           RSP_CRAWL_VI_MAX_STANCE_Y);
    int *iys = S->iys;
    const int ny = P->n_stance_y;
    for (int j = 0; j < ny; j++) {
        const double fy = (P->stance_y[j] - vp->y.min) / vp->y.step;
        iys[j] = (int)lround(fy);
        if (!isfinite(fy) || fabs(fy - iys[j]) > 1e-6 || iys[j] < 0 || iys[j] >= vp->y.count)
            return rsp_err_set(err, RSP_EINVAL, "crawl vi: stance y %.4f is not a mesh y", P->stance_y[j]);
        for (int i = 0; i < j; i++)
            if (iys[i] == iys[j])
                return rsp_err_set(err, RSP_EINVAL, "crawl vi: stance y %.4f given twice", P->stance_y[j]);
    }
    if (P->length_count < 1 || P->length_count > RSP_CRAWL_VI_MAX_LENGTHS || P->candidates < 1 ||
        P->candidates > MAX_CANDIDATES || P->max_iterations < 1)
        return rsp_err_set(err, RSP_EINVAL, "crawl vi: %d lengths (1..%d), %d candidates (1..%d)",
                           P->length_count, RSP_CRAWL_VI_MAX_LENGTHS, P->candidates, MAX_CANDIDATES);
    int *dx = S->dx;
    for (int k = 0; k < P->length_count; k++) {
        const double L = P->length_min + k * P->length_step, f = L / vp->x.step;
        dx[k] = (int)lround(f);
        if (!(L > 0.0) || !isfinite(f) || fabs(f - dx[k]) > 1e-6)
            return rsp_err_set(err, RSP_EINVAL, "crawl vi: step length %.4f is not a multiple of the mesh x step %.4f",
                               L, vp->x.step);
    }
    return RSP_OK;
}

/* Liftoff and touchdown poses on the ground that the family reaches
 * within limits and clear of collisions: a pair needs both. */
static void vi_search_ground(vi_search_t *S)
{
    const rsp_vi_mesh_t *mesh = S->mesh;
    const rsp_vi_params_t *vp = &mesh->p;
    for (int col = 0; col < S->ncol; col++)
        for (int ky = 0; ky < vp->yaw_count; ky++) {
            const int ix = col % S->nx, iy = S->iys[col / S->nx];
            double c[4];
            rsp_vi_state_coords(mesh, rsp_vi_state_index(mesh, ix, iy, 0, ky), c);
            const rsp_foot_pose_t g = {{c[0], c[1], vp->ground_z}, c[3], 0.0, 0.0};
            rsp_ik_result_t r;
            int ok = 0;
            if (rsp_ik_solve(S->model, RSP_LIMB_FR, &g, 0.0, &r) == 0)
                for (int i = 0; i < r.count && !ok; i++)
                    ok = r.sol[i].family == vp->family && r.sol[i].within_limits &&
                         rsp_limb_collision_free(S->model, RSP_LIMB_FR, r.sol[i].q, vp->coll_margin);
            S->ground[col * vp->yaw_count + ky] = (unsigned char)ok;
        }
}

/* One VI solve per ground goal that some step length can reach; every
 * ground start of each length offers its value to that (L, column)'s list. */
static int vi_search_goals(vi_search_t *S, rsp_err_t *err)
{
    const rsp_vi_mesh_t *mesh = S->mesh;
    const rsp_vi_params_t *vp = &mesh->p;
    const rsp_crawl_vi_params_t *P = S->P;
    const int nx = S->nx, ncol = S->ncol;
    const rsp_vi_solution_t *sol = S->sol;
    const uint64_t total = (uint64_t)ncol * vp->yaw_count;
    uint64_t done = 0;
    int rc = RSP_OK;
    for (int col = 0; col < ncol && !rc; col++)
        for (int ky = 0; ky < vp->yaw_count && !rc; ky++, done++) {
            if (P->progress)
                P->progress(P->progress_ctx, "vi goals", done, total);
            const int ix = col % nx, iy = S->iys[col / nx], col0 = col - ix; /* column of x index 0 */
            const int goal = rsp_vi_state_index(mesh, ix, iy, 0, ky);
            if (!mesh->valid[goal] || !S->ground[col * vp->yaw_count + ky])
                continue;
            int need = 0;
            for (int k = 0; k < P->length_count; k++)
                need |= ix - S->dx[k] >= 0;
            if (!need)
                continue;
            rc = rsp_vi_solve(mesh, goal, P->max_iterations, S->sol, err);
            if (rc)
                break;
            for (int k = 0; k < P->length_count; k++) {
                if (ix - S->dx[k] < 0)
                    continue;
                const int scol = col0 + ix - S->dx[k];
                const size_t slot = (size_t)k * ncol + (size_t)scol;
                for (int ks = 0; ks < vp->yaw_count; ks++) {
                    const int s = rsp_vi_state_index(mesh, ix - S->dx[k], iy, 0, ks);
                    if (isfinite(sol->value[s]) && S->ground[scol * vp->yaw_count + ks])
                        offer(&S->cand[slot * PER_START_X], &S->ncand[slot], PER_START_X, sol->value[s], s, goal,
                              sol);
                }
            }
        }
    if (P->progress && !rc)
        P->progress(P->progress_ctx, "vi goals", total, total);
    return rc;
}

/* Evaluation order of length k: every start x's best candidate by value,
 * then every second best, ...; returns the number ordered. */
static int vi_search_order(vi_search_t *S, int k)
{
    const candidate_t **order = S->order;
    const int ncol = S->ncol;
    int no = 0;
    for (int rank = 0; rank < PER_START_X; rank++) {
        const int first = no;
        for (int col = 0; col < ncol; col++) {
            const size_t slot = (size_t)k * ncol + (size_t)col;
            if (S->ncand[slot] > rank)
                order[no++] = &S->cand[slot * PER_START_X + rank];
        }
        for (int a = first + 1; a < no; a++) /* insertion sort by value within the rank */
            for (int b = a; b > first && order[b]->v < order[b - 1]->v; b--) {
                const candidate_t *t = order[b];
                order[b] = order[b - 1];
                order[b - 1] = t;
            }
    }
    return no;
}

/* The crawl cycles of length k's first `candidates` candidates in
 * evaluation order; the fastest feasible one is the entry. */
static int vi_search_length(vi_search_t *S, int k, rsp_crawl_plan_t *plan, rsp_crawl_vi_entry_t *e, rsp_err_t *err)
{
    const rsp_crawl_vi_params_t *P = S->P;
    int rc = RSP_OK;
    memset(e, 0, sizeof *e);
    e->length = P->length_min + k * P->length_step;
    e->start = e->goal = -1;
    snprintf(e->reason, sizeof e->reason, "no start/end pair on the mesh reaches the goal");
    if (P->progress)
        P->progress(P->progress_ctx, "crawl cycles", (uint64_t)k, (uint64_t)P->length_count);
    const int no = vi_search_order(S, k);
    const int n_eval = no < P->candidates ? no : P->candidates;
    for (int c = 0; c < n_eval; c++) {
        const candidate_t *cd = S->order[c];
        rsp_swing_path_t path;
        if (cd->n < 2 || rsp_crawl_vi_path_to_swing(S->mesh, cd->states, cd->n, &path))
            continue;
        rsp_crawl_report_t rep;
        rc = rsp_crawl_plan_build(S->model, S->crawl, &path, rsp_vi_state_joints(S->mesh, cd->start), plan, &rep,
                                  err);
        if (rc)
            break;
        if (!rep.feasible) {
            if (!e->found)
                snprintf(e->reason, sizeof e->reason, "best of %d candidates infeasible: %.150s", n_eval,
                         rep.reason);
            continue;
        }
        if (!e->found || rep.speed_mps > e->report.speed_mps) {
            e->found = 1;
            e->start = cd->start;
            e->goal = cd->goal;
            e->vi_value = cd->v;
            e->vi_iterations = cd->iterations;
            e->path_states = cd->n;
            e->path = path;
            e->report = rep;
            e->reason[0] = 0;
        }
    }
    return rc;
}

int rsp_crawl_vi_search(const rsp_model_t *model, const rsp_crawl_params_t *crawl,
                        const rsp_vi_mesh_t *mesh, const rsp_crawl_vi_params_t *P,
                        rsp_crawl_plan_t *plan, rsp_crawl_vi_entry_t *entries, rsp_err_t *err)
{
    if (!model || !crawl || !mesh || !P || !plan || !entries)
        return rsp_err_set(err, RSP_EINVAL, "crawl vi: NULL argument");
    vi_search_t S = {.model = model, .crawl = crawl, .mesh = mesh, .P = P};
    int rc = vi_search_indices(&S, err);
    if (rc)
        return rc;
    const rsp_vi_params_t *vp = &mesh->p;
    /* Candidates per (L, start x, stance y): the PER_START_X smallest VI
     * values, so the evaluation below can spread over the start positions
     * (the best values alone cluster at one x that may fail the cycle
     * checks). A column is one (stance y, x) of the stance lines. */
    S.nx = vp->x.count;
    S.ny = P->n_stance_y;
    S.ncol = S.nx * S.ny;
    const size_t nslots = (size_t)P->length_count * (size_t)S.ncol;
    S.cand = malloc(sizeof *S.cand * nslots * PER_START_X);
    S.ncand = calloc(nslots, sizeof *S.ncand);
    S.ground = malloc((size_t)S.ncol * (size_t)vp->yaw_count);
    S.order = malloc(sizeof *S.order * (size_t)S.ncol * PER_START_X);
    rc = (S.cand && S.ncand && S.ground && S.order) ? rsp_vi_solution_create(mesh, &S.sol, err)
                                                    : rsp_err_set(err, RSP_ENOMEM, "crawl vi: out of memory");
    if (rc) {
        free(S.cand);
        free(S.ncand);
        free(S.ground);
        free(S.order);
        return rc;
    }
    vi_search_ground(&S);
    rc = vi_search_goals(&S, err);
    for (int k = 0; k < P->length_count && !rc; k++)
        rc = vi_search_length(&S, k, plan, &entries[k], err);
    if (P->progress && !rc)
        P->progress(P->progress_ctx, "crawl cycles", (uint64_t)P->length_count, (uint64_t)P->length_count);
    rsp_vi_solution_destroy(S.sol);
    free(S.cand);
    free(S.ncand);
    free(S.ground);
    free(S.order);
    return rc;
}
