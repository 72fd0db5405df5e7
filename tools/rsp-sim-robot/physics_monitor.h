/* The simulated robot's verdict on a plan (rsp-sim-robot): what happened in
 * physics against what the plan predicted. Fed with the plan's samples (the
 * setpoints, or the rows of a replayed trajectory) and with the simulated
 * state after every physics step; pure computation, no clock, no LCM.
 *
 *  - fell: a chassis box touches the floor, the chassis origin drops below
 *    fall_height, or roll or pitch exceed fall_tilt (first time and reason kept);
 *  - advance: over each stretch of plan samples, the chassis x displacement
 *    in simulation against the plan's body x displacement (summed);
 *  - tilt: max |roll| and |pitch| of the chassis;
 *  - slip: for each foot, from the first step where the plan (while it runs)
 *    has it on the ground and the simulation has it pushing on the floor, the
 *    horizontal displacement of its sole centre until the plan lifts it or
 *    contact is lost; the largest over all stance periods;
 *  - early touchdown: the largest planned height of a descending swing sole
 *    that the simulation has pushing on the floor (servo compliance and
 *    tipping land feet before the plan does; a sole the plan is lifting is
 *    a late lift-off, not counted);
 *  - torque: peak |tau| per joint and the steps with a joint at its limit;
 *  - centre of pressure: the measured CoP on the floor against the plan's
 *    true ZMP (rsp_true_zmp over three evenly spaced plan samples, the latest
 *    available), error mean / std / max, and its signed distance to the
 *    support (the hull of the simulated soles that the plan has on the floor,
 *    or within touchdown_tol of it while they touch, widened by the foot
 *    radius): the largest excursion outside and the steps outside. Both
 *    while a plan runs. */
#ifndef RSP_SIM_ROBOT_PHYSICS_MONITOR_H
#define RSP_SIM_ROBOT_PHYSICS_MONITOR_H

#include <stdint.h>

#include "json_out.h"
#include "rsp/rsp_model.h"
#include "rsp/rsp_true_zmp.h"
#include "sim.h"

typedef struct pm_params {
    double fall_height; /* m, chassis origin above the floor */
    double fall_tilt;   /* rad */
    double touchdown_tol; /* m, a planned swing sole this close to the floor may touch it */
} pm_params_t;

/* One plan sample: the commanded configuration at time t. */
typedef struct pm_plan_sample {
    double t;                     /* s, plan time base (monotonic) */
    double body[4];               /* x, y, z, yaw */
    double q[RSP_NUM_JOINTS];
    int stance_mask;
    int in_plan;                  /* part of a plan (not a hold) */
} pm_plan_sample_t;

typedef struct pm_running {
    double sum, sum2, max;
    long long n;
} pm_running_t;

typedef struct phys_monitor {
    const rsp_model_t *model;
    rsp_data_t *data;
    rsp_zmp_work_t *zw;
    pm_params_t p;

    int n_hist;
    pm_plan_sample_t hist[3];
    int have_plan;
    pm_plan_sample_t plan;        /* the latest sample */
    double plan_sole_z[RSP_NUM_LIMBS]; /* planned sole heights */
    int plan_sole_falling[RSP_NUM_LIMBS]; /* the planned sole moves down */
    int have_zmp;
    double zmp[2];

    long long steps;
    double sim_time;
    int fell;
    double fell_time;
    const char *fell_reason;
    double max_roll, max_pitch, min_height;

    /* advance over plan stretches */
    int in_stretch;
    double stretch_plan_x0, stretch_sim_x0;
    double plan_x_last, sim_x_last;
    double plan_advance, sim_advance, plan_time;
    int stretches;

    /* slip */
    int slip_open[RSP_NUM_LIMBS];
    double slip_ref[RSP_NUM_LIMBS][2];
    double slip_max;
    int slip_limb;
    double slip_time;

    double early_touchdown;       /* max planned height of a swing sole in contact */
    int early_limb;
    double tau_peak[RSP_NUM_JOINTS];
    double tau_peak_max, tau_peak_time; /* the largest, and when */
    int tau_peak_in_plan;
    long long saturated_steps;
    double saturated_first;       /* sim time of the first saturated step */
    int link_floor;

    pm_running_t cop_err;
    double cop_min_margin;        /* min signed distance to the planned support */
    long long cop_outside, cop_samples;
} phys_monitor_t;

int pm_init(phys_monitor_t *m, const rsp_model_t *model, const pm_params_t *p, rsp_err_t *err);
void pm_free(phys_monitor_t *m);
/* A new plan sample (in time order). */
void pm_add_plan(phys_monitor_t *m, const pm_plan_sample_t *s);
/* The simulated state after one physics step. */
void pm_add_state(phys_monitor_t *m, const sim_state_t *st);
/* Closes an open plan stretch (call at the end). */
void pm_finish(phys_monitor_t *m);
/* The physics object of the summary (see rsp-sim-robot --help). */
void pm_write_summary(const phys_monitor_t *m, json_t *w);

#endif
