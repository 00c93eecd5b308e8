/* test_fil_jacobian.c: fil_jacobian (the recursion differentiated) against central difference
 * quotients of fil_solve, on random states, link lengths and drag coefficients, for every
 * moment law (uniform, tanh-secant up to E_L/E_R = 1000 where the slope is negative,
 * tanh-tangent), no limits, penalty stops with joints beyond them and events with joints locked
 * at their stops, in dimensionless and SI (the rig's centimetre links in glycerin) scales. The
 * difference quotient is Richardson-extrapolated (error O(delta^4)); the step is scaled to each
 * joint's curvature length and kept away from the penalty's kinks. */
#include "fil.h"
#include "test.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define NMAX 40

static double urand(double a, double b)
{
    return a + (b - a) * ((double)rand() / (double)RAND_MAX);
}

typedef struct {
    double h[NMAX], cn[NMAX], ct[NMAX];
    fil_model m;
} model;

/* A random model: scale 0 dimensionless (length 1, C_N ~ 1), 1 SI (cm links, C_N ~ 5 Pa s). */
static void make_model(model *md, size_t N, int law, int limits, int si)
{
    memset(md, 0, sizeof *md);
    double L = si ? 0.06 : 1.0, c = si ? 5.0 : 1.0, Es = si ? 1e-6 : 1.0;
    for (size_t k = 0; k < N; k++) {
        md->h[k] = L * urand(0.3, 1.5) / (double)N;
        md->cn[k] = c * urand(0.5, 2.0);
        md->ct[k] = md->cn[k] / urand(1.0, 3.0);
    }
    fil_model *m = &md->m;
    m->n_links = N;
    m->h = md->h;
    m->c_n = md->cn;
    m->c_t = md->ct;
    m->law.kind = (fil_law_kind)law;
    m->law.E = Es * urand(1e-4, 1e-1);
    m->law.E_R = Es * urand(1e-4, 1e-2);
    m->law.E_L = m->law.E_R * (rand() % 3 == 0 ? 1000.0 : urand(1.0, 20.0));
    m->law.eps = (si ? 1.0 / L : 1.0) * urand(0.05, 0.5);
    m->limits = (fil_limits)limits;
    m->alpha_min = -urand(0.2, 0.6);
    m->alpha_max = urand(0.2, 0.6);
    m->k_pen = Es * urand(0.1, 10.0);
    fil_model_prepare(m);
}

static void rates(const fil_model *m, double th0, double dth0, const double *alpha,
                  const unsigned char *mode, double *work, double *da)
{
    fil_out o = { da, NULL, NULL, { 0, 0 }, 0, 0, 0, 0 };
    fil_solve(m, th0, dth0, alpha, mode, work, &o);
}

/* One random trial: the largest |J - J_dq| relative to the largest |J|, plus
 * the rates fil_jacobian returned against fil_solve's. */
static void trial(size_t N, int law, int limits, int si, double *err, double *err_rates,
                  int *locked)
{
    static double work[2048], jac[NMAX * NMAX], alpha[NMAX], ap[NMAX], am[NMAX], dap[NMAX],
        dam[NMAX], dmp[NMAX], da[NMAX], da0[NMAX];
    static unsigned char mode[NMAX];
    model md;
    make_model(&md, N, law, limits, si);
    const fil_model *m = &md.m;
    size_t nj = N - 1;
    double th0 = urand(-2, 2), dth0 = urand(-2, 2) * (si ? 0.3 : 1.0);
    *locked = 0;
    for (size_t i = 0; i < nj; i++) {
        double l = fil_joint_length(m, i);
        alpha[i] = urand(-0.8, 0.8);
        if (law != FIL_LAW_UNIFORM && rand() % 2) /* near the tanh transition */
            alpha[i] = l * m->law.eps * urand(-3.0, 3.0);
        mode[i] = FIL_FREE;
        if (limits == FIL_LIMITS_EVENTS) {
            int r = rand() % 3;
            if (r == 1) {
                mode[i] = FIL_LOCK_MIN;
                alpha[i] = m->alpha_min;
            } else if (r == 2) {
                mode[i] = FIL_LOCK_MAX;
                alpha[i] = m->alpha_max;
            } else if (alpha[i] < m->alpha_min || alpha[i] > m->alpha_max) {
                alpha[i] = 0.5 * (m->alpha_min + m->alpha_max);
            }
            *locked += mode[i] != FIL_FREE;
        }
    }
    fil_out o = { da, NULL, NULL, { 0, 0 }, 0, 0, 0, 0 };
    fil_jacobian(m, th0, dth0, alpha, mode, work, &o, jac, nj);
    rates(m, th0, dth0, alpha, mode, work, da0);
    *err_rates = 0.0;
    for (size_t i = 0; i < nj; i++)
        *err_rates = fmax(*err_rates, fabs(da[i] - da0[i]) / fmax(1e-300, fabs(da0[i])));
    *err = 0.0;
    double jmax = 0.0;
    for (size_t p = 0; p < nj; p++) {
        double l = fil_joint_length(m, p);
        double delta = 1e-3 * (law == FIL_LAW_UNIFORM ? 1.0 : fmin(1.0, l * m->law.eps));
        if (limits == FIL_LIMITS_PENALTY) {
            /* keep both sides of the quotient on one side of a stop */
            double gap = fmin(fabs(alpha[p] - m->alpha_min), fabs(alpha[p] - m->alpha_max));
            delta = fmin(delta, 0.25 * gap);
        }
        /* Richardson: (4 D(delta/2) - D(delta)) / 3, O(delta^4), so delta can be large enough
         * that rounding in the rates does not dominate */
        double *dq = dap + 0; /* reuse: D(delta) into dq, then the extrapolation */
        for (int half = 0; half < 2; half++) {
            double dl = half ? 0.5 * delta : delta;
            memcpy(ap, alpha, nj * sizeof(double));
            memcpy(am, alpha, nj * sizeof(double));
            ap[p] += dl;
            am[p] -= dl;
            rates(m, th0, dth0, ap, mode, work, dmp);
            rates(m, th0, dth0, am, mode, work, dam);
            for (size_t i = 0; i < nj; i++) {
                double D = (dmp[i] - dam[i]) / (2.0 * dl);
                dq[i] = half ? (4.0 * D - dq[i]) / 3.0 : D;
            }
        }
        double cmax = 0.0, dmax = 0.0;
        for (size_t i = 0; i < nj; i++) {
            double fd = mode[p] == FIL_FREE ? dq[i] : 0.0;
            cmax = fmax(cmax, fabs(jac[i + nj * p]));
            dmax = fmax(dmax, fabs(jac[i + nj * p] - fd));
        }
        jmax = fmax(jmax, cmax);
        *err = fmax(*err, dmax);
    }
    if (jmax > 0.0)
        *err /= jmax;
}

int main(void)
{
    srand(18);
    static const char *lname[3] = { "uniform", "secant", "tangent" };
    static const char *limname[3] = { "none", "events", "penalty" };
    int locked_total = 0;
    for (int law = 0; law < 3; law++)
        for (int lim = 0; lim < 3; lim++)
            for (int si = 0; si < 2; si++) {
                double worst = 0.0, worst_rates = 0.0;
                for (int t = 0; t < 12; t++) {
                    size_t N = t == 0 ? 2 : t % 4 == 0 ? NMAX : (size_t)(2 + rand() % 20);
                    double e, er;
                    int locked;
                    trial(N, law, lim, si, &e, &er, &locked);
                    worst = fmax(worst, e);
                    worst_rates = fmax(worst_rates, er);
                    locked_total += locked;
                }
                printf("%-8s limits %-8s %s: max |J - J_dq| / max |J| %.2e, rates %.1e\n",
                       lname[law], limname[lim], si ? "SI" : "dimensionless", worst, worst_rates);
                CHECK(worst < 1e-7);
                CHECK(worst_rates < 1e-12);
            }
    CHECK(locked_total > 0); /* the events trials did lock joints */
    return test_summary();
}
