/* Joint frames and link shapes shared by the URDF and MJCF writers
 * (robot_description.h). */
#include "robot_description.h"

#include <string.h>

void rd_joint_origin(const rsp_model_t *m, int limb, int k, double xyz[3], double R[9])
{
    static const double I3[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    memcpy(R, I3, sizeof I3);
    memset(xyz, 0, 3 * sizeof(double));
    /* Origins: S with R_A for joint 1, a for 3 and 5, b for 7, none for the
     * pitch joints (they share the roll joint's point). */
    if (k == 0) {
        memcpy(xyz, m->base_origin[limb], 3 * sizeof(double));
        memcpy(R, m->base_R[limb], 9 * sizeof(double));
    } else if (k == 2 || k == 4) {
        memcpy(xyz, m->p.link_a, 3 * sizeof(double));
    } else if (k == 6) {
        memcpy(xyz, m->p.link_b, 3 * sizeof(double));
    }
}

int rd_joint_is_pitch(int k) { return k & 1; }

int rd_link_segments(const rsp_model_t *m, int k, double a[2][3], double b[2][3], double *radius)
{
    *radius = m->p.tube_radius;
    if (k == 6) {
        /* The foot: J7 to the sole centre F = J7 + d_f x7. */
        *radius = m->p.foot_radius;
        memset(a[0], 0, 3 * sizeof(double));
        b[0][0] = m->p.foot_length;
        b[0][1] = b[0][2] = 0.0;
        return 1;
    }
    if (!(k & 1))
        return 0;
    /* Roll links 2, 4, 6: |off.y| along the proximal pitch axis to the
     * corner, then off.x along the distal roll axis (rsp_collision.h). */
    const double *off = (k == 5) ? m->p.link_b : m->p.link_a;
    memset(a[0], 0, 3 * sizeof(double));
    b[0][0] = 0.0;
    b[0][1] = off[1];
    b[0][2] = 0.0;
    memcpy(a[1], b[0], 3 * sizeof(double));
    memcpy(b[1], off, 3 * sizeof(double));
    return 2;
}

void rd_link_rgb(int k, double rgb[3])
{
    /* Blue link 2, red link 4, green link 6, dark actuators, grey foot. */
    static const double c[7][3] = {{0.17, 0.17, 0.19}, {0.18, 0.36, 0.86}, {0.17, 0.17, 0.19}, {0.86, 0.18, 0.14},
                                   {0.17, 0.17, 0.19}, {0.16, 0.66, 0.24}, {0.32, 0.32, 0.34}};
    memcpy(rgb, c[k], 3 * sizeof(double));
}
