/* ZMP preview control on the cart-table model (Ha & Byl sec. II.B, eq. (1);
 * Kajita et al., ICRA 2003; Katayama et al., Int. J. Control 1985).
 *
 * Cart-table (one horizontal axis; the two axes are independent):
 *   p = x - (z_c / g) xdd                                   (eq. (1))
 * with state x = (x, xd, xdd) and input u = the COM jerk, discretised
 * exactly for a piecewise-constant jerk over the sample time dt:
 *   x(k+1) = A x(k) + B u(k),  p(k) = C x(k),
 *   A = [1 dt dt^2/2; 0 1 dt; 0 0 1], B = [dt^3/6; dt^2/2; dt],
 *   C = [1 0 -z_c/g].
 * Augmented (Katayama) system on (e(k), dx(k)) with e = p - p_ref and
 * dx(k) = x(k) - x(k-1): At = [1 CA; 0 A], Bt = [CB; B], cost
 * sum Qe e^2 + R du^2. The discrete algebraic Riccati equation
 *   P = At' P At - At' P Bt (R + Bt' P Bt)^-1 Bt' P At + Qt,
 *   Qt = diag(Qe, 0, 0, 0),
 * is solved by the structure-preserving doubling algorithm (quadratic
 * convergence; Chu et al. 2004) in long double (the equation is
 * ill-conditioned: P ~ 1e5 for R = 1e-6, and double precision stalls near
 * 1e-9), iterated until the relative change is below 1e-17; its residual
 * (relative to max |P|) is reported, about 1e-12 with the defaults. Gains, with
 * S = R + Bt' P Bt:
 *   [Gi Gx] = S^-1 Bt' P At          (Gi on the error, Gx on the state),
 *   Ac = At - Bt [Gi Gx],
 *   X(1) = -Ac' P It, Gp(1) = -Gi,
 *   Gp(j) = S^-1 Bt' X(j-1), X(j) = Ac' X(j-1)    (j = 2..N),
 * It = (1, 0, 0, 0)'. Control law (the sum form of the same controller):
 *   u(k) = -Gi sum_{i<=k} e(i) - Gx x(k) - sum_{j=1..N} Gp(j) p_ref(k+j).
 * The sum form is the optimal increment law summed from the start;
 * rsp_preview_reset adds the constant that the summation leaves (it depends
 * on the start and on the reference in the first preview window), so
 * starting at rest under a constant reference gives u = 0. Closed-loop poles are the eigenvalues
 * of Ac. Gains are computed once (rsp_preview_create); one control step
 * allocates nothing. Note that the ZMP moves before a reference step (the
 * preview anticipates it by up to the horizon). */
#ifndef RSP_PREVIEW_H
#define RSP_PREVIEW_H

#include "rsp/rsp_error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct rsp_preview_params {
    double z_c;      /* COM height, m (default 0.5475: the model's COM above the sole at N1) */
    double g;        /* m/s^2 (default 9.81) */
    double dt;       /* s (default 0.005) */
    double q_e;      /* weight on the ZMP error (default 1.0) */
    double r;        /* weight on the jerk increment (default 1e-6) */
    double horizon;  /* preview time, s (default 1.6): N = round(horizon / dt) */
} rsp_preview_params_t;

void rsp_preview_params_default(rsp_preview_params_t *p);

typedef struct rsp_preview rsp_preview_t;

/* Validate the parameters and compute the gains. Returns 0, RSP_EINVAL (a
 * bad parameter, named in err), RSP_ENOCONVERGE (the Riccati iteration did
 * not converge), RSP_ENOMEM. */
int rsp_preview_create(const rsp_preview_params_t *params, rsp_preview_t **out, rsp_err_t *err);
void rsp_preview_destroy(rsp_preview_t *pc);

typedef struct rsp_preview_info {
    int n_preview;          /* N */
    int riccati_iterations; /* doubling steps */
    double riccati_residual;/* max abs entry of the DARE residual, relative to max |P| */
    double max_pole_abs;    /* largest |eigenvalue| of Ac (< 1: stable) */
    double gi;              /* integral gain */
    double gx[3];           /* state gains on (x, xd, xdd) */
    double seconds;         /* time to compute the gains */
} rsp_preview_info_t;

void rsp_preview_get_info(const rsp_preview_t *pc, rsp_preview_info_t *info);
/* Preview gains Gp(1..N) (pointer valid for the controller's life). */
const double *rsp_preview_gains(const rsp_preview_t *pc);
/* The discrete model (A row-major 3x3, B, C) for tests and simulators. */
void rsp_preview_model(const rsp_preview_t *pc, double A[9], double B[3], double C[3]);

/* One axis' controller state: x, xd, xdd, the error sum and the constant of
 * the summed law for the starting point. */
typedef struct rsp_preview_state {
    double x[3];
    double e_sum;
    double u0;
} rsp_preview_state_t;

/* Start at rest at position x0 (ZMP x0) with the jerk 0 before the start.
 * ref: the first N reference values p_ref(0..N-1), or NULL for a constant
 * x0. The summed law needs them: summing the optimal increment law from
 * k = 0 leaves the constant Gx x(-1) + sum_j Gp(j) p_ref(j-1), and only with
 * it is the controller the optimum (test_zmp_opt checks this against the
 * finite-horizon solution to rounding). */
void rsp_preview_reset(const rsp_preview_t *pc, rsp_preview_state_t *s, double x0, const double *ref);

/* One step: ref[0..N] holds p_ref(k) .. p_ref(k+N) (N+1 values); returns the
 * jerk u(k) and advances the state to k+1. zmp (may be NULL) receives p(k),
 * the ZMP before the step. No allocation, no failure for finite input. */
double rsp_preview_step(const rsp_preview_t *pc, rsp_preview_state_t *s, const double *ref, double *zmp);

#ifdef __cplusplus
}
#endif
#endif
