/* The whole-cycle polish (rsp_cycle_polish.h) from the VI swing at L 0.56
 * in the moving cycle: the search never ends slower than it began, its
 * best cycle is rebuilt feasible with the 1 ms check at the chosen pacing
 * and as fast as the search timed it, the lift and lower and the free
 * part's ends are untouched, the pacing is one it scanned, and the same
 * seed repeats it exactly; in the paper's cycle the pacing stays. Bad input
 * is refused: a start whose cycle is infeasible (a clearance margin no
 * swing meets), too many samples, out-of-range parameters. */
#include "rsp/rsp_crawl.h"
#include "rsp/rsp_crawl_planner.h"
#include "rsp/rsp_cycle_polish.h"
#include "rsp_test.h"
#include "support/crawl_paths.h"
#include "support/default_model.h"

#include <stdlib.h>
#include <string.h>

#define CAP (1 << 14)

static double (*first_q)[RSP_LIMB_JOINTS];

int main(void)
{
    rsp_model_t *m = test_default_model();
    CHECK(m != NULL);
    if (!m)
        return rsp_test_finish("test_cycle_polish");
    rsp_err_t err;
    rsp_crawl_plan_t *plan = NULL;
    rsp_swing_work_t *sw = NULL;
    rsp_cycle_polish_work_t *w = NULL;
    CHECK_EQ_INT(rsp_crawl_plan_create(m, 1 << 15, &plan, &err), 0);
    CHECK_EQ_INT(rsp_swing_work_create(CAP, &sw, &err), 0);
    CHECK_EQ_INT(rsp_cycle_polish_work_create(CAP, &w, &err), 0);
    if (!plan || !sw || !w)
        return rsp_test_finish("test_cycle_polish");
    rsp_swing_path_t path;
    rsp_crawl_params_t P;
    double D, b_max;
    test_moving_setup(&path, &P, &D, &b_max);
    P.swing_advance = b_max;

    /* the start: the VI path's own swing */
    rsp_swing_report_t sr;
    CHECK_EQ_INT(rsp_swing_evaluate(m, &P.swing, &path, NULL, NULL, sw, &sr, &err), 0);
    CHECK_MSG(sr.feasible, "%s", sr.reason);
    const double(*q0)[RSP_LIMB_JOINTS];
    const int *part0;
    const int n = rsp_swing_samples(sw, &q0, NULL, &part0, NULL);
    static double q[CAP][RSP_LIMB_JOINTS];
    static int part[CAP];
    memcpy(q, q0, sizeof q[0] * (size_t)n);
    memcpy(part, part0, sizeof part[0] * (size_t)n);

    rsp_cycle_polish_params_t cp;
    rsp_cycle_polish_params_default(&cp);
    cp.iterations = 60;
    rsp_cycle_polish_report_t rep;
    CHECK_EQ_INT(rsp_cycle_polish(m, &P, &path, NULL, n, (const double(*)[RSP_LIMB_JOINTS])q, part, &cp, w, plan,
                                  &rep, &err),
                 0);
    printf("%d candidates, %d kept, %d swings refused: %.3f -> %.3f ft/min, pace %.2f, %.2f s\n", rep.iterations,
           rep.accepted, rep.rejected_swing, rep.speed_before * RSP_FTMIN_PER_MPS, rep.speed_after * RSP_FTMIN_PER_MPS,
           rep.pace, rep.seconds);
    CHECK_EQ_INT(rep.iterations, 60);
    CHECK(rep.speed_after >= rep.speed_before && rep.speed_before > 0.0);
    CHECK(rep.accepted > 0 && rep.speed_after > rep.speed_before);
    const double paces[] = {0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.25};
    int pace_ok = 0;
    for (size_t k = 0; k < sizeof paces / sizeof paces[0]; k++)
        pace_ok |= rep.pace == paces[k];
    CHECK_MSG(pace_ok, "pace %g", rep.pace);

    /* the best swing: ends and lift/lower untouched, rebuilt with the 1 ms check */
    const double(*qb)[RSP_LIMB_JOINTS];
    const int *pb;
    const int nb = rsp_cycle_polish_samples(w, &qb, &pb);
    CHECK_EQ_INT(nb, n);
    int same_ends = 1, moved = 0, a = -1, b = -1;
    for (int i = 0; i < n; i++) {
        same_ends &= pb[i] == part[i];
        if (part[i] == 1) {
            if (a < 0)
                a = i;
            b = i;
        }
    }
    for (int i = 0; i < n; i++) {
        const int fixed = i < a || i >= b; /* lift, lower and the top of each */
        const int d = memcmp(qb[i], q[i], sizeof q[i]) != 0;
        same_ends &= !(fixed && d);
        moved |= d;
    }
    CHECK(same_ends && moved);
    rsp_crawl_params_t Pc = P;
    Pc.swing_pace = rep.pace;
    rsp_crawl_report_t cr;
    CHECK_EQ_INT(rsp_crawl_plan_build_samples(m, &Pc, &path, nb, qb, pb, plan, &cr, &err), 0);
    CHECK_MSG(cr.feasible, "%s", cr.reason);
    CHECK(cr.timed_checked);
    CHECK_NEAR(cr.swing_pace, rep.pace, 0.0);
    CHECK_NEAR(cr.speed_mps / rep.speed_after, 1.0, 0.01);
    printf("rebuilt with the 1 ms check: %.3f ft/min, ZMP %.4f m inside\n", cr.speed_ftmin, cr.min_zmp_margin);

    /* the same seed: the same swing and speed */
    first_q = malloc(sizeof *first_q * (size_t)n);
    CHECK(first_q != NULL);
    if (first_q) {
        memcpy(first_q, qb, sizeof *first_q * (size_t)n);
        rsp_cycle_polish_report_t rep2;
        CHECK_EQ_INT(rsp_cycle_polish(m, &P, &path, NULL, n, (const double(*)[RSP_LIMB_JOINTS])q, part, &cp, w,
                                      plan, &rep2, &err),
                     0);
        rsp_cycle_polish_samples(w, &qb, NULL);
        CHECK(rep2.speed_after == rep.speed_after && rep2.pace == rep.pace && rep2.accepted == rep.accepted);
        CHECK(memcmp(first_q, qb, sizeof *first_q * (size_t)n) == 0);
        free(first_q);
    }

    /* the paper's cycle: nothing to pace */
    rsp_crawl_params_t Pp = P;
    Pp.swing_advance = 0.0;
    cp.iterations = 10;
    CHECK_EQ_INT(rsp_cycle_polish(m, &Pp, &path, NULL, n, (const double(*)[RSP_LIMB_JOINTS])q, part, &cp, w, plan,
                                  &rep, &err),
                 0);
    CHECK(rep.pace == 1.0 && rep.speed_after >= rep.speed_before);

    /* bad input */
    rsp_crawl_params_t Pb = P;
    Pb.swing.coll_margin = 0.2; /* no swing clears its own chassis by 0.2 m */
    CHECK_EQ_INT(rsp_cycle_polish(m, &Pb, &path, NULL, n, (const double(*)[RSP_LIMB_JOINTS])q, part, &cp, w, plan,
                                  &rep, &err),
                 RSP_EINVAL);
    CHECK_MSG(strstr(err.message, "infeasible") != NULL, "%s", err.message);
    CHECK_EQ_INT(rsp_cycle_polish(m, &P, &path, NULL, CAP + 1, (const double(*)[RSP_LIMB_JOINTS])q, part, &cp, w,
                                  plan, &rep, &err),
                 RSP_ERANGE);
    rsp_cycle_polish_params_t bad = cp;
    bad.modes = 0;
    CHECK_EQ_INT(rsp_cycle_polish(m, &P, &path, NULL, n, (const double(*)[RSP_LIMB_JOINTS])q, part, &bad, w, plan,
                                  &rep, &err),
                 RSP_EINVAL);
    bad = cp;
    bad.step = NAN;
    CHECK_EQ_INT(rsp_cycle_polish(m, &P, &path, NULL, n, (const double(*)[RSP_LIMB_JOINTS])q, part, &bad, w, plan,
                                  &rep, &err),
                 RSP_EINVAL);
    Pb = P;
    Pb.swing_pace = 10.0;
    rsp_crawl_report_t r2;
    CHECK_EQ_INT(rsp_crawl_plan_build(m, &Pb, &path, NULL, plan, &r2, &err), RSP_EINVAL);
    CHECK(strstr(err.message, "pace") != NULL);

    rsp_cycle_polish_work_destroy(w);
    rsp_swing_work_destroy(sw);
    rsp_crawl_plan_destroy(plan);
    rsp_model_destroy(m);
    return rsp_test_finish("test_cycle_polish");
}
