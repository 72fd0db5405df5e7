/* VI tables: the step-length search on a small mesh, the value/policy files
 * (deterministic bytes, round trip of the swing path, every corruption
 * refused with the file named), and the crawl built from the table. */
#include "rsp/rsp_table_file.h"
#include "rsp/rsp_vi_table.h"
#include "rsp_test.h"
#include "support/default_model.h"
#include "support/read_file.h"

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
