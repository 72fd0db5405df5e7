/* The MuJoCo model and the simulated robot (rsp_physics.h, tools/rsp-sim-robot):
 * the MJCF carries the rsp model's masses and frames exactly, the robot stands
 * in N1 on its four soles with the floor carrying its weight, the verdict
 * catches a slip and a fall fed to it, and a non-finite target or a diverging
 * simulation is refused rather than continued. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <mujoco/mujoco.h>

#include "physics_monitor.h"
#include "rsp/rsp_kinematics.h"
#include "rsp/rsp_model.h"
#include "rsp/rsp_physics.h"
#include "rsp_test.h"
#include "sim.h"

static mjModel *load_mjcf(const rsp_model_t *m, const rsp_physics_params_t *ph)
{
    char path[] = "/tmp/rsp_test_mjcf_XXXXXX";
    const int fd = mkstemp(path);
    CHECK(fd >= 0);
    FILE *f = fdopen(fd, "w");
    rsp_err_t err;
    CHECK(rsp_model_write_mjcf(m, ph, f, &err) == RSP_OK);
    CHECK(fclose(f) == 0);
    char error[1000] = "";
    mjModel *mm = mj_loadXML(path, NULL, error, sizeof error);
    CHECK_MSG(mm != NULL, "%s", error);
    remove(path);
    return mm;
}

/* Masses, joints and the sole sites at the keyframe against rsp's own FK. */
static void test_mjcf_matches_model(const rsp_model_t *m, const rsp_physics_params_t *ph)
{
    mjModel *mm = load_mjcf(m, ph);
    if (!mm)
        return;
    double mass = 0;
    for (int b = 0; b < mm->nbody; b++)
        mass += mm->body_mass[b];
    CHECK_NEAR(mass, rsp_model_total_mass(m), 1e-9);
    CHECK(mm->njnt == 29 && mm->nu == 28 && mm->nq == 7 + 28);
    mjData *d = mj_makeData(mm);
    mj_resetDataKeyframe(mm, d, mj_name2id(mm, mjOBJ_KEY, "nominal"));
    mj_forward(mm, d);
    rsp_config_t c;
    rsp_model_nominal_config(m, &c);
    const double h = rsp_model_nominal_height(m);
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        char name[16];
        snprintf(name, sizeof name, "%s_sole", rsp_limb_name((rsp_limb_t)l));
        const int s = mj_name2id(mm, mjOBJ_SITE, name);
        CHECK(s >= 0);
        rsp_limb_frames_t f;
        rsp_limb_fk(m, (rsp_limb_t)l, &c.q[7 * l], &f);
        CHECK_NEAR(d->site_xpos[3 * s + 0], f.sole[0], 1e-9);
        CHECK_NEAR(d->site_xpos[3 * s + 1], f.sole[1], 1e-9);
        CHECK_NEAR(d->site_xpos[3 * s + 2], f.sole[2] + h, 1e-9);
        CHECK_NEAR(d->site_xpos[3 * s + 2], 0.0, 1e-9);
    }
    mj_deleteData(d);
    mj_deleteModel(mm);
}

/* Two seconds holding N1: four soles down, the floor carries m g, the CoP sits
 * inside the stance, nothing saturates. */
static void test_stands(const rsp_model_t *m, const rsp_physics_params_t *ph)
{
    sim_t *s = NULL;
    rsp_err_t err;
    CHECK(sim_create(m, ph, NULL, &s, &err) == RSP_OK);
    if (!s)
        return;
    sim_state_t st;
    for (int k = 0; k < 2000; k++)
        CHECK(sim_step(s, &err) == RSP_OK);
    sim_read(s, &st);
    CHECK(st.contact_mask == 0xf);
    CHECK(!st.chassis_floor && !st.link_floor && st.saturated == 0);
    CHECK_NEAR(st.normal_force, rsp_model_total_mass(m) * 9.81, 0.01 * rsp_model_total_mass(m) * 9.81);
    CHECK(st.have_cop && fabs(st.cop[0]) < 0.1 && fabs(st.cop[1]) < 0.1);
    CHECK_NEAR(st.body_pos[2], rsp_model_nominal_height(m), 0.01);
    double q[RSP_NUM_JOINTS] = {0}, qd[RSP_NUM_JOINTS] = {0};
    q[3] = NAN;
    CHECK(sim_set_target(s, q, qd, &err) == RSP_EINVAL);
    CHECK(strstr(err.message, "FR_q4") != NULL);
    sim_destroy(s);
}

/* A servo a million times too stiff and without a torque limit blows the
 * state up: the step says so and every later step refuses. */
static void test_divergence_stops(const rsp_model_t *m)
{
    rsp_physics_params_t ph;
    rsp_physics_params_default(&ph);
    rsp_err_t err;
    CHECK(rsp_physics_params_set(&ph, "kp", 5e10, &err) == RSP_OK);
    CHECK(rsp_physics_params_set(&ph, "torque_limit", 1e9, &err) == RSP_OK);
    sim_t *s = NULL;
    CHECK(sim_create(m, &ph, NULL, &s, &err) == RSP_OK);
    if (!s)
        return;
    sim_state_t st;
    sim_read(s, &st);
    double q[RSP_NUM_JOINTS], qd[RSP_NUM_JOINTS] = {0};
    memcpy(q, st.q, sizeof q);
    q[1] += 0.5;
    CHECK(sim_set_target(s, q, qd, &err) == RSP_OK);
    int rc = RSP_OK, k = 0;
    for (; k < 5000 && rc == RSP_OK; k++)
        rc = sim_step(s, &err);
    CHECK_MSG(rc == RSP_EIO, "no divergence in %d steps", k);
    CHECK(strstr(err.message, "diverged") != NULL);
    CHECK(sim_step(s, &err) == RSP_EIO);
    sim_destroy(s);
}

/* The verdict on fed states: a stance sole sliding 10 mm is a 10 mm slip, a
 * chassis on the floor is a fall, a planned swing foot on the floor 50 mm
 * early puts the CoP outside the support. */
static void test_verdict_catches(const rsp_model_t *m)
{
    phys_monitor_t pm;
    rsp_err_t err;
    const pm_params_t pp = {.fall_height = 0.3, .fall_tilt = 0.5, .touchdown_tol = 0.02};
    CHECK(pm_init(&pm, m, &pp, &err) == RSP_OK);
    rsp_config_t c;
    rsp_model_nominal_config(m, &c);
    pm_plan_sample_t ps = {.stance_mask = 0xe, .in_plan = 1};
    memcpy(ps.q, c.q, sizeof ps.q);
    ps.body[2] = rsp_model_nominal_height(m);
    sim_state_t st = {.contact_mask = 0xf, .have_cop = 1};
    st.body_pos[2] = ps.body[2];
    double sole[RSP_NUM_LIMBS][3];
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        rsp_limb_frames_t f;
        rsp_limb_fk(m, (rsp_limb_t)l, &c.q[7 * l], &f);
        memcpy(sole[l], f.sole, sizeof sole[l]);
        sole[l][2] = 0;
    }
    /* The plan's body 50 mm higher with the same joints puts every planned
     * sole 50 mm up: FR, the planned swing foot, touches that early. */
    ps.body[2] += 0.05;
    for (int k = 0; k < 100; k++) {
        ps.t = 0.002 * k;
        ps.body[2] -= 1e-5; /* coming down */
        pm_add_plan(&pm, &ps);
        st.t = ps.t;
        memcpy(st.sole, sole, sizeof sole);
        st.sole[1][0] += 1e-4 * k; /* FL slides 10 mm over the run */
        st.cop[0] = sole[0][0];    /* all the load on FR, the swing foot */
        st.cop[1] = sole[0][1];
        st.chassis_floor = (k == 99);
        pm_add_state(&pm, &st);
    }
    pm_finish(&pm);
    CHECK_NEAR(pm.slip_max, 99e-4, 1e-9);
    CHECK(pm.slip_limb == 1);
    CHECK(pm.fell && strcmp(pm.fell_reason, "chassis on the floor") == 0);
    CHECK(pm.early_touchdown > 0.048 && pm.early_touchdown < 0.05);
    CHECK(pm.cop_outside > 0 && pm.cop_min_margin < -0.1);
    pm_free(&pm);
}

int main(void)
{
    rsp_model_params_t mp;
    rsp_model_params_default(&mp);
    rsp_model_t *m = NULL;
    rsp_err_t err;
    if (rsp_model_create(&mp, &m, &err))
        return 1;
    rsp_physics_params_t ph;
    rsp_physics_params_default(&ph);
    CHECK(rsp_physics_params_check(&ph, &err) == RSP_OK);
    CHECK(rsp_physics_params_set(&ph, "solref_timeconst", 0.001, &err) == RSP_EINVAL);
    CHECK(strstr(err.message, "two time steps") != NULL);
    CHECK(rsp_physics_params_set(&ph, "armature", NAN, &err) == RSP_EINVAL);
    CHECK(rsp_physics_params_set(&ph, "bogus", 1, &err) == RSP_EINVAL);
    CHECK(ph.armature == 1.0 && ph.solref_timeconst == 0.005);
    test_mjcf_matches_model(m, &ph);
    test_stands(m, &ph);
    test_divergence_stops(m);
    test_verdict_catches(m);
    rsp_model_destroy(m);
    return rsp_test_finish("test_sim_model");
}
