/* The physics-simulation model of RoboSimian: the numbers the paper does not
 * give (servo gains, reflected rotor inertia, torque limits, contact friction,
 * sole geometry, time step) and the MJCF writer that turns the rigid-body
 * model plus these numbers into a MuJoCo model. Why each default is what it
 * is, and how sensitive the simulated gaits are to it: docs/physics.md.
 *
 * The MJCF text needs no MuJoCo at build time; rsp-sim-robot loads it with
 * MuJoCo's mj_loadXML. */
#ifndef RSP_PHYSICS_H
#define RSP_PHYSICS_H

#include <stdio.h>

#include "rsp/rsp_error.h"
#include "rsp/rsp_model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Every simulation parameter in one place (SI). rsp_physics_params_default()
 * gives the documented defaults; rsp_physics_params_check() validates. */
typedef struct rsp_physics_params {
    double timestep;          /* s, simulation step (1 kHz) */
    /* Joint servo: tau = kp (q_sp - q) + kd (qd_sp - qd), saturated at
     * +-torque_limit, every joint. */
    double kp;                /* N m / rad */
    double kd;                /* N m s / rad */
    double torque_limit;      /* N m, every joint */
    double armature;          /* kg m^2, reflected rotor inertia per joint */
    double joint_damping;     /* N m s / rad, viscous loss in the drive */
    /* Contact: sole discs and chassis boxes against the floor. */
    double friction_slide;    /* Coulomb coefficient */
    double friction_torsion;  /* m, MuJoCo's torsional coefficient */
    double friction_roll;     /* m, rolling */
    double sole_thickness;    /* m, the sole disc's height along x7 */
    double solref_timeconst;  /* s, contact stiffness time constant (MuJoCo solref[0]) */
    double solref_dampratio;  /* contact damping ratio (solref[1]) */
} rsp_physics_params_t;

void rsp_physics_params_default(rsp_physics_params_t *p);
/* RSP_OK, or RSP_EINVAL naming the first parameter that is not finite and
 * positive (joint_damping and the friction coefficients may be 0). */
int rsp_physics_params_check(const rsp_physics_params_t *p, rsp_err_t *err);
/* Sets the parameter of that field name ("kp_proximal", ...) if the result
 * passes rsp_physics_params_check; RSP_EINVAL (p unchanged) otherwise. */
int rsp_physics_params_set(rsp_physics_params_t *p, const char *name, double value, rsp_err_t *err);
/* The fields by index, for listing them: count, name (NULL out of range), value. */
int rsp_physics_params_count(void);
const char *rsp_physics_params_name(int i);
double rsp_physics_params_get(const rsp_physics_params_t *p, int i);

/* Write the MuJoCo model (MJCF): a free-floating chassis over a floor plane,
 * the 28 hinge joints with armature and damping, one torque motor per joint
 * (ctrlrange = +-torque_limit, the servo law runs in the simulator), the same
 * masses and inertias as the URDF, sole discs and a "<limb>_sole" site at each
 * sole centre, chassis boxes and link capsules as contact geometry against
 * the floor, and a keyframe "nominal" standing in N1 with the soles on the
 * floor. Joint and body names match the URDF. */
int rsp_model_write_mjcf(const rsp_model_t *model, const rsp_physics_params_t *phys, FILE *out, rsp_err_t *err);

/* Height of the chassis origin above the floor in the nominal stance N1 with
 * the four soles at z = 0 (the keyframe's and the fake robot's start). */
double rsp_model_nominal_height(const rsp_model_t *model);

#ifdef __cplusplus
}
#endif
#endif
