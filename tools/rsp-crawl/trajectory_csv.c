/* --trajectory-out: the planned crawl sampled every dt (and exactly at the
 * end of every cycle), one row per time, columns t, body_x, body_y, body_z,
 * body_yaw, FR_q1..FR_q7, FL_q1.., RR_q1.., RL_q1.. (SI; body pose in the
 * world, x forward; joints in the model's convention). Replaying it gives
 * the reported speed exactly: body_x advances L in T per cycle. */
#include "trajectory_csv.h"

#include <math.h>
#include <stdio.h>

int crawl_write_csv(const rsp_crawl_plan_t *plan, const char *path, double dt, int cycles)
{
    const double T = rsp_crawl_plan_cycle_time(plan);
    if (!(T > 0.0) || !(dt > 0.0) || cycles < 1)
        return -1;
    FILE *f = fopen(path, "w");
    if (!f)
        return -1;
    static const char *limbs[4] = {"FR", "FL", "RR", "RL"};
    fprintf(f, "t,body_x,body_y,body_z,body_yaw");
    for (int l = 0; l < 4; l++)
        for (int j = 1; j <= 7; j++)
            fprintf(f, ",%s_q%d", limbs[l], j);
    fputc('\n', f);
    const double end = T * cycles;
    const long n = (long)floor(end / dt + 1e-9);
    int rc = 0;
    for (long k = 0; k <= n + 1 && !rc; k++) {
        double t = k * dt;
        if (k == n + 1) {
            if (fabs(n * dt - end) < 1e-12)
                break; /* the grid already ended on T */
            t = end;
        }
        double q[RSP_NUM_JOINTS], body[4];
        if (rsp_crawl_plan_sample(plan, t, q, body, NULL, NULL)) {
            rc = -1;
            break;
        }
        fprintf(f, "%.9f,%.9f,%.9f,%.9f,%.9f", t, body[0], body[1], body[2], body[3]);
        for (int j = 0; j < RSP_NUM_JOINTS; j++)
            fprintf(f, ",%.9f", q[j]);
        fputc('\n', f);
    }
    if (ferror(f))
        rc = -1;
    if (fclose(f) != 0)
        rc = -1;
    return rc;
}
