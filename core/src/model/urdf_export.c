/* URDF export of the model (rsp_model_write_urdf): a massless base_link,
 * the chassis on it, 4 limbs x (links 1..7, wheel, sole frame) = 38 links,
 * 28 revolute joints and 9 fixed ones, collision and visual geometry (the
 * chassis boxes, the link capsules as cylinders and spheres, the sole discs)
 * in the snapshot colours. Joint frames follow the chain of docs/model.md sec. 2 exactly, so
 * URDF tools (check_urdf, RViz, Pinocchio) see the same FK as rsp_limb_fk. */
#include "robot_description.h"
#include "rsp/rsp_physics.h"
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

static void write_material(FILE *o, const char *name, const double rgb[3])
{
    fprintf(o, "  <material name=\"%s\"><color rgba=\"%.3g %.3g %.3g 1\"/></material>\n", name, rgb[0], rgb[1], rgb[2]);
}

/* One shape as both visual and collision geometry. */
static void write_shape(FILE *o, const char *geometry, const double xyz[3], const double rpy[3], const char *material)
{
    static const char *const tag[2] = {"visual", "collision"};
    for (int i = 0; i < 2; i++) {
        fprintf(o, "    <%s>\n      <origin xyz=\"%.17g %.17g %.17g\" rpy=\"%.17g %.17g %.17g\"/>\n"
                   "      <geometry>%s</geometry>\n",
                tag[i], xyz[0], xyz[1], xyz[2], rpy[0], rpy[1], rpy[2], geometry);
        if (i == 0 && material)
            fprintf(o, "      <material name=\"%s\"/>\n", material);
        fprintf(o, "    </%s>\n", tag[i]);
    }
}

/* A capsule (URDF has none): a cylinder along the segment and a sphere at
 * each end. The cylinder's z axis turns onto the segment's direction. */
static void write_capsule(FILE *o, const double a[3], const double b[3], double r, const char *material)
{
    double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    static const double none[3] = {0, 0, 0};
    char g[96];
    snprintf(g, sizeof g, "<sphere radius=\"%.17g\"/>", r);
    write_shape(o, g, a, none, material);
    write_shape(o, g, b, none, material);
    if (len <= 0)
        return;
    for (int i = 0; i < 3; i++)
        d[i] /= len;
    /* Rotation with z = d: pitch about y, then yaw about z (fixed axes). */
    const double rpy[3] = {0.0, acos(d[2] > 1 ? 1 : (d[2] < -1 ? -1 : d[2])), atan2(d[1], d[0])};
    const double mid[3] = {0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])};
    snprintf(g, sizeof g, "<cylinder radius=\"%.17g\" length=\"%.17g\"/>", r, len);
    write_shape(o, g, mid, rpy, material);
}

static void write_link(FILE *o, const rsp_model_t *m, int l, int k)
{
    char name[32];
    snprintf(name, sizeof name, "%s_link%d", rsp_limb_name((rsp_limb_t)l), k + 1);
    fprintf(o, "  <link name=\"%s\">\n", name);
    write_inertial(o, &m->body[RSP_BODY_INDEX(l, k)]);
    double a[2][3], b[2][3], r;
    const int n = rd_link_segments(m, k, a, b, &r);
    char material[16];
    snprintf(material, sizeof material, "link%d", k + 1);
    for (int i = 0; i < n; i++)
        write_capsule(o, a[i], b[i], r, material);
    fprintf(o, "  </link>\n");
}

static void write_chassis(FILE *o, const rsp_model_t *m)
{
    fprintf(o, "  <link name=\"base_link\"/>\n"
               "  <joint name=\"base_to_chassis\" type=\"fixed\">\n"
               "    <parent link=\"base_link\"/>\n    <child link=\"chassis\"/>\n"
               "    <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>\n  </joint>\n"
               "  <link name=\"chassis\">\n");
    write_inertial(o, &m->body[RSP_BODY_CHASSIS]);
    static const double zero[3] = {0, 0, 0};
    const double *boxes[2] = {m->p.box_main, m->p.box_cross};
    for (int i = 0; i < 2; i++) {
        char g[128];
        snprintf(g, sizeof g, "<box size=\"%.17g %.17g %.17g\"/>", boxes[i][0], boxes[i][1], boxes[i][2]);
        write_shape(o, g, zero, zero, "chassis");
    }
    fprintf(o, "  </link>\n");
}

/* The sole frame: at the sole centre F, z out of the sole (-x7), x along z7. */
static void write_sole(FILE *o, const rsp_model_t *m, const char *ln, double thickness)
{
    fprintf(o, "  <link name=\"%s_sole\">\n", ln);
    char g[128];
    snprintf(g, sizeof g, "<cylinder radius=\"%.17g\" length=\"%.17g\"/>", m->p.foot_radius, thickness);
    const double xyz[3] = {0, 0, 0.5 * thickness}, none[3] = {0, 0, 0};
    write_shape(o, g, xyz, none, "sole");
    fprintf(o, "  </link>\n"
               "  <joint name=\"%s_sole_fixed\" type=\"fixed\">\n"
               "    <parent link=\"%s_link7\"/>\n    <child link=\"%s_sole\"/>\n"
               "    <origin xyz=\"%.17g 0 0\" rpy=\"0 %.17g 0\"/>\n  </joint>\n",
            ln, ln, ln, m->p.foot_length, -M_PI / 2);
}

/* effort: the simulation's torque limit (docs/physics.md); the paper gives none. */
static void write_joint(FILE *o, const rsp_model_t *m, int l, int k, double effort)
{
    const char *ln = rsp_limb_name((rsp_limb_t)l);
    double xyz[3], R[9], rpy[3];
    rd_joint_origin(m, l, k, xyz, R);
    rotation_to_rpy(R, rpy);
    char parent[32];
    if (k == 0)
        snprintf(parent, sizeof parent, "chassis");
    else
        snprintf(parent, sizeof parent, "%s_link%d", ln, k);
    fprintf(o,
            "  <joint name=\"%s_j%d\" type=\"revolute\">\n"
            "    <parent link=\"%s\"/>\n"
            "    <child link=\"%s_link%d\"/>\n"
            "    <origin xyz=\"%.17g %.17g %.17g\" rpy=\"%.17g %.17g %.17g\"/>\n"
            "    <axis xyz=\"%s\"/>\n"
            "    <limit lower=\"%.17g\" upper=\"%.17g\" velocity=\"%.17g\" effort=\"%.17g\"/>\n"
            "  </joint>\n",
            ln, k + 1, parent, ln, k + 1, xyz[0], xyz[1], xyz[2], rpy[0], rpy[1], rpy[2],
            rd_joint_is_pitch(k) ? "0 -1 0" : "1 0 0", m->p.q_min[k], m->p.q_max[k], m->p.v_max, effort);
}

static void write_materials(FILE *o)
{
    static const double chassis[3] = {0.44, 0.48, 0.54}, sole[3] = {0.07, 0.07, 0.07};
    write_material(o, "chassis", chassis);
    write_material(o, "sole", sole);
    for (int k = 0; k < RSP_LIMB_JOINTS; k++) {
        char name[16];
        double rgb[3];
        snprintf(name, sizeof name, "link%d", k + 1);
        rd_link_rgb(k, rgb);
        write_material(o, name, rgb);
    }
}

int rsp_model_write_urdf(const rsp_model_t *model, FILE *out, rsp_err_t *err)
{
    if (!model || !out)
        return rsp_err_set(err, RSP_EINVAL, "urdf: NULL argument");
    char hex[65];
    rsp_model_hash_hex(model, hex);
    rsp_physics_params_t phys;
    rsp_physics_params_default(&phys);
    fprintf(out, "<?xml version=\"1.0\"?>\n"
                 "<!-- RoboSimian model written by rsp (model hash %s); frames and numbers: docs/model.md of rsp.\n"
                 "     base_link is a massless root (KDL, RViz); the chassis hangs on it by a fixed joint. -->\n"
                 "<robot name=\"robosimian_rsp\">\n", hex);
    write_materials(out);
    write_chassis(out, model);
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        const char *ln = rsp_limb_name((rsp_limb_t)l);
        for (int k = 0; k < RSP_LIMB_JOINTS; k++) {
            write_link(out, model, l, k);
            write_joint(out, model, l, k, phys.torque_limit);
        }
        /* The wheel's mass data are already in the link 7 frame. */
        fprintf(out, "  <link name=\"%s_wheel\">\n", ln);
        write_inertial(out, &model->body[RSP_BODY_INDEX(l, 7)]);
        fprintf(out,
                "  </link>\n"
                "  <joint name=\"%s_wheel_fixed\" type=\"fixed\">\n"
                "    <parent link=\"%s_link7\"/>\n"
                "    <child link=\"%s_wheel\"/>\n"
                "    <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>\n"
                "  </joint>\n",
                ln, ln, ln);
        write_sole(out, model, ln, phys.sole_thickness);
    }
    fprintf(out, "</robot>\n");
    if (fflush(out) != 0 || ferror(out))
        return rsp_err_set(err, RSP_EIO, "urdf: write failed");
    return RSP_OK;
}
