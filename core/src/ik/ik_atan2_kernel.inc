/* atan2 of n pairs, VW at a time (included by ik_branch_eval.c once per
 * vector width; ATAN2_KERNEL: function name); the joint angles of the IK
 * (Ha & Byl sec. I.B: six joints per solution from the geometric
 * construction). Branch-free, as the octant of a joint is unpredictable,
 * with one division per vector step. (y, x) is reduced by octant to
 * mn / mx in [0, 1], then by the nearest of five angles hi_j (j = 0..4, by
 * comparing mn with tan((2j - 1) pi/32) mx):
 *   atan(mn / mx) = hi_j + atan(t),  t = (mn - T_j mx) / (mx + T_j mn),
 * with T_j a double near tan(j pi/16) (j = 4: tan(15 pi/64)) chosen so
 * that atan(T_j) lies within 1e-22 of the double hi_j (Gal's accurate
 * tables; found by a search over the doubles next to tan(j pi/16)). So
 * |t| <= tan(pi/32), the reduction is exact but for the rounding of
 * T_j mx, and the Taylor series of atan to t^15 leaves 5e-19. The result
 * is within 3.4e-16 rad of the exact value (2e7 random pairs per path), small
 * angles to relative precision (hi_0 = T_0 = 0); zeros, infinities and NaN
 * go to the library, and y's sign bit gives atan2(-0, x < 0) = -pi as
 * there (test_ik_atan2). The former reduction to [0, 0.66] with Cephes'
 * rational approximation took two dependent divisions and ~50 % more
 * operations: this is ~35 % faster here. */
/* Lanes of one vector step: the octant reduction of (y, x) to mn / mx in
 * [0, 1], with the masks of the octant. */
#define ATAN2_REDUCE()                                                                           \
    VD vy = {0}, vx = {0};                                                                       \
    vx += 1.0;                                                                                   \
    if (m == VW) { /* whole vectors: no store-forwarding stall */                                \
        memcpy(&vy, y + i0, sizeof vy);                                                          \
        memcpy(&vx, x + i0, sizeof vx);                                                          \
    } else                                                                                       \
        for (int l = 0; l < m; l++) {                                                            \
            vy[l] = y[i0 + l];                                                                   \
            vx[l] = x[i0 + l];                                                                   \
        }                                                                                        \
    const VD zero = {0};                                                                         \
    __typeof__(vx > zero) absm = vx > zero; /* lane type; all bits but the sign: */              \
    absm = absm * 0 + 0x7fffffffffffffffLL;                                                      \
    const VD fx = V_AND(absm, vx), fy = V_AND(absm, vy);                                         \
    const __typeof__(fx > zero) swap = fy > fx;                                                  \
    const VD mx = V_SEL(swap, fy, fx), mn = V_SEL(swap, fx, fy)

KERNEL_ATTR static void ATAN2_KERNEL(int n, const double *y, const double *x, double *out)
{
    /* Two passes, the division in the first: one step of the whole chain
     * is latency-bound and longer than the reorder window holds. */
    double tb[96], hb[96];
    for (int c0 = 0; c0 < n; c0 += 96) {
        const int nc = n - c0 < 96 ? n - c0 : 96;
        for (int i0 = c0; i0 < c0 + nc; i0 += VW) {
            const int m = c0 + nc - i0 < VW ? c0 + nc - i0 : VW;
            ATAN2_REDUCE();
            /* the sector j: how many of the bounds tan((2j - 1) pi/32) mn / mx exceeds */
            const __typeof__(fx > zero) s1 = mn > 0x1.936bb8c5b2da2p-4 * mx;
            const __typeof__(fx > zero) s2 = mn > 0x1.36a08355c63dcp-2 * mx;
            const __typeof__(fx > zero) s3 = mn > 0x1.11ab7190834ebp-1 * mx;
            const __typeof__(fx > zero) s4 = mn > 0x1.a43002ae4284fp-1 * mx;
            VD T = V_AND(s1, zero + 0x1.975f5e0548a97p-3), hi = V_AND(s1, zero + 0x1.921fb54438cb0p-3);
            T = V_SEL(s2, zero + 0x1.a827999ff6f26p-2, T);
            hi = V_SEL(s2, zero + 0x1.921fb54464f54p-2, hi);
            T = V_SEL(s3, zero + 0x1.561b82abc5a71p-1, T);
            hi = V_SEL(s3, zero + 0x1.2d97c7f3628bbp-1, hi);
            T = V_SEL(s4, zero + 0x1.d00cbc7347c75p-1, T);
            hi = V_SEL(s4, zero + 0x1.78fdb9efdd20cp-1, hi);
            const VD t = (mn - T * mx) / (mx + T * mn);
            memcpy(tb + (i0 - c0), &t, sizeof t);
            memcpy(hb + (i0 - c0), &hi, sizeof hi);
        }
        for (int i0 = c0; i0 < c0 + nc; i0 += VW) {
            const int m = c0 + nc - i0 < VW ? c0 + nc - i0 : VW;
            ATAN2_REDUCE();
            (void)mn; /* the first pass's */
            VD t, hi;
            memcpy(&t, tb + (i0 - c0), sizeof t);
            memcpy(&hi, hb + (i0 - c0), sizeof hi);
            /* atan(t) = t + t z P(z), P the series' terms -1/3 .. -1/15 in
             * Estrin's order (shorter chain than Horner's) */
            const VD z = t * t, z2 = z * z, z4 = z2 * z2;
            const VD P = ((-1.0 / 3 + 1.0 / 5 * z) + z2 * (-1.0 / 7 + 1.0 / 9 * z)) +
                         z4 * ((-1.0 / 11 + 1.0 / 13 * z) + z2 * (-1.0 / 15));
            /* The octant: a = atan(mn / mx) becomes pi/2 - a (swap), then
             * pi minus that (x < 0), then negated (y < 0); together
             * sy (K + sg a), sg = -1 for swap xor (x < 0), K = 0, pi/2 or
             * pi, its rounding remainder Kl added to the small part. */
            const __typeof__(fx > zero) nx = vx < zero;
            /* sy: y's sign bit, so that atan2(-0, x < 0) = -pi as in the library */
            const __typeof__(fx > zero) sg = (swap ^ nx) & ~absm, sy = (__typeof__(fx > zero))vy & ~absm;
            const VD K = V_SEL(swap, zero + 0x1.921fb54442d18p+0, V_AND(nx, zero + 0x1.921fb54442d18p+1));
            const VD Kl = V_SEL(swap, zero + 0x1.1a62633145c07p-54, V_AND(nx, zero + 0x1.1a62633145c07p-53));
            const VD r = t + ((t * z) * P + (VD)((__typeof__(fx > zero))Kl ^ sg));
            const VD a = (VD)((__typeof__(fx > zero))((VD)((__typeof__(fx > zero))(hi + r) ^ sg) + K) ^ sy);
            const __typeof__(fx > zero) special = ~((mx > zero) & (mx < zero + INFINITY));
            if (m == VW && !any_lane(special)) {
                memcpy(out + i0, &a, sizeof a);
                continue;
            }
            for (int l = 0; l < m; l++)
                out[i0 + l] = special[l] ? atan2(vy[l], vx[l]) : a[l];
        }
    }
}
#undef ATAN2_REDUCE
