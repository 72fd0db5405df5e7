/* Capsule self-collision: exact segment-segment and segment-box distances
 * against brute-force dense sampling, capsule layout, the nominal stance,
 * a limb folded into the chassis, pruning consistency and mirror symmetry. */
#include "rsp/rsp_collision.h"
#include "rsp_test.h"
#include "support/default_model.h"

#include <string.h>

static double urand(unsigned *s)
{
    *s = *s * 1664525u + 1013904223u;
    return (double)(*s >> 8) / 16777216.0;
}

static void rand_pt(unsigned *s, double p[3], double scale)
{
    for (int i = 0; i < 3; i++)
        p[i] = (2.0 * urand(s) - 1.0) * scale;
}

static double dist3(const double a[3], const double b[3])
{
    double s = 0;
    for (int i = 0; i < 3; i++)
        s += (a[i] - b[i]) * (a[i] - b[i]);
    return sqrt(s);
}

/* Reference point-segment distance, written independently of the library. */
static double ref_point_segment(const double x[3], const double a[3], const double b[3])
{
    double d[3], r[3], dd = 0, rd = 0;
    for (int i = 0; i < 3; i++) {
        d[i] = b[i] - a[i];
        r[i] = x[i] - a[i];
        dd += d[i] * d[i];
        rd += r[i] * d[i];
    }
    double t = dd > 0 ? rd / dd : 0;
    t = t < 0 ? 0 : (t > 1 ? 1 : t);
    double c[3];
    for (int i = 0; i < 3; i++)
        c[i] = a[i] + t * d[i];
    return dist3(x, c);
}

static double ref_point_box(const double x[3], const double c[3], const double h[3])
{
    double s = 0;
    for (int i = 0; i < 3; i++) {
        double e = fabs(x[i] - c[i]) - h[i];
        if (e > 0)
            s += e * e;
    }
    return sqrt(s);
}

enum { NSAMP = 20000 };

/* Dense sampling of the first segment, exact distance of each sample to the
 * second: the sampled min overestimates the true one by at most |p1-p0|/2N. */
static void check_seg_seg(const double p0[3], const double p1[3], const double q0[3],
                          const double q1[3])
{
    double brute = INFINITY;
    for (int i = 0; i <= NSAMP; i++) {
        double t = (double)i / NSAMP, x[3];
        for (int k = 0; k < 3; k++)
            x[k] = p0[k] + t * (p1[k] - p0[k]);
        double d = ref_point_segment(x, q0, q1);
        brute = d < brute ? d : brute;
    }
    const double d = rsp_segment_segment_distance(p0, p1, q0, q1);
    const double tol = 0.5 * dist3(p0, p1) / NSAMP + 1e-12;
    CHECK_MSG(d <= brute + 1e-12 && brute - d <= tol, "seg-seg %.15g vs brute %.15g", d, brute);
    CHECK_NEAR(rsp_segment_segment_distance(q1, q0, p0, p1), d, 1e-12);
}

static void check_seg_box(const double p0[3], const double p1[3], const double c[3],
                          const double h[3])
{
    double brute = INFINITY;
    for (int i = 0; i <= NSAMP; i++) {
        double t = (double)i / NSAMP, x[3];
        for (int k = 0; k < 3; k++)
            x[k] = p0[k] + t * (p1[k] - p0[k]);
        double d = ref_point_box(x, c, h);
        brute = d < brute ? d : brute;
    }
    const double d = rsp_segment_box_distance(p0, p1, c, h);
    const double tol = 0.5 * dist3(p0, p1) / NSAMP + 1e-12;
    CHECK_MSG(d <= brute + 1e-12 && brute - d <= tol, "seg-box %.15g vs brute %.15g", d, brute);
    CHECK_NEAR(rsp_segment_box_distance(p1, p0, c, h), d, 1e-12);
}

static void test_segment_segment(void)
{
    /* Known values. */
    {
        const double a0[3] = {0, 0, 0}, a1[3] = {1, 0, 0};
        const double b0[3] = {0.5, -1, 1}, b1[3] = {0.5, 1, 1};
        CHECK_NEAR(rsp_segment_segment_distance(a0, a1, b0, b1), 1.0, 1e-15);
        const double c0[3] = {2, 0, 1}, c1[3] = {3, 0, 1}; /* collinear-offset, parallel */
        CHECK_NEAR(rsp_segment_segment_distance(a0, a1, c0, c1), sqrt(2.0), 1e-15);
        const double e0[3] = {0.2, 0.3, 0}, e1[3] = {0.7, 0.3, 0}; /* parallel overlap */
        CHECK_NEAR(rsp_segment_segment_distance(a0, a1, e0, e1), 0.3, 1e-15);
        CHECK_NEAR(rsp_segment_segment_distance(a0, a0, a1, a1), 1.0, 1e-15); /* two points */
    }
    unsigned s = 42u;
    for (int trial = 0; trial < 400; trial++) {
        double p0[3], p1[3], q0[3], q1[3], off[3];
        rand_pt(&s, p0, 1.0);
        rand_pt(&s, p1, 1.0);
        rand_pt(&s, q0, 1.0);
        rand_pt(&s, q1, 1.0);
        const int kind = trial % 8;
        if (kind == 1 || kind == 2) { /* parallel / antiparallel, random offset and length */
            rand_pt(&s, off, 0.5);
            const double k = (kind == 1 ? 1.0 : -1.0) * (0.2 + 2.0 * urand(&s));
            for (int i = 0; i < 3; i++) {
                q0[i] = p0[i] + off[i];
                q1[i] = q0[i] + k * (p1[i] - p0[i]);
            }
        } else if (kind == 3) { /* collinear, possibly overlapping */
            const double t0 = 3.0 * urand(&s) - 1.0, t1 = 3.0 * urand(&s) - 1.0;
            for (int i = 0; i < 3; i++) {
                q0[i] = p0[i] + t0 * (p1[i] - p0[i]);
                q1[i] = p0[i] + t1 * (p1[i] - p0[i]);
            }
        } else if (kind == 4) { /* degenerate first, second or both */
            memcpy(p1, p0, sizeof p1);
            if (trial % 16 == 4)
                memcpy(q1, q0, sizeof q1);
        } else if (kind == 5) {
            memcpy(q1, q0, sizeof q1);
        } else if (kind == 6) { /* intersecting: both through a common point */
            const double t = urand(&s), u = urand(&s);
            double x[3];
            for (int i = 0; i < 3; i++)
                x[i] = p0[i] + t * (p1[i] - p0[i]);
            for (int i = 0; i < 3; i++)
                q0[i] = x[i] - u * (q1[i] - x[i]) / (1.0 - u + 1e-3);
            CHECK_NEAR(rsp_segment_segment_distance(p0, p1, q0, q1), 0.0, 1e-12);
        } else if (kind == 7) { /* nearly parallel */
            rand_pt(&s, off, 0.3);
            double n[3];
            rand_pt(&s, n, 1e-7);
            for (int i = 0; i < 3; i++) {
                q0[i] = p0[i] + off[i];
                q1[i] = q0[i] + 0.8 * (p1[i] - p0[i]) + n[i];
            }
        }
        check_seg_seg(p0, p1, q0, q1);
    }
}

static void test_segment_box(void)
{
    const double c0[3] = {0, 0, 0}, h0[3] = {1, 1, 1};
    {
        const double a[3] = {2, 0, 0}, b[3] = {2, 1, 0};
        CHECK_NEAR(rsp_segment_box_distance(a, b, c0, h0), 1.0, 1e-15);
        const double e[3] = {2, 2, 2}, f[3] = {3, 3, 3}; /* nearest the corner */
        CHECK_NEAR(rsp_segment_box_distance(e, f, c0, h0), sqrt(3.0), 1e-15);
        const double g[3] = {-5, 0.3, 0.2}, k[3] = {5, -0.1, 0.4}; /* through the box */
        CHECK_NEAR(rsp_segment_box_distance(g, k, c0, h0), 0.0, 0.0);
        /* Skew line past an edge: x + y = 3 at z = 0 passes the edge (1,1)
         * at distance 1/sqrt(2). */
        const double m0[3] = {3, 0, 0}, m1[3] = {0, 3, 0};
        CHECK_NEAR(rsp_segment_box_distance(m0, m1, c0, h0), 1.0 / sqrt(2.0), 1e-15);
    }
    unsigned s = 7u;
    for (int trial = 0; trial < 400; trial++) {
        double p0[3], p1[3], c[3], h[3];
        rand_pt(&s, c, 0.5);
        for (int i = 0; i < 3; i++)
            h[i] = 0.05 + 0.6 * urand(&s);
        rand_pt(&s, p0, 1.5);
        rand_pt(&s, p1, 1.5);
        const int kind = trial % 7;
        if (kind == 1) { /* through the box: a line through a point inside */
            double x[3], dir[3];
            for (int i = 0; i < 3; i++)
                x[i] = c[i] + (2.0 * urand(&s) - 1.0) * h[i];
            rand_pt(&s, dir, 2.0);
            for (int i = 0; i < 3; i++) {
                p0[i] = x[i] - dir[i];
                p1[i] = x[i] + 0.7 * dir[i];
            }
            CHECK_NEAR(rsp_segment_box_distance(p0, p1, c, h), 0.0, 0.0);
        } else if (kind == 2) { /* entirely inside */
            for (int i = 0; i < 3; i++) {
                p0[i] = c[i] + (2.0 * urand(&s) - 1.0) * h[i];
                p1[i] = c[i] + (2.0 * urand(&s) - 1.0) * h[i];
            }
            CHECK_NEAR(rsp_segment_box_distance(p0, p1, c, h), 0.0, 0.0);
        } else if (kind == 3) { /* axis-parallel in one or two coordinates */
            p1[0] = p0[0];
            if (trial % 14 == 3)
                p1[2] = p0[2];
        } else if (kind == 4) { /* degenerate point */
            memcpy(p1, p0, sizeof p1);
            CHECK_NEAR(rsp_segment_box_distance(p0, p1, c, h), ref_point_box(p0, c, h), 1e-15);
        } else if (kind == 5) { /* in a face plane */
            p0[1] = p1[1] = c[1] + h[1];
        }
        check_seg_box(p0, p1, c, h);
    }
}

static void capsules_at(const rsp_model_t *m, rsp_limb_t limb, const double q[7],
                        rsp_limb_capsules_t *c, rsp_limb_frames_t *f)
{
    rsp_limb_fk(m, limb, q, f);
    rsp_limb_capsules(m, f, c);
}

int main(void)
{
    test_segment_segment();
    test_segment_box();

    rsp_model_t *m = test_default_model();
    CHECK(m != NULL);
    if (!m)
        return rsp_test_finish("test_collision");

    /* Capsule layout: a connected chain S -> C2 -> E -> C4 -> W -> C6 -> J7
     * -> F, L legs of |a_y| and a_x (b for link 6) meeting at right angles. */
    unsigned s = 99u;
    for (int trial = 0; trial < 50; trial++) {
        double q[7];
        for (int j = 0; j < 7; j++)
            q[j] = (2.0 * urand(&s) - 1.0) * 2.6;
        rsp_limb_capsules_t c;
        rsp_limb_frames_t f;
        capsules_at(m, (rsp_limb_t)(trial % 4), q, &c, &f);
        CHECK_NEAR(dist3(c.a[0], f.shoulder), 0.0, 0.0);
        CHECK_NEAR(dist3(c.b[1], f.elbow), 0.0, 1e-15);
        CHECK_NEAR(dist3(c.b[3], f.wrist), 0.0, 1e-15);
        CHECK_NEAR(dist3(c.b[5], f.j7), 0.0, 1e-15);
        CHECK_NEAR(dist3(c.b[6], f.sole), 0.0, 1e-15);
        for (int i = 0; i < 6; i++)
            CHECK_NEAR(dist3(c.b[i], c.a[i + 1]), 0.0, 0.0);
        const double legs[7] = {0.117, 0.2865, 0.117, 0.2865, 0.117, 0.1925, 0.15};
        for (int i = 0; i < 7; i++)
            CHECK_NEAR(dist3(c.a[i], c.b[i]), legs[i], 1e-12);
        for (int l = 0; l < 3; l++) {
            double u = 0;
            for (int k = 0; k < 3; k++)
                u += (c.b[2 * l][k] - c.a[2 * l][k]) * (c.b[2 * l + 1][k] - c.a[2 * l + 1][k]);
            CHECK_NEAR(u, 0.0, 1e-12);
        }
        CHECK_NEAR(c.radius[0], 0.055, 0.0);
        CHECK_NEAR(c.radius[6], rsp_model_get_params(m)->foot_radius, 0.0);
    }

    /* Nominal stance N1: collision-free, limbs apart. The shoulder tube's
     * body clearance is set by the mount: S is 0.094 m outside the main box
     * in y and 0.0895 m below it, so 0.1299 - 0.055 = 0.0749 m. */
    rsp_config_t cfg;
    rsp_model_nominal_config(m, &cfg);
    rsp_collision_report_t rep;
    CHECK_EQ_INT(rsp_config_collision_report(m, cfg.q, &rep), 0);
    CHECK(rep.min_limb_body > 0.05);
    CHECK(rep.min_intra_limb > 0.0);
    CHECK(rep.min_limb_limb > 0.0);
    CHECK(rep.limb_a >= 0 && rep.limb_a < rep.limb_b && rep.limb_b < 4);
    for (int l = 0; l < 4; l++)
        CHECK_EQ_INT(rsp_limb_collision_free(m, (rsp_limb_t)l, &cfg.q[7 * l], 0.0), 1);
    {
        rsp_limb_capsules_t c;
        rsp_limb_frames_t f;
        capsules_at(m, RSP_LIMB_FR, cfg.q, &c, &f);
        const double db = rsp_limb_body_distance(m, &c);
        CHECK_NEAR(db, hypot(0.2094 - 0.115, 0.20853 - 0.119) - 0.055, 1e-9);
        /* The margin is strict and applied exactly. */
        CHECK_EQ_INT(rsp_limb_collision_free(m, RSP_LIMB_FR, cfg.q, db - 1e-9), 1);
        CHECK_EQ_INT(rsp_limb_collision_free(m, RSP_LIMB_FR, cfg.q, db + 1e-9), 0);
        /* Mirror pairs across x and y are equally far apart at N1. */
        rsp_limb_capsules_t cl[4];
        for (int l = 0; l < 4; l++)
            capsules_at(m, (rsp_limb_t)l, &cfg.q[7 * l], &cl[l], &f);
        CHECK_NEAR(rsp_limb_limb_distance(&cl[0], &cl[1]), rsp_limb_limb_distance(&cl[2], &cl[3]), 1e-9);
        CHECK_NEAR(rsp_limb_limb_distance(&cl[0], &cl[2]), rsp_limb_limb_distance(&cl[1], &cl[3]), 1e-9);
        CHECK_NEAR(rsp_limb_limb_distance(&cl[0], &cl[1]), rsp_limb_limb_distance(&cl[1], &cl[0]), 1e-15);
    }

    /* Folded into the chassis: q1 = -1.5 swings the shoulder pitch plane
     * inward and q2 = 2.2 raises the upper arm, putting the elbow at about
     * (0.36, 0.04, -0.04), inside the main box. */
    {
        const double qf[7] = {-1.5, 2.2, 0, 0, 0, 0, 0};
        rsp_limb_capsules_t c;
        rsp_limb_frames_t f;
        capsules_at(m, RSP_LIMB_FR, qf, &c, &f);
        CHECK(fabs(f.elbow[0]) < 0.465 && fabs(f.elbow[1]) < 0.115 && fabs(f.elbow[2]) < 0.119);
        CHECK(rsp_limb_body_distance(m, &c) < 0.0);
        CHECK_EQ_INT(rsp_limb_collision_free(m, RSP_LIMB_FR, qf, 0.0), 0);
        double q28[28];
        memcpy(q28, cfg.q, sizeof q28);
        memcpy(q28, qf, sizeof qf);
        CHECK_EQ_INT(rsp_config_collision_report(m, q28, &rep), 0);
        CHECK(rep.min_limb_body < 0.0);
        /* Mirrored into every limb it collides too. */
        for (int l = 1; l < 4; l++) {
            double ql[7];
            rsp_mirror_joints((rsp_limb_t)l, qf, ql);
            CHECK_EQ_INT(rsp_limb_collision_free(m, (rsp_limb_t)l, ql, 0.0), 0);
        }
    }
    /* A limb folded on itself (found by random search): elbow and wrist
     * folded so the foot (s6) crosses the upper arm (s1), clear of the body. */
    {
        const double qs[7] = {0, -0.73, 0, 1.67, -0.87, 2.40, 0};
        rsp_limb_capsules_t c;
        rsp_limb_frames_t f;
        capsules_at(m, RSP_LIMB_FR, qs, &c, &f);
        const double ds = rsp_limb_self_distance(&c);
        CHECK_MSG(ds < -0.05, "folded self distance %g", ds);
        CHECK(rsp_limb_body_distance(m, &c) > 0.0);
        CHECK(rsp_segment_segment_distance(c.a[1], c.b[1], c.a[6], c.b[6]) < 0.11 - 0.05);
        CHECK_EQ_INT(rsp_limb_collision_free(m, RSP_LIMB_FR, qs, 0.0), 0);
    }
    /* Non-finite input. */
    {
        double qn[7] = {0, NAN, 0, 0, 0, 0, 0};
        CHECK_EQ_INT(rsp_limb_collision_free(m, RSP_LIMB_FR, qn, 0.0), 0);
        double q28[28] = {0};
        q28[9] = INFINITY;
        CHECK(rsp_config_collision_report(m, q28, &rep) < 0);
    }

    /* Random configurations: the pruned yes/no test agrees with the exact
     * distances, and mirrored limbs have equal distances (the boxes are
     * symmetric about the x-z and y-z planes and mirroring is an isometry). */
    int n_free = 0, n_coll = 0;
    for (int trial = 0; trial < 20000; trial++) {
        double q[7];
        for (int j = 0; j < 7; j++)
            q[j] = (2.0 * urand(&s) - 1.0) * 2.6;
        rsp_limb_capsules_t c;
        rsp_limb_frames_t f;
        capsules_at(m, RSP_LIMB_FR, q, &c, &f);
        const double db = rsp_limb_body_distance(m, &c), ds = rsp_limb_self_distance(&c);
        const double margin = (trial % 3) * 0.02;
        const int want = db > margin && ds > margin;
        CHECK_EQ_INT(rsp_limb_collision_free(m, RSP_LIMB_FR, q, margin), want);
        n_free += want;
        n_coll += !want;
        if (trial % 20 == 0) {
            for (int l = 1; l < 4; l++) {
                double ql[7];
                rsp_limb_capsules_t cm;
                rsp_mirror_joints((rsp_limb_t)l, q, ql);
                capsules_at(m, (rsp_limb_t)l, ql, &cm, &f);
                CHECK_NEAR(rsp_limb_body_distance(m, &cm), db, 1e-9);
                CHECK_NEAR(rsp_limb_self_distance(&cm), ds, 1e-9);
            }
        }
    }
    CHECK(n_free > 1000 && n_coll > 1000); /* both outcomes exercised */

    /* The clearance tracker over smooth motions from the nominal stance to
     * random configurations (some colliding): at every sample its verdict
     * is the exhaustive report's, its least clearance is the exhaustive
     * least, and it leaves items uncomputed. */
    {
        static rsp_clearance_tracker_t tr;
        long computed = 0, items = 0;
        int n_bad = 0;
        for (int motion = 0; motion < 40; motion++) {
            double q0[28], q1[28];
            memcpy(q0, cfg.q, sizeof q0);
            for (int j = 0; j < 28; j++)
                q1[j] = q0[j] + (2.0 * urand(&s) - 1.0) * 0.8;
            const double need = 0.01 + 0.02 * (motion % 3);
            rsp_clearance_tracker_reset(&tr);
            double least = INFINITY;
            for (int k = 0; k <= 400; k++) {
                double q[28];
                for (int j = 0; j < 28; j++)
                    q[j] = q0[j] + (q1[j] - q0[j]) * k / 400.0;
                rsp_collision_report_t ex, got;
                CHECK_EQ_INT(rsp_config_collision_report(m, q, &ex), 0);
                CHECK_EQ_INT(rsp_clearance_track(m, &tr, q, need, &got), 0);
                const double e = rsp_collision_report_min(&ex), g = rsp_collision_report_min(&got);
                least = fmin(least, e);
                CHECK_MSG((e > need) == (g > need), "motion %d sample %d: %.6f against %.6f", motion, k, g, e);
                if (!(e > need)) {
                    CHECK_NEAR(g, e, 1e-15);
                    n_bad++;
                }
                computed += isfinite(got.min_limb_limb) + isfinite(got.min_limb_body);
                items += 2;
            }
            CHECK_NEAR(tr.least, least, 1e-15);
        }
        printf("clearance tracker: %.1f %% of the items computed, %d failing samples seen\n",
               100.0 * computed / items, n_bad);
        CHECK(n_bad > 0 && computed < 3 * items / 4);
        CHECK_EQ_INT(rsp_clearance_track(m, &tr, NULL, 0.01, NULL), RSP_EINVAL);
    }

    rsp_model_destroy(m);
    return rsp_test_finish("test_collision");
}
