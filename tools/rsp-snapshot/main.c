/* rsp-snapshot: render one off-screen snapshot (core/render/snapshot.h) of a
 * fixed scene, for checking the renderer by eye.
 *   rsp-snapshot --out FILE.png [--phase stance|crawl] [--width W] [--height H]
 *                [--caption TEXT]
 * stance: the nominal stance N1, soles on the ground (z = 0), all four feet
 *         down, the COM and the quasi-static ZMP (= the COM's projection).
 * crawl:  an illustrative one-at-a-time crawl moment (not a planner output):
 *         the body shifted 6 cm back and 6 cm left so the COM is inside the
 *         triangle of FL, RR, RL (their feet kept on their nominal footholds
 *         by IK), the FR foot in the air half-way along its swing (lift
 *         0.10 m straight up, forward 0.15 m, down), its whole path drawn.
 * Exit status: 0 ok, 1 failure, 2 (CLI_EXIT_USAGE) bad arguments. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli_args.h"
#include "rsp/rsp_ik.h"
#include "rsp/rsp_kinematics.h"
#include "snapshot.h"

static const char *PROG = "rsp-snapshot";

/* Under LeakSanitizer: Mesa keeps a few hundred bytes per OSMesa context after
 * OSMesaDestroyContext (bounded, not per frame; see test/render/test_snapshot.c). */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void) { return "leak:libOSMesa.so\n"; }
const char *__lsan_default_options(void);
const char *__lsan_default_options(void) { return "print_suppressions=0"; }

static void usage(FILE *o)
{
    fprintf(o, "usage: rsp-snapshot --out FILE.png [--phase stance|crawl] [--width W] [--height H]\n"
               "                    [--caption TEXT]\n"
               "       rsp-snapshot --help\n"
               "  Renders the nominal stance (stance, default) or an illustrative crawl moment\n"
               "  with the FR foot in the air (crawl) to an RGB PNG (default 800 x 600; sizes\n"
               "  %d..%d). Exit status: 0 ok, 1 failure, 2 bad arguments.\n",
            RSP_SNAPSHOT_MIN_SIZE, RSP_SNAPSHOT_MAX_SIZE);
}

/* Joints of `limb` putting J7 at j7 (body frame) with the nominal foot
 * angles, the IK solution nearest to q_near. */
static int ik_near(const rsp_model_t *m, rsp_limb_t limb, const double j7[3], const double q_near[7],
                   double q[7])
{
    rsp_foot_pose_t pose;
    double foot_yaw;
    rsp_limb_fk_pose(m, limb, q_near, &pose, &foot_yaw);
    memcpy(pose.j7, j7, sizeof pose.j7);
    rsp_ik_result_t res;
    if (rsp_ik_solve(m, limb, &pose, foot_yaw, &res) != 0 || res.count == 0)
        return -1;
    int best = -1;
    double best_d = INFINITY;
    for (int k = 0; k < res.count; k++) {
        double d = 0.0;
        for (int j = 0; j < RSP_LIMB_JOINTS; j++)
            d += (res.sol[k].q[j] - q_near[j]) * (res.sol[k].q[j] - q_near[j]);
        if (d < best_d) {
            best_d = d;
            best = k;
        }
    }
    memcpy(q, res.sol[best].q, sizeof res.sol[best].q);
    return 0;
}

#define PATH_N 61
#define CAPTION_MAX 160

/* The command line's settings. */
typedef struct snapshot_opts {
    const char *out, *phase, *caption;
    int width, height;
    int crawl; /* --phase crawl */
} snapshot_opts_t;

/* Reads the command line into *o: -1 to go on, else the exit status (0 after --help). */
static int snapshot_parse_args(int argc, char **argv, snapshot_opts_t *o)
{
    o->out = NULL;
    o->phase = "stance";
    o->caption = NULL;
    o->width = 800;
    o->height = 600;
    for (int i = 1; i < argc;) { /* the readers advance i past flag and value */
        if (cli_is_flag(argv[i], "--help") || cli_is_flag(argv[i], "-h")) {
            usage(stdout);
            return 0;
        } else if (cli_is_flag(argv[i], "--out")) {
            if (cli_take_string(PROG, argc, argv, &i, &o->out))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(argv[i], "--phase")) {
            if (cli_take_string(PROG, argc, argv, &i, &o->phase))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(argv[i], "--caption")) {
            if (cli_take_string(PROG, argc, argv, &i, &o->caption))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(argv[i], "--width")) {
            if (cli_take_int_in(PROG, argc, argv, &i, &o->width, RSP_SNAPSHOT_MIN_SIZE, RSP_SNAPSHOT_MAX_SIZE))
                return CLI_EXIT_USAGE;
        } else if (cli_is_flag(argv[i], "--height")) {
            if (cli_take_int_in(PROG, argc, argv, &i, &o->height, RSP_SNAPSHOT_MIN_SIZE, RSP_SNAPSHOT_MAX_SIZE))
                return CLI_EXIT_USAGE;
        } else {
            cli_error(PROG, "unknown argument '%s' (see --help)", argv[i]);
            return CLI_EXIT_USAGE;
        }
    }
    if (!o->out) {
        cli_error(PROG, "--out FILE.png is required");
        return CLI_EXIT_USAGE;
    }
    o->crawl = strcmp(o->phase, "crawl") == 0;
    if (!o->crawl && strcmp(o->phase, "stance") != 0) {
        cli_error(PROG, "--phase expects stance or crawl, got '%s'", o->phase);
        return CLI_EXIT_USAGE;
    }
    return -1;
}

/* The FR sole's path in the world from (x0, y0, 0): up, forward (a low arc), down. */
static void snapshot_swing_path(double x0, double y0, double step, double lift, double path[PATH_N][3])
{
    for (int i = 0; i < PATH_N; i++) {
        const double u = (double)i / (PATH_N - 1);
        double x, z;
        if (u < 0.25) {
            x = x0;
            z = lift * u / 0.25;
        } else if (u < 0.75) {
            const double v = (u - 0.25) / 0.5;
            x = x0 + step * (3 * v * v - 2 * v * v * v);
            z = lift + 0.08 * v * (1 - v);
        } else {
            x = x0 + step;
            z = lift * (1.0 - (u - 0.75) / 0.25);
        }
        path[i][0] = x;
        path[i][1] = y0;
        path[i][2] = z;
    }
}

/* The crawl moment: the body shifted, the stance feet kept on their
 * footholds by IK, FR half-way along its swing with its path drawn and the
 * caption in cap. Returns 0, or -1 (message printed) without an IK solution. */
static int snapshot_crawl_scene(const rsp_model_t *m, const rsp_config_t *nom, const double fr_sole[3],
                                rsp_snapshot_scene_t *sc, double path[PATH_N][3], char cap[CAPTION_MAX])
{
    const double shift[2] = {-0.06, 0.06}, step = 0.15, lift = 0.10;
    sc->config.base_pos[0] = shift[0];
    sc->config.base_pos[1] = shift[1];
    /* Stance legs: the same footholds in the world, so J7 moves by -shift in B. */
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        rsp_limb_frames_t fl;
        rsp_limb_fk(m, (rsp_limb_t)l, &nom->q[7 * l], &fl);
        double j7[3] = {fl.j7[0] - shift[0], fl.j7[1] - shift[1], fl.j7[2]};
        if (l == RSP_LIMB_FR) { /* half-way along the swing, at the top */
            j7[0] += 0.5 * step;
            j7[2] += lift + 0.02;
        }
        if (ik_near(m, (rsp_limb_t)l, j7, &nom->q[7 * l], &sc->config.q[7 * l]) != 0) {
            cli_error(PROG, "no IK solution for %s", rsp_limb_name((rsp_limb_t)l));
            return -1;
        }
    }
    sc->stance_mask = 0xF & ~(1u << RSP_LIMB_FR);
    snapshot_swing_path(fr_sole[0], fr_sole[1], step, lift, path);
    sc->path = (const double(*)[3])path;
    sc->n_path = PATH_N;
    snprintf(cap, CAPTION_MAX, "crawl: FR in swing (illustrative path), body shift (%.2f, %.2f) m", shift[0],
             shift[1]);
    return 0;
}

/* The scene's COM and quasi-static ZMP, then the render to o->out. Returns
 * the exit status. */
static int snapshot_draw(const rsp_model_t *m, rsp_snapshot_scene_t *sc, const snapshot_opts_t *o, const char *cap)
{
    int status = 1;
    rsp_err_t err;
    rsp_data_t *data = NULL;
    rsp_snapshot_t *snap = NULL;
    if (rsp_data_create(m, &data, &err) || rsp_model_com(m, data, &sc->config, sc->com)) {
        cli_error(PROG, "COM: %s", err.message);
        goto done;
    }
    sc->has_com = 1;
    sc->has_zmp = 1; /* quasi-static: the ZMP is the COM's ground projection */
    sc->zmp[0] = sc->com[0];
    sc->zmp[1] = sc->com[1];
    sc->caption = o->caption ? o->caption : cap;
    if (rsp_snapshot_create(m, o->width, o->height, &snap, &err)) {
        cli_error(PROG, "%s", err.message);
        goto done;
    }
    if (rsp_snapshot_render(snap, sc, o->out, &err)) {
        cli_error(PROG, "%s", err.message);
        goto done;
    }
    printf("%s: %d x %d, %s, COM (%.3f, %.3f, %.3f) m\n", o->out, o->width, o->height, o->phase, sc->com[0],
           sc->com[1], sc->com[2]);
    status = 0;
done:
    rsp_snapshot_destroy(snap);
    rsp_data_destroy(data);
    return status;
}

int main(int argc, char **argv)
{
    if (cli_version(PROG, argc, argv))
        return 0;
    snapshot_opts_t o;
    const int parsed = snapshot_parse_args(argc, argv, &o);
    if (parsed >= 0)
        return parsed;
    rsp_model_t *m = cli_default_model(PROG);
    if (!m)
        return 1;
    int status = 1;
    rsp_snapshot_scene_t sc;
    memset(&sc, 0, sizeof sc);
    rsp_config_t nom;
    rsp_model_nominal_config(m, &nom);
    rsp_limb_frames_t f;
    rsp_limb_fk(m, RSP_LIMB_FR, &nom.q[0], &f);
    const double height0 = -f.sole[2]; /* body origin above the soles */
    sc.config = nom;
    sc.config.base_pos[2] = height0;
    sc.stance_mask = 0xF;
    double path[PATH_N][3];
    char cap[CAPTION_MAX];
    if (!o.crawl)
        snprintf(cap, sizeof cap, "nominal stance N1: four feet down, ZMP = COM projection");
    if (!o.crawl || snapshot_crawl_scene(m, &nom, f.sole, &sc, path, cap) == 0)
        status = snapshot_draw(m, &sc, &o, cap);
    rsp_model_destroy(m);
    return status;
}
