/* Stance-leg yaw law evaluation (Ha & Byl sec. III intro: yaw "as a function
 * of end effector position"). The law and its fit are documented in
 * rsp_ik_table.h; the fit itself runs in the table builder. */
#include "rsp/rsp_ik_table.h"

#include <math.h>

#include "ik_table_internal.h"

double rsp_yaw_law_eval(const rsp_yaw_law_t *law, double x, double y, double z)
{
    if (!law || !law->valid || !isfinite(x) || !isfinite(y) || !isfinite(z))
        return NAN;
    const double psi = law->c[0] + law->c[1] * (x - law->ref[0]) + law->c[2] * (y - law->ref[1]) +
                       law->c[3] * (z - law->ref[2]);
    return ikt_wrap_angle(psi);
}

double rsp_yaw_law_eval_limb(const rsp_yaw_law_t *law, rsp_limb_t limb, const double j7[3])
{
    if (!j7 || (unsigned)limb >= RSP_NUM_LIMBS)
        return NAN;
    /* Position mirror of rsp_mirror_pose: rear limbs flip x, left limbs flip y. */
    const double sx = (limb == RSP_LIMB_RR || limb == RSP_LIMB_RL) ? -1.0 : 1.0;
    const double sy = (limb == RSP_LIMB_FL || limb == RSP_LIMB_RL) ? -1.0 : 1.0;
    const double psi = rsp_yaw_law_eval(law, sx * j7[0], sy * j7[1], j7[2]);
    if (isnan(psi))
        return psi;
    return ikt_wrap_angle(rsp_mirror_yaw(limb, psi)); /* the yaw mirror is an involution */
}
