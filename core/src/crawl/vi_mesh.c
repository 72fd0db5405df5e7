/* The value-iteration mesh: states with their IK, the action set and the
 * edge graph (rsp_value_iteration.h; Ha & Byl sec. II.C). */
#include "rsp/rsp_value_iteration.h"
#include "rsp/rsp_collision.h"
#include "rsp/rsp_ik.h"
#include "rsp/rsp_smoothness.h"

#include "rsp_math.h"
#include "vi_internal.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

void rsp_vi_params_default(rsp_vi_params_t *p)
{
    if (!p)
        return;
    memset(p, 0, sizeof *p);
    p->family = RSP_IK_PAPER_8TH_FAMILY;
    p->v_max = 1.0;
    p->coll_margin = 0.01;
    p->x = (rsp_vi_axis_t){-0.20, 0.04, 31};
    p->y = (rsp_vi_axis_t){-0.77, 0.04, 11};
    p->z = (rsp_vi_axis_t){0.0, 0.04, 4};
    rsp_vi_params_set_height(p, -0.70, 0.06);
    p->yaw_count = 24;
    p->n_radii = 3;
    p->radii[0] = 0.04;
    p->radii[1] = 0.08;
    p->radii[2] = 0.12;
    p->n_azimuth = 8;
    p->n_elevation = 3;
    p->elevations[0] = -M_PI / 4;
    p->elevations[1] = 0.0;
    p->elevations[2] = M_PI / 4;
    p->max_dyaw = 2;
    p->max_joint_ratio = 20.0;
    p->threads = 2;
}

void rsp_vi_params_set_height(rsp_vi_params_t *p, double ground_z, double step_height)
{
    if (!p)
        return;
    p->ground_z = ground_z;
    p->step_height = step_height;
    p->z.min = ground_z + step_height;
}

static int check_axis(const char *name, const rsp_vi_axis_t *a, rsp_err_t *err)
{
    if (!isfinite(a->min) || !(a->step > 0.0 && a->step <= 1.0) || a->count < 1 || a->count > 1000)
        return rsp_err_set(err, RSP_EINVAL, "vi: %s axis (min %g, step %g, count %d) invalid", name,
                           a->min, a->step, a->count);
    return RSP_OK;
}

static int check_params(const rsp_vi_params_t *p, rsp_err_t *err)
{
    if (p->family < 1 || p->family > RSP_IK_NUM_FAMILIES)
        return rsp_err_set(err, RSP_EINVAL, "vi: family %d outside 1..8", p->family);
    if (!(p->v_max > 0.0) || !isfinite(p->v_max))
        return rsp_err_set(err, RSP_EINVAL, "vi: v_max %g must be positive and finite", p->v_max);
    if (!(p->step_height > 0.0 && p->step_height <= 0.5) || !isfinite(p->ground_z))
        return rsp_err_set(err, RSP_EINVAL, "vi: step height %g or ground_z %g invalid", p->step_height,
                           p->ground_z);
    if (!(p->coll_margin >= 0.0 && p->coll_margin < 0.5))
        return rsp_err_set(err, RSP_EINVAL, "vi: coll_margin %g outside [0, 0.5)", p->coll_margin);
    int rc;
    if ((rc = check_axis("x", &p->x, err)) || (rc = check_axis("y", &p->y, err)) ||
        (rc = check_axis("z", &p->z, err)))
        return rc;
    if (fabs(p->z.min - (p->ground_z + p->step_height)) > 1e-9)
        return rsp_err_set(err, RSP_EINVAL,
                           "vi: z axis must start at ground_z + H = %.4f (starts at %.4f)",
                           p->ground_z + p->step_height, p->z.min);
    if (p->yaw_count < 1 || p->yaw_count > 720)
        return rsp_err_set(err, RSP_EINVAL, "vi: yaw_count %d outside 1..720", p->yaw_count);
    const double n = (double)p->x.count * p->y.count * p->z.count * p->yaw_count;
    if (n > 2e7)
        return rsp_err_set(err, RSP_EINVAL, "vi: %.0f states (at most 2e7)", n);
    if (p->n_radii < 1 || p->n_radii > RSP_VI_MAX_RADII || p->n_azimuth < 1 || p->n_azimuth > 64 ||
        p->n_elevation < 1 || p->n_elevation > RSP_VI_MAX_ELEVATIONS || p->max_dyaw < 0 ||
        p->max_dyaw > p->yaw_count)
        return rsp_err_set(err, RSP_EINVAL, "vi: action set sizes out of range");
    for (int i = 0; i < p->n_radii; i++)
        if (!(p->radii[i] > 0.0 && p->radii[i] <= 1.0))
            return rsp_err_set(err, RSP_EINVAL, "vi: radius %g outside (0, 1] m", p->radii[i]);
    for (int i = 0; i < p->n_elevation; i++)
        if (!(fabs(p->elevations[i]) <= 0.5 * M_PI))
            return rsp_err_set(err, RSP_EINVAL, "vi: elevation %g outside [-pi/2, pi/2]", p->elevations[i]);
    if (!(p->max_joint_ratio > 0.0) || !isfinite(p->max_joint_ratio))
        return rsp_err_set(err, RSP_EINVAL, "vi: max_joint_ratio %g must be positive", p->max_joint_ratio);
    if (p->threads < 1 || p->threads > 64)
        return rsp_err_set(err, RSP_EINVAL, "vi: threads %d outside 1..64", p->threads);
    return RSP_OK;
}

int rsp_vi_state_index(const rsp_vi_mesh_t *m, int ix, int iy, int iz, int iyaw)
{
    const rsp_vi_params_t *p = &m->p;
    if (ix < 0 || ix >= p->x.count || iy < 0 || iy >= p->y.count || iz < 0 || iz >= p->z.count)
        return -1;
    iyaw %= p->yaw_count;
    if (iyaw < 0)
        iyaw += p->yaw_count;
    return ((ix * p->y.count + iy) * p->z.count + iz) * p->yaw_count + iyaw;
}

static void state_ijk(const rsp_vi_mesh_t *m, int s, int c[4])
{
    const rsp_vi_params_t *p = &m->p;
    c[3] = s % p->yaw_count;
    s /= p->yaw_count;
    c[2] = s % p->z.count;
    s /= p->z.count;
    c[1] = s % p->y.count;
    c[0] = s / p->y.count;
}

void rsp_vi_state_coords(const rsp_vi_mesh_t *m, int s, double c[4]) { vi_coords(&m->p, s, c); }

int rsp_vi_nearest_state(const rsp_vi_mesh_t *m, double x, double y, double z, double yaw)
{
    if (!m || !isfinite(x) || !isfinite(y) || !isfinite(z) || !isfinite(yaw))
        return -1;
    const rsp_vi_params_t *p = &m->p;
    const double fx = (x - p->x.min) / p->x.step, fy = (y - p->y.min) / p->y.step,
                 fz = (z - p->z.min) / p->z.step;
    const int ix = (int)lround(fx), iy = (int)lround(fy), iz = (int)lround(fz);
    if (fabs(fx - ix) > 0.5 + 1e-9 || fabs(fy - iy) > 0.5 + 1e-9 || fabs(fz - iz) > 0.5 + 1e-9)
        return -1;
    const double dy = 2.0 * M_PI / p->yaw_count;
    const int k = (int)lround((wrap_pi(yaw) + M_PI) / dy);
    return rsp_vi_state_index(m, ix, iy, iz, k);
}

const rsp_vi_params_t *rsp_vi_mesh_params(const rsp_vi_mesh_t *m) { return m ? &m->p : NULL; }
int rsp_vi_state_count(const rsp_vi_mesh_t *m) { return m ? m->n : 0; }
uint64_t rsp_vi_edge_count(const rsp_vi_mesh_t *m) { return m ? m->off[m->n] : 0; }
int rsp_vi_valid_count(const rsp_vi_mesh_t *m) { return m ? m->n_valid : 0; }
int rsp_vi_action_count(const rsp_vi_mesh_t *m) { return m ? m->n_actions : 0; }
int rsp_vi_state_valid(const rsp_vi_mesh_t *m, int s) { return m && s >= 0 && s < m->n && m->valid[s]; }
const double *rsp_vi_state_joints(const rsp_vi_mesh_t *m, int s)
{
    return (m && s >= 0 && s < m->n) ? m->q[s] : NULL;
}
int rsp_vi_edges(const rsp_vi_mesh_t *m, int s, const int32_t **target, const float **cost)
{
    if (!m || s < 0 || s >= m->n)
        return 0;
    if (target)
        *target = m->tgt + m->off[s];
    if (cost)
        *cost = m->cost + m->off[s];
    return (int)(m->off[s + 1] - m->off[s]);
}

/* ---- building --------------------------------------------------------- */

typedef struct job {
    rsp_vi_mesh_t *m;
    const rsp_model_t *model;
    int tid, nth, stage; /* stage 0: IK, 1: count edges, 2: fill edges */
    int32_t *scratch_t;  /* n_actions targets */
    float *scratch_c;
    _Atomic uint64_t done;
} job_t;

static void solve_point(rsp_vi_mesh_t *m, const rsp_model_t *model, int s)
{
    double c[4];
    rsp_vi_state_coords(m, s, c);
    const rsp_foot_pose_t pose = {{c[0], c[1], c[2]}, c[3], 0.0, 0.0};
    rsp_ik_result_t r;
    m->valid[s] = 0;
    memset(m->q[s], 0, sizeof m->q[s]);
    if (rsp_ik_solve_raw(model, RSP_LIMB_FR, &pose, 0.0, &r))
        return;
    for (int i = 0; i < r.count; i++) {
        if (r.sol[i].family != m->p.family)
            continue;
        if (!rsp_within_limits(model, r.sol[i].q) ||
            !rsp_limb_collision_free(model, RSP_LIMB_FR, r.sol[i].q, m->p.coll_margin))
            continue;
        memcpy(m->q[s], r.sol[i].q, sizeof m->q[s]);
        m->valid[s] = 1;
        return; /* the first valid solution of the family (solver order is deterministic) */
    }
}

static double max_dq(const double a[7], const double b[7])
{
    double d = 0.0;
    for (int j = 0; j < 7; j++)
        d = fmax(d, fabs(a[j] - b[j]));
    return d;
}

/* A move between two VALID states is a jump when the joints change more
 * than max_joint_ratio per metre of EE step. */
static int is_jump(const rsp_vi_mesh_t *m, int a, int b)
{
    double ca[4], cb[4];
    rsp_vi_state_coords(m, a, ca);
    rsp_vi_state_coords(m, b, cb);
    const double dp = sqrt((cb[0] - ca[0]) * (cb[0] - ca[0]) + (cb[1] - ca[1]) * (cb[1] - ca[1]) +
                           (cb[2] - ca[2]) * (cb[2] - ca[2]));
    const double s = dp + RSP_SMOOTH_ROT_LENGTH * fabs(wrap_pi(cb[3] - ca[3]));
    return max_dq(m->q[a], m->q[b]) > m->p.max_joint_ratio * s;
}

static int cmp_edge(const void *a, const void *b)
{
    const int32_t x = *(const int32_t *)a, y = *(const int32_t *)b;
    return (x > y) - (x < y);
}

/* Edges of state s into (t, c); returns their count (merged, sorted by target). */
static int state_edges(const rsp_vi_mesh_t *m, int s, int32_t *t, float *c)
{
    if (!m->valid[s])
        return 0;
    int k0[4];
    state_ijk(m, s, k0);
    int n = 0;
    for (int a = 0; a < m->n_actions; a++) {
        const double *act = m->actions[a];
        const double ox = act[0] / m->p.x.step, oy = act[1] / m->p.y.step, oz = act[2] / m->p.z.step,
                     oyaw = act[3];
        const double span = fmax(fmax(fabs(ox), fabs(oy)), fmax(fabs(oz), fabs(oyaw)));
        const int J = span < 1.0 ? 1 : (int)ceil(span - 1e-9);
        int last = s, prev = s;
        for (int j = 1; j <= J; j++) {
            const double f = (double)j / J;
            const int q = rsp_vi_state_index(m, k0[0] + (int)lround(ox * f), k0[1] + (int)lround(oy * f),
                                             k0[2] + (int)lround(oz * f), k0[3] + (int)lround(oyaw * f));
            if (q < 0 || !m->valid[q])
                break;
            if (q == prev)
                continue;
            if (is_jump(m, prev, q))
                break;
            prev = last = q;
        }
        if (last == s || is_jump(m, s, last))
            continue;
        t[n] = last;
        n++;
    }
    qsort(t, (size_t)n, sizeof t[0], cmp_edge);
    int u = 0;
    for (int i = 0; i < n; i++)
        if (u == 0 || t[i] != t[u - 1])
            t[u++] = t[i];
    for (int i = 0; i < u; i++)
        c[i] = (float)(max_dq(m->q[s], m->q[t[i]]) / m->p.v_max);
    return u;
}

static void *worker(void *arg)
{
    job_t *J = arg;
    rsp_vi_mesh_t *m = J->m;
    for (int s = J->tid; s < m->n; s += J->nth) {
        if (J->stage == 0) {
            solve_point(m, J->model, s);
        } else if (J->stage == 1) {
            m->off[s + 1] = (uint64_t)state_edges(m, s, J->scratch_t, J->scratch_c);
        } else {
            const int k = state_edges(m, s, J->scratch_t, J->scratch_c);
            memcpy(m->tgt + m->off[s], J->scratch_t, sizeof(int32_t) * (size_t)k);
            memcpy(m->cost + m->off[s], J->scratch_c, sizeof(float) * (size_t)k);
        }
        atomic_fetch_add_explicit(&J->done, 1, memory_order_relaxed);
    }
    return NULL;
}

static int run_stage(rsp_vi_mesh_t *m, const rsp_model_t *model, int stage, rsp_err_t *err)
{
    static const char *names[3] = {"ik", "edges", "edges"};
    const int nth = m->p.threads;
    job_t jobs[64];
    pthread_t th[64];
    int started = 0, rc = RSP_OK;
    for (int t = 0; t < nth; t++) {
        jobs[t].m = m;
        jobs[t].model = model;
        jobs[t].tid = t;
        jobs[t].nth = nth;
        jobs[t].stage = stage;
        atomic_init(&jobs[t].done, 0);
        jobs[t].scratch_t = malloc(sizeof(int32_t) * (size_t)m->n_actions);
        jobs[t].scratch_c = malloc(sizeof(float) * (size_t)m->n_actions);
        if (!jobs[t].scratch_t || !jobs[t].scratch_c) {
            free(jobs[t].scratch_t);
            free(jobs[t].scratch_c);
            rc = rsp_err_set(err, RSP_ENOMEM, "vi: out of memory");
            break;
        }
        if (pthread_create(&th[t], NULL, worker, &jobs[t]) != 0) {
            free(jobs[t].scratch_t);
            free(jobs[t].scratch_c);
            rc = rsp_err_set(err, RSP_ENOMEM, "vi: cannot start a worker thread");
            break;
        }
        started++;
    }
    if (m->p.progress && started == nth && stage != 2) {
        for (;;) {
            uint64_t d = 0;
            for (int t = 0; t < nth; t++)
                d += atomic_load_explicit(&jobs[t].done, memory_order_relaxed);
            m->p.progress(m->p.progress_ctx, names[stage], d, (uint64_t)m->n);
            if (d >= (uint64_t)m->n)
                break;
            struct timespec ts = {0, 50 * 1000 * 1000};
            nanosleep(&ts, NULL);
        }
    }
    for (int t = 0; t < started; t++) {
        pthread_join(th[t], NULL);
        free(jobs[t].scratch_t);
        free(jobs[t].scratch_c);
    }
    return rc;
}

int rsp_vi_mesh_build(const rsp_model_t *model, const rsp_vi_params_t *params, rsp_vi_mesh_t **out,
                      rsp_err_t *err)
{
    if (!model || !params || !out)
        return rsp_err_set(err, RSP_EINVAL, "vi: NULL argument");
    *out = NULL;
    int rc = check_params(params, err);
    if (rc)
        return rc;
    rsp_vi_mesh_t *m = calloc(1, sizeof *m);
    if (!m)
        return rsp_err_set(err, RSP_ENOMEM, "vi: out of memory");
    m->p = *params;
    m->n = params->x.count * params->y.count * params->z.count * params->yaw_count;
    /* Action set: spheres x azimuths x elevations x yaw changes, plus pure turns. */
    const int per = params->n_radii * params->n_azimuth * params->n_elevation * (2 * params->max_dyaw + 1);
    m->actions = malloc(sizeof *m->actions * (size_t)(per + 2 * params->max_dyaw));
    m->q = malloc(sizeof *m->q * (size_t)m->n);
    m->valid = calloc((size_t)m->n, 1);
    m->off = calloc((size_t)m->n + 1, sizeof *m->off);
    if (!m->actions || !m->q || !m->valid || !m->off) {
        rsp_vi_mesh_destroy(m);
        return rsp_err_set(err, RSP_ENOMEM, "vi: out of memory for %d states", m->n);
    }
    int na = 0;
    for (int r = 0; r < params->n_radii; r++)
        for (int a = 0; a < params->n_azimuth; a++)
            for (int e = 0; e < params->n_elevation; e++)
                for (int k = -params->max_dyaw; k <= params->max_dyaw; k++) {
                    const double az = 2.0 * M_PI * a / params->n_azimuth, el = params->elevations[e];
                    const double R = params->radii[r];
                    m->actions[na][0] = R * cos(el) * cos(az);
                    m->actions[na][1] = R * cos(el) * sin(az);
                    m->actions[na][2] = R * sin(el);
                    m->actions[na][3] = k;
                    na++;
                }
    for (int k = -params->max_dyaw; k <= params->max_dyaw; k++)
        if (k != 0) {
            m->actions[na][0] = m->actions[na][1] = m->actions[na][2] = 0.0;
            m->actions[na][3] = k;
            na++;
        }
    m->n_actions = na;
    if ((rc = run_stage(m, model, 0, err)) || (rc = run_stage(m, model, 1, err))) {
        rsp_vi_mesh_destroy(m);
        return rc;
    }
    for (int s = 0; s < m->n; s++) {
        m->n_valid += m->valid[s];
        m->off[s + 1] += m->off[s];
    }
    const uint64_t ne = m->off[m->n];
    m->tgt = malloc(sizeof *m->tgt * (size_t)(ne ? ne : 1));
    m->cost = malloc(sizeof *m->cost * (size_t)(ne ? ne : 1));
    if (!m->tgt || !m->cost) {
        rsp_vi_mesh_destroy(m);
        return rsp_err_set(err, RSP_ENOMEM, "vi: out of memory for %llu edges", (unsigned long long)ne);
    }
    if ((rc = run_stage(m, model, 2, err))) {
        rsp_vi_mesh_destroy(m);
        return rc;
    }
    if (m->p.progress)
        m->p.progress(m->p.progress_ctx, "edges", (uint64_t)m->n, (uint64_t)m->n);
    *out = m;
    return RSP_OK;
}

void rsp_vi_mesh_destroy(rsp_vi_mesh_t *m)
{
    if (!m)
        return;
    free(m->actions);
    free(m->q);
    free(m->valid);
    free(m->off);
    free(m->tgt);
    free(m->cost);
    free(m);
}
