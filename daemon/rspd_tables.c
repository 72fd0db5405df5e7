/* Loading and checking the table directory (rspd_tables.h). */
#include "rspd_tables.h"
#include "rspd_request.h"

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

/* Record one file's name and the payload hash of the copy that was
 * validated (never of a second read: the file may have changed since). */
static int record(rspd_tables_t *t, const char *dir, const char *name, const uint8_t sha[32], rsp_err_t *err)
{
    if (t->n_files >= RSPD_MAX_TABLE_FILES)
        return rsp_err_set(err, RSP_EINVAL, "%s: more than %d table files", dir, RSPD_MAX_TABLE_FILES);
    snprintf(t->names[t->n_files], sizeof t->names[0], "%s", name);
    hex(sha, t->hashes[t->n_files]);
    t->n_files++;
    return RSP_OK;
}

static const uint8_t *payload_sha(const rsp_table_t *c) { return rsp_table_header(c)->payload_sha256; }

/* The names found in the directory, by role (the directory's order). */
typedef struct listing {
    char ik[9][64];      /* by family; "" if absent */
    int n_vi;
    char vi[RSPD_MAX_VI][64];
    int vi_fam[RSPD_MAX_VI], vi_mm[RSPD_MAX_VI];
    int n_shape;
    char shape[RSPD_MAX_SHAPES][64];
    int shape_fam[RSPD_MAX_SHAPES], shape_mm[RSPD_MAX_SHAPES];
} listing_t;

static int list_dir(const char *dir, listing_t *L, rsp_err_t *err)
{
    memset(L, 0, sizeof *L);
    DIR *d = opendir(dir);
    if (!d)
        return rsp_err_set(err, RSP_EIO, "table directory %s cannot be read (build the tables with `make tables`)",
                           dir);
    int rc = RSP_OK;
    struct dirent *e;
    while (!rc && (e = readdir(d)) != NULL) {
        int f = 0, mm = 0, len = 0;
        const char *n = e->d_name;
        const int too_long = strlen(n) >= sizeof L->ik[0];
        if (too_long && strstr(n, ".rspt"))
            rc = rsp_err_set(err, RSP_EINVAL, "%s/%.80s...: table file name too long", dir, n);
        else if (too_long)
            continue;
        else if (sscanf(n, "ik_family%d.rspt%n", &f, &len) == 1 && n[len] == 0) {
            if (f < 1 || f > 8)
                rc = rsp_err_set(err, RSP_EFORMAT, "%s/%s: no such IK family", dir, n);
            else
                snprintf(L->ik[f], sizeof L->ik[f], "%s", n);
        } else if (sscanf(n, "zmp_shapes_family%d_h%d.rspt%n", &f, &mm, &len) == 2 && n[len] == 0) {
            if (L->n_shape >= RSPD_MAX_SHAPES)
                rc = rsp_err_set(err, RSP_EINVAL, "%s: more than %d shape tables", dir, RSPD_MAX_SHAPES);
            else if (f < 1 || f > 8)
                rc = rsp_err_set(err, RSP_EFORMAT, "%s/%s: no such IK family", dir, n);
            else {
                snprintf(L->shape[L->n_shape], sizeof L->shape[0], "%s", n);
                L->shape_fam[L->n_shape] = f;
                L->shape_mm[L->n_shape++] = mm;
            }
        } else if (sscanf(n, "vi_family%d_h%d.value.rspt%n", &f, &mm, &len) == 2 && n[len] == 0) {
            if (L->n_vi >= RSPD_MAX_VI)
                rc = rsp_err_set(err, RSP_EINVAL, "%s: more than %d VI tables", dir, RSPD_MAX_VI);
            else {
                snprintf(L->vi[L->n_vi], sizeof L->vi[0], "%s", n);
                L->vi_fam[L->n_vi] = f;
                L->vi_mm[L->n_vi++] = mm;
            }
        }
    }
    closedir(d);
    return rc;
}

/* Shape table k of the listing against the IK table ik of its family:
 * validated, hashed, and kept in t (keep) or freed. */
static int load_shape(const rsp_model_t *model, const char *dir, const listing_t *L, int k, const rsp_ik_table_t *ik,
                      int keep, rspd_tables_t *t, rsp_err_t *err)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, L->shape[k]);
    for (int j = 0; j < k; j++)
        if (L->shape_fam[j] == L->shape_fam[k] && L->shape_mm[j] == L->shape_mm[k])
            return rsp_err_set(err, RSP_EFORMAT, "%s and %s are both the shape table of family %d at %d mm", path,
                               L->shape[j], L->shape_fam[k], L->shape_mm[k]);
    rsp_zmp_shape_table_t *s = NULL;
    int rc = rsp_zmp_shape_table_open(model, ik, path, &s, err);
    if (rc)
        return rc;
    const double H = rsp_zmp_shape_table_step_height(s);
    if (fabs(H * 1000.0 - L->shape_mm[k]) > 0.5)
        rc = rsp_err_set(err, RSP_EFORMAT, "%s holds H %.4f m, not what its name says", path, H);
    if (!rc)
        rc = record(t, dir, L->shape[k], rsp_zmp_shape_table_sha256(s), err);
    if (rc || !keep) {
        rsp_zmp_shape_table_close(s);
        return rc;
    }
    t->shapes_family[t->n_shapes] = L->shape_fam[k];
    t->shapes[t->n_shapes++] = s;
    return RSP_OK;
}

/* IK table of family f (and the shape tables built on it): validated and
 * hashed; kept when the daemon's gaits use it, else freed before the next
 * file is read, so the peak memory is one table above what is kept. */
static int load_ik(const rsp_model_t *model, const char *dir, const listing_t *L, int f, rspd_tables_t *t,
                   rsp_err_t *err)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, L->ik[f]);
    const int keep = f == RSPD_TWO_AT_A_TIME_FAMILY;
    rsp_ik_table_t *ik = NULL;
    int rc = rsp_ik_table_open(model, path, &ik, err);
    if (rc)
        return rc;
    if (rsp_ik_table_family(ik) != f)
        rc = rsp_err_set(err, RSP_EFORMAT, "%s holds family %d, not %d", path, rsp_ik_table_family(ik), f);
    if (!rc)
        rc = record(t, dir, L->ik[f], payload_sha(rsp_ik_table_container(ik)), err);
    for (int k = 0; k < L->n_shape && !rc; k++)
        if (L->shape_fam[k] == f)
            rc = load_shape(model, dir, L, k, ik, keep, t, err);
    if (rc || !keep) {
        rsp_ik_table_close(ik);
        return rc;
    }
    t->ik[f] = ik;
    return RSP_OK;
}

/* VI pair k of the listing: validated, hashed, kept (any crawl request may
 * name its family and step height). */
static int load_vi(const rsp_model_t *model, const char *dir, const listing_t *L, int k, rspd_tables_t *t,
                   rsp_err_t *err)
{
    char path[4096], path2[4096], pol[64];
    snprintf(pol, sizeof pol, "vi_family%d_h%03d.policy.rspt", L->vi_fam[k], L->vi_mm[k]);
    snprintf(path, sizeof path, "%s/%s", dir, L->vi[k]);
    snprintf(path2, sizeof path2, "%s/%s", dir, pol);
    const int i = t->n_vi;
    int rc = rsp_vi_table_open(model, path, path2, &t->vi[i], err);
    if (rc)
        return rc;
    t->n_vi++;
    t->vi_family[i] = rsp_vi_table_family(t->vi[i]);
    t->vi_step_height[i] = rsp_vi_table_step_height(t->vi[i]);
    if (t->vi_family[i] != L->vi_fam[k] || fabs(t->vi_step_height[i] * 1000.0 - L->vi_mm[k]) > 0.5)
        return rsp_err_set(err, RSP_EFORMAT, "%s holds family %d, H %.4f m, not what its name says", path,
                           t->vi_family[i], t->vi_step_height[i]);
    if ((rc = record(t, dir, L->vi[k], payload_sha(rsp_vi_table_value_container(t->vi[i])), err)))
        return rc;
    return record(t, dir, pol, payload_sha(rsp_vi_table_policy_container(t->vi[i])), err);
}

int rspd_tables_load(const rsp_model_t *model, const char *dir, rspd_tables_t *t, rsp_err_t *err)
{
    memset(t, 0, sizeof *t);
    static listing_t L; /* 3 KB; start-up only, one loader at a time */
    int rc = list_dir(dir, &L, err);
    /* the kept IK table first, then the others one at a time */
    if (!rc && L.ik[RSPD_TWO_AT_A_TIME_FAMILY][0])
        rc = load_ik(model, dir, &L, RSPD_TWO_AT_A_TIME_FAMILY, t, err);
    for (int f = 1; f <= 8 && !rc; f++)
        if (f != RSPD_TWO_AT_A_TIME_FAMILY && L.ik[f][0])
            rc = load_ik(model, dir, &L, f, t, err);
    for (int k = 0; k < L.n_shape && !rc; k++)
        if (!L.ik[L.shape_fam[k]][0])
            rc = rsp_err_set(err, RSP_EFORMAT, "%s/%s: no IK table ik_family%d.rspt beside it", dir, L.shape[k],
                             L.shape_fam[k]);
    for (int k = 0; k < L.n_vi && !rc; k++)
        rc = load_vi(model, dir, &L, k, t, err);
    if (!rc && !t->ik[RSPD_TWO_AT_A_TIME_FAMILY])
        rc = rsp_err_set(err, RSP_EIO, "%s/ik_family%d.rspt is missing (the two-at-a-time gait's IK table; "
                                       "build the tables with `make tables`)", dir, RSPD_TWO_AT_A_TIME_FAMILY);
    if (!rc && t->n_vi == 0)
        rc = rsp_err_set(err, RSP_EIO, "%s has no crawl VI tables vi_family*_h*.{value,policy}.rspt "
                                       "(build the tables with `make tables`)", dir);
    for (int f = 1; f <= 8 && !rc; f++)
        t->has_ik[f] = L.ik[f][0] != 0;
    if (rc)
        rspd_tables_close(t);
    return rc;
}

void rspd_tables_drop_data(rspd_tables_t *t)
{
    for (int f = 1; f <= 8; f++) {
        rsp_ik_table_close(t->ik[f]);
        t->ik[f] = NULL;
    }
    for (int k = 0; k < t->n_vi; k++) {
        rsp_vi_table_close(t->vi[k]);
        t->vi[k] = NULL;
    }
    for (int k = 0; k < t->n_shapes; k++)
        rsp_zmp_shape_table_close(t->shapes[k]);
    t->n_shapes = 0;
}

int rspd_tables_has_vi(const rspd_tables_t *t, int family, double step_height)
{
    for (int k = 0; k < t->n_vi; k++)
        if (t->vi_family[k] == family && fabs(t->vi_step_height[k] - step_height) < 5e-4)
            return 1;
    return 0;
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
