/* Model: point masses reproduce each body's mass, COM and full inertia;
 * whole-body COM from point masses; totals; nominal COM height against the
 * docs/model.md; model hash (stability, sensitivity, pinned value); products of
 * inertia sign switch; link 6 merge; parameter validation. */
#include "rsp/rsp_kinematics.h"
#include "rsp/rsp_model.h"
#include "rsp_test.h"

#include <string.h>

/* Pinned hash of the default model. Changing any default parameter (or the
 * hash serialisation) must change this constant deliberately: table files
 * record the hash, so a silent change would invalidate them unnoticed. */
static const char PINNED_HASH[] = "f1ad7a574b3137d2793ee9e02d4c92ce6e66c1cf879554360b9552aabbb4cf86";

static double urand(unsigned *s)
{
    *s = *s * 1664525u + 1013904223u;
    return (double)(*s >> 8) / 16777216.0;
}

static rsp_model_t *make(const rsp_model_params_t *p)
{
    rsp_model_t *m = NULL;
    rsp_err_t err;
    int rc = rsp_model_create(p, &m, &err);
    CHECK_MSG(rc == 0, "create failed: %s", err.message);
    return m;
}

/* Random rotation from a random unit quaternion. */
static void random_rotation(unsigned *s, double R[9])
{
    double q[4], n = 0;
    do {
        n = 0;
        for (int i = 0; i < 4; i++) {
            q[i] = 2.0 * urand(s) - 1.0;
            n += q[i] * q[i];
        }
    } while (n < 1e-3 || n > 1.0);
    n = sqrt(n);
    const double w = q[0] / n, x = q[1] / n, y = q[2] / n, z = q[3] / n;
    const double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                         2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                         2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)};
    memcpy(R, r, sizeof r);
}

static void test_point_masses(const rsp_model_t *m)
{
    for (int b = 0; b < RSP_NUM_BODIES; b++) {
        rsp_body_inertia_t bi;
        CHECK_EQ_INT(rsp_model_body_inertia(m, b, &bi), 0);
        double pm[6], pp[6][3];
        CHECK_EQ_INT(rsp_model_point_masses(m, b, pm, pp), 0);
        double M = 0, c[3] = {0, 0, 0};
        for (int i = 0; i < 6; i++) {
            CHECK(pm[i] > 0.0);
            M += pm[i];
            for (int k = 0; k < 3; k++)
                c[k] += pm[i] * pp[i][k];
        }
        CHECK_NEAR(M, bi.mass, 1e-12);
        for (int k = 0; k < 3; k++) {
            c[k] /= M;
            CHECK_NEAR(c[k], bi.com[k], 1e-12);
        }
        /* I = sum m_i ((r.r) E - r r^T), r relative to the body COM. */
        double I[9] = {0};
        for (int i = 0; i < 6; i++) {
            double r[3], rr = 0;
            for (int k = 0; k < 3; k++) {
                r[k] = pp[i][k] - bi.com[k];
                rr += r[k] * r[k];
            }
            for (int u = 0; u < 3; u++)
                for (int v = 0; v < 3; v++)
                    I[3 * u + v] += pm[i] * ((u == v ? rr : 0.0) - r[u] * r[v]);
        }
        for (int k = 0; k < 9; k++)
            CHECK_MSG(fabs(I[k] - bi.inertia[k]) <= 1e-12, "body %s I[%d] = %.17g, want %.17g",
                      rsp_model_body_name(m, b), k, I[k], bi.inertia[k]);
    }
    CHECK_EQ_INT(rsp_model_point_masses(m, RSP_NUM_BODIES, NULL, NULL), RSP_EINVAL);
    CHECK_EQ_INT(rsp_model_point_masses(m, -1, NULL, NULL), RSP_EINVAL);
}

static void test_com(const rsp_model_t *m)
{
    rsp_data_t *d = NULL;
    rsp_err_t err;
    CHECK_EQ_INT(rsp_data_create(m, &d, &err), 0);
    if (!d)
        return;
    unsigned s = 2024u;
    static double pos[RSP_NUM_POINT_MASSES][3];
    double mass[RSP_NUM_POINT_MASSES];
    for (int trial = 0; trial < 100; trial++) {
        rsp_config_t c;
        random_rotation(&s, c.base_R);
        for (int i = 0; i < 3; i++)
            c.base_pos[i] = (2.0 * urand(&s) - 1.0) * 2.0;
        for (int j = 0; j < RSP_NUM_JOINTS; j++)
            c.q[j] = (2.0 * urand(&s) - 1.0) * M_PI;
        double com[3];
        CHECK_EQ_INT(rsp_model_com(m, d, &c, com), 0);
        CHECK_EQ_INT(rsp_model_point_mass_positions(m, d, &c, pos, mass), 0);
        double M = 0, pc[3] = {0, 0, 0};
        for (int i = 0; i < RSP_NUM_POINT_MASSES; i++) {
            M += mass[i];
            for (int k = 0; k < 3; k++)
                pc[k] += mass[i] * pos[i][k];
        }
        CHECK_NEAR(M, rsp_model_total_mass(m), 1e-12);
        for (int k = 0; k < 3; k++)
            CHECK_NEAR(pc[k] / M, com[k], 1e-12);
    }

    /* Nominal stance COM height. docs/model.md sec. 4 gives 0.547 m for
     * Chrono with wheels (COM (0.015, 0.004, -0.203) in B, soles at
     * z = -0.75). Its 124.02 kg includes the 2.77 kg sled, which we leave out
     * (121.25 kg); but the sled's listed COM z (-0.21 in B) is within 7 mm of
     * the robot's, so removing it moves the COM height by under 0.2 mm. The
     * sled's 0.147 m lateral COM artefact is what makes the doc's COM y
     * 0.004; ours is smaller. The 0.01 m tolerance only covers the doc's
     * rounding of N1's joint angles and printed digits. */
    rsp_config_t c;
    rsp_model_nominal_config(m, &c);
    double com[3];
    CHECK_EQ_INT(rsp_model_com(m, d, &c, com), 0);
    rsp_limb_frames_t f;
    rsp_limb_fk(m, RSP_LIMB_FR, c.q, &f);
    const double height = com[2] - f.sole[2];
    printf("nominal COM in B (%.6f, %.6f, %.6f), sole z %.6f, height %.6f m\n", com[0], com[1],
           com[2], f.sole[2], height);
    CHECK_NEAR(height, 0.547, 0.01);
    CHECK_NEAR(com[0], 0.015, 0.005);
    CHECK_NEAR(com[2], -0.203, 0.005);
    /* The four soles are level at N1 (the ground plane is well defined). */
    for (int l = 1; l < 4; l++) {
        rsp_limb_frames_t fl;
        rsp_limb_fk(m, (rsp_limb_t)l, &c.q[7 * l], &fl);
        CHECK_NEAR(fl.sole[2], f.sole[2], 1e-12);
    }
    rsp_data_destroy(d);
}

static void hash_hex_of(const rsp_model_params_t *p, char hex[65])
{
    rsp_model_t *m = make(p);
    if (m) {
        rsp_model_hash_hex(m, hex);
        rsp_model_destroy(m);
    } else {
        hex[0] = 0;
    }
}

static void test_hash(void)
{
    rsp_model_params_t p;
    rsp_model_params_default(&p);
    char h0[65], h1[65];
    hash_hex_of(&p, h0);
    hash_hex_of(&p, h1);
    CHECK(strcmp(h0, h1) == 0);
    CHECK_MSG(strcmp(h0, PINNED_HASH) == 0, "default model hash %s, pinned %s", h0, PINNED_HASH);

    /* Each single change must change the hash. */
    for (int change = 0; change < 8; change++) {
        rsp_model_params_t q = p;
        switch (change) {
        case 0: q.link_a[0] += 1e-9; break;
        case 1: q.link_b[1] = -0.118; break;
        case 2: q.roll_link.mass *= 1.0 + 1e-12; break;
        case 3: q.q_max[3] = 2.5; break;
        case 4: q.products_are_integrals = 0; break;
        case 5: q.v_max = 1.1; break;
        case 6: q.foot_length = 0.146; break;
        case 7: q.wheel.products[2] = 1e-9; break;
        }
        char hc[65];
        hash_hex_of(&q, hc);
        CHECK_MSG(hc[0] && strcmp(hc, h0) != 0, "change %d left the hash unchanged", change);
    }
    /* The raw digest and the hex agree. */
    rsp_model_t *m = make(&p);
    if (m) {
        uint8_t raw[32];
        rsp_model_hash(m, raw);
        char hx[65];
        for (int i = 0; i < 32; i++)
            snprintf(hx + 2 * i, 3, "%02x", raw[i]);
        CHECK(strcmp(hx, h0) == 0);
        rsp_model_destroy(m);
    }
}

static void test_conventions(void)
{
    rsp_model_params_t p;
    rsp_model_params_default(&p);
    CHECK_EQ_INT(p.products_are_integrals, 1);
    rsp_model_t *m = make(&p);
    p.products_are_integrals = 0;
    rsp_model_t *m0 = make(&p);
    if (!m || !m0)
        return;
    rsp_body_inertia_t b;
    /* Listed roll-link product -0.008765 read as int x y dm: tensor +0.008765. */
    rsp_model_body_inertia(m, RSP_BODY_INDEX(RSP_LIMB_FR, 1), &b);
    CHECK_NEAR(b.inertia[1], 0.008765, 1e-15);
    CHECK_NEAR(b.inertia[3], 0.008765, 1e-15);
    rsp_model_body_inertia(m0, RSP_BODY_INDEX(RSP_LIMB_FR, 1), &b);
    CHECK_NEAR(b.inertia[1], -0.008765, 1e-15);

    /* Link 6 = roll link + FT adapter + FT sensor, merged rigidly. */
    for (int l = 0; l < RSP_NUM_LIMBS; l++) {
        rsp_model_body_inertia(m, RSP_BODY_INDEX(l, 5), &b);
        CHECK_NEAR(b.mass, 4.07854 + 0.253735 + 0.195418, 1e-12);
        const double cx = (4.07854 * 0.066970 + 0.253735 * 0.20208 + 0.195418 * 0.23363) /
                          (4.07854 + 0.253735 + 0.195418);
        CHECK_NEAR(b.com[0], cx, 1e-12);
    }
    CHECK_EQ_INT(rsp_model_body_inertia(m, RSP_NUM_BODIES, &b), RSP_EINVAL);

    /* Totals: chassis 46.658335 + 4 x 18.647909 (no sled). */
    double limb = 0;
    for (int k = 0; k < RSP_LIMB_BODIES; k++) {
        rsp_model_body_inertia(m, RSP_BODY_INDEX(RSP_LIMB_RL, k), &b);
        limb += b.mass;
    }
    CHECK_NEAR(limb, 18.648, 0.001);
    CHECK_NEAR(rsp_model_total_mass(m), 121.25, 0.01);
    rsp_model_body_inertia(m, RSP_BODY_CHASSIS, &b);
    CHECK_NEAR(rsp_model_total_mass(m), b.mass + 4 * limb, 1e-12);
    CHECK(strcmp(rsp_model_body_name(m, RSP_BODY_CHASSIS), "chassis") == 0);
    CHECK(strcmp(rsp_model_body_name(m, RSP_BODY_INDEX(RSP_LIMB_FL, 2)), "FL_link3") == 0);
    CHECK(strcmp(rsp_model_body_name(m, RSP_BODY_INDEX(RSP_LIMB_RR, 7)), "RR_wheel") == 0);
    rsp_model_destroy(m);
    rsp_model_destroy(m0);
}

static void expect_reject(const rsp_model_params_t *p, const char *what)
{
    rsp_model_t *m = NULL;
    rsp_err_t err;
    memset(&err, 0, sizeof err);
    int rc = rsp_model_create(p, &m, &err);
    CHECK_MSG(rc < 0, "%s accepted", what);
    CHECK_MSG(err.message[0] != '\0', "%s: empty message", what);
    CHECK_MSG(m == NULL, "%s: *out not NULL", what);
    if (m)
        rsp_model_destroy(m);
}

static void test_validation(void)
{
    rsp_model_params_t d, p;
    rsp_model_params_default(&d);
    p = d;
    p.link7.mass = -1.0;
    expect_reject(&p, "negative mass");
    p = d;
    p.link_a[0] = NAN;
    expect_reject(&p, "NaN link length");
    p = d;
    p.foot_length = NAN;
    expect_reject(&p, "NaN foot length");
    p = d;
    p.q_min[2] = p.q_max[2];
    expect_reject(&p, "q_min == q_max");
    p = d;
    p.q_min[5] = 1.0;
    p.q_max[5] = -1.0;
    expect_reject(&p, "q_min > q_max");
    p = d;
    /* Positive definite but Ixx > Iyy + Izz: no real mass distribution. */
    p.pitch_link.moments[0] = 3e-3;
    expect_reject(&p, "triangle inequality");
    p = d;
    p.chassis.moments[1] = -0.1;
    expect_reject(&p, "negative moment");
    rsp_model_t *m = NULL;
    CHECK(rsp_model_create(NULL, &m, NULL) < 0 && m == NULL);
    /* The defaults themselves are accepted. */
    rsp_model_t *ok = make(&d);
    CHECK(ok != NULL);
    rsp_model_destroy(ok);
}

/* Whole-body queries refuse a base orientation that is not a rotation and
 * body indices out of range, instead of computing garbage. */
static void test_config_validation(const rsp_model_t *m)
{
    rsp_data_t *data = NULL;
    CHECK_EQ_INT(rsp_data_create(m, &data, NULL), 0);
    if (!data)
        return;
    rsp_config_t c;
    rsp_model_nominal_config(m, &c);
    double com[3], pos[3], R[9];
    CHECK_EQ_INT(rsp_model_com(m, data, &c, com), 0);
    CHECK_EQ_INT(rsp_data_body_pose(data, RSP_NUM_BODIES - 1, pos, R), 0);
    CHECK_EQ_INT(rsp_data_body_pose(data, RSP_NUM_BODIES, pos, R), RSP_EINVAL);
    CHECK_EQ_INT(rsp_data_body_pose(data, -1, pos, R), RSP_EINVAL);
    rsp_config_t bad = c;
    bad.base_R[0] = 1.1; /* scaled axis */
    CHECK_EQ_INT(rsp_model_com(m, data, &bad, com), RSP_EINVAL);
    bad = c;
    bad.base_R[8] = -1.0; /* reflection: det = -1 */
    CHECK_EQ_INT(rsp_model_com(m, data, &bad, com), RSP_EINVAL);
    bad = c;
    bad.q[5] = NAN;
    CHECK_EQ_INT(rsp_model_com(m, data, &bad, com), RSP_EINVAL);
    rsp_data_destroy(data);
}

int main(void)
{
    rsp_model_params_t p;
    rsp_model_params_default(&p);
    rsp_model_t *m = make(&p);
    if (!m)
        return rsp_test_finish("test_model");
    test_point_masses(m);
    test_com(m);
    test_config_validation(m);
    rsp_model_destroy(m);
    test_hash();
    test_conventions();
    test_validation();
    return rsp_test_finish("test_model");
}
