/* The table of fastest two-at-a-time shapes (rsp_zmp_shape_table.h,
 * tables/FORMAT.md kind 4): the compass search of rsp_zmp_optimal.h over a
 * grid of limits. */
#include "rsp/rsp_zmp_shape_table.h"
#include "rsp/rsp_table_file.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* One grid point's record: eight f64 (tables/FORMAT.md). */
enum { R_FOUND, R_L, R_TS, R_K, R_F, R_SPEED, R_CYCLE, R_USE, R_N };
_Static_assert(R_N * 8 == RSP_ZMP_SHAPE_RECORD_SIZE, "shape record is 64 bytes");

struct rsp_zmp_shape_table {
    rsp_zmp_shape_grid_t g;
    int family;
    double step_height, swing_overlap, dt;
    double (*rec)[R_N]; /* copied out of the file at open */
    uint8_t sha[32];    /* payload SHA-256 of the file as validated */
};

void rsp_zmp_shape_grid_default(rsp_zmp_shape_grid_t *g)
{
    if (!g)
        return;
    g->vmax_min = 0.5;
    g->vmax_step = 0.25;
    g->vmax_count = 19;
    g->amax_min = 10.0;
    g->amax_step = 10.0;
    g->amax_count = 4;
}

static int grid_check(const rsp_zmp_shape_grid_t *g, rsp_err_t *err)
{
    if (!(g->vmax_min > 0.0 && g->vmax_step > 0.0 && g->amax_min >= RSP_AMAX_MIN && g->amax_step > 0.0) ||
        !isfinite(g->vmax_min + g->vmax_step + g->amax_min + g->amax_step) || g->vmax_count < 1 ||
        g->amax_count < 1 || g->vmax_count > RSP_ZMP_SHAPE_MAX_RECORDS ||
        g->amax_count > RSP_ZMP_SHAPE_MAX_RECORDS / g->vmax_count ||
        g->vmax_min + g->vmax_step * (g->vmax_count - 1) > 100.0 ||
        g->amax_min + g->amax_step * (g->amax_count - 1) > RSP_AMAX_MAX)
        return rsp_err_set(err, RSP_EINVAL,
                           "zmp shape table: grid v_max %g + %g x %d, a_max %g + %g x %d out of range (positive steps, "
                           "a_max in [%g, %g], v_max up to 100 rad/s, at most %d points)",
                           g->vmax_min, g->vmax_step, g->vmax_count, g->amax_min, g->amax_step, g->amax_count,
                           RSP_AMAX_MIN, RSP_AMAX_MAX, RSP_ZMP_SHAPE_MAX_RECORDS);
    return RSP_OK;
}

/* The first 48 bits of the IK table's payload hash, exact in an f64. */
static double ik_tag(const rsp_ik_table_t *ik)
{
    const uint8_t *h = rsp_table_header(rsp_ik_table_container(ik))->payload_sha256;
    double v = 0.0;
    for (int i = 0; i < 6; i++)
        v = v * 256.0 + h[i];
    return v;
}

int rsp_zmp_shape_table_write(const rsp_model_t *model, const rsp_ik_table_t *ik, const rsp_zmp_gait_params_t *base,
                              const rsp_zmp_shape_grid_t *g, const char *path, rsp_zmp_shape_progress_fn progress,
                              void *progress_ctx, rsp_err_t *err)
{
    if (!model || !ik || !base || !g || !path)
        return rsp_err_set(err, RSP_EINVAL, "zmp shape table: NULL argument");
    int rc = grid_check(g, err);
    if (rc)
        return rc;
    rsp_zmp_optimal_params_t o0;
    rsp_zmp_optimal_params_default(&o0);
    /* A candidate plan holds the search's cycles of the longest nominal
     * timing. */
    const double longest = 2.0 * o0.hi[RSP_ZMP_SHAPE_TS] * (1.0 + o0.hi[RSP_ZMP_SHAPE_K]);
    const double cap = (base->t_start + o0.cycles * longest + base->t_stop) / base->preview.dt + 8.0;
    if (!(cap > 0.0 && cap < 1e7))
        return rsp_err_set(err, RSP_EINVAL, "zmp shape table: start, stop or preview step out of range");
    rsp_zmp_plan_t *scratch = NULL;
    if ((rc = rsp_zmp_plan_create(model, ik, (int)cap, &scratch, err)))
        return rc;
    const int n = g->vmax_count * g->amax_count;
    double(*rec)[R_N] = calloc((size_t)n, sizeof *rec);
    if (!rec) {
        rsp_zmp_plan_destroy(scratch);
        return rsp_err_set(err, RSP_ENOMEM, "zmp shape table: out of memory");
    }
    /* Rows of one a_max, v_max up: record (v, a) at v * amax_count + a
     * (v_max the first dimension, a_max the last). */
    for (int a = 0; a < g->amax_count && !rc; a++) {
        const double *warm = NULL;
        for (int v = 0; v < g->vmax_count && !rc; v++) {
            rsp_zmp_gait_params_t P = *base;
            P.legs.v_max = g->vmax_min + v * g->vmax_step;
            P.legs.a_max = g->amax_min + a * g->amax_step;
            rsp_zmp_optimal_params_t o = o0;
            if (warm) {
                memcpy(o.start, warm, sizeof o.start);
                o.max_evals = RSP_ZMP_SHAPE_WARM_EVALS;
            }
            rsp_zmp_optimal_result_t res;
            rc = rsp_zmp_optimal_search(scratch, &P, &o, &res, err);
            if (rc)
                break;
            double *r = rec[v * g->amax_count + a];
            r[R_FOUND] = res.found ? 1.0 : 0.0;
            if (res.found) {
                memcpy(&r[R_L], res.shape, sizeof res.shape);
                r[R_SPEED] = res.speed_mps;
                r[R_CYCLE] = res.cycle;
                r[R_USE] = res.limit_use;
                warm = &r[R_L];
            }
            if (progress)
                progress(progress_ctx, a * g->vmax_count + v + 1, n);
        }
    }
    if (!rc) {
        rsp_table_header_t h;
        uint8_t hash[32];
        rsp_model_hash(model, hash);
        rsp_table_header_init(&h, RSP_TABLE_KIND_ZMP_SHAPES, hash, RSP_ZMP_SHAPE_RECORD_SIZE);
        if (!(rc = rsp_table_header_add_dim(&h, "v_max", g->vmax_min, g->vmax_step, (uint32_t)g->vmax_count, 0, err)) &&
            !(rc = rsp_table_header_add_dim(&h, "a_max", g->amax_min, g->amax_step, (uint32_t)g->amax_count, 0, err)) &&
            !(rc = rsp_table_header_add_param(&h, "family", rsp_ik_table_family(ik), err)) &&
            !(rc = rsp_table_header_add_param(&h, "ik_sha48", ik_tag(ik), err)) &&
            !(rc = rsp_table_header_add_param(&h, "step_height", base->legs.step_height, err)) &&
            !(rc = rsp_table_header_add_param(&h, "swing_overlap", o0.swing_overlap, err)) &&
            !(rc = rsp_table_header_add_param(&h, "preview_dt", base->preview.dt, err)) &&
            !(rc = rsp_table_header_add_param(&h, "cycles", o0.cycles, err)) &&
            !(rc = rsp_table_header_add_param(&h, "max_evals", o0.max_evals, err)) &&
            !(rc = rsp_table_header_add_param(&h, "warm_evals", RSP_ZMP_SHAPE_WARM_EVALS, err)))
            rc = rsp_table_write(path, &h, rec, sizeof *rec * (size_t)n, err);
    }
    free(rec);
    rsp_zmp_plan_destroy(scratch);
    return rc;
}

static int get(const rsp_table_t *t, const char *path, const char *name, double *v, rsp_err_t *err)
{
    if (rsp_table_param(t, name, v) || !isfinite(*v))
        return rsp_err_set(err, RSP_EFORMAT, "%s: zmp shape table: header parameter '%s' missing or not finite", path,
                           name);
    return RSP_OK;
}

int rsp_zmp_shape_table_open(const rsp_model_t *model, const rsp_ik_table_t *ik, const char *path,
                             rsp_zmp_shape_table_t **out, rsp_err_t *err)
{
    if (!model || !ik || !path || !out)
        return rsp_err_set(err, RSP_EINVAL, "zmp shape table: NULL argument");
    *out = NULL;
    uint8_t hash[32];
    rsp_model_hash(model, hash);
    rsp_table_t *f = NULL;
    int rc = rsp_table_open(path, RSP_TABLE_KIND_ZMP_SHAPES, hash, &f, err);
    if (rc)
        return rc;
    rsp_zmp_shape_table_t *t = calloc(1, sizeof *t);
    const rsp_table_header_t *h = rsp_table_header(f);
    double fam = 0, tag = 0;
    if (!t) {
        rc = rsp_err_set(err, RSP_ENOMEM, "zmp shape table: out of memory");
        goto out;
    }
    if (h->ndim != 2 || h->record_size != RSP_ZMP_SHAPE_RECORD_SIZE || strcmp(h->dims[0].name, "v_max") ||
        strcmp(h->dims[1].name, "a_max") || h->dims[0].periodic || h->dims[1].periodic) {
        rc = rsp_err_set(err, RSP_EFORMAT, "%s: zmp shape table: needs dimensions v_max, a_max and %u-byte records",
                         path, RSP_ZMP_SHAPE_RECORD_SIZE);
        goto out;
    }
    t->g = (rsp_zmp_shape_grid_t){h->dims[0].min, h->dims[0].step, (int)h->dims[0].count,
                                  h->dims[1].min, h->dims[1].step, (int)h->dims[1].count};
    if (h->dims[0].count > RSP_ZMP_SHAPE_MAX_RECORDS || h->dims[1].count > RSP_ZMP_SHAPE_MAX_RECORDS ||
        grid_check(&t->g, err)) {
        rc = rsp_err_set(err, RSP_EFORMAT, "%s: zmp shape table: grid out of range", path);
        goto out;
    }
    if ((rc = get(f, path, "family", &fam, err)) || (rc = get(f, path, "ik_sha48", &tag, err)) ||
        (rc = get(f, path, "step_height", &t->step_height, err)) ||
        (rc = get(f, path, "swing_overlap", &t->swing_overlap, err)) || (rc = get(f, path, "preview_dt", &t->dt, err)))
        goto out;
    if (fam != rsp_ik_table_family(ik) || tag != ik_tag(ik)) {
        rc = rsp_err_set(err, RSP_EFORMAT, "%s: zmp shape table was built with another IK table (family %g)", path,
                         fam);
        goto out;
    }
    if (!(t->step_height > 0.0 && t->step_height < 0.5 && t->dt > 0.0 && t->dt < 1.0 && t->swing_overlap >= 0.0 &&
          t->swing_overlap <= 1.0)) {
        rc = rsp_err_set(err, RSP_EFORMAT, "%s: zmp shape table: step height, preview step or overlap out of range",
                         path);
        goto out;
    }
    const size_t n = (size_t)t->g.vmax_count * (size_t)t->g.amax_count;
    t->rec = malloc(sizeof *t->rec * n);
    if (!t->rec) {
        rc = rsp_err_set(err, RSP_ENOMEM, "zmp shape table: out of memory");
        goto out;
    }
    memcpy(t->rec, rsp_table_payload(f), sizeof *t->rec * n);
    rsp_zmp_optimal_params_t o;
    rsp_zmp_optimal_params_default(&o);
    for (size_t i = 0; i < n; i++) {
        const double *r = t->rec[i];
        int ok = r[R_FOUND] == 0.0 || r[R_FOUND] == 1.0;
        for (int k = 0; k < RSP_ZMP_SHAPES && ok && r[R_FOUND] == 1.0; k++)
            ok = r[R_L + k] >= o.lo[k] && r[R_L + k] <= o.hi[k];
        if (ok && r[R_FOUND] == 1.0)
            ok = r[R_SPEED] > 0.0 && r[R_SPEED] < 10.0 && r[R_CYCLE] > 0.0 && r[R_CYCLE] < 100.0 &&
                 r[R_USE] >= 0.0 && r[R_USE] <= 1.0;
        if (!ok) {
            rc = rsp_err_set(err, RSP_EFORMAT, "%s: zmp shape table: record %zu is not a shape within the search's "
                                               "bounds",
                             path, i);
            goto out;
        }
    }
out:
    if (!rc)
        memcpy(t->sha, rsp_table_header(f)->payload_sha256, sizeof t->sha);
    rsp_table_close(f);
    if (rc) {
        rsp_zmp_shape_table_close(t);
        return rc;
    }
    t->family = (int)fam;
    *out = t;
    return RSP_OK;
}

void rsp_zmp_shape_table_close(rsp_zmp_shape_table_t *t)
{
    if (!t)
        return;
    free(t->rec);
    free(t);
}

int rsp_zmp_shape_table_lookup(const rsp_zmp_shape_table_t *t, const rsp_zmp_gait_params_t *P,
                               rsp_zmp_optimal_result_t *res, double *gv, double *ga, rsp_err_t *err)
{
    if (!t || !P || !res)
        return rsp_err_set(err, RSP_EINVAL, "zmp shape table: NULL argument");
    memset(res, 0, sizeof *res);
    const double v = P->legs.v_max, a = P->legs.a_max;
    if (!(v > 0.0) || !isfinite(v) || !(a > 0.0))
        return rsp_err_set(err, RSP_EINVAL, "zmp shape table: v_max %g or a_max %g", v, a);
    rsp_zmp_optimal_params_t o;
    rsp_zmp_optimal_params_default(&o);
    if (fabs(P->legs.step_height - t->step_height) > 5e-4 || P->preview.dt != t->dt ||
        o.swing_overlap != t->swing_overlap)
        return rsp_err_set(err, RSP_ERANGE,
                           "zmp shape table: made for step height %.3f m, preview step %g s, overlap %g (asked %.3f m, "
                           "%g s, %g)",
                           t->step_height, t->dt, t->swing_overlap, P->legs.step_height, P->preview.dt,
                           o.swing_overlap);
    /* The grid point at or below (v, a); 1e-9 absorbs a request written
     * as the grid value. */
    const double fv = floor((v - t->g.vmax_min) / t->g.vmax_step + 1e-9);
    const double fa = isinf(a) ? t->g.amax_count - 1 : floor((a - t->g.amax_min) / t->g.amax_step + 1e-9);
    if (fv < 0.0 || fa < 0.0)
        return rsp_err_set(err, RSP_ERANGE, "zmp shape table: %g rad/s, %g rad/s^2 is below the grid (from %g, %g)", v,
                           a, t->g.vmax_min, t->g.amax_min);
    const int iv = fv >= t->g.vmax_count ? t->g.vmax_count - 1 : (int)fv;
    const int ia = fa >= t->g.amax_count ? t->g.amax_count - 1 : (int)fa;
    const double *r = t->rec[iv * t->g.amax_count + ia];
    if (gv)
        *gv = t->g.vmax_min + iv * t->g.vmax_step;
    if (ga)
        *ga = t->g.amax_min + ia * t->g.amax_step;
    res->found = r[R_FOUND] == 1.0;
    if (!res->found) {
        snprintf(res->reason, sizeof res->reason, "the shape table has no feasible shape at %g rad/s, %g rad/s^2",
                 t->g.vmax_min + iv * t->g.vmax_step, t->g.amax_min + ia * t->g.amax_step);
        return RSP_OK;
    }
    memcpy(res->shape, &r[R_L], sizeof res->shape);
    res->speed_mps = r[R_SPEED];
    res->cycle = r[R_CYCLE];
    res->limit_use = r[R_USE];
    rsp_zmp_gait_params_t Q = *P;
    rsp_zmp_optimal_shape(res->shape, t->dt, t->swing_overlap, &Q);
    res->timing = Q.timing;
    res->step_length = Q.step_length;
    return RSP_OK;
}

double rsp_zmp_shape_table_step_height(const rsp_zmp_shape_table_t *t) { return t ? t->step_height : NAN; }
const rsp_zmp_shape_grid_t *rsp_zmp_shape_table_grid(const rsp_zmp_shape_table_t *t) { return t ? &t->g : NULL; }

const uint8_t *rsp_zmp_shape_table_sha256(const rsp_zmp_shape_table_t *t) { return t ? t->sha : NULL; }
