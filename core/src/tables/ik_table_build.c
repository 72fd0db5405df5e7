/* IK lookup table builder: solve every grid point of one family, keep the
 * solution continuous with its neighbours, flag validity, store the
 * joint-speed measures, fit the stance-leg yaw law, write the container.
 * Ha & Byl sec. I.B (IK tables), II.C (Jacobian map), III intro (yaw law);
 * layout: tables/FORMAT.md "IK lookup table (kind 1)". */
#include "rsp/rsp_ik_table.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <time.h> /* nanosleep */

#include "rsp/rsp_collision.h"
#include "rsp/rsp_ik.h"
#include "ik_table_internal.h"
#include "rsp/rsp_table_file.h"

#define MAX_DIMS IKT_MAX_DIMS

void rsp_ik_build_params_default(rsp_ik_build_params_t *p)
{
    memset(p, 0, sizeof *p);
    p->family = 6;
    p->x = (rsp_ik_axis_t){0.20, 0.04, 21, 0};
    p->y = (rsp_ik_axis_t){-0.90, 0.035, 21, 0};
    p->z = (rsp_ik_axis_t){-0.85, 0.025, 21, 0};
    p->yaw = (rsp_ik_axis_t){-M_PI, 2.0 * M_PI / 48.0, 48, 1};
    p->has_pitch = 0;
    p->pitch = (rsp_ik_axis_t){0.0, 0.1, 1, 0};
    p->smooth_dq = 0.6;
    p->coll_margin = 0.0;
    const double reg[6] = {0.40, 0.80, -0.60, -0.40, -0.70, -0.50};
    memcpy(p->yaw_region, reg, sizeof reg);
    p->threads = 2;
}

/* Joint distance for continuity (ikt_joint_dist) of a stored record. */
static double joint_dist_f(const rsp_ik_record_t *a, const double *b)
{
    double ad[6];
    ikt_record_q(a, ad);
    return ikt_joint_dist(ad, b);
}

static double joint_dist_ff(const rsp_ik_record_t *a, const rsp_ik_record_t *b)
{
    double bd[6];
    ikt_record_q(b, bd);
    return joint_dist_f(a, bd);
}

typedef struct build_ctx {
    const rsp_model_t *model;
    const rsp_ik_build_params_t *p;
    int nd;
    rsp_ik_axis_t ax[MAX_DIMS];
    uint64_t stride[MAX_DIMS];
    uint64_t n;
    rsp_ik_record_t *rec;
    atomic_uint_fast64_t next_slice;
    atomic_uint_fast64_t done;
    atomic_int finished;
    atomic_uint_fast64_t multiple;
} build_ctx_t;

/* The stored solution among the nc > 1 candidates of the family at grid
 * point flat (indices idx): the nearest in joints to the nearest
 * already-computed reachable neighbour in this x slice (fastest dimension
 * first), so the choice never depends on thread scheduling; without one,
 * the first valid candidate, else the first. */
static int pick_candidate(const build_ctx_t *B, uint64_t flat, const uint64_t idx[MAX_DIMS],
                          const rsp_ik_result_t *res, const int cand[], int nc)
{
    int pick = cand[0];
    const rsp_ik_record_t *ref = NULL;
    for (int d = B->nd - 1; d >= 1 && !ref; d--)
        if (idx[d] > 0 && (B->rec[flat - B->stride[d]].flags & RSP_IKT_REACHABLE))
            ref = &B->rec[flat - B->stride[d]];
    if (ref) {
        double bd = INFINITY;
        for (int i = 0; i < nc; i++) {
            const double dd = joint_dist_f(ref, res->sol[cand[i]].q);
            if (dd < bd)
                bd = dd, pick = cand[i];
        }
    } else {
        for (int i = 0; i < nc; i++)
            if (res->sol[cand[i]].within_limits && res->sol[cand[i]].collision_free) {
                pick = cand[i];
                break;
            }
    }
    return pick;
}

static void solve_point(build_ctx_t *B, uint64_t flat)
{
    const rsp_ik_build_params_t *p = B->p;
    uint64_t idx[MAX_DIMS], r = flat;
    for (int d = 0; d < B->nd; d++) {
        idx[d] = r / B->stride[d];
        r %= B->stride[d];
    }
    double c[MAX_DIMS] = {0};
    for (int d = 0; d < B->nd; d++)
        c[d] = B->ax[d].min + (double)idx[d] * B->ax[d].step;
    rsp_foot_pose_t pose = {{c[0], c[1], c[2]}, c[3], B->nd == 5 ? c[4] : 0.0, 0.0};
    rsp_ik_record_t *out = &B->rec[flat];
    memset(out, 0, sizeof *out);
    out->v_x = out->v_min = NAN;
    rsp_ik_result_t res;
    if (rsp_ik_solve(B->model, RSP_LIMB_FR, &pose, NAN, &res) != 0)
        return;
    int cand[RSP_IK_MAX_SOLUTIONS], nc = 0;
    for (int s = 0; s < res.count; s++)
        if (res.sol[s].family == p->family)
            cand[nc++] = s;
    if (nc == 0)
        return;
    int pick = cand[0];
    if (nc > 1) {
        atomic_fetch_add(&B->multiple, 1);
        pick = pick_candidate(B, flat, idx, &res, cand, nc);
    }
    const rsp_ik_solution_t *s = &res.sol[pick];
    uint32_t fl = RSP_IKT_REACHABLE | (nc > 1 ? RSP_IKT_MULTIPLE : 0);
    if (s->within_limits)
        fl |= RSP_IKT_WITHIN_LIMITS;
    const int cf = p->coll_margin == 0.0 ? s->collision_free
                                         : rsp_limb_collision_free(B->model, RSP_LIMB_FR, s->q,
                                                                   p->coll_margin);
    if (cf)
        fl |= RSP_IKT_COLLISION_FREE;
    for (int j = 0; j < 6; j++)
        out->q[j] = (float)s->q[j];
    double vx, vmin;
    rsp_ik_speed_measures(B->model, s->q, &vx, &vmin);
    out->v_x = (float)vx;
    out->v_min = (float)vmin;
    out->flags = fl;
}

static void *worker(void *arg)
{
    build_ctx_t *B = arg;
    const uint64_t per = B->stride[0];
    for (;;) {
        const uint64_t sl = atomic_fetch_add(&B->next_slice, 1);
        if (sl >= B->ax[0].count)
            break;
        for (uint64_t k = 0; k < per; k++) {
            solve_point(B, sl * per + k);
            if ((k & 255) == 255)
                atomic_fetch_add(&B->done, 256);
        }
        atomic_fetch_add(&B->done, per & 255);
    }
    atomic_fetch_add(&B->finished, 1);
    return NULL;
}

static int check_axis(const char *name, const rsp_ik_axis_t *a, int allow_periodic, rsp_err_t *err)
{
    if (!isfinite(a->min) || !isfinite(a->step) || !(a->step > 0.0) || a->count < 2 ||
        a->count > 100000 || !isfinite(a->min + (a->count - 1) * a->step))
        return rsp_err_set(err, RSP_EINVAL,
                           "IK table build: axis %s needs finite min, step > 0 and 2..100000 "
                           "points (min %g, step %g, count %u)", name, a->min, a->step, a->count);
    if (a->periodic && (!allow_periodic || !ikt_spans_2pi(a->count, a->step)))
        return rsp_err_set(err, RSP_EINVAL,
                           "IK table build: axis %s can only be periodic if it is yaw spanning 2 pi",
                           name);
    return 0;
}

/* Solve the small normal equations (n <= 4) in place; 0 or -1 if singular. */
static int solve_small(int n, double A[4][4], double b[4])
{
    for (int c = 0; c < n; c++) {
        int p = c;
        for (int r = c + 1; r < n; r++)
            if (fabs(A[r][c]) > fabs(A[p][c]))
                p = r;
        if (!(fabs(A[p][c]) > 1e-12))
            return -1;
        for (int k = 0; k < n; k++) {
            double t = A[c][k]; A[c][k] = A[p][k]; A[p][k] = t;
        }
        double t = b[c]; b[c] = b[p]; b[p] = t;
        for (int r = c + 1; r < n; r++) {
            const double m = A[r][c] / A[c][c];
            for (int k = c; k < n; k++)
                A[r][k] -= m * A[c][k];
            b[r] -= m * b[c];
        }
    }
    for (int c = n - 1; c >= 0; c--) {
        double s = b[c];
        for (int k = c + 1; k < n; k++)
            s -= A[c][k] * b[k];
        b[c] = s / A[c][c];
    }
    return 0;
}

/* The stance branch's yaw, as a fractional yaw index, on the yaw line of
 * the (x, y, z) whose pitch-0 record is at base: the centre of its
 * plateau of v_x. 0 when the line has no VALID sample. */
static int stance_yaw_index(const build_ctx_t *B, uint64_t base, double *best)
{
    const rsp_ik_axis_t *ay = &B->ax[3];
    const uint64_t sy = B->stride[3];
    /* The stance branch: the yaw-connected run of VALID samples
     * containing the sample nearest the nominal -pi/2 (or the run
     * nearest to it), so the law never hops to the other, disjoint
     * valid yaw interval of the family (around +30 deg for the
     * nominal stance in family 6). */
    const int n = (int)ay->count;
    const double u0 = (-M_PI / 2 - ay->min) / ay->step;
    int k0 = (int)floor(u0 + 0.5);
    if (ay->periodic)
        k0 = ((k0 % n) + n) % n;
    else
        k0 = k0 < 0 ? 0 : (k0 >= n ? n - 1 : k0);
#define VALID_AT(k) ((B->rec[base + (uint64_t)(k) * sy].flags & RSP_IKT_VALID) == RSP_IKT_VALID)
#define IDX(k) (ay->periodic ? (((k) % n) + n) % n : (k))
#define INSIDE(k) (ay->periodic || ((k) >= 0 && (k) < n))
    int seed = -1000000;
    for (int j = 0; j < n && seed == -1000000; j++) {
        if (INSIDE(k0 - j) && VALID_AT(IDX(k0 - j)))
            seed = k0 - j;
        else if (INSIDE(k0 + j) && VALID_AT(IDX(k0 + j)))
            seed = k0 + j;
    }
    if (seed == -1000000)
        return 0;
    int lo = seed, hi = seed;
    while (hi - lo + 1 < n && INSIDE(lo - 1) && VALID_AT(IDX(lo - 1)))
        lo--;
    while (hi - lo + 1 < n && INSIDE(hi + 1) && VALID_AT(IDX(hi + 1)))
        hi++;
    /* The speed map is flat near its maximum (a plateau of a few
     * 0.01 m/s over ~40 deg), so the argmax alone is noisy: take
     * the centre of the samples within 2 % of the run's maximum. */
    double bv = -INFINITY;
    for (int k = lo; k <= hi; k++)
        bv = fmax(bv, (double)B->rec[base + (uint64_t)IDX(k) * sy].v_x);
    double sk = 0.0;
    int nk = 0;
    for (int k = lo; k <= hi; k++)
        if ((double)B->rec[base + (uint64_t)IDX(k) * sy].v_x >= 0.98 * bv)
            sk += k, nk++;
#undef VALID_AT
#undef IDX
#undef INSIDE
    *best = sk / nk;
    return 1;
}

/* The yaw fit's samples (dx, dy, dz, psi), dx.. relative to law->ref: one
 * per (x, y, z) of the fit region with a stance branch. Returns their count. */
static int yaw_law_samples(const build_ctx_t *B, uint64_t pitch_index, const rsp_yaw_law_t *law,
                           double (*pt)[4])
{
    const rsp_ik_build_params_t *p = B->p;
    const rsp_ik_axis_t *ay = &B->ax[3];
    int np = 0;
    const double eps = 1e-9;
    for (uint32_t ix = 0; ix < B->ax[0].count; ix++)
        for (uint32_t iy = 0; iy < B->ax[1].count; iy++)
            for (uint32_t iz = 0; iz < B->ax[2].count; iz++) {
                const double x = B->ax[0].min + ix * B->ax[0].step;
                const double y = B->ax[1].min + iy * B->ax[1].step;
                const double z = B->ax[2].min + iz * B->ax[2].step;
                if (x < p->yaw_region[0] - eps || x > p->yaw_region[1] + eps ||
                    y < p->yaw_region[2] - eps || y > p->yaw_region[3] + eps ||
                    z < p->yaw_region[4] - eps || z > p->yaw_region[5] + eps)
                    continue;
                const uint64_t base = ix * B->stride[0] + iy * B->stride[1] + iz * B->stride[2] +
                                      (B->nd == 5 ? pitch_index : 0);
                double best;
                if (!stance_yaw_index(B, base, &best))
                    continue;
                const double psi = ay->min + best * ay->step;
                pt[np][0] = x - law->ref[0];
                pt[np][1] = y - law->ref[1];
                pt[np][2] = z - law->ref[2];
                /* Unwrap around the nominal -pi/2 (rsp_kinematics.h). */
                pt[np][3] = -M_PI / 2 + ikt_wrap_angle(psi + M_PI / 2);
                np++;
            }
    return np;
}

/* Linear least squares of psi over the np >= 1 samples into law->c; -1 if
 * no system is solvable. */
static int yaw_law_fit(double (*pt)[4], int np, rsp_yaw_law_t *law)
{
    /* Columns: 1 and each coordinate that varies over the samples. */
    int col[4] = {-1, 0, 1, 2}, nc = 1;
    for (int d = 0; d < 3; d++) {
        double lo = INFINITY, hi = -INFINITY;
        for (int i = 0; i < np; i++)
            lo = fmin(lo, pt[i][d]), hi = fmax(hi, pt[i][d]);
        if (hi - lo > 1e-9)
            col[nc++] = d;
    }
    for (;;) {
        double A[4][4] = {{0}}, b[4] = {0};
        for (int i = 0; i < np; i++) {
            double v[4];
            for (int k = 0; k < nc; k++)
                v[k] = col[k] < 0 ? 1.0 : pt[i][col[k]];
            for (int r = 0; r < nc; r++) {
                for (int k = 0; k < nc; k++)
                    A[r][k] += v[r] * v[k];
                b[r] += v[r] * pt[i][3];
            }
        }
        if (solve_small(nc, A, b) == 0) {
            for (int k = 0; k < nc; k++)
                law->c[col[k] < 0 ? 0 : 1 + col[k]] = b[k];
            return 0;
        }
        if (nc == 1) /* cannot happen for np >= 1, but never loop forever */
            return -1;
        --nc; /* degenerate: drop the last varying term */
        law->c[1 + col[nc]] = 0.0;
    }
}

/* Stance-leg yaw law (rsp_ik_table.h): per (x, y, z) at pitch 0 the VALID
 * yaw maximising v_x on the stance branch (stance_yaw_index), then a linear least-squares fit
 * over the region. Points outside the region are ignored. */
static void fit_yaw_law(const build_ctx_t *B, uint64_t pitch_index, rsp_yaw_law_t *law)
{
    const rsp_ik_build_params_t *p = B->p;
    memset(law, 0, sizeof *law);
    law->ref[0] = 0.6;
    law->ref[1] = -0.5;
    law->ref[2] = -0.6;
    memcpy(law->region, p->yaw_region, sizeof law->region);
    /* Collected samples: (dx, dy, dz, psi). At most one per (x, y, z). */
    const uint64_t nxyz = (uint64_t)B->ax[0].count * B->ax[1].count * B->ax[2].count;
    double (*pt)[4] = malloc((size_t)nxyz * sizeof *pt);
    if (!pt)
        return;
    const int np = yaw_law_samples(B, pitch_index, law, pt);
    law->npts = np;
    if (np == 0 || yaw_law_fit(pt, np, law) != 0) {
        free(pt);
        return;
    }
    double ss = 0.0, mx = 0.0;
    for (int i = 0; i < np; i++) {
        const double e = law->c[0] + law->c[1] * pt[i][0] + law->c[2] * pt[i][1] +
                         law->c[3] * pt[i][2] - pt[i][3];
        ss += e * e;
        mx = fmax(mx, fabs(e));
    }
    law->rms = sqrt(ss / np);
    law->max_resid = mx;
    law->valid = 1;
    free(pt);
}

/* The build parameters' checks (family, threads, tolerances, yaw fit
 * region, axes). */
static int build_check_params(const rsp_ik_build_params_t *p, rsp_err_t *err)
{
    if (p->family < 1 || p->family > 8)
        return rsp_err_set(err, RSP_EINVAL, "IK table build: family %d is not 1..8", p->family);
    if (p->threads < 1 || p->threads > 256)
        return rsp_err_set(err, RSP_EINVAL, "IK table build: threads %d is not 1..256", p->threads);
    if (!(p->smooth_dq > 0.0) || !isfinite(p->smooth_dq) || !isfinite(p->coll_margin) ||
        p->coll_margin < 0.0)
        return rsp_err_set(err, RSP_EINVAL, "IK table build: smooth_dq must be > 0 and "
                           "coll_margin >= 0 (finite)");
    for (int i = 0; i < 6; i += 2)
        if (!isfinite(p->yaw_region[i]) || !isfinite(p->yaw_region[i + 1]) ||
            !(p->yaw_region[i] < p->yaw_region[i + 1]))
            return rsp_err_set(err, RSP_EINVAL, "IK table build: yaw fit region needs min < max");
    int rc;
    if ((rc = check_axis("x", &p->x, 0, err)) || (rc = check_axis("y", &p->y, 0, err)) ||
        (rc = check_axis("z", &p->z, 0, err)) || (rc = check_axis("yaw", &p->yaw, 1, err)) ||
        (p->has_pitch && (rc = check_axis("pitch", &p->pitch, 0, err))))
        return rc;
    return 0;
}

/* A new build context: the grid's axes and strides, its zeroed records,
 * and in *pitch_index the index of pitch 0 (for the yaw law). */
static int build_ctx_new(const rsp_model_t *model, const rsp_ik_build_params_t *p, build_ctx_t **out,
                         uint64_t *pitch_index, rsp_err_t *err)
{
    build_ctx_t *B = calloc(1, sizeof *B);
    if (!B)
        return rsp_err_set(err, RSP_ENOMEM, "IK table build: out of memory");
    B->model = model;
    B->p = p;
    B->nd = p->has_pitch ? 5 : 4;
    B->ax[0] = p->x;
    B->ax[1] = p->y;
    B->ax[2] = p->z;
    B->ax[3] = p->yaw;
    B->ax[4] = p->pitch;
    *pitch_index = 0;
    if (p->has_pitch) {
        const double u = -p->pitch.min / p->pitch.step;
        const double ui = floor(u + 0.5);
        if (!(ui >= 0 && ui < p->pitch.count) || fabs(p->pitch.min + ui * p->pitch.step) > 1e-9) {
            free(B);
            return rsp_err_set(err, RSP_EINVAL,
                               "IK table build: the pitch grid must contain 0 (for the yaw law)");
        }
        *pitch_index = (uint64_t)ui;
    }
    B->n = ikt_strides(B->nd, B->ax, B->stride);
    const unsigned long long npts = (unsigned long long)B->n;
    if (npts > 50000000u) {
        free(B);
        return rsp_err_set(err, RSP_EINVAL, "IK table build: %llu grid points (limit 50 million)",
                           npts);
    }
    B->rec = calloc((size_t)npts, sizeof *B->rec);
    if (!B->rec) {
        free(B);
        return rsp_err_set(err, RSP_ENOMEM, "IK table build: cannot allocate %llu records", npts);
    }
    atomic_init(&B->next_slice, 0);
    atomic_init(&B->done, 0);
    atomic_init(&B->finished, 0);
    atomic_init(&B->multiple, 0);
    *out = B;
    return 0;
}

/* Solves every grid point, one x slice per task, on up to p->threads
 * workers (here if none starts), reporting progress meanwhile. */
static void build_solve_all(build_ctx_t *B)
{
    const rsp_ik_build_params_t *p = B->p;
    int nt = p->threads;
    if ((uint32_t)nt > B->ax[0].count)
        nt = (int)B->ax[0].count;
    pthread_t th[256];
    int started = 0;
    for (int i = 0; i < nt; i++) {
        if (pthread_create(&th[i], NULL, worker, B) != 0)
            break;
        started++;
    }
    if (started == 0) /* no threads available: do it here */
        worker(B);
    while (atomic_load(&B->finished) < (started ? started : 1)) {
        if (p->progress)
            p->progress(p->progress_ctx, atomic_load(&B->done), B->n);
        struct timespec ts = {0, 50 * 1000 * 1000};
        nanosleep(&ts, NULL);
    }
    for (int i = 0; i < started; i++)
        pthread_join(th[i], NULL);
    if (p->progress)
        p->progress(p->progress_ctx, B->n, B->n);
}

/* Continuity flag: a reachable point is SMOOTH unless some reachable grid
 * neighbour (+-1 in any dimension, yaw wrapping) differs by more than
 * smooth_dq, i.e. the stored branch jumps there. */
static void mark_smooth(build_ctx_t *B)
{
    for (uint64_t i = 0; i < B->n; i++)
        if (B->rec[i].flags & RSP_IKT_REACHABLE)
            B->rec[i].flags |= RSP_IKT_SMOOTH;
    for (uint64_t i = 0; i < B->n; i++) {
        if (!(B->rec[i].flags & RSP_IKT_REACHABLE))
            continue;
        for (int d = 0; d < B->nd; d++) {
            const uint64_t id = (i / B->stride[d]) % B->ax[d].count;
            uint64_t j;
            if (id + 1 < B->ax[d].count)
                j = i + B->stride[d];
            else if (B->ax[d].periodic)
                j = i - id * B->stride[d];
            else
                continue;
            if (!(B->rec[j].flags & RSP_IKT_REACHABLE))
                continue;
            if (joint_dist_ff(&B->rec[i], &B->rec[j]) > B->p->smooth_dq) {
                B->rec[i].flags &= ~(uint32_t)RSP_IKT_SMOOTH;
                B->rec[j].flags &= ~(uint32_t)RSP_IKT_SMOOTH;
            }
        }
    }
}

/* The container header: the grid's dimensions, then the build's
 * parameters, counts (nr reachable, nv valid) and yaw law. */
static int build_header(const rsp_model_t *model, build_ctx_t *B, const rsp_yaw_law_t *law, uint64_t nr,
                        uint64_t nv, rsp_table_header_t *h, rsp_err_t *err)
{
    const rsp_ik_build_params_t *p = B->p;
    uint8_t hash[32];
    rsp_model_hash(model, hash);
    rsp_table_header_init(h, RSP_TABLE_KIND_IK, hash, RSP_IK_TABLE_RECORD_SIZE);
    int rc = 0;
    for (int d = 0; d < B->nd && !rc; d++)
        rc = rsp_table_header_add_dim(h, ikt_dim_name(d), B->ax[d].min, B->ax[d].step, B->ax[d].count,
                                      B->ax[d].periodic, err);
    const rsp_model_params_t *mp = rsp_model_get_params(model);
    const struct { const char *n; double v; } prm[] = {
        {"rec_version", RSP_IK_TABLE_RECORD_VERSION},
        {"family", p->family},
        {"limb_fr", 1}, /* FR joints; other limbs by the mirror rule */
        {"foot_length", mp->foot_length},
        {"v_max", mp->v_max},
        {"speed_vmax", 1}, /* v_x / v_min are m/s at v_max (not per rad/s) */
        {"pitch_fixed", 0.0},
        {"roll", 0.0},
        {"coll_margin", p->coll_margin},
        {"smooth_dq", p->smooth_dq},
        {"n_reachable", (double)nr},
        {"n_valid", (double)nv},
        {"n_multiple", (double)atomic_load(&B->multiple)},
        {"valid_frac", (double)nv / (double)B->n},
        {"yaw_valid", law->valid},
        {"yaw_c0", law->c[0]},
        {"yaw_c1", law->c[1]},
        {"yaw_c2", law->c[2]},
        {"yaw_c3", law->c[3]},
        {"yaw_ref_x", law->ref[0]},
        {"yaw_ref_y", law->ref[1]},
        {"yaw_ref_z", law->ref[2]},
        {"yaw_rms", law->rms},
        {"yaw_max_res", law->max_resid},
        {"yaw_npts", law->npts},
        {"yaw_x0", law->region[0]},
        {"yaw_x1", law->region[1]},
        {"yaw_y0", law->region[2]},
        {"yaw_y1", law->region[3]},
        {"yaw_z0", law->region[4]},
        {"yaw_z1", law->region[5]},
    };
    for (size_t i = 0; i < sizeof prm / sizeof prm[0] && !rc; i++)
        rc = rsp_table_header_add_param(h, prm[i].n, prm[i].v, err);
    return rc;
}

int rsp_ik_table_build(const rsp_model_t *model, const rsp_ik_build_params_t *p, const char *path,
                       rsp_ik_build_stats_t *stats, rsp_err_t *err)
{
    if (!model || !p || !path)
        return rsp_err_set(err, RSP_EINVAL, "IK table build: NULL argument");
    int rc = build_check_params(p, err);
    if (rc)
        return rc;
    build_ctx_t *B = NULL;
    uint64_t pitch_index = 0;
    if ((rc = build_ctx_new(model, p, &B, &pitch_index, err)))
        return rc;
    build_solve_all(B);
    mark_smooth(B);
    uint64_t nr = 0, nv = 0;
    for (uint64_t i = 0; i < B->n; i++) {
        nr += (B->rec[i].flags & RSP_IKT_REACHABLE) != 0;
        nv += (B->rec[i].flags & RSP_IKT_VALID) == RSP_IKT_VALID;
    }
    rsp_yaw_law_t law;
    fit_yaw_law(B, pitch_index, &law);

    rsp_table_header_t h;
    rc = build_header(model, B, &law, nr, nv, &h, err);
    if (!rc)
        rc = rsp_table_write(path, &h, B->rec, (size_t)B->n * sizeof *B->rec, err);
    if (!rc && stats) {
        stats->points = B->n;
        stats->reachable = nr;
        stats->valid = nv;
        stats->multiple = atomic_load(&B->multiple);
        stats->law = law;
    }
    free(B->rec);
    free(B);
    return rc;
}
