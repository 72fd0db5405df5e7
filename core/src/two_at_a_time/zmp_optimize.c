/* Finite-horizon ZMP optimisation with CHOLMOD (rsp_zmp_opt.h). */
#include "rsp/rsp_zmp_opt.h"
#include "rsp/rsp_clock.h"

#include <cholmod.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define KKT_DELTA 1e-9
#define NV 7 /* per step: x (3), u (1), lambda (3) */

/* Index helpers for step k: x_k = 7k + 0..2, u_k = 7k + 3, lambda_k = 7k + 4..6
 * (lambda_0 for x_0 = x_init, lambda_{k+1} for x_{k+1} = A x_k + B u_k). */
static int ix(int k, int i) { return NV * k + i; }
static int iu(int k) { return NV * k + 3; }
static int il(int k, int i) { return NV * k + 4 + i; }

static void put(cholmod_triplet *T, int r, int c, double v)
{
    if (v == 0.0)
        return;
    if (r < c) { /* lower triangle only (stype -1) */
        const int t = r;
        r = c;
        c = t;
    }
    const size_t k = T->nnz++;
    ((int *)T->i)[k] = r;
    ((int *)T->j)[k] = c;
    ((double *)T->x)[k] = v;
}

/* The cart-table model (x_{k+1} = A x_k + B u_k, p_k = C x_k) and the
 * weights of one solve. */
typedef struct opt_model {
    double A[3][3], B[3], C[3];
    double qe, R;
} opt_model_t;

/* The solve's CHOLMOD state and objects (NULL until made). */
typedef struct opt_work {
    cholmod_common c;
    cholmod_triplet *T, *T0; /* the regularised and the exact KKT */
    cholmod_dense *b, *z;
    cholmod_sparse *K, *K0;
    cholmod_factor *L;
} opt_work_t;

/* The arguments, the model parameters and the reference. */
static int opt_check(const rsp_preview_params_t *p, int n, const double *ref, double x0, rsp_err_t *err)
{
    if (!p || !ref || n < 2 || n > 2000000 || !isfinite(x0))
        return rsp_err_set(err, RSP_EINVAL, "zmp opt: NULL reference, %d samples (2..2e6) or bad x0", n);
    if (!(p->z_c > 0.01 && p->z_c <= 10.0) || !(p->g > 0.1 && p->g <= 100.0) || !(p->dt >= 1e-4 && p->dt <= 0.1) ||
        !(p->q_e > 0.0 && p->q_e <= 1e12) || !(p->r > 0.0 && p->r <= 1e12))
        return rsp_err_set(err, RSP_EINVAL, "zmp opt: z_c %g, g %g, dt %g, Qe %g or R %g out of range", p->z_c, p->g,
                           p->dt, p->q_e, p->r);
    for (int k = 0; k < n; k++)
        if (!isfinite(ref[k]))
            return rsp_err_set(err, RSP_EINVAL, "zmp opt: reference sample %d is not finite", k);
    return RSP_OK;
}

/* Assemble H (objective, as 1/2 z'Hz - f'z), E (constraints) and -delta I
 * into T (delta = KKT_DELTA, with the right-hand side b) and T0 (delta = 0). */
static void kkt_assemble(opt_work_t *w, const opt_model_t *md, int n, const double *ref, double x0)
{
    const double(*A)[3] = md->A;
    const double *B = md->B, *C = md->C;
    const double qe = md->qe, R = md->R;
    double *bx = (double *)w->b->x;
    for (int pass = 0; pass < 2; pass++) {
        cholmod_triplet *M = pass ? w->T0 : w->T;
        const double delta = pass ? 0.0 : KKT_DELTA;
        for (int k = 0; k < n; k++) {
            for (int i = 0; i < 3; i++)
                for (int j = 0; j <= i; j++)
                    put(M, ix(k, i), ix(k, j), 2.0 * qe * C[i] * C[j] + (i == j ? delta : 0.0));
            if (pass == 0)
                for (int i = 0; i < 3; i++)
                    bx[ix(k, i)] = 2.0 * qe * C[i] * ref[k];
            /* (u_k - u_{k-1})^2 for k = 0..n-1 (u_{-1} = 0); u_{n-1} has no successor. */
            put(M, iu(k), iu(k), 2.0 * R * (k + 1 < n ? 2.0 : 1.0) + delta);
            if (k > 0)
                put(M, iu(k), iu(k - 1), -2.0 * R);
            /* Constraint rows. lambda_0: x_0 = x_init; lambda_{k}: x_k - A x_{k-1} - B u_{k-1} = 0. */
            for (int i = 0; i < 3; i++) {
                put(M, il(k, i), ix(k, i), 1.0);
                if (k > 0) {
                    for (int j = 0; j < 3; j++)
                        put(M, il(k, i), ix(k - 1, j), -A[i][j]);
                    put(M, il(k, i), iu(k - 1), -B[i]);
                }
                if (delta > 0.0)
                    put(M, il(k, i), il(k, i), -delta);
                if (pass == 0)
                    bx[il(k, i)] = k == 0 ? (i == 0 ? x0 : 0.0) : 0.0;
            }
        }
    }
}

/* LDL' of the regularised KKT and the first solve. */
static int kkt_factor_solve(opt_work_t *w, rsp_err_t *err)
{
    cholmod_common *c = &w->c;
    w->K = cholmod_triplet_to_sparse(w->T, 0, c);
    w->K0 = cholmod_triplet_to_sparse(w->T0, 0, c);
    if (!w->K || !w->K0)
        return rsp_err_set(err, RSP_ENOMEM, "zmp opt: out of memory building the KKT matrix");
    w->L = cholmod_analyze(w->K, c);
    if (!w->L || !cholmod_factorize(w->K, w->L, c) || c->status != CHOLMOD_OK)
        return rsp_err_set(err, RSP_ENOCONVERGE, "zmp opt: CHOLMOD could not factorise the KKT matrix (status %d)",
                           c->status);
    w->z = cholmod_solve(CHOLMOD_A, w->L, w->b, c);
    if (!w->z)
        return rsp_err_set(err, RSP_ENOMEM, "zmp opt: CHOLMOD solve failed");
    return RSP_OK;
}

/* Iterative refinement against the exact KKT (delta = 0): *refine steps,
 * *res the max abs residual of the last. */
static int kkt_refine(opt_work_t *w, int N, int *refine, double *res, rsp_err_t *err)
{
    cholmod_common *c = &w->c;
    for (; *refine < 10; (*refine)++) {
        cholmod_dense *r = cholmod_copy_dense(w->b, c);
        if (!r)
            return rsp_err_set(err, RSP_ENOMEM, "zmp opt: out of memory");
        double one[2] = {1, 0}, mone[2] = {-1, 0};
        cholmod_sdmult(w->K0, 0, mone, one, w->z, r, c); /* r = b - K0 z */
        *res = 0.0;
        for (int i = 0; i < N; i++)
            *res = fmax(*res, fabs(((double *)r->x)[i]));
        if (*res < 1e-13 || *refine == 9) {
            cholmod_free_dense(&r, c);
            break;
        }
        cholmod_dense *dz = cholmod_solve(CHOLMOD_A, w->L, r, c);
        cholmod_free_dense(&r, c);
        if (!dz)
            return rsp_err_set(err, RSP_ENOMEM, "zmp opt: CHOLMOD solve failed");
        for (int i = 0; i < N; i++)
            ((double *)w->z->x)[i] += ((double *)dz->x)[i];
        cholmod_free_dense(&dz, c);
    }
    return RSP_OK;
}

/* The answer's states, ZMP and cost, and the solve's figures. */
static void opt_outputs(opt_work_t *w, const opt_model_t *md, int n, const double *ref, double (*x_out)[3],
                        double *zmp_out, rsp_zmp_opt_info_t *info, int refine, double res)
{
    const double *C = md->C;
    const double qe = md->qe, R = md->R;
    const double *zx = (const double *)w->z->x;
    double cost = 0.0, uprev = 0.0;
    for (int k = 0; k < n; k++) {
        const double pz = C[0] * zx[ix(k, 0)] + C[1] * zx[ix(k, 1)] + C[2] * zx[ix(k, 2)];
        const double u = zx[iu(k)];
        cost += qe * (pz - ref[k]) * (pz - ref[k]) + R * (u - uprev) * (u - uprev);
        uprev = u;
        if (x_out)
            for (int i = 0; i < 3; i++)
                x_out[k][i] = zx[ix(k, i)];
        if (zmp_out)
            zmp_out[k] = pz;
    }
    if (info) {
        info->unknowns = NV * n;
        info->nnz_kkt = (long)cholmod_nnz(w->K, &w->c);
        info->nnz_factor = (long)(w->c.lnz);
        info->refinements = refine;
        info->kkt_residual = res;
        info->cost = cost;
    }
}

int rsp_zmp_optimize(const rsp_preview_params_t *p, int n, const double *ref, double x0, double (*x_out)[3],
                     double *zmp_out, rsp_zmp_opt_info_t *info, rsp_err_t *err)
{
    const double t0 = rsp_clock_s();
    int rc = opt_check(p, n, ref, x0, err);
    if (rc)
        return rc;
    const double dt = p->dt;
    const opt_model_t md = {{{1, dt, dt * dt / 2}, {0, 1, dt}, {0, 0, 1}},
                            {dt * dt * dt / 6, dt * dt / 2, dt},
                            {1, 0, -p->z_c / p->g},
                            p->q_e,
                            p->r};
    const int N = NV * n;
    opt_work_t w = {0};
    cholmod_start(&w.c);
    w.c.supernodal = CHOLMOD_SIMPLICIAL;
    w.c.final_ll = 0; /* LDL' of the quasi-definite KKT */
    w.c.print = 0;
    int refine = 0;
    double res = INFINITY;
    const size_t maxnz = (size_t)n * 40;
    w.T = cholmod_allocate_triplet((size_t)N, (size_t)N, maxnz, -1, CHOLMOD_REAL, &w.c);
    w.T0 = cholmod_allocate_triplet((size_t)N, (size_t)N, maxnz, -1, CHOLMOD_REAL, &w.c);
    w.b = cholmod_zeros((size_t)N, 1, CHOLMOD_REAL, &w.c);
    if (!w.T || !w.T0 || !w.b) {
        rc = rsp_err_set(err, RSP_ENOMEM, "zmp opt: out of memory for %d unknowns", N);
        goto out;
    }
    kkt_assemble(&w, &md, n, ref, x0);
    if ((rc = kkt_factor_solve(&w, err)) || (rc = kkt_refine(&w, N, &refine, &res, err)))
        goto out;
    opt_outputs(&w, &md, n, ref, x_out, zmp_out, info, refine, res);
    if (!(res < 1e-8))
        rc = rsp_err_set(err, RSP_ENOCONVERGE, "zmp opt: KKT residual %g after refinement", res);
out:
    cholmod_free_dense(&w.z, &w.c);
    cholmod_free_dense(&w.b, &w.c);
    cholmod_free_factor(&w.L, &w.c);
    cholmod_free_sparse(&w.K, &w.c);
    cholmod_free_sparse(&w.K0, &w.c);
    cholmod_free_triplet(&w.T, &w.c);
    cholmod_free_triplet(&w.T0, &w.c);
    cholmod_finish(&w.c);
    if (info)
        info->seconds = rsp_clock_s() - t0;
    return rc;
}
