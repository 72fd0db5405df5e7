/* rsp-kin: limb kinematics from the command line (Ha & Byl sec. I.B; foot
 * pose convention of rsp_kinematics.h, IK families of rsp_ik.h).
 *   rsp-kin fk --limb L Q1 .. Q7     FK of one limb, one line of JSON
 *   rsp-kin ik --limb L --x X --y Y --z Z --yaw PSI [--pitch TH] [--roll R]
 *              [--foot-yaw FY]         every IK solution, one line of JSON
 * fk prints the same angles ik reads, so `ik` of `fk`'s output (with
 * --foot-yaw) contains the original joints. Exit codes: 0 ok, 1 runtime
 * failure, 2 (CLI_EXIT_USAGE) bad arguments. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli_args.h"
#include "json_out.h"
#include "rsp/rsp_ik.h"
#include "rsp/rsp_kinematics.h"

static const char *PROG = "rsp-kin";

static void usage(FILE *o)
{
    fprintf(o,
            "usage: rsp-kin fk --limb FR|FL|RR|RL Q1 Q2 Q3 Q4 Q5 Q6 Q7\n"
            "       rsp-kin ik --limb FR|FL|RR|RL --x X --y Y --z Z --yaw PSI\n"
            "                  [--pitch TH] [--roll R] [--foot-yaw FY]\n"
            "       rsp-kin --help\n"
            "  fk  joints (rad) -> {\"j7\", \"sole\" (m, body frame B), \"yaw\", \"pitch\",\n"
            "      \"roll\" (link-6 foot angles, rad), \"foot_yaw\" (sole heading = yaw - q7)}\n"
            "      Options end after --limb's value, so negative angles need no quoting.\n"
            "  ik  J7 position (m, B) and foot angles (rad; pitch, roll default 0) ->\n"
            "      {\"solutions\": [{\"family\" 1..8, \"q\", \"within_limits\",\n"
            "      \"collision_free\"}, ...]}; q7 = yaw - foot_yaw (0 without --foot-yaw).\n"
            "  Exit status: 0 ok, 1 failure, 2 bad arguments.\n");
}

static int parse_limb(const char *s, rsp_limb_t *limb)
{
    if (rsp_limb_from_name(s, limb) != 0) {
        cli_error(PROG, "--limb expects FR, FL, RR or RL, got '%s'", s);
        return -1;
    }
    return 0;
}


static int finish(json_t *w)
{
    json_newline(w);
    if (fflush(stdout) != 0 || json_status(w) != 0) {
        cli_error(PROG, "%s", w->nonfinite ? "result is not finite" : "cannot write output");
        return 1;
    }
    return 0;
}

static int cmd_fk(int argc, char **argv)
{
    const char *limb_s = NULL;
    const char *pos[RSP_LIMB_JOINTS + 1];
    int npos = 0, options = 1;
    for (int i = 0; i < argc;) {
        const char *a = argv[i];
        if (options && strncmp(a, "--", 2) == 0) {
            if (cli_is_flag(a, "--help")) {
                usage(stdout);
                return 0;
            }
            if (cli_is_flag(a, "--")) {
                options = 0;
                i++;
                continue;
            }
            if (!cli_is_flag(a, "--limb")) {
                cli_error(PROG, "fk: unknown option '%s' (see --help)", a);
                return CLI_EXIT_USAGE;
            }
            if (cli_take_string(PROG, argc, argv, &i, &limb_s) != 0)
                return CLI_EXIT_USAGE;
            options = 0; /* the rest are joint angles, negative ones too */
            continue;
        }
        if (npos <= RSP_LIMB_JOINTS)
            pos[npos] = a;
        npos++;
        i++;
    }
    if (!limb_s) {
        cli_error(PROG, "fk: missing --limb");
        return CLI_EXIT_USAGE;
    }
    rsp_limb_t limb;
    if (parse_limb(limb_s, &limb) != 0)
        return CLI_EXIT_USAGE;
    if (npos != RSP_LIMB_JOINTS) {
        cli_error(PROG, "fk expects %d joint angles Q1..Q7, got %d", RSP_LIMB_JOINTS, npos);
        return CLI_EXIT_USAGE;
    }
    double q[RSP_LIMB_JOINTS];
    for (int j = 0; j < RSP_LIMB_JOINTS; j++) {
        const int rc = cli_parse_double(pos[j], &q[j]);
        if (rc != 0) {
            cli_error(PROG, "fk: Q%d expects a %snumber, got '%s'", j + 1,
                      rc == -2 ? "finite " : "", pos[j]);
            return CLI_EXIT_USAGE;
        }
    }

    rsp_model_t *m = cli_default_model(PROG);
    if (!m)
        return 1;
    rsp_limb_frames_t f;
    rsp_foot_pose_t pose;
    double foot_yaw;
    rsp_limb_fk(m, limb, q, &f);
    rsp_limb_fk_pose(m, limb, q, &pose, &foot_yaw);
    rsp_model_destroy(m);

    json_t w;
    json_init(&w, stdout);
    json_begin_object(&w);
    json_key(&w, "j7");
    json_number_array(&w, f.j7, 3);
    json_key(&w, "sole");
    json_number_array(&w, f.sole, 3);
    json_key(&w, "yaw");
    json_number(&w, pose.yaw);
    json_key(&w, "pitch");
    json_number(&w, pose.pitch);
    json_key(&w, "roll");
    json_number(&w, pose.roll);
    json_key(&w, "foot_yaw");
    json_number(&w, foot_yaw);
    json_end_object(&w);
    return finish(&w);
}

enum { IK_X, IK_Y, IK_Z, IK_YAW, IK_PITCH, IK_ROLL, IK_FOOT_YAW, IK_NUM };

static int cmd_ik(int argc, char **argv)
{
    static const char *const names[IK_NUM] = {"--x",     "--y",    "--z",       "--yaw",
                                              "--pitch", "--roll", "--foot-yaw"};
    static const int required[IK_NUM] = {1, 1, 1, 1, 0, 0, 0};
    double val[IK_NUM] = {0, 0, 0, 0, 0, 0, NAN};
    int given[IK_NUM] = {0};
    const char *limb_s = NULL;
    for (int i = 0; i < argc;) {
        const char *a = argv[i];
        if (cli_is_flag(a, "--help")) {
            usage(stdout);
            return 0;
        }
        if (cli_is_flag(a, "--limb")) {
            if (limb_s) {
                cli_error(PROG, "ik: --limb given twice");
                return CLI_EXIT_USAGE;
            }
            if (cli_take_string(PROG, argc, argv, &i, &limb_s) != 0)
                return CLI_EXIT_USAGE;
            continue;
        }
        int k = 0;
        while (k < IK_NUM && !cli_is_flag(a, names[k]))
            k++;
        if (k == IK_NUM) {
            if (strncmp(a, "--", 2) == 0)
                cli_error(PROG, "ik: unknown option '%s' (see --help)", a);
            else
                cli_error(PROG, "ik: unexpected argument '%s' (values follow their flag)", a);
            return CLI_EXIT_USAGE;
        }
        if (given[k]) {
            cli_error(PROG, "ik: %s given twice", a);
            return CLI_EXIT_USAGE;
        }
        if (cli_take_double(PROG, argc, argv, &i, &val[k]) != 0)
            return CLI_EXIT_USAGE;
        given[k] = 1;
    }
    if (!limb_s) {
        cli_error(PROG, "ik: missing --limb");
        return CLI_EXIT_USAGE;
    }
    rsp_limb_t limb;
    if (parse_limb(limb_s, &limb) != 0)
        return CLI_EXIT_USAGE;
    for (int k = 0; k < IK_NUM; k++)
        if (required[k] && !given[k]) {
            cli_error(PROG, "ik: missing %s", names[k]);
            return CLI_EXIT_USAGE;
        }

    rsp_foot_pose_t pose = {{val[IK_X], val[IK_Y], val[IK_Z]}, val[IK_YAW], val[IK_PITCH],
                            val[IK_ROLL]};
    rsp_model_t *m = cli_default_model(PROG);
    if (!m)
        return 1;
    rsp_ik_result_t res;
    const int rc = rsp_ik_solve(m, limb, &pose, val[IK_FOOT_YAW], &res);
    rsp_model_destroy(m);
    if (rc != 0) {
        cli_error(PROG, "ik: solver failed: %s", rsp_strerror(rc));
        return 1;
    }

    json_t w;
    json_init(&w, stdout);
    json_begin_object(&w);
    json_key(&w, "solutions");
    json_begin_array(&w);
    for (int s = 0; s < res.count; s++) {
        const rsp_ik_solution_t *sol = &res.sol[s];
        json_begin_object(&w);
        json_key(&w, "family");
        json_int(&w, sol->family);
        json_key(&w, "q");
        json_number_array(&w, sol->q, RSP_LIMB_JOINTS);
        json_key(&w, "within_limits");
        json_bool(&w, sol->within_limits > 0);
        json_key(&w, "collision_free");
        json_bool(&w, sol->collision_free > 0);
        json_end_object(&w);
    }
    json_end_array(&w);
    json_end_object(&w);
    return finish(&w);
}

int main(int argc, char **argv)
{
    if (cli_version(PROG, argc, argv))
        return 0;
    if (argc < 2) {
        cli_error(PROG, "missing command: fk or ik (see --help)");
        return CLI_EXIT_USAGE;
    }
    const char *cmd = argv[1];
    if (cli_is_flag(cmd, "--help") || cli_is_flag(cmd, "-h")) {
        usage(stdout);
        return 0;
    }
    if (strcmp(cmd, "fk") == 0)
        return cmd_fk(argc - 2, argv + 2);
    if (strcmp(cmd, "ik") == 0)
        return cmd_ik(argc - 2, argv + 2);
    cli_error(PROG, "unknown command '%s' (expected fk or ik; see --help)", cmd);
    return CLI_EXIT_USAGE;
}
