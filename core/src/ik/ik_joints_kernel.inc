/* Arguments of the six joint atan2 for n solutions, VW at a time (included
 * by ik_branch_eval.c once per vector width; JOINTS_KERNEL: function
 * name); the joints of the geometric construction (Ha & Byl sec. I.B,
 * docs/model.md sec. 6; see ik_joint_args_n in ik_branch_eval.h).
 *
 * The frames' projections come in closed form, from the 2-D quantities
 * the branch kernel uses (d_A = (d.y_A, d.z_A), e_6 = (e.x6, e.z6), h^2,
 * k^2, r1, r2): with y2 = y2a y_A + y2b z_A and x4 = x4a x6 + x4b z6,
 *   q1: (y2b, y2a);
 *   q2: x2.z1 = -s r1 / ax (z1 = -y2b y_A + y2a z_A; y2 is orthogonal to
 *       z1 and x_A), x2.x_A = d.x_A / ax;
 *   q5: y6.(x4 x y4) = e.(y6 x x4) / ay = w r2 / ay, y6.y4 = e.y6 / ay;
 *   q6: x6.(x4 x y6) = -x4b, x6.x4 = x4a;
 * and q3, q4 from x2, y2, y4 in frame 6's coordinates (x4 = (x4a, 0, x4b)
 * there). Sin q2 and sin q5 come straight from the square roots r1, r2
 * rather than as small differences of products. This replaced 3-D frame
 * vectors and cross products with ~40 % fewer operations and live values
 * (the kernel is bound by its loads and stores). The joints agree with
 * that form to ~1e-15 rad; next to a singularity (q2 or q5 near 0 or pi)
 * both lose digits alike (up to 3e-11 rad apart seen there), and the pose
 * residuals are as small as before (4 x 100 000 stress poses). */
KERNEL_ATTR static void JOINTS_KERNEL(const ik_setup_t *k, int n, const double *c, const double *s,
                                      const int *br, double *y, double *x, int stride)
{
#define DOT3(a, b) ((a)[0] * (b)[0] + (a)[1] * (b)[1] + (a)[2] * (b)[2])
    /* Per call: d.x_A = px0 + cos px1 + sin px2, d.y6 = qy0 + cos qy1 +
     * sin qy2, e.y6 = qy0 - cos qy1 - sin qy2 (d = h0 + cos U + sin V,
     * e = h0 - cos U - sin V, h0 = w / 2), and y_A.y6, z_A.y6. */
    const double h0[3] = {0.5 * k->w[0], 0.5 * k->w[1], 0.5 * k->w[2]};
    const double px0 = DOT3(h0, k->xA), px1 = DOT3(k->U, k->xA), px2 = DOT3(k->V, k->xA);
    const double qy0 = DOT3(h0, k->y6), qy1 = DOT3(k->U, k->y6), qy2 = DOT3(k->V, k->y6);
    const double cy0 = DOT3(k->yA, k->y6), cy1 = DOT3(k->zA, k->y6);
#undef DOT3
    const double iax = 1.0 / k->ax, iay = 1.0 / k->ay;
    for (int i0 = 0; i0 < n; i0 += VW) {
        const int m = n - i0 < VW ? n - i0 : VW;
        VD cp = {0}, sp = {0}, sg = {0}, sw = {0};
        cp += 1.0;
        sg += 1.0;
        sw += 1.0;
        if (m == VW) {
            memcpy(&cp, c + i0, sizeof cp);
            memcpy(&sp, s + i0, sizeof sp);
        } else
            for (int l = 0; l < m; l++) {
                cp[l] = c[i0 + l];
                sp[l] = s[i0 + l];
            }
        for (int l = 0; l < m; l++) {
            sg[l] = (br[i0 + l] >> 1) ? -1.0 : 1.0;
            sw[l] = (br[i0 + l] & 1) ? -1.0 : 1.0;
        }
        const VD zero = {0};
        const VD dA0 = k->P0[0] + (cp * k->P1[0] + sp * k->P2[0]);
        const VD dA1 = k->P0[1] + (cp * k->P1[1] + sp * k->P2[1]);
        const VD u0 = cp * k->Q1[0] + sp * k->Q2[0], u1 = cp * k->Q1[1] + sp * k->Q2[1];
        const VD e60 = k->Q0[0] - u0, e61 = k->Q0[1] - u1;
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
        const VD sr1 = sg * r1, wr2 = sw * r2;
        const VD y2a = (k->ay * dA0 - sr1 * dA1) * ih2, y2b = (k->ay * dA1 + sr1 * dA0) * ih2;
        const VD x4a = (k->ax * e60 - wr2 * e61) * ik2, x4b = (k->ax * e61 + wr2 * e60) * ik2;
        VD out[12];
        out[0] = y2b;
        out[6] = y2a;
        out[1] = -sr1 * iax;
        out[7] = (px0 + (cp * px1 + sp * px2)) * iax;
        /* frame 6 coordinates of y2, x2 = (d - ay y2) / ax, y4 = (e - ax x4) / ay */
        const VD uy = cp * qy1 + sp * qy2, ey6 = qy0 - uy, dy6 = qy0 + uy;
        const VD y2x = y2a * k->C[0] + y2b * k->C[1], y2y = y2a * cy0 + y2b * cy1;
        const VD y2z = y2a * k->C[2] + y2b * k->C[3];
        const VD x2x = ((k->Q0[0] + u0) - k->ay * y2x) * iax, x2y = (dy6 - k->ay * y2y) * iax;
        const VD x2z = ((k->Q0[1] + u1) - k->ay * y2z) * iax;
        const VD y4x = (e60 - k->ax * x4a) * iay, y4y = ey6 * iay, y4z = (e61 - k->ax * x4b) * iay;
        /* q3: y4.(x2 x y2), y4.y2 (y3 = c3 y2 + s3 z2) */
        out[2] = y4x * (x2y * y2z - x2z * y2y) + y4y * (x2z * y2x - x2x * y2z) +
                 y4z * (x2x * y2y - x2y * y2x);
        out[8] = y4x * y2x + y4y * y2y + y4z * y2z;
        /* q4: x4.(x2 x y4), x4.x2 (x4 = c4 x3 + s4 z3) */
        out[3] = x4a * (x2y * y4z - x2z * y4y) + x4b * (x2x * y4y - x2y * y4x);
        out[9] = x4a * x2x + x4b * x2z;
        out[4] = wr2 * iay;
        out[10] = y4y;
        out[5] = -x4b;
        out[11] = x4a;
        /* whole vectors, or lane by lane in the last step (a copy of
         * variable size was expanded into a slow sequence) */
        if (m == VW)
            for (int j = 0; j < 6; j++) {
                memcpy(y + j * stride + i0, &out[j], sizeof out[j]);
                memcpy(x + j * stride + i0, &out[6 + j], sizeof out[j]);
            }
        else
            for (int j = 0; j < 6; j++)
                for (int l = 0; l < m; l++) {
                    y[j * stride + i0 + l] = out[j][l];
                    x[j * stride + i0 + l] = out[6 + j][l];
                }
    }
}
