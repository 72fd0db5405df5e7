/* Footholds, the swing schedule and the legs' IK of the two-at-a-time gait
 * (rsp_zmp_gait.h; Ha & Byl sec. II.B and Fig. 4: diagonal pairs, feet lifted
 * and lowered vertically, stance feet upright with the yaw law's yaw). */
#include "zmp_gait_internal.h"

#include "model_internal.h"

#include <math.h>
#include <string.h>

void zmp_geom_init(zmp_geom_t *g, const rsp_model_t *m, const rsp_ik_table_t *table,
                   const rsp_zmp_gait_params_t *P, const rsp_zmp_phases_t *ph)
{
    memset(g, 0, sizeof *g);
    g->m = m;
    g->table = table;
    g->law = rsp_ik_table_yaw_law(table);
    g->L = P->step_length;
    g->X = P->stance_x;
    g->ys = P->stance_y;
    g->zg = P->legs.ground_z;
    g->H = P->legs.step_height;
    g->body_z = m->p.foot_length - P->legs.ground_z; /* the soles on z = 0 */
    g->ph = *ph;
    g->cycles = P->cycles;
    g->overlap = P->swing_overlap;
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        const double j7[3] = {zmp_is_front(l) ? g->X : -g->X, zmp_limb_y(g, l), g->zg};
        g->foot_yaw[l] = rsp_yaw_law_eval_limb(g->law, (rsp_limb_t)l, j7);
    }
}

int zmp_foot_world(const zmp_geom_t *g, int limb, double t, double foot[3])
{
    const double T = g->ph.cycle, Ts = g->ph.t_swing, tl = g->ph.t_lift;
    const double t0 = zmp_in_pair_a(limb) ? 0.0 : g->ph.t_swing + g->ph.t_transfer;
    const double p0 = zmp_in_pair_a(limb) ? -0.5 * g->L : 0.0;
    double p = p0, lift = 0.0, adv = 0.0;
    int ground = 1;
    if (t >= t0) {
        double c = floor((t - t0) / T);
        if (c >= g->cycles) {
            p = p0 + g->cycles * g->L;
        } else {
            const double tau = t - t0 - c * T;
            p = p0 + c * g->L;
            if (tau >= Ts) {
                p += g->L;
            } else {
                /* lift over tl, lower over tl; forward over Ts - 2 tl at
                 * height H, or, with overlap o, over Ts - 2 (1 - o) tl,
                 * starting during the lift and ending during the lower */
                ground = 0;
                if (tau < tl)
                    lift = g->H * zmp_min_jerk(tau / tl);
                else if (tau <= Ts - tl)
                    lift = g->H;
                else
                    lift = g->H * (1.0 - zmp_min_jerk((tau - (Ts - tl)) / tl));
                const double fa = (1.0 - g->overlap) * tl;
                adv = g->L * zmp_min_jerk((tau - fa) / (Ts - 2.0 * fa));
            }
        }
    }
    foot[0] = p + adv + (zmp_is_front(limb) ? g->X : -g->X);
    foot[1] = zmp_limb_y(g, limb);
    foot[2] = lift;
    return ground;
}

int zmp_legs_ik(const zmp_geom_t *g, double bx, double by, const double foot[4][3],
                double q[RSP_NUM_JOINTS], int *bad_limb, rsp_err_t *err)
{
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        rsp_foot_pose_t pose;
        pose.j7[0] = foot[l][0] - bx;
        pose.j7[1] = foot[l][1] - by;
        pose.j7[2] = g->zg + foot[l][2];
        pose.yaw = rsp_yaw_law_eval_limb(g->law, (rsp_limb_t)l, pose.j7);
        pose.pitch = 0.0;
        pose.roll = 0.0;
        const int rc = rsp_ik_table_lookup(g->table, (rsp_limb_t)l, &pose, g->foot_yaw[l],
                                           &q[RSP_LIMB_JOINTS * l], err);
        if (rc) {
            if (bad_limb)
                *bad_limb = l;
            return rc;
        }
    }
    return RSP_OK;
}
