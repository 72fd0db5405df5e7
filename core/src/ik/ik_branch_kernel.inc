/* Body of the IK branch kernel, included by ik_branch_eval.c once per
 * vector width (VD: vector type of VW doubles, KERNEL: function name) and
 * edge handling (KERNEL_EDGES: honour out->edge; a separate instance, as
 * the few edge samples would cost every other step ~10 %). */
KERNEL_ATTR static void KERNEL(const ik_setup_t *k, int n, const double *c, const double *s,
                                const ik_eval_out_t *out)
{
    /* The pose constants, pre-broadcast (ik_setup_t.kv): used as memory
     * operands, without a broadcast per use and step (about an eighth of
     * the kernel's instructions). */
#define KV(i) ((VD)(*(const VDA *)(const void *)k->kv[i]))
    for (int i0 = 0; i0 < n; i0 += VW) {
        const int m = n - i0 < VW ? n - i0 : VW;
        VD cp = {0}, sp = {0};
        cp += 1.0;
        if (m == VW) {
            memcpy(&cp, c + i0, sizeof cp);
            memcpy(&sp, s + i0, sizeof sp);
        } else {
            for (int l = 0; l < m; l++) {
                cp[l] = c[i0 + l];
                sp[l] = s[i0 + l];
            }
        }
        const VD zero = {0}, one = zero + 1.0;
        const VD dA0 = KV(IK_KV_P0X) + cp * KV(IK_KV_P1X) + sp * KV(IK_KV_P2X);
        const VD dA1 = KV(IK_KV_P0Y) + cp * KV(IK_KV_P1Y) + sp * KV(IK_KV_P2Y);
        const VD e60 = KV(IK_KV_Q0X) - cp * KV(IK_KV_Q1X) - sp * KV(IK_KV_Q2X);
        const VD e61 = KV(IK_KV_Q0Y) - cp * KV(IK_KV_Q1Y) - sp * KV(IK_KV_Q2Y);
        /* d/dphi of d_A and e_6 */
        const VD gA0 = -sp * KV(IK_KV_P1X) + cp * KV(IK_KV_P2X);
        const VD gA1 = -sp * KV(IK_KV_P1Y) + cp * KV(IK_KV_P2Y);
        const VD g60 = sp * KV(IK_KV_Q1X) - cp * KV(IK_KV_Q2X);
        const VD g61 = sp * KV(IK_KV_Q1Y) - cp * KV(IK_KV_Q2Y);
        const VD h2 = dA0 * dA0 + dA1 * dA1, k2 = e60 * e60 + e61 * e61;
        const VD h2d = 2.0 * (dA0 * gA0 + dA1 * gA1), k2d = 2.0 * (e60 * g60 + e61 * g61);
        /* Lanes at a located edge (out->edge): that discriminant is 0. */
        VD disc1 = h2 - KV(IK_KV_ELL2), disc2 = k2 - KV(IK_KV_AX2);
#if KERNEL_EDGES
        /* Lane masks (constant lane indices, so no round trip through
         * memory; most steps hold no edge). */
        __typeof__(h2 > zero) on1 = h2 > h2, on2 = on1; /* all false */
        /* Most steps hold no edge: one load of the VW marks tells. */
        unsigned char em[VW] = {0};
        memcpy(em, out->edge + i0, (size_t)m);
        uint32_t ew = 0;
        memcpy(&ew, em, sizeof em < sizeof ew ? sizeof em : sizeof ew);
        const int any_edge = ew != 0;
        if (any_edge) {
            for (int l = 0; l < VW; l++) {
                on1[l] = -(long)(em[l] == 1);
                on2[l] = -(long)(em[l] == 2);
            }
            disc1 = V_AND(~on1, disc1);
            disc2 = V_AND(~on2, disc2);
        }
#endif
        /* Where no branch exists f is never looked at (about half the
         * circle): skip four such points at once. The wide margin keeps
         * branch edges evaluated, whose discriminant may be slightly below 0. */
        const __typeof__(h2 > zero) exists = (disc1 > -1e-3 * KV(IK_KV_ELL2)) & (disc2 > -1e-3 * KV(IK_KV_AX2));
        /* Each result goes straight to its row (a whole vector, or lane by
         * lane in a partial step, single-point calls among them), not
         * through a result array on the stack: on Zen 1, which splits ymm
         * loads and stores in halves, the kernel is bound by its memory
         * operations (constants, spills, results) more than by its
         * arithmetic, and the no-branch steps take a third less time. */
#define PUT(dst, v)                                                                              \
    do {                                                                                         \
        const VD pv_ = (v);                                                                      \
        if (m == VW)                                                                             \
            memcpy((dst) + i0, &pv_, sizeof pv_);                                                \
        else                                                                                     \
            for (int l = 0; l < m; l++)                                                          \
                memcpy((dst) + i0 + l, (const double *)&pv_ + l, sizeof(double));              \
    } while (0)
        PUT(out->disc1, disc1);
        PUT(out->disc2, disc2);
        if (!any_lane(exists)) {
            for (int br = 0; br < 4; br++) {
                PUT(out->f[br], zero);
                PUT(out->df[br], zero);
            }
            if (out->bits)
                PUT((double *)(void *)out->bits, zero);
        } else {
        /* The square roots and the division first: their latency then
         * overlaps the products below (GCC keeps the source order). */
        const VD D1 = V_AND(disc1 > zero, disc1), D2 = V_AND(disc2 > zero, disc2);
        VD r1, r2;
        for (int l = 0; l < VW; l++) {
            r1[l] = sqrt(D1[l]);
            r2[l] = sqrt(D2[l]);
        }
        const __typeof__(r1 > zero) p1 = r1 > zero, p2 = r2 > zero;
        /* r' = D'/(2r), 0 where r = 0 (the divisor is made 1 there). */
        /* One division for 1/r1, 1/r2 and 1/(h^2 k^2) (each r taken as 1
         * where it is 0): a third of the divider's time. */
        const VD r1n = r1 + V_AND(~p1, one), r2n = r2 + V_AND(~p2, one), H = h2 * k2;
        const VD q = 1.0 / (r1n * r2n * H), qH = q * H;
        /* a = d_A.w_A, b = perp(d_A).w_A, c = e_6.w_6, d = perp(e_6).w_6
         * with perp(x) = (-x1, x0); d_A.e_A = a - h^2, e_6.d_6 = c - k^2;
         * u = C d_A, v = C perp(d_A); m_ij = (e_6 or perp e_6) . (u or v).
         * From (d - ay y2).(e - ax x4) with y2 = (ay d_A + s r1 perp d_A)/h^2
         * and x4 = (ax e_6 + w r2 perp e_6)/k^2, times h^2 k^2. Ordered by
         * the A's, the u terms (A0, A2) before the v terms (A1, A3): fewer
         * intermediates are alive at once, so fewer spills (bench ~2 %). */
        const VD wA0 = KV(IK_KV_WAX), wA1 = KV(IK_KV_WAY), w60 = KV(IK_KV_W6X), w61 = KV(IK_KV_W6Y);
        const VD C0 = KV(IK_KV_C0), C1 = KV(IK_KV_C1), C2 = KV(IK_KV_C2), C3 = KV(IK_KV_C3);
        const VD u0 = C0 * dA0 + C1 * dA1, u1 = C2 * dA0 + C3 * dA1;
        const VD ud0 = C0 * gA0 + C1 * gA1, ud1 = C2 * gA0 + C3 * gA1;
        const VD m00 = e60 * u0 + e61 * u1;
        const VD m00d = g60 * u0 + g61 * u1 + e60 * ud0 + e61 * ud1;
        const VD m10 = e60 * u1 - e61 * u0;
        const VD m10d = g60 * u1 - g61 * u0 + e60 * ud1 - e61 * ud0;
        const VD a = dA0 * wA0 + dA1 * wA1, ad = gA0 * wA0 + gA1 * wA1;
        const VD cc = e60 * w60 + e61 * w61, cd = g60 * w60 + g61 * w61;
        const VD ca = cc - k2, cad = cd - k2d, aa = a - h2, aad = ad - h2d;
        const VD A0 = KV(IK_KV_DE) * h2 * k2 - KV(IK_KV_AX2) * h2 * ca - KV(IK_KV_ELL2) * k2 * aa + KV(IK_KV_AX2ELL2) * m00;
        const VD A0d = KV(IK_KV_DE) * (h2d * k2 + h2 * k2d) - KV(IK_KV_AX2) * (h2d * ca + h2 * cad) -
                        KV(IK_KV_ELL2) * (k2d * aa + k2 * aad) + KV(IK_KV_AX2ELL2) * m00d;
        const VD d = e60 * w61 - e61 * w60, dd = g60 * w61 - g61 * w60;
        const VD A2 = -KV(IK_KV_AX) * h2 * d + KV(IK_KV_AXELL2) * m10;
        const VD A2d = -KV(IK_KV_AX) * (h2d * d + h2 * dd) + KV(IK_KV_AXELL2) * m10d;
        const VD v0 = C1 * dA0 - C0 * dA1, v1 = C3 * dA0 - C2 * dA1;
        const VD vd0 = C1 * gA0 - C0 * gA1, vd1 = C3 * gA0 - C2 * gA1;
        const VD m01 = e60 * v0 + e61 * v1;
        const VD m01d = g60 * v0 + g61 * v1 + e60 * vd0 + e61 * vd1;
        const VD m11 = e60 * v1 - e61 * v0;
        const VD m11d = g60 * v1 - g61 * v0 + e60 * vd1 - e61 * vd0;
        const VD b = dA0 * wA1 - dA1 * wA0, bd = gA0 * wA1 - gA1 * wA0;
        const VD A1 = -KV(IK_KV_AY) * k2 * b + KV(IK_KV_AX2AY) * m01;
        const VD A1d = -KV(IK_KV_AY) * (k2d * b + k2 * bd) + KV(IK_KV_AX2AY) * m01d;
        const VD A3 = KV(IK_KV_AXAY) * m11, A3d = KV(IK_KV_AXAY) * m11d;
        const VD r1d = V_AND(p1, 0.5 * h2d * (qH * r2n));
        const VD r2d = V_AND(p2, 0.5 * k2d * (qH * r1n));
        const VD r12 = r1 * r2, r12d = r1d * r2 + r1 * r2d;
        const VD T1 = r1 * A1, T1d = r1d * A1 + r1 * A1d;
        const VD T2 = r2 * A2, T2d = r2d * A2 + r2 * A2d;
        const VD T3 = r12 * A3, T3d = r12d * A3 + r12 * A3d;
        const VD Hd = h2d * k2 + h2 * k2d, inv = q * (r1n * r2n);
        /* f = F / H, f' = (F' - f H') / H with H = h^2 k^2 */
        const VD f0 = (A0 + T1 + T2 + T3) * inv, f1 = (A0 + T1 - T2 - T3) * inv;
        const VD f2 = (A0 - T1 + T2 - T3) * inv, f3 = (A0 - T1 - T2 + T3) * inv;
        VD df0 = (A0d + T1d + T2d + T3d - f0 * Hd) * inv;
        VD df1 = (A0d + T1d - T2d - T3d - f1 * Hd) * inv;
        VD df2 = (A0d - T1d + T2d - T3d - f2 * Hd) * inv;
        VD df3 = (A0d - T1d - T2d + T3d - f3 * Hd) * inv;
        /* Sign bits for the root scan, bit br of each nibble: f > 0, f == 0,
         * |f| decreasing, |f| increasing; bit 16: the branches exist (both
         * discriminants >= 0, an edge lane's taken as 0). */
        /* The masks (-1 or 0) gathered by shifts and adds in unsigned
         * lanes, each nibble a negated sum: no constant operands (the
         * kernel is bound by memory operations). */
        typedef __typeof__(r1 > zero) VM;
        typedef unsigned long VU __attribute__((vector_size(sizeof(VM))));
#define NIB(m0, m1, m2, m3) \
    (((((((VU)(m3) << 1) + (VU)(m2)) << 1) + (VU)(m1)) << 1) + (VU)(m0))
        const VD q0 = f0 * df0, q1 = f1 * df1, q2 = f2 * df2, q3 = f3 * df3;
        const VU npos = NIB(f0 > zero, f1 > zero, f2 > zero, f3 > zero);
        const VU nzer = NIB(f0 == zero, f1 == zero, f2 == zero, f3 == zero);
        const VU ndec = NIB(q0 < zero, q1 < zero, q2 < zero, q3 < zero);
        const VU ninc = NIB(q0 > zero, q1 > zero, q2 > zero, q3 > zero);
        const VU nval = (VU)((disc1 >= zero) & (disc2 >= zero));
#undef NIB
        const VM bits = (VM)(-(npos + (nzer << 4) + (ndec << 8) + (ninc << 12) + (nval << 16)));
#if KERNEL_EDGES
        if (any_edge) {
            /* At a disc1 edge r1 = t sqrt|disc1'| + O(t^3), so
             * dF/dt = s (A1 + w r2 A3) sqrt|disc1'| / H; likewise at a
             * disc2 edge w (A2 + s r1 A3) sqrt|disc2'| / H. */
            VD q1, q2;
            for (int l = 0; l < VW; l++) {
                q1[l] = sqrt(fabs(h2d[l]));
                q2[l] = sqrt(fabs(k2d[l]));
            }
            const VD e1p = (A1 + r2 * A3) * inv * q1, e1m = (A1 - r2 * A3) * inv * q1;
            const VD e2p = (A2 + r1 * A3) * inv * q2, e2m = (A2 - r1 * A3) * inv * q2;
            const __typeof__(on1) o2 = ~on1 & on2, reg = ~(on1 | on2);
            df0 = V_AND(on1, e1p) + V_AND(o2, e2p) + V_AND(reg, df0);
            df1 = V_AND(on1, e1m) + V_AND(o2, -e2p) + V_AND(reg, df1);
            df2 = V_AND(on1, -e1p) + V_AND(o2, e2m) + V_AND(reg, df2);
            df3 = V_AND(on1, -e1m) + V_AND(o2, -e2m) + V_AND(reg, df3);
        }
#endif
        PUT(out->f[0], f0);
        PUT(out->f[1], f1);
        PUT(out->f[2], f2);
        PUT(out->f[3], f3);
        PUT(out->df[0], df0);
        PUT(out->df[1], df1);
        PUT(out->df[2], df2);
        PUT(out->df[3], df3);
        if (out->bits)
            PUT((double *)(void *)out->bits, (VD)bits);
        }
    }
}
#undef PUT
#undef KV
