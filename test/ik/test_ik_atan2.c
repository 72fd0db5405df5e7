/* The IK's vector atan2 (core/src/ik/ik_atan2_kernel.inc), on every path the
 * CPU has, against the C library's: within 6e-16 rad (the kernel is within
 * ~3.4e-16 of the exact value, the library within half an ulp), to
 * relative precision for small angles, and the library's own results for
 * zeros of either sign, infinities and NaN. The points cover every octant
 * and every reduction sector, their boundaries, scales from 1e-300 to
 * 1e300, and every call size up to three vector steps and a partial one. */
#include "../../core/src/ik/ik_branch_eval.h"
#include "rsp_test.h"
#include "support/random_joints.h"

#include <string.h>

enum { NC = 13 };

/* |a - b| in units of the larger of 1e-300 and |b| (relative), and absolute */
static double rel_err(double a, double b)
{
    const double d = fabs(a - b), s = fabs(b);
    return d / (s > 1e-300 ? s : 1e-300);
}

int main(void)
{
    const char *name[3] = {"SSE2", "VEX128", "AVX2"};
    /* tan((2j - 1) pi/32), the sector bounds, and tan(j pi/16) */
    const double bounds[9] = {0.09849140335716425, 0.3033466836073424, 0.5345111359507916,
                              0.8206787908286602, 0.198912367379658,  0.41421356237309503,
                              0.6681786379192989, 1.0, 0.0};
    for (int p = 0; p < 3; p++) {
        if (!ik_kernel_path_available(p)) {
            printf("path %s: not on this CPU or build, skipped\n", name[p]);
            continue;
        }
        unsigned long long seed = 4711;
        double worst_abs = 0.0, worst_rel_small = 0.0;
        long values = 0;
        for (int r = 0; r < 30000; r++) {
            const int n = 1 + r % NC;
            double y[NC], x[NC], a[NC];
            for (int i = 0; i < n; i++) {
                const double u = test_urand(&seed), ang = (2.0 * test_urand(&seed) - 1.0) * M_PI;
                const double scale = pow(10.0, 600.0 * test_urand(&seed) - 300.0);
                if (r % 4 == 0) {
                    /* on a sector bound or octant edge, in any octant, to
                     * within a few ulp */
                    const double b = bounds[(int)(9.0 * u) % 9] * (1.0 + 4e-16 * (test_urand(&seed) - 0.5));
                    const int oct = (int)(8.0 * test_urand(&seed));
                    double yy = b, xx = 1.0;
                    if (oct & 1) {
                        yy = 1.0;
                        xx = b;
                    }
                    y[i] = (oct & 2 ? -yy : yy) * scale;
                    x[i] = (oct & 4 ? -xx : xx) * scale;
                } else if (r % 4 == 1) {
                    /* small angles: y tiny against x */
                    y[i] = (u - 0.5) * pow(10.0, -12.0 * test_urand(&seed)) * scale;
                    x[i] = (ang > 0.0 ? 1.0 : -1.0) * scale;
                } else {
                    y[i] = sin(ang) * scale;
                    x[i] = cos(ang) * scale;
                }
            }
            ik_atan2_n_on(p, n, y, x, a);
            for (int i = 0; i < n; i++) {
                const double ref = atan2(y[i], x[i]), e = fabs(a[i] - ref);
                values++;
                if (e > worst_abs)
                    worst_abs = e;
                if (fabs(ref) < 0.1 && rel_err(a[i], ref) > worst_rel_small)
                    worst_rel_small = rel_err(a[i], ref);
                if (!(e <= 6e-16))
                    CHECK_MSG(0, "%s: atan2(%a, %a) = %a, library %a", name[p], y[i], x[i], a[i], ref);
            }
        }
        printf("path %s: %ld values, largest difference from the library %.3g rad, relative "
               "below 0.1 rad %.3g\n",
               name[p], values, worst_abs, worst_rel_small);
        CHECK(worst_abs <= 6e-16);
        CHECK(worst_rel_small <= 6e-16);
        /* the library's special cases, bit for bit (signs of zero included) */
        const double sy[14] = {0.0, -0.0, 0.0, -0.0, 1.0, -1.0, 1.0, -1.0, 0.0, -0.0,
                               INFINITY, 1.0, NAN, 2.0};
        const double sx[14] = {1.0, 1.0, -1.0, -1.0, 0.0, 0.0, -0.0, -0.0, 0.0, -0.0,
                               -INFINITY, INFINITY, 1.0, NAN};
        for (int n = 1; n <= 14; n++) {
            double a[14];
            ik_atan2_n_on(p, n, sy, sx, a);
            for (int i = 0; i < n; i++) {
                const double ref = atan2(sy[i], sx[i]);
                const int same = isnan(ref) ? isnan(a[i]) : memcmp(&a[i], &ref, sizeof ref) == 0;
                CHECK_MSG(same, "%s: atan2(%g, %g) = %a, library %a", name[p], sy[i], sx[i], a[i], ref);
            }
        }
    }
    return rsp_test_finish("test_ik_atan2");
}
