/* Shared by `rsp-figures zmp` (Fig. 7) and `rsp-figures compare` (Fig. 12):
 * the step-length grid, the gait parameters of a timing rule, the IK table
 * of the gait's family and the need sweep with its progress line. */
#ifndef RSP_FIGURES_ZMP_COMMON_H
#define RSP_FIGURES_ZMP_COMMON_H

#include "rsp/rsp_zmp_sweep.h"

#define ZMP_GRID_MAX 64
#define ZMP_PAPER_MIN_NEED 1.1 /* rad/s, Fig. 7's minimum (sec. III.A) */
#define ZMP_PAPER_MIN_L 0.1    /* m, "a step length of about 0.1 m" */

/* Step lengths 0.02..0.34 m, step 0.01 m (quick: 0.04 m), each computed as
 * 0.02 + i step (no accumulated drift). Returns the count. */
int zmp_grid(int quick, double L[ZMP_GRID_MAX], double *step);

/* rsp_zmp_gait_params_default with the rule's default timing
 * (rsp_zmp_timing_default), its step height set to the legs'. */
void zmp_base_params(rsp_zmp_gait_params_t *P, rsp_zmp_timing_rule_t rule);

/* Plan samples that a sweep of P over L[0..n-1] needs (steady cycles,
 * standing start and stop, at the preview's dt), with a margin. */
int zmp_capacity(const rsp_zmp_gait_params_t *P, const double *L, int n, int *cap, rsp_err_t *err);

/* Open DIR/ik_familyF.rspt for P's family; NULL after printing why and how
 * to build it. */
rsp_ik_table_t *zmp_open_table(const char *prog, const rsp_model_t *m, const char *tables, int family);

/* rsp_zmp_need_sweep with a progress line on stderr; 0 or -1 (printed). */
int zmp_sweep(const char *prog, rsp_zmp_plan_t *plan, const rsp_zmp_gait_params_t *P, const double *L, int n,
              rsp_zmp_sweep_point_t *out);

#endif
