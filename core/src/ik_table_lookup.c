/* IK lookup table: loader, validation of the IK layout, and the lookup
 * (interpolated seed + Newton refinement). Ha & Byl sec. I.B, II.C; layout
 * in tables/FORMAT.md "IK lookup table (kind 1)". */
#include "rsp/rsp_ik_table.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rsp/rsp_ik.h"
#include "rsp/rsp_joint_speed.h"
#include "rsp/rsp_table_file.h"

_Static_assert(sizeof(rsp_ik_record_t) == RSP_IK_TABLE_RECORD_SIZE, "record must be 36 bytes");

#define MAX_DIMS 5
#define NEWTON_MAX_IT 5
#define NEWTON_TOL 1e-10 /* stop below this; success needs < 1e-9 */

struct rsp_ik_table {
    rsp_table_t *t;
    const rsp_model_t *model;
    const unsigned char *payload;
    int nd;
    rsp_ik_axis_t ax[MAX_DIMS];
    uint64_t stride[MAX_DIMS];
    int family;
    double pitch_fixed;
    rsp_yaw_law_t law;
    uint64_t n_valid;
};

static double wrap_angle(double a)
{
    if (a >= -M_PI && a < M_PI)
        return a;
    a = fmod(a + M_PI, 2.0 * M_PI);
    if (a < 0.0)
        a += 2.0 * M_PI;
    return a - M_PI;
}

/* 6x6 link-6 Jacobian (row-major) from FK frames: joint k's axis is +x (roll)
 * or -y (pitch) of link k+1's frame (rsp_limb_jacobian's construction), so
 * one FK gives both the residual and the Jacobian. */
static void jac6_from_frames(const rsp_limb_frames_t *f, double J[36])
{
    for (int k = 0; k < 6; k++) {
        const double *R = f->R[k];
        double a[3];
        if (k & 1) {
            a[0] = -R[1]; a[1] = -R[4]; a[2] = -R[7];
        } else {
            a[0] = R[0]; a[1] = R[3]; a[2] = R[6];
        }
        const double r[3] = {f->j7[0] - f->p[k][0], f->j7[1] - f->p[k][1], f->j7[2] - f->p[k][2]};
        J[0 * 6 + k] = a[1] * r[2] - a[2] * r[1];
        J[1 * 6 + k] = a[2] * r[0] - a[0] * r[2];
        J[2 * 6 + k] = a[0] * r[1] - a[1] * r[0];
        J[3 * 6 + k] = a[0];
        J[4 * 6 + k] = a[1];
        J[5 * 6 + k] = a[2];
    }
}

/* Solve A X = B in place (A 6x6, B 6 x nrhs, row-major) by Gaussian
 * elimination with partial pivoting. Returns 0, or -1 if a pivot is below
 * rel * max|A| (singular for our purposes). */
static int solve6(double A[36], double *B, int nrhs, double rel)
{
    double amax = 0.0;
    for (int i = 0; i < 36; i++)
        if (fabs(A[i]) > amax)
            amax = fabs(A[i]);
    if (!(amax > 0.0))
        return -1;
    for (int c = 0; c < 6; c++) {
        int p = c;
        for (int r = c + 1; r < 6; r++)
            if (fabs(A[r * 6 + c]) > fabs(A[p * 6 + c]))
                p = r;
        if (!(fabs(A[p * 6 + c]) > rel * amax))
            return -1;
        if (p != c) {
            for (int k = 0; k < 6; k++) {
                double t = A[c * 6 + k]; A[c * 6 + k] = A[p * 6 + k]; A[p * 6 + k] = t;
            }
            for (int k = 0; k < nrhs; k++) {
                double t = B[c * nrhs + k]; B[c * nrhs + k] = B[p * nrhs + k]; B[p * nrhs + k] = t;
            }
        }
        const double inv = 1.0 / A[c * 6 + c];
        for (int r = c + 1; r < 6; r++) {
            const double m = A[r * 6 + c] * inv;
            if (m == 0.0)
                continue;
            for (int k = c; k < 6; k++)
                A[r * 6 + k] -= m * A[c * 6 + k];
            for (int k = 0; k < nrhs; k++)
                B[r * nrhs + k] -= m * B[c * nrhs + k];
        }
    }
    for (int c = 5; c >= 0; c--) {
        for (int k = 0; k < nrhs; k++) {
            double s = B[c * nrhs + k];
            for (int j = c + 1; j < 6; j++)
                s -= A[c * 6 + j] * B[j * nrhs + k];
            B[c * nrhs + k] = s / A[c * 6 + c];
        }
    }
    return 0;
}

void rsp_ik_speed_measures(const rsp_model_t *model, const double q[RSP_LIMB_JOINTS],
                           double *v_x, double *v_min)
{
    /* One factorisation for the three axis directions (+-d give the same
     * measure); near a singularity defer to rsp_ee_speed_limit, whose
     * SVD-based rule (0 when singular) is the definition. */
    rsp_limb_frames_t f;
    rsp_limb_fk(model, RSP_LIMB_FR, q, &f);
    double J[36], B[18] = {0};
    jac6_from_frames(&f, J);
    B[0 * 3 + 0] = B[1 * 3 + 1] = B[2 * 3 + 2] = 1.0;
    const double vmax = rsp_model_get_params(model)->v_max;
    double v[3];
    if (solve6(J, B, 3, 1e-6) == 0) {
        for (int k = 0; k < 3; k++) {
            double m = 0.0;
            for (int i = 0; i < 6; i++)
                if (fabs(B[i * 3 + k]) > m)
                    m = fabs(B[i * 3 + k]);
            v[k] = vmax / m;
        }
    } else {
        for (int k = 0; k < 3; k++) {
            const double d[3] = {k == 0, k == 1, k == 2};
            v[k] = rsp_ee_speed_limit(model, RSP_LIMB_FR, q, d);
        }
    }
    if (v_x)
        *v_x = v[0];
    if (v_min)
        *v_min = fmin(v[0], fmin(v[1], v[2]));
}

/* ---- loader ---------------------------------------------------------- */

static int need_param(rsp_table_t *t, const char *path, const char *name, double *v, rsp_err_t *err)
{
    if (rsp_table_param(t, name, v) != 0)
        return rsp_err_set(err, RSP_EFORMAT, "%s: IK table: header parameter '%s' is missing", path,
                           name);
    return 0;
}

static int is_count(double v, uint64_t max)
{
    return v >= 0.0 && v <= (double)max && v == floor(v);
}

int rsp_ik_table_open(const rsp_model_t *model, const char *path, rsp_ik_table_t **out,
                      rsp_err_t *err)
{
    if (!model || !path || !out)
        return rsp_err_set(err, RSP_EINVAL, "rsp_ik_table_open: NULL argument");
    *out = NULL;
    uint8_t hash[32];
    rsp_model_hash(model, hash);
    rsp_table_t *t = NULL;
    int rc = rsp_table_open(path, RSP_TABLE_KIND_IK, hash, &t, err);
    if (rc)
        return rc;
    const rsp_table_header_t *h = rsp_table_header(t);
    rsp_ik_table_t *T = calloc(1, sizeof *T);
    if (!T) {
        rsp_table_close(t);
        return rsp_err_set(err, RSP_ENOMEM, "%s: out of memory", path);
    }
    T->t = t;
    T->model = model;
    T->payload = rsp_table_payload(t);
    static const char *const names[MAX_DIMS] = {"x", "y", "z", "yaw", "pitch"};
    if (h->record_size != RSP_IK_TABLE_RECORD_SIZE) {
        rc = rsp_err_set(err, RSP_EFORMAT, "%s: IK table: record size %u, expected %u", path,
                         h->record_size, RSP_IK_TABLE_RECORD_SIZE);
        goto fail;
    }
    if (h->ndim != 4 && h->ndim != 5) {
        rc = rsp_err_set(err, RSP_EFORMAT, "%s: IK table: %u dimensions, expected 4 or 5", path,
                         h->ndim);
        goto fail;
    }
    T->nd = (int)h->ndim;
    for (int d = 0; d < T->nd; d++) {
        const rsp_table_dim_t *D = &h->dims[d];
        if (strcmp(D->name, names[d]) != 0) {
            rc = rsp_err_set(err, RSP_EFORMAT, "%s: IK table: dimension %d is '%s', expected '%s'",
                             path, d, D->name, names[d]);
            goto fail;
        }
        if (D->count < 2) {
            rc = rsp_err_set(err, RSP_EFORMAT, "%s: IK table: dimension '%s' has %u points, need >= 2",
                             path, D->name, D->count);
            goto fail;
        }
        if (D->periodic && d != 3) {
            rc = rsp_err_set(err, RSP_EFORMAT, "%s: IK table: dimension '%s' cannot be periodic",
                             path, D->name);
            goto fail;
        }
        if (D->periodic && fabs(D->count * D->step - 2.0 * M_PI) > 1e-9) {
            rc = rsp_err_set(err, RSP_EFORMAT,
                             "%s: IK table: periodic yaw spans %.12g rad, expected 2 pi", path,
                             D->count * D->step);
            goto fail;
        }
        T->ax[d].min = D->min;
        T->ax[d].step = D->step;
        T->ax[d].count = D->count;
        T->ax[d].periodic = (int)D->periodic;
    }
    T->stride[T->nd - 1] = 1;
    for (int d = T->nd - 2; d >= 0; d--)
        T->stride[d] = T->stride[d + 1] * T->ax[d + 1].count;

    double v, fam, rv, fl, vm, nv, nr, vf;
    if ((rc = need_param(t, path, "rec_version", &rv, err)) ||
        (rc = need_param(t, path, "family", &fam, err)) ||
        (rc = need_param(t, path, "foot_length", &fl, err)) ||
        (rc = need_param(t, path, "v_max", &vm, err)) ||
        (rc = need_param(t, path, "pitch_fixed", &T->pitch_fixed, err)) ||
        (rc = need_param(t, path, "n_valid", &nv, err)) ||
        (rc = need_param(t, path, "n_reachable", &nr, err)) ||
        (rc = need_param(t, path, "valid_frac", &vf, err)))
        goto fail;
    if (rv != RSP_IK_TABLE_RECORD_VERSION) {
        rc = rsp_err_set(err, RSP_EFORMAT, "%s: IK table: record version %g, expected %d", path, rv,
                         RSP_IK_TABLE_RECORD_VERSION);
        goto fail;
    }
    if (!(fam >= 1 && fam <= 8 && fam == floor(fam))) {
        rc = rsp_err_set(err, RSP_EFORMAT, "%s: IK table: family %g is not 1..8", path, fam);
        goto fail;
    }
    T->family = (int)fam;
    const rsp_model_params_t *mp = rsp_model_get_params(model);
    if (fl != mp->foot_length || vm != mp->v_max) {
        rc = rsp_err_set(err, RSP_EMODEL,
                         "%s: IK table: foot_length/v_max %g/%g differ from the model's %g/%g", path,
                         fl, vm, mp->foot_length, mp->v_max);
        goto fail;
    }
    if (!is_count(nv, h->record_count) || !is_count(nr, h->record_count) || nv > nr) {
        rc = rsp_err_set(err, RSP_EFORMAT, "%s: IK table: n_valid %g / n_reachable %g inconsistent "
                         "with %llu grid points", path, nv, nr, (unsigned long long)h->record_count);
        goto fail;
    }
    /* The counts must match the flags actually stored (cheap next to the checksum). */
    uint64_t cv = 0, cr = 0;
    for (uint64_t i = 0; i < h->record_count; i++) {
        uint32_t fl32;
        memcpy(&fl32, T->payload + i * RSP_IK_TABLE_RECORD_SIZE + 32, 4);
        cr += (fl32 & RSP_IKT_REACHABLE) != 0;
        cv += (fl32 & RSP_IKT_VALID) == RSP_IKT_VALID;
    }
    if (cv != (uint64_t)nv || cr != (uint64_t)nr ||
        fabs(vf - (double)cv / (double)h->record_count) > 1e-12) {
        rc = rsp_err_set(err, RSP_EFORMAT, "%s: IK table: flags give %llu valid / %llu reachable "
                         "points, header says %g / %g (valid_frac %g)", path,
                         (unsigned long long)cv, (unsigned long long)cr, nv, nr, vf);
        goto fail;
    }
    T->n_valid = cv;

    static const char *const lawp[] = {"yaw_valid", "yaw_c0", "yaw_c1", "yaw_c2", "yaw_c3",
                                       "yaw_ref_x", "yaw_ref_y", "yaw_ref_z", "yaw_rms",
                                       "yaw_max_res", "yaw_npts", "yaw_x0", "yaw_x1", "yaw_y0",
                                       "yaw_y1", "yaw_z0", "yaw_z1"};
    double lv[17];
    for (int i = 0; i < 17; i++)
        if ((rc = need_param(t, path, lawp[i], &lv[i], err)))
            goto fail;
    if ((lv[0] != 0 && lv[0] != 1) || !is_count(lv[10], h->record_count) ||
        (lv[0] == 1 && lv[10] < 1)) {
        rc = rsp_err_set(err, RSP_EFORMAT, "%s: IK table: inconsistent yaw law (yaw_valid %g, "
                         "yaw_npts %g)", path, lv[0], lv[10]);
        goto fail;
    }
    T->law.valid = (int)lv[0];
    for (int i = 0; i < 4; i++)
        T->law.c[i] = lv[1 + i];
    for (int i = 0; i < 3; i++)
        T->law.ref[i] = lv[5 + i];
    T->law.rms = lv[8];
    T->law.max_resid = lv[9];
    T->law.npts = (int)lv[10];
    for (int i = 0; i < 6; i++)
        T->law.region[i] = lv[11 + i];
    (void)v;
    *out = T;
    return 0;
fail:
    rsp_table_close(t);
    free(T);
    return rc;
}

void rsp_ik_table_close(rsp_ik_table_t *table)
{
    if (!table)
        return;
    rsp_table_close(table->t);
    free(table);
}

int rsp_ik_table_family(const rsp_ik_table_t *table) { return table ? table->family : 0; }
const rsp_yaw_law_t *rsp_ik_table_yaw_law(const rsp_ik_table_t *table)
{
    return table ? &table->law : NULL;
}
const struct rsp_table *rsp_ik_table_container(const rsp_ik_table_t *table)
{
    return table ? table->t : NULL;
}
uint64_t rsp_ik_table_valid_count(const rsp_ik_table_t *table) { return table ? table->n_valid : 0; }

/* ---- lookup ---------------------------------------------------------- */

static const char *const dim_label[MAX_DIMS] = {"x", "y", "z", "yaw", "pitch"};

/* Newton on q1..q6 towards (p*, R*). Returns 0 when converged. */
static int newton(const rsp_model_t *model, const double pt[3], const double Rt[9], double q[7])
{
    for (int it = 0; it <= NEWTON_MAX_IT; it++) {
        rsp_limb_frames_t f;
        rsp_limb_fk(model, RSP_LIMB_FR, q, &f);
        const double *R = f.R[5];
        /* Orientation error: vee of the skew part of M = R* R^T (the
         * rotation still to apply, in B, matching the Jacobian's omega rows). */
        double M[9];
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                M[3 * i + j] = Rt[3 * i] * R[3 * j] + Rt[3 * i + 1] * R[3 * j + 1] +
                               Rt[3 * i + 2] * R[3 * j + 2];
        double e[6] = {pt[0] - f.j7[0], pt[1] - f.j7[1], pt[2] - f.j7[2],
                       0.5 * (M[7] - M[5]), 0.5 * (M[2] - M[6]), 0.5 * (M[3] - M[1])};
        const double ep = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
        const double er = sqrt(e[3] * e[3] + e[4] * e[4] + e[5] * e[5]);
        /* M near -identity has a small skew part too: require the trace near 3. */
        if (ep < NEWTON_TOL && er < NEWTON_TOL && M[0] + M[4] + M[8] > 2.0)
            return 0;
        if (it == NEWTON_MAX_IT)
            break;
        double J[36];
        jac6_from_frames(&f, J);
        if (solve6(J, e, 1, 1e-9) != 0)
            return -1;
        for (int k = 0; k < 6; k++)
            q[k] += e[k];
    }
    return -1;
}

int rsp_ik_table_lookup(const rsp_ik_table_t *T, rsp_limb_t limb, const rsp_foot_pose_t *pose,
                        double foot_yaw, double q_out[RSP_LIMB_JOINTS], rsp_err_t *err)
{
    if (!T || !pose || !q_out || (unsigned)limb >= RSP_NUM_LIMBS)
        return rsp_err_set(err, RSP_EINVAL, "rsp_ik_table_lookup: bad argument");
    if (!isfinite(pose->j7[0]) || !isfinite(pose->j7[1]) || !isfinite(pose->j7[2]) ||
        !isfinite(pose->yaw) || !isfinite(pose->pitch) || !isfinite(pose->roll) || isinf(foot_yaw))
        return rsp_err_set(err, RSP_EINVAL, "rsp_ik_table_lookup: non-finite pose");
    rsp_foot_pose_t fr;
    rsp_mirror_pose(limb, pose, &fr);
    if (fabs(fr.roll) > RSP_IK_TABLE_ANGLE_TOL)
        return rsp_err_set(err, RSP_ERANGE, "IK table lookup: roll %.4g outside the table (0)",
                           fr.roll);
    if (T->nd == 4 && fabs(fr.pitch - T->pitch_fixed) > RSP_IK_TABLE_ANGLE_TOL)
        return rsp_err_set(err, RSP_ERANGE, "IK table lookup: pitch %.4g outside the table (%g)",
                           fr.pitch, T->pitch_fixed);
    const double c[MAX_DIMS] = {fr.j7[0], fr.j7[1], fr.j7[2], fr.yaw, fr.pitch};
    uint64_t i0[MAX_DIMS], i1[MAX_DIMS];
    double w[MAX_DIMS];
    for (int d = 0; d < T->nd; d++) {
        const rsp_ik_axis_t *a = &T->ax[d];
        double u = (c[d] - a->min) / a->step;
        if (a->periodic) {
            u = fmod(u, (double)a->count);
            if (u < 0.0)
                u += a->count;
            uint64_t i = (uint64_t)u;
            if (i >= a->count)
                i = 0, u = 0.0;
            i0[d] = i;
            i1[d] = (i + 1 == a->count) ? 0 : i + 1;
            w[d] = u - (double)i;
        } else {
            const double hi = (double)(a->count - 1);
            if (!(u >= -1e-9 && u <= hi + 1e-9))
                return rsp_err_set(err, RSP_ERANGE,
                                   "IK table lookup: %s = %.6g outside the grid [%.6g, %.6g]",
                                   dim_label[d], c[d], a->min, a->min + hi * a->step);
            u = u < 0.0 ? 0.0 : (u > hi ? hi : u);
            uint64_t i = (uint64_t)u;
            if (i > a->count - 2)
                i = a->count - 2;
            i0[d] = i;
            i1[d] = i + 1;
            w[d] = u - (double)i;
        }
    }
    /* Multilinear interpolation over the 2^nd corners; roll joints (q1, q3,
     * q5) unwrapped relative to corner 0 so a +-pi crossing interpolates. */
    double q[RSP_LIMB_JOINTS] = {0}, q0[6] = {0};
    const int nc = 1 << T->nd;
    for (int k = 0; k < nc; k++) {
        uint64_t flat = 0;
        double wk = 1.0;
        for (int d = 0; d < T->nd; d++) {
            const int b = (k >> (T->nd - 1 - d)) & 1;
            flat += (b ? i1[d] : i0[d]) * T->stride[d];
            wk *= b ? w[d] : 1.0 - w[d];
        }
        rsp_ik_record_t r;
        memcpy(&r, T->payload + flat * RSP_IK_TABLE_RECORD_SIZE, sizeof r);
        if ((r.flags & RSP_IKT_VALID) != RSP_IKT_VALID)
            return rsp_err_set(err, RSP_EUNREACHABLE,
                               "IK table lookup: pose (%.4f, %.4f, %.4f, yaw %.4f) is in a cell "
                               "with a corner not valid for family %d (flags 0x%x)",
                               fr.j7[0], fr.j7[1], fr.j7[2], fr.yaw, T->family, r.flags);
        for (int j = 0; j < 6; j++) {
            double v = r.q[j];
            if (k == 0)
                q0[j] = v;
            else if (!(j & 1))
                v = q0[j] + wrap_angle(v - q0[j]);
            q[j] += wk * v;
        }
    }
    double seed[6];
    memcpy(seed, q, sizeof seed);
    double Rt[9];
    rsp_link6_rotation(fr.yaw, fr.pitch, fr.roll, Rt);
    int ok = newton(T->model, fr.j7, Rt, q) == 0;
    if (ok) {
        q[0] = wrap_angle(q[0]);
        q[2] = wrap_angle(q[2]);
        q[4] = wrap_angle(q[4]);
        ok = rsp_ik_family(T->model, RSP_LIMB_FR, q) == T->family;
    }
    if (!ok) {
        /* Newton left the family (or stalled): take the analytic solution of
         * the family nearest the interpolated seed. */
        rsp_ik_result_t res;
        rsp_ik_solve_raw(T->model, RSP_LIMB_FR, &fr, NAN, &res);
        int best = -1;
        double bd = INFINITY;
        for (int s = 0; s < res.count; s++) {
            if (res.sol[s].family != T->family)
                continue;
            double dmax = 0.0;
            for (int j = 0; j < 6; j++) {
                double dq = res.sol[s].q[j] - seed[j];
                if (!(j & 1))
                    dq = wrap_angle(dq);
                dmax = fmax(dmax, fabs(dq));
            }
            if (dmax < bd)
                bd = dmax, best = s;
        }
        if (best < 0)
            return rsp_err_set(err, RSP_EUNREACHABLE,
                               "IK table lookup: family %d has no solution at (%.4f, %.4f, %.4f, "
                               "yaw %.4f)", T->family, fr.j7[0], fr.j7[1], fr.j7[2], fr.yaw);
        memcpy(q, res.sol[best].q, 6 * sizeof q[0]);
    }
    q[6] = isnan(foot_yaw) ? 0.0 : wrap_angle(fr.yaw - rsp_mirror_yaw(limb, foot_yaw));
    if (!rsp_within_limits(T->model, q))
        return rsp_err_set(err, RSP_EUNREACHABLE,
                           "IK table lookup: family %d solution at (%.4f, %.4f, %.4f, yaw %.4f) "
                           "is outside the joint limits", T->family, fr.j7[0], fr.j7[1], fr.j7[2],
                           fr.yaw);
    rsp_mirror_joints(limb, q, q_out);
    return 0;
}
