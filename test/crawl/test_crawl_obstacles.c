/* Swings over obstacles (rsp_crawl.h boxes, rsp_swing_rrt.h): a box on the
 * VI path's FR swing makes that cycle infeasible, named; the RRT swing
 * planned against the box as the FR swing sees it (rsp_crawl_fr_boxes)
 * makes a cycle that passes the same check, and every link of every leg
 * clears the box by the margin at every dense sample (checked here
 * independently); the polish with a box beside the swing stays clear of
 * it, and with a box on the swing it finds without one goes around it (the
 * NLP's clearance binds); a box over the FR landing foothold leaves no swing, and the RRT says
 * so rather than returning one. */
#include "rsp/rsp_collision.h"
#include "rsp/rsp_crawl.h"
#include "rsp/rsp_swing_polish.h"
#include "rsp/rsp_swing_rrt.h"
#include "rsp_test.h"
#include "support/crawl_paths.h"
#include "support/default_model.h"

#include <math.h>
#include <string.h>

#define CAP (1 << 15)

/* The least clearance of the whole robot to box b over the plan's dense
 * samples, computed from the joints here (not the planner's own check). */
static double box_clearance(const rsp_model_t *m, const rsp_crawl_plan_t *plan, const rsp_crawl_params_t *C, int b)
{
    const double *t, *bx;
    const double(*q)[RSP_NUM_JOINTS];
    const int *ph;
    const int n = rsp_crawl_plan_dense(plan, &t, &bx, &q, &ph);
    double least = INFINITY;
    for (int k = 0; k < n; k++) {
        double qs[RSP_NUM_JOINTS], body[4];
        if (rsp_crawl_plan_sample(plan, t[k], qs, body, NULL, NULL))
            return -INFINITY;
        rsp_limb_capsules_t caps[RSP_NUM_LIMBS];
        if (rsp_config_capsules(m, q[k], caps))
            return -INFINITY;
        const double c[3] = {C->box_center[b][0] - body[0], C->box_center[b][1] - body[1],
                             C->box_center[b][2] - body[2]};
        for (int l = 0; l < RSP_NUM_LIMBS; l++)
            for (int s = 0; s < RSP_LIMB_CAPSULES; s++)
                least = fmin(least,
                             rsp_segment_box_distance(caps[l].a[s], caps[l].b[s], c, C->box_half[b]) - caps[l].radius[s]);
    }
    return n > 0 ? least : -INFINITY;
}

/* The first and last index i < n with v[i] == want into *first, *last (-1
 * when none). */
static void span_of(const int *v, int n, int want, int *first, int *last)
{
    *first = *last = -1;
    for (int i = 0; i < n; i++)
        if (v[i] == want) {
            if (*first < 0)
                *first = i;
            *last = i;
        }
}

int main(void)
{
    rsp_model_t *m = test_default_model();
    CHECK(m != NULL);
    if (!m)
        return rsp_test_finish("test_crawl_obstacles");
    rsp_err_t err;
    rsp_crawl_params_t C;
    rsp_crawl_params_default(&C);
    C.swing.family = 3;
    rsp_swing_path_t path;
    test_vi_path_056(&path);
    rsp_crawl_plan_t *plan = NULL;
    CHECK_EQ_INT(rsp_crawl_plan_create(m, CAP, &plan, &err), 0);
    rsp_crawl_report_t r0;
    CHECK_EQ_INT(rsp_crawl_plan_build(m, &C, &path, NULL, plan, &r0, &err), 0);
    CHECK_MSG(r0.feasible, "%s", r0.reason);

    /* the FR foot's J7 (world) late in its swing */
    const double *t, *bx;
    const double(*q)[RSP_NUM_JOINTS];
    const int *ph;
    int n = rsp_crawl_plan_dense(plan, &t, &bx, &q, &ph);
    int first, last;
    span_of(ph, n, 1, &first, &last); /* the FR swing */
    CHECK(first >= 0);
    /* three quarters through: ahead of where the rear foot on that side
     * swings later (the rear feet step into the front feet's range) */
    const int mid = first + 3 * (last - first) / 4;
    double qm[RSP_NUM_JOINTS], body[4];
    CHECK_EQ_INT(rsp_crawl_plan_sample(plan, t[mid], qm, body, NULL, NULL), 0);
    rsp_limb_frames_t f;
    rsp_limb_fk(m, RSP_LIMB_FR, qm, &f);
    const double j7w[3] = {f.j7[0] + body[0], f.j7[1] + body[1], f.j7[2] + body[2]};
    printf("FR late-swing J7 (world) %.3f %.3f %.3f, body x %.3f z %.3f\n", j7w[0], j7w[1], j7w[2], body[0], body[2]);

    /* 1. a 6 cm box around it: the VI cycle is refused, naming the box */
    rsp_crawl_params_t Cb = C;
    Cb.n_boxes = 1;
    memcpy(Cb.box_center[0], j7w, sizeof j7w);
    Cb.box_half[0][0] = Cb.box_half[0][1] = Cb.box_half[0][2] = 0.03;
    rsp_crawl_report_t r1;
    CHECK_EQ_INT(rsp_crawl_plan_build(m, &Cb, &path, NULL, plan, &r1, &err), 0);
    CHECK(!r1.feasible && strstr(r1.reason, "obstacle box 0") != NULL);
    printf("VI cycle with the box: %s\n", r1.reason);

    /* 2. the RRT swing against the box as the FR swing sees it */
    CHECK_EQ_INT(rsp_crawl_plan_build(m, &C, &path, NULL, plan, &r0, &err), 0);
    rsp_swing_obstacles_t obs;
    memset(&obs, 0, sizeof obs);
    CHECK_EQ_INT(rsp_crawl_fr_boxes(plan, &Cb, &obs, &err), 0);
    CHECK_EQ_INT(obs.n_boxes, 4); /* one per swing of the cycle */
    rsp_rrt_work_t *w = NULL;
    CHECK_EQ_INT(rsp_rrt_work_create(CAP, &w, &err), 0);
    rsp_rrt_params_t P;
    rsp_rrt_params_default(&P, RSP_RRT_CONNECT);
    rsp_rrt_report_t R;
    CHECK_EQ_INT(rsp_swing_rrt(m, &C.swing, &path, NULL, &obs, &P, w, &R, &err), 0);
    printf("rrt around the box: %s, %d iterations, swing %.3f s, clearance %.4f m\n", R.message, R.iterations,
           R.verified.t_total, R.verified.min_clearance);
    CHECK(R.solved && R.verified.feasible && R.verified.min_clearance > C.swing.coll_margin);
    const double(*sq)[RSP_LIMB_JOINTS];
    const int *part;
    const int ns = rsp_rrt_samples(w, &sq, &part, NULL);
    rsp_crawl_report_t r2;
    CHECK_EQ_INT(rsp_crawl_plan_build_samples(m, &Cb, &path, ns, sq, part, plan, &r2, &err), 0);
    CHECK_MSG(r2.feasible, "%s", r2.reason);
    const double clr = box_clearance(m, plan, &Cb, 0);
    printf("rrt crawl over the box: %.2f ft/min, least clearance to the box %.4f m (margin %.3f)\n", r2.speed_ftmin,
           clr, C.swing.coll_margin);
    CHECK(clr > C.swing.coll_margin);

    /* 2b. a box beside the VI swing: the Ipopt polish, whose NLP carries the
     * boxes' clearance, polishes the swing, which still clears the box in
     * the cycle (here the box does not bind the NLP) */
    {
        rsp_crawl_params_t Ca = C;
        Ca.n_boxes = 1;
        memcpy(Ca.box_center[0], j7w, sizeof j7w);
        Ca.box_center[0][1] -= 0.10; /* beside the swing, 1.7 mm beyond the margin at its nearest */
        Ca.box_half[0][0] = Ca.box_half[0][1] = Ca.box_half[0][2] = 0.03;
        rsp_crawl_report_t ra;
        CHECK_EQ_INT(rsp_crawl_plan_build(m, &Ca, &path, NULL, plan, &ra, &err), 0);
        CHECK_MSG(ra.feasible, "%s", ra.reason);
        rsp_swing_obstacles_t oa;
        memset(&oa, 0, sizeof oa);
        CHECK_EQ_INT(rsp_crawl_fr_boxes(plan, &Ca, &oa, &err), 0);
        rsp_polish_params_t pp;
        rsp_polish_params_default(&pp);
        rsp_polish_work_t *pw = NULL;
        CHECK_EQ_INT(rsp_polish_work_create(CAP, &pw, &err), 0);
        rsp_polish_report_t pr;
        CHECK_EQ_INT(rsp_swing_polish(m, &C.swing, &path, NULL, &oa, &pp, pw, &pr, &err), 0);
        printf("polish under a box: %s, swing %.3f -> %.3f s, clearance %.4f m\n", pr.message, pr.t_before,
               pr.t_after, pr.verified.min_clearance);
        CHECK(pr.polished && pr.verified.feasible && pr.verified.min_clearance > C.swing.coll_margin);
        const double(*pq)[RSP_LIMB_JOINTS];
        const int *pparts;
        const int pn = rsp_polish_samples(pw, &pq, &pparts, NULL);
        CHECK_EQ_INT(rsp_crawl_plan_build_samples(m, &Ca, &path, pn, pq, pparts, plan, &ra, &err), 0);
        CHECK_MSG(ra.feasible, "%s", ra.reason);
        CHECK(box_clearance(m, plan, &Ca, 0) > C.swing.coll_margin);
        rsp_polish_work_destroy(pw);
        CHECK_EQ_INT(rsp_crawl_plan_build(m, &C, &path, NULL, plan, &r0, &err), 0);
    }

    /* 2c. a box the polish must go around: on the swing the polish finds
     * without it (where that swing is farthest from the start's), sized so
     * that the start still clears it. Polished again with the box, the
     * swing clears it by the margin (the NLP's constraint binds: the
     * clearance ends near the margin) and is no faster than without it. */
    {
        rsp_polish_params_t pp;
        rsp_polish_params_default(&pp);
        rsp_polish_work_t *pw = NULL;
        CHECK_EQ_INT(rsp_polish_work_create(CAP, &pw, &err), 0);
        rsp_swing_obstacles_t none;
        memset(&none, 0, sizeof none);
        rsp_polish_report_t p0;
        CHECK_EQ_INT(rsp_swing_polish(m, &C.swing, &path, NULL, &none, &pp, pw, &p0, &err), 0);
        CHECK(p0.polished);
        const double(*pq)[RSP_LIMB_JOINTS];
        const int *pparts;
        const int pn = rsp_polish_samples(pw, &pq, &pparts, NULL);
        /* where the box goes: a polished J7 late in the free part (ahead of
         * where the rear foot on that side swings) that the start's FR leg
         * clears most, among those whose cycle with the box is feasible */
        CHECK_EQ_INT(rsp_crawl_plan_build(m, &C, &path, NULL, plan, &r0, &err), 0);
        n = rsp_crawl_plan_dense(plan, &t, &bx, &q, &ph);
        int fa, fb;
        span_of(pparts, pn, 1, &fa, &fb); /* the polished swing's free part */
        CHECK(fa >= 0);
        rsp_crawl_params_t Cp = C;
        Cp.n_boxes = 1;
        const double h = 0.01;
        Cp.box_half[0][0] = Cp.box_half[0][1] = Cp.box_half[0][2] = h;
        double best = INFINITY;
        int tried = 0;
        rsp_crawl_report_t rp;
        rp.feasible = 0;
        for (int round = 0; round < 12 && !rp.feasible; round++, tried++) {
            int pick = -1;
            double pick_c = -INFINITY;
            for (int i = fa; i <= fb; i++) {
                rsp_limb_frames_t fp;
                rsp_limb_fk(m, RSP_LIMB_FR, pq[i], &fp);
                rsp_swing_obstacles_t o1;
                memset(&o1, 0, sizeof o1);
                o1.n_boxes = 1;
                memcpy(o1.box_center[0], fp.j7, sizeof fp.j7);
                o1.box_half[0][0] = o1.box_half[0][1] = o1.box_half[0][2] = h;
                double c = INFINITY;
                for (int k = first; k <= last; k++)
                    c = fmin(c, rsp_swing_clearance(m, &o1, &q[k][0], NULL));
                if (c > pick_c && c < best) { /* the next best after the ones tried */
                    pick_c = c;
                    pick = i;
                }
            }
            if (pick < 0)
                break;
            best = pick_c;
            rsp_limb_frames_t fp;
            rsp_limb_fk(m, RSP_LIMB_FR, pq[pick], &fp);
            Cp.box_center[0][0] = fp.j7[0] + bx[first];
            Cp.box_center[0][1] = fp.j7[1];
            Cp.box_center[0][2] = fp.j7[2] + body[2];
            CHECK_EQ_INT(rsp_crawl_plan_build(m, &Cp, &path, NULL, plan, &rp, &err), 0);
        }
        printf("polish without the box: swing %.3f s; box (half %.3f m) at %.3f %.3f %.3f, the start's FR leg "
               "%.4f m from it, after %d tries\n",
               p0.t_after, h, Cp.box_center[0][0], Cp.box_center[0][1], Cp.box_center[0][2], best, tried);
        CHECK_MSG(rp.feasible, "%s", rp.reason);
        rsp_swing_obstacles_t ob;
        memset(&ob, 0, sizeof ob);
        CHECK_EQ_INT(rsp_crawl_fr_boxes(plan, &Cp, &ob, &err), 0);
        double in_box = INFINITY; /* the unconstrained polish meets the box */
        for (int i = 0; i < pn; i++)
            in_box = fmin(in_box, rsp_swing_clearance(m, &ob, pq[i], NULL));
        rsp_polish_report_t pb;
        CHECK_EQ_INT(rsp_swing_polish(m, &C.swing, &path, NULL, &ob, &pp, pw, &pb, &err), 0);
        printf("polish with it: %s, swing %.3f s, clearance %.4f m (the unconstrained swing's %.4f)\n", pb.message,
               pb.t_after, pb.verified.min_clearance, in_box);
        CHECK(in_box < C.swing.coll_margin);
        CHECK(pb.polished && pb.verified.feasible && pb.verified.min_clearance > C.swing.coll_margin);
        CHECK(pb.verified.min_clearance < C.swing.coll_margin + 0.01);
        CHECK(pb.t_after >= p0.t_after - 1e-6);
        const int bn = rsp_polish_samples(pw, &pq, &pparts, NULL);
        rsp_crawl_report_t rb;
        CHECK_EQ_INT(rsp_crawl_plan_build_samples(m, &Cp, &path, bn, pq, pparts, plan, &rb, &err), 0);
        CHECK_MSG(rb.feasible, "%s", rb.reason);
        CHECK(box_clearance(m, plan, &Cp, 0) > C.swing.coll_margin);
        rsp_polish_work_destroy(pw);
        CHECK_EQ_INT(rsp_crawl_plan_build(m, &C, &path, NULL, plan, &r0, &err), 0);
    }

    /* 3. a box over the FR landing foothold: no swing exists, and none is
     * returned */
    rsp_crawl_params_t Cl = C;
    Cl.n_boxes = 1;
    Cl.box_center[0][0] = path.w[path.n - 1][0] + body[0];
    Cl.box_center[0][1] = path.w[path.n - 1][1] + body[1];
    Cl.box_center[0][2] = 0.05;
    Cl.box_half[0][0] = Cl.box_half[0][1] = Cl.box_half[0][2] = 0.08;
    memset(&obs, 0, sizeof obs);
    CHECK_EQ_INT(rsp_crawl_fr_boxes(plan, &Cl, &obs, &err), 0);
    CHECK_EQ_INT(rsp_swing_rrt(m, &C.swing, &path, NULL, &obs, &P, w, &R, &err), 0);
    printf("rrt onto a covered foothold: %s\n", R.message);
    CHECK(!R.verified.feasible && rsp_rrt_samples(w, NULL, NULL, NULL) == 0 && R.message[0] != 0);
    /* bad boxes are refused */
    Cl.box_half[0][1] = 0.0;
    CHECK_EQ_INT(rsp_crawl_plan_build(m, &Cl, &path, NULL, plan, &r1, &err), RSP_EINVAL);
    Cl.box_half[0][1] = 0.08;
    Cl.n_boxes = RSP_CRAWL_MAX_BOXES + 1;
    CHECK_EQ_INT(rsp_crawl_plan_build(m, &Cl, &path, NULL, plan, &r1, &err), RSP_EINVAL);

    rsp_rrt_work_destroy(w);
    rsp_crawl_plan_destroy(plan);
    rsp_model_destroy(m);
    return rsp_test_finish("test_crawl_obstacles");
}
