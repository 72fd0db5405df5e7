/* IK lookup tables (rsp_ik_table.h): build a small family table, byte
 * determinism (twice, and with 1 vs 2 threads), open/validate, lookups
 * reproduce the exact pose and stay in the family, limb mirroring, range
 * and model errors, the speed measure against rsp_ee_speed_limit, the fast
 * lookup path against the reference path and its family certificate against
 * rsp_ik_family, and the yaw law near the nominal stance. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "rsp/rsp_ik.h"
#include "rsp/rsp_ik_table.h"
#include "rsp/rsp_joint_speed.h"
#include "rsp/rsp_table_file.h"
#include "rsp_test.h"
#include "support/read_file.h"

static uint64_t rng = 0x9E3779B97F4A7C15ull;
static double urand(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

/* Small grid around the nominal stance: 7 x 7 x 5 x 48 = 11760 points. */
static void small_params(rsp_ik_build_params_t *bp, int family)
{
    rsp_ik_build_params_default(bp);
    bp->family = family;
    bp->x = (rsp_ik_axis_t){0.48, 0.04, 7, 0};
    bp->y = (rsp_ik_axis_t){-0.605, 0.035, 7, 0};
    bp->z = (rsp_ik_axis_t){-0.65, 0.025, 5, 0};
    bp->yaw = (rsp_ik_axis_t){-M_PI, 2.0 * M_PI / 48.0, 48, 1};
    bp->threads = 2;
}

static double pose_residual(const rsp_model_t *m, rsp_limb_t limb, const double q[7],
                            const rsp_foot_pose_t *p)
{
    rsp_limb_frames_t f;
    rsp_limb_fk(m, limb, q, &f);
    double R[9], r = 0.0;
    rsp_link6_rotation(p->yaw, p->pitch, p->roll, R);
    for (int k = 0; k < 3; k++)
        r = fmax(r, fabs(f.j7[k] - p->j7[k]));
    for (int k = 0; k < 9; k++)
        r = fmax(r, fabs(f.R[5][k] - R[k]));
    return r;
}

int main(void)
{
    rsp_model_params_t mp;
    rsp_model_params_default(&mp);
    rsp_model_t *m = NULL;
    rsp_err_t err;
    CHECK(rsp_model_create(&mp, &m, &err) == 0);

    /* The family of the nominal stance N1 (docs/model.md sec. 4). */
    rsp_config_t cfg;
    rsp_model_nominal_config(m, &cfg);
    const int fam = rsp_ik_family(m, RSP_LIMB_FR, cfg.q);
    CHECK(fam >= 1 && fam <= 8);

    char dir[] = "/tmp/rsp_test_ik_table_XXXXXX";
    CHECK(mkdtemp(dir) != NULL);
    char p1[128], p2[128], p3[128], p4[128];
    snprintf(p1, sizeof p1, "%s/a.rspt", dir);
    snprintf(p2, sizeof p2, "%s/b.rspt", dir);
    snprintf(p3, sizeof p3, "%s/c.rspt", dir);
    snprintf(p4, sizeof p4, "%s/other.rspt", dir);

    rsp_ik_build_params_t bp;
    small_params(&bp, fam);
    rsp_ik_build_stats_t st;
    CHECK_EQ_INT(rsp_ik_table_build(m, &bp, p1, &st, &err), 0);
    CHECK(st.points == 7u * 7 * 5 * 48);
    CHECK(st.valid > st.points / 10);
    printf("small table: %llu points, %llu valid, yaw law c0 %.4f rms %.4f (%d pts)\n",
           (unsigned long long)st.points, (unsigned long long)st.valid, st.law.c[0], st.law.rms,
           st.law.npts);
    CHECK_EQ_INT(rsp_ik_table_build(m, &bp, p2, NULL, &err), 0);
    bp.threads = 1;
    CHECK_EQ_INT(rsp_ik_table_build(m, &bp, p3, NULL, &err), 0);
    size_t n1, n2, n3;
    uint8_t *b1 = test_read_file(p1, &n1), *b2 = test_read_file(p2, &n2), *b3 = test_read_file(p3, &n3);
    CHECK(b1 && b2 && b3);
    CHECK(n1 == 2048 + st.points * RSP_IK_TABLE_RECORD_SIZE);
    CHECK(n1 == n2 && b1 && b2 && memcmp(b1, b2, n1) == 0);
    CHECK(n1 == n3 && b1 && b3 && memcmp(b1, b3, n1) == 0);

    /* Bad build parameters are refused. */
    rsp_ik_build_params_t bad = bp;
    bad.family = 9;
    CHECK_EQ_INT(rsp_ik_table_build(m, &bad, p4, NULL, &err), RSP_EINVAL);
    bad = bp;
    bad.x.step = -0.1;
    CHECK_EQ_INT(rsp_ik_table_build(m, &bad, p4, NULL, &err), RSP_EINVAL);

    rsp_ik_table_t *t = NULL;
    CHECK_EQ_INT(rsp_ik_table_open(m, p1, &t, &err), 0);
    if (!t)
        return rsp_test_finish("test_ik_table");
    CHECK_EQ_INT(rsp_ik_table_family(t), fam);
    CHECK(rsp_ik_table_valid_count(t) == st.valid);

    /* Stored speed measures equal rsp_ee_speed_limit. */
    const rsp_table_t *c = rsp_ik_table_container(t);
    int nspeed = 0;
    for (uint64_t i = 0; i < st.points && nspeed < 200; i += 37) {
        rsp_ik_record_t r;
        memcpy(&r, rsp_table_record(c, i), sizeof r);
        if (!(r.flags & RSP_IKT_REACHABLE))
            continue;
        double q[7] = {r.q[0], r.q[1], r.q[2], r.q[3], r.q[4], r.q[5], 0};
        const double dx[3] = {1, 0, 0}, dy[3] = {0, 1, 0}, dz[3] = {0, 0, 1};
        const double ex = rsp_ee_speed_limit(m, RSP_LIMB_FR, q, dx);
        const double em = fmin(ex, fmin(rsp_ee_speed_limit(m, RSP_LIMB_FR, q, dy),
                                        rsp_ee_speed_limit(m, RSP_LIMB_FR, q, dz)));
        CHECK_NEAR(r.v_x, ex, 1e-5 * fmax(1.0, ex));
        CHECK_NEAR(r.v_min, em, 1e-5 * fmax(1.0, em));
        nspeed++;
    }
    CHECK(nspeed > 20);

    /* Random poses inside the grid: successful lookups are exact and in the family. */
    const rsp_table_header_t *h = rsp_table_header(c);
    int ok = 0, tried = 0, worst_fam = 0;
    double worst = 0.0;
    for (int i = 0; i < 3000; i++) {
        rsp_foot_pose_t p = {{h->dims[0].min + urand() * 6 * h->dims[0].step,
                              h->dims[1].min + urand() * 6 * h->dims[1].step,
                              h->dims[2].min + urand() * 4 * h->dims[2].step},
                             -M_PI + 2 * M_PI * urand(), 0.0, 0.0};
        double q[7];
        tried++;
        const int rc = rsp_ik_table_lookup(t, RSP_LIMB_FR, &p, NAN, q, &err);
        CHECK(rc == 0 || rc == RSP_EUNREACHABLE);
        if (rc)
            continue;
        ok++;
        worst = fmax(worst, pose_residual(m, RSP_LIMB_FR, q, &p));
        if (rsp_ik_family(m, RSP_LIMB_FR, q) != fam)
            worst_fam++;
        CHECK(q[6] == 0.0);
        /* Every limb: the lookup of the mirrored pose is the mirrored FR answer. */
        for (int l = 1; l < RSP_NUM_LIMBS; l++) {
            rsp_foot_pose_t pl;
            rsp_mirror_pose((rsp_limb_t)l, &p, &pl);
            double ql[7], qm[7];
            CHECK_EQ_INT(rsp_ik_table_lookup(t, (rsp_limb_t)l, &pl, NAN, ql, &err), 0);
            rsp_mirror_joints((rsp_limb_t)l, q, qm);
            for (int j = 0; j < 7; j++)
                CHECK_NEAR(ql[j], qm[j], 1e-9);
            CHECK(pose_residual(m, (rsp_limb_t)l, ql, &pl) < 1e-9);
        }
    }
    printf("lookups: %d of %d random poses answered, worst residual %.3g, off-family %d\n", ok,
           tried, worst, worst_fam);
    CHECK(ok > tried / 10);
    CHECK(worst < 1e-9);
    CHECK_EQ_INT(worst_fam, 0);

    /* The fast path (default) against the reference path: the same answers
     * (to rounding) on random poses, never another family, and the family
     * certificate actually used. */
    {
        int both = 0, certified = 0;
        double dmax = 0.0;
        for (int i = 0; i < 3000; i++) {
            rsp_foot_pose_t p = {{h->dims[0].min + urand() * 6 * h->dims[0].step,
                                  h->dims[1].min + urand() * 6 * h->dims[1].step,
                                  h->dims[2].min + urand() * 4 * h->dims[2].step},
                                 -M_PI + 2 * M_PI * urand(), 0.0, 0.0};
            double qf[7], qr[7];
            rsp_ik_lookup_stats_t sf, sr;
            const int rf = rsp_ik_table_lookup_ex(t, RSP_LIMB_FR, &p, NAN, 0, qf, &sf, NULL);
            const int rr = rsp_ik_table_lookup_ex(t, RSP_LIMB_FR, &p, NAN, RSP_IK_LOOKUP_REFERENCE,
                                                  qr, &sr, NULL);
            CHECK_EQ_INT(rf, rr);
            if (rf || rr)
                continue;
            both++;
            certified += sf.family_check == RSP_IK_FAMILY_CERTIFIED;
            CHECK(sr.family_check != RSP_IK_FAMILY_CERTIFIED);
            for (int j = 0; j < 7; j++)
                dmax = fmax(dmax, fabs(remainder(qf[j] - qr[j], 2 * M_PI)));
            CHECK_EQ_INT(rsp_ik_family(m, RSP_LIMB_FR, qf), fam);
            CHECK(pose_residual(m, RSP_LIMB_FR, qf, &p) < 1e-9);
        }
        printf("fast vs reference lookup: %d poses, max |dq| %.3g, family certified %d\n", both,
               dmax, certified);
        CHECK(both > 300);
        CHECK(dmax < 1e-12);
        CHECK(certified > both * 9 / 10);
    }

    /* The family certificate equals rsp_ik_family wherever it answers, on
     * random joint vectors over the whole joint range. */
    {
        int answered = 0, wrong = 0;
        const int n = 20000;
        for (int i = 0; i < n; i++) {
            double q[7] = {0};
            for (int j = 0; j < 6; j++)
                q[j] = (j & 1) ? -2.6 + 5.2 * urand() : -M_PI + 2 * M_PI * urand();
            const int ff = rsp_ik_table_fast_family(t, q);
            if (!ff)
                continue;
            answered++;
            wrong += ff != rsp_ik_family(m, RSP_LIMB_FR, q);
        }
        printf("family certificate: %d of %d random joint vectors, %d wrong\n", answered, n, wrong);
        CHECK_EQ_INT(wrong, 0);
        CHECK(answered > n / 2);
    }

    /* foot_yaw sets q7 = yaw - foot_yaw. */
    {
        rsp_foot_pose_t p = {{0.60, -0.50, -0.60}, cfg.q[0] * 0 - 1.2, 0, 0};
        double q[7];
        if (rsp_ik_table_lookup(t, RSP_LIMB_FR, &p, NAN, q, NULL) == 0) {
            CHECK_EQ_INT(rsp_ik_table_lookup(t, RSP_LIMB_FR, &p, -1.0, q, &err), 0);
            CHECK_NEAR(q[6], -0.2, 1e-12);
        }
    }

    /* Outside the grid: RSP_ERANGE with a message. */
    {
        rsp_foot_pose_t p = {{1.5, -0.50, -0.60}, -M_PI / 2, 0, 0};
        double q[7];
        rsp_err_clear(&err);
        CHECK_EQ_INT(rsp_ik_table_lookup(t, RSP_LIMB_FR, &p, NAN, q, &err), RSP_ERANGE);
        CHECK(strstr(err.message, "x") != NULL);
        p.j7[0] = 0.6;
        p.roll = 0.3;
        CHECK_EQ_INT(rsp_ik_table_lookup(t, RSP_LIMB_FR, &p, NAN, q, &err), RSP_ERANGE);
        p.roll = 0.0;
        p.pitch = 0.3; /* no pitch dimension */
        CHECK_EQ_INT(rsp_ik_table_lookup(t, RSP_LIMB_FR, &p, NAN, q, &err), RSP_ERANGE);
    }

    /* Yaw law: measured value at the nominal stance, mirrored for every limb. */
    const rsp_yaw_law_t *law = rsp_ik_table_yaw_law(t);
    CHECK(law->valid);
    const double psi = rsp_yaw_law_eval(law, 0.60, -0.50, -0.60);
    printf("yaw law at the nominal stance: %.4f rad (-pi/2 = %.4f), c = %.4f %.4f %.4f %.4f, "
           "rms %.4f\n", psi, -M_PI / 2, law->c[0], law->c[1], law->c[2], law->c[3], law->rms);
    /* Measured: the speed-optimal stance yaw is about -1.99 rad (-114 deg),
     * 0.42 rad from the nominal -pi/2 (the speed plateau spans -150..-95 deg);
     * so the honest tolerance is 0.6 rad. */
    CHECK_NEAR(psi, -M_PI / 2, 0.6);
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        const double sx = (l >= 2) ? -1 : 1, sy = (l & 1) ? -1 : 1;
        const double j7[3] = {0.60 * sx, -0.50 * sy, -0.60};
        const double pl = rsp_yaw_law_eval_limb(law, (rsp_limb_t)l, j7);
        CHECK_NEAR(remainder(pl - rsp_mirror_yaw((rsp_limb_t)l, psi), 2 * M_PI), 0.0, 1e-12);
    }
    rsp_ik_table_close(t);

    /* A table for another model is refused with RSP_EMODEL. */
    {
        rsp_model_params_t mp2 = mp;
        mp2.foot_length = 0.16;
        rsp_model_t *m2 = NULL;
        CHECK(rsp_model_create(&mp2, &m2, &err) == 0);
        rsp_ik_table_t *t2 = NULL;
        rsp_err_clear(&err);
        CHECK_EQ_INT(rsp_ik_table_open(m2, p1, &t2, &err), RSP_EMODEL);
        CHECK(t2 == NULL);
        CHECK(strstr(err.message, p1) != NULL);
        rsp_model_destroy(m2);
    }
    /* A table whose header params disagree with its flags is refused. */
    {
        rsp_table_t *ct = NULL;
        uint8_t hash[32];
        rsp_model_hash(m, hash);
        CHECK(rsp_table_open(p1, RSP_TABLE_KIND_IK, hash, &ct, &err) == 0);
        rsp_table_header_t hh = *rsp_table_header(ct);
        for (uint32_t i = 0; i < hh.nparams; i++)
            if (!strcmp(hh.param_names[i], "n_valid"))
                hh.params[i] += 1;
        CHECK(rsp_table_write(p4, &hh, rsp_table_payload(ct), hh.payload_size, &err) == 0);
        rsp_table_close(ct);
        rsp_ik_table_t *t2 = NULL;
        CHECK_EQ_INT(rsp_ik_table_open(m, p4, &t2, &err), RSP_EFORMAT);
        CHECK(strstr(err.message, "n_valid") != NULL || strstr(err.message, "valid") != NULL);
    }
    /* A valid record whose joint lies outside its limits is refused (the
     * lookup would seed Newton with it; found by fuzz_ik_table). */
    {
        rsp_table_t *ct = NULL;
        uint8_t hash[32];
        rsp_model_hash(m, hash);
        CHECK(rsp_table_open(p1, RSP_TABLE_KIND_IK, hash, &ct, &err) == 0);
        const rsp_table_header_t hh = *rsp_table_header(ct);
        uint8_t *pay = malloc(hh.payload_size);
        CHECK(pay != NULL);
        memcpy(pay, rsp_table_payload(ct), hh.payload_size);
        rsp_table_close(ct);
        int done = 0;
        for (uint64_t i = 0; i < hh.record_count && !done; i++) {
            rsp_ik_record_t r;
            memcpy(&r, pay + i * RSP_IK_TABLE_RECORD_SIZE, sizeof r);
            if ((r.flags & RSP_IKT_VALID) == RSP_IKT_VALID) {
                r.q[2] = 1e30f;
                memcpy(pay + i * RSP_IK_TABLE_RECORD_SIZE, &r, sizeof r);
                done = 1;
            }
        }
        CHECK(done);
        CHECK(rsp_table_write(p4, &hh, pay, hh.payload_size, &err) == 0);
        free(pay);
        rsp_ik_table_t *t2 = NULL;
        CHECK_EQ_INT(rsp_ik_table_open(m, p4, &t2, &err), RSP_EFORMAT);
        CHECK(strstr(err.message, "outside its limits") != NULL);
        CHECK(t2 == NULL);
    }

    free(b1);
    free(b2);
    free(b3);
    unlink(p1);
    unlink(p2);
    unlink(p3);
    unlink(p4);
    rmdir(dir);
    rsp_model_destroy(m);
    return rsp_test_finish("test_ik_table");
}
