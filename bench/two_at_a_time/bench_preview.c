/* Preview-control benchmark (`make bench`): time to compute the gains
 * (Riccati + preview gains) and one control step, for the default
 * controller (z_c 0.5475 m, dt 5 ms, 1.6 s preview, N = 320). Prints
 * figures; asserts nothing. */
#include "rsp/rsp_preview.h"
#include "rsp/rsp_clock.h"
#include "rsp/rsp_zmp_opt.h"

#include "bench_util.h"

#include <stdio.h>
#include <stdlib.h>
#include <time.h>

int main(void)
{
    rsp_preview_params_t p;
    rsp_preview_params_default(&p);
    rsp_err_t err;
    rsp_preview_t *pc = NULL;
    const int reps = 200;
    double t0 = rsp_clock_s();
    for (int i = 0; i < reps; i++) {
        rsp_preview_destroy(pc);
        pc = NULL;
        if (rsp_preview_create(&p, &pc, &err)) {
            fprintf(stderr, "bench_preview: %s\n", err.message);
            return 1;
        }
    }
    const double t_gain = (rsp_clock_s() - t0) / reps;
    rsp_preview_info_t I;
    rsp_preview_get_info(pc, &I);
    const int steps = 200000;
    double *ref = malloc(sizeof(double) * (size_t)(steps + I.n_preview + 1));
    if (!ref)
        return 1;
    for (int k = 0; k < steps + I.n_preview + 1; k++)
        ref[k] = 0.1 * ((k / 400) % 3);
    rsp_preview_state_t s;
    rsp_preview_reset(pc, &s, 0.0, ref);
    double acc = 0.0;
    t0 = rsp_clock_s();
    for (int k = 0; k < steps; k++)
        acc += rsp_preview_step(pc, &s, &ref[k], NULL);
    const double t_step = (rsp_clock_s() - t0) / steps;
    printf("bench_preview: gains (N %d, %d doubling steps, residual %.2g) %.3f ms; one control step %.3f us "
           "(checksum %.3g)\n",
           I.n_preview, I.riccati_iterations, I.riccati_residual, t_gain * 1e3, t_step * 1e6, acc);
    /* The finite-horizon optimum of a 20 s reference with CHOLMOD. */
    const int n = (int)(20.0 / p.dt);
    rsp_zmp_opt_info_t zi;
    if (rsp_zmp_optimize(&p, n, ref, 0.0, NULL, NULL, &zi, &err) == 0)
        printf("bench_preview: finite-horizon ZMP optimum (CHOLMOD LDL', %d samples, %d unknowns, nnz L %ld, %d "
               "refinements) %.1f ms\n",
               n, zi.unknowns, zi.nnz_factor, zi.refinements, zi.seconds * 1e3);
    else
        printf("bench_preview: finite-horizon optimum failed: %s\n", err.message);
    free(ref);
    rsp_preview_destroy(pc);
    return 0;
}
