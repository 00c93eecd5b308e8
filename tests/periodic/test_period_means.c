/* test_period_means: period averages as integrals (sim_period_means_compute).
 * - The rig (three locking hinges, events): the quadrature converges (25 and 200 intervals
 *   agree to 1e-9), the sampled periodic-trapezoid means of the same period converge to it at
 *   first order (the samples straddle the lock and unlock jumps: 4000 samples are about ten
 *   times closer than 400), and the power balance holds between two independent integrands:
 *   the input power M_act dtheta0 equals the dissipation D (free hinges store no energy).
 * - A tanh law on its periodic orbit (Newton): the integrand is smooth and periodic, so a fine
 *   sampled trapezoid (4000 samples) is spectrally accurate; the refined quadrature must agree
 *   with it to 1e-8, and the mean elastic power must vanish (the stored energy returns). */
#include "periodic.h"
#include "test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PI 3.14159265358979323846

static void rig(sim_model *m)
{
    static const double h[4] = { 0.012, 0.016, 0.016, 0.016 };
    sim_model_init(m, 4);
    for (size_t k = 0; k < 4; k++) {
        double lg = log(2.0 * h[k] / 0.002);
        m->h[k] = h[k];
        m->c_n[k] = 4.0 * PI * 1.4 / (lg + 0.5);
        m->c_t[k] = 2.0 * PI * 1.4 / (lg - 0.5);
    }
    m->fil.law.kind = FIL_LAW_UNIFORM;
    m->fil.law.E = 0.0;
    m->fil.limits = FIL_LIMITS_EVENTS;
    m->fil.alpha_min = -PI / 2;
    m->fil.alpha_max = 0.0;
    m->drive.period = 10.0;
    m->drive.amplitude = PI / 2;
    m->rtol = 1e-10;
    m->atol = 1e-12;
    fil_model_prepare(&m->fil);
}

/* Sampled means over [t0, t0 + T] with spp samples (periodic trapezoid): |F|, F_x, F_y. */
static void sampled(const sim_model *m, double t0, const double *alpha0, int spp, double *f)
{
    sim_data *d = sim_data_new(m);
    CHECK(d && sim_reset(d, t0, alpha0) == SIM_OK);
    f[0] = f[1] = f[2] = 0.0;
    for (int s = 0; s < spp; s++) {
        double t = t0 + m->drive.period * s / spp;
        if (s > 0) {
            sim_step1(d, t, NULL);
            CHECK(sim_step2(d, t) == SIM_OK);
        }
        fil_out out = { NULL, NULL, NULL, { 0, 0 }, 0, 0, 0, 0 };
        sim_solve_now(d, &out);
        f[0] += hypot(out.F_pin[0], out.F_pin[1]) / spp;
        f[1] += out.F_pin[0] / spp;
        f[2] += out.F_pin[1] / spp;
    }
    sim_data_free(d);
}

static void test_rig(void)
{
    sim_model m;
    rig(&m);
    /* the state after one period from straight */
    sim_data *d = sim_data_new(&m);
    CHECK(d && sim_reset(d, 0.0, NULL) == SIM_OK);
    double T = m.drive.period, a0[3];
    sim_step1(d, T, NULL);
    CHECK(sim_step2(d, T) == SIM_OK);
    memcpy(a0, sim_alpha(d), sizeof a0);
    sim_data_free(d);

    sim_period_means q25, q200;
    char err[256];
    CHECK(sim_period_means_compute(&m, T, a0, 25, 0.0, &q25, err, sizeof err) == 0);
    CHECK(sim_period_means_compute(&m, T, a0, 200, 0.0, &q200, err, sizeof err) == 0);
    printf("rig: %ld events in the period, %d pieces; Fbar %.10e N (25 intervals) %.10e (200); "
           "mean F (%.6e, %.6e) N\n",
           q25.events, q25.pieces, q25.pin_force_mean, q200.pin_force_mean, q200.pump_force[0],
           q200.pump_force[1]);
    CHECK(q25.events >= 6);
    double fs = q200.pin_force_mean;
    CHECK(fabs(q25.pin_force_mean - q200.pin_force_mean) < 1e-8 * fs);
    CHECK(fabs(q25.pump_force[0] - q200.pump_force[0]) < 1e-8 * fs);
    CHECK(fabs(q25.pump_force[1] - q200.pump_force[1]) < 1e-8 * fs);
    /* power balance: input power = dissipation (E = 0: no stored energy) */
    printf("rig: mean input power %.10e W, dissipation %.10e W, elastic %.2e W\n", q200.power_mean,
           q200.dissipation_mean, q200.elastic_mean);
    CHECK(fabs(q200.power_mean - q200.dissipation_mean) < 1e-8 * q200.dissipation_mean);

    /* sampled sums converge to the quadrature at first order */
    double f400[3], f4000[3];
    sampled(&m, T, a0, 400, f400);
    sampled(&m, T, a0, 4000, f4000);
    double e400 = fabs(f400[1] - q200.pump_force[0]), e4000 = fabs(f4000[1] - q200.pump_force[0]);
    printf("rig: mean F_x sampled at 400 %.6e (off %.2f %% of Fbar), at 4000 %.6e (off %.3f %%); "
           "|F| off %.3f %%, %.4f %%\n",
           f400[1], 100 * e400 / fs, f4000[1], 100 * e4000 / fs, 100 * fabs(f400[0] - fs) / fs,
           100 * fabs(f4000[0] - fs) / fs);
    CHECK(e4000 < 0.3 * e400);
    CHECK(e4000 < 2e-3 * fs);
    sim_model_free(&m);
}

static void test_smooth_orbit(void)
{
    sim_model m;
    sim_model_init(&m, 10);
    for (size_t k = 0; k < 10; k++) {
        m.h[k] = 0.1;
        m.c_n[k] = 1.0;
        m.c_t[k] = 0.5;
    }
    m.fil.law.kind = FIL_LAW_TANH_SECANT;
    m.fil.law.E_R = 1e-3;
    m.fil.law.E_L = 1e-2;
    m.fil.law.eps = 0.1;
    m.rtol = 1e-11;
    m.atol = 1e-13;
    fil_model_prepare(&m.fil);
    periodic_opts o;
    periodic_opts_default(&o);
    o.floquet = 0;
    periodic_result r;
    CHECK(periodic_links(&m, &o, NULL, &r) == PERIODIC_OK);
    sim_period_means q;
    char err[256];
    CHECK(sim_period_means_compute(&m, 0.0, r.orbit, 50, 1e-8, &q, err, sizeof err) == 0);
    double f[3];
    sampled(&m, 0.0, r.orbit, 4000, f);
    printf("tanh orbit: Fbar quadrature %.12f (%d intervals, refinement difference %.1e), "
           "sampled (4000) %.12f; mean F (%.9e, %.9e) vs (%.9e, %.9e)\n",
           q.pin_force_mean, q.intervals, q.refine_diff, f[0], q.pump_force[0], q.pump_force[1],
           f[1], f[2]);
    CHECK(fabs(q.pin_force_mean - f[0]) < 1e-8 * q.pin_force_mean);
    CHECK(fabs(q.pump_force[0] - f[1]) < 1e-8 * q.pin_force_mean);
    CHECK(fabs(q.pump_force[1] - f[2]) < 1e-8 * q.pin_force_mean);
    /* on the orbit the stored energy returns: the mean elastic power vanishes */
    CHECK(fabs(q.elastic_mean) < 1e-8 * q.dissipation_mean);
    CHECK(fabs(q.power_mean - q.dissipation_mean) < 1e-8 * q.dissipation_mean);
    periodic_result_free(&r);
    sim_model_free(&m);
}

int main(void)
{
    test_rig();
    test_smooth_orbit();
    return test_summary();
}
