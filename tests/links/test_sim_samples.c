/* test_sim_samples.c: sim_run's samples come from the integrator's dense output
 * (sim_step2_samples); a second method steps to each output time with sim_step2 (a CVode call
 * in CV_NORMAL mode per output, as the lockstep driver does). Both see the same steps, so the
 * joint angles, modes and solved forces at every sample agree to rounding, for a free
 * filament (tanh-secant, dense and elastic solvers), the rig with exact stops (events, joints
 * locking and unlocking, all locked at times) and with penalty stops; the events counted agree. */
#include "simtest.h"
#include "test.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAXS 4096

typedef struct {
    size_t nj, n;
    double t[MAXS], a[MAXS][24], f[MAXS][2];
    unsigned char mode[MAXS][24];
} rec;

static void record(void *ctx, sim_data *d, int period, int sample, double t)
{
    rec *r = ctx;
    (void)period;
    (void)sample;
    if (r->n == MAXS)
        return;
    fil_out o = { NULL, NULL, NULL, { 0, 0 }, 0, 0, 0, 0 };
    sim_solve_now(d, &o);
    r->t[r->n] = t;
    memcpy(r->a[r->n], sim_alpha(d), r->nj * sizeof(double));
    memcpy(r->mode[r->n], sim_modes(d), r->nj);
    r->f[r->n][0] = o.F_pin[0];
    r->f[r->n][1] = o.F_pin[1];
    r->n++;
}

static void compare(const char *name, sim_model *m)
{
    static rec r;
    memset(&r, 0, sizeof r);
    r.nj = m->fil.n_links - 1;
    sim_data *d = sim_data_new(m), *e = sim_data_new(m);
    sim_observer ob = { record, NULL, &r };
    sim_run_info ri;
    CHECK(sim_run(d, &ob, &ri) == SIM_OK);
    CHECK(sim_reset(e, 0.0, NULL) == SIM_OK);
    double amax = 0.0, fmaxd = 0.0, fscale = 0.0;
    int modes_differ = 0;
    for (size_t k = 1; k < r.n; k++) {
        sim_step1(e, r.t[k], NULL);
        if (sim_step2(e, r.t[k]) != SIM_OK)
            break;
        fil_out o = { NULL, NULL, NULL, { 0, 0 }, 0, 0, 0, 0 };
        sim_solve_now(e, &o);
        for (size_t j = 0; j < r.nj; j++) {
            amax = fmax(amax, fabs(sim_alpha(e)[j] - r.a[k][j]));
            modes_differ += sim_modes(e)[j] != r.mode[k][j];
        }
        fmaxd = fmax(fmaxd, hypot(o.F_pin[0] - r.f[k][0], o.F_pin[1] - r.f[k][1]));
        fscale = fmax(fscale, hypot(r.f[k][0], r.f[k][1]));
    }
    sim_stats s1, s2;
    sim_get_stats(d, &s1);
    sim_get_stats(e, &s2);
    printf("%-28s %zu samples: max |alpha diff| %.2e rad, max |F diff| %.2e of %.2e, modes "
           "differ %d, events %ld vs %ld, steps %ld vs %ld\n",
           name, r.n, amax, fmaxd, fscale, modes_differ, s1.events, s2.events, s1.steps, s2.steps);
    CHECK(r.n == (size_t)(m->periods * m->samples_per_period) + 1);
    CHECK(amax <= 1e-9);
    CHECK(fmaxd <= 1e-7 * fscale);
    CHECK_EQ(modes_differ, 0);
    CHECK_EQ(s1.events, s2.events);
    sim_data_free(d);
    sim_data_free(e);
}

int main(void)
{
    sim_model m;
    simtest_model(&m, 12, SIMTEST_PI / 2);
    m.fil.law.kind = FIL_LAW_TANH_SECANT;
    m.fil.law.E_R = 1e-3;
    m.fil.law.E_L = 1e-2;
    fil_model_prepare(&m.fil);
    m.periods = 2;
    m.samples_per_period = 100;
    m.linsol = SIM_LINSOL_DENSE;
    compare("N=12 secant 10, dense", &m);
    m.linsol = SIM_LINSOL_ELASTIC;
    compare("N=12 secant 10, elastic", &m);
    sim_model_free(&m);

    simtest_rig(&m, FIL_LIMITS_EVENTS, 0.0);
    m.periods = 2;
    m.samples_per_period = 200;
    compare("rig, events", &m);
    m.samples_per_period = 7; /* outputs far apart: events between them */
    compare("rig, events, 7 samples", &m);
    sim_model_free(&m);
    simtest_rig(&m, FIL_LIMITS_PENALTY, 1.0);
    m.periods = 1;
    m.samples_per_period = 50;
    compare("rig, penalty", &m);
    sim_model_free(&m);
    return test_summary();
}
