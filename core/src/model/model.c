/* Model construction and validation: limb base frames, the 33 rigid bodies
 * (link 6 with the force/torque adapter and sensor merged rigidly, docs/model.md
 * "Decisions"), their point masses and the model hash. */
#include "model_internal.h"
#include "rsp_math.h"

#include <stdlib.h>
#include <stdio.h>

static const char *const limb_names[RSP_NUM_LIMBS] = {"FR", "FL", "RR", "RL"};

const char *rsp_limb_name(rsp_limb_t limb)
{
    return ((unsigned)limb < RSP_NUM_LIMBS) ? limb_names[limb] : "??";
}

int rsp_limb_from_name(const char *name, rsp_limb_t *limb)
{
    for (int i = 0; name && i < RSP_NUM_LIMBS; i++)
        if (strcmp(name, limb_names[i]) == 0) {
            *limb = (rsp_limb_t)i;
            return RSP_OK;
        }
    return RSP_EINVAL;
}

/* Inertia tensor from a listed spec. Sign convention of the products: see
 * rsp_model_params_t.products_are_integrals (tensor I_xy = -int xy dm). */
static void spec_tensor(const rsp_mass_spec_t *s, int products_are_integrals, double I[9])
{
    const double sg = products_are_integrals ? -1.0 : 1.0;
    I[0] = s->moments[0];
    I[4] = s->moments[1];
    I[8] = s->moments[2];
    I[1] = I[3] = sg * s->products[0];
    I[2] = I[6] = sg * s->products[1];
    I[5] = I[7] = sg * s->products[2];
}

/* Add body b (mass, com, inertia about its com) into accumulator acc, both in
 * the same frame, by the parallel-axis theorem. */
static void merge_body(rsp_body_inertia_t *acc, const rsp_body_inertia_t *b)
{
    const double m = acc->mass + b->mass;
    double c[3];
    for (int i = 0; i < 3; i++)
        c[i] = (acc->mass * acc->com[i] + b->mass * b->com[i]) / m;
    double I[9] = {0};
    const rsp_body_inertia_t *parts[2] = {acc, b};
    for (int k = 0; k < 2; k++) {
        double d[3];
        v3_sub(d, parts[k]->com, c);
        const double dd = v3_dot(d, d);
        for (int i = 0; i < 3; i++)
            for (int j = 0; j < 3; j++)
                I[3 * i + j] += parts[k]->inertia[3 * i + j] +
                                parts[k]->mass * ((i == j ? dd : 0.0) - d[i] * d[j]);
    }
    acc->mass = m;
    v3_copy(acc->com, c);
    memcpy(acc->inertia, I, sizeof I);
}

static void body_from_spec(rsp_body_inertia_t *b, const rsp_mass_spec_t *s, int pai)
{
    b->mass = s->mass;
    v3_copy(b->com, s->com);
    spec_tensor(s, pai, b->inertia);
}

static int finite_n(const double *v, int n)
{
    for (int i = 0; i < n; i++)
        if (!isfinite(v[i]))
            return 0;
    return 1;
}

static int check_spec(const rsp_mass_spec_t *s, const char *name, rsp_err_t *err)
{
    if (!finite_n(&s->mass, 1) || !finite_n(s->com, 3) || !finite_n(s->moments, 3) ||
        !finite_n(s->products, 3))
        return rsp_err_set(err, RSP_EINVAL, "model: %s mass data not finite", name);
    if (!(s->mass > 0.0))
        return rsp_err_set(err, RSP_EINVAL, "model: %s mass %g must be > 0", name, s->mass);
    return RSP_OK;
}

static int validate(const rsp_model_params_t *p, rsp_err_t *err)
{
    if (!finite_n(p->link_a, 3) || !finite_n(p->link_b, 3) || !isfinite(p->foot_length) ||
        !isfinite(p->foot_radius) || !isfinite(p->tube_radius) || !isfinite(p->v_max) ||
        !finite_n(p->box_main, 3) || !finite_n(p->box_cross, 3) || !isfinite(p->gravity))
        return rsp_err_set(err, RSP_EINVAL, "model: geometry parameter not finite");
    if (!(p->link_a[0] > 0.0) || !(p->link_b[0] > 0.0))
        return rsp_err_set(err, RSP_EINVAL, "model: link lengths a.x=%g, b.x=%g must be > 0",
                           p->link_a[0], p->link_b[0]);
    if (p->link_a[2] != 0.0 || p->link_b[2] != 0.0)
        return rsp_err_set(err, RSP_EINVAL,
                           "model: link offsets must lie in the x-y plane (a.z=%g, b.z=%g): "
                           "the geometric IK assumes intersecting joint axes", p->link_a[2], p->link_b[2]);
    if (!(p->foot_length >= 0.0) || !(p->foot_radius > 0.0) || !(p->tube_radius > 0.0))
        return rsp_err_set(err, RSP_EINVAL, "model: foot length/radius or tube radius out of range");
    if (!(p->v_max > 0.0))
        return rsp_err_set(err, RSP_EINVAL, "model: v_max %g rad/s must be > 0", p->v_max);
    if (!(p->gravity > 0.0))
        return rsp_err_set(err, RSP_EINVAL, "model: gravity %g must be > 0", p->gravity);
    for (int i = 0; i < 3; i++)
        if (!(p->box_main[i] > 0.0) || !(p->box_cross[i] > 0.0))
            return rsp_err_set(err, RSP_EINVAL, "model: chassis box sizes must be > 0");
    for (int l = 0; l < RSP_NUM_LIMBS; l++)
        if (!finite_n(p->shoulder[l], 3) || !isfinite(p->mount_yaw[l]))
            return rsp_err_set(err, RSP_EINVAL, "model: %s mount not finite", limb_names[l]);
    for (int j = 0; j < RSP_LIMB_JOINTS; j++) {
        if (!isfinite(p->q_min[j]) || !isfinite(p->q_max[j]) || !(p->q_min[j] < p->q_max[j]) ||
            p->q_min[j] < -2.0 * M_PI || p->q_max[j] > 2.0 * M_PI)
            return rsp_err_set(err, RSP_EINVAL,
                               "model: joint %d limits [%g, %g] must be ordered within [-2pi, 2pi]",
                               j + 1, p->q_min[j], p->q_max[j]);
    }
    if (p->products_are_integrals != 0 && p->products_are_integrals != 1)
        return rsp_err_set(err, RSP_EINVAL, "model: products_are_integrals must be 0 or 1");
    const struct { const rsp_mass_spec_t *s; const char *n; } specs[] = {
        {&p->chassis, "chassis"}, {&p->pitch_link, "pitch link"}, {&p->roll_link, "roll link"},
        {&p->ft_adapter, "FT adapter"}, {&p->ft_sensor, "FT sensor"}, {&p->link7, "link 7"},
        {&p->wheel, "wheel"}};
    for (size_t i = 0; i < sizeof specs / sizeof specs[0]; i++) {
        int rc = check_spec(specs[i].s, specs[i].n, err);
        if (rc)
            return rc;
    }
    return RSP_OK;
}

static const char *const limb_body_names[RSP_LIMB_BODIES] = {
    "link1", "link2", "link3", "link4", "link5", "link6", "link7", "wheel"};

int rsp_model_create(const rsp_model_params_t *params, rsp_model_t **out, rsp_err_t *err)
{
    if (!params || !out)
        return rsp_err_set(err, RSP_EINVAL, "model: NULL argument");
    *out = NULL;
    int rc = validate(params, err);
    if (rc)
        return rc;
    rsp_model_t *m = calloc(1, sizeof *m);
    if (!m)
        return rsp_err_set(err, RSP_ENOMEM, "model: out of memory");
    m->p = *params;
    const rsp_model_params_t *p = &m->p;
    const int pai = p->products_are_integrals;

    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        double Rz[9], Ry[9];
        m3_rotz(Rz, p->mount_yaw[l]);
        m3_roty(Ry, M_PI / 2.0);
        m3_mul(m->base_R[l], Rz, Ry);
        v3_copy(m->base_origin[l], p->shoulder[l]);
    }

    /* The eight body types of a limb, identical in every limb's own frames. */
    rsp_body_inertia_t limb_body[RSP_LIMB_BODIES];
    body_from_spec(&limb_body[0], &p->pitch_link, pai);
    body_from_spec(&limb_body[1], &p->roll_link, pai);
    body_from_spec(&limb_body[2], &p->pitch_link, pai);
    body_from_spec(&limb_body[3], &p->roll_link, pai);
    body_from_spec(&limb_body[4], &p->pitch_link, pai);
    body_from_spec(&limb_body[5], &p->roll_link, pai);
    rsp_body_inertia_t part;
    body_from_spec(&part, &p->ft_adapter, pai);
    merge_body(&limb_body[5], &part);
    body_from_spec(&part, &p->ft_sensor, pai);
    merge_body(&limb_body[5], &part);
    body_from_spec(&limb_body[6], &p->link7, pai);
    /* Wheel: listed moments are about (x7, -z7, y7) = its own (x, y, z=spin). */
    {
        const rsp_mass_spec_t *w = &p->wheel;
        rsp_body_inertia_t *b = &limb_body[7];
        double Iw[9];
        spec_tensor(w, pai, Iw);
        const double R[9] = {1, 0, 0, 0, 0, 1, 0, -1, 0}; /* columns x_w, y_w, z_w in link 7 */
        double T[9], Rt[9];
        m3_transpose(Rt, R);
        m3_mul(T, R, Iw);
        m3_mul(b->inertia, T, Rt);
        b->mass = w->mass;
        v3_copy(b->com, w->com);
    }
    body_from_spec(&m->body[RSP_BODY_CHASSIS], &p->chassis, pai);
    snprintf(m->body_name[RSP_BODY_CHASSIS], sizeof m->body_name[0], "chassis");
    for (int l = 0; l < RSP_NUM_LIMBS; l++)
        for (int k = 0; k < RSP_LIMB_BODIES; k++) {
            m->body[RSP_BODY_INDEX(l, k)] = limb_body[k];
            snprintf(m->body_name[RSP_BODY_INDEX(l, k)], sizeof m->body_name[0], "%s_%s",
                     limb_names[l], limb_body_names[k]);
        }

    m->total_mass = 0.0;
    for (int b = 0; b < RSP_NUM_BODIES; b++) {
        double min_eig, slack;
        rc = rsp_inertia_check(m->body[b].inertia, &min_eig, &slack);
        if (rc || !(min_eig > 0.0) || slack < 0.0) {
            rc = rsp_err_set(err, RSP_EINVAL,
                             "model: body %s inertia is not physical (min eigenvalue %g, "
                             "triangle slack %g)", m->body_name[b], min_eig, slack);
            free(m);
            return rc;
        }
        rc = rsp_point_masses_from_inertia(&m->body[b], m->pm_mass[b], m->pm_pos[b]);
        if (rc) {
            rc = rsp_err_set(err, rc, "model: point masses of %s failed", m->body_name[b]);
            free(m);
            return rc;
        }
        m->total_mass += m->body[b].mass;
    }
    rsp_model_compute_hash(p, m->hash);
    *out = m;
    return RSP_OK;
}

void rsp_model_destroy(rsp_model_t *model) { free(model); }

int rsp_data_create(const rsp_model_t *model, rsp_data_t **out, rsp_err_t *err)
{
    if (!model || !out)
        return rsp_err_set(err, RSP_EINVAL, "data: NULL argument");
    *out = calloc(1, sizeof **out);
    if (!*out)
        return rsp_err_set(err, RSP_ENOMEM, "data: out of memory");
    return RSP_OK;
}

void rsp_data_destroy(rsp_data_t *data) { free(data); }

const rsp_model_params_t *rsp_model_get_params(const rsp_model_t *model) { return &model->p; }

void rsp_model_hash(const rsp_model_t *model, uint8_t hash[32]) { memcpy(hash, model->hash, 32); }

void rsp_model_limb_base(const rsp_model_t *model, rsp_limb_t limb, double origin[3], double R[9])
{
    v3_copy(origin, model->base_origin[limb]);
    memcpy(R, model->base_R[limb], 9 * sizeof(double));
}

int rsp_model_body_inertia(const rsp_model_t *model, int body, rsp_body_inertia_t *out)
{
    if (body < 0 || body >= RSP_NUM_BODIES || !out)
        return RSP_EINVAL;
    *out = model->body[body];
    return RSP_OK;
}

const char *rsp_model_body_name(const rsp_model_t *model, int body)
{
    return (body >= 0 && body < RSP_NUM_BODIES) ? model->body_name[body] : "??";
}

double rsp_model_total_mass(const rsp_model_t *model) { return model->total_mass; }

int rsp_model_point_masses(const rsp_model_t *model, int body, double mass[6], double pos[6][3])
{
    if (body < 0 || body >= RSP_NUM_BODIES)
        return RSP_EINVAL;
    memcpy(mass, model->pm_mass[body], sizeof model->pm_mass[body]);
    memcpy(pos, model->pm_pos[body], sizeof model->pm_pos[body]);
    return RSP_OK;
}
