/* Off-screen PNG snapshots of the robot (see snapshot.h for what is drawn
 * and the threading rules). Fixed-function GL 1.x on an OSMesa (llvmpipe)
 * context, GLU quadrics for cylinders/spheres/discs, libpng for the file. */
#include "snapshot.h"

#include "rsp/rsp_atomic_file.h"
#include "rsp/rsp_support_polygon.h"

#include "rsp/rsp_collision.h"
#include "rsp/rsp_kinematics.h"

#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glu.h>
#include <png.h>

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <setjmp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* ---- look ---------------------------------------------------------------- */

typedef struct { float r, g, b; } rgb_t;

static const rgb_t C_BACKGROUND = {0.93f, 0.94f, 0.95f};
static const rgb_t C_GROUND = {0.80f, 0.79f, 0.76f};
static const rgb_t C_GRID_MINOR = {0.69f, 0.68f, 0.65f};
static const rgb_t C_GRID_MAJOR = {0.50f, 0.49f, 0.47f};
static const rgb_t C_CHASSIS = {0.44f, 0.48f, 0.54f};
static const rgb_t C_CHASSIS_CROSS = {0.38f, 0.42f, 0.48f};
static const rgb_t C_OBSTACLE = {0.62f, 0.36f, 0.24f};
static const rgb_t C_OBSTACLE_FRONT = {0.46f, 0.26f, 0.17f};
static const rgb_t C_CHASSIS_FRONT = {0.82f, 0.84f, 0.88f};
static const rgb_t C_LINK[3] = {{0.18f, 0.36f, 0.86f},  /* link 2, blue */
                                {0.86f, 0.18f, 0.14f},  /* link 4, red */
                                {0.16f, 0.66f, 0.24f}}; /* link 6, green */
static const rgb_t C_ACTUATOR = {0.17f, 0.17f, 0.19f};
static const rgb_t C_FOOT = {0.32f, 0.32f, 0.34f};
static const rgb_t C_SOLE_STANCE = {0.07f, 0.07f, 0.07f};
static const rgb_t C_SOLE_SWING = {1.00f, 0.50f, 0.00f};
static const rgb_t C_SUPPORT_FILL = {1.00f, 0.84f, 0.00f};
static const float SUPPORT_ALPHA = 0.45f;
static const rgb_t C_SUPPORT_EDGE = {0.80f, 0.52f, 0.00f};
static const rgb_t C_COM = {0.86f, 0.10f, 0.80f};
static const rgb_t C_ZMP = {0.00f, 0.72f, 0.86f};
static const rgb_t C_ZMP_EDGE = {0.00f, 0.30f, 0.40f};
static const rgb_t C_PATH = {0.95f, 0.42f, 0.00f};

#define FOVY_DEG 30.0
#define CAM_AZIMUTH_DEG 40.0   /* left of the body's heading */
#define CAM_ELEVATION_DEG 30.0
#define GRID_STEP 0.1
#define GRID_MINOR_HALF 6.0    /* m around the target */
#define GROUND_HALF 20.0
#define SLICES 24
#define SOLE_POINTS 32         /* per sole disc, for the support hull */

struct rsp_snapshot {
    const rsp_model_t *model;
    int width, height; /* output */
    int ss;            /* supersampling factor */
    int rw, rh;        /* render size = ss x output */
    OSMesaContext ctx;
    unsigned char *fb;  /* rw x rh RGBA, OSMesa's colour buffer */
    unsigned char *rd;  /* rw x rh RGB, glReadPixels target (bottom row first) */
    unsigned char *img; /* width x height RGB, top row first */
    GLUquadric *quad;
    /* Camera, fixed relative to the body's heading (set up in create). */
    double cam_dist;      /* eye to target, m */
    double cam_target[3]; /* target relative to the body origin, heading-aligned frame, m */
};

/* ---- small vector helpers ------------------------------------------------ */

static void v_sub(const double a[3], const double b[3], double o[3])
{
    o[0] = a[0] - b[0];
    o[1] = a[1] - b[1];
    o[2] = a[2] - b[2];
}
static double v_dot(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
static double v_norm(const double a[3]) { return sqrt(v_dot(a, a)); }
static void v_cross(const double a[3], const double b[3], double o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}
/* World point of a body-frame point: p + R b. */
static void to_world(const rsp_config_t *c, const double b[3], double w[3])
{
    for (int i = 0; i < 3; i++)
        w[i] = c->base_pos[i] + c->base_R[3 * i] * b[0] + c->base_R[3 * i + 1] * b[1] +
               c->base_R[3 * i + 2] * b[2];
}

static void color(rgb_t c) { glColor3f(c.r, c.g, c.b); }

/* ---- primitives (current modelview) -------------------------------------- */

/* Multiply a frame with origin a and z axis d (unit). */
static void orient_z(const double a[3], const double d[3])
{
    const double t[3] = {fabs(d[2]) < 0.9 ? 0.0 : 1.0, 0.0, fabs(d[2]) < 0.9 ? 1.0 : 0.0};
    double u[3], v[3];
    v_cross(t, d, u);
    const double nu = v_norm(u);
    for (int i = 0; i < 3; i++)
        u[i] /= nu;
    v_cross(d, u, v);
    const GLdouble m[16] = {u[0], u[1], u[2], 0, v[0], v[1], v[2], 0,
                            d[0], d[1], d[2], 0, a[0], a[1], a[2], 1};
    glMultMatrixd(m);
}

static void cylinder(GLUquadric *q, const double a[3], const double b[3], double r, int caps)
{
    double d[3];
    v_sub(b, a, d);
    const double len = v_norm(d);
    if (!(len > 1e-9))
        return;
    for (int i = 0; i < 3; i++)
        d[i] /= len;
    glPushMatrix();
    orient_z(a, d);
    gluCylinder(q, r, r, len, SLICES, 1);
    if (caps) {
        gluQuadricOrientation(q, GLU_INSIDE);
        gluDisk(q, 0.0, r, SLICES, 1);
        gluQuadricOrientation(q, GLU_OUTSIDE);
        glTranslated(0, 0, len);
        gluDisk(q, 0.0, r, SLICES, 1);
    }
    glPopMatrix();
}

/* Cylinder of length len centred at c along unit axis d. */
static void drum(GLUquadric *q, const double c[3], const double d[3], double r, double len)
{
    double a[3], b[3];
    for (int i = 0; i < 3; i++) {
        a[i] = c[i] - 0.5 * len * d[i];
        b[i] = c[i] + 0.5 * len * d[i];
    }
    cylinder(q, a, b, r, 1);
}

static void sphere(GLUquadric *q, const double c[3], double r)
{
    glPushMatrix();
    glTranslated(c[0], c[1], c[2]);
    gluSphere(q, r, SLICES, SLICES / 2 + 2);
    glPopMatrix();
}

static void capsule(GLUquadric *q, const double a[3], const double b[3], double r)
{
    cylinder(q, a, b, r, 0);
    sphere(q, a, r);
    sphere(q, b, r);
}

/* Axis-aligned box |x - c| <= h; face 0 (+x) may get its own colour. */
static void box(const double c[3], const double h[3], rgb_t side, rgb_t front)
{
    static const int axis_sign[6][2] = {{0, 1}, {0, -1}, {1, 1}, {1, -1}, {2, 1}, {2, -1}};
    glBegin(GL_QUADS);
    for (int f = 0; f < 6; f++) {
        const int ax = axis_sign[f][0], sg = axis_sign[f][1];
        const int u = (ax + 1) % 3, v = (ax + 2) % 3;
        double n[3] = {0, 0, 0};
        n[ax] = sg;
        color(f == 0 ? front : side);
        glNormal3dv(n);
        /* Corners counter-clockwise seen from outside. */
        const double su[4] = {-1, 1, 1, -1}, sv[4] = {-1, -1, 1, 1};
        for (int k = 0; k < 4; k++) {
            const int kk = sg > 0 ? k : 3 - k;
            double p[3];
            p[ax] = c[ax] + sg * h[ax];
            p[u] = c[u] + su[kk] * h[u];
            p[v] = c[v] + sv[kk] * h[v];
            glVertex3dv(p);
        }
    }
    glEnd();
}

/* ---- the scene ------------------------------------------------------------ */

typedef struct limb_geom {
    rsp_limb_frames_t f;        /* body frame */
    rsp_limb_capsules_t caps;   /* body frame */
    double sole_w[3];           /* world */
} limb_geom_t;

static void draw_ground(const rsp_snapshot_t *s, const double tgt[3], double fog_start,
                        double fog_end)
{
    const GLfloat fogc[4] = {C_BACKGROUND.r, C_BACKGROUND.g, C_BACKGROUND.b, 1.0f};
    glEnable(GL_FOG);
    glFogi(GL_FOG_MODE, GL_LINEAR);
    glFogfv(GL_FOG_COLOR, fogc);
    glFogf(GL_FOG_START, (GLfloat)fog_start);
    glFogf(GL_FOG_END, (GLfloat)fog_end);
    /* The plane sits behind everything drawn on it (polygon offset). Fog is
     * interpolated per vertex, so the plane and the lines come in 1 m pieces. */
    const double cx = floor(tgt[0]), cy = floor(tgt[1]);
    const int nh = (int)GROUND_HALF;
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1.0f, 4.0f);
    color(C_GROUND);
    glBegin(GL_QUADS);
    for (int i = -nh; i < nh; i++)
        for (int j = -nh; j < nh; j++) {
            glVertex3d(cx + i, cy + j, 0);
            glVertex3d(cx + i + 1, cy + j, 0);
            glVertex3d(cx + i + 1, cy + j + 1, 0);
            glVertex3d(cx + i, cy + j + 1, 0);
        }
    glEnd();
    glDisable(GL_POLYGON_OFFSET_FILL);
    /* Grid lines at exact multiples of 0.1 m in the world (1 m ones darker). */
    const long n0x = lround(floor((tgt[0] - GRID_MINOR_HALF) / GRID_STEP));
    const long n0y = lround(floor((tgt[1] - GRID_MINOR_HALF) / GRID_STEP));
    const long nn = lround(2.0 * GRID_MINOR_HALF / GRID_STEP);
    const long per_m = lround(1.0 / GRID_STEP);
    glLineWidth((GLfloat)s->ss);
    color(C_GRID_MINOR);
    glBegin(GL_LINES);
    for (long i = 0; i <= nn; i++)
        for (long k = 0; k < nn; k += per_m) {
            const long ka = k, kb = k + per_m < nn ? k + per_m : nn;
            if ((n0x + i) % per_m != 0) {
                glVertex3d((n0x + i) * GRID_STEP, (n0y + ka) * GRID_STEP, 0);
                glVertex3d((n0x + i) * GRID_STEP, (n0y + kb) * GRID_STEP, 0);
            }
            if ((n0y + i) % per_m != 0) {
                glVertex3d((n0x + ka) * GRID_STEP, (n0y + i) * GRID_STEP, 0);
                glVertex3d((n0x + kb) * GRID_STEP, (n0y + i) * GRID_STEP, 0);
            }
        }
    glEnd();
    glLineWidth((GLfloat)(1.5 * s->ss));
    color(C_GRID_MAJOR);
    glBegin(GL_LINES);
    for (int i = -nh; i <= nh; i++)
        for (int k = -nh; k < nh; k++) {
            glVertex3d(cx + i, cy + k, 0);
            glVertex3d(cx + i, cy + k + 1, 0);
            glVertex3d(cx + k, cy + i, 0);
            glVertex3d(cx + k + 1, cy + i, 0);
        }
    glEnd();
    glDisable(GL_FOG);
}

/* Chassis and limbs, in the body frame (modelview already carries the pose). */
static void draw_robot(const rsp_snapshot_t *s, const rsp_snapshot_scene_t *sc,
                       const limb_geom_t g[RSP_NUM_LIMBS])
{
    const rsp_model_params_t *p = rsp_model_get_params(s->model);
    GLUquadric *q = s->quad;
    const double o[3] = {0, 0, 0};
    const double hm[3] = {0.5 * p->box_main[0], 0.5 * p->box_main[1], 0.5 * p->box_main[2]};
    /* The cross box is 1 mm lower so the coplanar tops do not fight. */
    const double hc[3] = {0.5 * p->box_cross[0], 0.5 * p->box_cross[1],
                          0.5 * p->box_cross[2] - 0.0005};
    box(o, hm, C_CHASSIS, C_CHASSIS_FRONT);
    box(o, hc, C_CHASSIS_CROSS, C_CHASSIS_CROSS);
    const double tr = p->tube_radius;
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        const rsp_limb_frames_t *f = &g[l].f;
        const rsp_limb_capsules_t *c = &g[l].caps;
        /* Hip: a post from S up to the chassis mid-plane, then into the main box. */
        const double top[3] = {f->shoulder[0], f->shoulder[1], 0.0};
        const double side = f->shoulder[1] >= 0 ? 1.0 : -1.0;
        const double in[3] = {f->shoulder[0], side * 0.5 * hm[1], 0.0};
        color(C_ACTUATOR);
        cylinder(q, f->shoulder, top, 0.8 * tr, 0);
        capsule(q, top, in, 0.8 * tr);
        /* Links 2, 4, 6: two capsules each (the L shapes). */
        for (int k = 0; k < 6; k++) {
            color(C_LINK[k / 2]);
            capsule(q, c->a[k], c->b[k], c->radius[k]);
        }
        /* Actuator drums on the pitch axes at S, E, W (-y of links 2, 4, 6)
         * and on the foot-spin axis at J7. */
        color(C_ACTUATOR);
        for (int k = 1; k <= 5; k += 2) {
            const double ax[3] = {f->R[k][1], f->R[k][4], f->R[k][7]};
            drum(q, f->p[k], ax, 1.25 * tr, 2.4 * tr);
        }
        double x7[3];
        v_sub(f->sole, f->j7, x7);
        const double lf = v_norm(x7);
        if (lf > 1e-9)
            for (int i = 0; i < 3; i++)
                x7[i] /= lf;
        else
            x7[0] = x7[1] = 0, x7[2] = -1;
        drum(q, f->j7, x7, 1.1 * tr, 1.6 * tr);
        /* Foot and sole disc. */
        color(C_FOOT);
        cylinder(q, f->j7, f->sole, 0.55 * p->foot_radius, 0);
        const double th = 0.022;
        const double top_sole[3] = {f->sole[0] - th * x7[0], f->sole[1] - th * x7[1],
                                    f->sole[2] - th * x7[2]};
        color((sc->stance_mask >> l) & 1u ? C_SOLE_STANCE : C_SOLE_SWING);
        cylinder(q, top_sole, f->sole, p->foot_radius, 1);
    }
}

static void ground_disc(double x, double y, double z, double r0, double r1)
{
    glBegin(GL_QUAD_STRIP);
    for (int i = 0; i <= SLICES; i++) {
        const double a = 2.0 * M_PI * i / SLICES;
        glVertex3d(x + r0 * cos(a), y + r0 * sin(a), z);
        glVertex3d(x + r1 * cos(a), y + r1 * sin(a), z);
    }
    glEnd();
}

/* COM, ZMP and the path; `ghost` draws them again where hidden, translucent. */
static void draw_markers(const rsp_snapshot_t *s, const rsp_snapshot_scene_t *sc, int ghost)
{
    const float a = ghost ? 0.35f : 1.0f;
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    if (sc->has_com) {
        glEnable(GL_LIGHTING);
        glColor4f(C_COM.r, C_COM.g, C_COM.b, a);
        sphere(s->quad, sc->com, 0.04);
        glDisable(GL_LIGHTING);
        glLineWidth((GLfloat)(2 * s->ss));
        glEnable(GL_LINE_STIPPLE);
        glLineStipple(3 * s->ss, 0x3F3F);
        glBegin(GL_LINES);
        glVertex3d(sc->com[0], sc->com[1], sc->com[2]);
        glVertex3d(sc->com[0], sc->com[1], 0.003);
        glEnd();
        glDisable(GL_LINE_STIPPLE);
        ground_disc(sc->com[0], sc->com[1], 0.003, 0.075, 0.095); /* around the ZMP diamond */
        ground_disc(sc->com[0], sc->com[1], 0.003, 0.0, 0.014);
    }
    if (sc->has_zmp) {
        /* A filled diamond with a dark outline, and a cross sticking out of it. */
        const double x = sc->zmp[0], y = sc->zmp[1], z = 0.004, d = 0.06, e = 0.10;
        glColor4f(C_ZMP.r, C_ZMP.g, C_ZMP.b, a);
        glBegin(GL_QUADS);
        glVertex3d(x + d, y, z);
        glVertex3d(x, y + d, z);
        glVertex3d(x - d, y, z);
        glVertex3d(x, y - d, z);
        glEnd();
        glColor4f(C_ZMP_EDGE.r, C_ZMP_EDGE.g, C_ZMP_EDGE.b, a);
        glLineWidth((GLfloat)(1.5 * s->ss));
        glBegin(GL_LINES);
        for (int k = 0; k < 4; k++) {
            const double cx = k == 0 ? 1 : k == 1 ? -1 : 0, cy = k == 2 ? 1 : k == 3 ? -1 : 0;
            glVertex3d(x + d * cx, y + d * cy, z + 0.001);
            glVertex3d(x + e * cx, y + e * cy, z + 0.001);
        }
        glEnd();
        glBegin(GL_LINE_LOOP);
        glVertex3d(x + d, y, z + 0.001);
        glVertex3d(x, y + d, z + 0.001);
        glVertex3d(x - d, y, z + 0.001);
        glVertex3d(x, y - d, z + 0.001);
        glEnd();
    }
    if (sc->n_path > 0) {
        /* Its ground projection, thin and dashed, to show where it goes. */
        glColor4f(C_PATH.r, C_PATH.g, C_PATH.b, 0.6f * a);
        glLineWidth((GLfloat)(1.5 * s->ss));
        glEnable(GL_LINE_STIPPLE);
        glLineStipple(2 * s->ss, 0x0F0F);
        glBegin(GL_LINE_STRIP);
        for (int i = 0; i < sc->n_path; i++)
            glVertex3d(sc->path[i][0], sc->path[i][1], 0.003);
        glEnd();
        glDisable(GL_LINE_STIPPLE);
        glColor4f(C_PATH.r, C_PATH.g, C_PATH.b, a);
        glLineWidth((GLfloat)(3 * s->ss));
        glBegin(GL_LINE_STRIP);
        for (int i = 0; i < sc->n_path; i++)
            glVertex3dv(sc->path[i]);
        glEnd();
        /* Balls at its ends. */
        glEnable(GL_LIGHTING);
        sphere(s->quad, sc->path[0], 0.016);
        sphere(s->quad, sc->path[sc->n_path - 1], 0.016);
        glDisable(GL_LIGHTING);
    }
    glDisable(GL_BLEND);
}

static void draw_support(const rsp_snapshot_t *s, const rsp_snapshot_scene_t *sc,
                         const limb_geom_t g[RSP_NUM_LIMBS])
{
    const double rf = rsp_model_get_params(s->model)->foot_radius;
    double pts[RSP_NUM_LIMBS * SOLE_POINTS][2], hull[RSP_NUM_LIMBS * SOLE_POINTS + 1][2];
    double ctr[RSP_NUM_LIMBS][2], chull[RSP_NUM_LIMBS + 1][2];
    int n = 0, nc = 0;
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        if (!((sc->stance_mask >> l) & 1u))
            continue;
        ctr[nc][0] = g[l].sole_w[0];
        ctr[nc][1] = g[l].sole_w[1];
        nc++;
        for (int i = 0; i < SOLE_POINTS; i++) {
            const double a = 2.0 * M_PI * i / SOLE_POINTS;
            pts[n][0] = g[l].sole_w[0] + rf * cos(a);
            pts[n][1] = g[l].sole_w[1] + rf * sin(a);
            n++;
        }
    }
    if (nc == 0)
        return;
    const int nh = rsp_convex_hull(pts, n, hull);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    glColor4f(C_SUPPORT_FILL.r, C_SUPPORT_FILL.g, C_SUPPORT_FILL.b, SUPPORT_ALPHA);
    glBegin(GL_POLYGON);
    for (int i = 0; i < nh; i++)
        glVertex3d(hull[i][0], hull[i][1], 0.001);
    glEnd();
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    color(C_SUPPORT_EDGE);
    glLineWidth((GLfloat)(2 * s->ss));
    const int nch = rsp_convex_hull(ctr, nc, chull);
    glBegin(nch >= 3 ? GL_LINE_LOOP : GL_LINES);
    for (int i = 0; i < nch; i++)
        glVertex3d(chull[i][0], chull[i][1], 0.002);
    glEnd();
}

/* A soft dark disc on the ground under every sole in the air, so a lifted
 * foot reads as lifted. */
static void draw_foot_shadows(const rsp_snapshot_t *s, const limb_geom_t g[RSP_NUM_LIMBS])
{
    const double rf = rsp_model_get_params(s->model)->foot_radius;
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        const double *w = g[l].sole_w;
        if (!(w[2] > 0.005))
            continue;
        glBegin(GL_TRIANGLE_FAN);
        glColor4f(0.0f, 0.0f, 0.0f, 0.30f);
        glVertex3d(w[0], w[1], 0.0015);
        glColor4f(0.0f, 0.0f, 0.0f, 0.0f);
        for (int i = 0; i <= SLICES; i++) {
            const double a = 2.0 * M_PI * i / SLICES;
            glVertex3d(w[0] + 1.3 * rf * cos(a), w[1] + 1.3 * rf * sin(a), 0.0015);
        }
        glEnd();
    }
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
}

static void draw_scene(rsp_snapshot_t *s, const rsp_snapshot_scene_t *sc)
{
    const rsp_config_t *c = &sc->config;
    limb_geom_t g[RSP_NUM_LIMBS];
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        rsp_limb_fk(s->model, (rsp_limb_t)l, &c->q[RSP_LIMB_JOINTS * l], &g[l].f);
        rsp_limb_capsules(s->model, &g[l].f, &g[l].caps);
        to_world(c, g[l].f.sole, g[l].sole_w);
    }
    /* Camera: front-left-above of the body heading, on the body position. */
    const double yaw = atan2(c->base_R[3], c->base_R[0]);
    const double az = yaw + CAM_AZIMUTH_DEG * M_PI / 180.0;
    const double el = CAM_ELEVATION_DEG * M_PI / 180.0;
    const double aspect = (double)s->rw / s->rh;
    const double cy = cos(yaw), sy = sin(yaw), *t0 = s->cam_target;
    const double tgt[3] = {c->base_pos[0] + cy * t0[0] - sy * t0[1],
                           c->base_pos[1] + sy * t0[0] + cy * t0[1], c->base_pos[2] + t0[2]};
    const double dir[3] = {cos(el) * cos(az), cos(el) * sin(az), sin(el)};
    const double dist = s->cam_dist;
    const double eye[3] = {tgt[0] + dist * dir[0], tgt[1] + dist * dir[1], tgt[2] + dist * dir[2]};

    glViewport(0, 0, s->rw, s->rh);
    glClearColor(C_BACKGROUND.r, C_BACKGROUND.g, C_BACKGROUND.b, 1.0f);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glDisable(GL_CULL_FACE);
    glShadeModel(GL_SMOOTH);
    glEnable(GL_NORMALIZE);
    glDisable(GL_LINE_SMOOTH); /* the supersampling smooths; smooth lines bead where segments meet */
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    gluPerspective(FOVY_DEG, aspect, 0.1, 80.0);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    gluLookAt(eye[0], eye[1], eye[2], tgt[0], tgt[1], tgt[2], 0, 0, 1);

    /* Light: directional, from above and a little right of the camera. */
    const double laz = az - 35.0 * M_PI / 180.0, lel = 55.0 * M_PI / 180.0;
    const GLfloat lpos[4] = {(GLfloat)(cos(lel) * cos(laz)), (GLfloat)(cos(lel) * sin(laz)),
                             (GLfloat)sin(lel), 0.0f};
    const GLfloat ldif[4] = {0.72f, 0.72f, 0.72f, 1.0f}, lzero[4] = {0, 0, 0, 1};
    const GLfloat amb[4] = {0.36f, 0.36f, 0.36f, 1.0f};
    glLightfv(GL_LIGHT0, GL_POSITION, lpos);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, ldif);
    glLightfv(GL_LIGHT0, GL_AMBIENT, lzero);
    glLightfv(GL_LIGHT0, GL_SPECULAR, lzero);
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, amb);
    glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_FALSE);
    glEnable(GL_LIGHT0);
    glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
    glEnable(GL_COLOR_MATERIAL);
    const GLfloat mspec[4] = {0, 0, 0, 1};
    glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, mspec);
    gluQuadricNormals(s->quad, GLU_SMOOTH);
    gluQuadricDrawStyle(s->quad, GLU_FILL);
    gluQuadricOrientation(s->quad, GLU_OUTSIDE);

    glDisable(GL_LIGHTING);
    draw_ground(s, tgt, dist + 1.5, dist + 12.0);

    glEnable(GL_LIGHTING);
    const double *R = c->base_R;
    const GLdouble pose[16] = {R[0], R[3], R[6], 0, R[1], R[4], R[7], 0,
                               R[2], R[5], R[8], 0, c->base_pos[0], c->base_pos[1], c->base_pos[2], 1};
    glPushMatrix();
    glMultMatrixd(pose);
    draw_robot(s, sc, g);
    glPopMatrix();
    for (int b = 0; b < sc->n_boxes; b++)
        box(sc->box_center[b], sc->box_half[b], C_OBSTACLE, C_OBSTACLE_FRONT);
    glDisable(GL_LIGHTING);

    draw_support(s, sc, g);
    draw_foot_shadows(s, g);
    /* The markers first where the robot hides them, translucent (the depth
     * buffer holds only the ground and the robot now, so the markers never
     * ghost over one another), then as they are. */
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    glDepthFunc(GL_GREATER);
    draw_markers(s, sc, 1);
    glDepthFunc(GL_LEQUAL);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    draw_markers(s, sc, 0);
    glFinish();
}

/* ---- caption: a 5 x 8 bitmap font, ASCII 32..126, one byte per column,
 * bit 0 the top row; rows 0-6 the cell, row 7 the descenders of g j p q y , ;
 * -------------------------------------------------------------------------- */

static const unsigned char FONT5X8[95][5] = {
    {0x00, 0x00, 0x00, 0x00, 0x00}, {0x00, 0x00, 0x5F, 0x00, 0x00}, {0x00, 0x07, 0x00, 0x07, 0x00},
    {0x14, 0x7F, 0x14, 0x7F, 0x14}, {0x24, 0x2A, 0x7F, 0x2A, 0x12}, {0x23, 0x13, 0x08, 0x64, 0x62},
    {0x36, 0x49, 0x56, 0x20, 0x50}, {0x00, 0x00, 0x07, 0x00, 0x00}, {0x00, 0x1C, 0x22, 0x41, 0x00},
    {0x00, 0x41, 0x22, 0x1C, 0x00}, {0x2A, 0x1C, 0x7F, 0x1C, 0x2A}, {0x08, 0x08, 0x3E, 0x08, 0x08},
    {0x00, 0x80, 0x60, 0x00, 0x00}, {0x08, 0x08, 0x08, 0x08, 0x08}, {0x00, 0x60, 0x60, 0x00, 0x00},
    {0x20, 0x10, 0x08, 0x04, 0x02}, {0x3E, 0x51, 0x49, 0x45, 0x3E}, {0x00, 0x42, 0x7F, 0x40, 0x00},
    {0x42, 0x61, 0x51, 0x49, 0x46}, {0x21, 0x41, 0x45, 0x4B, 0x31}, {0x18, 0x14, 0x12, 0x7F, 0x10},
    {0x27, 0x45, 0x45, 0x45, 0x39}, {0x3C, 0x4A, 0x49, 0x49, 0x30}, {0x01, 0x71, 0x09, 0x05, 0x03},
    {0x36, 0x49, 0x49, 0x49, 0x36}, {0x06, 0x49, 0x49, 0x29, 0x1E}, {0x00, 0x36, 0x36, 0x00, 0x00},
    {0x00, 0x80, 0x6C, 0x00, 0x00}, {0x08, 0x14, 0x22, 0x41, 0x00}, {0x14, 0x14, 0x14, 0x14, 0x14},
    {0x00, 0x41, 0x22, 0x14, 0x08}, {0x02, 0x01, 0x51, 0x09, 0x06}, {0x32, 0x49, 0x79, 0x41, 0x3E},
    {0x7E, 0x11, 0x11, 0x11, 0x7E}, {0x7F, 0x49, 0x49, 0x49, 0x36}, {0x3E, 0x41, 0x41, 0x41, 0x22},
    {0x7F, 0x41, 0x41, 0x22, 0x1C}, {0x7F, 0x49, 0x49, 0x49, 0x41}, {0x7F, 0x09, 0x09, 0x09, 0x01},
    {0x3E, 0x41, 0x49, 0x49, 0x7A}, {0x7F, 0x08, 0x08, 0x08, 0x7F}, {0x00, 0x41, 0x7F, 0x41, 0x00},
    {0x20, 0x40, 0x41, 0x3F, 0x01}, {0x7F, 0x08, 0x14, 0x22, 0x41}, {0x7F, 0x40, 0x40, 0x40, 0x40},
    {0x7F, 0x02, 0x0C, 0x02, 0x7F}, {0x7F, 0x04, 0x08, 0x10, 0x7F}, {0x3E, 0x41, 0x41, 0x41, 0x3E},
    {0x7F, 0x09, 0x09, 0x09, 0x06}, {0x3E, 0x41, 0x51, 0x21, 0x5E}, {0x7F, 0x09, 0x19, 0x29, 0x46},
    {0x46, 0x49, 0x49, 0x49, 0x31}, {0x01, 0x01, 0x7F, 0x01, 0x01}, {0x3F, 0x40, 0x40, 0x40, 0x3F},
    {0x1F, 0x20, 0x40, 0x20, 0x1F}, {0x3F, 0x40, 0x38, 0x40, 0x3F}, {0x63, 0x14, 0x08, 0x14, 0x63},
    {0x07, 0x08, 0x70, 0x08, 0x07}, {0x61, 0x51, 0x49, 0x45, 0x43}, {0x00, 0x7F, 0x41, 0x41, 0x00},
    {0x02, 0x04, 0x08, 0x10, 0x20}, {0x00, 0x41, 0x41, 0x7F, 0x00}, {0x04, 0x02, 0x01, 0x02, 0x04},
    {0x40, 0x40, 0x40, 0x40, 0x40}, {0x00, 0x01, 0x02, 0x04, 0x00}, {0x20, 0x54, 0x54, 0x54, 0x78},
    {0x7F, 0x48, 0x44, 0x44, 0x38}, {0x38, 0x44, 0x44, 0x44, 0x20}, {0x38, 0x44, 0x44, 0x48, 0x7F},
    {0x38, 0x54, 0x54, 0x54, 0x18}, {0x08, 0x7E, 0x09, 0x01, 0x02}, {0x18, 0xA4, 0xA4, 0xA4, 0x7C},
    {0x7F, 0x08, 0x04, 0x04, 0x78}, {0x00, 0x44, 0x7D, 0x40, 0x00}, {0x40, 0x80, 0x84, 0x7D, 0x00},
    {0x7F, 0x10, 0x28, 0x44, 0x00}, {0x00, 0x41, 0x7F, 0x40, 0x00}, {0x7C, 0x04, 0x18, 0x04, 0x78},
    {0x7C, 0x08, 0x04, 0x04, 0x78}, {0x38, 0x44, 0x44, 0x44, 0x38}, {0xFC, 0x24, 0x24, 0x24, 0x18},
    {0x18, 0x24, 0x24, 0x24, 0xFC}, {0x7C, 0x08, 0x04, 0x04, 0x08}, {0x48, 0x54, 0x54, 0x54, 0x20},
    {0x04, 0x3F, 0x44, 0x40, 0x20}, {0x3C, 0x40, 0x40, 0x20, 0x7C}, {0x1C, 0x20, 0x40, 0x20, 0x1C},
    {0x3C, 0x40, 0x30, 0x40, 0x3C}, {0x44, 0x28, 0x10, 0x28, 0x44}, {0x1C, 0xA0, 0xA0, 0xA0, 0x7C},
    {0x44, 0x64, 0x54, 0x4C, 0x44}, {0x00, 0x08, 0x36, 0x41, 0x00}, {0x00, 0x00, 0x7F, 0x00, 0x00},
    {0x00, 0x41, 0x36, 0x08, 0x00}, {0x08, 0x04, 0x08, 0x10, 0x08},
};

static void draw_caption(unsigned char *img, int w, int h, const char *text)
{
    if (!text || !*text)
        return;
    const int sc = h >= 240 ? h / 240 : 1; /* pixel scale of the font */
    const int pad = 3 * sc, adv = 6 * sc;
    int n = (int)strlen(text);
    const int fit = (w - 2 * pad) / adv;
    if (n > fit)
        n = fit;
    if (n <= 0)
        return;
    const int bw = 2 * pad + n * adv - sc, bh = 2 * pad + 8 * sc;
    for (int y = 0; y < bh && y < h; y++)
        for (int x = 0; x < bw && x < w; x++) {
            unsigned char *px = img + 3 * ((size_t)y * w + x);
            for (int k = 0; k < 3; k++)
                px[k] = (unsigned char)((px[k] + 4 * 255 + 2) / 5);
        }
    for (int i = 0; i < n; i++) {
        const unsigned char ch = (unsigned char)text[i];
        const unsigned char *gl = FONT5X8[(ch >= 32 && ch <= 126 ? ch : '?') - 32];
        for (int col = 0; col < 5; col++)
            for (int row = 0; row < 8; row++) {
                if (!((gl[col] >> row) & 1))
                    continue;
                const int x0 = pad + i * adv + col * sc, y0 = pad + row * sc;
                for (int dy = 0; dy < sc; dy++)
                    for (int dx = 0; dx < sc; dx++) {
                        unsigned char *px = img + 3 * ((size_t)(y0 + dy) * w + (x0 + dx));
                        px[0] = px[1] = px[2] = 20;
                    }
            }
    }
}

/* ---- PNG, atomically ------------------------------------------------------ */

typedef struct png_job {
    FILE *fp;
    const unsigned char *rgb;
    int w, h;
    char msg[128];
} png_job_t;

static void png_error_cb(png_structp png, png_const_charp msg)
{
    png_job_t *job = png_get_error_ptr(png);
    snprintf(job->msg, sizeof job->msg, "%s", msg);
    png_longjmp(png, 1);
}
static void png_warning_cb(png_structp png, png_const_charp msg)
{
    (void)png;
    (void)msg;
}

/* The libpng part; nothing it touches after setjmp lives in a local. */
static int png_encode(png_job_t *job)
{
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, job, png_error_cb, png_warning_cb);
    if (!png) {
        snprintf(job->msg, sizeof job->msg, "png_create_write_struct failed");
        return -1;
    }
    png_infop info = png_create_info_struct(png);
    if (!info) {
        png_destroy_write_struct(&png, NULL);
        snprintf(job->msg, sizeof job->msg, "png_create_info_struct failed");
        return -1;
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return -1;
    }
    png_init_io(png, job->fp);
    png_set_IHDR(png, info, (png_uint_32)job->w, (png_uint_32)job->h, 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < job->h; y++)
        png_write_row(png, job->rgb + (size_t)y * (size_t)job->w * 3);
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    return 0;
}

/* The PNG written crash-safely (rsp_atomic_file.h): a snapshot in the log is
 * whole or absent. */
static int write_png_atomic(const char *path, const unsigned char *rgb, int w, int h, rsp_err_t *err)
{
    rsp_atomic_file_t f;
    int rc = rsp_atomic_open(&f, path, err);
    if (rc)
        return rc;
    png_job_t job = {fdopen(f.fd, "wb"), rgb, w, h, ""};
    if (!job.fp) {
        const int saved = errno;
        rsp_atomic_abort(&f, NULL);
        return rsp_err_set(err, RSP_EIO, "%s: fdopen failed: %s", path, strerror(saved));
    }
    if (png_encode(&job) != 0) {
        rsp_atomic_abort(&f, job.fp);
        return rsp_err_set(err, RSP_EIO, "%s: PNG encoding failed: %s", path, job.msg[0] ? job.msg : "libpng error");
    }
    return rsp_atomic_commit(&f, job.fp, err);
}

/* ---- validation ------------------------------------------------------------ */

static int validate_scene(const rsp_snapshot_scene_t *sc, rsp_err_t *err)
{
    const rsp_config_t *c = &sc->config;
    for (int i = 0; i < 3; i++)
        if (!isfinite(c->base_pos[i]))
            return rsp_err_set(err, RSP_EINVAL, "snapshot scene: config.base_pos[%d] is not finite", i);
    for (int i = 0; i < 9; i++)
        if (!isfinite(c->base_R[i]))
            return rsp_err_set(err, RSP_EINVAL, "snapshot scene: config.base_R[%d] is not finite", i);
    for (int i = 0; i < RSP_NUM_JOINTS; i++)
        if (!isfinite(c->q[i]))
            return rsp_err_set(err, RSP_EINVAL,
                               "snapshot scene: config.q[%d] (%s joint %d) is not finite", i,
                               rsp_limb_name((rsp_limb_t)(i / RSP_LIMB_JOINTS)),
                               i % RSP_LIMB_JOINTS + 1);
    const double *R = c->base_R;
    double worst = 0.0;
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            const double d = R[3 * i] * R[3 * j] + R[3 * i + 1] * R[3 * j + 1] +
                             R[3 * i + 2] * R[3 * j + 2] - (i == j ? 1.0 : 0.0);
            if (fabs(d) > worst)
                worst = fabs(d);
        }
    const double det = R[0] * (R[4] * R[8] - R[5] * R[7]) - R[1] * (R[3] * R[8] - R[5] * R[6]) +
                       R[2] * (R[3] * R[7] - R[4] * R[6]);
    if (worst > 1e-6 || det <= 0.0)
        return rsp_err_set(err, RSP_EINVAL,
                           "snapshot scene: config.base_R is not a rotation (|R R^T - I| = %.3g, det = %.6g)",
                           worst, det);
    if (sc->stance_mask > 0xFu)
        return rsp_err_set(err, RSP_EINVAL, "snapshot scene: stance_mask 0x%x has bits above the 4 limbs",
                           sc->stance_mask);
    if (sc->has_com)
        for (int i = 0; i < 3; i++)
            if (!isfinite(sc->com[i]))
                return rsp_err_set(err, RSP_EINVAL, "snapshot scene: com[%d] is not finite", i);
    if (sc->has_zmp)
        for (int i = 0; i < 2; i++)
            if (!isfinite(sc->zmp[i]))
                return rsp_err_set(err, RSP_EINVAL, "snapshot scene: zmp[%d] is not finite", i);
    if (sc->n_boxes < 0 || sc->n_boxes > RSP_SNAPSHOT_MAX_BOXES || (sc->n_boxes > 0 && (!sc->box_center || !sc->box_half)))
        return rsp_err_set(err, RSP_EINVAL, "snapshot scene: n_boxes = %d outside 0..%d, or no box arrays",
                           sc->n_boxes, RSP_SNAPSHOT_MAX_BOXES);
    for (int b = 0; b < sc->n_boxes; b++)
        for (int k = 0; k < 3; k++)
            if (!isfinite(sc->box_center[b][k]) || !(sc->box_half[b][k] > 0.0 && sc->box_half[b][k] < 1e3))
                return rsp_err_set(err, RSP_EINVAL, "snapshot scene: box %d is not finite or not of a positive size", b);
    if (sc->n_path < 0)
        return rsp_err_set(err, RSP_EINVAL, "snapshot scene: n_path = %d is negative", sc->n_path);
    if (sc->n_path > 0 && !sc->path)
        return rsp_err_set(err, RSP_EINVAL, "snapshot scene: n_path = %d but path is NULL", sc->n_path);
    for (int i = 0; i < sc->n_path; i++)
        for (int k = 0; k < 3; k++)
            if (!isfinite(sc->path[i][k]))
                return rsp_err_set(err, RSP_EINVAL, "snapshot scene: path[%d][%d] is not finite", i, k);
    return RSP_OK;
}

/* ---- framing ---------------------------------------------------------------- */

/* Points the view must hold, in the body frame at the nominal stance: every
 * sole ring widened by 12 cm and repeated 0.2 m higher (room for the feet
 * of a walking robot, which move against the body by a step and lift),
 * the link frame origins a tube radius above and below, the chassis box
 * corners. */
static int framing_points(const rsp_model_t *m, double (*pts)[3])
{
    const rsp_model_params_t *p = rsp_model_get_params(m);
    rsp_config_t nom;
    rsp_model_nominal_config(m, &nom);
    int n = 0;
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        rsp_limb_frames_t f;
        rsp_limb_fk(m, (rsp_limb_t)l, &nom.q[RSP_LIMB_JOINTS * l], &f);
        const double rr = p->foot_radius + 0.12;
        for (int k = 0; k < 8; k++)
            for (int up = 0; up < 2; up++) {
                pts[n][0] = f.sole[0] + rr * cos(k * M_PI / 4);
                pts[n][1] = f.sole[1] + rr * sin(k * M_PI / 4);
                pts[n][2] = f.sole[2] + 0.2 * up;
                n++;
            }
        for (int k = 0; k < RSP_LIMB_JOINTS; k++)
            for (int sg = -1; sg <= 1; sg += 2) {
                pts[n][0] = f.p[k][0];
                pts[n][1] = f.p[k][1];
                pts[n][2] = f.p[k][2] + sg * p->tube_radius;
                n++;
            }
    }
    for (int b = 0; b < 2; b++) {
        const double *sz = b ? p->box_cross : p->box_main;
        for (int k = 0; k < 8; k++) {
            pts[n][0] = (k & 1 ? 0.5 : -0.5) * sz[0];
            pts[n][1] = (k & 2 ? 0.5 : -0.5) * sz[1];
            pts[n][2] = (k & 4 ? 0.5 : -0.5) * sz[2];
            n++;
        }
    }
    return n;
}
#define FRAMING_MAX_POINTS (RSP_NUM_LIMBS * (16 + 2 * RSP_LIMB_JOINTS) + 16)

/* Camera distance and target such that the framing points of a level robot
 * fill the view with a margin, centred: the distance from the frustum
 * inequalities, then the target moved to the centre of the projected box
 * (a few rounds, perspective makes it non-linear). Heading-aligned frame:
 * the body frame with yaw removed, so this holds for every heading. */
static void frame_camera(rsp_snapshot_t *s)
{
    double pts[FRAMING_MAX_POINTS][3];
    const int n = framing_points(s->model, pts);
    const double az = CAM_AZIMUTH_DEG * M_PI / 180.0, el = CAM_ELEVATION_DEG * M_PI / 180.0;
    const double back[3] = {cos(el) * cos(az), cos(el) * sin(az), sin(el)}; /* target -> eye */
    const double right[3] = {sin(az), -cos(az), 0.0};
    double upv[3];
    v_cross(right, (const double[3]){-back[0], -back[1], -back[2]}, upv);
    const double margin = 0.86; /* leaves room for the caption banner too */
    const double tv = tan(0.5 * FOVY_DEG * M_PI / 180.0) * margin;
    const double th = tv * s->rw / s->rh;
    double *t = s->cam_target, dist = 0.0;
    double ground = 0.0;
    for (int i = 0; i < n; i++)
        if (pts[i][2] < ground)
            ground = pts[i][2];
    t[0] = t[1] = 0.0;
    t[2] = 0.5 * ground;
    for (int round = 0; round <= 4; round++) {
        dist = 0.0;
        for (int i = 0; i < n; i++) {
            double d[3];
            v_sub(pts[i], t, d);
            const double zb = v_dot(d, back);
            const double need = fmax(zb + fabs(v_dot(d, right)) / th, zb + fabs(v_dot(d, upv)) / tv);
            if (need > dist)
                dist = need;
        }
        if (round == 4)
            break; /* the distance for the final target */
        double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
        for (int i = 0; i < n; i++) {
            double d[3];
            v_sub(pts[i], t, d);
            const double depth = dist - v_dot(d, back);
            const double u = v_dot(d, right) / depth, v = v_dot(d, upv) / depth;
            lo[0] = fmin(lo[0], u);
            hi[0] = fmax(hi[0], u);
            lo[1] = fmin(lo[1], v);
            hi[1] = fmax(hi[1], v);
        }
        const double cu = 0.5 * (lo[0] + hi[0]) * dist, cv = 0.5 * (lo[1] + hi[1]) * dist;
        for (int k = 0; k < 3; k++)
            t[k] += cu * right[k] + cv * upv[k];
    }
    s->cam_dist = dist;
}

/* ---- API ------------------------------------------------------------------- */

int rsp_snapshot_create(const rsp_model_t *model, int width, int height, rsp_snapshot_t **out,
                        rsp_err_t *err)
{
    rsp_err_clear(err);
    if (out)
        *out = NULL;
    if (!model || !out)
        return rsp_err_set(err, RSP_EINVAL, "rsp_snapshot_create: model and out must not be NULL");
    if (width < RSP_SNAPSHOT_MIN_SIZE || width > RSP_SNAPSHOT_MAX_SIZE || height < RSP_SNAPSHOT_MIN_SIZE ||
        height > RSP_SNAPSHOT_MAX_SIZE)
        return rsp_err_set(err, RSP_EINVAL, "snapshot size %d x %d is outside %d..%d", width, height,
                           RSP_SNAPSHOT_MIN_SIZE, RSP_SNAPSHOT_MAX_SIZE);
    rsp_snapshot_t *s = calloc(1, sizeof *s);
    if (!s)
        return rsp_err_set(err, RSP_ENOMEM, "snapshot: out of memory");
    s->model = model;
    s->width = width;
    s->height = height;
    s->ss = (width <= 2048 && height <= 2048) ? 2 : 1;
    s->rw = s->ss * width;
    s->rh = s->ss * height;
    const int rw = s->rw, rh = s->rh; /* for messages after destroy */
    s->fb = malloc((size_t)s->rw * (size_t)s->rh * 4);
    s->rd = malloc((size_t)s->rw * (size_t)s->rh * 3);
    s->img = malloc((size_t)width * (size_t)height * 3);
    s->quad = gluNewQuadric();
    if (!s->fb || !s->rd || !s->img || !s->quad) {
        rsp_snapshot_destroy(s);
        return rsp_err_set(err, RSP_ENOMEM, "snapshot: out of memory for %d x %d buffers", rw, rh);
    }
    s->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL);
    if (!s->ctx) {
        rsp_snapshot_destroy(s);
        return rsp_err_set(err, RSP_ENOMEM, "snapshot: OSMesaCreateContextExt failed");
    }
    if (!OSMesaMakeCurrent(s->ctx, s->fb, GL_UNSIGNED_BYTE, s->rw, s->rh)) {
        rsp_snapshot_destroy(s);
        return rsp_err_set(err, RSP_EIO, "snapshot: OSMesaMakeCurrent failed for %d x %d", rw, rh);
    }
    const GLubyte *renderer = glGetString(GL_RENDERER);
    OSMesaMakeCurrent(NULL, NULL, 0, 0, 0);
    if (!renderer) {
        rsp_snapshot_destroy(s);
        return rsp_err_set(err, RSP_EIO, "snapshot: GL does not answer on the OSMesa context "
                                         "(libGL linked before libOSMesa?)");
    }
    frame_camera(s);
    *out = s;
    return RSP_OK;
}

void rsp_snapshot_destroy(rsp_snapshot_t *s)
{
    if (!s)
        return;
    if (s->ctx)
        OSMesaDestroyContext(s->ctx);
    if (s->quad)
        gluDeleteQuadric(s->quad);
    free(s->fb);
    free(s->rd);
    free(s->img);
    free(s);
}

int rsp_snapshot_width(const rsp_snapshot_t *s) { return s ? s->width : 0; }
int rsp_snapshot_height(const rsp_snapshot_t *s) { return s ? s->height : 0; }

int rsp_snapshot_render(rsp_snapshot_t *s, const rsp_snapshot_scene_t *scene, const char *png_path,
                        rsp_err_t *err)
{
    rsp_err_clear(err);
    if (!s || !scene)
        return rsp_err_set(err, RSP_EINVAL, "rsp_snapshot_render: renderer and scene must not be NULL");
    if (!png_path || !*png_path)
        return rsp_err_set(err, RSP_EINVAL, "rsp_snapshot_render: png_path is NULL or empty");
    int rc = validate_scene(scene, err);
    if (rc)
        return rc;
    if (!OSMesaMakeCurrent(s->ctx, s->fb, GL_UNSIGNED_BYTE, s->rw, s->rh))
        return rsp_err_set(err, RSP_EIO, "snapshot: OSMesaMakeCurrent failed");
    for (int i = 0; i < 16 && glGetError() != GL_NO_ERROR; i++) {
    } /* clear stale errors */
    draw_scene(s, scene);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, s->rw, s->rh, GL_RGB, GL_UNSIGNED_BYTE, s->rd);
    const GLenum gl_err = glGetError();
    OSMesaMakeCurrent(NULL, NULL, 0, 0, 0);
    if (gl_err != GL_NO_ERROR)
        return rsp_err_set(err, RSP_EIO, "snapshot: GL error 0x%04x while rendering", (unsigned)gl_err);
    /* Box filter ss x ss and flip: GL's row 0 is the bottom row. */
    const int ss = s->ss, w = s->width, h = s->height;
    const size_t rstride = (size_t)s->rw * 3;
    for (int y = 0; y < h; y++) {
        unsigned char *dst = s->img + (size_t)y * w * 3;
        for (int x = 0; x < w; x++)
            for (int k = 0; k < 3; k++) {
                unsigned sum = 0;
                for (int dy = 0; dy < ss; dy++) {
                    const unsigned char *row = s->rd + (size_t)(s->rh - 1 - (y * ss + dy)) * rstride;
                    for (int dx = 0; dx < ss; dx++)
                        sum += row[3 * (x * ss + dx) + k];
                }
                dst[3 * x + k] = (unsigned char)((sum + (unsigned)(ss * ss) / 2) / (unsigned)(ss * ss));
            }
    }
    draw_caption(s->img, w, h, scene->caption);
    return write_png_atomic(png_path, s->img, w, h, err);
}
