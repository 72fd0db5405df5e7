/* Arguments of the six joint atan2 for n solutions, VW at a time (included
 * by ik_branch_eval.c once per vector width; JOINTS_KERNEL: function
 * name). The same operations in the same order as the scalar derivation
 * that it replaced (see ik_joint_args_n in ik_branch_eval.h): the
 * per-solution square roots and divisions overlap instead of forming one
 * long latency chain. */
KERNEL_ATTR static void JOINTS_KERNEL(const ik_setup_t *k, int n, const double *c, const double *s,
                                      const int *br, double *y, double *x, int stride)
{
    for (int i0 = 0; i0 < n; i0 += VW) {
        const int m = n - i0 < VW ? n - i0 : VW;
        VD cp = {0}, sp = {0}, sg = {0}, sw = {0};
        cp += 1.0;
        sg += 1.0;
        sw += 1.0;
        for (int l = 0; l < m; l++) {
            cp[l] = c[i0 + l];
            sp[l] = s[i0 + l];
            sg[l] = (br[i0 + l] >> 1) ? -1.0 : 1.0;
            sw[l] = (br[i0 + l] & 1) ? -1.0 : 1.0;
        }
        const VD zero = {0};
        VD d[3], e[3], y2[3], x4[3], x2[3], y4[3];
        for (int i = 0; i < 3; i++) {
            d[i] = 0.5 * k->w[i] + cp * k->U[i] + sp * k->V[i];
            e[i] = k->w[i] - d[i];
        }
#define DOT3(a, b) ((a)[0] * (b)[0] + (a)[1] * (b)[1] + (a)[2] * (b)[2])
        const VD dA0 = DOT3(d, k->yA), dA1 = DOT3(d, k->zA);
        const VD e60 = DOT3(e, k->x6), e61 = DOT3(e, k->z6);
        const VD h2 = dA0 * dA0 + dA1 * dA1, k2 = e60 * e60 + e61 * e61;
        /* one division for 1/h^2 and 1/k^2, issued before the square
         * roots: their latencies overlap (GCC keeps the source order) */
        const VD ihk = 1.0 / (h2 * k2), ih2 = ihk * k2, ik2 = ihk * h2;
        const VD D1 = h2 - k->ell2, D2 = k2 - k->ax2;
        const VD D1c = V_AND(D1 > zero, D1), D2c = V_AND(D2 > zero, D2);
        VD r1, r2;
        for (int l = 0; l < VW; l++) {
            r1[l] = sqrt(D1c[l]);
            r2[l] = sqrt(D2c[l]);
        }
        const VD y2a = (k->ay * dA0 - sg * r1 * dA1) * ih2, y2b = (k->ay * dA1 + sg * r1 * dA0) * ih2;
        const VD x4a = (k->ax * e60 - sw * r2 * e61) * ik2, x4b = (k->ax * e61 + sw * r2 * e60) * ik2;
        for (int i = 0; i < 3; i++) {
            y2[i] = y2a * k->yA[i] + y2b * k->zA[i];
            x4[i] = x4a * k->x6[i] + x4b * k->z6[i];
        }
        /* x2 = (d - ay y2) / ax, y4 = (e - ax x4) / ay: unit vectors for
         * any phi on the circle (|d| = |e| = |a|, d.y2 = ay, e.x4 = ax), and
         * so is y2; no renormalisation (its three square roots and
         * divisions moved the joints by ~1e-16 rad). */
        const double iax = 1.0 / k->ax, iay = 1.0 / k->ay;
        for (int i = 0; i < 3; i++) {
            x2[i] = (d[i] + (-k->ay) * y2[i]) * iax;
            y4[i] = (e[i] + (-k->ax) * x4[i]) * iay;
        }
        /* y2 = cos q1 y_A + sin q1 z_A, so (y2a, y2b) normalised are cos/sin of q1. */
        const VD c1 = y2a, s1 = y2b;
        VD z1[3], z[3], t[3];
        for (int i = 0; i < 3; i++)
            z1[i] = -s1 * k->yA[i] + c1 * k->zA[i];
        VD out[12];
        out[0] = y2b;
        out[6] = y2a;
        out[1] = DOT3(x2, z1);
        out[7] = DOT3(x2, k->xA); /* x2 = c2 x1 + s2 z1 */
#define CROSS3(r, a, b)                                                                        \
    do {                                                                                       \
        const VD cx = (a)[1] * (b)[2] - (a)[2] * (b)[1], cy = (a)[2] * (b)[0] - (a)[0] * (b)[2], \
                 cz = (a)[0] * (b)[1] - (a)[1] * (b)[0];                                       \
        (r)[0] = cx;                                                                           \
        (r)[1] = cy;                                                                           \
        (r)[2] = cz;                                                                           \
    } while (0)
        CROSS3(z, x2, y2);
        out[2] = DOT3(y4, z);
        out[8] = DOT3(y4, y2); /* y3 = c3 y2 + s3 z2 */
        CROSS3(z, x2, y4);
        out[3] = DOT3(x4, z);
        out[9] = DOT3(x4, x2); /* x4 = c4 x3 + s4 z3 */
        CROSS3(z, x4, y4);
        out[4] = DOT3(k->y6, z);
        out[10] = DOT3(k->y6, y4); /* y5 = c5 y4 + s5 z4 */
        const VD y6[3] = {zero + k->y6[0], zero + k->y6[1], zero + k->y6[2]};
        CROSS3(t, x4, y6);
        out[5] = DOT3(k->x6, t);
        out[11] = DOT3(k->x6, x4); /* x6 = c6 x5 + s6 z5 */
#undef CROSS3
#undef DOT3
        for (int j = 0; j < 6; j++) {
            memcpy(y + j * stride + i0, &out[j], sizeof(double) * (size_t)m);
            memcpy(x + j * stride + i0, &out[6 + j], sizeof(double) * (size_t)m);
        }
    }
}
