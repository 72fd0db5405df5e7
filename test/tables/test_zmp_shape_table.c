/* The two-at-a-time shape table (rsp_zmp_shape_table.h) on the tests'
 * reduced family-6 IK table: written twice it is the same bytes; its first
 * point is the cold search's result; lookup takes the grid point at or
 * below the request and refuses what the table does not cover; a plan
 * built from a looked-up shape at a higher limit is feasible, 1 ms-checked
 * and at least as fast as tabulated; a table of another IK table or with a
 * shape outside the search's bounds is refused; the records are the ones
 * read at open even when the file changes afterwards. */
#include "rsp/rsp_table_file.h"
#include "rsp/rsp_zmp_shape_table.h"
#include "rsp_test.h"
#include "support/gait_table.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

static long file_bytes(const char *path, unsigned char *buf, long cap)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return -1;
    const long n = (long)fread(buf, 1, (size_t)cap, f);
    fclose(f);
    return n;
}

/* A kind-4 table with the given ik_sha48 and one record. */
static int craft(const rsp_model_t *m, const char *path, double tag, const double rec[8], rsp_err_t *err)
{
    rsp_table_header_t h;
    uint8_t hash[32];
    rsp_model_hash(m, hash);
    rsp_table_header_init(&h, RSP_TABLE_KIND_ZMP_SHAPES, hash, RSP_ZMP_SHAPE_RECORD_SIZE);
    int rc;
    if ((rc = rsp_table_header_add_dim(&h, "v_max", 1.5, 0.25, 1, 0, err)) ||
        (rc = rsp_table_header_add_dim(&h, "a_max", 20.0, 10.0, 1, 0, err)) ||
        (rc = rsp_table_header_add_param(&h, "family", 6, err)) ||
        (rc = rsp_table_header_add_param(&h, "ik_sha48", tag, err)) ||
        (rc = rsp_table_header_add_param(&h, "step_height", 0.06, err)) ||
        (rc = rsp_table_header_add_param(&h, "swing_overlap", 1.0, err)) ||
        (rc = rsp_table_header_add_param(&h, "preview_dt", 0.01, err)))
        return rc;
    return rsp_table_write(path, &h, rec, 64, err);
}

int main(void)
{
    test_gait_fixture_t fx;
    CHECK(test_gait_fixture_open(&fx) == 0);
    if (!fx.table)
        return rsp_test_finish("test_zmp_shape_table");
    const rsp_model_t *m = fx.model;
    rsp_err_t err;
    char a[128], b[128], c[128];
    snprintf(a, sizeof a, "%s/shapes_a.rspt", fx.dir);
    snprintf(b, sizeof b, "%s/shapes_b.rspt", fx.dir);
    snprintf(c, sizeof c, "%s/shapes_c.rspt", fx.dir);
    rsp_zmp_gait_params_t P;
    rsp_zmp_gait_params_default(&P);
    rsp_zmp_shape_grid_t g = {1.5, 0.25, 2, 20.0, 10.0, 1};

    /* Deterministic. */
    CHECK_EQ_INT(rsp_zmp_shape_table_write(m, fx.table, &P, &g, a, NULL, NULL, &err), 0);
    CHECK_EQ_INT(rsp_zmp_shape_table_write(m, fx.table, &P, &g, b, NULL, NULL, &err), 0);
    static unsigned char ba[8192], bb[8192];
    const long na = file_bytes(a, ba, sizeof ba), nb = file_bytes(b, bb, sizeof bb);
    CHECK(na == 2048 + 2 * 64 && na == nb && memcmp(ba, bb, (size_t)na) == 0);

    rsp_zmp_shape_table_t *t = NULL;
    CHECK_EQ_INT(rsp_zmp_shape_table_open(m, fx.table, a, &t, &err), 0);
    if (!t)
        goto out;

    /* The first point is the cold search's result. */
    {
        rsp_zmp_plan_t *scratch = NULL;
        CHECK_EQ_INT(rsp_zmp_plan_create(m, fx.table, 12000, &scratch, &err), 0);
        rsp_zmp_gait_params_t Q = P;
        Q.legs.v_max = 1.5;
        Q.legs.a_max = 20.0;
        rsp_zmp_optimal_params_t o;
        rsp_zmp_optimal_params_default(&o);
        rsp_zmp_optimal_result_t s, r;
        CHECK_EQ_INT(rsp_zmp_optimal_search(scratch, &Q, &o, &s, &err), 0);
        double gv = 0, ga = 0;
        CHECK_EQ_INT(rsp_zmp_shape_table_lookup(t, &Q, &r, &gv, &ga, &err), 0);
        CHECK(s.found && r.found && gv == 1.5 && ga == 20.0);
        CHECK(memcmp(s.shape, r.shape, sizeof s.shape) == 0 && s.speed_mps == r.speed_mps);
        CHECK(memcmp(&s.timing, &r.timing, sizeof s.timing) == 0 && s.step_length == r.step_length);
        rsp_zmp_plan_destroy(scratch);
    }

    /* Lookup: at or below the request; what the table does not cover. */
    {
        rsp_zmp_gait_params_t Q = P;
        rsp_zmp_optimal_result_t r;
        double gv, ga;
        static const double v[4] = {1.62, 1.75, 9.0, 1.749999}, want_v[4] = {1.5, 1.75, 1.75, 1.5};
        for (int i = 0; i < 4; i++) {
            Q.legs.v_max = v[i];
            Q.legs.a_max = i == 2 ? INFINITY : 35.0;
            CHECK_EQ_INT(rsp_zmp_shape_table_lookup(t, &Q, &r, &gv, &ga, &err), 0);
            CHECK(gv == want_v[i] && ga == 20.0 && r.found);
        }
        Q.legs.v_max = 1.4;
        Q.legs.a_max = 20.0;
        CHECK_EQ_INT(rsp_zmp_shape_table_lookup(t, &Q, &r, &gv, &ga, &err), RSP_ERANGE);
        CHECK(strstr(err.message, "below the grid") != NULL);
        Q.legs.v_max = 1.62;
        Q.legs.a_max = 15.0;
        CHECK_EQ_INT(rsp_zmp_shape_table_lookup(t, &Q, &r, &gv, &ga, &err), RSP_ERANGE);
        Q.legs.a_max = 20.0;
        Q.legs.step_height = 0.10;
        CHECK_EQ_INT(rsp_zmp_shape_table_lookup(t, &Q, &r, &gv, &ga, &err), RSP_ERANGE);
        CHECK(strstr(err.message, "step height") != NULL);
    }

    /* A plan from the shape at 1.5 rad/s, built at 1.62: feasible, checked,
     * no slower than tabulated. */
    {
        rsp_zmp_gait_params_t Q = P;
        Q.legs.v_max = 1.62;
        rsp_zmp_optimal_result_t r;
        CHECK_EQ_INT(rsp_zmp_shape_table_lookup(t, &Q, &r, NULL, NULL, &err), 0);
        rsp_zmp_optimal_params_t o;
        rsp_zmp_optimal_params_default(&o);
        rsp_zmp_optimal_apply(&r, &o, &Q);
        rsp_zmp_plan_t *plan = NULL;
        CHECK_EQ_INT(rsp_zmp_plan_create(m, fx.table, 20000, &plan, &err), 0);
        rsp_zmp_gait_report_t rep;
        CHECK_EQ_INT(rsp_zmp_plan_build(plan, &Q, &rep, &err), 0);
        CHECK_MSG(rep.feasible && rep.within_limit && rep.timed, "%s", rep.reason);
        CHECK_MSG(rep.speed_mps >= 0.99 * r.speed_mps, "%.4f against tabulated %.4f m/s", rep.speed_mps,
                  r.speed_mps);
        printf("shape of 1.5 rad/s built at 1.62: %.2f ft/min (tabulated at 1.5: %.2f)\n", rep.speed_ftmin,
               r.speed_mps * 60.0 / 0.3048);
        rsp_zmp_plan_destroy(plan);
    }

    /* The records are those read at open: the file replaced afterwards
     * changes nothing. */
    {
        rsp_zmp_gait_params_t Q = P;
        Q.legs.v_max = 1.5;
        rsp_zmp_optimal_result_t before, after;
        CHECK_EQ_INT(rsp_zmp_shape_table_lookup(t, &Q, &before, NULL, NULL, &err), 0);
        FILE *f = fopen(a, "r+b");
        CHECK(f != NULL);
        if (f) {
            static unsigned char junk[128];
            memset(junk, 0x7f, sizeof junk);
            fseek(f, 2048, SEEK_SET);
            fwrite(junk, 1, sizeof junk, f);
            fclose(f);
        }
        CHECK_EQ_INT(rsp_zmp_shape_table_lookup(t, &Q, &after, NULL, NULL, &err), 0);
        CHECK(memcmp(before.shape, after.shape, sizeof before.shape) == 0);
        rsp_zmp_shape_table_t *t2 = NULL; /* and reopening it sees the damage */
        CHECK_EQ_INT(rsp_zmp_shape_table_open(m, fx.table, a, &t2, &err), RSP_ECHECKSUM);
    }

    /* Another IK table's shapes, or a shape outside the search's bounds. */
    {
        const double good[8] = {1, 0.3, 0.5, 0.2, 0.3, 0.18, 1.7, 0.5};
        rsp_zmp_shape_table_t *t2 = NULL;
        CHECK_EQ_INT(craft(m, c, 12345.0, good, &err), 0);
        CHECK_EQ_INT(rsp_zmp_shape_table_open(m, fx.table, c, &t2, &err), RSP_EFORMAT);
        CHECK(strstr(err.message, "another IK table") != NULL);
        const double *hb = (const double *)(bb + 2048); /* file b's first record, intact */
        double tag = 0.0;
        {
            rsp_table_t *tb = NULL;
            CHECK_EQ_INT(rsp_table_open(b, RSP_TABLE_KIND_ZMP_SHAPES, NULL, &tb, &err), 0);
            CHECK_EQ_INT(rsp_table_param(tb, "ik_sha48", &tag), 0);
            rsp_table_close(tb);
        }
        double bad[8];
        memcpy(bad, hb, sizeof bad);
        CHECK_EQ_INT(craft(m, c, tag, bad, &err), 0);
        CHECK_EQ_INT(rsp_zmp_shape_table_open(m, fx.table, c, &t2, &err), 0); /* the same record is fine */
        rsp_zmp_shape_table_close(t2);
        t2 = NULL;
        bad[1] = 5.0; /* L = 5 m */
        CHECK_EQ_INT(craft(m, c, tag, bad, &err), 0);
        CHECK_EQ_INT(rsp_zmp_shape_table_open(m, fx.table, c, &t2, &err), RSP_EFORMAT);
        CHECK(strstr(err.message, "record 0") != NULL);
        bad[1] = hb[1];
        bad[0] = 0.5; /* found neither 0 nor 1 */
        CHECK_EQ_INT(craft(m, c, tag, bad, &err), 0);
        CHECK_EQ_INT(rsp_zmp_shape_table_open(m, fx.table, c, &t2, &err), RSP_EFORMAT);
    }
    /* Bad grids are refused before any search. */
    {
        rsp_zmp_shape_grid_t bg = g;
        bg.vmax_step = 0.0;
        CHECK_EQ_INT(rsp_zmp_shape_table_write(m, fx.table, &P, &bg, c, NULL, NULL, &err), RSP_EINVAL);
        bg = g;
        bg.amax_min = 0.0;
        CHECK_EQ_INT(rsp_zmp_shape_table_write(m, fx.table, &P, &bg, c, NULL, NULL, &err), RSP_EINVAL);
    }
out:
    rsp_zmp_shape_table_close(t);
    unlink(a);
    unlink(b);
    unlink(c);
    test_gait_fixture_close(&fx);
    return rsp_test_finish("test_zmp_shape_table");
}
