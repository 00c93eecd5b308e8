/* flow_record.c: the observer that records a run's forces on the fluid over each period and
 * keeps the last complete one (see flow.h). */
#include "flow.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int flow_recorder_init(flow_recorder *r, const sim_model *m, double eps, int sub)
{
    memset(r, 0, sizeof *r);
    r->m = m;
    r->eps = eps;
    r->sub = sub < 1 ? 1 : sub;
    r->spp = m->samples_per_period;
    r->K = m->n_cilia >= 1 ? m->n_cilia : 1;
    r->Mc = flow_fil_points(m, eps, r->sub);
    size_t M = r->K * r->Mc, spp = (size_t)r->spp;
    size_t cells =
        m->n_cilia >= 1 && m->hydro.on ? r->K * hydro_fil_cells(&m->fil, &m->hydro, NULL, NULL) : 0;
    if (flow_table_alloc(&r->cur, M, spp, 0.0, m->drive.period) ||
        flow_table_alloc(&r->last, M, spp, 0.0, m->drive.period)) {
        flow_recorder_free(r);
        return -1;
    }
    r->power_cur = calloc(2 * spp * (1 + 2 * r->K) + 9 * cells, sizeof(double));
    if (!r->power_cur) {
        flow_recorder_free(r);
        return -1;
    }
    r->power = r->power_cur + spp;
    r->cil_cur = r->power + spp;
    r->cil = r->cil_cur + 2 * r->K * spp;
    r->scratch = cells ? r->cil + 2 * r->K * spp : NULL;
    r->last.ns = 0;
    return 0;
}

void flow_recorder_free(flow_recorder *r)
{
    flow_table_free(&r->cur);
    flow_table_free(&r->last);
    free(r->power_cur);
    r->power_cur = r->power = r->cil_cur = r->cil = r->scratch = NULL;
}

/* The forces of every cilium at the state of d into y, f [3 K Mc]: 0, or -1 (err set). */
static int cilia_forces(flow_recorder *r, sim_data *d, double *y, double *f)
{
    const sim_model *m = r->m;
    if (m->hydro.on) {
        /* the coupled solve's cells, every cilium's, in order of cilium, in 3-D: cilia out of
         * the beat plane (cilia.z) at their z_c, with the forces that hold them in their planes */
        size_t cells = r->K * hydro_fil_cells(&m->fil, &m->hydro, NULL, NULL);
        double *c = r->scratch, *dv = c + 3 * cells, *F = dv + 3 * cells;
        if (sim_cell_forces(d, c, dv, F, NULL) != cells) {
            snprintf(r->err, sizeof r->err, "flow: the cilia's Stokeslet solve failed (%s)",
                     sim_data_error(d));
            return -1;
        }
        flow_cells_spread(cells, r->sub, 3, c, dv, F, y, f);
        return 0;
    }
    /* rft: each cilium's own link drag (independent filaments), moved to its base */
    size_t keep = sim_view_of(d);
    int rc = 0;
    for (size_t k = 0; k < r->K && !rc; k++) {
        sim_view(d, k);
        double th, dth, *yk = y + 3 * k * r->Mc, *fk = f + 3 * k * r->Mc;
        sim_base(d, &th, &dth);
        rc = flow_fil_forces(m, r->eps, r->sub, th, dth, sim_alpha(d), sim_modes(d), yk, fk, r->err,
                             sizeof r->err);
        for (size_t p = 0; p < r->Mc; p++) {
            yk[3 * p] += m->cilia[k].base[0];
            yk[3 * p + 1] += m->cilia[k].base[1];
        }
    }
    sim_view(d, keep);
    return rc;
}

void flow_recorder_sample(void *ctx, sim_data *d, int period, int sample, double t)
{
    flow_recorder *r = ctx;
    if (r->failed || sample >= r->spp || (double)period >= r->m->periods)
        return;
    if (sample == 0)
        r->cur.t0 = t;
    size_t n3 = 3 * r->cur.M, k = (size_t)sample;
    double th, dth;
    if (r->m->n_cilia >= 1) {
        if (cilia_forces(r, d, r->cur.y + k * n3, r->cur.f + k * n3))
            r->failed = 1;
    } else {
        sim_base(d, &th, &dth);
        if (flow_fil_forces(r->m, r->eps, r->sub, th, dth, sim_alpha(d), sim_modes(d),
                            r->cur.y + k * n3, r->cur.f + k * n3, r->err, sizeof r->err))
            r->failed = 1;
    }
    /* the input power M_act dtheta0 and the dissipation D of each filament */
    size_t N = r->m->fil.n_links, keep = sim_view_of(d);
    double da[64], *dab = N <= 65 ? da : malloc(N * sizeof(double));
    if (!dab) {
        snprintf(r->err, sizeof r->err, "flow: out of memory");
        r->failed = 1;
        return;
    }
    r->power_cur[k] = 0.0;
    for (size_t c = 0; c < r->K; c++) {
        fil_out out = { dab, NULL, NULL, { 0, 0 }, 0, 0, 0, 1 };
        sim_view(d, c);
        sim_solve_now(d, &out);
        sim_base(d, &th, &dth);
        double *row = r->cil_cur + 2 * (k * r->K + c);
        row[0] = out.M_act * dth;
        row[1] = out.D;
        r->power_cur[k] += row[0];
    }
    sim_view(d, keep);
    if (dab != da)
        free(dab);
}

void flow_recorder_end_period(void *ctx, sim_data *d, int period)
{
    (void)d;
    (void)period;
    flow_recorder *r = ctx;
    if (r->failed)
        return;
    size_t n = 3 * r->cur.M * r->cur.ns;
    memcpy(r->last.y, r->cur.y, n * sizeof(double));
    memcpy(r->last.f, r->cur.f, n * sizeof(double));
    r->last.ns = r->cur.ns;
    r->last.t0 = r->cur.t0;
    memcpy(r->power, r->power_cur, (size_t)r->spp * sizeof(double));
    memcpy(r->cil, r->cil_cur, 2 * r->K * (size_t)r->spp * sizeof(double));
    r->complete++;
}
