/* Workspace study of the eight IK families (rsp_workspace.h; method and
 * results in docs/workspace.md). Ha & Byl sec. I.B, II.C, III.B. */
#include "rsp/rsp_workspace.h"
#include "rsp/rsp_clock.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "rsp/rsp_joint_speed.h"

#define TWO_PI (2.0 * M_PI)
/* Grid bounds are inclusive; this slack keeps 0.20 + 32 * 0.025 = 1.00
 * inside despite round-off. */
#define GRID_EPS 1e-9
/* uint32 cell indices and sane memory use. */
#define MAX_CELLS4 200000000L

void rsp_workspace_params_default(rsp_workspace_params_t *p)
{
    memset(p, 0, sizeof *p);
    p->x_min = 0.20;
    p->x_max = 1.00;
    p->y_min = -0.95;
    p->y_max = -0.15;
    p->z_min = -0.85;
    p->z_max = -0.35;
    p->step = 0.025;
    p->yaw_step = 10.0 * M_PI / 180.0;
    p->n_pitch = 1;
    p->pitch[0] = 0.0;
    p->max_joint_jump = 0.5;
    p->nominal[0] = 0.60;
    p->nominal[1] = -0.50;
    p->nominal[2] = -0.60;
    p->swing_x_min = 0.35;
    p->swing_x_max = 0.85;
    p->map_enabled = 1;
    p->map_y_min = -0.90;
    p->map_y_max = -0.20;
    p->map_z_min = -0.85;
    p->map_z_max = -0.35;
    p->map_step = 0.05;
    p->map_x_min = 0.35;
    p->map_x_max = 0.85;
    p->map_x_step = 0.05;
    p->threads = 0;
}

static int grid_count(double lo, double hi, double step)
{
    return (int)floor((hi - lo) / step + GRID_EPS) + 1;
}

static int nearest_index(double v, double lo, double step, int n)
{
    long k = lround((v - lo) / step);
    return (int)(k < 0 ? 0 : k >= n ? n - 1 : k);
}

double rsp_workspace_x(const rsp_workspace_study_t *s, int ix) { return s->params.x_min + ix * s->params.step; }
double rsp_workspace_y(const rsp_workspace_study_t *s, int iy) { return s->params.y_min + iy * s->params.step; }
double rsp_workspace_z(const rsp_workspace_study_t *s, int iz) { return s->params.z_min + iz * s->params.step; }
double rsp_workspace_yaw(const rsp_workspace_study_t *s, int k) { return -M_PI + k * s->params.yaw_step; }
double rsp_workspace_map_y(const rsp_workspace_study_t *s, int iy) { return s->params.map_y_min + iy * s->params.map_step; }
double rsp_workspace_map_z(const rsp_workspace_study_t *s, int iz) { return s->params.map_z_min + iz * s->params.map_step; }

static int fin(double v) { return isfinite(v); }

static int check_range(const char *name, double lo, double hi, double step, rsp_err_t *err)
{
    if (!fin(lo) || !fin(hi) || !fin(step) || !(step > 0.0) || !(lo <= hi))
        return rsp_err_set(err, RSP_EINVAL, "workspace: %s range [%g, %g] step %g is invalid", name, lo,
                           hi, step);
    if ((hi - lo) / step > 100000.0)
        return rsp_err_set(err, RSP_EINVAL, "workspace: %s range has too many steps", name);
    return 0;
}

static int validate(const rsp_workspace_params_t *p, rsp_err_t *err)
{
    int rc;
    if ((rc = check_range("x", p->x_min, p->x_max, p->step, err)) ||
        (rc = check_range("y", p->y_min, p->y_max, p->step, err)) ||
        (rc = check_range("z", p->z_min, p->z_max, p->step, err)))
        return rc;
    if (!fin(p->yaw_step) || !(p->yaw_step > 0.0) || p->yaw_step > TWO_PI + GRID_EPS)
        return rsp_err_set(err, RSP_EINVAL, "workspace: yaw_step %g must be in (0, 2 pi]", p->yaw_step);
    if (TWO_PI / p->yaw_step > 36000.0)
        return rsp_err_set(err, RSP_EINVAL, "workspace: yaw_step %g is too small", p->yaw_step);
    if (p->n_pitch < 1 || p->n_pitch > RSP_WS_MAX_PITCH)
        return rsp_err_set(err, RSP_EINVAL, "workspace: n_pitch %d must be 1..%d", p->n_pitch,
                           RSP_WS_MAX_PITCH);
    for (int i = 0; i < p->n_pitch; i++) {
        if (!fin(p->pitch[i]) || fabs(p->pitch[i]) >= M_PI / 2)
            return rsp_err_set(err, RSP_EINVAL, "workspace: pitch %g must be within (-pi/2, pi/2)",
                               p->pitch[i]);
        if (i > 0 && !(p->pitch[i] > p->pitch[i - 1]))
            return rsp_err_set(err, RSP_EINVAL, "workspace: pitch values must be strictly ascending");
    }
    if (!fin(p->max_joint_jump) || !(p->max_joint_jump > 0.0))
        return rsp_err_set(err, RSP_EINVAL, "workspace: max_joint_jump %g must be > 0", p->max_joint_jump);
    if (!fin(p->nominal[0]) || !fin(p->nominal[1]) || !fin(p->nominal[2]))
        return rsp_err_set(err, RSP_EINVAL, "workspace: nominal point is not finite");
    if (!fin(p->swing_x_min) || !fin(p->swing_x_max) || !(p->swing_x_min <= p->swing_x_max))
        return rsp_err_set(err, RSP_EINVAL, "workspace: swing x range is invalid");
    if (p->map_enabled &&
        ((rc = check_range("map y", p->map_y_min, p->map_y_max, p->map_step, err)) ||
         (rc = check_range("map z", p->map_z_min, p->map_z_max, p->map_step, err)) ||
         (rc = check_range("map x", p->map_x_min, p->map_x_max, p->map_x_step, err))))
        return rc;
    if (p->threads < 0)
        return rsp_err_set(err, RSP_EINVAL, "workspace: threads %d must be >= 0", p->threads);
    return 0;
}

/* ---- a small deterministic task pool: task i writes only its own slot ---- */

typedef struct pool {
    pthread_mutex_t lock;
    int next, done, total;
    int failed;
    void (*fn)(void *ctx, int task, int *failed);
    void *ctx;
    const char *stage;
    rsp_workspace_progress_fn progress;
    void *user;
} pool_t;

static void *pool_worker(void *arg)
{
    pool_t *p = arg;
    for (;;) {
        pthread_mutex_lock(&p->lock);
        const int t = p->failed ? p->total : p->next++;
        pthread_mutex_unlock(&p->lock);
        if (t >= p->total)
            return NULL;
        int failed = 0;
        p->fn(p->ctx, t, &failed);
        pthread_mutex_lock(&p->lock);
        p->done++;
        if (failed)
            p->failed = 1;
        if (p->progress)
            p->progress(p->user, p->stage, p->done, p->total);
        pthread_mutex_unlock(&p->lock);
    }
}

static int pool_run(int total, int threads, void (*fn)(void *, int, int *), void *ctx, const char *stage,
                    rsp_workspace_progress_fn progress, void *user)
{
    pool_t p = {.next = 0, .done = 0, .total = total, .failed = 0, .fn = fn, .ctx = ctx,
                .stage = stage, .progress = progress, .user = user};
    pthread_mutex_init(&p.lock, NULL);
    if (threads > total)
        threads = total;
    pthread_t tid[16];
    int started = 0;
    for (int i = 1; i < threads; i++) {
        if (pthread_create(&tid[started], NULL, pool_worker, &p) != 0)
            break; /* fewer threads: same results, only slower */
        started++;
    }
    pool_worker(&p);
    for (int i = 0; i < started; i++)
        pthread_join(tid[i], NULL);
    pthread_mutex_destroy(&p.lock);
    return p.failed ? RSP_ENOMEM : 0;
}

static int thread_count(int requested)
{
    if (requested > 0)
        return requested > 16 ? 16 : requested;
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n < 1 ? 1 : n > 16 ? 16 : (int)n;
}

/* ---- study grid ---- */

/* One valid IK solution at one cell. float joints: ample for the 0.5 rad
 * continuity test and halve the memory of the default study. */
typedef struct node {
    uint32_t cell; /* ((((ix ny + iy) nz + iz) nyaw + iyaw) npitch + ipitch) */
    uint8_t family;
    float q[6];
} node_t;

typedef struct slice {
    node_t *v;
    size_t n, cap;
    long ik_calls;
} slice_t;

typedef struct grid_ctx {
    const rsp_model_t *model;
    const rsp_workspace_study_t *s;
    slice_t *slices;
} grid_ctx_t;

static int slice_push(slice_t *sl, const node_t *nd)
{
    if (sl->n == sl->cap) {
        size_t cap = sl->cap ? 2 * sl->cap : 1024;
        node_t *v = realloc(sl->v, cap * sizeof *v);
        if (!v)
            return -1;
        sl->v = v;
        sl->cap = cap;
    }
    sl->v[sl->n++] = *nd;
    return 0;
}

static int valid_solution(const rsp_ik_solution_t *sol)
{
    return sol->within_limits == 1 && sol->collision_free == 1 && sol->family >= 1 &&
           sol->family <= RSP_IK_NUM_FAMILIES;
}

static void grid_slice(void *vctx, int ix, int *failed)
{
    grid_ctx_t *c = vctx;
    const rsp_workspace_study_t *s = c->s;
    const int np = s->params.n_pitch;
    slice_t *sl = &c->slices[ix];
    uint32_t cell = (uint32_t)ix * (uint32_t)(s->ny * s->nz * s->nyaw * np);
    for (int iy = 0; iy < s->ny; iy++)
        for (int iz = 0; iz < s->nz; iz++)
            for (int k = 0; k < s->nyaw; k++)
                for (int ip = 0; ip < np; ip++, cell++) {
                    rsp_foot_pose_t pose = {{rsp_workspace_x(s, ix), rsp_workspace_y(s, iy),
                                             rsp_workspace_z(s, iz)},
                                            rsp_workspace_yaw(s, k), s->params.pitch[ip], 0.0};
                    rsp_ik_result_t r;
                    sl->ik_calls++;
                    if (rsp_ik_solve(c->model, RSP_LIMB_FR, &pose, NAN, &r) != 0)
                        continue;
                    for (int i = 0; i < r.count; i++) {
                        if (!valid_solution(&r.sol[i]))
                            continue;
                        node_t nd = {.cell = cell, .family = (uint8_t)r.sol[i].family};
                        for (int j = 0; j < 6; j++)
                            nd.q[j] = (float)r.sol[i].q[j];
                        if (slice_push(sl, &nd) != 0) {
                            *failed = 1;
                            return;
                        }
                    }
                }
}

static uint32_t uf_find(uint32_t *parent, uint32_t i)
{
    uint32_t r = i;
    while (parent[r] != r)
        r = parent[r];
    while (parent[i] != r) {
        uint32_t n = parent[i];
        parent[i] = r;
        i = n;
    }
    return r;
}

static void uf_union(uint32_t *parent, uint32_t a, uint32_t b)
{
    a = uf_find(parent, a);
    b = uf_find(parent, b);
    if (a < b)
        parent[b] = a; /* root = smallest node index: order-independent labels */
    else if (b < a)
        parent[a] = b;
}

static int close_joints(const node_t *a, const node_t *b, double bound)
{
    for (int j = 0; j < 6; j++) {
        double d = fmod(fabs((double)a->q[j] - (double)b->q[j]), TWO_PI);
        if (d > M_PI)
            d = TWO_PI - d;
        if (!(d < bound))
            return 0;
    }
    return 1;
}

static double node_speed(const rsp_model_t *model, const node_t *nd)
{
    static const double dir[3] = {1.0, 0.0, 0.0};
    double q[RSP_LIMB_JOINTS] = {0};
    for (int j = 0; j < 6; j++)
        q[j] = nd->q[j];
    const double v = rsp_ee_speed_limit(model, RSP_LIMB_FR, q, dir);
    return isfinite(v) ? v : 0.0;
}

/* ---- y-z map ---- */

typedef struct map_ctx {
    const rsp_model_t *model;
    rsp_workspace_study_t *s;
} map_ctx_t;

static void map_task(void *vctx, int t, int *failed)
{
    (void)failed;
    map_ctx_t *c = vctx;
    rsp_workspace_study_t *s = c->s;
    const rsp_workspace_params_t *p = &s->params;
    const int iy = t / s->map_nz, iz = t % s->map_nz;
    const double dir[3] = {1.0, 0.0, 0.0};
    double best[RSP_IK_NUM_FAMILIES];
    double sum[RSP_IK_NUM_FAMILIES] = {0};
    int cover[RSP_IK_NUM_FAMILIES] = {0};
    for (int ix = 0; ix < s->map_nx; ix++) {
        for (int f = 0; f < RSP_IK_NUM_FAMILIES; f++)
            best[f] = 0.0;
        for (int k = 0; k < s->nyaw; k++)
            for (int ip = 0; ip < p->n_pitch; ip++) {
                rsp_foot_pose_t pose = {{p->map_x_min + ix * p->map_x_step, rsp_workspace_map_y(s, iy),
                                         rsp_workspace_map_z(s, iz)},
                                        rsp_workspace_yaw(s, k), p->pitch[ip], 0.0};
                rsp_ik_result_t r;
                if (rsp_ik_solve(c->model, RSP_LIMB_FR, &pose, NAN, &r) != 0)
                    continue;
                for (int i = 0; i < r.count; i++) {
                    if (!valid_solution(&r.sol[i]))
                        continue;
                    const double v = rsp_ee_speed_limit(c->model, RSP_LIMB_FR, r.sol[i].q, dir);
                    double *b = &best[r.sol[i].family - 1];
                    if (isfinite(v) && v > *b)
                        *b = v;
                }
            }
        for (int f = 0; f < RSP_IK_NUM_FAMILIES; f++) {
            sum[f] += best[f];
            cover[f] += best[f] > 0.0;
        }
    }
    int bf = 0;
    double bv = 0.0;
    for (int f = 0; f < RSP_IK_NUM_FAMILIES; f++)
        if (sum[f] / s->map_nx > bv) {
            bv = sum[f] / s->map_nx;
            bf = f + 1;
        }
    const int m = iy + s->map_ny * iz;
    s->map[m] = bv;
    s->map_family[m] = bf;
    s->map_coverage[m] = bf ? (double)cover[bf - 1] / s->map_nx : 0.0;
}

/* ---- the study ---- */

void rsp_workspace_free(rsp_workspace_study_t *s)
{
    if (!s)
        return;
    for (int f = 0; f < RSP_IK_NUM_FAMILIES; f++)
        free(s->component[f]);
    free(s->map);
    free(s->map_family);
    free(s->map_coverage);
    free(s);
}

/* Ranking order: volume, then cells4, then the lower family number. */
static int rank_before(const rsp_workspace_family_t *a, const rsp_workspace_family_t *b)
{
    if (a->cells3 != b->cells3)
        return a->cells3 > b->cells3;
    if (a->cells4 != b->cells4)
        return a->cells4 > b->cells4;
    return a->family < b->family;
}

/* The faster-swing member of the top two becomes the paper's 8th. */
static int faster_swing(const rsp_workspace_family_t *a, const rsp_workspace_family_t *b)
{
    if (a->swing_speed != b->swing_speed)
        return a->swing_speed > b->swing_speed;
    if (a->nominal_speed != b->nominal_speed)
        return a->nominal_speed > b->nominal_speed;
    return rank_before(a, b);
}

/* State one study run shares between its stages: the study being filled,
 * the grid's valid solutions in cell order and the per-root scratch. */
typedef struct ws_run {
    const rsp_model_t *model;
    rsp_workspace_study_t *s; /* NULL once handed over */
    int yaw_wrap, threads, nx_slices;
    long per_xyz, n3; /* (yaw, pitch) cells per xyz cell; xyz cells */
    slice_t *slices;
    size_t n; /* nodes */
    node_t *nodes;
    uint32_t *start, *parent;
    /* Per-root scratch, uint32 (cells < MAX_CELLS4) to keep 5-D studies small. */
    uint32_t *last3, *last4, *cnt3, *cnt4;
} ws_run_t;

/* A new study with its grid sized from params, or RSP_EINVAL/RSP_ENOMEM. */
static int study_new(const rsp_workspace_params_t *params, ws_run_t *w, rsp_err_t *err)
{
    rsp_workspace_study_t *s = calloc(1, sizeof *s);
    if (!s)
        return rsp_err_set(err, RSP_ENOMEM, "workspace: out of memory");
    s->params = *params;
    const rsp_workspace_params_t *p = &s->params;
    s->nx = grid_count(p->x_min, p->x_max, p->step);
    s->ny = grid_count(p->y_min, p->y_max, p->step);
    s->nz = grid_count(p->z_min, p->z_max, p->step);
    s->nyaw = (int)ceil(TWO_PI / p->yaw_step - GRID_EPS);
    /* Yaw wraps only when the grid closes the circle exactly. */
    w->yaw_wrap = s->nyaw > 2 && fabs(s->nyaw * p->yaw_step - TWO_PI) < 1e-9;
    w->per_xyz = (long)s->nyaw * p->n_pitch;
    w->n3 = (long)s->nx * s->ny * s->nz;
    if (w->n3 * w->per_xyz > MAX_CELLS4) {
        rsp_workspace_free(s);
        return rsp_err_set(err, RSP_EINVAL, "workspace: grid of %ld cells is too large (max %ld)",
                           w->n3 * w->per_xyz, MAX_CELLS4);
    }
    s->nominal_index[0] = nearest_index(p->nominal[0], p->x_min, p->step, s->nx);
    s->nominal_index[1] = nearest_index(p->nominal[1], p->y_min, p->step, s->ny);
    s->nominal_index[2] = nearest_index(p->nominal[2], p->z_min, p->step, s->nz);
    w->s = s;
    w->nx_slices = s->nx; /* s is handed over before cleanup */
    return 0;
}

/* Stage 1a: IK over the grid, one task per x slice. -1: out of memory. */
static int grid_solve(ws_run_t *w, rsp_workspace_progress_fn progress, void *user)
{
    rsp_workspace_study_t *s = w->s;
    w->slices = calloc((size_t)s->nx, sizeof *w->slices);
    if (!w->slices)
        return -1;
    grid_ctx_t gc = {w->model, s, w->slices};
    if (pool_run(s->nx, w->threads, grid_slice, &gc, "grid", progress, user) != 0)
        return -1;
    w->n = 0;
    for (int ix = 0; ix < s->nx; ix++) {
        w->n += w->slices[ix].n;
        s->ik_calls += w->slices[ix].ik_calls;
    }
    return w->n >= UINT32_MAX ? -1 : 0;
}

/* Stage 1b: the slices merged into one node array in cell order, with the
 * cell index start and the union-find forest of single nodes. */
static int grid_merge(ws_run_t *w)
{
    const size_t n = w->n;
    w->nodes = malloc((n ? n : 1) * sizeof *w->nodes);
    w->start = calloc((size_t)(w->n3 * w->per_xyz + 1), sizeof *w->start);
    w->parent = malloc((n ? n : 1) * sizeof *w->parent);
    if (!w->nodes || !w->start || !w->parent)
        return -1;
    size_t m = 0;
    for (int ix = 0; ix < w->s->nx; ix++) {
        if (w->slices[ix].n)
            memcpy(w->nodes + m, w->slices[ix].v, w->slices[ix].n * sizeof *w->nodes);
        m += w->slices[ix].n;
        free(w->slices[ix].v);
        w->slices[ix].v = NULL;
    }
    /* Nodes are in cell order: start[c] .. start[c+1] are cell c's. */
    for (size_t i = 0; i < n; i++)
        w->start[w->nodes[i].cell + 1]++;
    for (long c = 0; c < w->n3 * w->per_xyz; c++)
        w->start[c + 1] += w->start[c];
    for (size_t i = 0; i < n; i++)
        w->parent[i] = (uint32_t)i;
    return 0;
}

/* Stage 2: connectivity; joins each node with its +1 neighbours (the -1
 * side is covered from the other node), then flattens the forest. */
static void grid_connect(ws_run_t *w)
{
    const rsp_workspace_study_t *s = w->s;
    const node_t *nodes = w->nodes;
    const uint32_t *start = w->start;
    uint32_t *parent = w->parent;
    const int np = s->params.n_pitch;
    const long per_xyz = w->per_xyz;
    const long stride[5] = {(long)s->ny * s->nz * per_xyz, (long)s->nz * per_xyz, per_xyz, np, 1};
    for (size_t i = 0; i < w->n; i++) {
        const long c = nodes[i].cell;
        const int ix = (int)(c / stride[0]), iy = (int)(c / stride[1] % s->ny),
                  iz = (int)(c / stride[2] % s->nz), k = (int)(c / np % s->nyaw), ip = (int)(c % np);
        long nb[5];
        int nn = 0;
        if (ix + 1 < s->nx)
            nb[nn++] = c + stride[0];
        if (iy + 1 < s->ny)
            nb[nn++] = c + stride[1];
        if (iz + 1 < s->nz)
            nb[nn++] = c + stride[2];
        if (k + 1 < s->nyaw)
            nb[nn++] = c + stride[3];
        else if (w->yaw_wrap)
            nb[nn++] = c - (long)k * stride[3];
        if (ip + 1 < np)
            nb[nn++] = c + 1;
        for (int m = 0; m < nn; m++)
            for (uint32_t j = start[nb[m]]; j < start[nb[m] + 1]; j++)
                if (nodes[j].family == nodes[i].family &&
                    close_joints(&nodes[i], &nodes[j], s->params.max_joint_jump))
                    uf_union(parent, (uint32_t)i, j);
    }
    for (size_t i = 0; i < w->n; i++)
        parent[i] = uf_find(parent, (uint32_t)i);
}

/* Stage 3: component sizes (distinct xyz and xyz+orientation cells),
 * indexed by root; nodes come in cell order, so a cell is new for a root
 * when it differs from the last one seen for that root. */
static int component_sizes(ws_run_t *w)
{
    rsp_workspace_study_t *s = w->s;
    const size_t n = w->n;
    w->last3 = malloc((n ? n : 1) * sizeof *w->last3);
    w->last4 = malloc((n ? n : 1) * sizeof *w->last4);
    w->cnt3 = calloc(n ? n : 1, sizeof *w->cnt3);
    w->cnt4 = calloc(n ? n : 1, sizeof *w->cnt4);
    if (!w->last3 || !w->last4 || !w->cnt3 || !w->cnt4)
        return -1;
    uint32_t *last3 = w->last3, *last4 = w->last4, *cnt3 = w->cnt3, *cnt4 = w->cnt4;
    for (size_t i = 0; i < n; i++)
        last3[i] = last4[i] = UINT32_MAX;
    long fam_last3[RSP_IK_NUM_FAMILIES];
    for (int f = 0; f < RSP_IK_NUM_FAMILIES; f++) {
        fam_last3[f] = -1;
        rsp_workspace_family_t *F = &s->fam[f];
        F->family = f + 1;
        F->seed_yaw = F->seed_pitch = NAN;
    }
    for (size_t i = 0; i < n; i++) {
        const uint32_t r = w->parent[i];
        const uint32_t c4 = w->nodes[i].cell, c3 = (uint32_t)(c4 / w->per_xyz);
        rsp_workspace_family_t *F = &s->fam[w->nodes[i].family - 1];
        F->valid_nodes++;
        if (fam_last3[w->nodes[i].family - 1] != c3) {
            fam_last3[w->nodes[i].family - 1] = c3;
            F->valid_cells3++;
        }
        if (r == i)
            F->n_components++;
        if (last4[r] != c4) {
            last4[r] = c4;
            cnt4[r]++;
        }
        if (last3[r] != c3) {
            last3[r] = c3;
            cnt3[r]++;
        }
    }
    return 0;
}

/* Stage 4a: the seed node of family f (-1: none): the fastest one at the
 * nominal cell, else the root of the largest component. */
static long family_seed(const ws_run_t *w, int f, long nom3)
{
    rsp_workspace_family_t *F = &w->s->fam[f];
    const node_t *nodes = w->nodes;
    long root = -1;
    double best = -1.0;
    for (uint32_t j = w->start[nom3 * w->per_xyz]; j < w->start[(nom3 + 1) * w->per_xyz]; j++) {
        if (nodes[j].family != f + 1)
            continue;
        const double v = node_speed(w->model, &nodes[j]);
        if (v > best) {
            best = v;
            root = j;
        }
    }
    if (root >= 0) {
        F->seed_rule = RSP_WS_SEED_NOMINAL;
    } else {
        for (size_t i = 0; i < w->n; i++) /* roots ascend with i: ties keep the first */
            if (nodes[i].family == f + 1 && w->parent[i] == i &&
                (root < 0 || w->cnt3[i] > w->cnt3[root] ||
                 (w->cnt3[i] == w->cnt3[root] && w->cnt4[i] > w->cnt4[root])))
                root = (long)i;
        F->seed_rule = root >= 0 ? RSP_WS_SEED_LARGEST : RSP_WS_SEED_NONE;
    }
    return root;
}

/* Stage 4b: size, volume, per-xyz cell map and footprint of family f's
 * component with root `root`. */
static void family_component(const ws_run_t *w, int f, long root)
{
    rsp_workspace_study_t *s = w->s;
    const rsp_workspace_params_t *p = &s->params;
    rsp_workspace_family_t *F = &s->fam[f];
    F->cells3 = w->cnt3[root];
    F->cells4 = w->cnt4[root];
    F->volume = F->cells3 * p->step * p->step * p->step;
    long prev4 = -1;
    for (size_t i = 0; i < w->n; i++) {
        if (w->parent[i] != root || (long)w->nodes[i].cell == prev4)
            continue;
        prev4 = w->nodes[i].cell;
        const long c3 = prev4 / w->per_xyz;
        const int ix = (int)(c3 / ((long)s->ny * s->nz)), iy = (int)(c3 / s->nz % s->ny),
                  iz = (int)(c3 % s->nz);
        s->component[f][ix + (long)s->nx * (iy + (long)s->ny * iz)]++;
    }
    long foot = 0;
    for (int iy = 0; iy < s->ny; iy++)
        for (int ix = 0; ix < s->nx; ix++)
            foot += s->component[f][ix + (long)s->nx * (iy + (long)s->ny * s->nominal_index[2])] > 0;
    F->footprint = foot * p->step * p->step;
}

/* Stage 4c: speeds at the nominal cell and along the swing line, of family
 * f's component with root `root` only. */
static void family_speeds(const ws_run_t *w, int f, long root, long nom3)
{
    const rsp_workspace_study_t *s = w->s;
    const rsp_workspace_params_t *p = &s->params;
    rsp_workspace_family_t *F = &w->s->fam[f];
    int line = 0, covered = 0;
    double sum = 0.0;
    for (int ix = 0; ix < s->nx; ix++) {
        const double x = rsp_workspace_x(s, ix);
        const int on_line = x >= p->swing_x_min - GRID_EPS && x <= p->swing_x_max + GRID_EPS;
        if (!on_line && ix != s->nominal_index[0])
            continue;
        const long c3 = ((long)ix * s->ny + s->nominal_index[1]) * s->nz + s->nominal_index[2];
        double b = 0.0;
        for (uint32_t j = w->start[c3 * w->per_xyz]; j < w->start[(c3 + 1) * w->per_xyz]; j++)
            if (w->parent[j] == root) {
                const double v = node_speed(w->model, &w->nodes[j]);
                if (v > b)
                    b = v;
            }
        if (c3 == nom3) {
            F->contains_nominal = s->component[f][s->nominal_index[0] +
                                                  (long)s->nx * (s->nominal_index[1] +
                                                                 (long)s->ny * s->nominal_index[2])] > 0;
            F->nominal_speed = b;
        }
        if (on_line) {
            line++;
            covered += b > 0.0;
            sum += b;
        }
    }
    F->swing_speed = line ? sum / line : 0.0;
    F->swing_coverage = line ? (double)covered / line : 0.0;
}

/* Stage 4: family f's seed, component and measures. -1: out of memory. */
static int family_measures(ws_run_t *w, int f, long nom3)
{
    rsp_workspace_study_t *s = w->s;
    rsp_workspace_family_t *F = &s->fam[f];
    long root = family_seed(w, f, nom3);
    for (size_t i = 0; i < w->n; i++)
        if (w->nodes[i].family == f + 1 && w->parent[i] == i && w->cnt3[i] > F->largest_cells3)
            F->largest_cells3 = w->cnt3[i];
    s->component[f] = calloc((size_t)w->n3, sizeof *s->component[f]);
    if (!s->component[f])
        return -1;
    if (root < 0)
        return 0;
    const long cell = w->nodes[root].cell;
    const int np = s->params.n_pitch;
    F->seed_yaw = rsp_workspace_yaw(s, (int)(cell / np % s->nyaw));
    F->seed_pitch = s->params.pitch[cell % np];
    root = w->parent[root];
    family_component(w, f, root);
    family_speeds(w, f, root, nom3);
    return 0;
}

/* Stage 5: ranking (insertion sort: 8 entries) and the paper's 3rd/8th. */
static void rank_families(rsp_workspace_study_t *s)
{
    for (int f = 0; f < RSP_IK_NUM_FAMILIES; f++) {
        int k = f;
        while (k > 0 && rank_before(&s->fam[f], &s->fam[s->ranking[k - 1] - 1])) {
            s->ranking[k] = s->ranking[k - 1];
            k--;
        }
        s->ranking[k] = f + 1;
    }
    const rsp_workspace_family_t *a = &s->fam[s->ranking[0] - 1], *b = &s->fam[s->ranking[1] - 1];
    if (faster_swing(a, b)) {
        s->paper_8th_family = a->family;
        s->paper_3rd_family = b->family;
    } else {
        s->paper_8th_family = b->family;
        s->paper_3rd_family = a->family;
    }
}

/* Stage 6: the y-z joint-speed map, its best sample and the rank of the
 * paper's. -1: out of memory. */
static int speed_map(ws_run_t *w, rsp_workspace_progress_fn progress, void *user)
{
    rsp_workspace_study_t *s = w->s;
    const rsp_workspace_params_t *p = &s->params;
    s->map_ny = grid_count(p->map_y_min, p->map_y_max, p->map_step);
    s->map_nz = grid_count(p->map_z_min, p->map_z_max, p->map_step);
    s->map_nx = grid_count(p->map_x_min, p->map_x_max, p->map_x_step);
    const size_t mn = (size_t)s->map_ny * s->map_nz;
    s->map = calloc(mn, sizeof *s->map);
    s->map_family = calloc(mn, sizeof *s->map_family);
    s->map_coverage = calloc(mn, sizeof *s->map_coverage);
    if (!s->map || !s->map_family || !s->map_coverage)
        return -1;
    map_ctx_t mc = {w->model, s};
    if (pool_run((int)mn, w->threads, map_task, &mc, "map", progress, user) != 0)
        return -1;
    s->map_best_value = -1.0;
    for (int iy = 0; iy < s->map_ny; iy++)
        for (int iz = 0; iz < s->map_nz; iz++)
            if (s->map[iy + s->map_ny * iz] > s->map_best_value) {
                s->map_best_value = s->map[iy + s->map_ny * iz];
                s->map_best_iy = iy;
                s->map_best_iz = iz;
            }
    s->map_best_y = rsp_workspace_map_y(s, s->map_best_iy);
    s->map_best_z = rsp_workspace_map_z(s, s->map_best_iz);
    const int py = nearest_index(-0.5, p->map_y_min, p->map_step, s->map_ny);
    const int pz = nearest_index(-0.6, p->map_z_min, p->map_step, s->map_nz);
    s->map_paper_value = s->map[py + s->map_ny * pz];
    s->map_paper_rank = 1;
    for (size_t m = 0; m < mn; m++)
        s->map_paper_rank += s->map[m] > s->map_paper_value;
    return 0;
}

/* Frees the run's scratch and, unless handed over, the study. Slice
 * buffers are freed (and NULLed) once merged, so this is safe on both
 * paths. */
static void ws_run_release(ws_run_t *w)
{
    if (w->slices)
        for (int ix = 0; ix < w->nx_slices; ix++)
            free(w->slices[ix].v);
    free(w->slices);
    free(w->nodes);
    free(w->start);
    free(w->parent);
    free(w->last3);
    free(w->last4);
    free(w->cnt3);
    free(w->cnt4);
    if (w->s)
        rsp_workspace_free(w->s);
}

int rsp_workspace_run(const rsp_model_t *model, const rsp_workspace_params_t *params,
                      rsp_workspace_progress_fn progress, void *user, rsp_workspace_study_t **out,
                      rsp_err_t *err)
{
    if (!out)
        return rsp_err_set(err, RSP_EINVAL, "workspace: NULL output");
    *out = NULL;
    if (!model || !params)
        return rsp_err_set(err, RSP_EINVAL, "workspace: NULL model or params");
    int rc = validate(params, err);
    if (rc)
        return rc;
    const double t0 = rsp_clock_s();
    ws_run_t w = {.model = model};
    rc = study_new(params, &w, err);
    if (rc)
        return rc;
    rsp_workspace_study_t *s = w.s;
    w.threads = thread_count(s->params.threads);
    if (grid_solve(&w, progress, user) != 0 || grid_merge(&w) != 0)
        goto fail;
    grid_connect(&w);
    if (component_sizes(&w) != 0)
        goto fail;
    const long nom3 = ((long)s->nominal_index[0] * s->ny + s->nominal_index[1]) * s->nz + s->nominal_index[2];
    for (int f = 0; f < RSP_IK_NUM_FAMILIES; f++)
        if (family_measures(&w, f, nom3) != 0)
            goto fail;
    rank_families(s);
    if (s->params.map_enabled && speed_map(&w, progress, user) != 0)
        goto fail;
    s->seconds = rsp_clock_s() - t0;
    *out = s;
    w.s = NULL; /* handed over */
    rc = 0;
    goto cleanup;

fail:
    rc = rsp_err_set(err, RSP_ENOMEM, "workspace: out of memory");
cleanup:
    ws_run_release(&w);
    return rc;
}
