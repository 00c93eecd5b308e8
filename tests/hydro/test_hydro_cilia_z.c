/* test_hydro_cilia_z: cilia out of the beat plane (hydro_cilia_set.z: each filament beats in its
 * own plane parallel to the beat plane, coupled through the 3-D kernels, its motion planar).
 * Checks, each against an independent truth:
 * - a lone cilium through the 3-D mobility, in a plane z away, is the planar path's (cells and
 *   segments, with and without a wall) to round-off, with no force normal to its plane (the
 *   kernels' reflection symmetry), and is moved by no z offset;
 * - two cilia side by side across the plane d apart interact like a Stokeslet's far field:
 *   log-log slope -1 in free space; above a wall d^-5, the slope of the wall kernel itself for a
 *   displacement along the wall normal to the force (Blake 1971: the d^-3 stresslet term
 *   vanishes there);
 * - the mirror symmetry z -> -z: two cilia at +h and -h driven in phase move identically over a
 *   period and push the fluid with opposite forces along z;
 * - GMRES against the direct solve in 3-D;
 * - the coupled resistance of the planar rates is symmetric positive definite (LAPACK's
 *   eigenvalues) with the 3-D coupling, and segments agree with cells on it;
 * - the power balance per filament to 1e-9 and total D >= 0 at every sample (three cilia in a
 *   row across the plane by a wall, events);
 * - contact in 3-D: axes in planes closer than a diameter meet (named, timed, state finite),
 *   axes in planes farther apart pass each other; the scene refuses cilia overlapping at rest by
 *   their 3-D distance and accepts bases on one line across the plane; cilia.z's refusals. */
#include "hydro_cilia.h"
#include "scene.h"
#include "ciliatest.h"
#include "hydrotest.h"
#include "links/simtest.h"
#include "test.h"

#include <lapacke.h>
#include <stdio.h>
#include <string.h>

#define MU_02 (5.10517018598809 / (4.0 * SIMTEST_PI))

static unsigned seed = 5;
static double rnd(void)
{
    seed = seed * 1664525u + 1013904223u;
    return (double)(seed >> 8) / 8388608.0 - 1.0;
}

static sim_cilium cil(double x, double y, double z, double phase)
{
    sim_cilium c = { { x, y, z }, 0.0, phase, NAN, NAN };
    return c;
}

/* One solve of K filaments; r [K][nj + 4]: rates, F_pin, M_act, D. Fz [K] (may be NULL): the
 * sum of each filament's forces normal to the plane. Returns the status. */
static hydro_status solve(const sim_model *m, const hydro_cilia_set *s, const double *th,
                          const double *dth, const double *alpha, const unsigned char *mode,
                          double *r, double *Fz)
{
    size_t K = s->K, nj = m->fil.n_links - 1, w = nj + 4;
    double *work = malloc(hydro_cilia_set_work_size(&m->fil, &m->hydro, s) * sizeof(double));
    fil_out o[4];
    for (size_t c = 0; c < K; c++) {
        fil_out oc = { r + c * w, NULL, NULL, { 0, 0 }, 0, 0, 0, 1 };
        o[c] = oc;
    }
    hydro_cilia_info hi;
    hydro_status st = hydro_cilia_solve(&m->fil, &m->hydro, s, th, dth, alpha, mode, work, o, &hi);
    for (size_t c = 0; c < K; c++) {
        r[c * w + nj] = o[c].F_pin[0];
        r[c * w + nj + 1] = o[c].F_pin[1];
        r[c * w + nj + 2] = o[c].M_act;
        r[c * w + nj + 3] = o[c].D;
    }
    if (Fz && st == HYDRO_OK) {
        size_t M = K * hydro_fil_cells(&m->fil, &m->hydro, NULL, NULL);
        double *F = malloc(3 * M * sizeof(double));
        size_t *cl = malloc(M * sizeof(size_t));
        CHECK(hydro_cilia_cell_forces3(&m->fil, &m->hydro, s, work, NULL, NULL, F, cl) == M);
        for (size_t c = 0; c < K; c++)
            Fz[c] = 0.0;
        for (size_t p = 0; p < M; p++)
            Fz[cl[p]] += F[3 * p + 2];
        free(F);
        free(cl);
    }
    free(work);
    return st;
}

/* The relative difference of two result rows of n numbers, each against the largest of a. */
static double rel(const double *a, const double *b, size_t n)
{
    double sc = 0.0, df = 0.0;
    for (size_t i = 0; i < n; i++) {
        sc = fmax(sc, fabs(a[i]));
        df = fmax(df, fabs(a[i] - b[i]));
    }
    return df / sc;
}

/* A lone cilium: the 3-D mobility in a plane z = 0.7 against the planar path. */
static void test_lone(void)
{
    sim_model m;
    simtest_model(&m, 5, 1.0);
    m.fil.limits = FIL_LIMITS_EVENTS;
    m.fil.alpha_min = -1.0;
    m.fil.alpha_max = 1.0;
    fil_model_prepare(&m.fil);
    ht_stokes(&m, 0.02, 1.0);
    m.hydro.resolution = 3;
    enum { NJ = 4, W = NJ + 4 };
    double worst = 0.0, fz = 0.0;
    int n = 0;
    for (int disc = 0; disc < 2; disc++)
        for (int wall = 0; wall < 2; wall++) {
            m.hydro.discretisation = disc ? HYDRO_SEGMENTS : HYDRO_CELLS;
            m.hydro.wall.on = 0;
            if (wall) {
                const double p[3] = { 0.0, -0.05, 0.0 }, nrm[3] = { 0.2, 1.0, 0.0 };
                hydro_wall_plane(&m.hydro.wall, p, nrm);
            }
            for (int k = 0; k < 2; k++) {
                double th = 1.4 + 0.2 * rnd(), dth = rnd(), alpha[NJ];
                unsigned char mode[NJ];
                for (int i = 0; i < NJ; i++) {
                    alpha[i] = -0.2 + 0.2 * rnd();
                    mode[i] = (k == 1 && i == 2) ? FIL_LOCK_MAX : FIL_FREE;
                }
                double base[2] = { 0.3, 0.1 }, z = 0.7, r[2][W], Fz[2][1];
                hydro_cilia_set s2 = { 1, base, HYDRO_CILIA_DIRECT, 0.0, NULL, 0 };
                hydro_cilia_set s3 = { 1, base, HYDRO_CILIA_DIRECT, 0.0, &z, 1 };
                CHECK(hydro_cilia_is_3d(&s3) && !hydro_cilia_is_3d(&s2));
                CHECK(solve(&m, &s2, &th, &dth, alpha, mode, r[0], Fz[0]) == HYDRO_OK);
                CHECK(solve(&m, &s3, &th, &dth, alpha, mode, r[1], Fz[1]) == HYDRO_OK);
                worst = fmax(worst, rel(r[0], r[1], W));
                fz = fmax(fz, fabs(Fz[1][0]) / hypot(r[1][NJ], r[1][NJ + 1]));
                CHECK(Fz[0][0] == 0.0);
                n++;
            }
        }
    printf("lone cilium, 3-D mobility at z = 0.7 vs planar (cells, segments, with and without a "
           "wall, %d states): max relative difference %.2g, |F_z| / |F_pin| %.2g\n",
           n, worst, fz);
    CHECK(worst < 1e-10);
    CHECK(fz < 1e-12);
    sim_model_free(&m);
}

/* Filament 0 (base at the origin) with a second one d away across the plane (base (0, 0, d)),
 * the relative change of filament 0's rates and forces against it alone. */
static double across(const sim_model *m, double d)
{
    enum { NJ = 5, W = NJ + 4 };
    double base[4] = { 0.0, 0.0, 0.0, 0.0 }, z[2] = { 0.0, d };
    double th[2] = { 1.2, 1.2 }, dth[2] = { 1.0, 1.0 }, alpha[2 * NJ];
    for (int i = 0; i < NJ; i++)
        alpha[i] = alpha[NJ + i] = -0.1 * (i + 1);
    double r1[W], r2[2 * W];
    hydro_cilia_set s1 = { 1, base, HYDRO_CILIA_DIRECT, 0.0, NULL, 0 };
    hydro_cilia_set s2 = { 2, base, HYDRO_CILIA_DIRECT, 0.0, z, 0 };
    CHECK(solve(m, &s1, th, dth, alpha, NULL, r1, NULL) == HYDRO_OK);
    CHECK(solve(m, &s2, th, dth, alpha, NULL, r2, NULL) == HYDRO_OK);
    double num = 0.0, den = 0.0;
    for (int q = 0; q < NJ + 3; q++) { /* rates, F_pin, M_act */
        num += (r2[q] - r1[q]) * (r2[q] - r1[q]);
        den += r1[q] * r1[q];
    }
    return sqrt(num / den);
}

static double slope(double d0, double e0, double d1, double e1)
{
    return log(e1 / e0) / log(d1 / d0);
}

static void test_across(void)
{
    sim_model m;
    simtest_model(&m, 6, 1.0);
    ht_stokes(&m, 0.02, 1.0);
    m.hydro.resolution = 3;
    static const double ds[] = { 0.5, 2, 8, 32, 64 };
    double e[5], ew[5];
    for (int i = 0; i < 5; i++)
        e[i] = across(&m, ds[i]);
    const double p[3] = { 0.0, -0.02, 0.0 }, nrm[3] = { 0.0, 1.0, 0.0 };
    hydro_wall_plane(&m.hydro.wall, p, nrm);
    for (int i = 0; i < 5; i++)
        ew[i] = across(&m, ds[i]);
    /* the kernel's own far field across the plane at heights 0.5 and 0.3 above the wall: a force
     * along x (in the beat plane, along the wall) seen d away along z (along the wall, normal to
     * the force) */
    double S[2][9];
    hydro_wall w0;
    const double p0[3] = { 0.0, 0.0, 0.0 };
    hydro_wall_plane(&w0, p0, nrm);
    for (int j = 0; j < 2; j++) {
        double x[3] = { 0.0, 0.5, ds[3 + j] }, y[3] = { 0.0, 0.3, 0.0 };
        hydro_kernel(&w0, x, y, 0.02, 1.0, S[j]);
    }
    double sk = slope(ds[3], fabs(S[0][0]), ds[4], fabs(S[1][0]));
    printf("two cilia side by side across the plane, d apart (relative change of cilium 0's "
           "rates and forces):\n");
    for (int i = 0; i < 5; i++)
        printf("  d = %4g L: free %.3e  wall %.3e\n", ds[i], e[i], ew[i]);
    double sf = slope(ds[3], e[3], ds[4], e[4]), sw = slope(ds[3], ew[3], ds[4], ew[4]);
    printf("slopes (d = 32..64): free %.3f (Stokeslet: -1), wall %.3f (the kernel S_xx across "
           "the plane: %.3f)\n",
           sf, sw, sk);
    for (int i = 1; i < 5; i++) {
        CHECK(e[i] < e[i - 1]);
        CHECK(ew[i] < ew[i - 1]);
    }
    CHECK(fabs(sf + 1.0) < 0.05);
    /* Blake: the wall-parallel Stokeslet's stresslet far field u_i ~ 12 h z x_i (x . F) / r^5
     * vanishes for a displacement normal to the force; what is left decays as d^-5 */
    CHECK(fabs(sk + 5.0) < 0.05);
    CHECK(fabs(sw - sk) < 0.1);
    sim_model_free(&m);
}

/* Mirror symmetry z -> -z: cilia at +h and -h in phase. */
static void test_symmetry(void)
{
    sim_model m;
    simtest_model(&m, 5, 1.0);
    m.fil.law.E = 0.02;
    fil_model_prepare(&m.fil);
    ht_stokes(&m, 0.02, MU_02);
    m.hydro.resolution = 2;
    m.hydro.quadrature = 3;
    m.rtol = 1e-8;
    m.atol = 1e-11;
    m.drive.period = 2.0 * SIMTEST_PI;
    m.drive.centre = SIMTEST_PI / 2;
    const double p[3] = { 0.0, -0.05, 0.0 }, nrm[3] = { 0.0, 1.0, 0.0 };
    hydro_wall_plane(&m.hydro.wall, p, nrm);
    /* a fixed pose: equal rates and in-plane forces, opposite forces along z */
    {
        enum { NJ = 4, W = NJ + 4 };
        double base[4] = { 0.0, 0.0, 0.0, 0.0 }, z[2] = { 0.15, -0.15 };
        double th[2] = { 1.3, 1.3 }, dth[2] = { 0.8, 0.8 }, alpha[2 * NJ], r[2 * W], Fz[2];
        for (int i = 0; i < NJ; i++)
            alpha[i] = alpha[NJ + i] = -0.15 * (i + 1);
        hydro_cilia_set s = { 2, base, HYDRO_CILIA_DIRECT, 0.0, z, 0 };
        CHECK(solve(&m, &s, th, dth, alpha, NULL, r, Fz) == HYDRO_OK);
        double d = rel(r, r + W, W), fz = fabs(Fz[0] + Fz[1]) / fabs(Fz[0]);
        printf("cilia at z = +-0.15, one pose: rates and forces differ by %.2g (relative), F_z "
               "%.4g and %.4g (sum / each %.2g; F_pin %.4g)\n",
               d, Fz[0], Fz[1], fz, hypot(r[NJ], r[NJ + 1]));
        CHECK(d < 1e-12);
        CHECK(fz < 1e-12);
        CHECK(fabs(Fz[0]) > 1e-3 * hypot(r[NJ], r[NJ + 1])); /* the coupling is there */
    }
    /* a period */
    sim_cilium c[2] = { cil(0.0, 0.0, 0.3, 0.0), cil(0.0, 0.0, -0.3, 0.0) };
    CHECK(sim_model_set_cilia(&m, c, 2) == 0);
    sim_data *d = sim_data_new(&m);
    sim_reset(d, 0.0, NULL);
    double worst = 0.0, sc = 0.0, lone = 0.0;
    /* a lone cilium for scale: how much the pair's coupling changes the motion */
    sim_model ml;
    simtest_model(&ml, 5, 1.0);
    ml.fil.law.E = 0.02;
    fil_model_prepare(&ml.fil);
    ht_stokes(&ml, 0.02, MU_02);
    ml.hydro = m.hydro;
    ml.rtol = m.rtol;
    ml.atol = m.atol;
    ml.drive = m.drive;
    sim_cilium c1 = cil(0.0, 0.0, 0.0, 0.0);
    CHECK(sim_model_set_cilia(&ml, &c1, 1) == 0);
    sim_data *dl = sim_data_new(&ml);
    sim_reset(dl, 0.0, NULL);
    int ok = 1;
    for (int s = 1; s <= 8; s++) {
        double tn = s * m.drive.period / 8;
        sim_step1(d, tn, NULL);
        ok &= sim_step2(d, tn) == SIM_OK;
        sim_step1(dl, tn, NULL);
        ok &= sim_step2(dl, tn) == SIM_OK;
        double a[2][4];
        for (size_t k = 0; k < 2; k++) {
            sim_view(d, k);
            memcpy(a[k], sim_alpha(d), 4 * sizeof(double));
        }
        sim_view(d, 0);
        for (int i = 0; i < 4; i++) {
            worst = fmax(worst, fabs(a[0][i] - a[1][i]));
            sc = fmax(sc, fabs(a[0][i]));
            lone = fmax(lone, fabs(a[0][i] - sim_alpha(dl)[i]));
        }
    }
    CHECK(ok);
    printf("cilia at z = +-0.3 in phase by a wall, one period: max |alpha_0 - alpha_1| %.2g (of "
           "%.3g; against a lone cilium %.3g)\n",
           worst, sc, lone);
    CHECK(worst <= 1e-9 * sc);
    CHECK(lone > 1e-4 * sc); /* they do interact */
    sim_data_free(d);
    sim_data_free(dl);
    sim_model_free(&ml);
    sim_model_free(&m);
}

/* GMRES (block preconditioner over each filament's 3-D unknowns) against the direct solve,
 * three cilia across the plane by a wall, locked joints, cells and segments. */
static void test_gmres(void)
{
    sim_model m;
    simtest_model(&m, 4, 1.0);
    m.fil.limits = FIL_LIMITS_EVENTS;
    m.fil.alpha_min = -1.0;
    m.fil.alpha_max = 1.0;
    fil_model_prepare(&m.fil);
    ht_stokes(&m, 0.02, 1.0);
    m.hydro.quadrature = 3;
    const double p[3] = { 0.0, -0.03, 0.0 }, nrm[3] = { 0.0, 1.0, 0.0 };
    hydro_wall_plane(&m.hydro.wall, p, nrm);
    enum { K = 3, NJ = 3, W = NJ + 4 };
    double base[2 * K] = { 0.0, 0.0, 0.2, 0.0, 0.1, 0.0 }, z[K] = { 0.0, 0.25, 0.5 };
    double worst = 0.0;
    for (int disc = 0; disc < 2; disc++) {
        m.hydro.discretisation = disc ? HYDRO_SEGMENTS : HYDRO_CELLS;
        m.hydro.resolution = disc ? 2 : 3;
        double th[K], dth[K], alpha[K * NJ];
        unsigned char mode[K * NJ];
        for (int c = 0; c < K; c++) {
            th[c] = 1.57 + 0.2 * rnd();
            dth[c] = rnd();
        }
        for (int i = 0; i < K * NJ; i++) {
            alpha[i] = 0.1 * rnd();
            mode[i] = i % 4 == 1 ? FIL_LOCK_MIN : FIL_FREE;
        }
        double r[2][K * W];
        for (int meth = 0; meth < 2; meth++) {
            hydro_cilia_set s = { K,     base, meth ? HYDRO_CILIA_GMRES : HYDRO_CILIA_DIRECT,
                                  1e-12, z,    0 };
            CHECK(solve(&m, &s, th, dth, alpha, mode, r[meth], NULL) == HYDRO_OK);
        }
        for (int q = 0; q < W; q++) {
            double sc = 0.0, df = 0.0;
            for (int c = 0; c < K; c++) {
                sc = fmax(sc, fabs(r[0][c * W + q]));
                df = fmax(df, fabs(r[1][c * W + q] - r[0][c * W + q]));
            }
            if (sc > 1e-12)
                worst = fmax(worst, df / sc);
        }
    }
    printf("3-D, GMRES vs direct, 3 cilia across the plane by a wall (cells, segments): max "
           "relative difference %.2g\n",
           worst);
    CHECK(worst < 1e-8);
    sim_model_free(&m);
}

/* The coupled resistance: symmetric positive definite with the 3-D coupling. */
static void test_spd(void)
{
    sim_model m;
    simtest_model(&m, 4, 1.0);
    ht_stokes(&m, 0.02, 1.0);
    m.hydro.resolution = 4;
    const double p[3] = { 0.0, -0.03, 0.0 }, nrm[3] = { 0.0, 1.0, 0.0 };
    enum { K = 3, N = 4, NK = K * N };
    double base[2 * K] = { 0.0, 0.0, 0.1, 0.0, 0.05, 0.0 }, z[K] = { 0.0, 0.1, 0.2 };
    double min_ev = 1e300, asym = 0.0, seg_cells = 0.0;
    for (int wall = 0; wall < 2; wall++) {
        m.hydro.wall.on = 0;
        if (wall)
            hydro_wall_plane(&m.hydro.wall, p, nrm);
        double th[K], alpha[K * (N - 1)], R[2][NK * NK];
        for (int c = 0; c < K; c++)
            th[c] = 1.5 + 0.2 * rnd();
        for (int i = 0; i < K * (N - 1); i++)
            alpha[i] = 0.3 * rnd();
        for (int disc = 0; disc < 2; disc++) {
            m.hydro.discretisation = disc ? HYDRO_SEGMENTS : HYDRO_CELLS;
            m.hydro.resolution = disc ? 2 : 4;
            hydro_cilia_set s = { K, base, HYDRO_CILIA_DIRECT, 0.0, z, 0 };
            double *w = malloc(hydro_cilia_set_work_size(&m.fil, &m.hydro, &s) * sizeof(double));
            hydro_cilia_info hi;
            CHECK(hydro_cilia_resistance(&m.fil, &m.hydro, &s, th, alpha, w, R[disc], &hi) ==
                  HYDRO_OK);
            free(w);
            double Rs[NK * NK], ev[NK], big = 0.0;
            for (int i = 0; i < NK * NK; i++)
                big = fmax(big, fabs(R[disc][i]));
            for (int i = 0; i < NK; i++)
                for (int j = 0; j < NK; j++)
                    asym = fmax(asym, fabs(R[disc][i + j * NK] - R[disc][j + i * NK]) / big);
            memcpy(Rs, R[disc], sizeof Rs);
            CHECK(LAPACKE_dsyev(LAPACK_COL_MAJOR, 'N', 'L', NK, Rs, NK, ev) == 0);
            min_ev = fmin(min_ev, ev[0] / ev[NK - 1]);
        }
        double sc = 0.0, df = 0.0;
        for (int i = 0; i < NK * NK; i++) {
            sc = fmax(sc, fabs(R[0][i]));
            df = fmax(df, fabs(R[0][i] - R[1][i]));
        }
        seg_cells = fmax(seg_cells, df / sc);
    }
    printf("3 cilia 0.1 apart across the plane: resistance asymmetry %.2g, smallest eigenvalue / "
           "largest %.3g; segments vs cells (same unknowns' scale) %.3g\n",
           asym, min_ev, seg_cells);
    CHECK(asym == 0.0);
    CHECK(min_ev > 0.0);
    CHECK(seg_cells < 0.05);
    sim_model_free(&m);
}

static void test_power(void)
{
    sim_model m;
    ciliatest_hinged_model(&m, 4, 24);
    m.hydro.resolution = 2;
    m.hydro.quadrature = 3; /* the balance, not the quadrature, is under test */
    const double p[3] = { 0.0, -0.05, 0.0 }, nrm[3] = { 0.0, 1.0, 0.0 };
    hydro_wall_plane(&m.hydro.wall, p, nrm);
    sim_cilium c[3] = { cil(0.0, 0.0, 0.0, 0.0), cil(0.0, 0.0, 0.4, 0.5), cil(0.0, 0.0, 0.8, 1.0) };
    CHECK(sim_model_set_cilia(&m, c, 3) == 0);
    sim_data *d = sim_data_new(&m);
    ciliatest_balance b = { 0.0, 1e300, 0, 0 };
    sim_observer ob = { ciliatest_on_sample, NULL, &b };
    sim_run_info info;
    sim_status st = sim_run(d, &ob, &info);
    if (st != SIM_OK)
        fprintf(stderr, "%s\n", sim_data_error(d));
    CHECK(st == SIM_OK);
    sim_stats ss;
    sim_get_stats(d, &ss);
    printf("three cilia in a row across the plane by a wall (0.4 apart, events, phase lag 0.5 "
           "rad): %d samples, %ld events, max |balance| per filament %.2g, min total D / sum "
           "|D_c| %.3g\n",
           b.samples, ss.events, b.worst_bal, b.min_Dtot);
    CHECK(b.bad == 0);
    CHECK(b.samples > 0);
    CHECK(b.worst_bal <= 1e-9);
    CHECK(b.min_Dtot >= 0.0);
    sim_data_free(d);
    sim_model_free(&m);
}

/* Two mirrored cilia swung towards each other (test_hydro_cilia's contact) in planes dz apart:
 * closer than a diameter they meet, farther they pass. */
static sim_status swing(double dz, char *msg, size_t len, double *period)
{
    sim_model m;
    simtest_model(&m, 5, 1.2);
    m.fil.law.E = 0.05;
    fil_model_prepare(&m.fil);
    ht_stokes(&m, 0.02, MU_02);
    m.hydro.resolution = 2;
    m.hydro.quadrature = 3;
    m.drive.centre = SIMTEST_PI / 2;
    m.periods = 1;
    sim_cilium c[2] = { cil(0.0, 0.0, 0.0, 0.0), cil(0.6, 0.0, dz, 0.0) };
    c[1].amplitude = -1.2;
    c[1].centre = SIMTEST_PI / 2;
    CHECK(sim_model_set_cilia(&m, c, 2) == 0);
    sim_data *d = sim_data_new(&m);
    sim_run_info info;
    sim_status st = sim_run(d, NULL, &info);
    snprintf(msg, len, "%s", sim_data_error(d));
    int finite = 1;
    for (size_t k = 0; k < 2; k++) {
        sim_view(d, k);
        for (size_t i = 0; i < 4; i++)
            finite &= isfinite(sim_alpha(d)[i]);
    }
    CHECK(finite);
    *period = m.drive.period;
    sim_data_free(d);
    sim_model_free(&m);
    return st;
}

static void test_contact(void)
{
    /* the check itself: straight cilia crossing in projection, planes dz apart */
    sim_model m;
    simtest_model(&m, 2, 1.0);
    ht_stokes(&m, 0.02, 1.0);
    m.hydro.resolution = 2;
    double base[4] = { 0.0, 0.0, 0.5, 0.0 }, th[2] = { 1.0, 2.1 }, dth[2] = { 1.0, 1.0 };
    double alpha[2] = { 0.0, 0.0 }, r[2 * 5];
    for (int k = 0; k < 2; k++) {
        double z[2] = { 0.0, k ? 0.05 : 0.03 };
        hydro_cilia_set s = { 2, base, HYDRO_CILIA_DIRECT, 0.0, z, 0 };
        double *w = malloc(hydro_cilia_set_work_size(&m.fil, &m.hydro, &s) * sizeof(double));
        fil_out o[2] = { { r, NULL, NULL, { 0, 0 }, 0, 0, 0, 1 },
                         { r + 5, NULL, NULL, { 0, 0 }, 0, 0, 0, 1 } };
        hydro_cilia_info hi;
        hydro_status st = hydro_cilia_solve(&m.fil, &m.hydro, &s, th, dth, alpha, NULL, w, o, &hi);
        if (k == 0) {
            CHECK(st == HYDRO_ERR_CONTACT && hi.pair == 1 && hi.cilium2 == 1);
            CHECK_NEAR(hi.distance, 0.03, 1e-15);
            CHECK(o[0].D == 0.0 && isfinite(o[1].M_act));
        } else {
            CHECK(st == HYDRO_OK);
        }
        free(w);
    }
    sim_model_free(&m);
    /* a run: 0.03 apart (less than the diameter 0.04) they meet, 0.06 apart they pass */
    char msg[512];
    double T;
    sim_status st = swing(0.03, msg, sizeof msg, &T);
    fprintf(stderr, "two cilia swung together in planes 0.03 apart: status %d, \"%s\"\n", (int)st,
            msg);
    CHECK(st == SIM_ERR_SOLVER);
    CHECK(strstr(msg, "contact:") && strstr(msg, "cilium 0") && strstr(msg, "cilium 1") &&
          strstr(msg, "t = "));
    double tc = strstr(msg, "t = ") ? strtod(strstr(msg, "t = ") + 4, NULL) : -1.0;
    double dd = strstr(msg, "(axes ") ? strtod(strstr(msg, "(axes ") + 6, NULL) : -1.0;
    CHECK(tc > 0.5 * T && tc < 0.75 * T);
    CHECK(dd >= 0.03 && dd < 0.04);
    st = swing(0.06, msg, sizeof msg, &T);
    printf("two cilia swung together: in planes 0.03 apart they meet at t = %.4g (axes %.3g "
           "apart); 0.06 apart they pass (status %d)\n",
           tc, dd, (int)st);
    if (st != SIM_OK)
        fprintf(stderr, "0.06 apart: %s\n", msg);
    CHECK(st == SIM_OK);
}

/* The scene: cilia.z builds; overlap at rest by the 3-D distance; refusals name cilia.z. */
static const char *const across_scene =
    "{\"units\": \"dimensionless\", \"filament\": {\"links\": 4, \"radius\": 0.02},"
    " \"fluid\": {\"model\": \"stokeslets\", \"discretisation\": \"segments\"},"
    " \"actuation\": {\"centre\": 1.5707963, \"amplitude\": 0.5},"
    " \"cilia\": {\"x\": [0, 0, 0], \"z\": [0, 0.5, 1.0], \"phase_lag\": 0.5}}";

static void refused(const char *const *ov, size_t n, const char *path)
{
    ht_refused("z.json", across_scene, ov, n, path);
}

static void test_scene(void)
{
    char err[600];
    cJSON *t = scene_parse("z.json", across_scene, NULL, 0, err, sizeof err);
    if (!t)
        fprintf(stderr, "%s\n", err);
    CHECK(t != NULL);
    sim_model m;
    scene_info info;
    CHECK(t && scene_build(t, &m, &info) == 0);
    if (t) {
        CHECK(m.n_cilia == 3 && m.cilia[2].base[2] == 1.0 && m.cilia[1].base[0] == 0.0);
        CHECK(m.hydro.discretisation == HYDRO_SEGMENTS);
        sim_model_free(&m);
    }
    cJSON_Delete(t);
    /* bases on one line across the plane, closer than a diameter: overlap */
    const char *r1[] = { "cilia.z=[0, 0.03, 1.0]" };
    refused(r1, 1, "cilia: cilia 0 and 1 overlap at rest");
    const char *r2[] = { "cilia.z=[0, 1]" };
    refused(r2, 1, "cilia.z: has 2 entries for 3 cilia");
    const char *r3[] = { "fluid.model=rft", "fluid.discretisation=null", "filament.radius=null" };
    refused(r3, 3, "cilia.z");
    /* 0.05 apart (more than the diameter 0.04) across the plane: accepted */
    const char *a1[] = { "cilia.z=[0, 0.05, 1.0]" };
    t = scene_parse("z.json", across_scene, a1, 1, err, sizeof err);
    if (!t)
        fprintf(stderr, "%s\n", err);
    CHECK(t != NULL);
    cJSON_Delete(t);
}

int main(int argc, char **argv)
{
    static const struct {
        const char *name;
        void (*fn)(void);
    } tests[] = { { "scene", test_scene },   { "lone", test_lone },
                  { "across", test_across }, { "spd", test_spd },
                  { "gmres", test_gmres },   { "symmetry", test_symmetry },
                  { "power", test_power },   { "contact", test_contact } };
    for (size_t k = 0; k < sizeof tests / sizeof tests[0]; k++)
        if (argc < 2 || !strcmp(argv[1], tests[k].name))
            tests[k].fn();
    return test_summary();
}
