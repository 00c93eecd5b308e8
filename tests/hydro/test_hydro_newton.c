/* test_hydro_newton: the Newton matrix of the Stokeslet path (hydro_fil_newton: the resistance
 * frozen, J = -R_FF^-1 diag(dm/dalpha)) and the runs that use it. Checks:
 * - where the rates vanish (straight filament at rest in its zero-moment shape, dtheta0 = 0) the
 *   frozen-resistance matrix is the exact Jacobian: against central difference quotients of
 *   hydro_fil_solve's rates, uniform and tanh-secant laws, free space and beside a wall, all
 *   joints free and two locked (events: their rows and columns 0);
 * - at bent, moving states it differs from the difference quotients by the geometric term
 *   only: small against the elastic scale of a stiff filament, and shrinking in proportion as
 *   the rates do (dtheta0 and the bend scaled down together);
 * - penalty limits: the penalty's stiffness k_pen enters beyond a stop (against difference
 *   quotients at rest beyond the stop);
 * - a run with it against the same run with CVODE's difference quotients of the true right-hand
 *   side (SIM_DISABLE_ANALYTIC_JACOBIAN, the path before it): tip path and pin force over a
 *   period agree to the solver tolerance, for one filament (cells and segments) and for three
 *   cilia by a wall (each filament's own block), and no difference-quotient evaluations are
 *   made. */
#include "hydro_cilia.h"
#include "hydrotest.h"
#include "links/simtest.h"
#include "test.h"

#include <lapacke.h>
#include <stdio.h>
#include <string.h>

#ifndef __has_feature
#define __has_feature(x) 0
#endif
#if __has_feature(address_sanitizer) || defined(__SANITIZE_ADDRESS__)
#define SANITIZED 1
#else
#define SANITIZED 0
#endif

/* Central difference quotients of hydro_fil_solve's rates in every joint angle (columns of
 * locked joints left 0): jac [nj x nj]. */
static void dq_jacobian(const sim_model *m, double th, double dth, const double *alpha,
                        const unsigned char *mode, double h, double *work, double *jac)
{
    size_t nj = m->fil.n_links - 1;
    double a[64], dp[64], dm[64];
    memset(jac, 0, nj * nj * sizeof(double));
    for (size_t p = 0; p < nj; p++) {
        if (mode && mode[p] != FIL_FREE)
            continue;
        hydro_fil_info hi;
        memcpy(a, alpha, nj * sizeof(double));
        a[p] = alpha[p] + h;
        fil_out o1 = { dp, NULL, NULL, { 0, 0 }, 0, 0, 0, 0 };
        CHECK(hydro_fil_solve(&m->fil, &m->hydro, th, dth, a, mode, work, &o1, &hi) == HYDRO_OK);
        a[p] = alpha[p] - h;
        fil_out o2 = { dm, NULL, NULL, { 0, 0 }, 0, 0, 0, 0 };
        CHECK(hydro_fil_solve(&m->fil, &m->hydro, th, dth, a, mode, work, &o2, &hi) == HYDRO_OK);
        for (size_t i = 0; i < nj; i++)
            jac[i + nj * p] = (dp[i] - dm[i]) / (2.0 * h);
    }
}

/* max |A - B| / max |B| over nj x nj */
static double rel_diff(const double *A, const double *B, size_t nj)
{
    double e = 0.0, s = 0.0;
    for (size_t i = 0; i < nj * nj; i++) {
        e = fmax(e, fabs(A[i] - B[i]));
        s = fmax(s, fabs(B[i]));
    }
    return e / s;
}

static void test_exact_at_rest(void)
{
    double worst = 0.0;
    for (int law = 0; law < 2; law++)
        for (int wall = 0; wall < 2; wall++)
            for (int lock = 0; lock < 2; lock++) {
                sim_model m;
                simtest_model(&m, 8, 1.0);
                if (law) {
                    m.fil.law.kind = FIL_LAW_TANH_SECANT;
                    m.fil.law.E_L = 4e-3;
                    m.fil.law.E_R = 1e-3;
                } else {
                    m.fil.law.E = 1e-3;
                }
                m.fil.limits = lock ? FIL_LIMITS_EVENTS : FIL_LIMITS_NONE;
                m.fil.alpha_min = -1.0;
                m.fil.alpha_max = 1.0;
                fil_model_prepare(&m.fil);
                ht_stokes(&m, 0.01, 1.0);
                if (wall) {
                    const double p[3] = { -0.05, 0.0, 0.0 }, nrm[3] = { 1.0, 0.0, 0.0 };
                    hydro_wall_plane(&m.hydro.wall, p, nrm);
                }
                unsigned char mode[7] = { 0 };
                if (lock) {
                    mode[2] = FIL_LOCK_MIN;
                    mode[5] = FIL_LOCK_MAX;
                }
                /* at rest: straight (m = 0 at alpha = 0), base not moving */
                double alpha[7] = { 0 }, J[49], Jd[49];
                double *work = malloc(hydro_fil_work_size(&m.fil, &m.hydro) * sizeof(double));
                hydro_fil_info hi;
                CHECK(hydro_fil_newton(&m.fil, &m.hydro, 1.3, alpha, lock ? mode : NULL, work, J, 7,
                                       &hi) == HYDRO_OK);
                dq_jacobian(&m, 1.3, 0.0, alpha, lock ? mode : NULL, 1e-5, work, Jd);
                double e = rel_diff(J, Jd, 7);
                worst = fmax(worst, e);
                CHECK(e < 1e-6);
                if (lock)
                    for (size_t i = 0; i < 7; i++) {
                        CHECK(J[2 + 7 * i] == 0.0 && J[i + 7 * 2] == 0.0);
                        CHECK(J[5 + 7 * i] == 0.0 && J[i + 7 * 5] == 0.0);
                    }
                free(work);
                sim_model_free(&m);
            }
    printf("at rest: frozen-resistance Newton matrix vs central differences, max relative "
           "%.2e (laws, walls, locked joints)\n",
           worst);
}

/* Rate of the simplified Newton iteration of an implicit step gamma with the Newton matrix
 * I - gamma J when the true Jacobian is Jd: the max-row-sum norm of
 * (I - gamma J)^-1 gamma (Jd - J) (below 1: it converges; small: as fast as with Jd). */
static double newton_rate(const double *J, const double *Jd, size_t nj, double gamma)
{
    double M[81], B[81];
    lapack_int piv[9];
    for (size_t j = 0; j < nj; j++)
        for (size_t i = 0; i < nj; i++) {
            M[i + nj * j] = (i == j ? 1.0 : 0.0) - gamma * J[i + nj * j];
            B[i + nj * j] = gamma * (Jd[i + nj * j] - J[i + nj * j]);
        }
    lapack_int n = (lapack_int)nj;
    CHECK(LAPACKE_dgesv(LAPACK_COL_MAJOR, n, n, M, n, piv, B, n) == 0);
    double r = 0.0;
    for (size_t i = 0; i < nj; i++) {
        double row = 0.0;
        for (size_t j = 0; j < nj; j++)
            row += fabs(B[i + nj * j]);
        r = fmax(r, row);
    }
    return r;
}

/* Moving, bent states: the geometric term left out vanishes with the bend and the rates (here
 * as their product: second order), and the Newton iteration's rate with the frozen matrix is
 * small at the steps the integrator takes (T / 400 and ten times that). */
static void test_moving(void)
{
    sim_model m;
    simtest_model(&m, 10, 1.0);
    m.fil.law.E = 1e-4; /* the paper's stiff-in-short-waves filament (Sp = 10 for N = 40) */
    fil_model_prepare(&m.fil);
    ht_stokes(&m, 0.01, 1.0);
    m.hydro.quadrature = 4; /* every pair by the same rule: no switch inside a difference */
    double *work = malloc(hydro_fil_work_size(&m.fil, &m.hydro) * sizeof(double));
    double e[3], rate[2] = { 0, 0 };
    static const double scale[3] = { 1.0, 0.1, 0.01 };
    for (int s = 0; s < 3; s++) {
        double alpha[9], J[81], Jd[81];
        for (int i = 0; i < 9; i++)
            alpha[i] = scale[s] * 0.3 * sin(0.9 * i + 0.4);
        hydro_fil_info hi;
        CHECK(hydro_fil_newton(&m.fil, &m.hydro, 0.8, alpha, NULL, work, J, 9, &hi) == HYDRO_OK);
        dq_jacobian(&m, 0.8, scale[s] * 1.0, alpha, NULL, 1e-6, work, Jd);
        e[s] = rel_diff(J, Jd, 9);
        if (s == 0) {
            rate[0] = newton_rate(J, Jd, 9, 2.0 * SIMTEST_PI / 400.0);
            rate[1] = newton_rate(J, Jd, 9, 2.0 * SIMTEST_PI / 40.0);
        }
    }
    printf("moving: max relative difference from difference quotients %.2e, %.2e, %.2e with "
           "the rates and bend scaled by 1, 0.1, 0.01; Newton rate %.2e at gamma = T/400, "
           "%.2e at T/40\n",
           e[0], e[1], e[2], rate[0], rate[1]);
    CHECK(e[1] < 0.05 * e[0]); /* second order in the scale */
    CHECK(e[2] < 0.05 * e[1] + 1e-8);
    CHECK(rate[0] < 0.1);
    CHECK(rate[1] < 0.5);
    free(work);
    sim_model_free(&m);
}

static void test_penalty(void)
{
    sim_model m;
    simtest_model(&m, 6, 1.0);
    m.fil.law.E = 1e-3;
    m.fil.limits = FIL_LIMITS_PENALTY;
    m.fil.alpha_min = -0.2;
    m.fil.alpha_max = 0.2;
    m.fil.k_pen = 0.5;
    fil_model_prepare(&m.fil);
    ht_stokes(&m, 0.02, 1.0);
    m.hydro.quadrature = 4;
    double *work = malloc(hydro_fil_work_size(&m.fil, &m.hydro) * sizeof(double));
    /* beyond the max stop (joint 2), the rest straight, the base at rest */
    double alpha[5] = { 0.0, 0.0, 0.3, 0.0, 0.0 }, J[25], J0[25], Jd[25];
    hydro_fil_info hi;
    CHECK(hydro_fil_newton(&m.fil, &m.hydro, 0.5, alpha, NULL, work, J, 5, &hi) == HYDRO_OK);
    dq_jacobian(&m, 0.5, 0.0, alpha, NULL, 1e-6, work, Jd);
    m.fil.k_pen = 0.0; /* the same matrix without the penalty's stiffness */
    CHECK(hydro_fil_newton(&m.fil, &m.hydro, 0.5, alpha, NULL, work, J0, 5, &hi) == HYDRO_OK);
    double e = fabs(J[12] - Jd[12]) / fabs(Jd[12]), e0 = fabs(J0[12] - Jd[12]) / fabs(Jd[12]);
    double rate = newton_rate(J, Jd, 5, 2.0 * SIMTEST_PI / 400.0);
    printf("penalty beyond a stop: the penalised joint's diagonal within %.2e of the difference "
           "quotient (%.2e without k_pen); Newton rate %.2e at gamma = T/400\n",
           e, e0, rate);
    CHECK(e < 0.2);
    CHECK(e0 > 0.5);
    CHECK(rate < 0.5);
    free(work);
    sim_model_free(&m);
}

/* One period: tip position and pin force at n samples of cilium / filament 0..K-1. */
static void run_period(sim_model *m, unsigned disable, size_t n, double *tip, double *F,
                       sim_stats *st)
{
    m->disable = disable;
    sim_data *d = sim_data_new(m);
    CHECK(d != NULL);
    CHECK(sim_reset(d, 0.0, NULL) == SIM_OK);
    size_t K = sim_cilia_count(d), nj = m->fil.n_links - 1;
    double T = m->drive.period, *da = malloc(nj * sizeof(double));
    for (size_t k = 1; k <= n; k++) {
        double tn = T * (double)k / (double)n;
        sim_step1(d, tn, NULL);
        sim_status rc = sim_step2(d, tn);
        if (rc != SIM_OK)
            fprintf(stderr, "%s\n", sim_data_error(d));
        CHECK(rc == SIM_OK);
        for (size_t c = 0; c < K; c++) {
            sim_view(d, c);
            double tx, ty;
            simtest_tip(d, &tx, &ty);
            fil_out o = { da, NULL, NULL, { 0, 0 }, 0, 0, 0, 0 };
            sim_solve_now(d, &o);
            size_t r = (k - 1) * K + c;
            tip[2 * r] = tx;
            tip[2 * r + 1] = ty;
            F[2 * r] = o.F_pin[0];
            F[2 * r + 1] = o.F_pin[1];
        }
        sim_view(d, 0);
    }
    sim_get_stats(d, st);
    free(da);
    sim_data_free(d);
}

static void compare_runs(sim_model *m, const char *name, size_t n, double tol_tip, double tol_F)
{
    size_t K = m->n_cilia ? m->n_cilia : 1, len = 2 * n * K;
    double *tip = malloc(2 * len * sizeof(double)), *F = malloc(2 * len * sizeof(double));
    sim_stats st[2];
    run_period(m, 0, n, tip, F, &st[0]);
    run_period(m, SIM_DISABLE_ANALYTIC_JACOBIAN, n, tip + len, F + len, &st[1]);
    double et = simtest_maxdiff(tip, tip + len, len), ef = 0.0, fs = 0.0;
    for (size_t i = 0; i < len; i++) {
        ef = fmax(ef, fabs(F[i] - F[len + i]));
        fs = fmax(fs, fabs(F[len + i]));
    }
    printf("%s: frozen-resistance Newton matrix vs difference quotients over a period: tip %.2e, "
           "pin force %.2e relative; steps %ld vs %ld, Newton matrices %ld vs %ld, "
           "difference-quotient rhs %ld vs %ld\n",
           name, et, ef / fs, st[0].steps, st[1].steps, st[0].jac_evals, st[1].jac_evals,
           st[0].lin_rhs_evals, st[1].lin_rhs_evals);
    CHECK(et < tol_tip);
    CHECK(ef / fs < tol_F);
    CHECK(st[0].jac_evals > 0);
    CHECK(st[0].lin_rhs_evals == 0); /* the matrix is not made of difference quotients */
    CHECK(st[1].lin_rhs_evals > 0);
    free(tip);
    free(F);
    m->disable = 0;
}

static void test_runs(void)
{
    sim_model m;
    simtest_model(&m, SANITIZED ? 6 : 12, SIMTEST_PI / 2);
    m.fil.law.E = 1e-3;
    fil_model_prepare(&m.fil);
    ht_stokes(&m, 0.02, 1.0);
    m.rtol = 1e-7;
    m.atol = 1e-9;
    m.max_steps = 1000000;
    compare_runs(&m, "one filament, cells", 32, 1e-5, 1e-5);
    if (!SANITIZED) { /* under the sanitizers: cells and the direct cilia only (runtime) */
        m.hydro.discretisation = HYDRO_SEGMENTS;
        compare_runs(&m, "one filament, segments", 32, 1e-5, 1e-5);
    }
    sim_model_free(&m);

    /* three cilia by a wall, stops as events, phase lag */
    simtest_model(&m, SANITIZED ? 4 : 5, 0.5);
    m.fil.law.kind = FIL_LAW_TANH_SECANT;
    m.fil.law.E_L = 1e-2;
    m.fil.law.E_R = 2e-3;
    m.fil.limits = FIL_LIMITS_EVENTS;
    m.fil.alpha_min = -0.5;
    m.fil.alpha_max = 0.5;
    fil_model_prepare(&m.fil);
    m.drive.centre = SIMTEST_PI / 2;
    ht_stokes(&m, 0.03, 1.0);
    const double p[3] = { 0.0, -0.05, 0.0 }, nrm[3] = { 0.0, 1.0, 0.0 };
    hydro_wall_plane(&m.hydro.wall, p, nrm);
    m.rtol = 1e-7;
    m.atol = 1e-9;
    m.max_steps = 1000000;
    sim_cilium c[3] = { { { 0.0, 0.0 }, 0.0, 0.0, NAN, NAN },
                        { { 0.6, 0.0 }, 0.0, 0.5, NAN, NAN },
                        { { 1.2, 0.0 }, 0.0, 1.0, NAN, NAN } };
    CHECK(sim_model_set_cilia(&m, c, 3) == 0);
    compare_runs(&m, "three cilia by a wall (direct)", 24, 1e-5, 1e-5);
    if (!SANITIZED) {
        m.cilia_method = HYDRO_CILIA_GMRES;
        compare_runs(&m, "three cilia by a wall (GMRES)", 24, 1e-5, 1e-5);
    }
    sim_model_free(&m);
}

int main(void)
{
    test_exact_at_rest();
    test_moving();
    test_penalty();
    if (!getenv("HN_SKIP_RUNS"))
        test_runs();
    return test_summary();
}
