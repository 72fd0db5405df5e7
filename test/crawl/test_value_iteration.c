/* Value iteration (eq. (3)): on a small mesh it gives exactly Dijkstra's
 * values; the policy path descends to the goal; mesh building is
 * deterministic and independent of the thread count; bad parameters are
 * rejected with a reason. */
#include "rsp/rsp_value_iteration.h"
#include "rsp_test.h"
#include "support/default_model.h"

#include <string.h>

static void small_params(rsp_vi_params_t *p, int threads)
{
    rsp_vi_params_default(p);
    p->family = 3;
    p->x = (rsp_vi_axis_t){0.20, 0.04, 11};
    p->y = (rsp_vi_axis_t){-0.53, 0.04, 3};
    p->z.count = 2;
    p->yaw_count = 12;
    p->n_radii = 2;
    p->max_dyaw = 1;
    p->threads = threads;
}

int main(void)
{
    rsp_model_t *m = test_default_model();
    CHECK(m != NULL);
    if (!m)
        return rsp_test_finish("test_value_iteration");
    rsp_err_t err;
    rsp_vi_params_t p;
    small_params(&p, 2);
    rsp_vi_mesh_t *M = NULL;
    CHECK_EQ_INT(rsp_vi_mesh_build(m, &p, &M, &err), 0);
    if (!M)
        return rsp_test_finish("test_value_iteration");
    const int n = rsp_vi_state_count(M);
    CHECK_EQ_INT(n, 11 * 3 * 2 * 12);
    CHECK(rsp_vi_valid_count(M) > 50);
    CHECK(rsp_vi_edge_count(M) > 500);
    CHECK_EQ_INT(rsp_vi_action_count(M), 2 * 8 * 3 * 3 + 2);
    printf("mesh: %d states, %d valid, %llu edges\n", n, rsp_vi_valid_count(M),
           (unsigned long long)rsp_vi_edge_count(M));

    /* Same mesh with one thread: identical edges. */
    {
        rsp_vi_params_t p1;
        small_params(&p1, 1);
        rsp_vi_mesh_t *M1 = NULL;
        CHECK_EQ_INT(rsp_vi_mesh_build(m, &p1, &M1, &err), 0);
        int same = M1 && rsp_vi_edge_count(M1) == rsp_vi_edge_count(M);
        for (int s = 0; same && s < n; s++) {
            const int32_t *t0, *t1;
            const float *c0, *c1;
            const int k0 = rsp_vi_edges(M, s, &t0, &c0), k1 = rsp_vi_edges(M1, s, &t1, &c1);
            same = k0 == k1 && (k0 == 0 || (!memcmp(t0, t1, sizeof *t0 * (size_t)k0) &&
                                            !memcmp(c0, c1, sizeof *c0 * (size_t)k0)));
        }
        CHECK(same);
        rsp_vi_mesh_destroy(M1);
    }
    /* Edge costs are the segment rule: largest joint change / v_max. */
    {
        int ok = 1, checked = 0;
        for (int s = 0; s < n && checked < 200; s++) {
            const int32_t *t;
            const float *c;
            const int k = rsp_vi_edges(M, s, &t, &c);
            for (int i = 0; i < k; i++, checked++) {
                const double *a = rsp_vi_state_joints(M, s), *b = rsp_vi_state_joints(M, t[i]);
                double d = 0;
                for (int j = 0; j < 7; j++)
                    d = fmax(d, fabs(a[j] - b[j]));
                ok &= fabsf(c[i] - (float)(d / p.v_max)) == 0.0f && rsp_vi_state_valid(M, t[i]);
            }
        }
        CHECK(ok && checked > 0);
    }

    /* VI against Dijkstra, for a few goals: exactly equal. */
    rsp_vi_solution_t *S = NULL;
    CHECK_EQ_INT(rsp_vi_solution_create(M, &S, &err), 0);
    double *dj = malloc(sizeof(double) * (size_t)n);
    int goals = 0;
    for (int g = 0; g < n && goals < 4; g += 37) {
        if (!rsp_vi_state_valid(M, g))
            continue;
        goals++;
        CHECK_EQ_INT(rsp_vi_solve(M, g, 100000, S, &err), 0);
        CHECK_EQ_INT(rsp_vi_dijkstra(M, g, dj, &err), 0);
        int equal = 1, finite = 0;
        for (int s = 0; s < n; s++) {
            equal &= (S->value[s] == dj[s]) || (isinf(S->value[s]) && isinf(dj[s]));
            finite += isfinite(dj[s]);
        }
        CHECK_MSG(equal, "goal %d: VI and Dijkstra values differ", g);
        CHECK_EQ_INT(S->reachable, finite);
        CHECK(S->iterations > 1);
        CHECK_NEAR(S->value[g], 0.0, 0.0);
        printf("goal %d: %d sweeps, %d states reach it\n", g, S->iterations, S->reachable);
        /* The policy descends to the goal and its steps add up to the value. */
        int32_t path[4096];
        int bad = 0;
        for (int s = 0; s < n; s++) {
            if (!isfinite(S->value[s]) || s == g)
                continue;
            const int k = rsp_vi_extract_path(S, s, path, 4096);
            if (k < 2 || path[k - 1] != g) {
                bad++;
                continue;
            }
            double sum = 0.0;
            for (int i = k - 2; i >= 0; i--) {
                const int32_t *t;
                const float *c;
                const int ne = rsp_vi_edges(M, path[i], &t, &c);
                double ce = NAN;
                for (int e = 0; e < ne; e++)
                    if (t[e] == path[i + 1])
                        ce = c[e];
                sum = (double)ce + sum;
                if (!(S->value[path[i + 1]] < S->value[path[i]]))
                    bad++;
            }
            if (sum != S->value[s])
                bad++;
        }
        CHECK_EQ_INT(bad, 0);
    }
    CHECK(goals == 4);
    /* A non-converged run says so. */
    int g0 = -1;
    for (int s = 0; s < n && g0 < 0; s++)
        if (rsp_vi_state_valid(M, s))
            g0 = s;
    CHECK_EQ_INT(rsp_vi_solve(M, g0, 1, S, &err), RSP_ENOCONVERGE);
    /* An invalid goal is rejected. */
    int inv = -1;
    for (int s = 0; s < n && inv < 0; s++)
        if (!rsp_vi_state_valid(M, s))
            inv = s;
    CHECK(inv >= 0);
    CHECK_EQ_INT(rsp_vi_solve(M, inv, 100, S, &err), RSP_EINVAL);
    CHECK(strstr(err.message, "not a VALID") != NULL);
    /* Nearest-state lookup. */
    {
        double c[4];
        rsp_vi_state_coords(M, 100, c);
        CHECK_EQ_INT(rsp_vi_nearest_state(M, c[0] + 0.01, c[1] - 0.01, c[2], c[3] + 0.1), 100);
        CHECK_EQ_INT(rsp_vi_nearest_state(M, 5.0, c[1], c[2], c[3]), -1);
    }
    free(dj);
    rsp_vi_solution_destroy(S);
    rsp_vi_mesh_destroy(M);

    /* Bad parameters. */
    rsp_vi_params_t b;
    small_params(&b, 1);
    b.z.min += 0.01;
    CHECK_EQ_INT(rsp_vi_mesh_build(m, &b, &M, &err), RSP_EINVAL);
    CHECK(strstr(err.message, "ground_z + H") != NULL);
    small_params(&b, 1);
    b.v_max = NAN;
    CHECK_EQ_INT(rsp_vi_mesh_build(m, &b, &M, &err), RSP_EINVAL);
    small_params(&b, 1);
    b.family = 9;
    CHECK_EQ_INT(rsp_vi_mesh_build(m, &b, &M, &err), RSP_EINVAL);
    small_params(&b, 1);
    b.radii[0] = -1;
    CHECK_EQ_INT(rsp_vi_mesh_build(m, &b, &M, &err), RSP_EINVAL);
    small_params(&b, 1);
    b.x.count = 0;
    CHECK_EQ_INT(rsp_vi_mesh_build(m, &b, &M, &err), RSP_EINVAL);
    rsp_model_destroy(m);
    return rsp_test_finish("test_value_iteration");
}
