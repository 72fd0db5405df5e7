/* Finite-horizon ZMP optimisation with CHOLMOD (issue 4 sec. 3): the
 * preview controller's tracking cost over the whole horizon, solved exactly
 * as one sparse system, to check preview control against (Kajita et al.
 * 2003 with a known, finite reference) and as an offline planner option.
 *
 * Problem (one axis, the cart-table model of rsp_preview.h):
 *   min  sum_{k=0..K-1} Qe (C x_k - p_ref,k)^2 + R sum_{k=0..K-1} (u_k - u_{k-1})^2
 *   s.t. x_{k+1} = A x_k + B u_k (k = 0..K-2), x_0 = (x0, 0, 0), u_{-1} = 0,
 * i.e. the preview controller's cost (ZMP error and jerk increment) with the
 * whole reference known. Variables interleave per step (x_k, u_k, lambda_k),
 * so the KKT matrix
 *   [H + delta I  E'; E  -delta I]
 * is banded (half-bandwidth 8). H is only semi-definite (the ZMP error sees
 * one direction of the state), so both blocks are regularised: with
 * delta = 1e-9 the matrix is quasi-definite, and CHOLMOD's simplicial LDL'
 * factorises it under any ordering (AMD) without pivoting (Vanderbei
 * 1995); iterative refinement against the exact KKT (delta = 0) then
 * removes the regularisation to rounding. */
#ifndef RSP_ZMP_OPT_H
#define RSP_ZMP_OPT_H

#include "rsp/rsp_preview.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct rsp_zmp_opt_info {
    int unknowns;        /* KKT dimension */
    long nnz_kkt;        /* stored entries (lower triangle) */
    long nnz_factor;     /* entries of L */
    int refinements;     /* iterative-refinement steps */
    double kkt_residual; /* max abs residual of the exact KKT system at the answer */
    double cost;         /* the objective at the answer */
    double seconds;      /* whole solve */
} rsp_zmp_opt_info_t;

/* ref[0..n-1]: p_ref at k dt (n >= 2, finite, n <= 2e6). x_out (n rows of x,
 * xd, xdd) and zmp_out (n) may be NULL. params: z_c, g, dt, q_e, r as for the
 * preview controller (horizon unused). Returns 0, RSP_EINVAL, RSP_ENOMEM,
 * RSP_ENOCONVERGE (the factorisation failed). */
int rsp_zmp_optimize(const rsp_preview_params_t *params, int n, const double *ref, double x0,
                     double (*x_out)[3], double *zmp_out, rsp_zmp_opt_info_t *info, rsp_err_t *err);

#ifdef __cplusplus
}
#endif
#endif
