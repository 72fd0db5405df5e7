/* atan2 of n pairs, VW at a time (included by ik_branch_eval.c once per
 * vector width; ATAN2_KERNEL: function name). Branch-free, as the octant of
 * a joint is unpredictable, and with two divisions per vector instead of
 * three per value: reduction to [0, 1] by octant, then the rational
 * approximation of atan on [0, 0.66] and of pi/4 + atan((t-1)/(t+1))
 * above, coefficients from Cephes atan.c (S. L. Moshier), to 2 ulp; the pi
 * constants carry their rounding remainders. (t-1)/(t+1) is formed as
 * (mn-mx)/(mn+mx), one rounding fewer. Zeros, infinities and NaN go to the
 * library. */
/* Lanes of one vector step: the octant reduction of (y, x) to mn / mx in
 * [0, 1] (or (mn-mx)/(mn+mx) when big). */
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
    const VD mx = V_AND(swap, fy) + V_AND(~swap, fx), mn = V_AND(swap, fx) + V_AND(~swap, fy);  \
    const __typeof__(fx > zero) big = mn > 0.66 * mx

KERNEL_ATTR static void ATAN2_KERNEL(int n, const double *y, const double *x, double *out)
{
    /* Two passes, each short enough for several vector steps to be in
     * flight at once: one step of the whole chain (two dependent
     * divisions, then the polynomials) is latency-bound. */
    double tb[96];
    for (int c0 = 0; c0 < n; c0 += 96) {
        const int nc = n - c0 < 96 ? n - c0 : 96;
        for (int i0 = c0; i0 < c0 + nc; i0 += VW) {
            const int m = c0 + nc - i0 < VW ? c0 + nc - i0 : VW;
            ATAN2_REDUCE();
            const VD t = (mn - V_AND(big, mx)) / (V_AND(big, mn) + mx);
            memcpy(tb + (i0 - c0), &t, sizeof t);
        }
        for (int i0 = c0; i0 < c0 + nc; i0 += VW) {
            const int m = c0 + nc - i0 < VW ? c0 + nc - i0 : VW;
            ATAN2_REDUCE();
            VD t;
            memcpy(&t, tb + (i0 - c0), sizeof t);
            const VD z = t * t;
            const VD p = (((-8.750608600031904122785e-1 * z - 1.615753718733365076637e1) * z -
                           7.500855792314704667340e1) * z - 1.228866684490136173410e2) * z -
                         6.485021904942025371773e1;
            const VD q = ((((z + 2.485846490142306297962e1) * z + 1.650270098316988542046e2) * z +
                           4.328810604912902668951e2) * z + 4.853903996359136964868e2) * z +
                         1.945506571482613964425e2;
            VD a = V_AND(big, zero + M_PI_4) +
                   (t + (t * (z * p / q) + V_AND(big, zero + 0.5 * 6.123233995736765886130e-17)));
            a = V_AND(swap, (M_PI_2 - a) + 6.123233995736765886130e-17) + V_AND(~swap, a);
            const __typeof__(fx > zero) nx = vx < zero, ny = vy < zero;
            a = V_AND(nx, (M_PI - a) + 1.2246467991473532e-16) + V_AND(~nx, a);
            a = V_AND(ny, -a) + V_AND(~ny, a);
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
