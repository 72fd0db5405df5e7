/* Forward kinematics and geometric Jacobian of one limb (docs/model.md sec. 2):
 * T(q) = Rx(q1) Ry(-q2) Tr(a) Rx(q3) Ry(-q4) Tr(a) Rx(q5) Ry(-q6) Tr(b) Rx(q7)
 * in the limb base frame A_i, whose origin is the shoulder S_i. */
#include "rsp/rsp_kinematics.h"

#include "model_internal.h"
#include "rsp_math.h"

void rsp_limb_fk(const rsp_model_t *model, rsp_limb_t limb, const double q[RSP_LIMB_JOINTS],
                 rsp_limb_frames_t *out)
{
    const rsp_model_params_t *p = &model->p;
    double Rj[9], t[3];
    /* Roll joints (1,3,5,7) rotate about +x, pitch joints (2,4,6) about -y. */
    m3_rotx(Rj, q[0]);
    m3_mul(out->R[0], model->base_R[limb], Rj);
    v3_copy(out->p[0], model->base_origin[limb]);
    for (int k = 1; k < RSP_LIMB_JOINTS; k++) {
        const int pitch = (k & 1);
        if (pitch)
            m3_roty(Rj, -q[k]);
        else
            m3_rotx(Rj, q[k]);
        m3_mul(out->R[k], out->R[k - 1], Rj);
        if (pitch) {
            v3_copy(out->p[k], out->p[k - 1]);
        } else {
            /* Offset a (links 2, 4) or b (link 6) expressed in the previous link. */
            const double *off = (k == 6) ? p->link_b : p->link_a;
            m3_vmul(t, out->R[k - 1], off);
            v3_add(out->p[k], out->p[k - 1], t);
        }
    }
    v3_copy(out->shoulder, out->p[0]);
    v3_copy(out->elbow, out->p[2]);
    v3_copy(out->wrist, out->p[4]);
    v3_copy(out->j7, out->p[6]);
    double x7[3];
    m3_col(x7, out->R[6], 0);
    v3_axpy(out->sole, out->j7, p->foot_length, x7);
}

void rsp_limb_jacobian(const rsp_model_t *model, rsp_limb_t limb, const double q[RSP_LIMB_JOINTS],
                       int point, double J[6 * RSP_LIMB_JOINTS])
{
    rsp_limb_frames_t f;
    rsp_limb_fk(model, limb, q, &f);
    rsp_limb_jacobian_frames(&f, point, J);
}

void rsp_limb_jacobian_frames(const rsp_limb_frames_t *f, int point, double J[6 * RSP_LIMB_JOINTS])
{
    const double *pt = (point == RSP_POINT_SOLE) ? f->sole : f->j7;
    for (int k = 0; k < RSP_LIMB_JOINTS; k++) {
        double axis[3], r[3], v[3];
        m3_col(axis, f->R[k], (k & 1) ? 1 : 0);
        if (k & 1)
            v3_scale(axis, axis, -1.0);
        v3_sub(r, pt, f->p[k]);
        v3_cross(v, axis, r);
        for (int i = 0; i < 3; i++) {
            J[i * RSP_LIMB_JOINTS + k] = v[i];
            J[(3 + i) * RSP_LIMB_JOINTS + k] = axis[i];
        }
    }
}

/* R6 = G M, with M's columns the link-6 axes in G: x6 = -z_G, y6 = -x_G, z6 = y_G. */
static const double M_G_TO_6[9] = {0, -1, 0, 0, 0, 1, -1, 0, 0};

void rsp_link6_rotation(double yaw, double pitch, double roll, double R6[9])
{
    /* G = Rz(yaw) Ry(pitch) Rx(roll), R6 = G M, written out: the products
     * of the three matrices without their zero and unit terms, which are
     * exact, so the same values as the matrix products (an IK solve or
     * table lookup calls this once; the products were ~130 flops of it).
     * No sin/cos for a zero pitch or roll (the planners' vertical feet). */
    const double cy = cos(yaw), sy = sin(yaw);
    const double cp = pitch == 0.0 ? 1.0 : cos(pitch), sp = pitch == 0.0 ? 0.0 : sin(pitch);
    const double cr = roll == 0.0 ? 1.0 : cos(roll), sr = roll == 0.0 ? 0.0 : sin(roll);
    const double A[9] = {cy * cp, -sy, cy * sp, sy * cp, cy, sy * sp, -sp, 0.0, cp}; /* Rz Ry */
    for (int i = 0; i < 3; i++) {
        const double g0 = A[3 * i], g1 = A[3 * i + 1] * cr + A[3 * i + 2] * sr;
        const double g2 = A[3 * i + 1] * (-sr) + A[3 * i + 2] * cr;
        /* columns of M: x6 = -z_G, y6 = -x_G, z6 = y_G */
        R6[3 * i] = -g2;
        R6[3 * i + 1] = -g0;
        R6[3 * i + 2] = g1;
    }
}

void rsp_link6_angles(const double R6[9], double *yaw, double *pitch, double *roll)
{
    double Mt[9], G[9];
    m3_transpose(Mt, M_G_TO_6);
    m3_mul(G, R6, Mt);
    double s = -G[6];
    s = s > 1.0 ? 1.0 : (s < -1.0 ? -1.0 : s);
    *yaw = atan2(G[3], G[0]);
    *pitch = asin(s);
    *roll = atan2(G[7], G[8]);
}

void rsp_limb_fk_pose(const rsp_model_t *model, rsp_limb_t limb, const double q[RSP_LIMB_JOINTS],
                      rsp_foot_pose_t *pose, double *foot_yaw)
{
    rsp_limb_frames_t f;
    rsp_limb_fk(model, limb, q, &f);
    v3_copy(pose->j7, f.j7);
    rsp_link6_angles(f.R[5], &pose->yaw, &pose->pitch, &pose->roll);
    if (foot_yaw)
        *foot_yaw = wrap_pi(pose->yaw - q[6]);
}

void rsp_mirror_joints(rsp_limb_t limb, const double q_in[RSP_LIMB_JOINTS],
                       double q_out[RSP_LIMB_JOINTS])
{
    const double s = (limb == RSP_LIMB_FL || limb == RSP_LIMB_RR) ? -1.0 : 1.0;
    for (int j = 0; j < RSP_LIMB_JOINTS; j++)
        q_out[j] = s * q_in[j];
}

double rsp_mirror_yaw(rsp_limb_t limb, double yaw)
{
    switch (limb) {
    case RSP_LIMB_FL: return wrap_pi(-yaw);
    case RSP_LIMB_RR: return wrap_pi(M_PI - yaw);
    case RSP_LIMB_RL: return wrap_pi(yaw + M_PI);
    default: return yaw;
    }
}

void rsp_mirror_pose(rsp_limb_t limb, const rsp_foot_pose_t *in, rsp_foot_pose_t *out)
{
    rsp_foot_pose_t r = *in;
    const double sx = (limb == RSP_LIMB_RR || limb == RSP_LIMB_RL) ? -1.0 : 1.0;
    const double sy = (limb == RSP_LIMB_FL || limb == RSP_LIMB_RL) ? -1.0 : 1.0;
    r.j7[0] *= sx;
    r.j7[1] *= sy;
    r.yaw = rsp_mirror_yaw(limb, in->yaw);
    /* A reflection reverses the sense of the tilt across the L's plane (roll);
     * the half-turn of RL keeps both tilts. Checked against FK in the tests. */
    if (limb == RSP_LIMB_FL || limb == RSP_LIMB_RR)
        r.roll = -in->roll;
    *out = r;
}
