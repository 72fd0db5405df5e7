/* Geometric IK: exactness, completeness against an independent multi-start
 * numeric solver on 10 000 random reachable poses, tangential (double)
 * roots, root pairs hidden next to branch edges, mirror consistency, flags
 * and bad input. */
#include "support/ik_numeric.h"
#include "rsp/rsp_collision.h"
#include "rsp/rsp_ik.h"
#include "rsp_test.h"
#include "support/default_model.h"
#include "support/random_joints.h"

#include <string.h>

static int contains(const rsp_ik_result_t *r, const double q[7], double tol)
{
    for (int i = 0; i < r->count; i++)
        if (ikn_joint_distance(r->sol[i].q, q) < tol)
            return 1;
    return 0;
}

int main(void)
{
    rsp_model_t *m = test_default_model();
    CHECK(m != NULL);
    if (!m)
        return rsp_test_finish("test_ik");

    /* 1. Exactness and completeness on random reachable poses (FK of random
     * joints, all four limbs). */
    const int n_poses = 10000;
    unsigned long long seed = 20261213ULL;
    int missed_orig = 0, missed_numeric = 0, numeric_total = 0, fam_mismatch = 0;
    double worst_res = 0.0;
    int hist[RSP_IK_MAX_SOLUTIONS + 1] = {0};
    for (int t = 0; t < n_poses; t++) {
        const rsp_limb_t limb = (rsp_limb_t)(t % 4);
        double q[7];
        test_random_joints(&seed, q);
        rsp_foot_pose_t pose;
        double foot_yaw;
        rsp_limb_fk_pose(m, limb, q, &pose, &foot_yaw);
        rsp_ik_result_t r;
        CHECK_EQ_INT(rsp_ik_solve(m, limb, &pose, foot_yaw, &r), 0);
        hist[r.count]++;
        for (int i = 0; i < r.count; i++) {
            const double res = ikn_pose_residual(m, limb, r.sol[i].q, &pose);
            worst_res = fmax(worst_res, res);
            if (rsp_ik_family(m, limb, r.sol[i].q) != r.sol[i].family)
                fam_mismatch++;
        }
        if (!contains(&r, q, 1e-7)) {
            missed_orig++;
            fprintf(stderr, "pose %d (%s): original joints not among %d solutions\n", t,
                    rsp_limb_name(limb), r.count);
        }
        ikn_result_t ref;
        ikn_solve(m, limb, &pose, 16, seed ^ 0x9e3779b97f4a7c15ULL, &ref);
        numeric_total += ref.count;
        for (int i = 0; i < ref.count; i++)
            if (!contains(&r, ref.q[i], 1e-4)) {
                missed_numeric++;
                fprintf(stderr, "pose %d (%s): numeric solution %d not found analytically\n", t,
                        rsp_limb_name(limb), i);
            }
    }
    printf("test_ik: %d poses, worst residual %.3g, numeric reference found %d solutions, "
           "missed: %d original, %d numeric\n", n_poses, worst_res, numeric_total, missed_orig,
           missed_numeric);
    for (int c = 0; c <= RSP_IK_MAX_SOLUTIONS; c++)
        if (hist[c])
            printf("  %2d solutions: %d poses\n", c, hist[c]);
    CHECK(worst_res < 1e-9);
    CHECK_EQ_INT(missed_orig, 0);
    CHECK_EQ_INT(missed_numeric, 0);
    CHECK_EQ_INT(fam_mismatch, 0);
    CHECK(numeric_total > 3 * n_poses); /* the reference is not vacuous */

    /* 2. Nominal stance N1 (docs/model.md sec. 4): 6 solutions, one is N1. */
    {
        rsp_foot_pose_t pose = {{0.60, -0.50, -0.60}, -M_PI / 2, 0.0, 0.0};
        rsp_ik_result_t r;
        CHECK_EQ_INT(rsp_ik_solve(m, RSP_LIMB_FR, &pose, NAN, &r), 0);
        CHECK_EQ_INT(r.count, 6);
        const double n1[7] = {0.0569, 1.8833, 0.0060, -1.9106, 0.2068, 0.0279, 0.0};
        CHECK(contains(&r, n1, 1e-3));
        for (int i = 0; i < r.count; i++) {
            CHECK_NEAR(r.sol[i].q[6], 0.0, 0.0); /* foot_yaw NAN: q7 = 0 */
            CHECK_EQ_INT(r.sol[i].within_limits, rsp_within_limits(m, r.sol[i].q));
            CHECK_EQ_INT(r.sol[i].collision_free, rsp_limb_collision_free(m, RSP_LIMB_FR, r.sol[i].q, 0.0));
            if (ikn_joint_distance(r.sol[i].q, n1) < 1e-3) {
                CHECK_EQ_INT(r.sol[i].within_limits, 1);
                CHECK_EQ_INT(r.sol[i].collision_free, 1);
            }
        }
        /* foot_yaw given: q7 = yaw - foot_yaw. */
        CHECK_EQ_INT(rsp_ik_solve(m, RSP_LIMB_FR, &pose, -M_PI / 2 - 0.3, &r), 0);
        for (int i = 0; i < r.count; i++)
            CHECK_NEAR(r.sol[i].q[6], 0.3, 1e-12);
    }

    /* 3. Mirror rule: the FL/RR/RL solutions of the mirrored pose are the
     * mirrored FR solutions, in the same families. */
    for (int t = 0; t < 200; t++) {
        double q[7];
        test_random_joints(&seed, q);
        rsp_foot_pose_t pf;
        rsp_limb_fk_pose(m, RSP_LIMB_FR, q, &pf, NULL);
        rsp_ik_result_t rf;
        rsp_ik_solve(m, RSP_LIMB_FR, &pf, NAN, &rf);
        for (int limb = 1; limb < 4; limb++) {
            rsp_foot_pose_t pl;
            rsp_mirror_pose((rsp_limb_t)limb, &pf, &pl);
            rsp_ik_result_t rl;
            rsp_ik_solve(m, (rsp_limb_t)limb, &pl, NAN, &rl);
            CHECK_EQ_INT(rl.count, rf.count);
            for (int i = 0; i < rf.count && i < rl.count; i++) {
                double qm[7];
                rsp_mirror_joints((rsp_limb_t)limb, rf.sol[i].q, qm);
                int found = 0;
                for (int k = 0; k < rl.count; k++)
                    if (ikn_joint_distance(rl.sol[k].q, qm) < 1e-9 && rl.sol[k].family == rf.sol[i].family)
                        found = 1;
                CHECK(found);
            }
        }
    }

    /* 4. Tangential (double) roots: move the pose along a line until two
     * solutions merge (the solution count drops by two), bisect to the
     * merge point, and check the solver still returns the double root there,
     * exactly. */
    {
        int found_merge = 0;
        for (int attempt = 0; attempt < 40 && found_merge < 3; attempt++) {
            double q[7];
            for (int j = 0; j < 7; j++)
                q[j] = (2.0 * test_urand(&seed) - 1.0) * 2.0;
            rsp_foot_pose_t p0, p1;
            rsp_limb_fk_pose(m, RSP_LIMB_FR, q, &p0, NULL);
            p1 = p0;
            const double dir[3] = {test_urand(&seed) - 0.5, test_urand(&seed) - 0.5,
                                   test_urand(&seed) - 0.5};
            rsp_ik_result_t r;
            rsp_ik_solve_raw(m, RSP_LIMB_FR, &p0, NAN, &r);
            const int c0 = r.count;
            double lo = 0.0, hi = -1.0;
            for (double s = 0.01; s < 0.6; s += 0.01) {
                for (int i = 0; i < 3; i++)
                    p1.j7[i] = p0.j7[i] + s * dir[i];
                rsp_ik_solve_raw(m, RSP_LIMB_FR, &p1, NAN, &r);
                if (r.count == c0 - 2) {
                    hi = s;
                    break;
                }
                if (r.count != c0)
                    break;
                lo = s;
            }
            if (hi < 0.0)
                continue;
            for (int it = 0; it < 60; it++) {
                const double mid = 0.5 * (lo + hi);
                for (int i = 0; i < 3; i++)
                    p1.j7[i] = p0.j7[i] + mid * dir[i];
                rsp_ik_solve_raw(m, RSP_LIMB_FR, &p1, NAN, &r);
                if (r.count >= c0)
                    lo = mid;
                else
                    hi = mid;
            }
            /* At lo (the side with c0 solutions, within 1e-16 of the merge)
             * two solutions are nearly equal: a double root. */
            for (int i = 0; i < 3; i++)
                p1.j7[i] = p0.j7[i] + lo * dir[i];
            rsp_ik_solve_raw(m, RSP_LIMB_FR, &p1, NAN, &r);
            double closest = 1e9;
            for (int a = 0; a < r.count; a++)
                for (int b = a + 1; b < r.count; b++)
                    closest = fmin(closest, ikn_joint_distance(r.sol[a].q, r.sol[b].q));
            CHECK_MSG(r.count >= c0 - 1, "double root lost at the merge: %d of %d", r.count, c0);
            for (int a = 0; a < r.count; a++)
                CHECK(ikn_pose_residual(m, RSP_LIMB_FR, r.sol[a].q, &p1) < 1e-9);
            CHECK_MSG(closest < 1e-3, "no merging pair at the merge point (closest %g)", closest);
            found_merge++;
        }
        CHECK_MSG(found_merge >= 3, "only %d merge points constructed", found_merge);
    }

    /* 5. Bad input and unreachable poses. */
    {
        rsp_foot_pose_t bad = {{NAN, 0, 0}, 0, 0, 0};
        rsp_ik_result_t r;
        CHECK_EQ_INT(rsp_ik_solve(m, RSP_LIMB_FR, &bad, NAN, &r), RSP_EINVAL);
        CHECK_EQ_INT(r.count, 0);
        rsp_foot_pose_t far = {{3.0, -2.0, -1.0}, 0, 0, 0};
        CHECK_EQ_INT(rsp_ik_solve(m, RSP_LIMB_FR, &far, NAN, &r), 0);
        CHECK_EQ_INT(r.count, 0);
        CHECK_EQ_INT(rsp_ik_solve(m, (rsp_limb_t)7, &far, NAN, &r), RSP_EINVAL);
        rsp_foot_pose_t ok = {{0.6, -0.5, -0.6}, -M_PI / 2, 0, 0};
        CHECK_EQ_INT(rsp_ik_solve(m, RSP_LIMB_FR, &ok, INFINITY, &r), RSP_EINVAL);
    }
    /* 6. A solution next to the wrist singularity (q5 = 2e-5 rad): the
     * analytic joints lost digits there (residual 7.3e-8 m, stress seed 777
     * pose 6374, RR) until the Newton polish of near-singular solutions. */
    {
        const double q0[7] = {-1.6723556740281322, -1.8189764794400607, -0.18405571249147037, -2.4273557531255587,
                              -1.9697574332419443, 1.9317353117421554,  -1.8747009987432159};
        rsp_foot_pose_t pose;
        double fy;
        rsp_limb_fk_pose(m, RSP_LIMB_RR, q0, &pose, &fy);
        rsp_ik_result_t r;
        CHECK_EQ_INT(rsp_ik_solve_raw(m, RSP_LIMB_RR, &pose, fy, &r), 0);
        CHECK_EQ_INT(r.count, 8);
        int near = 0;
        for (int i = 0; i < r.count; i++) {
            CHECK_MSG(ikn_pose_residual(m, RSP_LIMB_RR, r.sol[i].q, &pose) < 1e-9, "solution %d residual %.3g", i,
                      ikn_pose_residual(m, RSP_LIMB_RR, r.sol[i].q, &pose));
            near += fabs(r.sol[i].q[4]) < 1e-4;
        }
        CHECK_EQ_INT(near, 1);
    }
    /* 7. Root pairs hidden next to a branch edge, between two samples where
     * |f| falls at both ends (the stress run's seed 12345: poses t on limb
     * t % 4 from random joints): the near-edge subdivision must see them
     * (tangent_reach in ik_root_search.c; without it these poses lose two
     * solutions each). Counts from the same solver on a 5x finer grid. */
    {
        static const int pose_no[6] = {8315, 17938, 56985, 61890, 77801, 79778};
        static const int count[6] = {10, 6, 12, 10, 10, 10};
        unsigned long long s = 12345;
        for (int t = 0, c = 0; c < 6; t++) {
            double q[7];
            test_random_joints(&s, q);
            if (t != pose_no[c])
                continue;
            const rsp_limb_t limb = (rsp_limb_t)(t % 4);
            rsp_foot_pose_t pose;
            double fy;
            rsp_limb_fk_pose(m, limb, q, &pose, &fy);
            rsp_ik_result_t r;
            CHECK_EQ_INT(rsp_ik_solve_raw(m, limb, &pose, fy, &r), 0);
            CHECK_MSG(r.count == count[c], "stress pose %d: %d solutions, expected %d", t, r.count,
                      count[c]);
            for (int i = 0; i < r.count; i++)
                CHECK(ikn_pose_residual(m, limb, r.sol[i].q, &pose) < 1e-9);
            c++;
        }
    }
    rsp_model_destroy(m);
    return rsp_test_finish("test_ik");
}
