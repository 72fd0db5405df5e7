/* White-box test of the time scaling's point-mass sums (the ZMP's, normal
 * force's and friction's coefficients of s'' and s'^2): the exact forward
 * recursion against central differences of the 198 point masses' world
 * positions along the same path, for moving and still limbs, a moving and a
 * still body, and a still limb met again (its reused share). */
#include "rsp/rsp_kinematics.h"
#include "rsp/rsp_model.h"
#include "rsp/rsp_time_scaling.h"
#include "rsp_test.h"
#include "time_scaling_internal.h"

#include <math.h>
#include <string.h>

static unsigned long long lcg = 12345;
static double uniform(double lo, double hi)
{
    lcg = lcg * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * (double)(lcg >> 11) / 9007199254740992.0;
}

/* The sums by central differences of the point masses along
 * c(e) = c + e c' + e^2 / 2 c'' (step h). */
static void reference(const rsp_model_t *m, rsp_data_t *data, const rsp_ts_point_t *p, double h, ts_sums_t *S)
{
    static double pos[3][RSP_NUM_POINT_MASSES][3];
    double mass[RSP_NUM_POINT_MASSES];
    for (int k = 0; k < 3; k++) {
        const double e = (k - 1) * h, e2 = 0.5 * e * e;
        double body[4], q[RSP_NUM_JOINTS];
        for (int j = 0; j < 4; j++)
            body[j] = p->body[j] + e * p->dbody[j] + e2 * p->ddbody[j];
        for (int j = 0; j < RSP_NUM_JOINTS; j++)
            q[j] = p->q[j] + e * p->dq[j] + e2 * p->ddq[j];
        rsp_config_t c;
        ts_config(body, q, &c);
        CHECK(rsp_model_point_mass_positions(m, data, &c, pos[k], mass) == 0);
    }
    memset(S, 0, sizeof *S);
    for (int i = 0; i < RSP_NUM_POINT_MASSES; i++) {
        const double *a = pos[0][i], *o = pos[1][i], *b = pos[2][i], mi = mass[i];
        double d1[3], d2[3];
        for (int k = 0; k < 3; k++) {
            d1[k] = (b[k] - a[k]) / (2.0 * h);
            d2[k] = (b[k] - 2.0 * o[k] + a[k]) / (h * h);
        }
        S->M += mi;
        S->Sx += mi * o[0];
        S->Sy += mi * o[1];
        S->Aux += mi * (o[0] * d1[2] - o[2] * d1[0]);
        S->Axx += mi * (o[0] * d2[2] - o[2] * d2[0]);
        S->Auy += mi * (o[1] * d1[2] - o[2] * d1[1]);
        S->Axy += mi * (o[1] * d2[2] - o[2] * d2[1]);
        S->Zu += mi * d1[2];
        S->Zx += mi * d2[2];
        S->Fxu += mi * d1[0];
        S->Fxx += mi * d2[0];
        S->Fyu += mi * d1[1];
        S->Fyx += mi * d2[1];
    }
}

/* Largest difference between two sums, relative to the sums' scale. */
static double sums_error(const ts_sums_t *a, const ts_sums_t *b)
{
    const double *x = &a->M, *y = &b->M;
    const int n = (int)(sizeof *a / sizeof(double));
    double scale = 1.0, e = 0.0;
    for (int k = 0; k < n; k++)
        scale = fmax(scale, fabs(y[k]));
    for (int k = 0; k < n; k++)
        e = fmax(e, fabs(x[k] - y[k]));
    return e / scale;
}

static void random_point(rsp_ts_point_t *p, unsigned moving_limbs, int body_moves)
{
    memset(p, 0, sizeof *p);
    p->stance = 0xf;
    const double body[4] = {uniform(-1, 1), uniform(-1, 1), uniform(0.3, 0.7), uniform(-3, 3)};
    memcpy(p->body, body, sizeof body);
    for (int j = 0; j < 4 && body_moves; j++) {
        p->dbody[j] = uniform(-1, 1);
        p->ddbody[j] = uniform(-3, 3);
    }
    for (int j = 0; j < RSP_NUM_JOINTS; j++) {
        p->q[j] = uniform(-2, 2);
        if (moving_limbs & (1u << (j / RSP_LIMB_JOINTS))) {
            p->dq[j] = uniform(-2, 2);
            p->ddq[j] = uniform(-5, 5);
        }
    }
}

int main(void)
{
    rsp_model_params_t mp;
    rsp_model_params_default(&mp);
    rsp_err_t err;
    rsp_model_t *m = NULL;
    rsp_data_t *data = NULL;
    rsp_time_scaling_t *ts = NULL;
    CHECK(rsp_model_create(&mp, &m, &err) == 0);
    CHECK(rsp_data_create(m, &data, &err) == 0);
    CHECK(rsp_time_scaling_create(m, 16, &ts, &err) == 0);

    /* Moving everything, one swing limb with the body still, one limb and the
     * body, nothing moving. */
    static const unsigned limbs[4] = {0xf, 0x1, 0x4, 0x0};
    static const int body[4] = {1, 0, 1, 0};
    double worst = 0.0;
    for (int trial = 0; trial < 40; trial++) {
        rsp_ts_point_t p;
        random_point(&p, limbs[trial % 4], body[trial % 4]);
        ts_sums_t S, R;
        double soles[RSP_NUM_LIMBS][2];
        CHECK(ts_point_sums(ts, &p, &S, soles) == 0);
        reference(m, data, &p, 1e-4, &R);
        const double e = sums_error(&S, &R);
        worst = fmax(worst, e);
        CHECK(e < 1e-6);
        /* the sole centres against the limbs' own kinematics */
        rsp_config_t c;
        ts_config(p.body, p.q, &c);
        double ref[4][2];
        CHECK(ts_stance_soles(m, &c, 0xf, ref) == 4);
        for (int l = 0; l < 4; l++)
            CHECK(fabs(soles[l][0] - ref[l][0]) < 1e-12 && fabs(soles[l][1] - ref[l][1]) < 1e-12);
        /* The same pose again with the swing limb elsewhere: the still limbs'
         * shares are reused and must still be right. */
        for (int j = 0; j < RSP_LIMB_JOINTS && !body[trial % 4]; j++)
            p.q[j] += 0.1;
        CHECK(ts_point_sums(ts, &p, &S, soles) == 0);
        reference(m, data, &p, 1e-4, &R);
        CHECK(sums_error(&S, &R) < 1e-6);
        /* and the reused shares give the very bits of computing them anew */
        ts_sums_t fresh;
        memset(ts->still, 0, sizeof ts->still);
        CHECK(ts_point_sums(ts, &p, &fresh, soles) == 0);
        CHECK(memcmp(&fresh, &S, sizeof S) == 0);
    }
    printf("point sums: worst relative difference from central differences %.2e\n", worst);

    /* The check catches a wrong sum: the reference of another path differs. */
    {
        rsp_ts_point_t p;
        random_point(&p, 0xf, 1);
        ts_sums_t S, R;
        double soles[RSP_NUM_LIMBS][2];
        CHECK(ts_point_sums(ts, &p, &S, soles) == 0);
        p.ddq[3] += 0.5;
        reference(m, data, &p, 1e-4, &R);
        CHECK(sums_error(&S, &R) > 1e-4);
    }
    /* A pose that is not finite is refused. */
    {
        rsp_ts_point_t p;
        random_point(&p, 0xf, 1);
        p.body[3] = NAN;
        ts_sums_t S;
        double soles[RSP_NUM_LIMBS][2];
        CHECK(ts_point_sums(ts, &p, &S, soles) == RSP_EINVAL);
    }
    rsp_time_scaling_destroy(ts);
    rsp_data_destroy(data);
    rsp_model_destroy(m);
    return rsp_test_finish("test_point_sums");
}
