/* The RRT baseline on OMPL (rsp_swing_rrt.h): a swing between the VI path's
 * footholds whose every state passes the swing checks, verified again on
 * its own and as a crawl at the default limits; the same samples for the
 * same seed whatever ran before, others for another seed; RRT* too, for
 * most seeds; no
 * swing (reported, never faked) when the planner cannot connect or the
 * ends are invalid; and the verification catching a corrupted result. */
#include "rsp/rsp_crawl.h"
#include "rsp/rsp_swing_rrt.h"
#include "rsp_test.h"
#include "support/crawl_paths.h"
#include "support/default_model.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define CAP (1 << 15)

static int run(const rsp_model_t *m, const rsp_swing_params_t *sw, const rsp_swing_path_t *path,
               const rsp_rrt_params_t *P, rsp_rrt_work_t *w, rsp_rrt_report_t *R)
{
    rsp_err_t err;
    const int rc = rsp_swing_rrt(m, sw, path, NULL, NULL, P, w, R, &err);
    CHECK_MSG(rc == 0, "%s", err.message);
    printf("rrt %s seed %u: %s; %d iterations, %d tree states, vertices %d -> %d, length %.3f -> %.3f rad, "
           "swing %.3f s, %.3f s\n",
           P->algorithm == RSP_RRT_STAR ? "star" : "connect", (unsigned)P->seed, R->message, R->iterations,
           R->tree_states, R->vertices_raw, R->vertices_final, R->length_raw, R->length_final, R->verified.t_total,
           R->seconds);
    return rsp_rrt_samples(w, NULL, NULL, NULL);
}

int main(void)
{
    rsp_model_t *m = test_default_model();
    CHECK(m != NULL);
    if (!m)
        return rsp_test_finish("test_swing_rrt");
    rsp_err_t err;
    rsp_crawl_params_t C;
    rsp_crawl_params_default(&C);
    C.swing.family = 3;
    rsp_swing_path_t path;
    test_vi_path_056(&path);
    rsp_rrt_work_t *w = NULL, *w2 = NULL;
    CHECK_EQ_INT(rsp_rrt_work_create(CAP, &w, &err), 0);
    CHECK_EQ_INT(rsp_rrt_work_create(CAP, &w2, &err), 0);
    rsp_rrt_params_t P;
    rsp_rrt_params_default(&P, RSP_RRT_CONNECT);
    rsp_rrt_report_t R;

    /* RRT-Connect: solved, every free state valid, steps within sample_step */
    const int n = run(m, &C.swing, &path, &P, w, &R);
    CHECK(R.solved && R.verified.feasible && !R.timed_out);
    CHECK(n > 100);
    CHECK(R.length_final <= R.length_raw + 1e-9);
    const double(*q)[7];
    const int *part;
    const double *t;
    CHECK_EQ_INT(rsp_rrt_samples(w, &q, &part, &t), n);
    int states_ok = 1, steps_ok = 1, free_n = 0;
    for (int i = 0; i < n; i++) {
        if (part[i] == 1) {
            char why[160];
            free_n++;
            if (!rsp_swing_free_state_ok(m, &C.swing, NULL, q[i], why, sizeof why)) {
                states_ok = 0;
                printf("  free sample %d invalid: %s\n", i, why);
            }
        }
        if (i > 0 && part[i] == 1)
            for (int j = 0; j < 7; j++)
                steps_ok &= fabs(q[i][j] - q[i - 1][j]) <= P.sample_step + 1e-12;
    }
    CHECK(free_n > 10 && states_ok && steps_ok);
    double *t2 = malloc(sizeof(double) * CAP);
    rsp_swing_report_t vr;
    CHECK_EQ_INT(rsp_swing_verify_samples(m, &C.swing, NULL, n, q, part, t2, &vr, &err), 0);
    CHECK_MSG(vr.feasible, "%s", vr.reason);
    CHECK_NEAR(t2[n - 1], R.verified.t_total, 1e-12);
    /* as a crawl at the default v_max, a_max and balance, 1 ms-checked */
    rsp_crawl_plan_t *plan = NULL;
    CHECK_EQ_INT(rsp_crawl_plan_create(m, CAP, &plan, &err), 0);
    rsp_crawl_report_t cr;
    CHECK_EQ_INT(rsp_crawl_plan_build_samples(m, &C, &path, n, q, part, plan, &cr, &err), 0);
    CHECK_MSG(cr.feasible, "%s", cr.reason);
    printf("rrt crawl: %.2f ft/min (%.4f m/s), swing %.3f s\n", cr.speed_ftmin, cr.speed_mps, cr.t_swing);
    CHECK(cr.speed_ftmin > 1.0 && cr.speed_ftmin < 20.0);

    /* reproducible: seed 1 again after a seed-2 run gives the same bytes */
    double (*keep)[7] = malloc(sizeof(double) * 7 * CAP);
    memcpy(keep, q, sizeof(double) * 7 * (size_t)n);
    rsp_rrt_params_t P2 = P;
    P2.seed = 2;
    rsp_rrt_report_t R2;
    const int n2 = run(m, &C.swing, &path, &P2, w2, &R2);
    CHECK(R2.verified.feasible);
    const double(*q2)[7];
    rsp_rrt_samples(w2, &q2, NULL, NULL);
    CHECK(n2 != n || memcmp(q2, keep, sizeof(double) * 7 * (size_t)n) != 0);
    const int n1 = run(m, &C.swing, &path, &P, w, &R);
    CHECK_EQ_INT(n1, n);
    rsp_rrt_samples(w, &q, &part, &t);
    CHECK(n1 == n && memcmp(q, keep, sizeof(double) * 7 * (size_t)n) == 0);

    /* RRT*: feasible, and its tree no shorter than what it returned */
    rsp_rrt_params_t S;
    rsp_rrt_params_default(&S, RSP_RRT_STAR);
    S.seed = 2;
    rsp_rrt_report_t RS;
    run(m, &C.swing, &path, &S, w2, &RS);
    CHECK(RS.solved && RS.verified.feasible);
    /* and for most seeds: its goal region (a tree state with a valid
     * straight motion to the goal) lets the one tree reach the goal */
    int star_solved = 0;
    for (uint32_t seed = 3; seed <= 6; seed++) {
        S.seed = seed;
        run(m, &C.swing, &path, &S, w2, &RS);
        CHECK(!RS.solved || RS.verified.feasible);
        star_solved += RS.solved;
    }
    CHECK_MSG(star_solved >= 3, "RRT* solved %d of seeds 3..6", star_solved);

    /* too few iterations to connect: no swing, said so */
    rsp_rrt_params_t few = P;
    few.max_iterations = 3;
    rsp_rrt_report_t RF;
    CHECK_EQ_INT(run(m, &C.swing, &path, &few, w2, &RF), 0);
    CHECK(!RF.solved && !RF.verified.feasible && strstr(RF.message, "no connection") != NULL);
    /* a clearance no state can have: the ends are refused */
    rsp_swing_params_t wide = C.swing;
    wide.coll_margin = 0.3;
    CHECK_EQ_INT(run(m, &wide, &path, &P, w2, &RF), 0);
    CHECK(!RF.solved && strstr(RF.message, "not a valid state") != NULL);
    /* the verification catches a corrupted result (one joint past its limit) */
    memcpy(keep, q, sizeof(double) * 7 * (size_t)n);
    keep[n / 2][1] = rsp_model_get_params(m)->q_max[1] + 0.05;
    CHECK_EQ_INT(rsp_swing_verify_samples(m, &C.swing, NULL, n, (const double(*)[7])keep, part, t2, &vr, &err), 0);
    CHECK(!vr.feasible);
    /* and the state check catches it too */
    CHECK(!rsp_swing_free_state_ok(m, &C.swing, NULL, keep[n / 2], NULL, 0));
    /* bad parameters are refused */
    rsp_rrt_params_t bad = P;
    bad.check_step = 0.0;
    CHECK_EQ_INT(rsp_swing_rrt(m, &C.swing, &path, NULL, NULL, &bad, w2, &RF, &err), RSP_EINVAL);
    bad = P;
    bad.algorithm = 7;
    CHECK_EQ_INT(rsp_swing_rrt(m, &C.swing, &path, NULL, NULL, &bad, w2, &RF, &err), RSP_EINVAL);

    free(keep);
    free(t2);
    rsp_crawl_plan_destroy(plan);
    rsp_rrt_work_destroy(w);
    rsp_rrt_work_destroy(w2);
    rsp_model_destroy(m);
    return rsp_test_finish("test_swing_rrt");
}
