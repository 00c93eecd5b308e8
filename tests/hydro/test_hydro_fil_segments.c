/* test_hydro_fil_segments: the N-link filament with regularised Stokeslet segments
 * (fluid.discretisation segments: a linear force density on nodes, hydro_segment.h).
 * Checks: the resistance is symmetric positive definite (LAPACK's eigenvalues) with and without
 * a wall; it agrees with the cells' model (one cell per eps) to a fraction of a percent at half
 * the unknowns (the default rule, docs/hydro.md section 3); D >= 0 and the power balance
 * M_act dtheta0 = D + sum m_i dalpha_i to 1e-9 at every sample over a period (a tanh-secant
 * filament beside a wall; the rig with its locking hinges as events); the pin force against the
 * cells'. */
#include "hydro_segment.h"
#include "hydrotest.h"
#include "links/simtest.h"
#include "test.h"

#include <lapacke.h>
#include <stdio.h>
#include <string.h>

/* Stokeslets (ht_stokes) with the discretisation disc */
static void set_stokes(sim_model *m, double a, double mu, int disc)
{
    ht_stokes(m, a, mu);
    m->hydro.discretisation = disc;
}

static void test_spd_and_cells(void)
{
    sim_model m;
    simtest_model(&m, 6, 1.0);
    const double p[3] = { 0.0, -0.05, 0.0 }, nrm[3] = { 0.0, 1.0, 0.0 };
    unsigned seed = 3;
    double worst_sym = 0.0, min_ev = 1e300, worst_cells = 0.0;
    for (int wall = 0; wall < 2; wall++) {
        for (int k = 0; k < 6; k++) {
            double alpha[5], R[2][36], ev[6];
            for (int i = 0; i < 5; i++) {
                seed = seed * 1664525u + 1013904223u;
                alpha[i] = 0.6 * ((double)(seed >> 8) / 8388608.0 - 1.0);
            }
            for (int disc = 0; disc < 2; disc++) {
                set_stokes(&m, 0.01, 1.0, disc ? HYDRO_SEGMENTS : HYDRO_CELLS);
                m.hydro.wall.on = 0;
                if (wall)
                    hydro_wall_plane(&m.hydro.wall, p, nrm);
                double *work = malloc(hydro_fil_work_size(&m.fil, &m.hydro) * sizeof(double));
                hydro_fil_info hi;
                CHECK(work && hydro_fil_resistance(&m.fil, &m.hydro, 1.2, alpha, work, R[disc],
                                                   &hi) == HYDRO_OK);
                free(work);
            }
            for (int i = 0; i < 6; i++)
                for (int j = 0; j < 6; j++) {
                    worst_sym =
                        fmax(worst_sym, fabs(R[1][i + 6 * j] - R[1][j + 6 * i]) / fabs(R[1][0]));
                    worst_cells = fmax(worst_cells, fabs(R[1][i + 6 * j] - R[0][i + 6 * j]) /
                                                        sqrt(R[0][i * 7] * R[0][j * 7]));
                }
            CHECK(LAPACKE_dsyev(LAPACK_COL_MAJOR, 'N', 'L', 6, R[1], 6, ev) == 0);
            min_ev = fmin(min_ev, ev[0] / ev[5]);
        }
    }
    size_t cells[6], M = hydro_fil_cells(&m.fil, &m.hydro, cells, NULL);
    printf("segments (%zu, %zu nodes): resistance max asymmetry %.2g, min eigenvalue / max %.3g; "
           "against cells (one per eps) max |R_ij diff| / sqrt(R_ii R_jj) %.2e\n",
           M, M + 1, worst_sym, min_ev, worst_cells);
    CHECK(worst_sym <= 1e-13);
    CHECK(min_ev > 0.0);
    CHECK(worst_cells < 0.01);
    sim_model_free(&m);
}

typedef struct {
    double worst_bal, min_D, worst_pin;
    int samples, bad;
} obs_ctx;

static void on_sample(void *ctx, sim_data *d, int period, int sample, double t)
{
    obs_ctx *o = ctx;
    (void)t;
    (void)period;
    (void)sample;
    double da[64], mom[64], th, dth;
    fil_out out = { da, mom, NULL, { 0, 0 }, 0, 0, 0, 1 };
    sim_solve_now(d, &out);
    sim_base(d, &th, &dth);
    double bal = out.M_act * dth - out.D - out.P_el;
    double sc = fabs(out.M_act * dth) + out.D + 1e-300;
    if (!isfinite(bal) || !isfinite(out.D) || !isfinite(out.F_pin[0]) || !isfinite(out.F_pin[1]))
        o->bad++;
    o->worst_bal = fmax(o->worst_bal, fabs(bal) / sc);
    o->min_D = fmin(o->min_D, out.D / sc);
    o->samples++;
}

static int run_one(sim_model *m, obs_ctx *o)
{
    memset(o, 0, sizeof *o);
    o->min_D = 1e300;
    sim_data *d = sim_data_new(m);
    sim_observer ob = { on_sample, NULL, o };
    sim_run_info info;
    sim_status st = sim_run(d, &ob, &info);
    if (st != SIM_OK)
        fprintf(stderr, "run failed: %s\n", sim_data_error(d));
    sim_data_free(d);
    return st;
}

static void test_power_balance(void)
{
    /* tanh-secant filament, base 0.05 above a wall below it, beating upwards */
    sim_model m;
    simtest_model(&m, 6, 1.0);
    m.fil.law.kind = FIL_LAW_TANH_SECANT;
    m.fil.law.E_L = 1e-2;
    m.fil.law.E_R = 2e-3;
    fil_model_prepare(&m.fil);
    m.drive.centre = SIMTEST_PI / 2;
    m.periods = 1;
    m.samples_per_period = 32;
    set_stokes(&m, 0.03, 1.0, HYDRO_SEGMENTS);
    const double p[3] = { 0.0, -0.05, 0.0 }, nrm[3] = { 0.0, 1.0, 0.0 };
    hydro_wall_plane(&m.hydro.wall, p, nrm);
    obs_ctx o;
    CHECK(run_one(&m, &o) == SIM_OK);
    printf("segments, secant beside a wall: %d samples, max |balance| %.2g, min D %.3g\n",
           o.samples, o.worst_bal, o.min_D);
    CHECK(o.bad == 0);
    CHECK(o.worst_bal <= 1e-9);
    CHECK(o.min_D >= 0.0);
    sim_model_free(&m);

    /* the rig: SI, free hinges locking at their stops (events) */
    simtest_rig(&m, FIL_LIMITS_EVENTS, 0.0);
    m.periods = 1;
    m.samples_per_period = 32;
    set_stokes(&m, 0.002, 1.4, HYDRO_SEGMENTS);
    CHECK(run_one(&m, &o) == SIM_OK);
    printf("segments, rig with events: %d samples, max |balance| %.2g, min D %.3g\n", o.samples,
           o.worst_bal, o.min_D);
    CHECK(o.bad == 0);
    CHECK(o.worst_bal <= 1e-9);
    CHECK(o.min_D >= 0.0);
    sim_model_free(&m);
}

/* The pin force (the density's total force, sum_j f_j int phi_j ds) against the cells' one at
 * the same state: the same model to a fraction of a percent. */
static void test_pin_force(void)
{
    sim_model m;
    simtest_model(&m, 4, 1.0);
    double alpha[3] = { -0.3, 0.2, -0.4 }, F[2][2];
    for (int disc = 0; disc < 2; disc++) {
        set_stokes(&m, 0.02, 1.0, disc ? HYDRO_SEGMENTS : HYDRO_CELLS);
        double *work = malloc(hydro_fil_work_size(&m.fil, &m.hydro) * sizeof(double)), da[3];
        fil_out o = { da, NULL, NULL, { 0, 0 }, 0, 0, 0, 1 };
        hydro_fil_info hi;
        CHECK(work &&
              hydro_fil_solve(&m.fil, &m.hydro, 0.7, 1.0, alpha, NULL, work, &o, &hi) == HYDRO_OK);
        F[disc][0] = o.F_pin[0];
        F[disc][1] = o.F_pin[1];
        free(work);
    }
    double d = hypot(F[1][0] - F[0][0], F[1][1] - F[0][1]) / hypot(F[0][0], F[0][1]);
    printf("pin force: segments (%.5f, %.5f), cells (%.5f, %.5f): relative difference %.2e\n",
           F[1][0], F[1][1], F[0][0], F[0][1], d);
    CHECK(d < 0.01);
    sim_model_free(&m);
}

/* Extreme but legal settings: one segment per link, eps the link's length, eps 1e-3 of the radius
 * (resolution 8 per link), 64 segments per link (Cholesky of an ill-conditioned G, or the
 * pseudo-inverse), a link of aspect ratio 1e4: R finite, symmetric, positive definite, D >= 0
 * and the power balance at a bent state. */
static void test_extremes(void)
{
    struct {
        double eps;
        int res;
        const char *what;
    } cs[] = { { 0.01, 1, "one segment per link" },
               { 0.25, 0, "eps = the link length" },
               { 1e-5, 8, "eps = 1e-3 radius, 8 per link" },
               { 0.01, 64, "64 segments per link" },
               { 1e-4, 0, "aspect ratio 2500 per link (auto, 1000 capped)" } };
    for (size_t c = 0; c < sizeof cs / sizeof cs[0]; c++) {
        sim_model m;
        simtest_model(&m, 4, 1.0);
        set_stokes(&m, cs[c].eps, 1.0, HYDRO_SEGMENTS);
        m.hydro.resolution = cs[c].res;
        double *work = malloc(hydro_fil_work_size(&m.fil, &m.hydro) * sizeof(double));
        double alpha[3] = { -0.4, 0.3, -0.5 }, R[16], ev[4], da[3], mom[3];
        hydro_fil_info hi;
        CHECK(work && hydro_fil_resistance(&m.fil, &m.hydro, 0.6, alpha, work, R, &hi) == HYDRO_OK);
        fil_out o = { da, mom, NULL, { 0, 0 }, 0, 0, 0, 1 };
        CHECK(hydro_fil_solve(&m.fil, &m.hydro, 0.6, 0.8, alpha, NULL, work, &o, &hi) == HYDRO_OK);
        double asym = 0.0;
        int finite = 1;
        for (int i = 0; i < 16; i++) {
            finite &= isfinite(R[i]);
            asym = fmax(asym, fabs(R[i] - R[(i % 4) * 4 + i / 4]) / fabs(R[0]));
        }
        CHECK(LAPACKE_dsyev(LAPACK_COL_MAJOR, 'N', 'L', 4, R, 4, ev) == 0);
        double bal = fabs(o.M_act * 0.8 - o.D - o.P_el) / (fabs(o.M_act * 0.8) + o.D);
        printf("extreme (%s, %zu segments): eigenvalues of R %.3g .. %.3g, asymmetry %.1g, "
               "D %.4g, balance %.1e\n",
               cs[c].what, hydro_fil_cells(&m.fil, &m.hydro, NULL, NULL), ev[0], ev[3], asym, o.D,
               bal);
        CHECK(finite && asym <= 1e-13 && ev[0] > 0.0);
        CHECK(o.D >= 0.0 && isfinite(o.D) && bal <= 1e-9);
        free(work);
        sim_model_free(&m);
    }
}

int main(void)
{
    test_spd_and_cells();
    test_pin_force();
    test_extremes();
    test_power_balance();
    return test_summary();
}
