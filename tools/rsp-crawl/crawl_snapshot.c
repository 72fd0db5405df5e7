/* rsp-crawl --snapshot: one off-screen picture (core/render/snapshot.h) of
 * the planned crawl, with its obstacle boxes: the moment of the FR swing
 * nearest the first box (mid-swing without boxes), the FR swing's foot
 * path, the COM and the support. */
#include "crawl_snapshot.h"

#include "rsp/rsp_kinematics.h"
#include "snapshot.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int crawl_snapshot(const rsp_model_t *m, const rsp_crawl_plan_t *plan, const rsp_crawl_params_t *P,
                   const char *png, const char *caption, char *why, size_t n)
{
    const double *t, *bx;
    const double(*q)[RSP_NUM_JOINTS];
    const int *ph;
    const int ns = rsp_crawl_plan_dense(plan, &t, &bx, &q, &ph);
    int first = -1, last = -1;
    for (int k = 0; k < ns; k++)
        if (ph[k] == 1) {
            if (first < 0)
                first = k;
            last = k;
        }
    if (first < 0) {
        snprintf(why, n, "the plan has no FR swing");
        return -1;
    }
    /* the FR foot path (world) and the sample nearest the first box */
    const int np = last - first + 1;
    double(*path)[3] = malloc(sizeof *path * (size_t)np);
    if (!path) {
        snprintf(why, n, "out of memory");
        return -1;
    }
    int pick = (first + last) / 2;
    double best = INFINITY, body[4], qs[RSP_NUM_JOINTS];
    for (int k = first; k <= last; k++) {
        if (rsp_crawl_plan_sample(plan, t[k], qs, body, NULL, NULL)) {
            free(path);
            snprintf(why, n, "the plan cannot be sampled at t = %.3f s", t[k]);
            return -1;
        }
        rsp_limb_frames_t f;
        rsp_limb_fk(m, RSP_LIMB_FR, qs, &f);
        for (int i = 0; i < 3; i++)
            path[k - first][i] = f.j7[i] + body[i];
        if (P->n_boxes > 0) {
            double d = 0.0;
            for (int i = 0; i < 3; i++)
                d += (path[k - first][i] - P->box_center[0][i]) * (path[k - first][i] - P->box_center[0][i]);
            if (d < best) {
                best = d;
                pick = k;
            }
        }
    }
    rsp_snapshot_scene_t sc;
    memset(&sc, 0, sizeof sc);
    unsigned mask = 0;
    int rc = rsp_crawl_plan_sample(plan, t[pick], sc.config.q, body, NULL, &mask);
    for (int i = 0; i < 3; i++)
        sc.config.base_pos[i] = body[i];
    const double cy = cos(body[3]), sy = sin(body[3]);
    const double R[9] = {cy, -sy, 0, sy, cy, 0, 0, 0, 1};
    memcpy(sc.config.base_R, R, sizeof R);
    sc.stance_mask = mask;
    sc.n_path = np;
    sc.path = (const double(*)[3])path;
    sc.caption = caption;
    sc.n_boxes = P->n_boxes;
    sc.box_center = (const double(*)[3])P->box_center;
    sc.box_half = (const double(*)[3])P->box_half;
    rsp_data_t *data = NULL;
    rsp_err_t err;
    snprintf(err.message, sizeof err.message, "the plan cannot be sampled at t = %.3f s", t[pick]);
    if (!rc && rsp_data_create(m, &data, &err) == 0 && rsp_model_com(m, data, &sc.config, sc.com) == 0)
        sc.has_com = 1;
    rsp_data_destroy(data);
    rsp_snapshot_t *s = NULL;
    if (!rc)
        rc = rsp_snapshot_create(m, 960, 720, &s, &err);
    if (!rc)
        rc = rsp_snapshot_render(s, &sc, png, &err);
    if (rc)
        snprintf(why, n, "%s", err.message);
    rsp_snapshot_destroy(s);
    free(path);
    return rc ? -1 : 0;
}
