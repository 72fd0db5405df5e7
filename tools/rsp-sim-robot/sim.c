/* MuJoCo behind sim.h: model loading from memory, the per-step servo law
 * tau = kp (q_sp - q) + kd (qd_sp - qd) saturated at the torque limit
 * (docs/physics.md), and the contact readout. */
#include "sim.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <mujoco/mujoco.h>

struct sim {
    mjModel *m;
    mjData *d;
    rsp_physics_params_t phys;
    int qadr[RSP_NUM_JOINTS], vadr[RSP_NUM_JOINTS], act[RSP_NUM_JOINTS];
    int sole_site[RSP_NUM_LIMBS], sole_geom[RSP_NUM_LIMBS];
    int chassis_body, floor_geom;
    double q_sp[RSP_NUM_JOINTS], qd_sp[RSP_NUM_JOINTS];
    double tau[RSP_NUM_JOINTS];
    int saturated;
    int dead;
};

/* MuJoCo reports through global callbacks: keep the last warning for the
 * caller's message instead of printing from inside a step. */
static char g_last_warning[256];
static void on_mj_warning(const char *msg) { snprintf(g_last_warning, sizeof g_last_warning, "%s", msg); }

static mjModel *load_from_text(const char *xml, size_t len, char *error, int error_sz)
{
    mjVFS *vfs = malloc(sizeof *vfs);
    if (!vfs) {
        snprintf(error, (size_t)error_sz, "out of memory");
        return NULL;
    }
    mj_defaultVFS(vfs);
    mjModel *m = NULL;
    if (len > (size_t)0x7fffffff || mj_makeEmptyFileVFS(vfs, "robosimian.xml", (int)len) != 0) {
        snprintf(error, (size_t)error_sz, "cannot stage the MJCF text in MuJoCo's virtual file system");
    } else {
        const int i = mj_findFileVFS(vfs, "robosimian.xml");
        memcpy(vfs->filedata[i], xml, len);
        m = mj_loadXML("robosimian.xml", vfs, error, error_sz);
    }
    mj_deleteVFS(vfs);
    free(vfs);
    return m;
}

static mjModel *load_model(const rsp_model_t *model, const rsp_physics_params_t *phys, const char *path,
                           rsp_err_t *err)
{
    char error[1000] = "";
    if (path) {
        mjModel *m = mj_loadXML(path, NULL, error, sizeof error);
        if (!m)
            rsp_err_set(err, RSP_EINVAL, "cannot load the MuJoCo model %s: %s", path, error[0] ? error : "unknown error");
        return m;
    }
    char *xml = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&xml, &len);
    if (!f) {
        rsp_err_set(err, RSP_ENOMEM, "cannot open a memory stream for the MJCF text");
        return NULL;
    }
    const int rc = rsp_model_write_mjcf(model, phys, f, err);
    if (fclose(f) != 0 && !rc)
        rsp_err_set(err, RSP_EIO, "cannot finish the MJCF text");
    mjModel *m = NULL;
    if (!rc && xml) {
        m = load_from_text(xml, len, error, sizeof error);
        if (!m)
            rsp_err_set(err, RSP_EINVAL, "MuJoCo refused rsp's MJCF: %s", error);
    }
    free(xml);
    return m;
}

/* Looks up every name the servo and the readout need. */
static int bind_names(sim_t *s, rsp_err_t *err)
{
    const mjModel *m = s->m;
    char name[40];
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        const char *ln = rsp_limb_name((rsp_limb_t)l);
        for (int k = 0; k < RSP_LIMB_JOINTS; k++) {
            snprintf(name, sizeof name, "%s_j%d", ln, k + 1);
            const int j = mj_name2id(m, mjOBJ_JOINT, name), a = mj_name2id(m, mjOBJ_ACTUATOR, name);
            if (j < 0 || m->jnt_type[j] != mjJNT_HINGE || a < 0 || m->actuator_trnid[2 * a] != j)
                return rsp_err_set(err, RSP_EINVAL, "the MuJoCo model lacks hinge joint %s with its motor %s", name, name);
            s->qadr[7 * l + k] = m->jnt_qposadr[j];
            s->vadr[7 * l + k] = m->jnt_dofadr[j];
            s->act[7 * l + k] = a;
        }
        snprintf(name, sizeof name, "%s_sole", ln);
        s->sole_site[l] = mj_name2id(m, mjOBJ_SITE, name);
        s->sole_geom[l] = mj_name2id(m, mjOBJ_GEOM, name);
        if (s->sole_site[l] < 0 || s->sole_geom[l] < 0)
            return rsp_err_set(err, RSP_EINVAL, "the MuJoCo model lacks the sole site and geom %s", name);
    }
    s->chassis_body = mj_name2id(m, mjOBJ_BODY, "chassis");
    s->floor_geom = mj_name2id(m, mjOBJ_GEOM, "floor");
    if (s->chassis_body < 0 || s->floor_geom < 0 || m->body_jntnum[s->chassis_body] != 1 ||
        m->jnt_type[m->body_jntadr[s->chassis_body]] != mjJNT_FREE)
        return rsp_err_set(err, RSP_EINVAL, "the MuJoCo model needs a free-floating body 'chassis' and a geom 'floor'");
    if (mj_name2id(m, mjOBJ_KEY, "nominal") < 0)
        return rsp_err_set(err, RSP_EINVAL, "the MuJoCo model lacks the keyframe 'nominal'");
    return RSP_OK;
}

int sim_create(const rsp_model_t *model, const rsp_physics_params_t *phys, const char *mjcf_path, sim_t **out,
               rsp_err_t *err)
{
    *out = NULL;
    int rc = rsp_physics_params_check(phys, err);
    if (rc)
        return rc;
    sim_t *s = calloc(1, sizeof *s);
    if (!s)
        return rsp_err_set(err, RSP_ENOMEM, "out of memory");
    s->phys = *phys;
    mju_user_warning = on_mj_warning;
    s->m = load_model(model, phys, mjcf_path, err);
    if (!s->m) {
        free(s);
        return err->code ? err->code : RSP_EINVAL;
    }
    rc = bind_names(s, err);
    if (!rc && !(s->d = mj_makeData(s->m)))
        rc = rsp_err_set(err, RSP_ENOMEM, "cannot allocate MuJoCo's data");
    if (rc) {
        sim_destroy(s);
        return rc;
    }
    mj_resetDataKeyframe(s->m, s->d, mj_name2id(s->m, mjOBJ_KEY, "nominal"));
    mj_forward(s->m, s->d);
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        s->q_sp[j] = s->d->qpos[s->qadr[j]];
    *out = s;
    return RSP_OK;
}

void sim_destroy(sim_t *s)
{
    if (!s)
        return;
    if (s->d)
        mj_deleteData(s->d);
    if (s->m)
        mj_deleteModel(s->m);
    free(s);
}

double sim_timestep(const sim_t *s) { return s->m->opt.timestep; }

int sim_reset(sim_t *s, const double body[4], const double q[RSP_NUM_JOINTS], rsp_err_t *err)
{
    for (int i = 0; i < 4; i++)
        if (!isfinite(body[i]))
            return rsp_err_set(err, RSP_EINVAL, "reset: body pose component %d is not finite", i);
    static const double zero[RSP_NUM_JOINTS];
    int rc = sim_set_target(s, q, zero, err);
    if (rc)
        return rc;
    mj_resetData(s->m, s->d);
    double *root = &s->d->qpos[s->m->jnt_qposadr[s->m->body_jntadr[s->chassis_body]]];
    root[0] = body[0];
    root[1] = body[1];
    root[2] = body[2];
    root[3] = cos(0.5 * body[3]);
    root[4] = root[5] = 0.0;
    root[6] = sin(0.5 * body[3]);
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        s->d->qpos[s->qadr[j]] = q[j];
    s->dead = 0;
    mj_forward(s->m, s->d);
    return RSP_OK;
}

int sim_set_target(sim_t *s, const double q[RSP_NUM_JOINTS], const double qd[RSP_NUM_JOINTS], rsp_err_t *err)
{
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        if (!isfinite(q[j]) || !isfinite(qd[j]))
            return rsp_err_set(err, RSP_EINVAL, "setpoint joint %d (%s_q%d) is not finite", j,
                               rsp_limb_name((rsp_limb_t)(j / 7)), j % 7 + 1);
    memcpy(s->q_sp, q, sizeof s->q_sp);
    memcpy(s->qd_sp, qd, sizeof s->qd_sp);
    return RSP_OK;
}

static int state_finite(const mjModel *m, const mjData *d)
{
    for (int i = 0; i < m->nq; i++)
        if (!isfinite(d->qpos[i]))
            return 0;
    for (int i = 0; i < m->nv; i++)
        if (!isfinite(d->qvel[i]))
            return 0;
    return 1;
}

/* MuJoCo answers a bad number by zeroing the control or resetting the whole
 * state and carrying on; each such warning ends the simulation here. */
static int bad_warnings(const mjData *d)
{
    return d->warning[mjWARN_BADQACC].number + d->warning[mjWARN_BADQPOS].number +
           d->warning[mjWARN_BADQVEL].number + d->warning[mjWARN_BADCTRL].number;
}

int sim_step(sim_t *s, rsp_err_t *err)
{
    if (s->dead)
        return rsp_err_set(err, RSP_EIO, "the simulation stopped on a non-finite state");
    const double lim = s->phys.torque_limit;
    s->saturated = 0;
    for (int j = 0; j < RSP_NUM_JOINTS; j++) {
        double tau = s->phys.kp * (s->q_sp[j] - s->d->qpos[s->qadr[j]]) +
                     s->phys.kd * (s->qd_sp[j] - s->d->qvel[s->vadr[j]]);
        if (tau > lim || tau < -lim) {
            tau = tau > 0 ? lim : -lim;
            s->saturated++;
        }
        s->tau[j] = tau;
        s->d->ctrl[s->act[j]] = tau;
    }
    const int bad_before = bad_warnings(s->d);
    mj_step(s->m, s->d);
    const int bad_after = bad_warnings(s->d);
    if (bad_after != bad_before || !state_finite(s->m, s->d)) {
        s->dead = 1;
        return rsp_err_set(err, RSP_EIO, "the simulation diverged at t = %.3f s (%s)", s->d->time,
                           g_last_warning[0] ? g_last_warning : "non-finite state");
    }
    return RSP_OK;
}

/* Z-Y-X angles of a row-major rotation. */
static void rpy_of(const double R[9], double *roll, double *pitch, double *yaw)
{
    *yaw = atan2(R[3], R[0]);
    *pitch = atan2(-R[6], hypot(R[7], R[8]));
    *roll = atan2(R[7], R[8]);
}

static void read_contacts(const sim_t *s, sim_state_t *st)
{
    const mjModel *m = s->m;
    const mjData *d = s->d;
    double fz = 0, mx = 0, my = 0;
    for (int i = 0; i < d->ncon; i++) {
        const mjContact *c = &d->contact[i];
        const int other = c->geom1 == s->floor_geom ? c->geom2 : (c->geom2 == s->floor_geom ? c->geom1 : -1);
        if (other < 0)
            continue;
        mjtNum f[6];
        mj_contactForce(m, d, i, f);
        /* f[0] is the normal force along the contact frame's first axis: the
         * floor's normal (up) whichever geom comes first. */
        const double fn = f[0];
        if (fn <= 0)
            continue;
        if (m->geom_bodyid[other] == s->chassis_body)
            st->chassis_floor = 1;
        int sole = 0;
        for (int l = 0; l < RSP_NUM_LIMBS; l++)
            if (other == s->sole_geom[l]) {
                st->contact_mask |= 1 << l;
                sole = 1;
            }
        if (!sole && m->geom_bodyid[other] != s->chassis_body)
            st->link_floor = 1;
        fz += fn;
        mx += fn * c->pos[0];
        my += fn * c->pos[1];
    }
    st->normal_force = fz;
    st->have_cop = fz > 1e-6;
    st->cop[0] = st->have_cop ? mx / fz : NAN;
    st->cop[1] = st->have_cop ? my / fz : NAN;
}

void sim_read(const sim_t *s, sim_state_t *st)
{
    const mjData *d = s->d;
    memset(st, 0, sizeof *st);
    st->t = d->time;
    for (int j = 0; j < RSP_NUM_JOINTS; j++) {
        st->q[j] = d->qpos[s->qadr[j]];
        st->qd[j] = d->qvel[s->vadr[j]];
        st->tau[j] = s->tau[j];
    }
    st->saturated = s->saturated;
    memcpy(st->body_pos, &d->xpos[3 * s->chassis_body], sizeof st->body_pos);
    memcpy(st->body_R, &d->xmat[9 * s->chassis_body], sizeof st->body_R);
    rpy_of(st->body_R, &st->roll, &st->pitch, &st->yaw);
    for (int l = 0; l < RSP_NUM_LIMBS; l++)
        memcpy(st->sole[l], &d->site_xpos[3 * s->sole_site[l]], sizeof st->sole[l]);
    read_contacts(s, st);
}
