/* Default RoboSimian parameters: the binding set of
 * docs/model.md ("Decisions for rsp"), Chrono/rs.urdf masses,
 * exact pi/2 and pi +- 15 deg mount angles (the rounded constants in the
 * source cost up to 5 um). */
#include "rsp/rsp_model.h"

#include <math.h>
#include <string.h>

static void set3(double d[3], double a, double b, double c)
{
    d[0] = a;
    d[1] = b;
    d[2] = c;
}

static rsp_mass_spec_t mass_spec(double m, double cx, double cy, double cz, double ixx,
                                 double iyy, double izz, double pxy, double pxz, double pyz)
{
    rsp_mass_spec_t s;
    s.mass = m;
    set3(s.com, cx, cy, cz);
    set3(s.moments, ixx, iyy, izz);
    set3(s.products, pxy, pxz, pyz);
    return s;
}

void rsp_model_params_default(rsp_model_params_t *p)
{
    memset(p, 0, sizeof *p);
    set3(p->link_a, 0.2865, -0.117, 0.0);
    set3(p->link_b, 0.1925, -0.117, 0.0);
    p->foot_length = 0.15;
    p->foot_radius = 0.055;
    p->tube_radius = 0.055;
    /* Mounts (+-0.29326, +-0.20940, -0.03650); shoulders 0.17203 m below. */
    const double sx = 0.29326, sy = 0.20940, sz = -0.03650 - 0.17203;
    set3(p->shoulder[RSP_LIMB_FR], sx, -sy, sz);
    set3(p->shoulder[RSP_LIMB_FL], sx, sy, sz);
    set3(p->shoulder[RSP_LIMB_RR], -sx, -sy, sz);
    set3(p->shoulder[RSP_LIMB_RL], -sx, sy, sz);
    const double d15 = M_PI / 12.0;
    p->mount_yaw[RSP_LIMB_FR] = d15;
    p->mount_yaw[RSP_LIMB_FL] = M_PI - d15;
    p->mount_yaw[RSP_LIMB_RR] = -d15;
    p->mount_yaw[RSP_LIMB_RL] = -(M_PI - d15);
    /* Heuristic software limits (docs/model.md sec. 5): roll joints +-pi to avoid
     * wrapping, pitch joints +-2.6 rad; capsules do the rest. */
    for (int j = 0; j < RSP_LIMB_JOINTS; j++) {
        const int pitch = (j == 1 || j == 3 || j == 5);
        p->q_min[j] = pitch ? -2.6 : -M_PI;
        p->q_max[j] = pitch ? 2.6 : M_PI;
    }
    p->v_max = 1.0;
    set3(p->box_main, 0.93, 0.23, 0.238);
    set3(p->box_cross, 0.257, 0.50, 0.238);
    p->chassis = mass_spec(46.658335, 0.040288, 0.001937, 0.073574, 1.272134, 2.568776,
                           3.086984, -0.008890, 0.139427, 0.000325);
    p->pitch_link = mass_spec(0.42877, -0.050402, 0.012816, 0.0, 6.70e-4, 9.55e-4, 7.26e-4,
                              6.2e-5, 0.0, 0.0);
    p->roll_link = mass_spec(4.07854, 0.066970, -0.090099, -0.000084, 0.010580, 0.025014,
                             0.031182, -0.008765, -2e-6, 7e-6);
    p->ft_adapter = mass_spec(0.253735, 0.20208, -0.12160, -0.00187, 4.2e-4, 2.4e-4, 2.3e-4,
                              0.0, 0.0, 0.0);
    p->ft_sensor = mass_spec(0.195418, 0.23363, -0.12088, 0.00008, 8.6e-5, 5.6e-5, 5.7e-5,
                             0.0, 0.0, 0.0);
    p->link7 = mass_spec(3.1775, -0.005260, 0.042308, 0.000088, 0.010977, 0.005330, 0.011405,
                         7.02e-4, 2.6e-5, -2.8e-5);
    p->wheel = mass_spec(1.499326, 0.12024, 0.172, 0.0, 0.006378, 0.006377, 0.009155, 0.0,
                         0.0, 0.0);
    p->products_are_integrals = 1;
    p->gravity = 9.81;
}
