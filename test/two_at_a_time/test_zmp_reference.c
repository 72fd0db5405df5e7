/* ZMP reference of the trot-walk (Fig. 4): L/2 per motion, two motions per
 * cycle, constant during swings, linear during transfers, continuous. */
#include "rsp/rsp_zmp_reference.h"
#include "rsp_test.h"

int main(void)
{
    rsp_err_t err;
    rsp_zmp_timing_t t;
    rsp_zmp_timing_default(&t, RSP_ZMP_TIMING_FIXED);
    rsp_zmp_phases_t ph;
    CHECK_EQ_INT(rsp_zmp_timing_eval(&t, 0.2, &ph, &err), 0);
    int p;
    double s;
    CHECK_NEAR(rsp_zmp_reference_x(0.2, &ph, 0.5, &p, &s), 0.0, 0.0);
    CHECK_EQ_INT(p, RSP_ZMP_PHASE_SWING_A);
    CHECK_NEAR(s, 0.5, 1e-15);
    CHECK_NEAR(rsp_zmp_reference_x(0.2, &ph, 1.25, &p, NULL), 0.05, 1e-15); /* half way through the transfer */
    CHECK_EQ_INT(p, RSP_ZMP_PHASE_TRANSFER_1);
    CHECK_NEAR(rsp_zmp_reference_x(0.2, &ph, 2.0, &p, NULL), 0.1, 1e-15);
    CHECK_EQ_INT(p, RSP_ZMP_PHASE_SWING_B);
    CHECK_NEAR(rsp_zmp_reference_x(0.2, &ph, 2.75, &p, NULL), 0.15, 1e-15);
    CHECK_EQ_INT(p, RSP_ZMP_PHASE_TRANSFER_2);
    CHECK_NEAR(rsp_zmp_reference_x(0.2, &ph, 3.0 + 0.1, &p, NULL), 0.2, 1e-15); /* next cycle */
    CHECK_EQ_INT(p, RSP_ZMP_PHASE_SWING_A);
    /* Sampled: continuous (no jump bigger than the transfer slope allows)
     * and advancing L per cycle. */
    const double dt = 0.005;
    const int n = (int)(9.0 / dt) + 1;
    double *ref = malloc(sizeof(double) * (size_t)n);
    int *phase = malloc(sizeof(int) * (size_t)n);
    CHECK_EQ_INT(rsp_zmp_reference_sample(0.2, &ph, dt, n, ref, phase, &err), 0);
    double jump = 0.0;
    for (int k = 1; k < n; k++)
        jump = fmax(jump, fabs(ref[k] - ref[k - 1]));
    CHECK(jump <= 0.1 / 0.5 * dt + 1e-12);
    CHECK_NEAR(ref[n - 1], 3 * 0.2, 1e-12);
    CHECK_EQ_INT(rsp_zmp_reference_sample(0.2, &ph, 0.0, n, ref, phase, &err), RSP_EINVAL);
    free(ref);
    free(phase);
    return rsp_test_finish("test_zmp_reference");
}
