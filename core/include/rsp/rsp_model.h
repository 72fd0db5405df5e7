/* The RoboSimian robot model: geometry, joint limits, masses (33 rigid
 * bodies), equivalent point masses (198), whole-body COM, model hash, URDF.
 *
 * Source: docs/model.md (Project Chrono RoboSimian data), and
 * Ha & Byl sec. I.B / II.B (33 bodies x 6 point masses, eq. (2)).
 *
 * Model/Data split (as in Pinocchio): rsp_model_t is immutable after
 * rsp_model_create and may be shared between threads; every function that
 * needs scratch space takes an rsp_data_t created once from the model.
 *
 * Frames: body frame B is x forward, y left, z up, origin at the centre of the
 * chassis collision boxes. Joint angles follow the URDF right-hand convention
 * with q = 0 the fully stretched limb (docs/model.md sec. 2). All units SI. */
#ifndef RSP_MODEL_H
#define RSP_MODEL_H

#include <stdint.h>
#include <stdio.h>

#include "rsp/rsp_error.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum rsp_limb { RSP_LIMB_FR = 0, RSP_LIMB_FL = 1, RSP_LIMB_RR = 2, RSP_LIMB_RL = 3 } rsp_limb_t;

#define RSP_NUM_LIMBS 4
#define RSP_LIMB_JOINTS 7
#define RSP_NUM_JOINTS 28
#define RSP_LIMB_BODIES 8        /* links 1..7 and the wheel */
#define RSP_NUM_BODIES 33        /* chassis + 4 x 8 */
#define RSP_BODY_POINT_MASSES 6
#define RSP_NUM_POINT_MASSES 198 /* 33 x 6 */

/* Body index: 0 = chassis; 1 + 8*limb + k with k = 0..6 for links 1..7 and
 * k = 7 for the wheel. Each body's own frame: chassis = B, link k = the link
 * frame of the chain, wheel = the link 7 frame (it is rigid on link 7 here). */
#define RSP_BODY_CHASSIS 0
#define RSP_BODY_INDEX(limb, k) (1 + 8 * (int)(limb) + (k))

/* Rigid-body mass data in the body's own frame. `products` are as listed by
 * the source (see rsp_model_params_t.products_are_integrals). */
typedef struct rsp_mass_spec {
    double mass;
    double com[3];
    double moments[3];  /* Ixx, Iyy, Izz about the COM */
    double products[3]; /* xy, xz, yz as listed */
} rsp_mass_spec_t;

/* Every number the model is built from; rsp_model_params_default() gives the
 * binding defaults of docs/model.md. Edit a copy and pass it to create. */
typedef struct rsp_model_params {
    /* Chain: T(q) = Rx(q1) Ry(-q2) Tr(a) Rx(q3) Ry(-q4) Tr(a) Rx(q5) Ry(-q6) Tr(b) Rx(q7) */
    double link_a[3];          /* (0.2865, -0.117, 0) */
    double link_b[3];          /* (0.1925, -0.117, 0) */
    double foot_length;        /* d_f: sole centre F = J7 + d_f x7; 0.15 */
    double foot_radius;        /* sole disc radius, 0.055 */
    double tube_radius;        /* link capsule radius, 0.055 */
    double shoulder[RSP_NUM_LIMBS][3]; /* S_i in B */
    double mount_yaw[RSP_NUM_LIMBS];   /* alpha_i: R_Ai = Rz(alpha_i) Ry(+pi/2) */
    double q_min[RSP_LIMB_JOINTS], q_max[RSP_LIMB_JOINTS]; /* same for every limb */
    double v_max;              /* joint speed limit, rad/s (default 1.0) */
    /* Chassis collision boxes (centred at the B origin, axis-aligned). */
    double box_main[3];        /* 0.93 x 0.23 x 0.238 */
    double box_cross[3];       /* 0.257 x 0.50 x 0.238 */
    /* Masses (Chrono/rs.urdf default set). Chassis in B; links in their frames. */
    rsp_mass_spec_t chassis, pitch_link, roll_link, ft_adapter, ft_sensor, link7, wheel;
    /* The wheel's listed moments are about its own axes with z = spin axis,
     * which is y7; x stays x7. */
    /* 1: listed products are CAD integrals P_xy = int x y dm, so the inertia
     * tensor entry is -P_xy (docs/model.md's reading, default). 0: listed
     * products are tensor entries as they stand. */
    int products_are_integrals;
    double gravity;            /* 9.81 */
} rsp_model_params_t;

void rsp_model_params_default(rsp_model_params_t *p);

typedef struct rsp_model rsp_model_t; /* opaque, immutable */
typedef struct rsp_data rsp_data_t;   /* opaque scratch, one per thread */

/* Validates every parameter (finite, positive where physical, limits
 * ordered, inertia positive definite and triangle inequality). */
int rsp_model_create(const rsp_model_params_t *params, rsp_model_t **out, rsp_err_t *err);
void rsp_model_destroy(rsp_model_t *model);
int rsp_data_create(const rsp_model_t *model, rsp_data_t **out, rsp_err_t *err);
void rsp_data_destroy(rsp_data_t *data);

const rsp_model_params_t *rsp_model_get_params(const rsp_model_t *model);

/* SHA-256 over a canonical little-endian serialisation of every parameter. */
void rsp_model_hash(const rsp_model_t *model, uint8_t hash[32]);
void rsp_model_hash_hex(const rsp_model_t *model, char hex[65]);

/* Limb base frame A_i: origin S_i, rotation R_Ai (row-major 3x3) in B. */
void rsp_model_limb_base(const rsp_model_t *model, rsp_limb_t limb, double origin[3], double R[9]);
const char *rsp_limb_name(rsp_limb_t limb);     /* "FR", ... */
int rsp_limb_from_name(const char *name, rsp_limb_t *limb); /* 0 or RSP_EINVAL */

/* Body data in the body's own frame; inertia as a symmetric tensor (row-major,
 * about the COM, tensor convention I_xy = -int x y dm). Link 6 includes the
 * force/torque adapter and sensor merged rigidly. */
typedef struct rsp_body_inertia {
    double mass;
    double com[3];
    double inertia[9];
} rsp_body_inertia_t;
int rsp_model_body_inertia(const rsp_model_t *model, int body, rsp_body_inertia_t *out);
const char *rsp_model_body_name(const rsp_model_t *model, int body); /* "FR_link3", "chassis", ... */
double rsp_model_total_mass(const rsp_model_t *model);

/* The six equivalent point masses of a body, in its own frame: they
 * reproduce its mass, COM and full inertia tensor exactly (docs/model.md sec. 3). */
int rsp_model_point_masses(const rsp_model_t *model, int body, double mass[6], double pos[6][3]);

/* Whole-robot configuration: body pose in the world and the 28 joints
 * (limb-major: q[7*limb + j]). */
typedef struct rsp_config {
    double base_pos[3];
    double base_R[9];     /* row-major rotation world <- B */
    double q[RSP_NUM_JOINTS];
} rsp_config_t;

/* Nominal stance N1 (docs/model.md sec. 4): feet J7 at (+-0.60, +-0.50, -0.60),
 * elbow up, psi = -90 deg for FR, mirrored for the others; base at origin. */
void rsp_model_nominal_config(const rsp_model_t *model, rsp_config_t *config);

/* Poses of all 33 bodies in the world (cached in data), then queries.
 * RSP_EINVAL for non-finite input or a base_R that is not a rotation. */
int rsp_model_body_poses(const rsp_model_t *model, rsp_data_t *data, const rsp_config_t *config);
/* Valid after rsp_model_body_poses on the same data; RSP_EINVAL for a bad index. */
int rsp_data_body_pose(const rsp_data_t *data, int body, double pos[3], double R[9]);

/* Whole-body COM in the world frame for a configuration. */
int rsp_model_com(const rsp_model_t *model, rsp_data_t *data, const rsp_config_t *config, double com[3]);
/* World positions of the 198 point masses (body-major, 6 per body) and their masses. */
int rsp_model_point_mass_positions(const rsp_model_t *model, rsp_data_t *data,
                                   const rsp_config_t *config, double pos[][3], double mass[]);

/* Write the model as URDF (every body with mass and inertia, every joint with
 * axis and limits; wheels on fixed joints). */
int rsp_model_write_urdf(const rsp_model_t *model, FILE *out, rsp_err_t *err);

#ifdef __cplusplus
}
#endif
#endif
