/* The paper's "3rd" and "8th" families (RSP_IK_PAPER_*_FAMILY) follow from
 * the workspace study. The default study (0.025 m, 10 deg) takes ~10 s; this
 * re-derives the mapping on the coarser grid of docs/workspace.md's
 * sensitivity table (0.05 m, 5 deg), which ranks the same pair first. */
#include "rsp/rsp_workspace.h"
#include "rsp_test.h"
#include "support/default_model.h"

int main(void)
{
    rsp_model_t *m = test_default_model();
    CHECK(m != NULL);
    if (!m)
        return rsp_test_finish("test_paper_families");
    rsp_workspace_params_t wp;
    rsp_workspace_params_default(&wp);
    wp.step = 0.05;
    wp.yaw_step = 5.0 * M_PI / 180.0;
    wp.map_enabled = 0;
    rsp_workspace_study_t *st = NULL;
    rsp_err_t err;
    CHECK_EQ_INT(rsp_workspace_run(m, &wp, NULL, NULL, &st, &err), 0);
    if (st) {
        printf("ranking by volume:");
        for (int i = 0; i < RSP_IK_NUM_FAMILIES; i++)
            printf(" %d", st->ranking[i]);
        printf("; paper 3rd = %d, 8th = %d\n", st->paper_3rd_family, st->paper_8th_family);
        CHECK_EQ_INT(st->paper_3rd_family, RSP_IK_PAPER_3RD_FAMILY);
        CHECK_EQ_INT(st->paper_8th_family, RSP_IK_PAPER_8TH_FAMILY);
        /* Both contain the nominal stance, and the 8th swings faster. */
        const rsp_workspace_family_t *f3 = &st->fam[RSP_IK_PAPER_3RD_FAMILY - 1];
        const rsp_workspace_family_t *f8 = &st->fam[RSP_IK_PAPER_8TH_FAMILY - 1];
        CHECK(f3->contains_nominal && f8->contains_nominal);
        CHECK(f8->swing_speed > f3->swing_speed);
        rsp_workspace_free(st);
    }
    rsp_model_destroy(m);
    return rsp_test_finish("test_paper_families");
}
