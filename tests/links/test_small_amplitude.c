/* test_small_amplitude.c: at small amplitude (A = 1e-3, uniform E) the N-link solution
 * converges, as N grows, to the analytic periodic solution of the linear beam y_t = -E y_xxxx
 * (docs/model.md section 3): y = Re[Y(x) e^{it}], Y'''' = -(i/E) Y, Y(0) = 0, Y'(0) = -iA (y_x(0,t)
 * = A sin t), Y''(1) = Y'''(1) = 0, a 4x4 complex system. The run starts from the analytic
 * shape at t = 0 and is compared over its third period; the observed order is printed.
 * It is 1, not 2: the basal link is rigid at the prescribed angle, so the discrete model
 * imposes the slope A sin t over the first link rather than at x = 0 (an O(h) shift of the
 * whole wave; N e(N) tends to a constant, about 2.5 here). (A = 1e-3 keeps the geometric
 * nonlinearity, O(A^2), far below the N = 40 error.) */
#include "simtest.h"
#include "test.h"

#include <complex.h>
#include <math.h>
#include <stdio.h>

static double complex cr[4], cc[4];

/* Solve the 4x4 complex system for the coefficients of Y = sum c_j exp(r_j x). */
static void beam_solve(double E, double A)
{
    double complex lam = cpow(-I / E, 0.25);
    double complex rows[4][5];
    for (int j = 0; j < 4; j++) {
        cr[j] = lam * cpow(I, j);
        double complex r = cr[j], e = cexp(r);
        rows[0][j] = 1.0;
        rows[1][j] = r;
        rows[2][j] = r * r * e;
        rows[3][j] = r * r * r * e;
    }
    rows[0][4] = 0.0;
    rows[1][4] = -I * A;
    rows[2][4] = 0.0;
    rows[3][4] = 0.0;
    for (int c = 0; c < 4; c++) {
        int p = c;
        for (int r = c + 1; r < 4; r++)
            if (cabs(rows[r][c]) > cabs(rows[p][c]))
                p = r;
        for (int j = 0; j < 5; j++) {
            double complex t = rows[c][j];
            rows[c][j] = rows[p][j];
            rows[p][j] = t;
        }
        for (int r = 0; r < 4; r++) {
            if (r == c)
                continue;
            double complex f = rows[r][c] / rows[c][c];
            for (int j = 0; j < 5; j++)
                rows[r][j] -= f * rows[c][j];
        }
    }
    for (int j = 0; j < 4; j++)
        cc[j] = rows[j][4] / rows[j][j];
}

static double complex Y(double x, int deriv)
{
    double complex s = 0.0;
    for (int j = 0; j < 4; j++)
        s += cc[j] * cpow(cr[j], deriv) * cexp(cr[j] * x);
    return s;
}

static double run_error(size_t N, double E, double A)
{
    sim_model m;
    simtest_model(&m, N, A);
    m.fil.law.E = E;
    fil_model_prepare(&m.fil);
    m.rtol = 1e-10;
    m.atol = 1e-14;
    sim_data *d = sim_data_new(&m);
    /* initial link angles from the analytic slope at t = 0 (base link: the drive, 0) */
    double alpha[64], th_prev = 0.0;
    for (size_t k = 1; k < N; k++) {
        double s0 = (double)k / (double)N, s1 = (double)(k + 1) / (double)N;
        double th = atan((creal(Y(s1, 0)) - creal(Y(s0, 0))) * (double)N);
        alpha[k - 1] = th - th_prev;
        th_prev = th;
    }
    sim_reset(d, 0.0, alpha);
    double T = 2 * SIMTEST_PI, err = 0.0, ymax = 0.0, x[80], y[80];
    int spp = 40;
    for (int i = 1; i <= 3 * spp; i++) {
        double t = i * T / spp;
        sim_step1(d, t, NULL);
        CHECK(sim_step2(d, t) == SIM_OK);
        if (i <= 2 * spp)
            continue;
        double th, dth;
        sim_base(d, &th, &dth);
        fil_positions(&m.fil, th, sim_alpha(d), x, y);
        for (size_t k = 1; k <= N; k++) {
            double ya = creal(Y((double)k / (double)N, 0) * cexp(I * t));
            err = fmax(err, fabs(y[k] - ya));
            ymax = fmax(ymax, fabs(ya));
        }
    }
    sim_data_free(d);
    sim_model_free(&m);
    return err / ymax;
}

int main(void)
{
    double E = 1e-2, A = 1e-3;
    beam_solve(E, A);
    /* the analytic solution satisfies its own boundary conditions */
    CHECK(cabs(Y(0, 0)) < 1e-12 * A);
    CHECK(cabs(Y(0, 1) + I * A) < 1e-12 * A);
    CHECK(cabs(Y(1, 2)) < 1e-9 * A && cabs(Y(1, 3)) < 1e-9 * A);
    size_t Ns[] = { 5, 10, 20, 40 };
    double e[4];
    for (int i = 0; i < 4; i++) {
        e[i] = run_error(Ns[i], E, A);
        printf("N = %2zu  relative max error %.3e", Ns[i], e[i]);
        if (i)
            printf("  observed order %.2f", log(e[i - 1] / e[i]) / log(2.0));
        printf("\n");
    }
    for (int i = 1; i < 4; i++)
        CHECK(e[i] < e[i - 1]);
    double order = log(e[1] / e[3]) / log(4.0);
    CHECK(order > 0.9 && order < 1.3);
    /* first order with a settled constant: N e(N) varies by < 10% from N = 20 to 40 */
    CHECK(fabs(40 * e[3] - 20 * e[2]) < 0.1 * 40 * e[3]);
    CHECK(e[3] < 0.1);
    return test_summary();
}
