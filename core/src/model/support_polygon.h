/* Support regions of a standing or walking robot: the signed distance of the
 * COM or ZMP ground projection to the convex hull of the stance sole centres
 * (positive inside). Both gaits widen the result by the foot radius, which
 * makes the region the hull of the sole discs (Ha & Byl sec. II.B: the ZMP
 * must stay within the 5.5 cm foot radius of the support). */
#ifndef RSP_SUPPORT_POLYGON_H
#define RSP_SUPPORT_POLYGON_H

/* n = 1: minus the distance to the point; n = 2: minus the distance to the
 * segment; n = 3 or 4: the signed distance to the convex polygon (points in
 * any order; they must be in convex position). */
double rsp_support_margin(const double (*pts)[2], int n, const double c[2]);

#endif
