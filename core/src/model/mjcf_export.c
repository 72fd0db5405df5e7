/* MJCF export of the model for MuJoCo (rsp_model_write_mjcf, rsp_physics.h):
 * the URDF's bodies and joints (robot_description.h) nested as MJCF bodies
 * under a free-floating chassis, plus the simulation parameters of
 * docs/physics.md. MuJoCo 2.2 reads it with mj_loadXML. */
#include "rsp/rsp_physics.h"

#include "robot_description.h"
#include "rsp/rsp_kinematics.h"
#include "rsp_math.h"

#include <stddef.h>
#include <string.h>

void rsp_physics_params_default(rsp_physics_params_t *p)
{
    /* Reasons and sensitivities: docs/physics.md. */
    p->timestep = 0.001;
    p->kp = 50000.0;
    p->kd = 450.0;
    p->torque_limit = 800.0;
    p->armature = 1.0;
    p->joint_damping = 5.0;
    p->friction_slide = 0.8;
    p->friction_torsion = 0.005;
    p->friction_roll = 0.0001;
    p->sole_thickness = 0.02;
    p->solref_timeconst = 0.005;
    p->solref_dampratio = 1.0;
}

typedef struct field {
    const char *name;
    size_t offset;
    int may_be_zero;
} field_t;

#define F(n, z) {#n, offsetof(rsp_physics_params_t, n), z}
static const field_t FIELDS[] = {F(timestep, 0),         F(kp, 0),               F(kd, 0),
                                 F(torque_limit, 0),
                                 F(armature, 0),         F(joint_damping, 1),    F(friction_slide, 1),
                                 F(friction_torsion, 1), F(friction_roll, 1),    F(sole_thickness, 0),
                                 F(solref_timeconst, 0), F(solref_dampratio, 0)};
#undef F
#define N_FIELDS ((int)(sizeof FIELDS / sizeof FIELDS[0]))

static double *field_ptr(rsp_physics_params_t *p, int i) { return (double *)((char *)p + FIELDS[i].offset); }

int rsp_physics_params_check(const rsp_physics_params_t *p, rsp_err_t *err)
{
    if (!p)
        return rsp_err_set(err, RSP_EINVAL, "physics: NULL parameters");
    for (int i = 0; i < N_FIELDS; i++) {
        const double v = *field_ptr((rsp_physics_params_t *)p, i);
        if (!isfinite(v) || v < 0 || (!FIELDS[i].may_be_zero && v == 0))
            return rsp_err_set(err, RSP_EINVAL, "physics: %s must be finite and %s, got %g", FIELDS[i].name,
                               FIELDS[i].may_be_zero ? ">= 0" : "> 0", v);
    }
    /* MuJoCo zeroes any control above 1e10 as a bad number. */
    if (p->torque_limit > 1e9)
        return rsp_err_set(err, RSP_EINVAL, "physics: torque_limit %g N m is above 1e9 (MuJoCo drops larger controls)",
                           p->torque_limit);
    /* MuJoCo's soft contacts are stable only with a time constant of at
     * least two steps. */
    if (p->solref_timeconst < 2 * p->timestep)
        return rsp_err_set(err, RSP_EINVAL, "physics: solref_timeconst %g s is below two time steps (%g s)",
                           p->solref_timeconst, 2 * p->timestep);
    return RSP_OK;
}

int rsp_physics_params_set(rsp_physics_params_t *p, const char *name, double value, rsp_err_t *err)
{
    for (int i = 0; i < N_FIELDS; i++) {
        if (strcmp(FIELDS[i].name, name) != 0)
            continue;
        rsp_physics_params_t trial = *p;
        *field_ptr(&trial, i) = value;
        const int rc = rsp_physics_params_check(&trial, err);
        if (!rc)
            *p = trial;
        return rc;
    }
    return rsp_err_set(err, RSP_EINVAL, "physics: no parameter '%s' (see rsp_physics.h)", name);
}

int rsp_physics_params_count(void) { return N_FIELDS; }

const char *rsp_physics_params_name(int i) { return (i >= 0 && i < N_FIELDS) ? FIELDS[i].name : NULL; }

double rsp_physics_params_get(const rsp_physics_params_t *p, int i)
{
    return (i >= 0 && i < N_FIELDS) ? *field_ptr((rsp_physics_params_t *)p, i) : NAN;
}


double rsp_model_nominal_height(const rsp_model_t *model)
{
    rsp_config_t nominal;
    rsp_model_nominal_config(model, &nominal);
    double z = 0.0;
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        rsp_limb_frames_t f;
        rsp_limb_fk(model, (rsp_limb_t)l, &nominal.q[RSP_LIMB_JOINTS * l], &f);
        z -= f.sole[2] / RSP_NUM_LIMBS;
    }
    return z;
}

/* Unit quaternion (w, x, y, z) of a row-major rotation (Shepperd's method:
 * the largest of the four candidates keeps the square root well away from 0). */
static void rotation_to_quat(const double R[9], double q[4])
{
    const double tr = R[0] + R[4] + R[8];
    if (tr > R[0] && tr > R[4] && tr > R[8]) {
        const double s = 2.0 * sqrt(1.0 + tr);
        q[0] = 0.25 * s;
        q[1] = (R[7] - R[5]) / s;
        q[2] = (R[2] - R[6]) / s;
        q[3] = (R[3] - R[1]) / s;
    } else if (R[0] >= R[4] && R[0] >= R[8]) {
        const double s = 2.0 * sqrt(1.0 + R[0] - R[4] - R[8]);
        q[0] = (R[7] - R[5]) / s;
        q[1] = 0.25 * s;
        q[2] = (R[1] + R[3]) / s;
        q[3] = (R[2] + R[6]) / s;
    } else if (R[4] >= R[8]) {
        const double s = 2.0 * sqrt(1.0 + R[4] - R[0] - R[8]);
        q[0] = (R[2] - R[6]) / s;
        q[1] = (R[1] + R[3]) / s;
        q[2] = 0.25 * s;
        q[3] = (R[5] + R[7]) / s;
    } else {
        const double s = 2.0 * sqrt(1.0 + R[8] - R[0] - R[4]);
        q[0] = (R[3] - R[1]) / s;
        q[1] = (R[2] + R[6]) / s;
        q[2] = (R[5] + R[7]) / s;
        q[3] = 0.25 * s;
    }
    if (q[0] < 0)
        for (int i = 0; i < 4; i++)
            q[i] = -q[i];
}

static void indent(FILE *o, int depth)
{
    for (int i = 0; i < depth; i++)
        fputs("  ", o);
}

static void write_inertial(FILE *o, int depth, const rsp_body_inertia_t *b)
{
    const double *I = b->inertia;
    indent(o, depth);
    fprintf(o, "<inertial pos=\"%.17g %.17g %.17g\" mass=\"%.17g\" fullinertia=\"%.17g %.17g %.17g %.17g %.17g %.17g\"/>\n",
            b->com[0], b->com[1], b->com[2], b->mass, I[0], I[4], I[8], I[1], I[2], I[5]);
}

static void write_header(FILE *o, const rsp_model_t *m, const rsp_physics_params_t *ph)
{
    char hex[65];
    rsp_model_hash_hex(m, hex);
    fprintf(o, "<?xml version=\"1.0\"?>\n"
               "<!-- RoboSimian for MuJoCo, written by rsp (model hash %s);\n"
               "     frames and masses: docs/model.md, simulation parameters: docs/physics.md of rsp -->\n"
               "<mujoco model=\"robosimian_rsp\">\n"
               "  <compiler angle=\"radian\" inertiafromgeom=\"false\"/>\n"
               /* Euler with the servo law evaluated per step; elliptic cones model
                * Coulomb friction without pyramid bias. */
               "  <option timestep=\"%.17g\" integrator=\"Euler\" gravity=\"0 0 %.17g\" cone=\"elliptic\"/>\n"
               "  <size njmax=\"2000\" nconmax=\"400\"/>\n"
               "  <default>\n"
               "    <joint limited=\"true\" armature=\"%.17g\" damping=\"%.17g\"/>\n"
               "    <geom contype=\"0\" conaffinity=\"0\" group=\"1\"/>\n"
               "    <motor ctrllimited=\"true\" ctrlrange=\"%.17g %.17g\"/>\n"
               "    <default class=\"contact\">\n"
               "      <geom contype=\"1\" conaffinity=\"0\" group=\"3\" condim=\"4\" friction=\"%.17g %.17g %.17g\""
               " solref=\"%.17g %.17g\" rgba=\"0.5 0.5 0.5 0.3\"/>\n"
               "    </default>\n"
               "  </default>\n",
            hex, ph->timestep, -m->p.gravity, ph->armature, ph->joint_damping, -ph->torque_limit, ph->torque_limit,
            ph->friction_slide, ph->friction_torsion, ph->friction_roll, ph->solref_timeconst, ph->solref_dampratio);
}

/* The chassis boxes (main and cross), centred at the B origin. */
static void write_chassis_geoms(FILE *o, const rsp_model_t *m)
{
    const double *bm = m->p.box_main, *bc = m->p.box_cross;
    fprintf(o,
            "      <geom name=\"chassis_main\" class=\"contact\" type=\"box\" size=\"%.17g %.17g %.17g\"/>\n"
            "      <geom name=\"chassis_cross\" class=\"contact\" type=\"box\" size=\"%.17g %.17g %.17g\"/>\n"
            "      <geom name=\"chassis_main_visual\" type=\"box\" size=\"%.17g %.17g %.17g\" rgba=\"0.44 0.48 0.54 1\"/>\n"
            "      <geom name=\"chassis_cross_visual\" type=\"box\" size=\"%.17g %.17g %.17g\" rgba=\"0.38 0.42 0.48 1\"/>\n"
            "      <site name=\"imu\" pos=\"0 0 0\"/>\n",
            bm[0] / 2, bm[1] / 2, bm[2] / 2, bc[0] / 2, bc[1] / 2, bc[2] / 2, bm[0] / 2, bm[1] / 2, bm[2] / 2,
            bc[0] / 2, bc[1] / 2, bc[2] / 2);
}

/* Link k's capsules (contact against the floor for the tubes, visual for all)
 * and, on link 7, the sole disc and the sole site. */
static void write_link_geoms(FILE *o, int depth, const rsp_model_t *m, const rsp_physics_params_t *ph,
                             const char *ln, int k)
{
    double a[2][3], b[2][3], r, rgb[3];
    const int n = rd_link_segments(m, k, a, b, &r);
    rd_link_rgb(k, rgb);
    for (int s = 0; s < n; s++) {
        /* The foot capsule would reach below the sole by its radius: visual only. */
        const int contact = (k != 6);
        indent(o, depth);
        fprintf(o, "<geom name=\"%s_link%d_%s%d\" %stype=\"capsule\" size=\"%.17g\" "
                   "fromto=\"%.17g %.17g %.17g %.17g %.17g %.17g\" rgba=\"%.3g %.3g %.3g 1\"/>\n",
                ln, k + 1, contact ? "tube" : "foot", s, contact ? "class=\"contact\" " : "", r, a[s][0], a[s][1],
                a[s][2], b[s][0], b[s][1], b[s][2], rgb[0], rgb[1], rgb[2]);
    }
    if (k != 6)
        return;
    /* The sole: a disc whose lower face is the sole plane through F, normal x7. */
    const double df = m->p.foot_length;
    indent(o, depth);
    fprintf(o, "<geom name=\"%s_sole\" class=\"contact\" type=\"cylinder\" size=\"%.17g\" "
               "fromto=\"%.17g 0 0 %.17g 0 0\" rgba=\"0.07 0.07 0.07 1\"/>\n",
            ln, m->p.foot_radius, df - ph->sole_thickness, df);
    indent(o, depth);
    fprintf(o, "<site name=\"%s_sole\" pos=\"%.17g 0 0\"/>\n", ln, df);
}

static void write_limb(FILE *o, const rsp_model_t *m, const rsp_physics_params_t *ph, int l)
{
    const char *ln = rsp_limb_name((rsp_limb_t)l);
    for (int k = 0; k < RSP_LIMB_JOINTS; k++) {
        double xyz[3], R[9], q[4];
        rd_joint_origin(m, l, k, xyz, R);
        rotation_to_quat(R, q);
        const int depth = 3 + k;
        indent(o, depth);
        fprintf(o, "<body name=\"%s_link%d\" pos=\"%.17g %.17g %.17g\" quat=\"%.17g %.17g %.17g %.17g\">\n", ln, k + 1,
                xyz[0], xyz[1], xyz[2], q[0], q[1], q[2], q[3]);
        indent(o, depth + 1);
        fprintf(o, "<joint name=\"%s_j%d\" type=\"hinge\" axis=\"%s\" range=\"%.17g %.17g\"/>\n", ln, k + 1,
                rd_joint_is_pitch(k) ? "0 -1 0" : "1 0 0", m->p.q_min[k], m->p.q_max[k]);
        write_inertial(o, depth + 1, &m->body[RSP_BODY_INDEX(l, k)]);
        write_link_geoms(o, depth + 1, m, ph, ln, k);
    }
    /* The wheel is rigid on link 7; its mass data are in the link 7 frame. */
    indent(o, 3 + RSP_LIMB_JOINTS);
    fprintf(o, "<body name=\"%s_wheel\">\n", ln);
    write_inertial(o, 4 + RSP_LIMB_JOINTS, &m->body[RSP_BODY_INDEX(l, 7)]);
    indent(o, 3 + RSP_LIMB_JOINTS);
    fprintf(o, "</body>\n");
    for (int k = RSP_LIMB_JOINTS - 1; k >= 0; k--) {
        indent(o, 3 + k);
        fprintf(o, "</body>\n");
    }
}

static void write_actuators_and_key(FILE *o, const rsp_model_t *m)
{
    fprintf(o, "  <actuator>\n");
    for (int l = 0; l < RSP_NUM_LIMBS; l++)
        for (int k = 0; k < RSP_LIMB_JOINTS; k++) {
            const char *ln = rsp_limb_name((rsp_limb_t)l);
            fprintf(o, "    <motor name=\"%s_j%d\" joint=\"%s_j%d\"/>\n", ln, k + 1, ln, k + 1);
        }
    fprintf(o, "  </actuator>\n");
    rsp_config_t nominal;
    rsp_model_nominal_config(m, &nominal);
    fprintf(o, "  <keyframe>\n    <key name=\"nominal\" qpos=\"0 0 %.17g 1 0 0 0", rsp_model_nominal_height(m));
    for (int j = 0; j < RSP_NUM_JOINTS; j++)
        fprintf(o, " %.17g", nominal.q[j]);
    fprintf(o, "\"/>\n  </keyframe>\n");
}

int rsp_model_write_mjcf(const rsp_model_t *model, const rsp_physics_params_t *phys, FILE *out, rsp_err_t *err)
{
    if (!model || !phys || !out)
        return rsp_err_set(err, RSP_EINVAL, "mjcf: NULL argument");
    int rc = rsp_physics_params_check(phys, err);
    if (rc)
        return rc;
    write_header(out, model, phys);
    fprintf(out, "  <worldbody>\n"
                 "    <light name=\"sun\" directional=\"true\" pos=\"0 0 4\" dir=\"0 0 -1\"/>\n"
                 "    <geom name=\"floor\" type=\"plane\" size=\"0 0 1\" contype=\"0\" conaffinity=\"1\" group=\"0\""
                 " condim=\"4\" friction=\"%.17g %.17g %.17g\" rgba=\"0.80 0.79 0.76 1\"/>\n",
            phys->friction_slide, phys->friction_torsion, phys->friction_roll);
    fprintf(out, "    <body name=\"chassis\" pos=\"0 0 %.17g\">\n      <freejoint name=\"root\"/>\n",
            rsp_model_nominal_height(model));
    write_inertial(out, 3, &model->body[RSP_BODY_CHASSIS]);
    write_chassis_geoms(out, model);
    for (int l = 0; l < RSP_NUM_LIMBS; l++)
        write_limb(out, model, phys, l);
    fprintf(out, "    </body>\n  </worldbody>\n");
    write_actuators_and_key(out, model);
    fprintf(out, "</mujoco>\n");
    if (fflush(out) != 0 || ferror(out))
        return rsp_err_set(err, RSP_EIO, "mjcf: write failed");
    return RSP_OK;
}
