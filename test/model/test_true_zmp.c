/* True ZMP from the 198 point masses (eq. (2)): a robot at rest has its ZMP
 * under the COM; a rigid motion with constant acceleration a gives the
 * cart-table ZMP x_c - z_c a / g exactly; a body rotation moves the true ZMP
 * off the point-mass (COM) prediction; free fall is refused. */
#include "rsp/rsp_true_zmp.h"
#include "rsp_test.h"
#include "support/default_model.h"

#include <string.h>

static void rotz_y(double R[9], double pitch)
{
    const double c = cos(pitch), s = sin(pitch);
    const double M[9] = {c, 0, s, 0, 1, 0, -s, 0, c};
    memcpy(R, M, sizeof M);
}

int main(void)
{
    rsp_model_t *m = test_default_model();
    CHECK(m != NULL);
    if (!m)
        return rsp_test_finish("test_true_zmp");
    rsp_err_t err;
    rsp_zmp_work_t *w = NULL;
    CHECK_EQ_INT(rsp_zmp_work_create(m, &w, &err), 0);
    rsp_config_t c[3];
    rsp_model_nominal_config(m, &c[0]);
    c[0].base_pos[2] = 0.75; /* soles on the ground at the nominal stance */
    c[1] = c[2] = c[0];
    double zmp[2], com[3];
    CHECK_EQ_INT(rsp_true_zmp(m, w, c, 0.01, zmp, com), 0);
    CHECK_NEAR(zmp[0], com[0], 1e-12);
    CHECK_NEAR(zmp[1], com[1], 1e-12);
    /* Constant acceleration a along x: x(t) = a t^2 / 2 (quadratic, so the
     * central difference is exact). */
    const double a = 0.7, dt = 0.01;
    for (int k = 0; k < 3; k++) {
        const double t = 1.0 + (k - 1) * dt;
        c[k].base_pos[0] = 0.5 * a * t * t;
    }
    CHECK_EQ_INT(rsp_true_zmp(m, w, c, dt, zmp, com), 0);
    CHECK_NEAR(zmp[0], com[0] - com[2] * a / 9.81, 1e-9);
    CHECK_NEAR(zmp[1], com[1], 1e-9);
    printf("constant acceleration %.2f m/s^2: ZMP %.4f m behind the COM (z_c %.4f m)\n", a, com[0] - zmp[0], com[2]);
    /* A pitching body (angular acceleration about the COM's y line): the
     * point-mass (COM) model sees no acceleration of the COM for a rotation
     * about it only to first order; the true ZMP moves by the angular
     * momentum rate. */
    rsp_model_nominal_config(m, &c[0]);
    c[0].base_pos[2] = 0.75;
    c[1] = c[2] = c[0];
    const double alpha = 2.0;
    for (int k = 0; k < 3; k++) {
        const double t = 0.2 + (k - 1) * dt;
        rotz_y(c[k].base_R, 0.5 * alpha * t * t);
    }
    double com0[3], com2[3], tmp[2];
    rsp_config_t one[3] = {c[0], c[0], c[0]};
    CHECK_EQ_INT(rsp_true_zmp(m, w, one, dt, tmp, com0), 0);
    one[0] = one[1] = one[2] = c[2];
    CHECK_EQ_INT(rsp_true_zmp(m, w, one, dt, tmp, com2), 0);
    CHECK_EQ_INT(rsp_true_zmp(m, w, c, dt, zmp, com), 0);
    const double com_acc_x = (com2[0] - 2.0 * com[0] + com0[0]) / (dt * dt);
    const double pm_zmp = com[0] - com[2] * com_acc_x / 9.81;
    printf("pitch acceleration %.1f rad/s^2: true ZMP %.4f m, point-mass ZMP %.4f m\n", alpha, zmp[0], pm_zmp);
    CHECK(fabs(zmp[0] - pm_zmp) > 1e-3);
    CHECK(isfinite(zmp[0]) && isfinite(zmp[1]));
    /* Free fall: no vertical force, no ZMP. */
    rsp_model_nominal_config(m, &c[0]);
    c[1] = c[2] = c[0];
    for (int k = 0; k < 3; k++) {
        const double t = 1.0 + (k - 1) * dt;
        c[k].base_pos[2] = 1.0 - 0.5 * 9.81 * t * t;
    }
    CHECK_EQ_INT(rsp_true_zmp(m, w, c, dt, zmp, com), RSP_EINVAL);
    CHECK_EQ_INT(rsp_true_zmp(m, w, c, 0.0, zmp, com), RSP_EINVAL);
    rsp_zmp_work_destroy(w);
    rsp_model_destroy(m);
    return rsp_test_finish("test_true_zmp");
}
