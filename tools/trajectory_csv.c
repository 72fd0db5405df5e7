/* The gait tools' trajectory CSV writer (trajectory_csv.h). */
#include "trajectory_csv.h"

#include <math.h>
#include <stdio.h>

int trajectory_write_csv(const char *path, double end, double dt, trajectory_sample_fn sample, void *ctx)
{
    if (!path || !sample || !(end > 0.0) || !(dt > 0.0) || !isfinite(end) || !isfinite(dt) || end / dt > 1e9)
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
    const long n = (long)floor(end / dt + 1e-9);
    int rc = 0;
    for (long k = 0; k <= n + 1 && !rc; k++) {
        double t = k * dt;
        if (k == n + 1) {
            if (fabs(n * dt - end) < 1e-12)
                break; /* the grid already ended on the end time */
            t = end;
        }
        double q[28], body[4];
        if (sample(ctx, t, q, body)) {
            rc = -1;
            break;
        }
        fprintf(f, "%.9f,%.9f,%.9f,%.9f,%.9f", t, body[0], body[1], body[2], body[3]);
        for (int j = 0; j < 28; j++)
            fprintf(f, ",%.9f", q[j]);
        fputc('\n', f);
    }
    if (ferror(f))
        rc = -1;
    if (fclose(f) != 0)
        rc = -1;
    return rc;
}
