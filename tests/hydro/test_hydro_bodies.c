/* test_hydro_bodies: resistances from regularised Stokeslets against exact Stokes results.
 * - Sphere (6 pi mu a U, 8 pi mu a^3 Omega) and prolate spheroids of aspect ratio 2 to 50
 *   (Chwang & Wu: end-on, broadside, rotation about an equatorial axis) from surface points
 *   about ds apart with eps = 0.2 ds: the error falls with ds at an observed rate printed here.
 * - Slender limit: a straight rod of cells (the filament's discretisation: eps = radius a, one
 *   cell per eps, Galerkin sub-points) against resistive-force theory's C_N, C_T: the relative
 *   difference falls like 1/ln(l/a) (the exponent of ln is fitted, not assumed), and the cells'
 *   quadrature converges at second order. */
#include "hydrotest.h"
#include "test.h"

#include <stdio.h>

#define EPS_PER_DS 0.2

/* Least-squares slope of log|e| against log x. */
static double slope(int n, const double *x, const double *e)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int i = 0; i < n; i++) {
        double lx = log(x[i]), ly = log(fabs(e[i]));
        sx += lx;
        sy += ly;
        sxx += lx * lx;
        sxy += lx * ly;
    }
    return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

static void exact_spheroid(double a, double b, double mu, double ex[3])
{
    if (a == b) {
        ex[0] = ex[1] = 6.0 * HT_PI * mu * a;
        ex[2] = 8.0 * HT_PI * mu * a * a * a;
        return;
    }
    double e = sqrt(1.0 - b * b / (a * a)), L = log((1.0 + e) / (1.0 - e)), e3 = e * e * e;
    ex[0] = 16.0 * HT_PI * mu * a * e3 / ((1.0 + e * e) * L - 2.0 * e);
    ex[1] = 32.0 * HT_PI * mu * a * e3 / (2.0 * e + (3.0 * e * e - 1.0) * L);
    ex[2] =
        32.0 / 3.0 * HT_PI * mu * a * a * a * e3 * (2.0 - e * e) / ((1.0 + e * e) * L - 2.0 * e);
}

static void test_bodies(void)
{
    const double ars[6] = { 1.0, 2.0, 5.0, 10.0, 20.0, 50.0 };
    const char *names[3] = { "end-on", "broadside", "rotation" };
    double mu = 0.7, a = 1.0;
    for (int ia = 0; ia < 6; ia++) {
        double b = a / ars[ia], ex[3];
        exact_spheroid(a, b, mu, ex);
        /* the three finest spacings (factor 1.4 apart) with at most 900 points */
        double ds = 2.0 * b;
        while (ht_spheroid(a, b, ds / 1.4, NULL, 0) <= 900)
            ds /= 1.4;
        double dss[3], err[3][3];
        for (int r = 0; r < 3; r++) {
            dss[r] = ds * pow(1.4, 2 - r);
            size_t M = ht_spheroid(a, b, dss[r], NULL, 0);
            double *x = malloc(3 * M * sizeof(double)), res[3];
            if (!x)
                return;
            ht_spheroid(a, b, dss[r], x, M);
            CHECK(ht_body(M, x, EPS_PER_DS * dss[r], mu, res) == HYDRO_OK);
            for (int q = 0; q < 3; q++)
                err[q][r] = res[q] / ex[q] - 1.0;
            printf("a/b = %4.0f  M = %3zu  ds = %.4f:  errors %+.3e %+.3e %+.3e\n", ars[ia], M,
                   dss[r], err[0][r], err[1][r], err[2][r]);
            free(x);
        }
        for (int q = 0; q < 3; q++) {
            double e3[3] = { err[q][0], err[q][1], err[q][2] };
            double p = slope(3, dss, e3);
            printf("a/b = %4.0f  %-9s observed rate ds^%.2f, finest error %.2e\n", ars[ia],
                   names[q], p, fabs(e3[2]));
            CHECK(fabs(e3[1]) < fabs(e3[0]) && fabs(e3[2]) < fabs(e3[1]));
            CHECK(p > 0.4);
            CHECK(fabs(e3[2]) < 0.2);
            if (ars[ia] == 1.0)
                CHECK(fabs(e3[2]) < 0.06);
        }
    }
}

/* A straight rod of length l along x as n cells, q sub-points, eps: the normal and tangential
 * force per length per speed. */
static int rod(double l, size_t n, int q, double eps, double mu, double *cn, double *ct)
{
    size_t m = 2 * n;
    double *c = calloc(m, sizeof(double)), *d = calloc(m, sizeof(double));
    double *G = malloc(m * m * sizeof(double)), *u = calloc(2 * m, sizeof(double));
    if (!c || !d || !G || !u) {
        free(c);
        free(d);
        free(G);
        free(u);
        return HYDRO_ERR_NOMEM;
    }
    for (size_t k = 0; k < n; k++) {
        c[2 * k] = (k + 0.5) * l / (double)n;
        c[2 * k + 1] = 0.0;
        d[2 * k] = l / (double)n;
        d[2 * k + 1] = 0.0;
        u[2 * k + 1] = 1.0;
        u[m + 2 * k] = 1.0;
    }
    hydro_mobility_cells(NULL, n, c, d, q, eps, mu, G);
    int st = hydro_solve_forces(m, G, 2, u);
    double Fn = 0.0, Ft = 0.0;
    for (size_t k = 0; k < n; k++) {
        Fn += u[2 * k + 1];
        Ft += u[m + 2 * k];
    }
    *cn = Fn / l;
    *ct = Ft / l;
    free(c);
    free(d);
    free(G);
    free(u);
    return st;
}

static void test_slender(void)
{
    double l = 1.0, mu = 1.0;
    const double ars[4] = { 10.0, 30.0, 100.0, 300.0 };
    double dn[4], dt[4], il[4];
    for (int i = 0; i < 4; i++) {
        double a = l / ars[i], lg = log(2.0 * ars[i]), cn, ct;
        double CN = 4.0 * HT_PI * mu / (lg + 0.5), CT = 2.0 * HT_PI * mu / (lg - 0.5);
        CHECK(rod(l, (size_t)lround(ars[i]), 4, a, mu, &cn, &ct) == HYDRO_OK);
        dn[i] = cn / CN - 1.0;
        dt[i] = ct / CT - 1.0;
        il[i] = 1.0 / lg;
        printf("slender l/a = %3.0f: c_n/C_N - 1 = %+.4f, c_t/C_T - 1 = %+.4f (x ln(2l/a): %.3f, "
               "%.3f)\n",
               ars[i], dn[i], dt[i], dn[i] * lg, dt[i] * lg);
        if (i) {
            CHECK(fabs(dn[i]) < fabs(dn[i - 1]));
            CHECK(fabs(dt[i]) < fabs(dt[i - 1]));
        }
    }
    double pn = slope(4, il, dn), pt = slope(4, il, dt);
    printf("slender: difference ~ (1/ln(2l/a))^p with p = %.2f (normal), %.2f (tangential)\n", pn,
           pt);
    CHECK(pn > 0.6 && pn < 1.6);
    CHECK(pt > 0.6 && pt < 1.6);

    /* the cells' Galerkin quadrature: second order in 1/q */
    double v[4], qs[3], dv[3];
    for (int k = 0; k < 4; k++) {
        double cn, ct;
        CHECK(rod(l, 30, 2 << k, l / 30.0, mu, &cn, &ct) == HYDRO_OK);
        v[k] = cn;
    }
    for (int k = 0; k < 3; k++) {
        qs[k] = 2 << k;
        dv[k] = v[k + 1] - v[k];
    }
    double pq = -slope(3, qs, dv);
    printf("cell quadrature: c_n at q = 2, 4, 8, 16: %.8f %.8f %.8f %.8f, order %.2f\n", v[0], v[1],
           v[2], v[3], pq);
    CHECK(pq > 1.7 && pq < 2.3);
}

int main(void)
{
    test_slender();
    test_bodies();
    return test_summary();
}
