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

int rsp_zmp_optimize(const rsp_preview_params_t *p, int n, const double *ref, double x0, double (*x_out)[3],
                     double *zmp_out, rsp_zmp_opt_info_t *info, rsp_err_t *err)
{
    const double t0 = rsp_clock_s();
    if (!p || !ref || n < 2 || n > 2000000 || !isfinite(x0))
        return rsp_err_set(err, RSP_EINVAL, "zmp opt: NULL reference, %d samples (2..2e6) or bad x0", n);
    if (!(p->z_c > 0.01 && p->z_c <= 10.0) || !(p->g > 0.1 && p->g <= 100.0) || !(p->dt >= 1e-4 && p->dt <= 0.1) ||
        !(p->q_e > 0.0 && p->q_e <= 1e12) || !(p->r > 0.0 && p->r <= 1e12))
        return rsp_err_set(err, RSP_EINVAL, "zmp opt: z_c %g, g %g, dt %g, Qe %g or R %g out of range", p->z_c, p->g,
                           p->dt, p->q_e, p->r);
    for (int k = 0; k < n; k++)
        if (!isfinite(ref[k]))
            return rsp_err_set(err, RSP_EINVAL, "zmp opt: reference sample %d is not finite", k);
    const double dt = p->dt;
    const double A[3][3] = {{1, dt, dt * dt / 2}, {0, 1, dt}, {0, 0, 1}};
    const double B[3] = {dt * dt * dt / 6, dt * dt / 2, dt};
    const double C[3] = {1, 0, -p->z_c / p->g};
    const double qe = p->q_e, R = p->r;
    const int N = NV * n;
    cholmod_common c;
    cholmod_start(&c);
    c.supernodal = CHOLMOD_SIMPLICIAL;
    c.final_ll = 0; /* LDL' of the quasi-definite KKT */
    c.print = 0;
    int rc = RSP_OK;
    const size_t maxnz = (size_t)n * 40;
    cholmod_triplet *T = cholmod_allocate_triplet((size_t)N, (size_t)N, maxnz, -1, CHOLMOD_REAL, &c);
    cholmod_triplet *T0 = cholmod_allocate_triplet((size_t)N, (size_t)N, maxnz, -1, CHOLMOD_REAL, &c);
    cholmod_dense *b = cholmod_zeros((size_t)N, 1, CHOLMOD_REAL, &c);
    cholmod_sparse *K = NULL, *K0 = NULL;
    cholmod_factor *L = NULL;
    cholmod_dense *z = NULL;
    if (!T || !T0 || !b) {
        rc = rsp_err_set(err, RSP_ENOMEM, "zmp opt: out of memory for %d unknowns", N);
        goto out;
    }
    /* Assemble H (objective, as 1/2 z'Hz - f'z), E (constraints) and -delta I. */
    double *bx = (double *)b->x;
    for (int pass = 0; pass < 2; pass++) {
        cholmod_triplet *M = pass ? T0 : T;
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
    K = cholmod_triplet_to_sparse(T, 0, &c);
    K0 = cholmod_triplet_to_sparse(T0, 0, &c);
    if (!K || !K0) {
        rc = rsp_err_set(err, RSP_ENOMEM, "zmp opt: out of memory building the KKT matrix");
        goto out;
    }
    L = cholmod_analyze(K, &c);
    if (!L || !cholmod_factorize(K, L, &c) || c.status != CHOLMOD_OK) {
        rc = rsp_err_set(err, RSP_ENOCONVERGE, "zmp opt: CHOLMOD could not factorise the KKT matrix (status %d)",
                         c.status);
        goto out;
    }
    z = cholmod_solve(CHOLMOD_A, L, b, &c);
    if (!z) {
        rc = rsp_err_set(err, RSP_ENOMEM, "zmp opt: CHOLMOD solve failed");
        goto out;
    }
    /* Iterative refinement against the exact KKT (delta = 0). */
    int refine = 0;
    double res = INFINITY;
    for (; refine < 10; refine++) {
        cholmod_dense *r = cholmod_copy_dense(b, &c);
        if (!r) {
            rc = rsp_err_set(err, RSP_ENOMEM, "zmp opt: out of memory");
            goto out;
        }
        double one[2] = {1, 0}, mone[2] = {-1, 0};
        cholmod_sdmult(K0, 0, mone, one, z, r, &c); /* r = b - K0 z */
        res = 0.0;
        for (int i = 0; i < N; i++)
            res = fmax(res, fabs(((double *)r->x)[i]));
        if (res < 1e-13 || refine == 9) {
            cholmod_free_dense(&r, &c);
            break;
        }
        cholmod_dense *dz = cholmod_solve(CHOLMOD_A, L, r, &c);
        cholmod_free_dense(&r, &c);
        if (!dz) {
            rc = rsp_err_set(err, RSP_ENOMEM, "zmp opt: CHOLMOD solve failed");
            goto out;
        }
        for (int i = 0; i < N; i++)
            ((double *)z->x)[i] += ((double *)dz->x)[i];
        cholmod_free_dense(&dz, &c);
    }
    {
        const double *zx = (const double *)z->x;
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
            info->unknowns = N;
            info->nnz_kkt = (long)cholmod_nnz(K, &c);
            info->nnz_factor = (long)(c.lnz);
            info->refinements = refine;
            info->kkt_residual = res;
            info->cost = cost;
        }
    }
    if (!(res < 1e-8))
        rc = rsp_err_set(err, RSP_ENOCONVERGE, "zmp opt: KKT residual %g after refinement", res);
out:
    cholmod_free_dense(&z, &c);
    cholmod_free_dense(&b, &c);
    cholmod_free_factor(&L, &c);
    cholmod_free_sparse(&K, &c);
    cholmod_free_sparse(&K0, &c);
    cholmod_free_triplet(&T, &c);
    cholmod_free_triplet(&T0, &c);
    cholmod_finish(&c);
    if (info)
        info->seconds = rsp_clock_s() - t0;
    return rc;
}
