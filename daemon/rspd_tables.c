/* Loading and checking the table directory (rspd_tables.h). */
#include "rspd_tables.h"

#include "rsp/rsp_table_file.h"

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

static void hex(const uint8_t h[32], char out[65])
{
    for (int i = 0; i < 32; i++)
        snprintf(out + 2 * i, 3, "%02x", h[i]);
}

/* Record one file's payload hash (opens the container once more: cheap next
 * to the full validation, and independent of the table type). */
static int record(rspd_tables_t *t, const rsp_model_t *model, const char *dir, const char *name, uint32_t kind,
                  rsp_err_t *err)
{
    if (t->n_files >= RSPD_MAX_TABLE_FILES)
        return rsp_err_set(err, RSP_EINVAL, "%s: more than %d table files", dir, RSPD_MAX_TABLE_FILES);
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    uint8_t mh[32];
    rsp_model_hash(model, mh);
    rsp_table_t *c = NULL;
    const int rc = rsp_table_open(path, kind, mh, &c, err);
    if (rc)
        return rc;
    snprintf(t->names[t->n_files], sizeof t->names[0], "%s", name);
    hex(rsp_table_header(c)->payload_sha256, t->hashes[t->n_files]);
    t->n_files++;
    rsp_table_close(c);
    return RSP_OK;
}

int rspd_tables_load(const rsp_model_t *model, const char *dir, rspd_tables_t *t, rsp_err_t *err)
{
    memset(t, 0, sizeof *t);
    DIR *d = opendir(dir);
    if (!d)
        return rsp_err_set(err, RSP_EIO, "table directory %s cannot be read (build the tables with `make tables`)",
                           dir);
    int rc = RSP_OK;
    char path[4096], path2[4096];
    /* shape tables wait for the IK tables they were built on */
    char shape_names[RSPD_MAX_SHAPES][64];
    int shape_fam[RSPD_MAX_SHAPES], shape_mm[RSPD_MAX_SHAPES], n_shape = 0;
    struct dirent *e;
    /* sorted by the directory's order; names decide the role */
    while (!rc && (e = readdir(d)) != NULL) {
        int f = 0, mm = 0, len = 0;
        const char *n = e->d_name;
        if (sscanf(n, "ik_family%d.rspt%n", &f, &len) == 1 && n[len] == 0) {
            if (f < 1 || f > 8) {
                rc = rsp_err_set(err, RSP_EFORMAT, "%s/%s: no such IK family", dir, n);
                break;
            }
            snprintf(path, sizeof path, "%s/%s", dir, n);
            rc = rsp_ik_table_open(model, path, &t->ik[f], err);
            if (!rc && rsp_ik_table_family(t->ik[f]) != f)
                rc = rsp_err_set(err, RSP_EFORMAT, "%s holds family %d, not %d", path, rsp_ik_table_family(t->ik[f]),
                                 f);
            if (!rc)
                rc = record(t, model, dir, n, RSP_TABLE_KIND_IK, err);
        } else if (sscanf(n, "zmp_shapes_family%d_h%d.rspt%n", &f, &mm, &len) == 2 && n[len] == 0) {
            if (n_shape >= RSPD_MAX_SHAPES || strlen(n) >= sizeof shape_names[0]) {
                rc = rsp_err_set(err, RSP_EINVAL, "%s: more than %d shape tables or a name too long", dir,
                                 RSPD_MAX_SHAPES);
                break;
            }
            snprintf(shape_names[n_shape], sizeof shape_names[0], "%s", n);
            shape_fam[n_shape] = f;
            shape_mm[n_shape] = mm;
            n_shape++;
        } else if (sscanf(n, "vi_family%d_h%d.value.rspt%n", &f, &mm, &len) == 2 && n[len] == 0) {
            if (t->n_vi >= RSPD_MAX_VI) {
                rc = rsp_err_set(err, RSP_EINVAL, "%s: more than %d VI tables", dir, RSPD_MAX_VI);
                break;
            }
            char pol[300];
            snprintf(pol, sizeof pol, "vi_family%d_h%03d.policy.rspt", f, mm);
            snprintf(path, sizeof path, "%s/%s", dir, n);
            snprintf(path2, sizeof path2, "%s/%s", dir, pol);
            const int k = t->n_vi;
            rc = rsp_vi_table_open(model, path, path2, &t->vi[k], err);
            if (rc)
                break;
            t->n_vi++;
            t->vi_family[k] = rsp_vi_table_family(t->vi[k]);
            t->vi_step_height[k] = rsp_vi_table_step_height(t->vi[k]);
            if (t->vi_family[k] != f || fabs(t->vi_step_height[k] * 1000.0 - mm) > 0.5) {
                rc = rsp_err_set(err, RSP_EFORMAT, "%s holds family %d, H %.4f m, not what its name says", path,
                                 t->vi_family[k], t->vi_step_height[k]);
                break;
            }
            rc = record(t, model, dir, n, RSP_TABLE_KIND_VI_VALUE, err);
            if (!rc)
                rc = record(t, model, dir, pol, RSP_TABLE_KIND_VI_POLICY, err);
        }
    }
    closedir(d);
    for (int k = 0; k < n_shape && !rc; k++) {
        const int f = shape_fam[k];
        snprintf(path, sizeof path, "%s/%s", dir, shape_names[k]);
        if (f < 1 || f > 8 || !t->ik[f]) {
            rc = rsp_err_set(err, RSP_EFORMAT, "%s: no IK table ik_family%d.rspt beside it", path, f);
            break;
        }
        for (int j = 0; j < k && !rc; j++)
            if (shape_fam[j] == f && shape_mm[j] == shape_mm[k])
                rc = rsp_err_set(err, RSP_EFORMAT, "%s and %s are both the shape table of family %d at %d mm", path,
                                 shape_names[j], f, shape_mm[k]);
        if (rc)
            break;
        rc = rsp_zmp_shape_table_open(model, t->ik[f], path, &t->shapes[t->n_shapes], err);
        if (rc)
            break;
        t->shapes_family[t->n_shapes] = f;
        const double H = rsp_zmp_shape_table_step_height(t->shapes[t->n_shapes++]);
        if (fabs(H * 1000.0 - shape_mm[k]) > 0.5) {
            rc = rsp_err_set(err, RSP_EFORMAT, "%s holds H %.4f m, not what its name says", path, H);
            break;
        }
        rc = record(t, model, dir, shape_names[k], RSP_TABLE_KIND_ZMP_SHAPES, err);
    }
    if (!rc && !t->ik[6])
        rc = rsp_err_set(err, RSP_EIO, "%s/ik_family6.rspt is missing (the two-at-a-time gait's IK table; "
                                       "build the tables with `make tables`)", dir);
    if (!rc && t->n_vi == 0)
        rc = rsp_err_set(err, RSP_EIO, "%s has no crawl VI tables vi_family*_h*.{value,policy}.rspt "
                                       "(build the tables with `make tables`)", dir);
    if (rc)
        rspd_tables_close(t);
    return rc;
}

void rspd_tables_close(rspd_tables_t *t)
{
    for (int f = 1; f <= 8; f++)
        rsp_ik_table_close(t->ik[f]);
    for (int k = 0; k < t->n_vi; k++)
        rsp_vi_table_close(t->vi[k]);
    for (int k = 0; k < t->n_shapes; k++)
        rsp_zmp_shape_table_close(t->shapes[k]);
    memset(t, 0, sizeof *t);
}

const rsp_vi_table_t *rspd_tables_vi(const rspd_tables_t *t, int family, double step_height)
{
    for (int k = 0; k < t->n_vi; k++)
        if (t->vi_family[k] == family && fabs(t->vi_step_height[k] - step_height) < 5e-4)
            return t->vi[k];
    return NULL;
}

const rsp_zmp_shape_table_t *rspd_tables_shapes(const rspd_tables_t *t, int family, double step_height)
{
    for (int k = 0; k < t->n_shapes; k++)
        if (t->shapes_family[k] == family && fabs(rsp_zmp_shape_table_step_height(t->shapes[k]) - step_height) < 5e-4)
            return t->shapes[k];
    return NULL;
}
