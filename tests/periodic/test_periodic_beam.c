/* test_periodic_beam: Newton-Krylov on the semi-discrete beam's period map. The uniform
 * (linear) beam's periodic solution is known without any time stepping: y = Re[Y e^{i w t}]
 * with (i w - A) Y = f_c - i f_s, where ydot = A y + f_s sin w t + f_c cos w t is the
 * semi-discrete system (A banded, from beam_jacobian; f from beam_rhs at y = 0), solved by
 * LAPACK's banded complex LU (zgbsv). Newton's orbit must equal it to 1e-10 (relative to its
 * size) in a few iterations on a fine grid, and approach the continuum solution
 * (beam_exact_uniform) to the grid's discretisation error. The Floquet multipliers of the
 * linear map are exp(T lambda) of A's slowest eigenvalues (dgeev of the dense A): the
 * Arnoldi Ritz values must match them. A tanh-law beam converges too. */
#include "periodic.h"
#include "test.h"

#include <complex.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    lapack_complex_double *ab;
    int ldab, kl, ku;
} band_c;

static void add_band(void *ctx, int i, int j, double v)
{
    band_c *b = ctx;
    /* LAPACK band storage with kl extra rows for the LU fill: AB(kl + ku + i - j, j) */
    b->ab[(size_t)(b->kl + b->ku + i - j) + (size_t)j * (size_t)b->ldab] -= v;
}

typedef struct {
    double *a;
    int n;
} dense_c;

static void add_dense(void *ctx, int i, int j, double v)
{
    dense_c *d = ctx;
    d->a[(size_t)i + (size_t)j * (size_t)d->n] += v;
}

/* The semi-discrete periodic state at t = 0 (Re Y) into y0 [n]; returns 0 on success. */
static int semi_discrete_orbit(const beam_params *p, double *y0)
{
    char err[256];
    beam_model *m = beam_model_new(p, err, sizeof err);
    if (!m)
        return -1;
    int n = m->n, kl = m->ml, ku = m->mu, ldab = 2 * kl + ku + 1;
    double w = m->omega, T = p->period;
    double *zero = calloc((size_t)n, sizeof(double)), *fc = calloc((size_t)n, sizeof(double));
    double *fs = calloc((size_t)n, sizeof(double)), *work = calloc(2 * (size_t)n, sizeof(double));
    double *tmp = calloc((size_t)n, sizeof(double));
    lapack_complex_double *ab = calloc((size_t)ldab * (size_t)n, sizeof *ab);
    lapack_complex_double *rhs = calloc((size_t)n, sizeof *rhs);
    lapack_int *ipiv = calloc((size_t)n, sizeof *ipiv);
    int rc = -1;
    if (zero && fc && fs && work && tmp && ab && rhs && ipiv) {
        beam_rhs(m, 0.0, zero, fc, work);   /* f(0) = f_c */
        beam_rhs(m, T / 4, zero, fs, work); /* f(T/4) = f_s + f_c cos(w T/4) */
        for (int i = 0; i < n; i++)
            fs[i] -= fc[i] * cos(w * T / 4);
        band_c b = { ab, ldab, kl, ku };
        beam_jacobian(m, 0.0, zero, tmp, work, add_band, &b); /* -A */
        for (int i = 0; i < n; i++) {
            ab[(size_t)(kl + ku) + (size_t)i * (size_t)ldab] += I * w; /* i w I */
            rhs[i] = fc[i] - I * fs[i];
        }
        lapack_int info = LAPACKE_zgbsv(LAPACK_COL_MAJOR, n, kl, ku, 1, ab, ldab, ipiv, rhs, n);
        if (info == 0) {
            for (int i = 0; i < n; i++)
                y0[i] = creal(rhs[i]);
            rc = 0;
        }
    }
    free(zero);
    free(fc);
    free(fs);
    free(work);
    free(tmp);
    free(ab);
    free(rhs);
    free(ipiv);
    beam_model_free(m);
    return rc;
}

/* The linear beam's multipliers exp(T lambda) from the eigenvalues of its dense A (dgeev),
 * the k largest into mu. */
static int linear_multipliers(const beam_params *p, double *mu, int k)
{
    char err[256];
    beam_model *m = beam_model_new(p, err, sizeof err);
    if (!m)
        return -1;
    int n = m->n;
    double *A = calloc((size_t)n * (size_t)n, sizeof(double)), *zero = calloc((size_t)n, 8);
    double *work = calloc(2 * (size_t)n, 8), *tmp = calloc((size_t)n, 8);
    double *wr = calloc((size_t)n, 8), *wi = calloc((size_t)n, 8);
    int rc = -1;
    if (A && zero && work && tmp && wr && wi) {
        dense_c dc = { A, n };
        beam_jacobian(m, 0.0, zero, tmp, work, add_dense, &dc);
        if (LAPACKE_dgeev(LAPACK_COL_MAJOR, 'N', 'N', n, A, n, wr, wi, NULL, 1, NULL, 1) == 0) {
            for (int j = 0; j < k; j++) {
                int best = -1;
                for (int i = 0; i < n; i++)
                    if (wi[i] == 0.0 && wr[i] > -1e300 && (best < 0 || wr[i] > wr[best]))
                        best = i;
                mu[j] = best < 0 ? NAN : exp(p->period * wr[best]);
                if (best >= 0)
                    wr[best] = -INFINITY;
            }
            rc = 0;
        }
    }
    free(A);
    free(zero);
    free(work);
    free(tmp);
    free(wr);
    free(wi);
    beam_model_free(m);
    return rc;
}

static double max_abs(const double *v, size_t n)
{
    double s = 0.0;
    for (size_t i = 0; i < n; i++)
        s = fmax(s, fabs(v[i]));
    return s;
}

static void test_uniform(void)
{
    beam_params p;
    beam_params_default(&p);
    p.grid = 201;
    p.order = 4;
    p.law.kind = FIL_LAW_UNIFORM;
    p.law.E = 1e-4;
    p.rtol = 1e-12;
    p.atol = 1e-16;
    size_t n = p.grid - 1;
    double *ref = malloc(n * sizeof(double)), *x = malloc(p.grid * sizeof(double));
    double *re = malloc(p.grid * sizeof(double)), *im = malloc(p.grid * sizeof(double));
    CHECK(ref && x && re && im);
    CHECK(semi_discrete_orbit(&p, ref) == 0);
    double scale = max_abs(ref, n);

    periodic_opts o;
    periodic_opts_default(&o);
    o.tol = 1e-13;
    o.floquet = 6;
    periodic_result r;
    periodic_status st = periodic_beam(&p, &o, NULL, &r);
    if (st != PERIODIC_OK)
        fprintf(stderr, "beam: %s\n", r.msg);
    CHECK(st == PERIODIC_OK);
    double e = 0.0;
    for (size_t i = 0; i < n; i++)
        e = fmax(e, fabs(r.orbit[i] - ref[i]));
    printf("uniform beam, grid %zu order %d: %d Newton iterations, %ld maps (%ld Newton), "
           "residual %.2e (guess %.2e); |orbit - semi-discrete exact| / |y| = %.2e\n",
           p.grid, p.order, r.iterations, r.maps, r.maps_newton, r.residual, r.residual_guess,
           e / scale);
    CHECK(e / scale < 1e-10);
    CHECK(r.iterations <= 5);

    /* the continuum solution, to the discretisation error of the grid */
    for (size_t i = 0; i < p.grid; i++)
        x[i] = (double)i / (double)(p.grid - 1);
    CHECK(beam_exact_uniform(p.law.E, p.amplitude, p.period, x, p.grid, re, im) == 0);
    double ec = 0.0;
    for (size_t i = 0; i < n; i++)
        ec = fmax(ec, fabs(r.orbit[i] - re[i + 1]));
    printf("  |orbit - continuum exact| / |y| = %.2e\n", ec / scale);
    CHECK(ec / scale < 1e-5);

    /* the multipliers: the spin-up's difference decays by mu_max per period */
    CHECK(r.n_mult >= 1);
    printf("  multipliers:");
    for (size_t k = 0; k < r.n_mult; k++)
        printf(" %.6f%+.6fi", r.mu_re[k], r.mu_im[k]);
    printf("; relaxation %.1f periods\n", r.relax_time / p.period);
    double mu[3];
    CHECK(linear_multipliers(&p, mu, 3) == 0);
    for (int k = 0; k < 3 && (size_t)k < r.n_mult; k++) {
        printf("  mu_%d: Arnoldi %.8f, exp(T lambda_%d) of the semi-discrete A %.8f\n", k + 1,
               hypot(r.mu_re[k], r.mu_im[k]), k + 1, mu[k]);
        CHECK(fabs(hypot(r.mu_re[k], r.mu_im[k]) - mu[k]) < 1e-6);
    }
    periodic_result_free(&r);
    free(ref);
    free(x);
    free(re);
    free(im);
}

/* The tanh-tangent beam (E_L/E_R = 10): Newton converges, and its orbit is a fixed point of an
 * independent evaluation of the period map at a tighter time tolerance. */
static void test_tanh(void)
{
    beam_params p;
    beam_params_default(&p);
    p.grid = 101;
    p.order = 4;
    p.law.kind = FIL_LAW_TANH_TANGENT;
    p.law.E_R = 1e-4;
    p.law.E_L = 1e-3;
    p.law.eps = 0.1;
    p.rtol = 1e-10;
    p.atol = 1e-14;
    periodic_opts o;
    periodic_opts_default(&o);
    o.tol = 1e-11;
    o.floquet = 4;
    periodic_result r;
    periodic_status st = periodic_beam(&p, &o, NULL, &r);
    if (st != PERIODIC_OK)
        fprintf(stderr, "tanh beam: %s\n", r.msg);
    CHECK(st == PERIODIC_OK);
    printf("tanh-tangent beam 10x, grid %zu: %d Newton iterations, %ld maps, residual %.2e, "
           "|mu_max| %.6f (relaxation %.1f periods)\n",
           p.grid, r.iterations, r.maps, r.residual, r.mu_max, r.relax_time / p.period);
    /* P at rtol 1e-12 (a different integration) leaves the orbit where it is */
    beam_params q = p;
    q.rtol = 1e-12;
    q.atol = 1e-16;
    periodic_problem pb;
    char err[256];
    void *ctx = periodic_beam_ctx_new(&q, &pb, err, sizeof err);
    CHECK(ctx != NULL);
    double *y1 = malloc(pb.n * sizeof(double));
    CHECK(y1 && pb.map(pb.ctx, r.orbit, y1, err, sizeof err) == 0);
    double d = 0.0;
    for (size_t i = 0; i < pb.n; i++)
        d = fmax(d, fabs(y1[i] - r.orbit[i]));
    printf("  |P_tight(orbit) - orbit| = %.2e (|y| %.2e)\n", d, max_abs(r.orbit, pb.n));
    CHECK(d < 1e-8 * max_abs(r.orbit, pb.n));
    free(y1);
    periodic_beam_ctx_free(ctx);
    periodic_result_free(&r);
}

int main(void)
{
    test_uniform();
    test_tanh();
    return test_summary();
}
