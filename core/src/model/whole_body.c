/* Whole-body quantities: poses of the 33 bodies, COM, and world positions of
 * the 198 point masses (Ha & Byl eq. (2) needs them for the true ZMP). */
#include "model_internal.h"
#include "rsp/rsp_kinematics.h"
#include "rsp_math.h"

int rsp_model_body_poses(const rsp_model_t *model, rsp_data_t *data, const rsp_config_t *c)
{
    if (!model || !data || !c)
        return RSP_EINVAL;
    for (int i = 0; i < 3; i++)
        if (!isfinite(c->base_pos[i]))
            return RSP_EINVAL;
    for (int i = 0; i < 9; i++)
        if (!isfinite(c->base_R[i]))
            return RSP_EINVAL;
    /* base_R must be a rotation: R^T R = I and det R = +1 (within 1e-9). */
    double RtR[9];
    m3_tmul(RtR, c->base_R, c->base_R);
    for (int i = 0; i < 9; i++)
        if (fabs(RtR[i] - ((i % 4 == 0) ? 1.0 : 0.0)) > 1e-9)
            return RSP_EINVAL;
    const double *R = c->base_R;
    const double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
                       R[2] * (R[3] * R[7] - R[4] * R[6]);
    if (det < 0.0)
        return RSP_EINVAL;
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        if (!isfinite(c->q[j]))
            return RSP_EINVAL;
    v3_copy(data->body_p[RSP_BODY_CHASSIS], c->base_pos);
    memcpy(data->body_R[RSP_BODY_CHASSIS], c->base_R, sizeof data->body_R[0]);
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        rsp_limb_frames_t f;
        rsp_limb_fk(model, (rsp_limb_t)l, &c->q[RSP_LIMB_JOINTS * l], &f);
        for (int k = 0; k < RSP_LIMB_BODIES; k++) {
            const int src = (k == 7) ? 6 : k; /* the wheel rides on link 7 */
            const int b = RSP_BODY_INDEX(l, k);
            double t[3];
            m3_vmul(t, c->base_R, f.p[src]);
            v3_add(data->body_p[b], c->base_pos, t);
            m3_mul(data->body_R[b], c->base_R, f.R[src]);
        }
    }
    return RSP_OK;
}

int rsp_data_body_pose(const rsp_data_t *data, int body, double pos[3], double R[9])
{
    if (!data || body < 0 || body >= RSP_NUM_BODIES)
        return RSP_EINVAL;
    v3_copy(pos, data->body_p[body]);
    memcpy(R, data->body_R[body], 9 * sizeof(double));
    return RSP_OK;
}

int rsp_model_com(const rsp_model_t *model, rsp_data_t *data, const rsp_config_t *config,
                  double com[3])
{
    int rc = rsp_model_body_poses(model, data, config);
    if (rc)
        return rc;
    double acc[3] = {0, 0, 0};
    for (int b = 0; b < RSP_NUM_BODIES; b++) {
        double w[3];
        m3_vmul(w, data->body_R[b], model->body[b].com);
        v3_add(w, w, data->body_p[b]);
        v3_axpy(acc, acc, model->body[b].mass, w);
    }
    v3_scale(com, acc, 1.0 / model->total_mass);
    return RSP_OK;
}

int rsp_model_point_mass_positions(const rsp_model_t *model, rsp_data_t *data,
                                   const rsp_config_t *config, double pos[][3], double mass[])
{
    int rc = rsp_model_body_poses(model, data, config);
    if (rc)
        return rc;
    for (int b = 0; b < RSP_NUM_BODIES; b++)
        for (int i = 0; i < RSP_BODY_POINT_MASSES; i++) {
            const int n = RSP_BODY_POINT_MASSES * b + i;
            m3_vmul(pos[n], data->body_R[b], model->pm_pos[b][i]);
            v3_add(pos[n], pos[n], data->body_p[b]);
            if (mass)
                mass[n] = model->pm_mass[b][i];
        }
    return RSP_OK;
}

void rsp_model_nominal_config(const rsp_model_t *model, rsp_config_t *config)
{
    (void)model;
    /* N1 of docs/model.md sec. 4 (an exact IK solution for J7 = (0.60,
     * -0.50, -0.60), psi = -90 deg, elbow up), mirrored to every limb. */
    static const double q_n1[RSP_LIMB_JOINTS] = {0.0569, 1.8833, 0.0060, -1.9106, 0.2068, 0.0279, 0.0};
    memset(config, 0, sizeof *config);
    m3_identity(config->base_R);
    for (int l = 0; l < RSP_NUM_LIMBS; l++)
        rsp_mirror_joints((rsp_limb_t)l, q_n1, &config->q[RSP_LIMB_JOINTS * l]);
}
