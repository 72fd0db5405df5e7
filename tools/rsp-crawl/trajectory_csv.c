/* --trajectory-out of rsp-crawl: the planned crawl through the shared CSV
 * writer (columns in ../trajectory_csv.h). Replaying it gives the reported
 * speed exactly: body_x advances L in T per cycle. */
#include "trajectory_csv.h"

/* The shared writer; named by its path since this directory's header has the
 * same name. */
#include "../trajectory_csv.h"

_Static_assert(RSP_NUM_JOINTS == 28, "the CSV has 28 joint columns");

static int sample_crawl(void *ctx, double t, double q[28], double body[4])
{
    return rsp_crawl_plan_sample((const rsp_crawl_plan_t *)ctx, t, q, body, NULL, NULL) ? -1 : 0;
}

int crawl_write_csv(const rsp_crawl_plan_t *plan, const char *path, double dt, int cycles)
{
    const double T = rsp_crawl_plan_cycle_time(plan);
    if (!(T > 0.0) || !(dt > 0.0) || cycles < 1)
        return -1;
    return trajectory_write_csv(path, T * cycles, dt, sample_crawl, (void *)plan);
}
