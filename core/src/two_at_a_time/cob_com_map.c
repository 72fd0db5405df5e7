/* The COB-to-COM map of the two-at-a-time gait (Ha & Byl sec. II.B: "joint
 * trajectories for a nominal double support motion ... in terms of the COB
 * coordinate ... record corresponding COM location ... This monotonic
 * function (from COB to COM) is then inverted"). The nominal motion is
 * described in rsp_zmp_gait.h; here it is sampled, checked and inverted. */
#include "zmp_gait_internal.h"

#include "model_internal.h"
#include "rsp_math.h"

#include <math.h>
#include <string.h>

/* The nominal configuration's feet (world J7, z = lift) with the COB at x b
 * (relative to B's first midpoint, in [-L/4, 3L/4]). */
static void nominal_feet(const zmp_geom_t *g, double b, double foot[4][3])
{
    const int support_b = b < 0.25 * g->L; /* pair B stands while A swings */
    const double p = support_b ? 0.0 : 0.5 * g->L, u = b - p;
    const double c = cos(2.0 * M_PI * u / g->L), lift = g->H * c * c;
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        const int stance = support_b ? !zmp_in_pair_a(l) : zmp_in_pair_a(l);
        const double sx = zmp_is_front(l) ? g->X : -g->X;
        foot[l][1] = zmp_limb_y(g, l);
        if (stance) {
            foot[l][0] = p + sx;
            foot[l][2] = 0.0;
        } else {
            /* mirror of the stance foot on this side about the body's y-z
             * plane: x relative to the body = -(stance foot's) = sx + u */
            foot[l][0] = b + sx + u;
            foot[l][2] = lift;
        }
    }
}

int zmp_map_build(const zmp_geom_t *g, rsp_data_t *data, zmp_map_t *map, rsp_err_t *err)
{
    const int n = RSP_ZMP_MAP_SAMPLES;
    memset(map, 0, sizeof *map);
    map->n = n + 1;
    map->L = g->L;
    map->min_slope = INFINITY;
    map->off_min = INFINITY;
    map->off_max = -INFINITY;
    for (int i = 0; i <= n; i++) {
        const double b = -0.25 * g->L + g->L * i / n;
        double foot[4][3];
        nominal_feet(g, b, foot);
        rsp_config_t cfg;
        memset(&cfg, 0, sizeof cfg);
        cfg.base_pos[0] = b;
        cfg.base_pos[2] = g->body_z;
        m3_identity(cfg.base_R);
        int bad = 0;
        rsp_err_t e;
        if (zmp_legs_ik(g, b, 0.0, (const double(*)[3])foot, cfg.q, &bad, &e))
            return rsp_err_set(err, RSP_EUNREACHABLE,
                               "the nominal motion leaves the IK table at COB x = %.4f m (%s: %s)", b,
                               rsp_limb_name((rsp_limb_t)bad), e.message);
        double com[3];
        if (rsp_model_com(g->m, data, &cfg, com))
            return rsp_err_set(err, RSP_EINVAL, "COM of the nominal motion failed at COB x = %.4f m", b);
        map->b[i] = b;
        map->off[i][0] = com[0] - b;
        map->off[i][1] = com[1];
        map->off[i][2] = com[2];
        map->off_min = fmin(map->off_min, map->off[i][0]);
        map->off_max = fmax(map->off_max, map->off[i][0]);
        map->z_mean += com[2] / (n + 1);
        if (i > 0) {
            const double s = (b + map->off[i][0] - map->b[i - 1] - map->off[i - 1][0]) / (b - map->b[i - 1]);
            map->min_slope = fmin(map->min_slope, s);
        }
    }
    /* z_mean stays the COM height above the ground (the preview's z_c); the
     * stored z offsets are relative to the COB like x and y */
    for (int i = 0; i <= n; i++)
        map->off[i][2] -= g->body_z;
    return RSP_OK;
}

void zmp_map_offset(const zmp_map_t *map, double b, double off[3])
{
    const double L = map->L, h = L / (map->n - 1);
    double bb = b - L * floor((b + 0.25 * L) / L); /* into [-L/4, 3L/4) */
    double s = (bb + 0.25 * L) / h;
    int i = (int)floor(s);
    if (i < 0)
        i = 0;
    if (i > map->n - 2)
        i = map->n - 2;
    const double f = s - i;
    for (int k = 0; k < 3; k++)
        off[k] = map->off[i][k] + f * (map->off[i + 1][k] - map->off[i][k]);
}

double zmp_map_invert(const zmp_map_t *map, double c)
{
    /* COM_x(b) = b + off_x(b) is continuous and increasing: bisection on the
     * bracket that the offset's range gives. */
    double lo = c - map->off_max - 1e-9, hi = c - map->off_min + 1e-9;
    for (int it = 0; it < 200 && hi - lo > 1e-13; it++) {
        const double mid = 0.5 * (lo + hi);
        double off[3];
        zmp_map_offset(map, mid, off);
        if (mid + off[0] < c)
            lo = mid;
        else
            hi = mid;
    }
    return 0.5 * (lo + hi);
}
