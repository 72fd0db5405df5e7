/* The flat timed path (rsp_flat_path.h): a crawl cycle (timed under the
 * acceleration limit and the true ZMP, and under the saturation rule) and a
 * two-at-a-time plan (OPTIMAL rule) copied into caller memory sample exactly
 * as their own samplers do (to 1e-12; they share one evaluation, so in fact
 * bit for bit), over several cycles and at the ends; the same range of t is
 * refused; and memory that is too small, unlaid, scribbled over or holding
 * non-finite numbers is refused by the check and by the sampler without a
 * read outside it. */
#include "rsp/rsp_crawl.h"
#include "rsp/rsp_flat_path.h"
#include "rsp/rsp_zmp_gait.h"
#include "rsp/rsp_zmp_optimal.h"
#include "rsp_test.h"
#include "support/crawl_paths.h"
#include "support/default_model.h"
#include "support/gait_table.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

typedef int (*orig_fn)(const void *src, double t, double q[28], double body[4], int *phase, unsigned *mask);

static int crawl_orig(const void *src, double t, double q[28], double body[4], int *phase, unsigned *mask)
{
    return rsp_crawl_plan_sample(src, t, q, body, phase, mask);
}

static int zmp_orig(const void *src, double t, double q[28], double body[4], int *phase, unsigned *mask)
{
    return rsp_zmp_plan_sample(src, t, q, body, phase, mask);
}

/* Flat and original at n times over [t0, t1]: the largest difference (the
 * return codes must agree too; phase and stance exactly). */
static double compare(const void *src, orig_fn orig, const void *mem, size_t bytes, double t0, double t1, int n)
{
    double worst = 0.0;
    for (int k = 0; k <= n; k++) {
        const double t = t0 + (t1 - t0) * k / n;
        double qa[28], ba[4], qb[28], bb[4];
        int pa = -9, pb = -9;
        unsigned ma = 99, mb = 99;
        const int ra = orig(src, t, qa, ba, &pa, &ma);
        const int rb = rsp_flat_path_sample(mem, bytes, t, bb, qb, &mb, &pb);
        CHECK_MSG(ra == rb, "t %.6f: original %d, flat %d", t, ra, rb);
        if (ra || rb)
            continue;
        CHECK(pa == pb && ma == mb);
        for (int j = 0; j < 28; j++)
            worst = fmax(worst, fabs(qa[j] - qb[j]));
        for (int j = 0; j < 4; j++)
            worst = fmax(worst, fabs(ba[j] - bb[j]));
    }
    return worst;
}

/* Bad memory: refused, never read outside. */
static void bad_memory(const void *good, size_t bytes)
{
    unsigned char *m = malloc(bytes);
    double q[28], b[4];
    rsp_err_t err;
    CHECK(m != NULL);
    if (!m)
        return;
    /* never laid out */
    memset(m, 0, bytes);
    CHECK_EQ_INT(rsp_flat_path_sample(m, bytes, 0.1, b, q, NULL, NULL), RSP_EINVAL);
    CHECK_EQ_INT(rsp_flat_path_check(m, bytes, &err), RSP_EFORMAT);
    CHECK(isnan(rsp_flat_path_duration(m, bytes)));
    /* a byte size smaller than the layout the header claims */
    memcpy(m, good, bytes);
    CHECK_EQ_INT(rsp_flat_path_sample(m, bytes / 2, 0.1, b, q, NULL, NULL), RSP_EINVAL);
    CHECK_EQ_INT(rsp_flat_path_check(m, bytes - 8, &err), RSP_EFORMAT);
    /* misaligned */
    CHECK_EQ_INT(rsp_flat_path_sample(m + 4, bytes - 8, 0.1, b, q, NULL, NULL), RSP_EINVAL);
    /* scribbled counts and capacities (header: magic, cap, gcap, n, ng) */
    int32_t *h = (int32_t *)(void *)(m + 8);
    const int32_t saved[4] = {h[0], h[1], h[2], h[3]};
    const int32_t bad[][4] = {{saved[0], saved[1], saved[0] + 1, saved[3]},
                              {saved[0], saved[1], saved[2], saved[1] + 1},
                              {saved[0], saved[1], 1, saved[3]},
                              {saved[0], saved[1], saved[2], -5},
                              {INT32_MAX, saved[1], saved[2], saved[3]},
                              {-1, saved[1], saved[2], saved[3]},
                              {saved[0], INT32_MAX, saved[2], saved[3]}};
    for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++) {
        memcpy(h, bad[k], sizeof bad[k]);
        CHECK_MSG(rsp_flat_path_sample(m, bytes, 0.1, b, q, NULL, NULL) == RSP_EINVAL, "case %zu", k);
        CHECK_MSG(rsp_flat_path_check(m, bytes, &err) == RSP_EFORMAT, "case %zu", k);
    }
    memcpy(h, saved, sizeof saved);
    CHECK_EQ_INT(rsp_flat_path_check(m, bytes, &err), 0);
    /* finite header numbers no plan has (T, advance_x, cycle_T, cycle_L,
     * t_lo, t_hi at 40..80): a tiny cycle would sample to body x ~ 1e298 */
    double *hd = (double *)(void *)(m + 40);
    double keep[6];
    memcpy(keep, hd, sizeof keep);
    const struct { int k; double v; } wild[] = {{2, 1e-300}, {3, 1e10}, {1, 1e10}, {4, INFINITY}, {5, -1.0},
                                                {0, 2.0 * keep[0]}, {0, 1e-6}};
    for (size_t k = 0; k < sizeof wild / sizeof wild[0]; k++) {
        memcpy(hd, keep, sizeof keep);
        hd[wild[k].k] = wild[k].v;
        CHECK_MSG(rsp_flat_path_check(m, bytes, &err) == RSP_EFORMAT, "header case %zu", k);
    }
    memcpy(hd, keep, sizeof keep);
    /* a stance mask no robot has, at the first sample (stance after c, m
     * and s: 88 + cap (2 TP_D + 1) doubles) */
    unsigned *stance = (unsigned *)(void *)(m + 88 + (size_t)saved[0] * (2 * 32 + 1) * sizeof(double));
    const unsigned st0 = stance[0];
    stance[0] = 0xdeadbeefu;
    CHECK_EQ_INT(rsp_flat_path_check(m, bytes, &err), RSP_EFORMAT);
    CHECK(strstr(err.message, "stance") != NULL);
    stance[0] = st0;
    CHECK_EQ_INT(rsp_flat_path_check(m, bytes, &err), 0);
    /* a NaN among the samples: the check names it; sampling there is an
     * error, not a NaN setpoint. Offsets: header 88, c[0] first. */
    double *c0 = (double *)(void *)(m + 88);
    for (int j = 0; j < 32 * saved[2]; j++)
        c0[j] = NAN;
    CHECK_EQ_INT(rsp_flat_path_check(m, bytes, &err), RSP_EFORMAT);
    CHECK(strstr(err.message, "not finite") != NULL);
    CHECK_EQ_INT(rsp_flat_path_sample(m, bytes, 0.0, b, q, NULL, NULL), RSP_EINVAL);
    /* garbage everywhere but a valid header: bounded, no crash (ASan) */
    memcpy(m, good, bytes);
    for (size_t i = 88; i < bytes; i++)
        m[i] = (unsigned char)(i * 2654435761u >> 13);
    for (int k = 0; k < 200; k++)
        (void)rsp_flat_path_sample(m, bytes, -3.0 + 0.05 * k, b, q, NULL, NULL);
    (void)rsp_flat_path_check(m, bytes, &err);
    rsp_flat_path_clear(m, bytes);
    CHECK_EQ_INT(rsp_flat_path_sample(m, bytes, 0.1, b, q, NULL, NULL), RSP_EINVAL);
    free(m);
}

static void crawl_case(const rsp_model_t *m, int saturation, unsigned char **keep, size_t *keep_bytes)
{
    rsp_err_t err;
    rsp_crawl_params_t P;
    rsp_crawl_params_default(&P);
    if (saturation)
        rsp_crawl_params_saturation(&P);
    P.swing.family = 3;
    rsp_crawl_plan_t *plan = NULL;
    CHECK_EQ_INT(rsp_crawl_plan_create(m, 1 << 14, &plan, &err), 0);
    rsp_swing_path_t path;
    test_vi_path_056(&path);
    rsp_crawl_report_t r;
    CHECK_EQ_INT(rsp_crawl_plan_build(m, &P, &path, NULL, plan, &r, &err), 0);
    CHECK_MSG(r.feasible, "%s", r.reason);
    if (!r.feasible) {
        rsp_crawl_plan_destroy(plan);
        return;
    }
    const size_t bytes = rsp_flat_path_bytes((1 << 14) + 64, 8192);
    CHECK(bytes == RSP_FLAT_PATH_BYTES((1 << 14) + 64, 8192));
    unsigned char *mem = aligned_alloc(8, (bytes + 7) & ~(size_t)7);
    CHECK(mem != NULL);
    CHECK_EQ_INT(rsp_flat_path_init(mem, bytes, (1 << 14) + 64, 8192, &err), 0);
    CHECK_EQ_INT(rsp_flat_path_sample(mem, bytes, 0.0, (double[4]){0}, (double[28]){0}, NULL, NULL), RSP_EINVAL);
    CHECK_EQ_INT(rsp_crawl_plan_flatten(plan, mem, bytes, &err), 0);
    CHECK_EQ_INT(rsp_flat_path_check(mem, bytes, &err), 0);
    const double T = rsp_crawl_plan_cycle_time(plan);
    CHECK(rsp_flat_path_cycle_time(mem, bytes) == T && rsp_flat_path_duration(mem, bytes) == T);
    /* three cycles and a bit, at a step that is no divisor of the cycle,
     * and the cycle ends exactly */
    const double worst = compare(plan, crawl_orig, mem, bytes, 0.0, 3.3 * T, 4001);
    double w2 = compare(plan, crawl_orig, mem, bytes, T, 2.0 * T, 1);
    w2 = fmax(w2, compare(plan, crawl_orig, mem, bytes, -1.0, -1e-9, 3)); /* refused by both */
    printf("crawl (%s): cycle %.3f s, %.2f MB flat, largest difference %.3g\n",
           saturation ? "saturation rule" : "timed", T, bytes / 1e6, fmax(worst, w2));
    CHECK(worst <= 1e-12 && w2 <= 1e-12);
    double q[28], b[4];
    CHECK_EQ_INT(rsp_flat_path_sample(mem, bytes, NAN, b, q, NULL, NULL), RSP_EINVAL);
    CHECK_EQ_INT(rsp_flat_path_sample(mem, bytes, 0.5, NULL, q, NULL, NULL), RSP_EINVAL);
    /* too small a flat path for the cycle */
    const size_t small = rsp_flat_path_bytes(100, 100);
    unsigned char *s = aligned_alloc(8, (small + 7) & ~(size_t)7);
    CHECK_EQ_INT(rsp_flat_path_init(s, small, 100, 100, &err), 0);
    CHECK_EQ_INT(rsp_crawl_plan_flatten(plan, s, small, &err), RSP_ERANGE);
    CHECK_EQ_INT(rsp_flat_path_init(s, small - 8, 100, 100, &err), RSP_EINVAL);
    free(s);
    if (keep) {
        *keep = mem;
        *keep_bytes = bytes;
    } else {
        free(mem);
    }
    rsp_crawl_plan_destroy(plan);
}

static void zmp_case(void)
{
    test_gait_fixture_t fx;
    CHECK(test_gait_fixture_open(&fx) == 0);
    if (!fx.table)
        return;
    rsp_err_t err;
    rsp_zmp_plan_t *search = NULL, *p = NULL;
    CHECK_EQ_INT(rsp_zmp_plan_create(fx.model, fx.table, 12000, &search, &err), 0);
    CHECK_EQ_INT(rsp_zmp_plan_create(fx.model, fx.table, 12000, &p, &err), 0);
    rsp_zmp_gait_params_t P;
    rsp_zmp_gait_params_default(&P);
    P.legs.v_max = 1.62;
    rsp_zmp_optimal_params_t o;
    rsp_zmp_optimal_params_default(&o);
    o.max_evals = 12;
    rsp_zmp_optimal_result_t res;
    CHECK_EQ_INT(rsp_zmp_optimal_search(search, &P, &o, &res, &err), 0);
    CHECK_MSG(res.found, "%s", res.reason);
    rsp_zmp_optimal_apply(&res, &o, &P);
    rsp_zmp_gait_report_t r;
    CHECK_EQ_INT(rsp_zmp_plan_build(p, &P, &r, &err), 0);
    CHECK_MSG(r.feasible && r.within_limit && r.timed, "%s", r.reason);
    const size_t bytes = rsp_flat_path_bytes(12000 / 2 + 2, 8192);
    unsigned char *mem = aligned_alloc(8, (bytes + 7) & ~(size_t)7);
    CHECK_EQ_INT(rsp_flat_path_init(mem, bytes, 12000 / 2 + 2, 8192, &err), 0);
    CHECK_EQ_INT(rsp_zmp_plan_flatten(p, mem, bytes, &err), 0);
    CHECK_EQ_INT(rsp_flat_path_check(mem, bytes, &err), 0);
    const double T = rsp_zmp_plan_duration(p);
    CHECK(rsp_flat_path_duration(mem, bytes) == rsp_timed_path_duration(rsp_zmp_plan_path(p)));
    CHECK(isnan(rsp_flat_path_cycle_time(mem, bytes)));
    double worst = compare(p, zmp_orig, mem, bytes, 0.0, T, 7919);
    worst = fmax(worst, compare(p, zmp_orig, mem, bytes, T, T * (1 + 1e-11), 2)); /* the end, and past it */
    worst = fmax(worst, compare(p, zmp_orig, mem, bytes, -0.5, -1e-12, 2));
    printf("two-at-a-time: %.3f s, %d cycles, %.2f MB flat, largest difference %.3g\n", T, P.cycles, bytes / 1e6,
           worst);
    CHECK(worst <= 1e-12);
    /* the timed path itself, flattened: its own sampler's values */
    CHECK_EQ_INT(rsp_timed_path_flatten(rsp_zmp_plan_path(p), mem, bytes, &err), 0);
    double w = 0.0;
    for (int k = -10; k <= 1010; k++) {
        const double t = T * k / 1000.0;
        double qa[28], ba[4], qb[28], bb[4];
        const int ra = rsp_timed_path_sample(rsp_zmp_plan_path(p), t, ba, qa, NULL, NULL);
        const int rb = rsp_flat_path_sample(mem, bytes, t, bb, qb, NULL, NULL);
        CHECK(ra == 0 && rb == 0);
        for (int j = 0; j < 28; j++)
            w = fmax(w, fabs(qa[j] - qb[j]));
        for (int j = 0; j < 4; j++)
            w = fmax(w, fabs(ba[j] - bb[j]));
    }
    CHECK(w <= 1e-12);
    free(mem);
    rsp_zmp_plan_destroy(search);
    rsp_zmp_plan_destroy(p);
    test_gait_fixture_close(&fx);
}

int main(void)
{
    rsp_model_t *m = test_default_model();
    CHECK(m != NULL);
    if (!m)
        return rsp_test_finish("test_flat_path");
    unsigned char *keep = NULL;
    size_t keep_bytes = 0;
    crawl_case(m, 0, &keep, &keep_bytes);
    crawl_case(m, 1, NULL, NULL);
    if (keep) {
        bad_memory(keep, keep_bytes);
        free(keep);
    }
    zmp_case();
    rsp_model_destroy(m);
    return rsp_test_finish("test_flat_path");
}
