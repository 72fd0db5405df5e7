/* See zmp_common.h. */
#include "zmp_common.h"
#include "rsp/rsp_clock.h"

#include <math.h>
#include <stdio.h>

#include "cli_args.h"
#include "plot.h"

int zmp_grid(int quick, double L[ZMP_GRID_MAX], double *step)
{
    const double lo = 0.02, hi = 0.34, st = quick ? 0.04 : 0.01;
    const int n = (int)lround((hi - lo) / st) + 1;
    for (int i = 0; i < n && i < ZMP_GRID_MAX; i++)
        L[i] = lo + st * i;
    if (step)
        *step = st;
    return n < ZMP_GRID_MAX ? n : ZMP_GRID_MAX;
}

void zmp_base_params(rsp_zmp_gait_params_t *P, rsp_zmp_timing_rule_t rule)
{
    rsp_zmp_gait_params_default(P);
    rsp_zmp_timing_default(&P->timing, rule);
    P->timing.step_height = P->legs.step_height;
}

int zmp_capacity(const rsp_zmp_gait_params_t *P, const double *L, int n, int *cap, rsp_err_t *err)
{
    double worst = 0.0;
    for (int i = 0; i < n; i++) {
        rsp_zmp_phases_t ph;
        int cycles = 0, rc = rsp_zmp_timing_eval(&P->timing, L[i], &ph, err);
        if (!rc)
            rc = rsp_zmp_steady_cycles(P, L[i], &cycles, err);
        if (rc)
            return rc;
        const double T = cycles * ph.cycle + P->t_start + P->t_stop;
        if (T > worst)
            worst = T;
    }
    const double samples = ceil(worst / P->preview.dt) + 64.0;
    if (!(samples < 4e6))
        return rsp_err_set(err, RSP_EINVAL, "a sweep plan of %.1f s is too long", worst);
    *cap = (int)samples;
    return RSP_OK;
}

rsp_ik_table_t *zmp_open_table(const char *prog, const rsp_model_t *m, const char *tables, int family)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/ik_family%d.rspt", tables, family);
    rsp_ik_table_t *T = NULL;
    rsp_err_t err;
    if (rsp_ik_table_open(m, path, &T, &err)) {
        cli_error(prog, "%s\n  (build the tables with `make tables`, or `rsp-precompute ik --family %d --out %s`)",
                  err.message, family, path);
        return NULL;
    }
    return T;
}

int zmp_sweep(const char *prog, rsp_zmp_plan_t *plan, const rsp_zmp_gait_params_t *P, const double *L, int n,
              rsp_zmp_sweep_point_t *out)
{
    char d[256];
    rsp_zmp_timing_describe(&P->timing, d, sizeof d);
    const double t0 = rsp_clock_s();
    rsp_err_t err;
    if (rsp_zmp_need_sweep(plan, P, L, n, out, &err)) {
        cli_error(prog, "need sweep (%s): %s", d, err.message);
        return -1;
    }
    fprintf(stderr, "%s: need sweep, %s, %d lengths: %.1f s\n", prog, d, n, rsp_clock_s() - t0);
    return 0;
}
