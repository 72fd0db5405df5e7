/* rsp-model: inspect the robot model.
 *   rsp-model urdf          URDF on stdout
 *   rsp-model mjcf          MuJoCo model (MJCF) on stdout
 *   rsp-model info [--json] hash, masses, nominal-stance COM, limits
 * Exit codes: 0 ok, 1 runtime failure, 2 usage error. Plain C on purpose
 * (no dependency on the shared CLI helpers). */
#include "cli_args.h"
#include "rsp/rsp_kinematics.h"
#include "rsp/rsp_model.h"
#include "rsp/rsp_physics.h"

#include <stdio.h>
#include <string.h>

static void usage(FILE *o)
{
    fprintf(o, "usage: rsp-model urdf\n"
               "       rsp-model mjcf\n"
               "       rsp-model info [--json]\n"
               "       rsp-model --help\n"
               "  urdf   write the model as URDF to stdout (massless base_link root, sole frames,\n"
               "         collision and visual geometry)\n"
               "  mjcf   write the MuJoCo model to stdout: free-floating chassis, floor, sole and\n"
               "         chassis contacts, one torque motor per joint, the simulation parameters\n"
               "         of docs/physics.md and a keyframe 'nominal' standing in N1\n"
               "  info   model hash, bodies and masses, COM at the nominal stance N1\n"
               "         (height above the ground = the soles' plane), joint limits, v_max\n");
}

typedef struct info {
    char hash[65];
    double total, limb, fraction, com[3], ground_z;
} info_t;

static int compute_info(const rsp_model_t *m, info_t *in)
{
    rsp_model_hash_hex(m, in->hash);
    in->total = rsp_model_total_mass(m);
    in->limb = 0.0;
    rsp_body_inertia_t b;
    for (int k = 0; k < RSP_LIMB_BODIES; k++) {
        rsp_model_body_inertia(m, RSP_BODY_INDEX(RSP_LIMB_FR, k), &b);
        in->limb += b.mass;
    }
    in->fraction = RSP_NUM_LIMBS * in->limb / in->total;
    rsp_config_t c;
    rsp_model_nominal_config(m, &c);
    rsp_data_t *d = NULL;
    rsp_err_t err;
    if (rsp_data_create(m, &d, &err) || rsp_model_com(m, d, &c, in->com)) {
        rsp_data_destroy(d);
        return 1;
    }
    rsp_data_destroy(d);
    /* Ground = the sole plane of the nominal stance (base at the origin,
     * level, all four soles at the same height by symmetry). */
    rsp_limb_frames_t f;
    rsp_limb_fk(m, RSP_LIMB_FR, &c.q[0], &f);
    in->ground_z = f.sole[2];
    return 0;
}

static void print_text(const rsp_model_t *m, const info_t *in)
{
    const rsp_model_params_t *p = rsp_model_get_params(m);
    printf("model hash          %s\n", in->hash);
    printf("rigid bodies        %d\n", RSP_NUM_BODIES);
    printf("point masses        %d\n", RSP_NUM_POINT_MASSES);
    printf("total mass          %.6f kg\n", in->total);
    printf("mass per limb       %.6f kg\n", in->limb);
    printf("limb mass fraction  %.4f\n", in->fraction);
    printf("nominal COM in B    (%.6f, %.6f, %.6f) m\n", in->com[0], in->com[1], in->com[2]);
    printf("ground (sole) z     %.6f m\n", in->ground_z);
    printf("COM height          %.6f m above the ground\n", in->com[2] - in->ground_z);
    printf("bodies:\n");
    for (int b = 0; b < RSP_NUM_BODIES; b++) {
        rsp_body_inertia_t bi;
        rsp_model_body_inertia(m, b, &bi);
        printf("  %2d %-12s %10.6f kg\n", b, rsp_model_body_name(m, b), bi.mass);
    }
    printf("joint limits (rad, every limb):\n");
    for (int j = 0; j < RSP_LIMB_JOINTS; j++)
        printf("  q%d  [%.6f, %.6f]\n", j + 1, p->q_min[j], p->q_max[j]);
    printf("v_max               %.6f rad/s\n", p->v_max);
}

static void print_json(const rsp_model_t *m, const info_t *in)
{
    const rsp_model_params_t *p = rsp_model_get_params(m);
    printf("{\n  \"model_hash\": \"%s\",\n", in->hash);
    printf("  \"num_bodies\": %d,\n  \"num_point_masses\": %d,\n", RSP_NUM_BODIES,
           RSP_NUM_POINT_MASSES);
    printf("  \"total_mass\": %.17g,\n  \"limb_mass\": %.17g,\n  \"limb_mass_fraction\": %.17g,\n",
           in->total, in->limb, in->fraction);
    printf("  \"nominal_com\": [%.17g, %.17g, %.17g],\n", in->com[0], in->com[1], in->com[2]);
    printf("  \"ground_z\": %.17g,\n  \"com_height\": %.17g,\n", in->ground_z,
           in->com[2] - in->ground_z);
    printf("  \"bodies\": [");
    for (int b = 0; b < RSP_NUM_BODIES; b++) {
        rsp_body_inertia_t bi;
        rsp_model_body_inertia(m, b, &bi);
        /* Body names are fixed identifiers ("FR_link3"): no escaping needed. */
        printf("%s\n    {\"name\": \"%s\", \"mass\": %.17g}", b ? "," : "",
               rsp_model_body_name(m, b), bi.mass);
    }
    printf("\n  ],\n  \"joint_limits\": [");
    for (int j = 0; j < RSP_LIMB_JOINTS; j++)
        printf("%s\n    {\"joint\": %d, \"min\": %.17g, \"max\": %.17g}", j ? "," : "", j + 1,
               p->q_min[j], p->q_max[j]);
    printf("\n  ],\n  \"v_max\": %.17g\n}\n", p->v_max);
}

int main(int argc, char **argv)
{
    if (cli_version("rsp-model", argc, argv))
        return 0;
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    const char *cmd = argv[1];
    if (strcmp(cmd, "--help") == 0 || strcmp(cmd, "-h") == 0) {
        usage(stdout);
        return 0;
    }
    int json = 0;
    if (strcmp(cmd, "urdf") != 0 && strcmp(cmd, "mjcf") != 0 && strcmp(cmd, "info") != 0) {
        fprintf(stderr, "rsp-model: unknown subcommand '%s'\n", cmd);
        usage(stderr);
        return 2;
    }
    for (int i = 2; i < argc; i++) {
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0) {
            usage(stdout);
            return 0;
        } else if (strcmp(cmd, "info") == 0 && strcmp(argv[i], "--json") == 0) {
            json = 1;
        } else {
            fprintf(stderr, "rsp-model %s: unknown argument '%s'\n", cmd, argv[i]);
            usage(stderr);
            return 2;
        }
    }

    rsp_model_params_t params;
    rsp_model_params_default(&params);
    rsp_model_t *m = NULL;
    rsp_err_t err;
    if (rsp_model_create(&params, &m, &err)) {
        fprintf(stderr, "rsp-model: %s\n", err.message);
        return 1;
    }
    int rc = 0;
    if (strcmp(cmd, "urdf") == 0) {
        if (rsp_model_write_urdf(m, stdout, &err)) {
            fprintf(stderr, "rsp-model: %s\n", err.message);
            rc = 1;
        }
    } else if (strcmp(cmd, "mjcf") == 0) {
        rsp_physics_params_t phys;
        rsp_physics_params_default(&phys);
        if (rsp_model_write_mjcf(m, &phys, stdout, &err)) {
            fprintf(stderr, "rsp-model: %s\n", err.message);
            rc = 1;
        }
    } else {
        info_t in;
        if (compute_info(m, &in)) {
            fprintf(stderr, "rsp-model: nominal COM failed\n");
            rc = 1;
        } else if (json) {
            print_json(m, &in);
        } else {
            print_text(m, &in);
        }
        if (fflush(stdout) != 0 || ferror(stdout)) {
            fprintf(stderr, "rsp-model: write to stdout failed\n");
            rc = 1;
        }
    }
    rsp_model_destroy(m);
    return rc;
}
