/* URDF export of the model (rsp_model_write_urdf): chassis + 4 limbs x
 * (links 1..7 + wheel) = 33 links, 28 revolute joints and 4 fixed wheel
 * joints. Joint frames follow the chain of docs/model.md sec. 2 exactly, so
 * URDF tools (check_urdf, RViz, Pinocchio) see the same FK as rsp_limb_fk. */
#include "model_internal.h"
#include "rsp_math.h"

#include <stdio.h>

/* URDF fixed-axis roll-pitch-yaw with R = Rz(yaw) Ry(pitch) Rx(roll).
 * The limb mounts R_A = Rz(alpha) Ry(+pi/2) sit exactly at the pitch = pi/2
 * singularity, where only roll - yaw is defined and the textbook
 * roll = atan2(R21, R22), yaw = atan2(R10, R00) divide rounding noise by
 * noise. Instead take roll from (R21, R22) (atan2(0, 0) = 0 at the
 * singularity) and then solve yaw given that roll (M. Day's method):
 *   sin(yaw) = sin(r) R02 - cos(r) R01,  cos(yaw) = cos(r) R11 - sin(r) R12,
 * identities that hold for every pitch, so Rz Ry Rx reproduces R to rounding
 * everywhere. */
static void rotation_to_rpy(const double R[9], double rpy[3])
{
    const double pitch = atan2(-R[6], hypot(R[0], R[3]));
    const double roll = atan2(R[7], R[8]);
    const double sr = sin(roll), cr = cos(roll);
    const double yaw = atan2(sr * R[2] - cr * R[1], cr * R[4] - sr * R[5]);
    rpy[0] = roll;
    rpy[1] = pitch;
    rpy[2] = yaw;
}

static void write_inertial(FILE *o, const rsp_body_inertia_t *b)
{
    /* URDF's ixx..izz are inertia tensor entries (ixy = -int x y dm), which is
     * exactly what rsp_model_body_inertia holds: no sign change here. */
    const double *I = b->inertia;
    fprintf(o,
            "    <inertial>\n"
            "      <origin xyz=\"%.17g %.17g %.17g\" rpy=\"0 0 0\"/>\n"
            "      <mass value=\"%.17g\"/>\n"
            "      <inertia ixx=\"%.17g\" ixy=\"%.17g\" ixz=\"%.17g\" iyy=\"%.17g\" iyz=\"%.17g\" "
            "izz=\"%.17g\"/>\n"
            "    </inertial>\n",
            b->com[0], b->com[1], b->com[2], b->mass, I[0], I[1], I[2], I[4], I[5], I[8]);
}

static void write_link(FILE *o, const char *name, const rsp_body_inertia_t *b)
{
    fprintf(o, "  <link name=\"%s\">\n", name);
    write_inertial(o, b);
    fprintf(o, "  </link>\n");
}

int rsp_model_write_urdf(const rsp_model_t *model, FILE *out, rsp_err_t *err)
{
    if (!model || !out)
        return rsp_err_set(err, RSP_EINVAL, "urdf: NULL argument");
    const rsp_model_params_t *p = &model->p;
    fprintf(out, "<?xml version=\"1.0\"?>\n"
                 "<!-- RoboSimian model written by rsp (model hash ");
    char hex[65];
    rsp_model_hash_hex(model, hex);
    fprintf(out, "%s); frames and numbers: docs/model.md of rsp -->\n", hex);
    fprintf(out, "<robot name=\"robosimian_rsp\">\n");
    write_link(out, "chassis", &model->body[RSP_BODY_CHASSIS]);
    static const double zero[3] = {0.0, 0.0, 0.0};
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        const char *ln = rsp_limb_name((rsp_limb_t)l);
        for (int k = 0; k < RSP_LIMB_JOINTS; k++) {
            char name[32];
            snprintf(name, sizeof name, "%s_link%d", ln, k + 1);
            write_link(out, name, &model->body[RSP_BODY_INDEX(l, k)]);
        }
        char wname[32];
        snprintf(wname, sizeof wname, "%s_wheel", ln);
        write_link(out, wname, &model->body[RSP_BODY_INDEX(l, 7)]);

        for (int k = 0; k < RSP_LIMB_JOINTS; k++) {
            /* Joint k+1: roll joints (1, 3, 5, 7) about +x, pitch (2, 4, 6)
             * about -y; origins: S with R_A for joint 1, a for 3 and 5, b for
             * 7, none for the pitch joints (they share the roll joint's point). */
            const int pitch = (k & 1);
            const double *xyz = zero;
            double rpy[3] = {0.0, 0.0, 0.0};
            if (k == 0) {
                xyz = model->base_origin[l];
                rotation_to_rpy(model->base_R[l], rpy);
            } else if (k == 2 || k == 4) {
                xyz = p->link_a;
            } else if (k == 6) {
                xyz = p->link_b;
            }
            char parent[32], child[32];
            if (k == 0)
                snprintf(parent, sizeof parent, "chassis");
            else
                snprintf(parent, sizeof parent, "%s_link%d", ln, k);
            snprintf(child, sizeof child, "%s_link%d", ln, k + 1);
            fprintf(out,
                    "  <joint name=\"%s_j%d\" type=\"revolute\">\n"
                    "    <parent link=\"%s\"/>\n"
                    "    <child link=\"%s\"/>\n"
                    "    <origin xyz=\"%.17g %.17g %.17g\" rpy=\"%.17g %.17g %.17g\"/>\n"
                    "    <axis xyz=\"%s\"/>\n"
                    "    <limit lower=\"%.17g\" upper=\"%.17g\" velocity=\"%.17g\" effort=\"1000\"/>\n"
                    "  </joint>\n",
                    ln, k + 1, parent, child, xyz[0], xyz[1], xyz[2], rpy[0], rpy[1], rpy[2],
                    pitch ? "0 -1 0" : "1 0 0", p->q_min[k], p->q_max[k], p->v_max);
        }
        /* The wheel's mass data are already in the link 7 frame. */
        fprintf(out,
                "  <joint name=\"%s_wheel_fixed\" type=\"fixed\">\n"
                "    <parent link=\"%s_link7\"/>\n"
                "    <child link=\"%s\"/>\n"
                "    <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>\n"
                "  </joint>\n",
                ln, ln, wname);
    }
    fprintf(out, "</robot>\n");
    if (fflush(out) != 0 || ferror(out))
        return rsp_err_set(err, RSP_EIO, "urdf: write failed");
    return RSP_OK;
}
