/* test_hydro_stress: extreme but legal Stokeslet settings keep the invariants at every sample
 * (finite state, D >= 0, the power balance to 1e-9): one cell per link, the regularisation from
 * 1e-3 of the radius (auto resolution capped) to the link length, aspect ratios 2 and 1e4, a
 * wall a hair below the region the filament sweeps. Short runs (a quarter to half a
 * period) keep it fast; the long runs are the benchmark's. */
#include "links/simtest.h"
#include "test.h"

#include <stdio.h>
#include <string.h>

typedef struct {
    double worst, minD;
    int bad, n;
} inv;

static void on_sample(void *ctx, sim_data *d, int period, int sample, double t)
{
    inv *o = ctx;
    (void)period;
    (void)sample;
    (void)t;
    double da[64], th, dth;
    fil_out out = { da, NULL, NULL, { 0, 0 }, 0, 0, 0, 1 };
    sim_solve_now(d, &out);
    sim_base(d, &th, &dth);
    const double *a = sim_alpha(d);
    for (size_t i = 0; i + 1 < sim_data_model(d)->fil.n_links; i++)
        if (!isfinite(a[i]))
            o->bad++;
    double sc = fabs(out.M_act * dth) + out.D + 1e-300;
    if (!isfinite(out.D) || !isfinite(out.M_act))
        o->bad++;
    o->worst = fmax(o->worst, fabs(out.M_act * dth - out.D - out.P_el) / sc);
    o->minD = fmin(o->minD, out.D);
    o->n++;
}

static void check_run(const char *name, sim_model *m, double periods)
{
    m->periods = periods;
    m->samples_per_period = 16;
    m->rtol = 1e-6;
    m->atol = 1e-8;
    inv o = { 0.0, 1e300, 0, 0 };
    sim_data *d = sim_data_new(m);
    CHECK(d != NULL);
    if (!d)
        return;
    sim_observer ob = { on_sample, NULL, &o };
    sim_run_info info;
    sim_status st = sim_run(d, &ob, &info);
    size_t M = hydro_fil_cells(&m->fil, &m->hydro, NULL, NULL);
    printf("%-34s cells %4zu: status %d, %d samples, max |balance| %.2g, min D %.3g%s%s\n", name, M,
           (int)st, o.n, o.worst, o.minD, st ? ": " : "", st ? sim_data_error(d) : "");
    CHECK(st == SIM_OK);
    CHECK(o.bad == 0);
    CHECK(o.worst <= 1e-9);
    CHECK(o.minD >= 0.0);
    sim_data_free(d);
}

static void rig(sim_model *m, double a, double eps)
{
    simtest_rig(m, FIL_LIMITS_EVENTS, 0.0);
    m->hydro.on = 1;
    m->hydro.eps = eps;
    m->hydro.mu = 1.4;
    m->hydro.contact = a;
}

int main(void)
{
    sim_model m;
    rig(&m, 0.002, 0.002);
    m.hydro.resolution = 1;
    check_run("rig, one cell per link", &m, 0.5);
    sim_model_free(&m);

    rig(&m, 0.002, 2e-6);
    size_t Mauto = hydro_fil_cells(&m.fil, &m.hydro, NULL, NULL);
    printf("eps = 1e-3 radius: auto resolution capped at %zu cells\n", Mauto);
    CHECK(Mauto <= HYDRO_FIL_AUTO_MAX && Mauto >= HYDRO_FIL_AUTO_MAX - 4);
    m.hydro.resolution = 8; /* the run at a size the suite affords */
    check_run("rig, eps = 1e-3 radius, 8 per link", &m, 0.25);
    sim_model_free(&m);

    rig(&m, 0.002, 0.016);
    check_run("rig, eps = link length", &m, 0.5);
    sim_model_free(&m);

    /* dimensionless, 4 links of 0.25: radius 0.125 (aspect ratio 2 per link), and 1e-4 */
    const double radii[2] = { 0.125, 1e-4 };
    for (int i = 0; i < 2; i++) {
        simtest_model(&m, 4, 1.0);
        m.fil.law.E = 2e-3;
        fil_model_prepare(&m.fil);
        m.hydro.on = 1;
        m.hydro.eps = radii[i];
        m.hydro.mu = 1.0;
        m.hydro.contact = radii[i];
        if (i)
            m.hydro.resolution = 10;
        check_run(i ? "aspect ratio 1e4 (10 cells per link)" : "aspect ratio 2", &m, 0.25);
        sim_model_free(&m);
    }

    /* a wall a hair below the swept region: the lowest point the joints reach over half a
     * period without a wall (centre 90 degrees, +-0.6 rad), less 1.5 radii (the contact
     * distance is one radius) */
    rig(&m, 0.002, 0.002);
    m.drive.centre = SIMTEST_PI / 2;
    m.drive.amplitude = 0.6;
    double ymin = 0.0;
    {
        sim_data *d = sim_data_new(&m);
        CHECK(sim_reset(d, 0.0, NULL) == SIM_OK);
        for (int k = 1; k <= 32; k++) {
            double tk = k * 0.5 * m.drive.period / 32, x[5], y[5], th, dth;
            sim_step1(d, tk, NULL);
            CHECK(sim_step2(d, tk) == SIM_OK);
            sim_base(d, &th, &dth);
            fil_positions(&m.fil, th, sim_alpha(d), x, y);
            for (int j = 0; j < 5; j++)
                ymin = fmin(ymin, y[j]);
        }
        sim_data_free(d);
    }
    const double p[3] = { 0.0, ymin - 0.003, 0.0 }, n[3] = { 0.0, 1.0, 0.0 };
    hydro_wall_plane(&m.hydro.wall, p, n);
    printf("swept region's lowest point %.4g m: wall at %.4g m\n", ymin, ymin - 0.003);
    check_run("rig, wall a hair below the sweep", &m, 0.5);
    sim_model_free(&m);
    return test_summary();
}
