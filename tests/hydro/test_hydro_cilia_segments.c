/* test_hydro_cilia_segments: several cilia with regularised Stokeslet segments
 * (fluid.discretisation segments in the coupled path, hydro_cilia.h). Checks, each against an
 * independent truth:
 * - one filament at the origin through the coupled path is the single filament's segments
 *   (hydro_fil_solve), bit for bit, at random states with and without a wall, locked joints;
 *   and a whole run through the simulator (one cilium against the one-filament model);
 * - GMRES (block preconditioner over each filament's nodes) against the direct factorisation;
 * - two cilia far apart behave like two lone cilia, the interaction decaying like a Stokeslet's
 *   (log-log slope -1 in free space) and like the far field of a wall-parallel Stokeslet at
 *   fixed heights above a wall (Blake 1971: d^-3), the same laws as the cells';
 * - segments and cells agree on the interaction itself (a second discretisation);
 * - the power balance per filament and total D >= 0 at every sample of a run of three cilia
 *   (free space), and at random states of three cilia by a wall with locked joints. */
#include "hydro_cilia.h"
#include "ciliatest.h"
#include "hydrotest.h"
#include "links/simtest.h"
#include "test.h"

#include <stdio.h>
#include <string.h>

/* Stokeslets (ht_stokes) with segments */
static void set_stokes(sim_model *m, double a, double mu)
{
    ht_stokes(m, a, mu);
    m->hydro.discretisation = HYDRO_SEGMENTS;
}

static unsigned seed = 11;
static double rnd(void)
{
    seed = seed * 1664525u + 1013904223u;
    return (double)(seed >> 8) / 8388608.0 - 1.0;
}

static int same(const double *a, const double *b, size_t n)
{
    return memcmp(a, b, n * sizeof(double)) == 0;
}

/* K = 1 at the origin: the coupled path (direct) is hydro_fil_solve's segments, bit for bit. */
static void test_identical(void)
{
    sim_model m;
    simtest_rig(&m, FIL_LIMITS_EVENTS, 0.0);
    set_stokes(&m, 0.002, 1.4);
    int ok = 1, n = 0, contacts = 0;
    double cell_sum = 0.0, fil_sum = 0.0, fil_cells = 0.0;
    for (int wall = 0; wall < 2; wall++) {
        if (wall) {
            const double p[3] = { 0.0, -0.004, 0.0 }, nrm[3] = { 0.3, 1.0, 0.0 };
            hydro_wall_plane(&m.hydro.wall, p, nrm);
        }
        double *w1 = malloc(hydro_fil_work_size(&m.fil, &m.hydro) * sizeof(double));
        double *w2 = malloc(hydro_cilia_work_size(&m.fil, &m.hydro, 1) * sizeof(double));
        for (int k = 0; k < 5; k++) {
            double alpha[3], th = 1.2 + 0.3 * rnd(), dth = rnd();
            unsigned char mode[3];
            for (int i = 0; i < 3; i++) {
                alpha[i] = -0.7 + 0.6 * rnd();
                mode[i] = (k % 2 == 1 && i == 1) ? FIL_LOCK_MIN : FIL_FREE;
            }
            double a1[9], a2[9];
            fil_out o1 = { a1, a1 + 3, a1 + 6, { 0, 0 }, 0, 0, 0, 1 };
            fil_out o2 = { a2, a2 + 3, a2 + 6, { 0, 0 }, 0, 0, 0, 1 };
            hydro_fil_info i1;
            hydro_cilia_info i2;
            double base[2] = { 0.0, 0.0 };
            hydro_cilia_set s = { 1, base, HYDRO_CILIA_DIRECT, 0.0, NULL, 0 };
            hydro_status st1 =
                hydro_fil_solve(&m.fil, &m.hydro, th, dth, alpha, mode, w1, &o1, &i1);
            hydro_status st2 =
                hydro_cilia_solve(&m.fil, &m.hydro, &s, &th, &dth, alpha, mode, w2, &o2, &i2);
            /* a random state may cross the wall: then both report the same contact */
            CHECK(st1 == st2 && (st1 == HYDRO_OK || st1 == HYDRO_ERR_CONTACT));
            if (st1 == HYDRO_ERR_CONTACT) {
                CHECK(i2.pair == 0 && i2.link == i1.link && same(&i1.height, &i2.distance, 1));
                contacts++;
                continue;
            }
            /* the segments handed out as cells: their total forces sum to F_pin */
            {
                size_t M = hydro_fil_cells(&m.fil, &m.hydro, NULL, NULL);
                double *F = malloc(2 * M * sizeof(double)), sx = 0.0, sy = 0.0;
                CHECK(hydro_cilia_cell_forces(&m.fil, &m.hydro, &s, w2, NULL, NULL, F, NULL) == M);
                for (size_t q = 0; q < M; q++) {
                    sx += F[2 * q];
                    sy += F[2 * q + 1];
                }
                cell_sum = fmax(cell_sum, hypot(sx - o2.F_pin[0], sy - o2.F_pin[1]) /
                                              hypot(o2.F_pin[0], o2.F_pin[1]));
                /* the single filament's own hand-out: the same totals */
                double *c1 = malloc(4 * M * sizeof(double)), *F1 = malloc(2 * M * sizeof(double));
                hydro_fil_cell_forces(&m.fil, &m.hydro, w1, c1, c1 + 2 * M, F1);
                double fx = 0.0, fy = 0.0;
                for (size_t q = 0; q < M; q++) {
                    fx += F1[2 * q];
                    fy += F1[2 * q + 1];
                    fil_cells =
                        fmax(fil_cells, hypot(F1[2 * q] - F[2 * q], F1[2 * q + 1] - F[2 * q + 1]) /
                                            hypot(o1.F_pin[0], o1.F_pin[1]));
                }
                fil_sum = fmax(fil_sum, hypot(fx - o1.F_pin[0], fy - o1.F_pin[1]) /
                                            hypot(o1.F_pin[0], o1.F_pin[1]));
                free(c1);
                free(F1);
                free(F);
            }
            ok &= same(a1, a2, 9) && same(o1.F_pin, o2.F_pin, 2) && same(&o1.M_act, &o2.M_act, 1) &&
                  same(&o1.D, &o2.D, 1) && same(&o1.P_el, &o2.P_el, 1);
            n++;
        }
        free(w1);
        free(w2);
    }
    printf("segments, one filament, coupled path vs single: %d states, identical %s (and %d "
           "states at a contact, reported alike)\n",
           n, ok ? "yes" : "no", contacts);
    CHECK(ok);
    CHECK(n >= 6);
    printf("segments handed out as cells: their forces sum to F_pin to %.2g (relative)\n",
           cell_sum);
    CHECK(cell_sum < 1e-13);
    printf("the single filament's segments handed out as cells: sum to F_pin to %.2g, each equal "
           "to the coupled path's to %.2g (relative to |F_pin|)\n",
           fil_sum, fil_cells);
    CHECK(fil_sum < 1e-13);
    CHECK(fil_cells < 1e-13);

    /* a run with events (half a period): one cilium against the one-filament model */
    m.hydro.wall.on = 0;
    double rec[2][3 * 9 + 3];
    memset(rec, 0, sizeof rec);
    for (int u = 0; u < 2; u++) {
        sim_cilium c = { { 0.0, 0.0, 0.0 }, 0.0, 0.0, NAN, NAN };
        CHECK(sim_model_set_cilia(&m, &c, u ? 1 : 0) == 0);
        sim_data *d = sim_data_new(&m);
        sim_reset(d, 0.0, NULL);
        for (int s = 1; s <= 8; s++) {
            double tn = s * m.drive.period / 16;
            sim_step1(d, tn, NULL);
            CHECK(sim_step2(d, tn) == SIM_OK);
            double da[3];
            fil_out o = { da, NULL, NULL, { 0, 0 }, 0, 0, 0, 1 };
            sim_solve_now(d, &o);
            rec[u][3 * s] = o.F_pin[0];
            rec[u][3 * s + 1] = o.F_pin[1];
            rec[u][3 * s + 2] = o.M_act;
        }
        memcpy(rec[u] + 3 * 9, sim_alpha(d), 3 * sizeof(double));
        sim_data_free(d);
    }
    CHECK(sim_model_set_cilia(&m, NULL, 0) == 0);
    int run_same = memcmp(rec[0], rec[1], sizeof rec[0]) == 0;
    printf("segments, half a rig period with events through cilia: identical %s\n",
           run_same ? "yes" : "no");
    CHECK(run_same);
    sim_model_free(&m);
}

/* Three cilia by a wall: GMRES with the block preconditioner against the direct solve. */
static void test_gmres(void)
{
    sim_model m;
    simtest_model(&m, 5, 1.0);
    m.fil.limits = FIL_LIMITS_EVENTS;
    m.fil.alpha_min = -1.0;
    m.fil.alpha_max = 1.0;
    fil_model_prepare(&m.fil);
    set_stokes(&m, 0.02, 1.0);
    m.hydro.resolution = 2;
    const double p[3] = { 0.0, -0.03, 0.0 }, nrm[3] = { 0.0, 1.0, 0.0 };
    hydro_wall_plane(&m.hydro.wall, p, nrm);
    enum { K = 3, NJ = 4 };
    double base[2 * K] = { 0.0, 0.0, 0.5, 0.0, 1.0, 0.0 };
    double *w = malloc(hydro_cilia_work_size(&m.fil, &m.hydro, K) * sizeof(double));
    double worst = 0.0;
    int iters = 0;
    for (int k = 0; k < 2; k++) {
        double th[K], dth[K], alpha[K * NJ];
        unsigned char mode[K * NJ];
        for (int c = 0; c < K; c++) {
            th[c] = 1.57 + 0.2 * rnd();
            dth[c] = rnd();
        }
        for (int i = 0; i < K * NJ; i++) {
            alpha[i] = 0.05 * rnd();
            mode[i] = (k % 2 && i % 5 == 2) ? FIL_LOCK_MAX : FIL_FREE;
        }
        double r[2][K][2 * NJ + 4];
        for (int meth = 0; meth < 2; meth++) {
            fil_out o[K];
            for (int c = 0; c < K; c++) {
                fil_out oc = { r[meth][c], r[meth][c] + NJ, NULL, { 0, 0 }, 0, 0, 0, 1 };
                o[c] = oc;
            }
            hydro_cilia_set s = { K,     base, meth ? HYDRO_CILIA_GMRES : HYDRO_CILIA_DIRECT,
                                  1e-12, NULL, 0 };
            hydro_cilia_info hi;
            CHECK(hydro_cilia_solve(&m.fil, &m.hydro, &s, th, dth, alpha, mode, w, o, &hi) ==
                  HYDRO_OK);
            if (meth)
                iters = hi.iterations > iters ? hi.iterations : iters;
            for (int c = 0; c < K; c++) {
                r[meth][c][2 * NJ] = o[c].F_pin[0];
                r[meth][c][2 * NJ + 1] = o[c].F_pin[1];
                r[meth][c][2 * NJ + 2] = o[c].M_act;
                r[meth][c][2 * NJ + 3] = o[c].D;
            }
        }
        for (int q = 0; q < 2 * NJ + 4; q++) {
            double sc = 0.0, df = 0.0;
            for (int c = 0; c < K; c++) {
                sc = fmax(sc, fabs(r[0][c][q]));
                df = fmax(df, fabs(r[1][c][q] - r[0][c][q]));
            }
            if (sc > 1e-12)
                worst = fmax(worst, df / sc);
        }
    }
    printf("segments, GMRES vs direct, 3 cilia by a wall: max relative difference %.2g, at most "
           "%d iterations\n",
           worst, iters);
    CHECK(worst < 1e-8);
    free(w);
    sim_model_free(&m);
}

/* Filament 0's outputs (rates, F_pin, M_act) at a fixed pose with a second filament d away,
 * relative difference from filament 0 alone (as test_hydro_cilia's cells). */
static void test_far_field(void)
{
    sim_model m;
    simtest_model(&m, 6, 1.0);
    set_stokes(&m, 0.02, 1.0);
    m.hydro.resolution = 2;
    static const double ds[] = { 2, 8, 32, 64 };
    double e[4], ew[4], ec;
    for (int i = 0; i < 4; i++)
        e[i] = ciliatest_interaction(&m, ds[i]);
    /* the cells at the same resolution: the interaction at d = 2 (the segments' own check) */
    m.hydro.discretisation = HYDRO_CELLS;
    m.hydro.resolution = 4;
    ec = ciliatest_interaction(&m, 2.0);
    m.hydro.discretisation = HYDRO_SEGMENTS;
    m.hydro.resolution = 2;
    const double p[3] = { 0.0, -0.02, 0.0 }, nrm[3] = { 0.0, 1.0, 0.0 };
    hydro_wall_plane(&m.hydro.wall, p, nrm);
    for (int i = 0; i < 4; i++)
        ew[i] = ciliatest_interaction(&m, ds[i]);
    printf("segments, interaction of two cilia d apart (relative change of cilium 0's rates and "
           "forces):\n");
    for (int i = 0; i < 4; i++)
        printf("  d = %4g L: free %.3e  wall %.3e\n", ds[i], e[i], ew[i]);
    double sf = ciliatest_slope(ds[2], e[2], ds[3], e[3]),
           sw = ciliatest_slope(ds[2], ew[2], ds[3], ew[3]);
    printf("slopes (d = 32..64): free %.3f (Stokeslet: -1), wall %.3f (Blake: -3); cells at "
           "d = 2: %.3e (segments/cells %.3f)\n",
           sf, sw, ec, e[0] / ec);
    for (int i = 1; i < 4; i++) {
        CHECK(e[i] < e[i - 1]);
        CHECK(ew[i] < ew[i - 1]);
    }
    CHECK(fabs(sf + 1.0) < 0.05);
    CHECK(fabs(sw + 3.0) < 0.1);
    CHECK(fabs(e[0] / ec - 1.0) < 0.05);
    sim_model_free(&m);
}

static void test_power(void)
{
    sim_model m;
    ciliatest_hinged_model(&m, 4, 24);
    m.hydro.discretisation = HYDRO_SEGMENTS;
    m.hydro.resolution = 2;
    /* free space: the wall's segment images (integrated by panels) cost ten times more per solve;
     * the balance by the wall at fixed states below */
    sim_cilium c[3] = { { { 0.0, 0.0, 0.0 }, 0.0, 0.0, NAN, NAN },
                        { { 0.6, 0.0, 0.0 }, 0.0, 0.5, NAN, NAN },
                        { { 1.2, 0.0, 0.0 }, 0.0, 1.0, NAN, NAN } };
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
    printf("segments, three cilia (events, phase lag 0.5 rad): %d samples, %ld events, max "
           "|balance| per filament %.2g, min total D / sum |D_c| %.3g\n",
           b.samples, ss.events, b.worst_bal, b.min_Dtot);
    CHECK(b.bad == 0);
    CHECK(b.samples > 0);
    CHECK(b.worst_bal <= 1e-9);
    CHECK(b.min_Dtot >= 0.0);
    sim_data_free(d);
    /* by a wall, at random states with locked joints: the balance of each filament, D >= 0 */
    const double p[3] = { 0.0, -0.05, 0.0 }, nrm[3] = { 0.0, 1.0, 0.0 };
    hydro_wall_plane(&m.hydro.wall, p, nrm);
    enum { K = 3, NJ = 3 };
    double base[2 * K] = { 0.0, 0.0, 0.6, 0.0, 1.2, 0.0 }, worst = 0.0, minD = 1e300;
    double *w = malloc(hydro_cilia_work_size(&m.fil, &m.hydro, K) * sizeof(double));
    seed = 21; /* the same states whichever tests ran before */
    for (int k = 0; k < 3; k++) {
        double th[K], dth[K], alpha[K * NJ], da[K][NJ], mo[K][NJ];
        unsigned char mode[K * NJ];
        fil_out o[K];
        for (int cc = 0; cc < K; cc++) {
            th[cc] = 1.57 + 0.2 * rnd();
            dth[cc] = rnd();
            fil_out oc = { da[cc], mo[cc], NULL, { 0, 0 }, 0, 0, 0, 1 };
            o[cc] = oc;
        }
        for (int i = 0; i < K * NJ; i++) {
            alpha[i] = 0.2 * rnd();
            mode[i] = i % 4 == 2 ? FIL_LOCK_MAX : FIL_FREE;
        }
        hydro_cilia_set s = { K, base, HYDRO_CILIA_DIRECT, 0.0, NULL, 0 };
        hydro_cilia_info hi;
        CHECK(hydro_cilia_solve(&m.fil, &m.hydro, &s, th, dth, alpha, mode, w, o, &hi) == HYDRO_OK);
        double Dt = 0.0, sc = 0.0;
        for (int cc = 0; cc < K; cc++) {
            double bal = o[cc].M_act * dth[cc] - o[cc].D - o[cc].P_el;
            worst = fmax(worst, fabs(bal) / (fabs(o[cc].M_act * dth[cc]) + fabs(o[cc].D)));
            Dt += o[cc].D;
            sc += fabs(o[cc].D);
        }
        minD = fmin(minD, Dt / sc);
    }
    free(w);
    printf("segments, three cilia by a wall at random states (locked joints): max |balance| per "
           "filament %.2g, min total D / sum |D_c| %.3g\n",
           worst, minD);
    CHECK(worst <= 1e-9);
    CHECK(minD >= 0.0);
    sim_model_free(&m);
}

int main(int argc, char **argv)
{
    static const struct {
        const char *name;
        void (*fn)(void);
    } tests[] = { { "identical", test_identical },
                  { "gmres", test_gmres },
                  { "far", test_far_field },
                  { "power", test_power } };
    for (size_t k = 0; k < sizeof tests / sizeof tests[0]; k++)
        if (argc < 2 || !strcmp(argv[1], tests[k].name))
            tests[k].fn();
    return test_summary();
}
