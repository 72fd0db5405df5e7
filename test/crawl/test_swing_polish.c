/* Ipopt swing polish: polishes the VI path to a faster swing that passes
 * the independent dense checks and makes a faster, feasible crawl; falls
 * back to the unpolished swing (and says so) when Ipopt stops early;
 * refuses an infeasible start and bad options. */
#include "rsp/rsp_crawl.h"
#include "rsp/rsp_swing_polish.h"
#include "rsp_test.h"
#include "support/crawl_paths.h"
#include "support/default_model.h"

#include <string.h>

static int cancel_calls;
static int cancel_now(void *ctx)
{
    ++*(int *)ctx;
    return 1;
}

int main(void)
{
    rsp_model_t *m = test_default_model();
    CHECK(m != NULL);
    if (!m)
        return rsp_test_finish("test_swing_polish");
    rsp_err_t err;
    rsp_crawl_params_t C;
    rsp_crawl_params_default(&C);
    rsp_crawl_params_saturation(&C); /* the polish's objective is the saturation rule's swing time */
    C.swing.family = 3;
    rsp_swing_path_t path;
    test_vi_path_056(&path);
    rsp_polish_params_t P;
    rsp_polish_params_default(&P);
    rsp_polish_work_t *w = NULL;
    CHECK_EQ_INT(rsp_polish_work_create(1 << 15, &w, &err), 0);
    rsp_polish_report_t R;
    CHECK_EQ_INT(rsp_swing_polish(m, &C.swing, &path, NULL, NULL, &P, w, &R, &err), 0);
    printf("polish: %s, status %d, %d iterations, %.3f s; swing %.4f -> %.4f s (NLP %.4f s); %d variables, %d "
           "constraints\n",
           R.message, R.ipopt_status, R.iterations, R.solve_seconds, R.t_before, R.t_after, R.nlp_objective,
           R.variables, R.constraints);
    CHECK(R.polished);
    CHECK(R.ipopt_status == 0 || R.ipopt_status == 1);
    CHECK(R.t_after < 0.95 * R.t_before); /* a real improvement, not noise */
    CHECK(R.verified.feasible);
    CHECK_EQ_INT(R.variables, 7 * (P.spans + 1) + P.spans);
    /* The returned samples pass the independent checks again, their times
     * are the saturation rule, and the joints never exceed v_max. */
    const double(*q)[7];
    const int *part;
    const double *t;
    const int n = rsp_polish_samples(w, &q, &part, &t);
    CHECK(n > 100);
    double *t2 = malloc(sizeof(double) * (size_t)n);
    rsp_swing_report_t vr;
    CHECK_EQ_INT(rsp_swing_verify_samples(m, &C.swing, NULL, n, q, part, t2, &vr, &err), 0);
    CHECK_MSG(vr.feasible, "%s", vr.reason);
    CHECK_NEAR(t2[n - 1], R.t_after, 1e-12);
    int ok = 1;
    for (int i = 1; i < n; i++) {
        double dq = 0;
        for (int j = 0; j < 7; j++)
            dq = fmax(dq, fabs(q[i][j] - q[i - 1][j]));
        ok &= dq <= C.swing.v_max * (t[i] - t[i - 1]) * (1 + 1e-12) + 1e-15;
        ok &= part[i] >= part[i - 1];
    }
    CHECK(ok);
    free(t2);
    /* As a crawl: feasible and faster than the unpolished one. */
    rsp_crawl_plan_t *plan = NULL;
    CHECK_EQ_INT(rsp_crawl_plan_create(m, 1 << 15, &plan, &err), 0);
    rsp_crawl_report_t c0, c1;
    CHECK_EQ_INT(rsp_crawl_plan_build(m, &C, &path, NULL, plan, &c0, &err), 0);
    CHECK_EQ_INT(rsp_crawl_plan_build_samples(m, &C, &path, n, q, part, plan, &c1, &err), 0);
    CHECK(c0.feasible && c1.feasible);
    CHECK(c1.speed_mps > c0.speed_mps);
    CHECK_NEAR(c1.t_swing, R.t_after, 1e-12);
    printf("crawl: %.2f -> %.2f ft/min\n", c0.speed_ftmin, c1.speed_ftmin);

    /* Ipopt stopped after one iteration: the unpolished swing, and why. */
    rsp_polish_params_t Q = P;
    Q.max_iter = 1;
    CHECK_EQ_INT(rsp_swing_polish(m, &C.swing, &path, NULL, NULL, &Q, w, &R, &err), 0);
    CHECK(!R.polished);
    CHECK_NEAR(R.t_after, R.t_before, 0.0);
    CHECK_MSG(strstr(R.message, "unpolished") != NULL, "%s", R.message);
    CHECK(R.verified.feasible);
    /* A budget used up at the first iteration: the solve ends there (checked
     * on the wall clock as well as by Ipopt's CPU time), the unpolished
     * swing is kept and the report names the budget. */
    Q = P;
    Q.max_cpu_time = 1e-9;
    CHECK_EQ_INT(rsp_swing_polish(m, &C.swing, &path, NULL, NULL, &Q, w, &R, &err), 0);
    CHECK(!R.polished);
    CHECK(R.iterations <= 1);
    CHECK_NEAR(R.t_after, R.t_before, 0.0);
    CHECK_MSG(strstr(R.message, "budget") != NULL && strstr(R.message, "unpolished") != NULL, "%s", R.message);
    CHECK(R.verified.feasible);
    /* Cancelled from outside at the first iteration: the same fallback. */
    Q = P;
    Q.cancel = cancel_now;
    Q.cancel_ctx = &cancel_calls;
    CHECK_EQ_INT(rsp_swing_polish(m, &C.swing, &path, NULL, NULL, &Q, w, &R, &err), 0);
    CHECK(!R.polished && R.iterations <= 1 && cancel_calls >= 1);
    CHECK_NEAR(R.t_after, R.t_before, 0.0);
    CHECK_MSG(strstr(R.message, "cancelled") != NULL, "%s", R.message);
    /* Refusals. */
    rsp_swing_path_t bad = path;
    bad.w[4][2] -= 0.05; /* below the standoff: infeasible start */
    CHECK_EQ_INT(rsp_swing_polish(m, &C.swing, &bad, NULL, NULL, &P, w, &R, &err), RSP_EINVAL);
    CHECK(strstr(err.message, "infeasible") != NULL);
    Q = P;
    Q.spans = 1;
    CHECK_EQ_INT(rsp_swing_polish(m, &C.swing, &path, NULL, NULL, &Q, w, &R, &err), RSP_EINVAL);
    Q = P;
    Q.max_cpu_time = 0;
    CHECK_EQ_INT(rsp_swing_polish(m, &C.swing, &path, NULL, NULL, &Q, w, &R, &err), RSP_EINVAL);
    rsp_crawl_plan_destroy(plan);
    rsp_polish_work_destroy(w);
    rsp_model_destroy(m);
    return rsp_test_finish("test_swing_polish");
}
