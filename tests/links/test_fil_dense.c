/* test_fil_dense.c: the O(N) recursion of fil_solve against a dense O(N^3) assembly written
 * straight from docs/model.md section 1 (positions, link forces and torques about each joint,
 * residual of every joint balance, Gaussian elimination with partial pivoting), on random
 * states, link lengths, drag coefficients, laws and joint modes (locked joints with their
 * constraint moments as unknowns instead of their rates). Also the reactions and D. */
#include "fil.h"
#include "test.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define NMAX 48

static double urand(double a, double b)
{
    return a + (b - a) * ((double)rand() / (double)RAND_MAX);
}

/* Everything from docs/model.md section 1: given all joint rates, the residuals
 * r_i = sum_{k>i} tau_k(x_{i+1}) - m_i, the total force and torque about x_0, and D. */
typedef struct {
    size_t N;
    double h[NMAX], cn[NMAX], ct[NMAX];
    double th[NMAX], x[NMAX + 1][2];
} geom;

static double cross(const double a[2], const double b[2])
{
    return a[0] * b[1] - a[1] * b[0];
}

static void dense_eval(const geom *g, double dth0, const double *da, double *torque_i,
                       double Ftot[2], double *Ttot0, double *D)
{
    size_t N = g->N;
    double thd[NMAX], xd[NMAX][2], F[NMAX][2], Tself[NMAX];
    thd[0] = dth0;
    for (size_t k = 1; k < N; k++)
        thd[k] = thd[k - 1] + da[k - 1];
    xd[0][0] = xd[0][1] = 0.0;
    for (size_t k = 1; k < N; k++) {
        double n[2] = { -sin(g->th[k - 1]), cos(g->th[k - 1]) };
        xd[k][0] = xd[k - 1][0] + g->h[k - 1] * thd[k - 1] * n[0];
        xd[k][1] = xd[k - 1][1] + g->h[k - 1] * thd[k - 1] * n[1];
    }
    *D = 0.0;
    for (size_t k = 0; k < N; k++) {
        double t[2] = { cos(g->th[k]), sin(g->th[k]) }, n[2] = { -t[1], t[0] };
        double h = g->h[k], cn = g->cn[k], ct = g->ct[k];
        double tv = t[0] * xd[k][0] + t[1] * xd[k][1], nv = n[0] * xd[k][0] + n[1] * xd[k][1];
        /* K xdot = ct (t.v) t + cn (n.v) n */
        for (int c = 0; c < 2; c++)
            F[k][c] = -h * (ct * tv * t[c] + cn * nv * n[c]) - cn * h * h / 2 * thd[k] * n[c];
        Tself[k] = -cn * h * h / 2 * nv - cn * h * h * h / 3 * thd[k];
        *D += h * (ct * tv * tv + cn * nv * nv) + cn * h * h * thd[k] * nv +
              cn * h * h * h / 3 * thd[k] * thd[k];
    }
    /* tau_k(p) = (x_k - p) x F_k + Tself_k */
    for (size_t i = 0; i + 1 < N; i++) {
        double s = 0.0;
        for (size_t k = i + 1; k < N; k++) {
            double d[2] = { g->x[k][0] - g->x[i + 1][0], g->x[k][1] - g->x[i + 1][1] };
            s += cross(d, F[k]) + Tself[k];
        }
        torque_i[i] = s;
    }
    Ftot[0] = Ftot[1] = 0.0;
    *Ttot0 = 0.0;
    for (size_t k = 0; k < N; k++) {
        Ftot[0] += F[k][0];
        Ftot[1] += F[k][1];
        *Ttot0 += cross(g->x[k], F[k]) + Tself[k];
    }
}

/* Solve A u = b (n x n, row-major, overwritten) by Gaussian elimination, partial pivoting. */
static void gauss(size_t n, double *A, double *b)
{
    for (size_t c = 0; c < n; c++) {
        size_t p = c;
        for (size_t r = c + 1; r < n; r++)
            if (fabs(A[r * n + c]) > fabs(A[p * n + c]))
                p = r;
        if (p != c) {
            for (size_t j = 0; j < n; j++) {
                double t = A[c * n + j];
                A[c * n + j] = A[p * n + j];
                A[p * n + j] = t;
            }
            double t = b[c];
            b[c] = b[p];
            b[p] = t;
        }
        for (size_t r = c + 1; r < n; r++) {
            double f = A[r * n + c] / A[c * n + c];
            for (size_t j = c; j < n; j++)
                A[r * n + j] -= f * A[c * n + j];
            b[r] -= f * b[c];
        }
    }
    for (size_t c = n; c-- > 0;) {
        double s = b[c];
        for (size_t j = c + 1; j < n; j++)
            s -= A[c * n + j] * b[j];
        b[c] = s / A[c * n + c];
    }
}

static double work[NMAX * 16];

static void one_case(int trial, int law_kind, int limits)
{
    geom g;
    size_t N = trial % 5 == 0 ? 40 : (size_t)(1 + rand() % 12);
    g.N = N;
    fil_model m;
    memset(&m, 0, sizeof m);
    m.n_links = N;
    for (size_t k = 0; k < N; k++) {
        g.h[k] = urand(0.2, 1.5) / (double)N;
        g.cn[k] = urand(0.5, 2.0);
        g.ct[k] = g.cn[k] / urand(1.0, 3.0);
    }
    m.h = g.h;
    m.c_n = g.cn;
    m.c_t = g.ct;
    m.law.kind = (fil_law_kind)law_kind;
    m.law.E = urand(0.0, 0.01);
    m.law.E_R = urand(1e-4, 1e-2);
    m.law.E_L = m.law.E_R * urand(1.0, 1000.0);
    m.law.eps = 0.1;
    m.limits = (fil_limits)limits;
    m.alpha_min = -0.3;
    m.alpha_max = 0.4;
    m.k_pen = 3.0;
    fil_model_prepare(&m);

    double theta0 = urand(-2, 2), dth0 = urand(-2, 2), alpha[NMAX];
    unsigned char mode[NMAX];
    for (size_t i = 0; i + 1 < N; i++) {
        alpha[i] = urand(-0.8, 0.8);
        mode[i] = FIL_FREE;
        if (limits == FIL_LIMITS_EVENTS) {
            int r = rand() % 3;
            if (r == 1) {
                mode[i] = FIL_LOCK_MIN;
                alpha[i] = m.alpha_min;
            } else if (r == 2) {
                mode[i] = FIL_LOCK_MAX;
                alpha[i] = m.alpha_max;
            }
        }
    }
    g.th[0] = theta0;
    for (size_t k = 1; k < N; k++)
        g.th[k] = g.th[k - 1] + alpha[k - 1];
    g.x[0][0] = g.x[0][1] = 0.0;
    for (size_t k = 0; k < N; k++) {
        g.x[k + 1][0] = g.x[k][0] + g.h[k] * cos(g.th[k]);
        g.x[k + 1][1] = g.x[k][1] + g.h[k] * sin(g.th[k]);
    }

    /* Joint moments straight from the law (plus penalty). */
    double mel[NMAX];
    for (size_t i = 0; i + 1 < N; i++) {
        double l = 0.5 * (g.h[i] + g.h[i + 1]);
        mel[i] = fil_law_moment(&m.law, alpha[i] / l);
        if (limits == FIL_LIMITS_PENALTY && alpha[i] > m.alpha_max)
            mel[i] += m.k_pen * (alpha[i] - m.alpha_max);
        if (limits == FIL_LIMITS_PENALTY && alpha[i] < m.alpha_min)
            mel[i] += m.k_pen * (alpha[i] - m.alpha_min);
    }

    /* Residual r(u) = torque(u) - m_el - lambda; unknown u_i is dalpha_i (free) or lambda_i
     * (locked). Affine in u: columns from unit vectors. */
    size_t n = N - 1;
    static double A[NMAX * NMAX], b[NMAX], r0[NMAX], r1[NMAX], da[NMAX], Fs[2];
    double T0, D;
    for (size_t i = 0; i < NMAX; i++)
        da[i] = 0.0;
    dense_eval(&g, dth0, da, r0, Fs, &T0, &D);
    for (size_t i = 0; i < n; i++)
        r0[i] -= mel[i];
    for (size_t j = 0; j < n; j++) {
        if (mode[j] == FIL_FREE) {
            /* the linear part alone (no base rate), so no cancellation */
            da[j] = 1.0;
            dense_eval(&g, 0.0, da, r1, Fs, &T0, &D);
            da[j] = 0.0;
            for (size_t i = 0; i < n; i++)
                A[i * n + j] = r1[i];
        } else {
            for (size_t i = 0; i < n; i++)
                A[i * n + j] = i == j ? -1.0 : 0.0;
        }
    }
    for (size_t i = 0; i < n; i++)
        b[i] = -r0[i];
    static double A0[NMAX * NMAX], b0[NMAX], res[NMAX];
    memcpy(A0, A, sizeof A);
    memcpy(b0, b, sizeof b);
    gauss(n, A, b);
    /* one step of iterative refinement against the unfactored matrix */
    for (size_t i = 0; i < n; i++) {
        double s = b0[i];
        for (size_t j = 0; j < n; j++)
            s -= A0[i * n + j] * b[j];
        res[i] = s;
    }
    memcpy(A, A0, sizeof A);
    gauss(n, A, res);
    for (size_t i = 0; i < n; i++)
        b[i] += res[i];
    double lam_ref[NMAX];
    for (size_t i = 0; i < n; i++) {
        da[i] = mode[i] == FIL_FREE ? b[i] : 0.0;
        lam_ref[i] = mode[i] == FIL_FREE ? 0.0 : b[i];
    }
    double tq[NMAX];
    dense_eval(&g, dth0, da, tq, Fs, &T0, &D);

    double dalpha[NMAX], mom[NMAX], lam[NMAX];
    fil_out out = { dalpha, mom, lam, { 0, 0 }, 0, 0, 0, 1 };
    fil_solve(&m, theta0, dth0, alpha, mode, work, &out);
    /* Errors relative to the largest entry of each quantity (the dense system's own
     * conditioning bounds what round-off agreement means). */
    double err = 0.0, scale = 1.0, sda = 1.0, slam = 1e-3, smom = 1e-3;
    for (size_t i = 0; i < n; i++) {
        sda = fmax(sda, fabs(da[i]));
        slam = fmax(slam, fabs(lam_ref[i]));
        smom = fmax(smom, fabs(tq[i]));
    }
    for (size_t i = 0; i < n; i++) {
        err = fmax(err, fabs(dalpha[i] - da[i]) / sda);
        err = fmax(err, fabs(lam[i] - lam_ref[i]) / slam);
        err = fmax(err, fabs(mom[i] - tq[i]) / smom);
    }
    scale = fmax(1.0, fabs(T0));
    err = fmax(err, fabs(out.M_act + T0) / scale);
    err = fmax(err, fabs(out.F_pin[0] + Fs[0]) / fmax(1.0, fabs(Fs[0])));
    err = fmax(err, fabs(out.F_pin[1] + Fs[1]) / fmax(1.0, fabs(Fs[1])));
    err = fmax(err, fabs(out.D - D) / fmax(1e-3, D));
    /* power balance, pointwise: M_act dtheta0 = D + sum m dalpha */
    err = fmax(err, fabs(out.M_act * dth0 - out.D - out.P_el) / fmax(1e-3, D));
    /* The approximate Newton solve: (M + gamma D) x = M b on the free joints, with M = -T
     * (T_ij the torque at joint i of unit rate j, base at rest) straight from
     * docs/model.md section 1 and D the clamped incremental stiffness of the law (and penalty). */
    {
        static double T[NMAX * NMAX], bb[NMAX], xx[NMAX], nw[NMAX * 24], col[NMAX];
        double gamma = urand(0.0, 5.0), zero[NMAX] = { 0 }, F2[2], T2, D2;
        for (size_t j = 0; j < n; j++) {
            zero[j] = 1.0;
            dense_eval(&g, 0.0, zero, col, F2, &T2, &D2);
            zero[j] = 0.0;
            for (size_t i = 0; i < n; i++)
                T[i * n + j] = col[i];
            bb[j] = urand(-1, 1);
        }
        fil_newton_solve(&m, theta0, alpha, limits == FIL_LIMITS_EVENTS ? mode : NULL, gamma, bb,
                         xx, nw);
        double nres = 0.0, sc = 1e-300;
        for (size_t i = 0; i < n; i++) {
            if (mode[i] != FIL_FREE) {
                CHECK(xx[i] == 0.0);
                continue;
            }
            double l = 0.5 * (g.h[i] + g.h[i + 1]);
            double d = fil_law_stiffness(&m.law, alpha[i] / l) / l;
            if (limits == FIL_LIMITS_PENALTY && (alpha[i] > m.alpha_max || alpha[i] < m.alpha_min))
                d += m.k_pen;
            d = d > 0.0 ? d : 0.0;
            double lhs = gamma * d * xx[i], rhs = 0.0;
            for (size_t j = 0; j < n; j++) {
                if (mode[j] != FIL_FREE)
                    continue;
                lhs -= T[i * n + j] * xx[j];
                rhs -= T[i * n + j] * bb[j];
                sc = fmax(sc, fabs(T[i * n + j] * bb[j]));
            }
            nres = fmax(nres, fabs(lhs - rhs));
        }
        CHECK(nres < 1e-11 * sc);
        if (nres >= 1e-11 * sc)
            fprintf(stderr, "  newton solve residual %.3g (scale %.3g)\n", nres, sc);
    }

    /* Residual of each solution in the balances (diagnostic) */
    double rr[NMAX], Fx[2], Tx, Dx, res_rec = 0.0, res_dense = 0.0;
    dense_eval(&g, dth0, dalpha, rr, Fx, &Tx, &Dx);
    for (size_t i = 0; i < n; i++)
        res_rec = fmax(res_rec, fabs(rr[i] - mel[i] - lam[i]) / smom);
    for (size_t i = 0; i < n; i++)
        res_dense = fmax(res_dense, fabs(tq[i] - mel[i] - lam_ref[i]) / smom);
    /* Backward error of the recursion in the dense balances: round-off. Forward agreement:
     * round-off times the dense system's conditioning, which grows with N (coiled chains). */
    double tol = N > 12 ? 1e-7 : 1e-9;
    CHECK(res_rec < 1e-11);
    CHECK(err < tol);
    CHECK(out.D >= 0.0);
    if (err >= tol || res_rec >= 1e-11 || trial % 50 == 0)
        fprintf(stderr, "  residuals: recursion %.3g dense %.3g\n", res_rec, res_dense);
    if (err >= tol || res_rec >= 1e-11 || trial % 50 == 0)
        fprintf(stderr, "  trial %d N=%zu law=%d limits=%d err %.3g\n", trial, N, law_kind, limits,
                err);
}

int main(void)
{
    srand(12345);
    for (int trial = 0; trial < 400; trial++)
        one_case(trial, trial % 3, (trial / 3) % 3);
    return test_summary();
}
