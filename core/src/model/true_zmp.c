/* True ZMP from the 198 point masses, eq. (2) (rsp_true_zmp.h). */
#include "rsp/rsp_true_zmp.h"

#include "model_internal.h"

#include <math.h>
#include <stdlib.h>

#define NPM (6 * RSP_NUM_BODIES)

struct rsp_zmp_work {
    rsp_data_t *data;
    double pos[3][NPM][3];
    double mass[NPM];
};

int rsp_zmp_work_create(const rsp_model_t *model, rsp_zmp_work_t **out, rsp_err_t *err)
{
    if (!model || !out)
        return rsp_err_set(err, RSP_EINVAL, "zmp work: NULL argument");
    *out = NULL;
    rsp_zmp_work_t *w = calloc(1, sizeof *w);
    if (!w)
        return rsp_err_set(err, RSP_ENOMEM, "zmp work: out of memory");
    const int rc = rsp_data_create(model, &w->data, err);
    if (rc) {
        free(w);
        return rc;
    }
    *out = w;
    return RSP_OK;
}

void rsp_zmp_work_destroy(rsp_zmp_work_t *w)
{
    if (!w)
        return;
    rsp_data_destroy(w->data);
    free(w);
}

int rsp_true_zmp(const rsp_model_t *m, rsp_zmp_work_t *w, const rsp_config_t c[3], double dt, double zmp[2],
                 double com[3])
{
    if (!m || !w || !c || !zmp || !(dt > 0.0) || !isfinite(dt))
        return RSP_EINVAL;
    for (int k = 0; k < 3; k++)
        if (rsp_model_point_mass_positions(m, w->data, &c[k], w->pos[k], w->mass))
            return RSP_EINVAL;
    const double g = 9.81, idt2 = 1.0 / (dt * dt);
    double num_x = 0.0, num_y = 0.0, den = 0.0, mc[3] = {0, 0, 0}, mt = 0.0;
    for (int i = 0; i < NPM; i++) {
        const double *p0 = w->pos[0][i], *p = w->pos[1][i], *p2 = w->pos[2][i];
        const double ax = (p2[0] - 2.0 * p[0] + p0[0]) * idt2;
        const double ay = (p2[1] - 2.0 * p[1] + p0[1]) * idt2;
        const double az = (p2[2] - 2.0 * p[2] + p0[2]) * idt2;
        const double mi = w->mass[i];
        num_x += mi * (p[0] * (g + az) - p[2] * ax);
        num_y += mi * (p[1] * (g + az) - p[2] * ay);
        den += mi * (g + az);
        for (int d = 0; d < 3; d++)
            mc[d] += mi * p[d];
        mt += mi;
    }
    if (!(den > 1e-9 * mt * g))
        return RSP_EINVAL;
    zmp[0] = num_x / den;
    zmp[1] = num_y / den;
    if (com)
        for (int d = 0; d < 3; d++)
            com[d] = mc[d] / mt;
    return RSP_OK;
}
