/* The simulated RoboSimian (MuJoCo): the rsp model written as MJCF
 * (rsp_model_write_mjcf) or a user's MJCF file with the same names, loaded
 * from memory, stepped with the joint servo of docs/physics.md. Everything the
 * robot would measure comes out of sim_read: joints, body pose, the sole
 * sites, contacts and the centre of pressure on the floor. */
#ifndef RSP_SIM_ROBOT_SIM_H
#define RSP_SIM_ROBOT_SIM_H

#include "rsp/rsp_error.h"
#include "rsp/rsp_model.h"
#include "rsp/rsp_physics.h"

typedef struct sim sim_t;

/* What the simulated robot senses after a step (world frame, SI). */
typedef struct sim_state {
    double t;                        /* simulated time since the reset, s */
    double q[RSP_NUM_JOINTS], qd[RSP_NUM_JOINTS];
    double tau[RSP_NUM_JOINTS];      /* servo torque applied in the last step, N m */
    int saturated;                   /* joints at the torque limit in the last step */
    double body_pos[3], body_R[9];   /* chassis frame B in the world */
    double roll, pitch, yaw;         /* of B, Z-Y-X */
    double sole[RSP_NUM_LIMBS][3];   /* sole-centre sites */
    int contact_mask;                /* bit l: sole l pushes on the floor */
    int chassis_floor;               /* a chassis box touches the floor */
    int link_floor;                  /* a link tube touches the floor */
    double normal_force;             /* total floor normal force, N */
    int have_cop;
    double cop[2];                   /* centre of pressure on the floor */
} sim_state_t;

/* mjcf_path NULL: the rsp model with phys; otherwise that file (it must name
 * the same joints, motors, sole sites and floor; phys still gives the servo
 * law). The simulation starts in the "nominal" keyframe. */
int sim_create(const rsp_model_t *model, const rsp_physics_params_t *phys, const char *mjcf_path, sim_t **out,
               rsp_err_t *err);
void sim_destroy(sim_t *s);
double sim_timestep(const sim_t *s);
/* Restarts at rest in the configuration body (x, y, z, yaw) + q with the
 * servo holding q; RSP_EINVAL for non-finite input. */
int sim_reset(sim_t *s, const double body[4], const double q[RSP_NUM_JOINTS], rsp_err_t *err);
/* Joint targets of the servo (held until the next call); RSP_EINVAL for a
 * non-finite value (the targets are then unchanged). */
int sim_set_target(sim_t *s, const double q[RSP_NUM_JOINTS], const double qd[RSP_NUM_JOINTS], rsp_err_t *err);
/* One step of the servo law and the physics. RSP_EIO when the state turns
 * non-finite or MuJoCo reports a bad acceleration (it would reset itself
 * silently); the simulation is then stopped for good. */
int sim_step(sim_t *s, rsp_err_t *err);
void sim_read(const sim_t *s, sim_state_t *st);

#endif
