/* test_hydro_kernels: the regularised Stokeslet and its wall image system against exact facts:
 * no slip on the wall to round-off (any eps, any wall orientation), a divergence-free velocity,
 * the reciprocal symmetry S(x, y) = S(y, x)^T, the free-space blob's self-mobility
 * I / (4 pi mu eps), the image system fading far from the wall, and Blake's volume flux
 * Q = F h / (pi mu) of a force parallel to the wall through a half-plane normal to it (integrated
 * numerically over several half-planes). */
#include "hydrotest.h"
#include "test.h"

#include <stdio.h>

static double maxabs9(const double S[9])
{
    double m = 0.0;
    for (int i = 0; i < 9; i++)
        m = fmax(m, fabs(S[i]));
    return m;
}

/* A deterministic pseudo-random number in [-1, 1). */
static double rnd(unsigned *s)
{
    *s = *s * 1664525u + 1013904223u;
    return (double)(*s >> 8) / 8388608.0 - 1.0;
}

static void test_wall_no_slip(void)
{
    unsigned seed = 7;
    double worst = 0.0, scale = 0.0;
    const double eps_list[3] = { 1e-3, 0.1, 2.0 };
    for (int e = 0; e < 3; e++)
        for (int k = 0; k < 40; k++) {
            /* the wall z = 0 */
            double y[3] = { rnd(&seed), rnd(&seed), 0.05 + fabs(rnd(&seed)) };
            double x[3] = { 3.0 * rnd(&seed), 3.0 * rnd(&seed), 0.0 }, S[9], S0[9];
            hydro_blakelet(x, y, eps_list[e], 1.3, S);
            double r[3] = { x[0] - y[0], x[1] - y[1], x[2] - y[2] };
            hydro_stokeslet(r, eps_list[e], 1.3, S0);
            worst = fmax(worst, maxabs9(S));
            scale = fmax(scale, maxabs9(S0));
        }
    printf("wall z = 0: max |S| on the wall %.3g (free-space scale %.3g)\n", worst, scale);
    CHECK(worst <= 1e-15 * scale);

    /* a tilted wall through p with normal n: points on it, sources on the fluid side */
    hydro_wall w;
    const double p[3] = { 0.2, -0.4, 0.1 }, n[3] = { 0.3, 0.8, -0.5 };
    CHECK(hydro_wall_plane(&w, p, n) == 0);
    worst = scale = 0.0;
    for (int k = 0; k < 40; k++) {
        double t[3] = { rnd(&seed), rnd(&seed), rnd(&seed) }, dn = 0.0;
        for (int i = 0; i < 3; i++)
            dn += t[i] * w.n[i];
        double x[3], y[3], S[9], S0[9];
        for (int i = 0; i < 3; i++) {
            x[i] = p[i] + 2.0 * (t[i] - dn * w.n[i]); /* on the plane */
            y[i] = p[i] + 0.5 * t[i] + (0.6 - 0.5 * dn) * w.n[i];
        }
        CHECK_NEAR(hydro_wall_height(&w, x), 0.0, 1e-14);
        hydro_kernel(&w, x, y, 0.2, 1.0, S);
        hydro_kernel(NULL, x, y, 0.2, 1.0, S0);
        worst = fmax(worst, maxabs9(S));
        scale = fmax(scale, maxabs9(S0));
    }
    printf("tilted wall: max |S| on the wall %.3g (scale %.3g)\n", worst, scale);
    CHECK(worst <= 1e-14 * scale);
    double zero[3] = { 0.0, 0.0, 0.0 };
    CHECK(hydro_wall_plane(&w, p, zero) == -1);
}

/* div u by central differences (h = 1e-4: error ~1e-9 of |grad u|); symmetry; self-mobility */
static void test_solenoidal_symmetric(void)
{
    unsigned seed = 11;
    double worst_div = 0.0, worst_sym = 0.0, grad = 0.0;
    for (int k = 0; k < 30; k++) {
        double y[3] = { rnd(&seed), rnd(&seed), 0.1 + fabs(rnd(&seed)) };
        double x[3] = { rnd(&seed), rnd(&seed), 0.05 + 1.5 * fabs(rnd(&seed)) };
        double f[3] = { rnd(&seed), rnd(&seed), rnd(&seed) }, eps = 0.05 + 0.3 * fabs(rnd(&seed));
        for (int wall = 0; wall < 2; wall++) {
            double div = 0.0, hd = 1e-4;
            for (int i = 0; i < 3; i++) {
                double xp[3] = { x[0], x[1], x[2] }, xm[3] = { x[0], x[1], x[2] }, Sp[9], Sm[9];
                xp[i] += hd;
                xm[i] -= hd;
                if (wall) {
                    hydro_blakelet(xp, y, eps, 1.0, Sp);
                    hydro_blakelet(xm, y, eps, 1.0, Sm);
                } else {
                    double rp[3] = { xp[0] - y[0], xp[1] - y[1], xp[2] - y[2] };
                    double rm[3] = { xm[0] - y[0], xm[1] - y[1], xm[2] - y[2] };
                    hydro_stokeslet(rp, eps, 1.0, Sp);
                    hydro_stokeslet(rm, eps, 1.0, Sm);
                }
                double d = 0.0;
                for (int j = 0; j < 3; j++)
                    d += (Sp[3 * i + j] - Sm[3 * i + j]) * f[j];
                div += d / (2.0 * hd);
                grad = fmax(grad, fabs(d / (2.0 * hd)));
            }
            worst_div = fmax(worst_div, fabs(div));
            double A[9], B[9];
            if (wall) {
                hydro_blakelet(x, y, eps, 1.0, A);
                hydro_blakelet(y, x, eps, 1.0, B);
            } else {
                double r[3] = { x[0] - y[0], x[1] - y[1], x[2] - y[2] };
                double rr[3] = { -r[0], -r[1], -r[2] };
                hydro_stokeslet(r, eps, 1.0, A);
                hydro_stokeslet(rr, eps, 1.0, B);
            }
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++)
                    worst_sym = fmax(worst_sym, fabs(A[3 * i + j] - B[3 * j + i]) / maxabs9(A));
        }
    }
    printf("div u: max %.3g (|grad u| up to %.3g); reciprocity: max rel %.3g\n", worst_div, grad,
           worst_sym);
    CHECK(worst_div <= 1e-6 * grad);
    CHECK(worst_sym <= 1e-13);

    /* self-mobility of one blob: I / (4 pi mu eps) */
    double r0[3] = { 0.0, 0.0, 0.0 }, S[9];
    hydro_stokeslet(r0, 0.25, 2.0, S);
    CHECK_NEAR(S[0] * 4.0 * HT_PI * 2.0 * 0.25, 1.0, 1e-15);
    CHECK_NEAR(S[1], 0.0, 0.0);

    /* far from the wall the images fade: relative difference ~ distance to source / height */
    double y[3] = { 0.0, 0.0, 1e4 }, x[3] = { 0.3, -0.2, 1e4 + 0.1 }, A[9], B[9];
    double r[3] = { x[0] - y[0], x[1] - y[1], x[2] - y[2] };
    hydro_blakelet(x, y, 0.1, 1.0, A);
    hydro_stokeslet(r, 0.1, 1.0, B);
    double dmax = 0.0;
    for (int i = 0; i < 9; i++)
        dmax = fmax(dmax, fabs(A[i] - B[i]));
    CHECK(dmax <= 1e-4 * maxabs9(B));
}

/* Q through the half-plane x = c (z > 0) of a force F e_x at height h: polar coordinates about
 * the foot (c, 0, 0), rho = h t / (1 - t), composite Gauss-Legendre in t and the angle. */
static double flux(double c, double h, double eps, double mu, int panels)
{
    enum { NG = 8 };
    double gt[NG], gw[NG], y[3] = { 0.0, 0.0, h }, Q = 0.0;
    ht_gauss(NG, gt, gw);
    for (int pr = 0; pr < panels; pr++)
        for (int ir = 0; ir < NG; ir++) {
            double t = (pr + 0.5 + 0.5 * gt[ir]) / panels, wt = 0.5 * gw[ir] / panels;
            double rho = h * t / (1.0 - t), drho = h / ((1.0 - t) * (1.0 - t));
            for (int pp = 0; pp < panels; pp++)
                for (int ip = 0; ip < NG; ip++) {
                    double ph = HT_PI * (pp + 0.5 + 0.5 * gt[ip]) / panels;
                    double wp = HT_PI * 0.5 * gw[ip] / panels, S[9];
                    double x[3] = { c, rho * cos(ph), rho * sin(ph) };
                    hydro_blakelet(x, y, eps, mu, S);
                    Q += S[0] * rho * drho * wt * wp;
                }
        }
    return Q;
}

static void test_blake_flux(void)
{
    double h = 0.7, mu = 1.4, exact = h / (HT_PI * mu);
    const double cs[3] = { 0.0, 0.35, 3.0 }, eps[2] = { 0.05, 0.3 };
    for (int e = 0; e < 2; e++)
        for (int i = 0; i < 3; i++) {
            double Q = flux(cs[i] * h, h, eps[e] * h, mu, 48);
            printf("flux: plane x = %.2f h, eps = %.2f h: Q pi mu / (F h) = %.12f\n", cs[i], eps[e],
                   Q / exact);
            CHECK_NEAR(Q / exact, 1.0, 1e-8);
        }
    /* and the quadrature is converged, not lucky: a coarser one differs */
    double Qc = flux(0.0, h, 0.05 * h, mu, 4);
    CHECK(fabs(Qc / exact - 1.0) > 1e-8);
}

/* The cells' planar fast path against sums of the general 3-D kernel (rotated wall frame). */
static void test_cells_vs_general(void)
{
    enum { M = 5, Q = 3 };
    double c[2 * M], d[2 * M], G[4 * M * M];
    unsigned seed = 5;
    for (int k = 0; k < M; k++) {
        c[2 * k] = 0.5 * rnd(&seed);
        c[2 * k + 1] = 0.6 + 0.3 * rnd(&seed);
        d[2 * k] = 0.1 * rnd(&seed);
        d[2 * k + 1] = 0.1 * rnd(&seed);
    }
    hydro_wall w;
    const double p[3] = { 0.1, -0.2, 0.0 }, n[3] = { 0.4, 0.9, 0.0 };
    hydro_wall_plane(&w, p, n);
    for (int wall = 0; wall < 2; wall++) {
        const hydro_wall *wp = wall ? &w : NULL;
        hydro_mobility_cells(wp, M, c, d, Q, 0.07, 1.3, G);
        double worst = 0.0, scale = 0.0;
        for (int a = 0; a < M; a++)
            for (int b = 0; b < M; b++) {
                double acc[4] = { 0, 0, 0, 0 };
                for (int t = 0; t < Q; t++)
                    for (int s = 0; s < Q; s++) {
                        double ft = (t + 0.5) / Q - 0.5, fs = (s + 0.5) / Q - 0.5, S[9];
                        double x[3] = { c[2 * a] + ft * d[2 * a], c[2 * a + 1] + ft * d[2 * a + 1],
                                        0.0 };
                        double y[3] = { c[2 * b] + fs * d[2 * b], c[2 * b + 1] + fs * d[2 * b + 1],
                                        0.0 };
                        hydro_kernel(wp, x, y, 0.07, 1.3, S);
                        acc[0] += S[0] / (Q * Q);
                        acc[1] += S[1] / (Q * Q);
                        acc[2] += S[3] / (Q * Q);
                        acc[3] += S[4] / (Q * Q);
                    }
                for (int i = 0; i < 2; i++)
                    for (int j = 0; j < 2; j++) {
                        double g = G[(2 * a + i) + (2 * b + j) * 2 * M];
                        worst = fmax(worst, fabs(g - acc[2 * i + j]));
                        scale = fmax(scale, fabs(acc[2 * i + j]));
                    }
            }
        printf("cells (wall %d): planar path vs 3-D kernel sums: max diff %.2g of %.2g\n", wall,
               worst, scale);
        CHECK(worst <= 1e-13 * scale);
    }
}

int main(void)
{
    test_cells_vs_general();
    test_wall_no_slip();
    test_solenoidal_symmetric();
    test_blake_flux();
    return test_summary();
}
