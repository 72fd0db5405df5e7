/* Support regions of a standing or walking robot: the signed distance of the
 * COM or ZMP ground projection to the convex hull of the stance sole centres
 * (positive inside). Both gaits widen the result by the foot radius, which
 * makes the region the hull of the sole discs (Ha & Byl sec. II.B: the ZMP
 * must stay within the 5.5 cm foot radius of the support). */
#ifndef RSP_SUPPORT_POLYGON_H
#define RSP_SUPPORT_POLYGON_H

#ifdef __cplusplus
extern "C" {
#endif

/* n = 1: minus the distance to the point; n = 2: minus the distance to the
 * segment; n = 3 or 4: the signed distance to the convex polygon (points in
 * any order; they must be in convex position). */
double rsp_support_margin(const double (*pts)[2], int n, const double c[2]);

/* Convex hull of n points (Andrew's monotone chain), counter-clockwise,
 * collinear points dropped, into h (room for n + 1); returns its vertex
 * count. pts is sorted in place, by insertion: meant for the few dozen
 * points of a support; nothing is allocated. */
int rsp_convex_hull(double (*pts)[2], int n, double (*h)[2]);

/* Signed distance of c to the convex hull of n (1..64) points in any order
 * and position (positive inside): minus the distance to the point, or to
 * the segment, when the hull is one; -INFINITY for n < 1. pts is sorted in
 * place. */
double rsp_hull_signed_distance(double (*pts)[2], int n, const double c[2]);

#ifdef __cplusplus
}
#endif
#endif
