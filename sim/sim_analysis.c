/* sim_analysis.c: per-period metrics of a run (see sim.h): curvature maxima for K, the mean
 * pinning force, the tip amplitude. */
#include "sim.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int sim_analysis_init(sim_analysis *a, const sim_model *m)
{
    memset(a, 0, sizeof *a);
    size_t N = m->fil.n_links, nj = N - 1;
    a->nj = nj;
    a->spp = m->samples_per_period;
    size_t n = 2 * nj + 2 * (size_t)a->spp + 2 * (N + 1);
    a->kmax_cur = calloc(n, sizeof(double));
    if (!a->kmax_cur)
        return -1;
    a->kmax = a->kmax_cur + nj;
    a->tipx_cur = a->kmax + nj;
    a->tipy_cur = a->tipx_cur + a->spp;
    a->xbuf = a->tipy_cur + a->spp;
    a->ybuf = a->xbuf + N + 1;
    return 0;
}

void sim_analysis_free(sim_analysis *a)
{
    free(a->kmax_cur);
    memset(a, 0, sizeof *a);
}

void sim_analysis_sample(void *ctx, sim_data *d, int period, int sample, double t)
{
    sim_analysis *a = ctx;
    const sim_model *m = sim_data_model(d);
    const double *al = sim_alpha(d);
    (void)period;
    (void)t;
    if (sample == 0) {
        memset(a->kmax_cur, 0, a->nj * sizeof(double));
        a->fsum_cur = a->fx_cur = a->fy_cur = 0.0;
    }
    for (size_t i = 0; i < a->nj; i++) {
        double k = fabs(al[i]) / fil_joint_length(&m->fil, i);
        if (k > a->kmax_cur[i])
            a->kmax_cur[i] = k;
    }
    if (!a->no_force) {
        fil_out out = { NULL, NULL, NULL, { 0, 0 }, 0, 0, 0, 0 };
        sim_solve_now(d, &out);
        a->fsum_cur += hypot(out.F_pin[0], out.F_pin[1]);
        a->fx_cur += out.F_pin[0];
        a->fy_cur += out.F_pin[1];
    }
    double th, dth;
    sim_base(d, &th, &dth);
    fil_positions(&m->fil, th, al, a->xbuf, a->ybuf);
    a->tipx_cur[sample] = a->xbuf[m->fil.n_links];
    a->tipy_cur[sample] = a->ybuf[m->fil.n_links];
}

void sim_analysis_end_period(void *ctx, sim_data *d, int period)
{
    sim_analysis *a = ctx;
    (void)d;
    (void)period;
    memcpy(a->kmax, a->kmax_cur, a->nj * sizeof(double));
    /* periodic trapezoid over the spp samples of [pT, (p+1)T) */
    a->pin_force_mean = a->fsum_cur / a->spp;
    a->pump_force[0] = a->fx_cur / a->spp;
    a->pump_force[1] = a->fy_cur / a->spp;
    double mx = 0.0, my = 0.0, amp = 0.0;
    for (int s = 0; s < a->spp; s++) {
        mx += a->tipx_cur[s] / a->spp;
        my += a->tipy_cur[s] / a->spp;
    }
    for (int s = 0; s < a->spp; s++)
        amp = fmax(amp, hypot(a->tipx_cur[s] - mx, a->tipy_cur[s] - my));
    a->tip_amplitude = amp;
    a->complete++;
}

int sim_analysis_K(const sim_model *m, const double *kmax, const double *kmax_sym, double *K,
                   double *K_max, double *s_max)
{
    size_t N = m->fil.n_links, nj = N - 1;
    if (nj == 0)
        return -1; /* no joint, no curvature */
    double L = 0.0;
    for (size_t k = 0; k < N; k++)
        L += m->h[k];
    double s_prev = 0.0, r_prev = 0.0, sum = 0.0, s = 0.0;
    *K_max = -INFINITY;
    *s_max = 0.0;
    for (size_t i = 0; i < nj; i++) {
        if (!(kmax_sym[i] > 0.0))
            return -1;
        double r = kmax[i] / kmax_sym[i];
        s += m->h[i];
        /* r flat from s = 0 to the first joint, trapezoid between joints */
        sum += i == 0 ? r * s : 0.5 * (r + r_prev) * (s - s_prev);
        if (r > *K_max) {
            *K_max = r;
            *s_max = s / L;
        }
        s_prev = s;
        r_prev = r;
    }
    sum += r_prev * (L - s_prev);
    *K = sum / L;
    return 0;
}
