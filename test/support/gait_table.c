/* See gait_table.h. */
#include "gait_table.h"

#include "default_model.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

rsp_ik_table_t *test_gait_table(const rsp_model_t *m, const char *dir)
{
    rsp_ik_build_params_t p;
    rsp_ik_build_params_default(&p);
    p.family = 6;
    /* same points as the default grid: x 0.20 + 0.04 i, y -0.90 + 0.035 j,
     * z -0.85 + 0.025 k */
    p.x = (rsp_ik_axis_t){0.28, 0.04, 15, 0};
    p.y = (rsp_ik_axis_t){-0.62, 0.035, 9, 0};
    p.z = (rsp_ik_axis_t){-0.725, 0.025, 10, 0};
    p.threads = 2;
    char path[4096];
    snprintf(path, sizeof path, "%s/ik_family6.rspt", dir);
    rsp_err_t err;
    if (rsp_ik_table_build(m, &p, path, NULL, &err)) {
        fprintf(stderr, "gait table: %s\n", err.message);
        return NULL;
    }
    rsp_ik_table_t *t = NULL;
    if (rsp_ik_table_open(m, path, &t, &err)) {
        fprintf(stderr, "gait table: %s\n", err.message);
        return NULL;
    }
    return t;
}

int test_gait_fixture_open(test_gait_fixture_t *f)
{
    memset(f, 0, sizeof *f);
    snprintf(f->dir, sizeof f->dir, "/tmp/rsp_gait_fixture_XXXXXX");
    f->model = test_default_model();
    if (!f->model || !mkdtemp(f->dir)) {
        fprintf(stderr, "gait fixture: no model or no temporary directory\n");
        f->dir[0] = 0;
        return -1;
    }
    f->table = test_gait_table(f->model, f->dir);
    return f->table ? 0 : -1;
}

void test_gait_fixture_close(test_gait_fixture_t *f)
{
    rsp_ik_table_close(f->table);
    if (f->dir[0]) {
        char path[128];
        snprintf(path, sizeof path, "%s/ik_family6.rspt", f->dir);
        unlink(path);
        rmdir(f->dir);
    }
    rsp_model_destroy(f->model);
    memset(f, 0, sizeof *f);
}
