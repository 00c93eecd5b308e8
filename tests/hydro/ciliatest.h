/* ciliatest.h: helpers of the several-cilia tests (header-only, static): an observer that
 * checks every cilium's power balance M_act dtheta0 = D + sum m_i dalpha_i at each sample and
 * that the total dissipation stays non-negative; the interaction of a second filament d away
 * along x with the first, and the log-log slope of two such measures; the hinged elastic
 * filament of the power-balance tests. */
#ifndef CILIUM_CILIATEST_H
#define CILIUM_CILIATEST_H

#include "hydro_cilia.h"
#include "hydrotest.h"
#include "links/simtest.h"
#include "sim.h"
#include "test.h"

#include <math.h>
#include <stdlib.h>

/* The worst relative balance residual, the smallest total D / sum |D_c|, the samples seen and
 * the non-finite balances; start from { 0, 1e300, 0, 0 }. */
typedef struct {
    double worst_bal, min_Dtot;
    int samples, bad;
} ciliatest_balance;

static inline void ciliatest_on_sample(void *ctx, sim_data *d, int period, int sample, double t)
{
    ciliatest_balance *b = ctx;
    (void)period;
    (void)sample;
    (void)t;
    double Dtot = 0.0, sc = 0.0;
    size_t K = sim_cilia_count(d);
    for (size_t c = 0; c < K; c++) {
        sim_view(d, c);
        double da[16], mom[16], th, dth;
        fil_out o = { da, mom, NULL, { 0, 0 }, 0, 0, 0, 1 };
        sim_solve_now(d, &o);
        sim_base(d, &th, &dth);
        double bal = o.M_act * dth - o.D - o.P_el;
        double s = fabs(o.M_act * dth) + fabs(o.D) + 1e-300;
        if (!isfinite(bal))
            b->bad++;
        b->worst_bal = fmax(b->worst_bal, fabs(bal) / s);
        Dtot += o.D;
        sc += fabs(o.D);
    }
    sim_view(d, 0);
    b->min_Dtot = fmin(b->min_Dtot, Dtot / (sc + 1e-300));
    b->samples++;
}

/* Filament 0 with a second one d away along x (same state, direct solve): the relative change
 * of filament 0's rates, pin force and moment from filament 0 alone (NJ = 5 joints). */
static inline double ciliatest_interaction(sim_model *m, double d)
{
    enum { NJ = 5 };
    double base[4] = { 0.0, 0.0, d, 0.0 };
    double th[2] = { 1.2, 1.2 }, dth[2] = { 1.0, 1.0 }, alpha[2 * NJ];
    for (int i = 0; i < NJ; i++)
        alpha[i] = alpha[NJ + i] = -0.1 * (i + 1);
    double r[2][NJ + 3];
    for (int K = 1; K <= 2; K++) {
        double *w = malloc(hydro_cilia_work_size(&m->fil, &m->hydro, (size_t)K) * sizeof(double));
        double junk[NJ];
        fil_out o[2] = { { r[K - 1], NULL, NULL, { 0, 0 }, 0, 0, 0, 1 },
                         { junk, NULL, NULL, { 0, 0 }, 0, 0, 0, 1 } };
        hydro_cilia_set s = { (size_t)K, base, HYDRO_CILIA_DIRECT, 0.0, NULL, 0 };
        hydro_cilia_info hi;
        CHECK(hydro_cilia_solve(&m->fil, &m->hydro, &s, th, dth, alpha, NULL, w, o, &hi) ==
              HYDRO_OK);
        r[K - 1][NJ] = o[0].F_pin[0];
        r[K - 1][NJ + 1] = o[0].F_pin[1];
        r[K - 1][NJ + 2] = o[0].M_act;
        free(w);
    }
    double num = 0.0, den = 0.0;
    for (int q = 0; q < NJ + 3; q++) {
        num += (r[1][q] - r[0][q]) * (r[1][q] - r[0][q]);
        den += r[0][q] * r[0][q];
    }
    return sqrt(num / den);
}

/* The log-log slope between (d0, e0) and (d1, e1). */
static inline double ciliatest_slope(double d0, double e0, double d1, double e1)
{
    return log(e1 / e0) / log(d1 / d0);
}

/* The power-balance tests' filament: links links of the unit filament, the tanh-secant law
 * (E_L 1e-2, E_R 2e-3) with event stops at +-0.5 rad, driven about pi/2 with amplitude 0.5 for
 * one period of `samples` samples, in Stokeslets of size 0.03 in viscosity 1. */
static inline void ciliatest_hinged_model(sim_model *m, size_t links, int samples)
{
    simtest_model(m, links, 1.0);
    m->fil.law.kind = FIL_LAW_TANH_SECANT;
    m->fil.law.E_L = 1e-2;
    m->fil.law.E_R = 2e-3;
    m->fil.limits = FIL_LIMITS_EVENTS;
    m->fil.alpha_min = -0.5;
    m->fil.alpha_max = 0.5;
    fil_model_prepare(&m->fil);
    m->drive.centre = SIMTEST_PI / 2;
    m->drive.amplitude = 0.5;
    m->periods = 1;
    m->samples_per_period = samples;
    ht_stokes(m, 0.03, 1.0);
}

#endif
