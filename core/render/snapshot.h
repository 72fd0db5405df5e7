/* Off-screen PNG snapshots of the robot for the daemon's logs (daemon issue:
 * "Snapshots: off-screen PNGs rendered with OSMesa ... written atomically
 * into the log dir ... off the real-time path").
 *
 * One picture shows: the ground (z = 0) with a 0.1 m grid (1 m lines
 * darker, fading into the background with distance); the chassis as its two
 * collision boxes (params box_main, box_cross; the front face lighter); each
 * limb as the capsules of rsp_collision.h (tube_radius; links 2 blue, 4 red,
 * 6 green, the colours of Ha & Byl's figures) with dark actuator drums on
 * the pitch axes at S, E, W and on the foot-spin axis at J7, and a dark post
 * from S up into the chassis; the foot J7 -> F and the sole disc of
 * foot_radius at F, black for stance feet and orange for swing feet (a soft
 * shadow under a sole in the air); the support region (convex hull of the
 * stance sole discs, i.e. of the sole centres widened by foot_radius) filled
 * translucent yellow on the ground, the hull of the sole centres outlined in
 * amber; the COM as a magenta sphere with a dashed drop line, a magenta ring
 * and dot on the ground; the ZMP as a cyan diamond with a dark outline and
 * cross arms on the ground; the planned foot path as an orange line strip
 * with balls at its ends and its dashed ground projection; obstacle boxes
 * (world, axis-aligned) in brick brown, the +x face darker. Markers hidden
 * behind the robot are drawn see-through. An optional caption goes on a
 * white banner at the top left (5 x 8 pixel font, scaled by height / 240).
 *
 * Camera: perspective (30 deg vertical field of view), looking at the body
 * from the robot's front-left and above (40 deg left of the body's heading,
 * 30 deg up; the body's roll and pitch do not move it). Distance and target
 * (relative to the body) are fixed at create time so that the nominal stance
 * with room around each foot (12 cm out, 20 cm up) fills the view with a
 * margin, centred: every snapshot of a walking robot has it at the same place
 * and scale, and the ground grid shows its motion. Lighting: one directional
 * light plus ambient, no specular term (a lit surface keeps its hue: lit
 * colour = base colour x brightness). Rendering is supersampled 2 x 2 (for
 * images up to 2048 x 2048) and box-filtered down; llvmpipe is
 * deterministic, so the same scene gives the same pixels.
 *
 * Threads: a renderer is one OSMesa context. It is bound to the calling
 * thread at the start of each render and unbound at its end (so it replaces
 * whatever GL context that thread had current); use one renderer per thread,
 * or serialise the calls. Renders take tens of milliseconds: keep them off
 * the real-time path. The model must outlive the renderer.
 *
 * Link order: the library links OSMesa before GLU (and never libGL), else
 * every gl* call would go to GLVND without a context and the images would be
 * black; rsp_snapshot_create checks that GL answers and fails otherwise. */
#ifndef RSP_SNAPSHOT_H
#define RSP_SNAPSHOT_H

#include "rsp/rsp_error.h"
#include "rsp/rsp_model.h"

#ifdef __cplusplus
extern "C" {
#endif

#define RSP_SNAPSHOT_MIN_SIZE 64
#define RSP_SNAPSHOT_MAX_SIZE 4096

typedef struct rsp_snapshot rsp_snapshot_t;

/* OSMesa context + buffers, width/height 64..4096; all allocation of the
 * renderer is done here (a render allocates only inside libpng/zlib and
 * Mesa). RSP_EINVAL for bad arguments, RSP_ENOMEM when memory or the OSMesa
 * context cannot be had, RSP_EIO if GL does not answer on the new context
 * (e.g. a link order that routes gl* calls to libGL). */
int rsp_snapshot_create(const rsp_model_t *model, int width, int height, rsp_snapshot_t **out,
                        rsp_err_t *err);
void rsp_snapshot_destroy(rsp_snapshot_t *s); /* NULL is fine */

typedef struct rsp_snapshot_scene {
    rsp_config_t config;          /* body pose in the world (ground z = 0) + 28 joints (rsp_model.h) */
    unsigned stance_mask;         /* bit l: limb l (RSP_LIMB_FR = 0, FL, RR, RL) on the ground */
    int has_com;
    double com[3];                /* whole-body COM, world */
    int has_zmp;
    double zmp[2];                /* ZMP on the ground, world */
    int n_path;
    const double (*path)[3];      /* planned foot path (world points), may be NULL when n_path = 0 */
    const char *caption;          /* optional one-line caption (printable ASCII; others drawn as '?'), may be NULL */
    int n_boxes;                  /* obstacle boxes (world, axis-aligned), 0..RSP_SNAPSHOT_MAX_BOXES */
    const double (*box_center)[3], (*box_half)[3]; /* centres and half sizes, may be NULL when n_boxes = 0 */
} rsp_snapshot_scene_t;
#define RSP_SNAPSHOT_MAX_BOXES 64

/* Render the scene and write it as an 8-bit RGB PNG of the renderer's size,
 * atomically: png_path.tmp.PID is written, fsync'ed and renamed onto
 * png_path, then the directory is fsync'ed. Validates the scene first:
 * every number finite, base_R a rotation (orthonormal within 1e-6, det > 0),
 * stance_mask within 0..15, n_path >= 0 (path not NULL when n_path > 0);
 * RSP_EINVAL with the offending field named and nothing written. RSP_EIO
 * when the file cannot be written (no temporary file is left behind), or
 * when GL reports an error. */
int rsp_snapshot_render(rsp_snapshot_t *s, const rsp_snapshot_scene_t *scene, const char *png_path,
                        rsp_err_t *err);

/* Output size of the renderer. */
int rsp_snapshot_width(const rsp_snapshot_t *s);
int rsp_snapshot_height(const rsp_snapshot_t *s);

#ifdef __cplusplus
}
#endif
#endif
