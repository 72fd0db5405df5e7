/* VI tables: the step-length search on a small mesh, the value/policy files
 * (deterministic bytes, round trip of the swing path, every corruption
 * refused with the file named), and the crawl built from the table. */
#include "rsp/rsp_sha256.h"
#include "rsp/rsp_table_file.h"
#include "rsp/rsp_vi_table.h"
#include "rsp_test.h"
#include "support/default_model.h"
#include "support/read_file.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static void small(rsp_crawl_params_t *cp, rsp_vi_params_t *vp, rsp_crawl_vi_params_t *sp)
{
    rsp_crawl_params_default(cp);
    rsp_crawl_params_saturation(cp); /* as rsp-precompute vi builds the tables */
    cp->swing.family = 3;
    rsp_vi_params_default(vp);
    vp->family = 3;
    rsp_crawl_vi_params_default(sp);
    rsp_crawl_vi_params_quick(vp, sp);
}

static int write_copy(const char *path, const unsigned char *data, size_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f)
        return -1;
    const size_t w = fwrite(data, 1, n, f);
    return (fclose(f) == 0 && w == n) ? 0 : -1;
}

/* Policy record i of a policy file's bytes (tables/FORMAT.md: i32 next, u32 flags). */
static int32_t pol_next(const unsigned char *f, size_t i)
{
    int32_t v;
    memcpy(&v, f + RSP_TABLE_HEADER_SIZE + 8 * i, 4);
    return v;
}
static uint32_t pol_flags(const unsigned char *f, size_t i)
{
    uint32_t v;
    memcpy(&v, f + RSP_TABLE_HEADER_SIZE + 8 * i + 4, 4);
    return v;
}
static void pol_set_next(unsigned char *f, size_t i, int32_t next)
{
    memcpy(f + RSP_TABLE_HEADER_SIZE + 8 * i, &next, 4);
}

/* Recompute both checksums (payload at 96, header at 128, FORMAT.md) so a
 * patched file passes the container checks and only the VI checks remain. */
static void reseal(unsigned char *f, size_t n)
{
    rsp_sha256(f + RSP_TABLE_HEADER_SIZE, n - RSP_TABLE_HEADER_SIZE, f + 96);
    memset(f + 128, 0, 32);
    uint8_t d[32];
    rsp_sha256(f, RSP_TABLE_HEADER_SIZE, d);
    memcpy(f + 128, d, 32);
}

/* Rewrite path in place (same inode, no truncation). */
static int overwrite(const char *path, const unsigned char *data, size_t n)
{
    FILE *f = fopen(path, "r+b");
    if (!f)
        return -1;
    const size_t w = fwrite(data, 1, n, f);
    return (fclose(f) == 0 && w == n) ? 0 : -1;
}

/* The start state of the first slice with a path, its slice and slice size. */
static int find_start(const unsigned char *pol, size_t n, int n_len, size_t *start, size_t *slice_out)
{
    const size_t records = (n - RSP_TABLE_HEADER_SIZE) / 8, slice = records / (size_t)n_len;
    *slice_out = slice;
    for (size_t i = 0; i < records; i++)
        if (pol_flags(pol, i) & RSP_VIT_START) {
            *start = i;
            return (int)(i / slice);
        }
    return -1;
}

/* Policy tables that would make the rollout loop or index out of range are
 * refused at open, naming the file and the record; a policy file rewritten
 * in place (self-loop) and a value file truncated after open do not reach
 * the loaded table (the mapping loader looped / faulted here). */
static void test_policy_checks(rsp_model_t *m, const char *dir, const char *va,
                               const unsigned char *PA, size_t np)
{
    rsp_err_t err;
    rsp_vi_table_t *t = NULL;
    size_t start = 0, slice = 0;
    const int k = find_start(PA, np, 3, &start, &slice);
    CHECK(k >= 0);
    if (k < 0)
        return;
    const size_t base = (size_t)k * slice, s0 = start - base;
    const int32_t s1 = pol_next(PA, start); /* the path's second state */
    CHECK(s1 >= 0 && (size_t)s1 < slice && (size_t)s1 != s0);
    unsigned char *P = malloc(np);
    CHECK(P != NULL);
    if (!P)
        return;
    char bad[300];
    snprintf(bad, sizeof bad, "%s/bad.policy.rspt", dir);
    struct {
        size_t record;
        int32_t next;
        const char *why;
    } cases[] = {
        {start, (int32_t)s0, "loops on itself"},              /* self-loop at the start */
        {base + (size_t)s1, (int32_t)s0, "does not descend"},  /* two-state loop on the path */
        {start, (int32_t)slice, "outside"},                   /* one past the slice */
        {start, INT32_MAX, "outside"},
        {start, -2, "outside"},
        {base + slice - 1, (int32_t)(slice - 1), "loops on itself"}, /* off the path too */
    };
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        memcpy(P, PA, np);
        pol_set_next(P, cases[c].record, cases[c].next);
        reseal(P, np);
        CHECK(write_copy(bad, P, np) == 0);
        t = NULL;
        CHECK(rsp_vi_table_open(m, va, bad, &t, &err) == RSP_EFORMAT);
        CHECK(t == NULL);
        CHECK(strstr(err.message, "bad.policy.rspt") != NULL);
        CHECK(strstr(err.message, cases[c].why) != NULL);
        if (!strstr(err.message, cases[c].why))
            fprintf(stderr, "case %zu: %s\n", c, err.message);
    }
    unlink(bad);

    /* Changed under an open table: copies of the pair, opened, then the
     * policy rewritten in place with a self-loop at the start and the value
     * file truncated to 100 bytes. */
    char cv[300], cpol[300];
    snprintf(cv, sizeof cv, "%s/live.value.rspt", dir);
    snprintf(cpol, sizeof cpol, "%s/live.policy.rspt", dir);
    size_t nv = 0;
    unsigned char *V = test_read_file(va, &nv);
    CHECK(V != NULL && write_copy(cv, V, nv) == 0 && write_copy(cpol, PA, np) == 0);
    CHECK_EQ_INT(rsp_vi_table_open(m, cv, cpol, &t, &err), 0);
    if (t) {
        rsp_swing_path_t before, after;
        double v0 = 0, v1 = 0;
        CHECK_EQ_INT(rsp_vi_table_swing(t, k, 1.0, &before, &v0), 0);
        memcpy(P, PA, np);
        pol_set_next(P, start, (int32_t)s0);
        reseal(P, np);
        CHECK(overwrite(cpol, P, np) == 0);
        CHECK(truncate(cv, 100) == 0);
        CHECK_EQ_INT(rsp_vi_table_swing(t, k, 1.0, &after, &v1), 0);
        CHECK(after.n == before.n && !memcmp(after.w, before.w, sizeof after.w));
        CHECK(v1 == v0 && v0 > 0.0);
        rsp_vi_table_close(t);
        t = NULL;
        /* opened again, the changed files are refused */
        CHECK(rsp_vi_table_open(m, cv, cpol, &t, &err) != 0 && t == NULL);
        CHECK(strstr(err.message, "live.value.rspt") && strstr(err.message, "truncated"));
    }
    unlink(cv);
    unlink(cpol);
    free(V);
    free(P);
}

int main(void)
{
    rsp_model_t *m = test_default_model();
    CHECK(m != NULL);
    if (!m)
        return rsp_test_finish("test_vi_table");
    rsp_err_t err;
    rsp_crawl_params_t cp;
    rsp_vi_params_t vp;
    rsp_crawl_vi_params_t sp;
    small(&cp, &vp, &sp);
    rsp_vi_mesh_t *mesh = NULL;
    rsp_crawl_plan_t *plan = NULL;
    CHECK_EQ_INT(rsp_vi_mesh_build(m, &vp, &mesh, &err), 0);
    CHECK_EQ_INT(rsp_crawl_plan_create(m, 1 << 15, &plan, &err), 0);
    rsp_crawl_vi_entry_t e[3];
    CHECK_EQ_INT(rsp_crawl_vi_search(m, &cp, mesh, &sp, plan, e, &err), 0);
    int found = 0;
    for (int k = 0; k < 3; k++) {
        if (!e[k].found)
            continue;
        found++;
        const rsp_crawl_report_t *r = &e[k].report;
        CHECK(r->feasible);
        CHECK_NEAR(r->step_length, sp.length_min + k * sp.length_step, 1e-12);
        CHECK_NEAR(r->cycle_time, r->t_swing_leg[0] + r->t_swing_leg[1] + r->t_swing_leg[2] + r->t_swing_leg[3] +
                                      r->t_shift_total,
                   1e-9);
        CHECK_NEAR(r->speed_mps, r->step_length / r->cycle_time, 1e-12);
        CHECK_NEAR(r->speed_ftmin, r->speed_mps * 60.0 / 0.3048, 1e-9);
        /* The dense swing is slower than the mesh estimate of its free part
         * plus nothing: the free part alone is at least comparable. */
        CHECK(r->t_free > 0.5 * e[k].vi_value && r->t_swing > r->t_free);
        printf("L %.2f: %.2f ft/min (%.4f m/s), VI %.3f s, swing %.3f s, shift %.3f s\n", e[k].length,
               r->speed_ftmin, r->speed_mps, e[k].vi_value, r->t_swing, r->t_shift_total);
    }
    CHECK(found >= 1);

    char dir[] = "/tmp/rsp_test_vi_XXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    char pa[256], pb[256], va[300], pa_pol[300], vb[300], pb_pol[300];
    snprintf(pa, sizeof pa, "%s/a", dir);
    snprintf(pb, sizeof pb, "%s/b", dir);
    snprintf(va, sizeof va, "%s.value.rspt", pa);
    snprintf(pa_pol, sizeof pa_pol, "%s.policy.rspt", pa);
    snprintf(vb, sizeof vb, "%s.value.rspt", pb);
    snprintf(pb_pol, sizeof pb_pol, "%s.policy.rspt", pb);
    CHECK_EQ_INT(rsp_vi_table_write(m, mesh, &sp, e, pa, &err), 0);
    CHECK_EQ_INT(rsp_vi_table_write(m, mesh, &sp, e, pb, &err), 0);
    size_t na = 0, nb = 0;
    unsigned char *A = test_read_file(va, &na), *B = test_read_file(vb, &nb);
    CHECK(A && B && na == nb && !memcmp(A, B, na)); /* deterministic */
    free(B);
    unsigned char *PA = test_read_file(pa_pol, &nb);
    CHECK(PA != NULL);

    rsp_vi_table_t *t = NULL;
    CHECK_EQ_INT(rsp_vi_table_open(m, va, pa_pol, &t, &err), 0);
    if (t) {
        CHECK_EQ_INT(rsp_vi_table_family(t), 3);
        CHECK_EQ_INT(rsp_vi_table_length_count(t), 3);
        CHECK_EQ_INT(rsp_vi_table_find_length(t, 0.61), 1);
        CHECK_EQ_INT(rsp_vi_table_find_length(t, 0.9), -1);
        for (int k = 0; k < 3; k++) {
            CHECK_EQ_INT(rsp_vi_table_has_path(t, k), e[k].found);
            rsp_swing_path_t sw;
            double v;
            const int rc = rsp_vi_table_swing(t, k, 1.0, &sw, &v);
            if (!e[k].found) {
                CHECK_EQ_INT(rc, RSP_EUNREACHABLE);
                continue;
            }
            CHECK_EQ_INT(rc, 0);
            CHECK(sw.n == e[k].path.n && !memcmp(sw.w, e[k].path.w, sizeof sw.w) &&
                  sw.foot_yaw == e[k].path.foot_yaw);
            CHECK_NEAR(v, e[k].vi_value, 1e-12);
            CHECK_EQ_INT(rsp_vi_table_swing(t, k, 2.0, &sw, &v), 0);
            CHECK_NEAR(v, 0.5 * e[k].vi_value, 1e-12); /* values scale as 1 / v_max */
            /* The crawl from the table is the one the search reported. */
            rsp_crawl_report_t r;
            CHECK_EQ_INT(rsp_crawl_plan_build(m, &cp, &sw, NULL, plan, &r, &err), 0);
            CHECK(r.feasible);
            CHECK_NEAR(r.speed_mps, e[k].report.speed_mps, 1e-6 * e[k].report.speed_mps);
        }
        rsp_vi_table_close(t);
    }
    /* Corruptions: a payload byte, a mismatched pair, a truncated file. */
    char bad[300];
    snprintf(bad, sizeof bad, "%s/bad.value.rspt", dir);
    if (A) {
        A[RSP_TABLE_HEADER_SIZE + 100] ^= 0x40;
        CHECK(write_copy(bad, A, na) == 0);
        CHECK(rsp_vi_table_open(m, bad, pa_pol, &t, &err) != 0);
        CHECK(strstr(err.message, "bad.value.rspt") != NULL);
        A[RSP_TABLE_HEADER_SIZE + 100] ^= 0x40;
        CHECK(write_copy(bad, A, na / 2) == 0);
        CHECK(rsp_vi_table_open(m, bad, pa_pol, &t, &err) != 0);
    }
    CHECK(rsp_vi_table_open(m, pa_pol, pa_pol, &t, &err) != 0); /* policy given as value */
    CHECK(rsp_vi_table_open(m, va, va, &t, &err) != 0);
    {
        /* A pair from another mesh (different lengths) is refused. */
        rsp_crawl_vi_params_t sp2 = sp;
        sp2.length_count = 2;
        CHECK_EQ_INT(rsp_vi_table_write(m, mesh, &sp2, e, pb, &err), 0);
        CHECK(rsp_vi_table_open(m, va, pb_pol, &t, &err) != 0);
        CHECK(strstr(err.message, "dimension") != NULL || strstr(err.message, "together") != NULL);
    }
    {
        /* Another robot model: refused by the hash. */
        rsp_model_params_t mp;
        rsp_model_params_default(&mp);
        mp.foot_length += 0.01;
        rsp_model_t *m2 = NULL;
        CHECK_EQ_INT(rsp_model_create(&mp, &m2, &err), 0);
        CHECK(rsp_vi_table_open(m2, va, pa_pol, &t, &err) != 0);
        rsp_model_destroy(m2);
    }
    if (PA)
        test_policy_checks(m, dir, va, PA, nb);
    free(A);
    free(PA);
    unlink(va);
    unlink(pa_pol);
    unlink(vb);
    unlink(pb_pol);
    unlink(bad);
    rmdir(dir);
    rsp_crawl_plan_destroy(plan);
    rsp_vi_mesh_destroy(mesh);
    rsp_model_destroy(m);
    return rsp_test_finish("test_vi_table");
}
