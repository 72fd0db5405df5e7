/* Support regions (rsp_support_polygon.h). */
#include "rsp/rsp_support_polygon.h"

#include <math.h>

static double segment_distance(const double a[2], const double b[2], const double c[2])
{
    const double ex = b[0] - a[0], ey = b[1] - a[1], l2 = ex * ex + ey * ey;
    double s = l2 > 0.0 ? ((c[0] - a[0]) * ex + (c[1] - a[1]) * ey) / l2 : 0.0;
    s = s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);
    return hypot(c[0] - a[0] - s * ex, c[1] - a[1] - s * ey);
}

double rsp_support_margin(const double (*pts)[2], int n, const double c[2])
{
    if (n == 1)
        return -hypot(c[0] - pts[0][0], c[1] - pts[0][1]);
    if (n == 2)
        return -segment_distance(pts[0], pts[1], c);
    /* Order the (<= 4) points by angle about their centroid: the feet form
     * a convex polygon in every stance here, and a reflex corner would show
     * up as a negative edge distance. */
    double cx = 0.0, cy = 0.0, ang[4];
    int idx[4];
    if (n > 4)
        n = 4;
    for (int i = 0; i < n; i++) {
        cx += pts[i][0] / n;
        cy += pts[i][1] / n;
    }
    for (int i = 0; i < n; i++) {
        ang[i] = atan2(pts[i][1] - cy, pts[i][0] - cx);
        idx[i] = i;
    }
    for (int i = 1; i < n; i++)
        for (int j = i; j > 0 && ang[idx[j]] < ang[idx[j - 1]]; j--) {
            const int t = idx[j];
            idx[j] = idx[j - 1];
            idx[j - 1] = t;
        }
    double m = INFINITY;
    for (int i = 0; i < n; i++) {
        const double *a = pts[idx[i]], *b = pts[idx[(i + 1) % n]];
        const double ex = b[0] - a[0], ey = b[1] - a[1], len = sqrt(ex * ex + ey * ey);
        if (!(len > 0.0))
            continue;
        /* counter-clockwise order: inside is to the left */
        m = fmin(m, (ex * (c[1] - a[1]) - ey * (c[0] - a[0])) / len);
    }
    return m;
}

static double cross2(const double o[2], const double a[2], const double b[2])
{
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}

int rsp_convex_hull(double (*pts)[2], int n, double (*h)[2])
{
    for (int i = 1; i < n; i++) /* insertion sort by x, then y: n is small, nothing allocated */
        for (int j = i; j > 0 && (pts[j][0] < pts[j - 1][0] ||
                                  (pts[j][0] == pts[j - 1][0] && pts[j][1] < pts[j - 1][1]));
             j--) {
            const double t0 = pts[j][0], t1 = pts[j][1];
            pts[j][0] = pts[j - 1][0];
            pts[j][1] = pts[j - 1][1];
            pts[j - 1][0] = t0;
            pts[j - 1][1] = t1;
        }
    int k = 0;
    for (int i = 0; i < n; i++) {
        while (k >= 2 && cross2(h[k - 2], h[k - 1], pts[i]) <= 0.0)
            k--;
        h[k][0] = pts[i][0];
        h[k][1] = pts[i][1];
        k++;
    }
    for (int i = n - 2, lo = k + 1; i >= 0; i--) {
        while (k >= lo && cross2(h[k - 2], h[k - 1], pts[i]) <= 0.0)
            k--;
        h[k][0] = pts[i][0];
        h[k][1] = pts[i][1];
        k++;
    }
    return k > 1 ? k - 1 : k;
}

double rsp_hull_signed_distance(double (*pts)[2], int n, const double c[2])
{
    if (n < 1)
        return -INFINITY;
    if (n > 64)
        n = 64;
    double h[65][2];
    const int nh = rsp_convex_hull(pts, n, h);
    if (nh <= 1 || (nh == 2 && h[0][0] == h[1][0] && h[0][1] == h[1][1]))
        return -hypot(c[0] - h[0][0], c[1] - h[0][1]);
    if (nh == 2)
        return -segment_distance(h[0], h[1], c);
    double inside = INFINITY, outside = INFINITY;
    int out = 0;
    for (int i = 0; i < nh; i++) {
        const double *a = h[i], *b = h[(i + 1) % nh];
        const double ex = b[0] - a[0], ey = b[1] - a[1], len = hypot(ex, ey);
        const double sd = (ex * (c[1] - a[1]) - ey * (c[0] - a[0])) / len; /* ccw: inside to the left */
        out |= sd < 0.0;
        inside = fmin(inside, sd);
        outside = fmin(outside, segment_distance(a, b, c));
    }
    return out ? -outside : inside;
}
