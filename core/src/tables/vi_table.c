/* Value-iteration value and policy tables (rsp_vi_table.h, tables/FORMAT.md). */
#include "rsp/rsp_vi_table.h"
#include "rsp/rsp_table_file.h"

#include "rsp_math.h"
#include "vi_internal.h"

/* The step lengths a VI table may hold, m: the crawl's range
 * (rsp_crawl_plan_build) and a grid fine enough for any table we build. */
#define RSP_VIT_LENGTH_MIN 0.01
#define RSP_VIT_LENGTH_MAX 2.0
#define RSP_VIT_LENGTH_STEP_MIN 1e-4

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct vit_policy {
    int32_t next;
    uint32_t flags;
} vit_policy_t;
_Static_assert(sizeof(vit_policy_t) == RSP_VI_POLICY_RECORD_SIZE, "policy record is 8 bytes");

struct rsp_vi_table {
    rsp_table_t *value, *policy;
    rsp_vi_params_t axes; /* x, y, z, yaw_count, family, H, ground_z, v_max */
    int n_len, slice;     /* step lengths, states per slice */
    double len_min, len_step;
    int start[RSP_CRAWL_VI_MAX_LENGTHS], goal[RSP_CRAWL_VI_MAX_LENGTHS];
    const double *val;
    const vit_policy_t *pol;
};

typedef struct named {
    const char *name;
    double value;
} named_t;

static int header_for(rsp_table_header_t *h, uint32_t kind, uint32_t rsize, const rsp_model_t *model,
                      const rsp_vi_mesh_t *m, const rsp_crawl_vi_params_t *P, rsp_err_t *err)
{
    uint8_t hash[32];
    rsp_model_hash(model, hash);
    rsp_table_header_init(h, kind, hash, rsize);
    const rsp_vi_params_t *p = &m->p;
    int rc;
    if ((rc = rsp_table_header_add_dim(h, "L", P->length_min, P->length_step, (uint32_t)P->length_count, 0, err)) ||
        (rc = rsp_table_header_add_dim(h, "x", p->x.min, p->x.step, (uint32_t)p->x.count, 0, err)) ||
        (rc = rsp_table_header_add_dim(h, "y", p->y.min, p->y.step, (uint32_t)p->y.count, 0, err)) ||
        (rc = rsp_table_header_add_dim(h, "z", p->z.min, p->z.step, (uint32_t)p->z.count, 0, err)) ||
        (rc = rsp_table_header_add_dim(h, "yaw", -M_PI, 2.0 * M_PI / p->yaw_count, (uint32_t)p->yaw_count, 1, err)))
        return rc;
    const named_t prm[] = {
        {"family", p->family},         {"step_height", p->step_height},
        {"ground_z", p->ground_z},     {"v_max", p->v_max},
        {"n_stance_y", P->n_stance_y}, {"stance_y0", P->stance_y[0]},
        {"stance_y1", P->n_stance_y > 1 ? P->stance_y[1] : 0.0},
        {"stance_y2", P->n_stance_y > 2 ? P->stance_y[2] : 0.0},
        {"stance_y3", P->n_stance_y > 3 ? P->stance_y[3] : 0.0},
        {"coll_margin", p->coll_margin},
        {"n_radii", p->n_radii},       {"radius0", p->radii[0]},
        {"radius1", p->n_radii > 1 ? p->radii[1] : 0.0},
        {"radius2", p->n_radii > 2 ? p->radii[2] : 0.0},
        {"radius3", p->n_radii > 3 ? p->radii[3] : 0.0},
        {"n_azimuth", p->n_azimuth},   {"n_elevation", p->n_elevation},
        {"elev0", p->elevations[0]},
        {"elev1", p->n_elevation > 1 ? p->elevations[1] : 0.0},
        {"elev2", p->n_elevation > 2 ? p->elevations[2] : 0.0},
        {"elev3", p->n_elevation > 3 ? p->elevations[3] : 0.0},
        {"elev4", p->n_elevation > 4 ? p->elevations[4] : 0.0},
        {"max_dyaw", p->max_dyaw},     {"max_joint_ratio", p->max_joint_ratio},
        {"candidates", P->candidates},
    };
    for (size_t i = 0; i < sizeof prm / sizeof prm[0]; i++)
        if ((rc = rsp_table_header_add_param(h, prm[i].name, prm[i].value, err)))
            return rc;
    return RSP_OK;
}

int rsp_vi_table_write(const rsp_model_t *model, const rsp_vi_mesh_t *m, const rsp_crawl_vi_params_t *P,
                       const rsp_crawl_vi_entry_t *entries, const char *prefix, rsp_err_t *err)
{
    if (!model || !m || !P || !entries || !prefix)
        return rsp_err_set(err, RSP_EINVAL, "vi table: NULL argument");
    if (P->length_count < 1 || P->length_count > RSP_CRAWL_VI_MAX_LENGTHS)
        return rsp_err_set(err, RSP_EINVAL, "vi table: %d lengths", P->length_count);
    const size_t ns = (size_t)m->n, total = ns * (size_t)P->length_count;
    double *val = malloc(sizeof *val * total);
    vit_policy_t *pol = malloc(sizeof *pol * total);
    rsp_vi_solution_t *sol = NULL;
    int rc = (val && pol) ? rsp_vi_solution_create(m, &sol, err) : rsp_err_set(err, RSP_ENOMEM, "vi table: out of memory");
    for (int k = 0; k < P->length_count && !rc; k++) {
        double *v = val + (size_t)k * ns;
        vit_policy_t *q = pol + (size_t)k * ns;
        const rsp_crawl_vi_entry_t *e = &entries[k];
        if (e->found) {
            rc = rsp_vi_solve(m, e->goal, P->max_iterations, sol, err);
            if (rc)
                break;
        }
        for (size_t s = 0; s < ns; s++) {
            v[s] = e->found ? sol->value[s] : INFINITY;
            q[s].next = e->found ? sol->policy[s] : -1;
            q[s].flags = m->valid[s] ? RSP_VIT_VALID : 0u;
        }
        if (e->found) {
            q[e->start].flags |= RSP_VIT_START;
            q[e->goal].flags |= RSP_VIT_GOAL;
        }
    }
    char path[4096];
    rsp_table_header_t h;
    if (!rc && !(rc = header_for(&h, RSP_TABLE_KIND_VI_VALUE, 8u, model, m, P, err))) {
        snprintf(path, sizeof path, "%s.value.rspt", prefix);
        rc = rsp_table_write(path, &h, val, sizeof *val * total, err);
    }
    if (!rc && !(rc = header_for(&h, RSP_TABLE_KIND_VI_POLICY, RSP_VI_POLICY_RECORD_SIZE, model, m, P, err))) {
        snprintf(path, sizeof path, "%s.policy.rspt", prefix);
        rc = rsp_table_write(path, &h, pol, sizeof *pol * total, err);
    }
    rsp_vi_solution_destroy(sol);
    free(val);
    free(pol);
    return rc;
}

/* ---- reading ----------------------------------------------------------- */

static int get(const rsp_table_t *t, const char *path, const char *name, double *v, rsp_err_t *err)
{
    if (rsp_table_param(t, name, v) || !isfinite(*v))
        return rsp_err_set(err, RSP_EFORMAT, "%s: VI table: header parameter '%s' missing or not finite",
                           path, name);
    return RSP_OK;
}

static int is_int(double v, double lo, double hi) { return v == floor(v) && v >= lo && v <= hi; }

/* The two headers must describe the same grid (L, x, y, z, periodic yaw
 * over [-pi, pi)) with the same parameters and the expected records. */
static int vit_check_headers(const rsp_table_header_t *hv, const rsp_table_header_t *hp, const char *vpath,
                             const char *ppath, rsp_err_t *err)
{
    static const char *names[5] = {"L", "x", "y", "z", "yaw"};
    if (hv->ndim != 5 || hp->ndim != 5 || hv->record_size != 8 || hp->record_size != RSP_VI_POLICY_RECORD_SIZE)
        return rsp_err_set(err, RSP_EFORMAT, "%s / %s: VI tables need 5 dimensions and 8-byte records", vpath,
                           ppath);
    for (int d = 0; d < 5; d++)
        if (strcmp(hv->dims[d].name, names[d]) || memcmp(&hv->dims[d], &hp->dims[d], sizeof hv->dims[d]))
            return rsp_err_set(err, RSP_EFORMAT, "%s / %s: dimension %d must be '%s' and equal in both files",
                               vpath, ppath, d, names[d]);
    if (hv->nparams != hp->nparams || memcmp(hv->params, hp->params, sizeof hv->params) ||
        memcmp(hv->param_names, hp->param_names, sizeof hv->param_names))
        return rsp_err_set(err, RSP_EFORMAT, "%s / %s: the two files were not written together (parameters differ)",
                           vpath, ppath);
    const rsp_table_dim_t *D = hv->dims;
    if (D[0].count > RSP_CRAWL_VI_MAX_LENGTHS || !D[4].periodic || fabs(D[4].min + M_PI) > 1e-12 ||
        fabs(D[4].step * D[4].count - 2.0 * M_PI) > 1e-9)
        return rsp_err_set(err, RSP_EFORMAT, "%s: VI table: at most %d lengths and a periodic yaw over [-pi, pi)",
                           vpath, RSP_CRAWL_VI_MAX_LENGTHS);
    return RSP_OK;
}

/* The mesh parameters and axes (dimensions D) into T, checked. */
static int vit_read_axes(rsp_vi_table_t *T, const rsp_table_dim_t *D, const char *vpath, rsp_err_t *err)
{
    double fam, H, gz, vmax;
    int rc;
    if ((rc = get(T->value, vpath, "family", &fam, err)) || (rc = get(T->value, vpath, "step_height", &H, err)) ||
        (rc = get(T->value, vpath, "ground_z", &gz, err)) || (rc = get(T->value, vpath, "v_max", &vmax, err)))
        return rc;
    /* step lengths the crawl can take (rsp_crawl_plan_build: (0.01, 2) m),
     * each its own: a request's length must find its own slice */
    const double L_last = D[0].min + (D[0].count - 1.0) * D[0].step;
    if (!(D[0].min >= RSP_VIT_LENGTH_MIN) || !(L_last <= RSP_VIT_LENGTH_MAX) ||
        (D[0].count > 1 && !(D[0].step >= RSP_VIT_LENGTH_STEP_MIN)))
        return rsp_err_set(err, RSP_EFORMAT,
                           "%s: VI table: step lengths %g + k %g m (%u of them) outside [%g, %g] m or closer than %g m",
                           vpath, D[0].min, D[0].step, (unsigned)D[0].count, RSP_VIT_LENGTH_MIN, RSP_VIT_LENGTH_MAX,
                           RSP_VIT_LENGTH_STEP_MIN);
    if (!is_int(fam, 1, 8) || !(H > 0.0 && H <= 0.5) || !(vmax > 0.0) || fabs(D[3].min - (gz + H)) > 1e-9)
        return rsp_err_set(err, RSP_EFORMAT,
                           "%s: VI table: family %g, step height %g, v_max %g or z axis (%g vs ground_z + H = %g) invalid",
                           vpath, fam, H, vmax, D[3].min, gz + H);
    T->axes.family = (int)fam;
    T->axes.step_height = H;
    T->axes.ground_z = gz;
    T->axes.v_max = vmax;
    T->axes.x = (rsp_vi_axis_t){D[1].min, D[1].step, (int)D[1].count};
    T->axes.y = (rsp_vi_axis_t){D[2].min, D[2].step, (int)D[2].count};
    T->axes.z = (rsp_vi_axis_t){D[3].min, D[3].step, (int)D[3].count};
    T->axes.yaw_count = (int)D[4].count;
    T->n_len = (int)D[0].count;
    T->len_min = D[0].min;
    T->len_step = D[0].step;
    T->slice = (int)(D[1].count * D[2].count * D[3].count * D[4].count);
    return RSP_OK;
}

/* Length slice k's records: known flags, next states in range and never the
 * state itself, values not NaN, at most one start and one goal (both VALID,
 * both or neither, not the same state), into T->start[k] and T->goal[k]. */
static int vit_check_records(rsp_vi_table_t *T, int k, const char *ppath, rsp_err_t *err)
{
    const double *v = T->val + (size_t)k * T->slice;
    const vit_policy_t *q = T->pol + (size_t)k * T->slice;
    T->start[k] = T->goal[k] = -1;
    for (int s = 0; s < T->slice; s++) {
        if (q[s].next < -1 || q[s].next >= T->slice)
            return rsp_err_set(err, RSP_EFORMAT,
                               "%s: VI table: record %d of length slice %d: next state %d outside 0..%d (or -1)",
                               ppath, s, k, (int)q[s].next, T->slice - 1);
        if (q[s].next == s)
            return rsp_err_set(err, RSP_EFORMAT,
                               "%s: VI table: record %d of length slice %d: the policy loops on itself", ppath, s, k);
        if (q[s].flags & ~7u || isnan(v[s]) ||
            (q[s].flags & (RSP_VIT_START | RSP_VIT_GOAL) && !(q[s].flags & RSP_VIT_VALID)))
            return rsp_err_set(err, RSP_EFORMAT, "%s: VI table: bad record %d of length slice %d", ppath, s, k);
        if (q[s].flags & RSP_VIT_START) {
            if (T->start[k] >= 0)
                return rsp_err_set(err, RSP_EFORMAT, "%s: VI table: two starts in length slice %d", ppath, k);
            T->start[k] = s;
        }
        if (q[s].flags & RSP_VIT_GOAL) {
            if (T->goal[k] >= 0)
                return rsp_err_set(err, RSP_EFORMAT, "%s: VI table: two goals in length slice %d", ppath, k);
            T->goal[k] = s;
        }
    }
    if ((T->start[k] >= 0) != (T->goal[k] >= 0))
        return rsp_err_set(err, RSP_EFORMAT, "%s: VI table: length slice %d has a start without a goal or back",
                           ppath, k);
    if (T->start[k] >= 0 && T->start[k] == T->goal[k])
        return rsp_err_set(err, RSP_EFORMAT, "%s: VI table: length slice %d starts at its goal", ppath, k);
    return RSP_OK;
}

/* The policy of length slice k (with a start) must descend in value from
 * the start to the goal, whose value is 0: a loop (values cannot descend
 * around it) or a walk longer than the slice's states is refused; the start
 * value is finite and both ends are on the standoff plane. */
static int vit_check_descent(const rsp_vi_table_t *T, int k, const char *vpath, const char *ppath, rsp_err_t *err)
{
    const double *v = T->val + (size_t)k * T->slice;
    const vit_policy_t *q = T->pol + (size_t)k * T->slice;
    int s = T->start[k], steps = 0;
    while (s != T->goal[k]) {
        const int nx = q[s].next;
        if (nx < 0 || !(v[nx] < v[s]) || !(q[nx].flags & RSP_VIT_VALID) || ++steps > T->slice)
            return rsp_err_set(err, RSP_EFORMAT,
                               "%s: VI table: the policy of length slice %d does not descend from the start to the goal",
                               ppath, k);
        s = nx;
    }
    if (!(v[T->goal[k]] == 0.0))
        return rsp_err_set(err, RSP_EFORMAT, "%s: VI table: goal value of length slice %d is not 0", vpath, k);
    if (!isfinite(v[T->start[k]]))
        return rsp_err_set(err, RSP_EFORMAT, "%s: VI table: start value of length slice %d is not finite", vpath, k);
    /* the swing lifts from and lands on the standoff plane (z index 0) */
    double a[4], b[4];
    vi_coords(&T->axes, T->start[k], a);
    vi_coords(&T->axes, T->goal[k], b);
    if (fabs(a[2] - T->axes.z.min) > 1e-9 || fabs(b[2] - T->axes.z.min) > 1e-9)
        return rsp_err_set(err, RSP_EFORMAT, "%s: VI table: the start or goal of length slice %d is off the standoff "
                           "plane z = %g m", ppath, k, T->axes.z.min);
    return RSP_OK;
}

int rsp_vi_table_open(const rsp_model_t *model, const char *vpath, const char *ppath, rsp_vi_table_t **out,
                      rsp_err_t *err)
{
    if (!model || !vpath || !ppath || !out)
        return rsp_err_set(err, RSP_EINVAL, "vi table: NULL argument");
    *out = NULL;
    uint8_t hash[32];
    rsp_model_hash(model, hash);
    rsp_vi_table_t *T = calloc(1, sizeof *T);
    if (!T)
        return rsp_err_set(err, RSP_ENOMEM, "vi table: out of memory");
    int rc = rsp_table_open(vpath, RSP_TABLE_KIND_VI_VALUE, hash, &T->value, err);
    if (!rc)
        rc = rsp_table_open(ppath, RSP_TABLE_KIND_VI_POLICY, hash, &T->policy, err);
    if (rc)
        goto fail;
    const rsp_table_header_t *hv = rsp_table_header(T->value), *hp = rsp_table_header(T->policy);
    if ((rc = vit_check_headers(hv, hp, vpath, ppath, err)) || (rc = vit_read_axes(T, hv->dims, vpath, err)))
        goto fail;
    T->val = rsp_table_payload(T->value);
    T->pol = rsp_table_payload(T->policy);
    for (int k = 0; k < T->n_len; k++) {
        if ((rc = vit_check_records(T, k, ppath, err)))
            goto fail;
        if (T->start[k] >= 0 && (rc = vit_check_descent(T, k, vpath, ppath, err)))
            goto fail;
    }
    *out = T;
    return RSP_OK;
fail:
    rsp_vi_table_close(T);
    return rc;
}

void rsp_vi_table_close(rsp_vi_table_t *T)
{
    if (!T)
        return;
    rsp_table_close(T->value);
    rsp_table_close(T->policy);
    free(T);
}

int rsp_vi_table_family(const rsp_vi_table_t *t) { return t ? t->axes.family : 0; }
double rsp_vi_table_step_height(const rsp_vi_table_t *t) { return t ? t->axes.step_height : NAN; }
double rsp_vi_table_ground_z(const rsp_vi_table_t *t) { return t ? t->axes.ground_z : NAN; }
double rsp_vi_table_v_max(const rsp_vi_table_t *t) { return t ? t->axes.v_max : NAN; }
int rsp_vi_table_length_count(const rsp_vi_table_t *t) { return t ? t->n_len : 0; }
double rsp_vi_table_length(const rsp_vi_table_t *t, int k)
{
    return (t && k >= 0 && k < t->n_len) ? t->len_min + k * t->len_step : NAN;
}
const struct rsp_table *rsp_vi_table_value_container(const rsp_vi_table_t *t) { return t ? t->value : NULL; }
const struct rsp_table *rsp_vi_table_policy_container(const rsp_vi_table_t *t) { return t ? t->policy : NULL; }
int rsp_vi_table_has_path(const rsp_vi_table_t *t, int k) { return t && k >= 0 && k < t->n_len && t->start[k] >= 0; }

int rsp_vi_table_find_length(const rsp_vi_table_t *t, double length)
{
    if (!t || !isfinite(length))
        return -1;
    const double f = (length - t->len_min) / t->len_step;
    const int k = (int)lround(f);
    return (k >= 0 && k < t->n_len && fabs(f - k) <= 0.5) ? k : -1;
}

int rsp_vi_table_swing(const rsp_vi_table_t *t, int k, double v_max, rsp_swing_path_t *path, double *value)
{
    if (!t || !path || k < 0 || k >= t->n_len || !(v_max > 0.0) || !isfinite(v_max))
        return RSP_EINVAL;
    if (t->start[k] < 0)
        return RSP_EUNREACHABLE;
    const vit_policy_t *q = t->pol + (size_t)k * t->slice;
    /* Walk twice (count, then pick the thinned states) so nothing is allocated.
     * The open-time check (vit_check_descent) makes the walk end at the goal;
     * the bound keeps it finite whatever the records say: a path visits each
     * state at most once, so more than `slice` steps is a loop. */
    int n = 1;
    for (int s = t->start[k]; s != t->goal[k]; s = q[s].next) {
        if (n > t->slice || q[s].next < 0 || q[s].next >= t->slice)
            return RSP_EFORMAT;
        n++;
    }
    const int m = n <= RSP_SWING_MAX_WAYPOINTS ? n : RSP_SWING_MAX_WAYPOINTS;
    int32_t pick[RSP_SWING_MAX_WAYPOINTS];
    int i = 0, idx = 0;
    for (int s = t->start[k];; s = q[s].next, idx++) {
        while (i < m && (int)lround((double)i * (n - 1) / (m - 1)) == idx)
            pick[i++] = s;
        if (s == t->goal[k])
            break;
    }
    const int rc = vi_states_to_swing(&t->axes, pick, m, t->slice, path);
    if (rc)
        return rc;
    if (value)
        *value = t->val[(size_t)k * t->slice + t->start[k]] * t->axes.v_max / v_max;
    return RSP_OK;
}
