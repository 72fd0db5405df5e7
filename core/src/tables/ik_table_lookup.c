/* IK lookup table: loader, validation of the IK layout, and the lookup
 * (interpolated seed + Newton refinement + family check). Ha & Byl sec. I.B,
 * II.C; layout in tables/FORMAT.md "IK lookup table (kind 1)".
 *
 * Fast path of the lookup (the reference path, RSP_IK_LOOKUP_REFERENCE, is
 * the straightforward one: library FK per Newton step, rsp_ik_family):
 *
 * 1. Newton on q1..q6 with one pass per step giving J7, R6 and the 6x6
 *    Jacobian (limb_fk_fast.c); after the first step the joints' cos/sin
 *    are advanced by the step (no sin/cos calls).
 * 2. Stop without a further FK once the step delta is so small that the
 *    residual after it is provably below NEWTON_TOL: with n1 = sum |delta_k|,
 *    the position error after the step is <= rho n1^2 / 2 (second
 *    derivatives of J7 are a_j x (a_k x r), |r| <= rho = 2|a| + |b|), the
 *    orientation error <= n1^2 / 2 (the BCH commutator of the joint
 *    exponentials) + n1^3 (the vee-vs-angle difference of the error
 *    measure), as long as the previous error was a small rotation (trace
 *    test). The step's error is then < 1e-10 before rounding (tolerance of
 *    the answer 1e-9).
 * 3. Family without rsp_ik_family (~1 us). The family bits (rsp_ik.h) are
 *    signs that can only change at a singularity of the 6x6 Jacobian J6;
 *    worked out on the FK frames, the shoulder bit is the sign of
 *    -a_x sin(q2) and the wrist bit that of a_y sin(q5) (y2 . perp(d_A) =
 *    -a_x sin q2, x4 . perp(e_6) = a_y sin q5), and the elbow bit flips
 *    exactly where det J6 does for fixed s, w. So
 *        family = map[sin q2 > 0, sin q5 > 0, det J6 > 0]
 *    for a fixed map of the model. The map is not assumed: it is
 *    measured at the first open for the model (calibrate_family_map:
 *    512 well-conditioned random joint vectors against rsp_ik_family,
 *    which must give one family per signature and a bijection, else the
 *    fast family is off and every lookup pays rsp_ik_family; 2 M random
 *    configurations gave no exception). It is used only where the signs
 *    are certain: |sin q2|, |sin q5| >= 1e-6 and J6 well conditioned,
 *    sigma_min >= |det| / ||J||_F^5 >= 1e-6; and since the det is that
 *    of the Jacobian of the previous iterate, also more than twice the
 *    Lipschitz bound L ||delta||_inf of J6 over the last step (so by
 *    Weyl's inequality det J6 keeps its sign along it). Otherwise
 *    rsp_ik_family decides, and as before a family other than the
 *    table's falls back to rsp_ik_solve. */
#include "rsp/rsp_ik_table.h"

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "ik_table_internal.h"
#include "limb_fk_fast.h"
#include "rsp/rsp_ik.h"
#include "rsp/rsp_joint_speed.h"
#include "rsp/rsp_table_file.h"

_Static_assert(sizeof(rsp_ik_record_t) == RSP_IK_TABLE_RECORD_SIZE, "record must be 36 bytes");

#define NEWTON_MAX_IT 5
#define NEWTON_TOL 1e-10   /* stop below this; success needs < 1e-9 */
#define FAST_SIN_MIN 1e-6  /* |sin q2|, |sin q5| below: family by rsp_ik_family */
#define FAST_SIGMA_MIN 1e-6 /* sigma_min(J6) lower bound below: idem */

struct rsp_ik_table {
    rsp_table_t *t;
    const rsp_model_t *model;
    const unsigned char *payload;
    int nd;
    rsp_ik_axis_t ax[IKT_MAX_DIMS];
    uint64_t stride[IKT_MAX_DIMS];
    int family;
    double pitch_fixed;
    rsp_yaw_law_t law;
    uint64_t n_valid;
    /* Fast path (see the top of the file). */
    signed char fam_map[8]; /* signature -> family; all 0: fast family off */
    double rho;             /* max(1, 2|a| + |b|), m: bound on |J7 - S| */
    double lip;             /* ||J6(q) - J6(q')||_2 <= lip ||q - q'||_inf */
};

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

/* LU factorisation with partial pivoting in place (P A = L U: multipliers
 * below the diagonal, rows swapped whole; dinv = 1 / diag U). Returns 0, or
 * -1 if a pivot is below rel * amax (singular for our purposes); amax <= 0:
 * max|A|. det (may be NULL): det A. */
static int lu6(double A[36], int piv[6], double dinv[6], double rel, double amax, double *det)
{
    if (!(amax > 0.0)) {
        double m4[4] = {0.0, 0.0, 0.0, 0.0}; /* independent chains */
        for (int i = 0; i < 36; i += 4)
            for (int k = 0; k < 4 && i + k < 36; k++)
                m4[k] = fabs(A[i + k]) > m4[k] ? fabs(A[i + k]) : m4[k];
        amax = fmax(fmax(m4[0], m4[1]), fmax(m4[2], m4[3]));
        if (!(amax > 0.0))
            return -1;
    }
    const double tiny = rel * amax;
    double d = 1.0;
    for (int c = 0; c < 6; c++) {
        int p = c;
        double best = fabs(A[c * 6 + c]);
        for (int r = c + 1; r < 6; r++) {
            const double v = fabs(A[r * 6 + c]);
            p = v > best ? r : p;
            best = v > best ? v : best;
        }
        if (!(best > tiny))
            return -1;
        piv[c] = p;
        /* Swap unconditionally (a no-op for p == c): no data-dependent branch. */
        for (int k = 0; k < 6; k++) {
            const double t = A[c * 6 + k];
            A[c * 6 + k] = A[p * 6 + k];
            A[p * 6 + k] = t;
        }
        d = p != c ? -d : d;
        d *= A[c * 6 + c];
        const double inv = 1.0 / A[c * 6 + c];
        dinv[c] = inv;
        for (int r = c + 1; r < 6; r++) {
            const double m = A[r * 6 + c] * inv;
            A[r * 6 + c] = m;
            for (int k = c + 1; k < 6; k++)
                A[r * 6 + k] -= m * A[c * 6 + k];
        }
    }
    if (det)
        *det = d;
    return 0;
}

/* Solve with lu6's factors: every column of B (6 x nrhs, row-major) in place. */
static void lu6_solve(const double A[36], const int piv[6], const double dinv[6], double *B,
                      int nrhs)
{
    for (int c = 0; c < 6; c++) /* the interchanges first (L is stored permuted) */
        for (int k = 0; k < nrhs; k++) {
            const double t = B[c * nrhs + k];
            B[c * nrhs + k] = B[piv[c] * nrhs + k];
            B[piv[c] * nrhs + k] = t;
        }
    for (int c = 0; c < 6; c++)
        for (int r = c + 1; r < 6; r++) {
            const double m = A[r * 6 + c];
            for (int k = 0; k < nrhs; k++)
                B[r * nrhs + k] -= m * B[c * nrhs + k];
        }
    for (int c = 5; c >= 0; c--) {
        for (int k = 0; k < nrhs; k++) {
            double s = B[c * nrhs + k];
            for (int j = c + 1; j < 6; j++)
                s -= A[c * 6 + j] * B[j * nrhs + k];
            B[c * nrhs + k] = s * dinv[c];
        }
    }
}

/* Solve A X = B in place (A 6x6 destroyed). Returns 0 or -1 (see lu6). */
static int solve6(double A[36], double *B, int nrhs, double rel)
{
    int piv[6];
    double dinv[6];
    if (lu6(A, piv, dinv, rel, 0.0, NULL) != 0)
        return -1;
    lu6_solve(A, piv, dinv, B, nrhs);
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

/* ---- fast path helpers (see the top of the file) ---------------------- */

/* Newton error at (j7, R) towards (pt, Rt): e = (dJ7, vee of the skew part
 * of Rt R^T) and the trace of Rt R^T (near -3 the skew part is small too). */
static void pose_error(const double pt[3], const double Rt[9], const double j7[3],
                       const double R[9], double e[6], double *trace)
{
    double M[9];
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            M[3 * i + j] = Rt[3 * i] * R[3 * j] + Rt[3 * i + 1] * R[3 * j + 1] +
                           Rt[3 * i + 2] * R[3 * j + 2];
    e[0] = pt[0] - j7[0];
    e[1] = pt[1] - j7[1];
    e[2] = pt[2] - j7[2];
    e[3] = 0.5 * (M[7] - M[5]);
    e[4] = 0.5 * (M[2] - M[6]);
    e[5] = 0.5 * (M[3] - M[1]);
    *trace = M[0] + M[4] + M[8];
}

static int error_converged(const double e[6], double trace)
{
    return e[0] * e[0] + e[1] * e[1] + e[2] * e[2] < NEWTON_TOL * NEWTON_TOL &&
           e[3] * e[3] + e[4] * e[4] + e[5] * e[5] < NEWTON_TOL * NEWTON_TOL && trace > 2.0;
}

/* Lower bound on sigma_min(A) from lu6's factors of P A = L U in O(n^2):
 * |T^-1| <= M(T)^-1 entrywise for a triangular T and its comparison matrix
 * M(T) (|t_ii| on, -|t_ij| off the diagonal), so ||T^-1||_inf <=
 * ||M(T)^-1 (1,..,1)||_inf, one triangular solve each (Higham, Accuracy
 * and Stability, sec. 8.3); then ||A^-1||_2 <= sqrt(6) ||U^-1||_inf
 * ||L^-1||_inf. */
static double sigma_min_bound(const double lu[36], const double dinv[6])
{
    double y[6], z[6], ym = 0.0, zm = 0.0;
    for (int i = 0; i < 6; i++) {
        double t = 1.0;
        for (int j = 0; j < i; j++)
            t += fabs(lu[i * 6 + j]) * y[j];
        y[i] = t;
        ym = fmax(ym, t);
    }
    for (int i = 5; i >= 0; i--) {
        double t = 1.0;
        for (int j = i + 1; j < 6; j++)
            t += fabs(lu[i * 6 + j]) * z[j];
        z[i] = t * fabs(dinv[i]);
        zm = fmax(zm, z[i]);
    }
    return 1.0 / (sqrt(6.0) * ym * zm);
}

/* Family from the signs (sin q2, sin q5, det J6) when they are certain:
 * lu, dinv, det from lu6 of J6, whose sigma_min must be at least sig_need (and
 * FAST_SIGMA_MIN). 0 when not certain (or the map is off). */
static int certified_family(const rsp_ik_table_t *T, double s2, double s5, const double lu[36],
                            const double dinv[6], double det, double sig_need)
{
    if (!T->fam_map[0] || !(fabs(s2) >= FAST_SIN_MIN) || !(fabs(s5) >= FAST_SIN_MIN) ||
        !(det != 0.0) || !(sigma_min_bound(lu, dinv) >= fmax(sig_need, FAST_SIGMA_MIN)))
        return 0;
    return T->fam_map[(s2 > 0.0) * 4 + (s5 > 0.0) * 2 + (det > 0.0)];
}

/* The certificate at FR joints q: family (0: not certain) and signature
 * (-1: singular). */
static int family_at(const rsp_ik_table_t *T, const double q[6], double sig_need, int *sig)
{
    double c[6], s[6];
    for (int k = 0; k < 6; k++) {
        c[k] = cos(q[k]);
        s[k] = sin(q[k]);
    }
    double R6[9], j7[3], J[36];
    rsp_limb_fk6(T->model, RSP_LIMB_FR, c, s, R6, j7, J);
    int piv[6];
    double dinv[6], det;
    *sig = -1;
    if (lu6(J, piv, dinv, 1e-12, 0.0, &det) != 0)
        return 0;
    *sig = (s[1] > 0.0) * 4 + (s[4] > 0.0) * 2 + (det > 0.0);
    return certified_family(T, s[1], s[4], J, dinv, det, sig_need);
}

/* Measure the signature -> family map on random joint vectors inside the
 * limits, well inside the certain region (sigma_min bound >= 1e-3, |sin q2|,
 * |sin q5| >= 0.05), deterministic; leave it off unless every signature is
 * seen at least 4 times, always with one family, and the map is a
 * bijection. */
static void calibrate_family_map(rsp_ik_table_t *T)
{
    const rsp_model_params_t *mp = rsp_model_get_params(T->model);
    signed char map[8] = {0};
    int seen[8] = {0};
    memset(T->fam_map, 1, sizeof T->fam_map); /* placeholder: nonzero iff certain */
    uint64_t x = 0x2545F4914F6CDD1Dull;
    int ok = 1;
    for (int n = 0; n < 512 && ok; n++) {
        double q[RSP_LIMB_JOINTS] = {0};
        for (int j = 0; j < 6; j++) {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            const double u = (double)(x >> 11) / 9007199254740992.0;
            const double lo = fmax(mp->q_min[j], -M_PI), hi = fmin(mp->q_max[j], M_PI);
            q[j] = lo + u * (hi - lo);
        }
        int sig;
        if (fabs(sin(q[1])) < 0.05 || fabs(sin(q[4])) < 0.05 || !family_at(T, q, 1e-3, &sig))
            continue;
        const int fam = rsp_ik_family(T->model, RSP_LIMB_FR, q);
        if (fam < 1 || fam > 8 || (map[sig] && map[sig] != fam))
            ok = 0;
        map[sig] = (signed char)fam;
        seen[sig]++;
    }
    memset(T->fam_map, 0, sizeof T->fam_map);
    int used = 0;
    for (int k = 0; k < 8 && ok; k++) {
        if (seen[k] < 4)
            ok = 0;
        used |= 1 << map[k];
    }
    if (ok && used == 0x1fe)
        memcpy(T->fam_map, map, sizeof map);
}

/* The map depends on the model alone, so it is measured once per model
 * (keyed by its hash) and reused by later opens: an open then costs its
 * own checks only, which is what a process reopening tables (a table
 * fuzzer, a reload) pays for. */
static pthread_mutex_t fam_memo_lock = PTHREAD_MUTEX_INITIALIZER;
static struct {
    int valid;
    uint8_t hash[32];
    signed char map[8];
} fam_memo;

static void family_map_for_model(rsp_ik_table_t *T)
{
    uint8_t hash[32];
    rsp_model_hash(T->model, hash);
    if (pthread_mutex_lock(&fam_memo_lock) != 0) {
        calibrate_family_map(T); /* no memo without the lock: measure it here */
        return;
    }
    if (fam_memo.valid && !memcmp(fam_memo.hash, hash, sizeof hash)) {
        memcpy(T->fam_map, fam_memo.map, sizeof T->fam_map);
    } else {
        calibrate_family_map(T);
        memcpy(fam_memo.hash, hash, sizeof hash);
        memcpy(fam_memo.map, T->fam_map, sizeof fam_memo.map);
        fam_memo.valid = 1;
    }
    (void)pthread_mutex_unlock(&fam_memo_lock);
}

/* Constants of the fast path for the table's model. */
static void fast_path_setup(rsp_ik_table_t *T)
{
    const rsp_model_params_t *mp = rsp_model_get_params(T->model);
    const double la = sqrt(mp->link_a[0] * mp->link_a[0] + mp->link_a[1] * mp->link_a[1] +
                           mp->link_a[2] * mp->link_a[2]);
    const double lb = sqrt(mp->link_b[0] * mp->link_b[0] + mp->link_b[1] * mp->link_b[1] +
                           mp->link_b[2] * mp->link_b[2]);
    /* rho_k bounds |J7 - o_k| for joint k's origin (S, S, E, E, W, W). */
    const double rk[6] = {2 * la + lb, 2 * la + lb, la + lb, la + lb, lb, lb};
    T->rho = fmax(1.0, rk[0]);
    /* Column k of J6 is (a_k x (J7 - o_k), a_k). d/dq_j for j < k rotates it
     * rigidly (norm <= sqrt(1 + rho_k^2)); for j >= k only J7 moves
     * (norm <= rho_j). mu_k bounds |d col_k| / ||dq||_inf; ||dJ||_2 <=
     * ||dJ||_F <= sqrt(sum mu_k^2) ||dq||_inf. */
    double l2 = 0.0;
    for (int k = 0; k < 6; k++) {
        double mu = 0.0;
        for (int j = 0; j < 6; j++)
            mu += j < k ? sqrt(1.0 + rk[k] * rk[k]) : rk[j];
        l2 += mu * mu;
    }
    T->lip = sqrt(l2);
    family_map_for_model(T);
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

/* The header's record size and dimensions (names, sizes, periodicity) into
 * T's axes and strides. */
static int open_dims(rsp_ik_table_t *T, const rsp_table_header_t *h, const char *path, rsp_err_t *err)
{
    if (h->record_size != RSP_IK_TABLE_RECORD_SIZE)
        return rsp_err_set(err, RSP_EFORMAT, "%s: IK table: record size %u, expected %u", path,
                           h->record_size, RSP_IK_TABLE_RECORD_SIZE);
    if (h->ndim != 4 && h->ndim != 5)
        return rsp_err_set(err, RSP_EFORMAT, "%s: IK table: %u dimensions, expected 4 or 5", path,
                           h->ndim);
    T->nd = (int)h->ndim;
    for (int d = 0; d < T->nd; d++) {
        const rsp_table_dim_t *D = &h->dims[d];
        if (strcmp(D->name, ikt_dim_name(d)) != 0)
            return rsp_err_set(err, RSP_EFORMAT, "%s: IK table: dimension %d is '%s', expected '%s'",
                               path, d, D->name, ikt_dim_name(d));
        if (D->count < 2)
            return rsp_err_set(err, RSP_EFORMAT, "%s: IK table: dimension '%s' has %u points, need >= 2",
                               path, D->name, D->count);
        if (D->periodic && d != 3)
            return rsp_err_set(err, RSP_EFORMAT, "%s: IK table: dimension '%s' cannot be periodic",
                               path, D->name);
        if (D->periodic && !ikt_spans_2pi(D->count, D->step))
            return rsp_err_set(err, RSP_EFORMAT,
                               "%s: IK table: periodic yaw spans %.12g rad, expected 2 pi", path,
                               D->count * D->step);
        T->ax[d].min = D->min;
        T->ax[d].step = D->step;
        T->ax[d].count = D->count;
        T->ax[d].periodic = (int)D->periodic;
    }
    ikt_strides(T->nd, T->ax, T->stride);
    return 0;
}

/* The counts must match the flags actually stored (cheap next to the
 * checksum): nv valid and nr reachable points, valid fraction vf. A valid
 * record's joints must be the finite, in-limit values the build stores:
 * the lookup seeds Newton with them, and a seed far outside [-pi, pi]
 * loses the step in rounding while its sines advance. */
static int open_check_flags(rsp_ik_table_t *T, const rsp_table_header_t *h, const char *path, double nv,
                            double nr, double vf, rsp_err_t *err)
{
    const rsp_model_params_t *mp = rsp_model_get_params(T->model);
    uint64_t cv = 0, cr = 0;
    for (uint64_t i = 0; i < h->record_count; i++) {
        rsp_ik_record_t r;
        memcpy(&r, T->payload + i * RSP_IK_TABLE_RECORD_SIZE, sizeof r);
        cr += (r.flags & RSP_IKT_REACHABLE) != 0;
        if ((r.flags & RSP_IKT_VALID) != RSP_IKT_VALID)
            continue;
        cv++;
        for (int j = 0; j < 6; j++)
            if (!(r.q[j] >= mp->q_min[j] - 1e-4 && r.q[j] <= mp->q_max[j] + 1e-4))
                return rsp_err_set(err, RSP_EFORMAT, "%s: IK table: record %llu is valid with joint %d = %g outside "
                                   "its limits [%g, %g]", path, (unsigned long long)i, j + 1, (double)r.q[j],
                                   mp->q_min[j], mp->q_max[j]);
    }
    if (cv != (uint64_t)nv || cr != (uint64_t)nr ||
        fabs(vf - (double)cv / (double)h->record_count) > 1e-12)
        return rsp_err_set(err, RSP_EFORMAT, "%s: IK table: flags give %llu valid / %llu reachable "
                           "points, header says %g / %g (valid_frac %g)", path,
                           (unsigned long long)cv, (unsigned long long)cr, nv, nr, vf);
    T->n_valid = cv;
    return 0;
}

/* The header parameters of the build (record version, family, model
 * constants, counts) into T, the counts checked against the flags. */
static int open_params(rsp_ik_table_t *T, const rsp_table_header_t *h, const char *path, rsp_err_t *err)
{
    rsp_table_t *t = T->t;
    int rc;
    double fam, rv, fl, vm, nv, nr, vf;
    if ((rc = need_param(t, path, "rec_version", &rv, err)) ||
        (rc = need_param(t, path, "family", &fam, err)) ||
        (rc = need_param(t, path, "foot_length", &fl, err)) ||
        (rc = need_param(t, path, "v_max", &vm, err)) ||
        (rc = need_param(t, path, "pitch_fixed", &T->pitch_fixed, err)) ||
        (rc = need_param(t, path, "n_valid", &nv, err)) ||
        (rc = need_param(t, path, "n_reachable", &nr, err)) ||
        (rc = need_param(t, path, "valid_frac", &vf, err)))
        return rc;
    if (rv != RSP_IK_TABLE_RECORD_VERSION)
        return rsp_err_set(err, RSP_EFORMAT, "%s: IK table: record version %g, expected %d", path, rv,
                           RSP_IK_TABLE_RECORD_VERSION);
    if (!(fam >= 1 && fam <= 8 && fam == floor(fam)))
        return rsp_err_set(err, RSP_EFORMAT, "%s: IK table: family %g is not 1..8", path, fam);
    T->family = (int)fam;
    const rsp_model_params_t *mp = rsp_model_get_params(T->model);
    if (fl != mp->foot_length || vm != mp->v_max)
        return rsp_err_set(err, RSP_EMODEL,
                           "%s: IK table: foot_length/v_max %g/%g differ from the model's %g/%g", path,
                           fl, vm, mp->foot_length, mp->v_max);
    if (!is_count(nv, h->record_count) || !is_count(nr, h->record_count) || nv > nr)
        return rsp_err_set(err, RSP_EFORMAT, "%s: IK table: n_valid %g / n_reachable %g inconsistent "
                           "with %llu grid points", path, nv, nr, (unsigned long long)h->record_count);
    return open_check_flags(T, h, path, nv, nr, vf, err);
}

/* The stance-leg yaw law stored with the table, into T->law. */
static int open_yaw_law(rsp_ik_table_t *T, const rsp_table_header_t *h, const char *path, rsp_err_t *err)
{
    static const char *const lawp[] = {"yaw_valid", "yaw_c0", "yaw_c1", "yaw_c2", "yaw_c3",
                                       "yaw_ref_x", "yaw_ref_y", "yaw_ref_z", "yaw_rms",
                                       "yaw_max_res", "yaw_npts", "yaw_x0", "yaw_x1", "yaw_y0",
                                       "yaw_y1", "yaw_z0", "yaw_z1"};
    double lv[17];
    int rc;
    for (int i = 0; i < 17; i++)
        if ((rc = need_param(T->t, path, lawp[i], &lv[i], err)))
            return rc;
    if ((lv[0] != 0 && lv[0] != 1) || !is_count(lv[10], h->record_count) ||
        (lv[0] == 1 && lv[10] < 1))
        return rsp_err_set(err, RSP_EFORMAT, "%s: IK table: inconsistent yaw law (yaw_valid %g, "
                           "yaw_npts %g)", path, lv[0], lv[10]);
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
    return 0;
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
    if ((rc = open_dims(T, h, path, err)) || (rc = open_params(T, h, path, err)) ||
        (rc = open_yaw_law(T, h, path, err)))
        goto fail;
    fast_path_setup(T);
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

/* Reference Newton on q1..q6 towards (p*, R*): library FK every step, stop
 * when the error is below NEWTON_TOL. Returns 0 when converged. */
static int newton_reference(const rsp_model_t *model, const double pt[3], const double Rt[9],
                            double q[7], int *steps)
{
    for (int it = 0; it <= NEWTON_MAX_IT; it++) {
        rsp_limb_frames_t f;
        rsp_limb_fk(model, RSP_LIMB_FR, q, &f);
        double e[6], tr;
        pose_error(pt, Rt, f.j7, f.R[5], e, &tr);
        if (error_converged(e, tr))
            return 0;
        if (it == NEWTON_MAX_IT)
            break;
        double J[36];
        jac6_from_frames(&f, J);
        if (solve6(J, e, 1, 1e-9) != 0)
            return -1;
        for (int k = 0; k < 6; k++)
            q[k] += e[k];
        ++*steps;
    }
    return -1;
}

typedef struct newton_out {
    double s2, s5;  /* sin q2, sin q5 at the answer */
    double lu[36];  /* lu6 of the last Jacobian J6, taken at joints q_J ... */
    int piv[6];
    double dinv[6];
    double det;     /* ... its determinant (0: none) */
    double dq_inf;  /* ||answer - q_J||_inf */
    int steps;
} newton_out_t;

/* Fast Newton (top of the file, items 1 and 2). Returns 0 when converged. */
static int newton_fast(const rsp_ik_table_t *T, const double pt[3], const double Rt[9],
                       double q[7], newton_out_t *o)
{
    double c[6], s[6];
    for (int k = 0; k < 6; k++) {
        c[k] = cos(q[k]);
        s[k] = sin(q[k]);
    }
    o->det = 0.0;
    o->dq_inf = 0.0;
    o->steps = 0;
    for (int it = 0; it <= NEWTON_MAX_IT; it++) {
        double R6[9], j7[3], e[6], tr;
        rsp_limb_fk6(T->model, RSP_LIMB_FR, c, s, R6, j7, o->lu);
        pose_error(pt, Rt, j7, R6, e, &tr);
        const int conv = error_converged(e, tr);
        if (!conv && it == NEWTON_MAX_IT)
            return -1;
        /* Every column of J6 has a unit angular part and |linear| <= rho,
         * so max|J6| is within [1/sqrt 3, rho]: rho stands in for it. */
        if (lu6(o->lu, o->piv, o->dinv, 1e-9, T->rho, &o->det) != 0) {
            o->det = 0.0; /* near-singular: no certificate */
            if (!conv)
                return -1;
        }
        if (conv) {
            o->s2 = s[1];
            o->s5 = s[4];
            return 0;
        }
        lu6_solve(o->lu, o->piv, o->dinv, e, 1);
        double n1 = 0.0, ninf = 0.0;
        for (int k = 0; k < 6; k++) {
            const double d = e[k];
            q[k] += d;
            if (fabs(d) <= 0.05) {
                rsp_sincos_advance(&c[k], &s[k], d);
            } else {
                c[k] = cos(q[k]);
                s[k] = sin(q[k]);
            }
            n1 += fabs(d);
            ninf = fmax(ninf, fabs(d));
        }
        o->steps++;
        if (tr > 2.0 && 0.5 * T->rho * n1 * n1 + n1 * n1 * n1 <= NEWTON_TOL) {
            o->s2 = s[1];
            o->s5 = s[4];
            o->dq_inf = ninf;
            return 0;
        }
    }
    return -1;
}

/* Enclosing cell of c: lower/upper indices and weights per dimension. */
static int locate_cell(const rsp_ik_table_t *T, const double c[IKT_MAX_DIMS],
                       uint64_t i0[IKT_MAX_DIMS], uint64_t i1[IKT_MAX_DIMS],
                       double w[IKT_MAX_DIMS], rsp_err_t *err)
{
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
                                   ikt_dim_name(d), c[d], a->min, a->min + hi * a->step);
            u = u < 0.0 ? 0.0 : (u > hi ? hi : u);
            uint64_t i = (uint64_t)u;
            if (i > a->count - 2)
                i = a->count - 2;
            i0[d] = i;
            i1[d] = i + 1;
            w[d] = u - (double)i;
        }
    }
    return 0;
}

int rsp_ik_table_lookup(const rsp_ik_table_t *T, rsp_limb_t limb, const rsp_foot_pose_t *pose,
                        double foot_yaw, double q_out[RSP_LIMB_JOINTS], rsp_err_t *err)
{
    return rsp_ik_table_lookup_ex(T, limb, pose, foot_yaw, 0, q_out, NULL, err);
}

/* The pose in FR terms (*fr), checked against the table's fixed roll and,
 * for a 4-D table, its fixed pitch. */
static inline int lookup_fr_pose(const rsp_ik_table_t *T, rsp_limb_t limb, const rsp_foot_pose_t *pose,
                                 rsp_foot_pose_t *fr, rsp_err_t *err)
{
    rsp_mirror_pose(limb, pose, fr);
    if (fabs(fr->roll) > RSP_IK_TABLE_ANGLE_TOL)
        return rsp_err_set(err, RSP_ERANGE, "IK table lookup: roll %.4g outside the table (0)",
                           fr->roll);
    if (T->nd == 4 && fabs(fr->pitch - T->pitch_fixed) > RSP_IK_TABLE_ANGLE_TOL)
        return rsp_err_set(err, RSP_ERANGE, "IK table lookup: pitch %.4g outside the table (%g)",
                           fr->pitch, T->pitch_fixed);
    return 0;
}

/* The 2^nd corner records of the cell (i0, i1, w) and their weights:
 * addresses first, and their cache lines requested before the target
 * rotation is computed (the table is much larger than the caches; the
 * misses then overlap). Returns the corner count. */
static inline int lookup_corners(const rsp_ik_table_t *T, const uint64_t i0[IKT_MAX_DIMS],
                                 const uint64_t i1[IKT_MAX_DIMS], const double w[IKT_MAX_DIMS],
                                 const unsigned char *rec[1 << IKT_MAX_DIMS], double wk[1 << IKT_MAX_DIMS])
{
    const int nc = 1 << T->nd;
    for (int k = 0; k < nc; k++) {
        uint64_t flat = 0;
        double wt = 1.0;
        for (int d = 0; d < T->nd; d++) {
            const int b = (k >> (T->nd - 1 - d)) & 1;
            flat += (b ? i1[d] : i0[d]) * T->stride[d];
            wt *= b ? w[d] : 1.0 - w[d];
        }
        rec[k] = T->payload + flat * RSP_IK_TABLE_RECORD_SIZE;
        wk[k] = wt;
        __builtin_prefetch(rec[k]);
        __builtin_prefetch(rec[k] + RSP_IK_TABLE_RECORD_SIZE - 1);
    }
    return nc;
}

/* The seed: multilinear interpolation over the nc corners (all must be
 * VALID) added into q; roll joints (q1, q3, q5) unwrapped relative to
 * corner 0 so a +-pi crossing interpolates. */
static inline int lookup_interpolate(const rsp_ik_table_t *T, const rsp_foot_pose_t *fr,
                                     const unsigned char *const rec[], const double wk[], int nc,
                                     double q[RSP_LIMB_JOINTS], rsp_err_t *err)
{
    double q0[6] = {0};
    for (int k = 0; k < nc; k++) {
        rsp_ik_record_t r;
        memcpy(&r, rec[k], sizeof r);
        if ((r.flags & RSP_IKT_VALID) != RSP_IKT_VALID)
            return rsp_err_set(err, RSP_EUNREACHABLE,
                               "IK table lookup: pose (%.4f, %.4f, %.4f, yaw %.4f) is in a cell "
                               "with a corner not valid for family %d (flags 0x%x)",
                               fr->j7[0], fr->j7[1], fr->j7[2], fr->yaw, T->family, r.flags);
        for (int j = 0; j < 6; j++) {
            double v = r.q[j];
            if (k == 0)
                q0[j] = v;
            else if (!(j & 1))
                v = q0[j] + ikt_wrap_angle(v - q0[j]);
            q[j] += wk[k] * v;
        }
    }
    return 0;
}

/* Newton from the seed in q towards (fr, Rt) and the family check of its
 * answer (*check: how the family was decided). Returns whether q is a
 * solution of the table's family. */
static inline int lookup_refine(const rsp_ik_table_t *T, const rsp_foot_pose_t *fr, const double Rt[9],
                                int reference, double q[RSP_LIMB_JOINTS], newton_out_t *no, int *check)
{
    no->steps = 0;
    int ok = reference ? newton_reference(T->model, fr->j7, Rt, q, &no->steps) == 0
                       : newton_fast(T, fr->j7, Rt, q, no) == 0;
    *check = RSP_IK_FAMILY_COMPUTED;
    if (ok) {
        q[0] = ikt_wrap_angle(q[0]);
        q[2] = ikt_wrap_angle(q[2]);
        q[4] = ikt_wrap_angle(q[4]);
        int fam = reference ? 0 : certified_family(T, no->s2, no->s5, no->lu, no->dinv, no->det,
                                                   2.0 * T->lip * no->dq_inf);
        if (fam)
            *check = RSP_IK_FAMILY_CERTIFIED;
        else
            fam = rsp_ik_family(T->model, RSP_LIMB_FR, q);
        ok = fam == T->family;
    }
    return ok;
}

/* Newton left the family (or stalled): the analytic solution of the
 * family nearest the interpolated seed, into q[0..5]. */
static inline int lookup_nearest_solution(const rsp_ik_table_t *T, const rsp_foot_pose_t *fr,
                                          const double seed[6], double q[RSP_LIMB_JOINTS], rsp_err_t *err)
{
    rsp_ik_result_t res;
    rsp_ik_solve_raw(T->model, RSP_LIMB_FR, fr, NAN, &res);
    int best = -1;
    double bd = INFINITY;
    for (int s = 0; s < res.count; s++) {
        if (res.sol[s].family != T->family)
            continue;
        const double dmax = ikt_joint_dist(res.sol[s].q, seed);
        if (dmax < bd)
            bd = dmax, best = s;
    }
    if (best < 0)
        return rsp_err_set(err, RSP_EUNREACHABLE,
                           "IK table lookup: family %d has no solution at (%.4f, %.4f, %.4f, "
                           "yaw %.4f)", T->family, fr->j7[0], fr->j7[1], fr->j7[2], fr->yaw);
    memcpy(q, res.sol[best].q, 6 * sizeof q[0]);
    return 0;
}

int rsp_ik_table_lookup_ex(const rsp_ik_table_t *T, rsp_limb_t limb, const rsp_foot_pose_t *pose,
                           double foot_yaw, unsigned flags, double q_out[RSP_LIMB_JOINTS],
                           rsp_ik_lookup_stats_t *stats, rsp_err_t *err)
{
    if (stats)
        memset(stats, 0, sizeof *stats);
    if (!T || !pose || !q_out || (unsigned)limb >= RSP_NUM_LIMBS)
        return rsp_err_set(err, RSP_EINVAL, "rsp_ik_table_lookup: bad argument");
    if (!isfinite(pose->j7[0]) || !isfinite(pose->j7[1]) || !isfinite(pose->j7[2]) ||
        !isfinite(pose->yaw) || !isfinite(pose->pitch) || !isfinite(pose->roll) || isinf(foot_yaw))
        return rsp_err_set(err, RSP_EINVAL, "rsp_ik_table_lookup: non-finite pose");
    rsp_foot_pose_t fr;
    int rc = lookup_fr_pose(T, limb, pose, &fr, err);
    if (rc)
        return rc;
    const double c[IKT_MAX_DIMS] = {fr.j7[0], fr.j7[1], fr.j7[2], fr.yaw, fr.pitch};
    uint64_t i0[IKT_MAX_DIMS], i1[IKT_MAX_DIMS];
    double w[IKT_MAX_DIMS];
    if ((rc = locate_cell(T, c, i0, i1, w, err)))
        return rc;
    const unsigned char *rec[1 << IKT_MAX_DIMS];
    double wk[1 << IKT_MAX_DIMS];
    const int nc = lookup_corners(T, i0, i1, w, rec, wk);
    const int reference = (flags & RSP_IK_LOOKUP_REFERENCE) != 0;
    double Rt[9];
    rsp_link6_rotation(fr.yaw, fr.pitch, fr.roll, Rt);
    double q[RSP_LIMB_JOINTS] = {0};
    if ((rc = lookup_interpolate(T, &fr, rec, wk, nc, q, err)))
        return rc;
    double seed[6];
    memcpy(seed, q, sizeof seed);
    newton_out_t no;
    int check;
    const int ok = lookup_refine(T, &fr, Rt, reference, q, &no, &check);
    if (stats)
        stats->newton_steps = no.steps;
    if (!ok) {
        check = RSP_IK_FAMILY_SOLVED;
        if ((rc = lookup_nearest_solution(T, &fr, seed, q, err)))
            return rc;
    }
    if (stats)
        stats->family_check = check;
    q[6] = isnan(foot_yaw) ? 0.0 : ikt_wrap_angle(fr.yaw - rsp_mirror_yaw(limb, foot_yaw));
    if (!rsp_within_limits(T->model, q))
        return rsp_err_set(err, RSP_EUNREACHABLE,
                           "IK table lookup: family %d solution at (%.4f, %.4f, %.4f, yaw %.4f) "
                           "is outside the joint limits", T->family, fr.j7[0], fr.j7[1], fr.j7[2],
                           fr.yaw);
    rsp_mirror_joints(limb, q, q_out);
    return 0;
}

int rsp_ik_table_fast_family(const rsp_ik_table_t *T, const double q[RSP_LIMB_JOINTS])
{
    int sig;
    return (T && q) ? family_at(T, q, 0.0, &sig) : 0;
}
