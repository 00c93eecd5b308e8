/* flow_report.c: `cilium sim`'s flow, tracers and pumping outputs (see flow_report.h;
 * docs/flow.md). */
#include "flow_report.h"

#include "flow.h"
#include "flow_anim.h"
#include "plot.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <omp.h>
#include <plplot/plplot.h>
#include <stdlib.h>
#include <string.h>

const char *const flow_report_known_outputs[] = {
    "flow.csv",    "flow_mean.csv", "flow.png",          "tracers.csv", "tracers_drift.csv",
    "tracers.png", "animation.gif", "pumping_cilia.csv", NULL
};

struct flow_report {
    const sim_model *m;
    int si;
    flow_setup fs;
    flow_recorder rec;
};

flow_report *flow_report_new(const cJSON *tree, const sim_model *m, int si, int *nomem)
{
    *nomem = 0;
    flow_report *r = calloc(1, sizeof *r);
    if (!r || flow_setup_build(tree, m, &r->fs)) {
        if (r)
            flow_setup_free(&r->fs);
        free(r);
        *nomem = 1;
        return NULL;
    }
    if (!(r->fs.field || r->fs.tracers || r->fs.pumping)) {
        flow_setup_free(&r->fs);
        free(r);
        return NULL;
    }
    r->m = m;
    r->si = si;
    if (flow_recorder_init(&r->rec, m, r->fs.fluid.eps, r->fs.sub)) {
        flow_setup_free(&r->fs);
        free(r);
        *nomem = 1;
        return NULL;
    }
    return r;
}

void flow_report_free(flow_report *r)
{
    if (!r)
        return;
    flow_recorder_free(&r->rec);
    flow_setup_free(&r->fs);
    free(r);
}

void flow_report_sample(flow_report *r, sim_data *d, int period, int sample, double t)
{
    flow_recorder_sample(&r->rec, d, period, sample, t);
}

void flow_report_end_period(flow_report *r, sim_data *d, int period)
{
    flow_recorder_end_period(&r->rec, d, period);
}

/* ---- helpers ---- */

static FILE *csv(out_dir *od, const char *name, const char *header)
{
    FILE *f = out_open(od, name);
    if (f)
        fprintf(f, "%s\n", header);
    return f;
}

/* Grid point (i, j) of the plane into x [3]. */
static void plane_point(const flow_setup *fs, int i, int j, double *x)
{
    double u = fs->nu > 1 ? fs->extent[0] + (fs->extent[1] - fs->extent[0]) * i / (fs->nu - 1)
                          : 0.5 * (fs->extent[0] + fs->extent[1]);
    double v = fs->nv > 1 ? fs->extent[2] + (fs->extent[3] - fs->extent[2]) * j / (fs->nv - 1)
                          : 0.5 * (fs->extent[2] + fs->extent[3]);
    if (fs->plane == FLOW_PLANE_BEAT) {
        x[0] = u, x[1] = v, x[2] = fs->offset;
    } else if (fs->plane == FLOW_PLANE_XZ) {
        x[0] = u, x[1] = fs->offset, x[2] = v;
    } else {
        x[0] = fs->offset, x[1] = u, x[2] = v;
    }
}

/* The plane's two in-plane components of u [3]. */
static void plane_comp(const flow_setup *fs, const double *u, double *a, double *b)
{
    int ia = fs->plane == FLOW_PLANE_YZ ? 1 : 0, ib = fs->plane == FLOW_PLANE_BEAT ? 1 : 2;
    *a = u[ia];
    *b = u[ib];
}

static const char *axis_name(const flow_setup *fs, int which)
{
    static const char *const names[3][2] = { { "x", "y" }, { "x", "z" }, { "y", "z" } };
    return names[fs->plane][which];
}

static void set_seq_cmap(void)
{
    static const double pos[] = { 0.0, 0.25, 0.5, 0.75, 1.0 },
                        r[] = { 0.27, 0.23, 0.13, 0.37, 0.99 },
                        g[] = { 0.00, 0.32, 0.57, 0.79, 0.91 },
                        b[] = { 0.33, 0.55, 0.55, 0.36, 0.14 }; /* dark violet to yellow */
    plscmap1n(256);
    plscmap1l(1, 5, pos, r, g, b, NULL);
}

/* The filaments at a few samples of the table (beat plane only): grey polylines of each one's
 * Mc points. */
static void draw_filament(const flow_table *tb, size_t Mc, int nshow)
{
    if (tb->ns == 0 || Mc == 0)
        return;
    double *px = malloc(2 * tb->M * sizeof(double));
    if (!px)
        return;
    plscol0(3, 150, 150, 150);
    plcol0(3);
    for (int s = 0; s < nshow; s++) {
        size_t j = (size_t)s * tb->ns / (size_t)nshow;
        for (size_t k = 0; k < tb->M; k++) {
            px[k] = tb->y[j * 3 * tb->M + 3 * k];
            px[tb->M + k] = tb->y[j * 3 * tb->M + 3 * k + 1];
        }
        for (size_t c = 0; c + Mc <= tb->M; c += Mc)
            plline((PLINT)Mc, px + c, px + tb->M + c);
    }
    free(px);
    plcol0(15);
}

/* ---- the field ---- */

static int write_field(flow_report *r, out_dir *od, cJSON *js, FILE *log)
{
    const flow_setup *fs = &r->fs;
    const flow_table *tb = &r->rec.last;
    size_t nu = (size_t)fs->nu, nv = (size_t)fs->nv, P = nu * nv;
    double *x = malloc(9 * P * sizeof(double));
    if (!x) {
        fprintf(log, "cilium sim: flow: out of memory\n");
        return 1;
    }
    double *um = x + 3 * P, *us = um + 3 * P;
    for (size_t i = 0; i < nu; i++)
        for (size_t j = 0; j < nv; j++)
            plane_point(fs, (int)i, (int)j, x + 3 * (i * nv + j));
    flow_mean_velocity(&fs->fluid, tb, P, x, um);
    int rc = 0;
    /* flow.csv: the frames; flow_mean.csv: the period average */
    FILE *f = csv(od, "flow.csv", "t,x,y,z,ux,uy,uz");
    int frames = fs->frames > (int)tb->ns ? (int)tb->ns : fs->frames;
    for (int k = 0; f && k < frames; k++) {
        size_t j = (size_t)k * tb->ns / (size_t)frames;
        double t = tb->t0 + tb->T * (double)j / (double)tb->ns;
        flow_velocity(&fs->fluid, tb->M, tb->y + j * 3 * tb->M, tb->f + j * 3 * tb->M, P, x, us);
        for (size_t p = 0; p < P; p++)
            fprintf(f, "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", t, x[3 * p], x[3 * p + 1],
                    x[3 * p + 2], us[3 * p], us[3 * p + 1], us[3 * p + 2]);
    }
    if (out_close(od, f, "flow.csv"))
        rc = 1;
    f = csv(od, "flow_mean.csv", "x,y,z,ux,uy,uz,speed");
    double vmax = 0.0;
    for (size_t p = 0; f && p < P; p++) {
        double s = sqrt(um[3 * p] * um[3 * p] + um[3 * p + 1] * um[3 * p + 1] +
                        um[3 * p + 2] * um[3 * p + 2]);
        vmax = fmax(vmax, s);
        fprintf(f, "%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", x[3 * p], x[3 * p + 1],
                x[3 * p + 2], um[3 * p], um[3 * p + 1], um[3 * p + 2], s);
    }
    if (out_close(od, f, "flow_mean.csv"))
        rc = 1;
    cJSON_AddStringToObject(js, "plane",
                            fs->plane == FLOW_PLANE_BEAT ? "beat"
                            : fs->plane == FLOW_PLANE_XZ ? "xz"
                                                         : "yz");
    cJSON_AddNumberToObject(js, "offset", fs->offset);
    cJSON_AddItemToObject(js, "extent", cJSON_CreateDoubleArray(fs->extent, 4));
    cJSON_AddNumberToObject(js, "grid_points", (double)P);
    cJSON_AddNumberToObject(js, "frames", frames);
    cJSON_AddNumberToObject(js, "mean_speed_max", vmax);

    /* flow.png: the mean speed as an image with its colour bar, in-plane arrows, the filament;
     * not inside cilium sweep's parallel points (PLplot is not thread-safe) */
    if (omp_in_parallel()) {
        free(x);
        return rc;
    }
    char path[OUT_PATH_MAX], err[OUT_PATH_MAX + 200];
    if (out_path(od, "flow.png", path, sizeof path)) {
        fprintf(log, "cilium sim: flow.png: path too long\n");
        free(x);
        return 1;
    }
    double **rows = malloc(nu * sizeof *rows), *sp = malloc(3 * P * sizeof(double));
    if (!rows || !sp) {
        free(rows);
        free(sp);
        free(x);
        fprintf(log, "cilium sim: flow: out of memory\n");
        return 1;
    }
    double *ua = sp + P, *ub = ua + P;
    for (size_t i = 0; i < nu; i++) {
        rows[i] = sp + i * nv;
        for (size_t j = 0; j < nv; j++) {
            const double *u = um + 3 * (i * nv + j);
            sp[i * nv + j] = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
        }
    }
    /* arrows on at most 21 x 21 of the points */
    size_t su = nu > 21 ? (nu + 20) / 21 : 1, sv = nv > 21 ? (nv + 20) / 21 : 1;
    size_t au = (nu + su - 1) / su, av = (nv + sv - 1) / sv;
    double **ar = malloc(2 * au * sizeof *ar), *axg = malloc((au + av) * sizeof(double));
    if (!ar || !axg) {
        free(ar);
        free(axg);
        free(rows);
        free(sp);
        free(x);
        fprintf(log, "cilium sim: flow: out of memory\n");
        return 1;
    }
    double *ayg = axg + au;
    for (size_t i = 0; i < au; i++) {
        ar[i] = ua + i * av;
        ar[au + i] = ub + i * av;
        for (size_t j = 0; j < av; j++) {
            double a, b;
            plane_comp(fs, um + 3 * ((i * su) * nv + j * sv), &a, &b);
            double s = hypot(a, b);
            /* unit arrows (the colour carries the speed) */
            ua[i * av + j] = s > 0 ? a / s : 0.0;
            ub[i * av + j] = s > 0 ? b / s : 0.0;
        }
    }
    double du = (fs->extent[1] - fs->extent[0]) / (double)(nu > 1 ? nu - 1 : 1);
    double dv = (fs->extent[3] - fs->extent[2]) / (double)(nv > 1 ? nv - 1 : 1);
    for (size_t i = 0; i < au; i++)
        axg[i] = fs->extent[0] + (double)(i * su) * du;
    for (size_t j = 0; j < av; j++)
        ayg[j] = fs->extent[2] + (double)(j * sv) * dv;
    const char *lu = r->si ? "m" : "L", *vu = r->si ? "m/s" : "L/time";
    char xl[64], yl[64], cl[64], title[160];
    snprintf(xl, sizeof xl, "%s (%s)", axis_name(fs, 0), lu);
    snprintf(yl, sizeof yl, "%s (%s)", axis_name(fs, 1), lu);
    snprintf(cl, sizeof cl, "mean speed (%s)", vu);
    snprintf(title, sizeof title, "flow averaged over the last period (%s)",
             fs->consistent ? "Stokeslets" : "RFT forces, one-way");
    plot_page pg;
    plot_page_open(&pg, path, 900, 760);
    set_seq_cmap();
    pladv(0);
    plvpas(0.1, 0.74, 0.1, 0.9, (fs->extent[3] - fs->extent[2]) / (fs->extent[1] - fs->extent[0]));
    plwind(fs->extent[0] - 0.5 * du, fs->extent[1] + 0.5 * du, fs->extent[2] - 0.5 * dv,
           fs->extent[3] + 0.5 * dv);
    double hi = vmax > 0 ? vmax : 1.0;
    plimagefr((PLFLT_MATRIX)rows, (PLINT)nu, (PLINT)nv, fs->extent[0] - 0.5 * du,
              fs->extent[1] + 0.5 * du, fs->extent[2] - 0.5 * dv, fs->extent[3] + 0.5 * dv, 0.0, hi,
              0.0, hi, NULL, NULL);
    plscol0(2, 255, 255, 255);
    plcol0(2);
    PLcGrid cg = { axg, ayg, NULL, (PLINT)au, (PLINT)av, 0 };
    plvect((PLFLT_MATRIX)ar, (PLFLT_MATRIX)(ar + au), (PLINT)au, (PLINT)av,
           0.4 * fmin(du * (double)su, dv * (double)sv), pltr1, &cg);
    if (fs->plane == FLOW_PLANE_BEAT)
        draw_filament(tb, r->rec.Mc, 8);
    plcol0(15);
    plbox("bcnst", 0, 0, "bcnstv", 0, 0);
    pllab(xl, yl, title);
    plot_colorbar(0.0, hi, cl);
    if (plot_page_close(&pg, err, sizeof err)) {
        fprintf(log, "cilium sim: %s\n", err);
        rc = 1;
    } else {
        out_record(od, "flow.png");
    }
    free(ar);
    free(axg);
    free(rows);
    free(sp);
    free(x);
    return rc;
}

/* ---- tracers ---- */

/* animation.gif: at most 25 frames per beat of the tracers' output times ts [nt] (per a
 * beat), the filament from the table at each. */
static int write_animation(flow_report *r, out_dir *od, const double *ts, const double *xs,
                           size_t nt, size_t per, FILE *log)
{
    const flow_table *tb = &r->rec.last;
    size_t P = r->fs.ntr, k = (per + 24) / 25, nf = (nt - 1) / k + 1, M = tb->M;
    double *fx = malloc((3 * P * nf + 3 * M * nf + 3 * M) * sizeof(double));
    if (!fx) {
        fprintf(log, "cilium sim: animation: out of memory\n");
        return 1;
    }
    double *fy = fx + 3 * P * nf, *ff = fy + 3 * M * nf;
    for (size_t f = 0; f < nf; f++) {
        memcpy(fx + f * 3 * P, xs + f * k * 3 * P, 3 * P * sizeof(double));
        flow_table_at(tb, ts[f * k], fy + f * 3 * M, ff);
    }
    unsigned char *gif;
    size_t len;
    char err[300];
    int rc = 0;
    /* a beat lasts two seconds on screen */
    int delay = (int)lround(200.0 / (double)(per / k));
    if (flow_anim_gif(nf, P, fx, M, r->rec.Mc, fy, 360, delay < 2 ? 2 : delay, &gif, &len, err,
                      sizeof err)) {
        fprintf(log, "cilium sim: %s\n", err);
        rc = 1;
    } else {
        rc = out_write(od, "animation.gif", gif, len) ? 1 : 0;
        free(gif);
    }
    free(fx);
    return rc;
}

static int run_tracers(const flow_setup *fs, const flow_table *tb, size_t nt, const double *ts,
                       double *xs, flow_tracer_opts *o, char *err, size_t errlen)
{
    o->rtol = fs->rtol;
    o->atol = fs->atol;
    o->method = FLOW_TRACER_ADAMS;
    return flow_tracers(&fs->fluid, tb, fs->ntr, fs->seeds, nt, ts, xs, o, err, errlen);
}

static int write_tracers(flow_report *r, out_dir *od, cJSON *js, cJSON *met, FILE *log)
{
    const flow_setup *fs = &r->fs;
    const flow_table *tb = &r->rec.last;
    size_t P = fs->ntr, per = tb->ns < 50 ? tb->ns : 50, nt = (size_t)fs->beats * per + 1;
    double *ts = malloc((nt + 3 * P * nt + 12 * P) * sizeof(double));
    if (!ts) {
        fprintf(log, "cilium sim: tracers: out of memory\n");
        return 1;
    }
    double *xs = ts + nt, *dr = xs + 3 * P * nt, *d2 = dr + 3 * P, *eu = d2 + 3 * P,
           *end = eu + 3 * P;
    for (size_t k = 0; k < nt; k++)
        ts[k] = tb->t0 + tb->T * (double)k / (double)per;
    flow_tracer_opts o;
    char err[300];
    if (run_tracers(fs, tb, nt, ts, xs, &o, err, sizeof err)) {
        fprintf(log, "cilium sim: %s\n", err);
        free(ts);
        return 1;
    }
    for (size_t i = 0; i < 3 * P; i++)
        dr[i] = (xs[(nt - 1) * 3 * P + i] - fs->seeds[i]) / fs->beats;
    /* the same with half the samples per period: the table's time resolution */
    double sdiff = NAN;
    flow_table half;
    if (tb->ns >= 16 && tb->ns % 2 == 0 && flow_table_decimate(tb, 2, &half) == 0) {
        double t2[2] = { ts[0], ts[nt - 1] };
        double *x2 = malloc(6 * P * sizeof(double));
        flow_tracer_opts o2;
        if (x2 && run_tracers(fs, &half, 2, t2, x2, &o2, err, sizeof err) == 0) {
            sdiff = 0.0;
            for (size_t i = 0; i < 3 * P; i++) {
                d2[i] = (x2[3 * P + i] - fs->seeds[i]) / fs->beats;
                sdiff = fmax(sdiff, fabs(d2[i] - dr[i]));
            }
        }
        free(x2);
        flow_table_free(&half);
    }
    /* the mean Eulerian velocity at the seeds, times the period: what the drift would be
     * without the Stokes drift */
    flow_mean_velocity(&fs->fluid, tb, P, fs->seeds, eu);
    int rc = 0;
    FILE *f = out_open(od, "tracers.csv");
    if (f) {
        fputs("t", f);
        for (size_t p = 0; p < P; p++)
            fprintf(f, ",x%zu,y%zu,z%zu", p, p, p);
        fputc('\n', f);
        for (size_t k = 0; k < nt; k++) {
            fprintf(f, "%.10g", ts[k]);
            for (size_t i = 0; i < 3 * P; i++)
                fprintf(f, ",%.10g", xs[k * 3 * P + i]);
            fputc('\n', f);
        }
    }
    if (out_close(od, f, "tracers.csv"))
        rc = 1;
    f = csv(od, "tracers_drift.csv",
            "tracer,x0,y0,z0,dx,dy,dz,drift,eulerian_dx,eulerian_dy,eulerian_dz");
    double dmax = 0.0, dmean[3] = { 0, 0, 0 };
    for (size_t p = 0; f && p < P; p++) {
        const double *s = fs->seeds + 3 * p, *d = dr + 3 * p, *e = eu + 3 * p;
        double mag = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        dmax = fmax(dmax, mag);
        for (int i = 0; i < 3; i++)
            dmean[i] += d[i] / (double)P;
        fprintf(f, "%zu,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", p, s[0],
                s[1], s[2], d[0], d[1], d[2], mag, e[0] * tb->T, e[1] * tb->T, e[2] * tb->T);
    }
    if (out_close(od, f, "tracers_drift.csv"))
        rc = 1;
    (void)end;
    cJSON_AddNumberToObject(js, "count", (double)P);
    cJSON_AddNumberToObject(js, "beats", fs->beats);
    cJSON_AddNumberToObject(js, "rtol", fs->rtol);
    cJSON_AddNumberToObject(js, "atol", fs->atol);
    cJSON_AddNumberToObject(js, "steps", (double)o.steps);
    cJSON_AddNumberToObject(js, "rhs_evals", (double)o.rhs_evals);
    cJSON_AddItemToObject(js, "drift_per_beat_mean", cJSON_CreateDoubleArray(dmean, 3));
    cJSON_AddNumberToObject(js, "drift_per_beat_max", dmax);
    if (isfinite(sdiff)) {
        cJSON_AddNumberToObject(js, "drift_half_samples_diff", sdiff);
        cJSON_AddNumberToObject(js, "samples_per_period", (double)tb->ns);
    }
    cJSON_AddNumberToObject(met, "tracer_drift_max", dmax);

    /* tracers.png: the paths as white streaks on black (a maximum-intensity projection of the
     * beat plane), the filament's beat in grey; not inside cilium sweep's parallel points */
    char path[OUT_PATH_MAX], perr[OUT_PATH_MAX + 200];
    if (omp_in_parallel()) {
        if (fs->animation && write_animation(r, od, ts, xs, nt, per, log))
            rc = 1;
        free(ts);
        return rc;
    }
    if (out_path(od, "tracers.png", path, sizeof path)) {
        free(ts);
        return 1;
    }
    double lo[2] = { 1e300, 1e300 }, hi[2] = { -1e300, -1e300 };
    for (size_t k = 0; k < nt; k++)
        for (size_t p = 0; p < P; p++)
            for (int i = 0; i < 2; i++) {
                lo[i] = fmin(lo[i], xs[k * 3 * P + 3 * p + i]);
                hi[i] = fmax(hi[i], xs[k * 3 * P + 3 * p + i]);
            }
    for (size_t j = 0; j < tb->ns; j++)
        for (size_t k = 0; k < tb->M; k++)
            for (int i = 0; i < 2; i++) {
                lo[i] = fmin(lo[i], tb->y[j * 3 * tb->M + 3 * k + i]);
                hi[i] = fmax(hi[i], tb->y[j * 3 * tb->M + 3 * k + i]);
            }
    double span = fmax(hi[0] - lo[0], hi[1] - lo[1]) * 1.05 + 1e-12;
    double cx = 0.5 * (lo[0] + hi[0]), cy = 0.5 * (lo[1] + hi[1]);
    const char *lu = r->si ? "m" : "L";
    char xl[32], yl[32], title[160];
    snprintf(xl, sizeof xl, "x (%s)", lu);
    snprintf(yl, sizeof yl, "y (%s)", lu);
    snprintf(title, sizeof title, "tracer paths over %d beats (largest drift %.3g %s per beat)",
             fs->beats, dmax, lu);
    plot_page pg;
    plot_page_open(&pg, path, 800, 800);
    pladv(0);
    plvpas(0.12, 0.92, 0.1, 0.9, 1.0);
    plwind(cx - 0.5 * span, cx + 0.5 * span, cy - 0.5 * span, cy + 0.5 * span);
    plscol0(4, 0, 0, 0);
    plcol0(4);
    double bx[4] = { cx - span, cx + span, cx + span, cx - span },
           by[4] = { cy - span, cy - span, cy + span, cy + span };
    plfill(4, bx, by);
    draw_filament(tb, r->rec.Mc, 16);
    double *px = malloc(2 * nt * sizeof(double));
    plscol0(2, 255, 255, 255);
    plcol0(2);
    for (size_t p = 0; px && p < P; p++) {
        for (size_t k = 0; k < nt; k++) {
            px[k] = xs[k * 3 * P + 3 * p];
            px[nt + k] = xs[k * 3 * P + 3 * p + 1];
        }
        plline((PLINT)nt, px, px + nt);
    }
    free(px);
    plcol0(15);
    plbox("bcnst", 0, 0, "bcnstv", 0, 0);
    pllab(xl, yl, title);
    if (plot_page_close(&pg, perr, sizeof perr)) {
        fprintf(log, "cilium sim: %s\n", perr);
        rc = 1;
    } else {
        out_record(od, "tracers.png");
    }
    if (fs->animation && write_animation(r, od, ts, xs, nt, per, log))
        rc = 1;
    free(ts);
    return rc;
}

/* ---- pumping ---- */

/* The period mean of Blake's flux along e of the points [p0, p0 + np) of each sample. */
static double blake_mean(const flow_setup *fs, const flow_table *tb, size_t p0, size_t np,
                         const double *e)
{
    double q = 0.0;
    size_t n3 = 3 * tb->M;
    for (size_t j = 0; j < tb->ns; j++)
        q += flow_flux_blake(&fs->fluid, np, tb->y + j * n3 + 3 * p0, tb->f + j * n3 + 3 * p0, e) /
             (double)tb->ns;
    return q;
}

/* The period means of Blake's flux over the even and the odd samples alone (q[2]): their
 * difference indicates how well the samples resolve the mean (a hinge locking makes the rates
 * jump, and a mean over samples then converges only like 1 / samples). */
static void blake_halves(const flow_setup *fs, const flow_table *tb, const double *e, double q[2],
                         double *mean_abs)
{
    size_t n3 = 3 * tb->M, cnt[2] = { 0, 0 };
    q[0] = q[1] = *mean_abs = 0.0;
    for (size_t j = 0; j < tb->ns; j++) {
        double v = flow_flux_blake(&fs->fluid, tb->M, tb->y + j * n3, tb->f + j * n3, e);
        q[j % 2] += v;
        *mean_abs += fabs(v) / (double)tb->ns;
        cnt[j % 2]++;
    }
    for (int h = 0; h < 2; h++)
        q[h] = cnt[h] ? q[h] / (double)cnt[h] : NAN;
}

/* mu Q^2 / (P L^3), or NAN when P is not positive. */
static double efficiency_of(const flow_setup *fs, double Q, double P)
{
    return P > 0 ? fs->fluid.mu * Q * Q / (P * fs->L * fs->L * fs->L) : NAN;
}

static void add_finite(cJSON *o, const char *name, double v)
{
    if (isfinite(v))
        cJSON_AddNumberToObject(o, name, v);
}

static int write_pumping(flow_report *r, out_dir *od, cJSON *js, cJSON *met, cJSON *warn, FILE *log)
{
    const flow_setup *fs = &r->fs;
    const flow_recorder *rec = &r->rec;
    const flow_table *tb = &rec->last;
    const double *n = fs->fluid.plane.n;
    size_t K = rec->K, Mc = rec->Mc, n3 = 3 * tb->M;
    double *Fc = calloc(3 * K, sizeof(double));
    if (!Fc) {
        fprintf(log, "cilium sim: pumping: out of memory\n");
        return 1;
    }
    double F[3] = { 0, 0, 0 };
    for (size_t j = 0; j < tb->ns; j++)
        for (size_t k = 0; k < tb->M; k++)
            for (int i = 0; i < 3; i++) {
                double v = tb->f[j * n3 + 3 * k + i] / (double)tb->ns;
                F[i] += v;
                Fc[3 * (k / Mc) + (size_t)i] += v;
            }
    /* the pumping direction: the mean force along the wall (all cilia's) */
    double fn = F[0] * n[0] + F[1] * n[1] + F[2] * n[2];
    double e[3] = { F[0] - fn * n[0], F[1] - fn * n[1], F[2] - fn * n[2] };
    double le = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    if (!(le > 0)) {
        fprintf(log, "cilium sim: pumping: no mean force along the wall\n");
        free(Fc);
        return 1;
    }
    for (int i = 0; i < 3; i++)
        e[i] /= le;
    double Qb = blake_mean(fs, tb, 0, tb->M, e);
    /* the check: both ways on (at most) 16 of the samples, through a half-plane 3 lengths
     * downstream of the base farthest along e */
    double far = 0.0;
    for (size_t c = 0; r->m->n_cilia >= 1 && c < K; c++) {
        double b = r->m->cilia[c].base[0] * e[0] + r->m->cilia[c].base[1] * e[1];
        far = c == 0 ? b : fmax(far, b);
    }
    size_t nc = tb->ns < 16 ? tb->ns : 16;
    double xc = far + 3 * fs->L, c[3] = { xc * e[0], xc * e[1], xc * e[2] }, qb = 0, qi = 0;
    for (size_t s = 0; s < nc; s++) {
        size_t j = s * tb->ns / nc;
        qb += flow_flux_blake(&fs->fluid, tb->M, tb->y + j * n3, tb->f + j * n3, e) / (double)nc;
        qi += flow_flux_integrated(&fs->fluid, tb->M, tb->y + j * n3, tb->f + j * n3, e, c, 6) /
              (double)nc;
    }
    /* powers: the input M_act dtheta0 and the dissipation D, per cilium and in total */
    double P = 0.0, D = 0.0;
    double *Pc = calloc(2 * K, sizeof(double)), *Dc = Pc ? Pc + K : NULL;
    if (!Pc) {
        free(Fc);
        fprintf(log, "cilium sim: pumping: out of memory\n");
        return 1;
    }
    for (size_t j = 0; j < tb->ns; j++)
        for (size_t k = 0; k < K; k++) {
            const double *row = rec->cil + 2 * (j * K + k);
            Pc[k] += row[0] / (double)tb->ns;
            Dc[k] += row[1] / (double)tb->ns;
        }
    for (size_t k = 0; k < K; k++) {
        P += Pc[k];
        D += Dc[k];
    }
    double eff = efficiency_of(fs, Qb, P);
    /* per cilium: the mean cilium pumps Q / K for P / K, efficiency eff / K */
    double Qpc = Qb / (double)K, effpc = efficiency_of(fs, Qpc, P / (double)K);
    cJSON_AddItemToObject(js, "direction", cJSON_CreateDoubleArray(e, 3));
    cJSON_AddNumberToObject(js, "flux", Qb);
    double qh[2], qabs;
    blake_halves(fs, tb, e, qh, &qabs);
    double gap = fabs(qh[0] - qh[1]), spread = gap / fmax(fabs(Qb), 1e-300);
    if (isfinite(gap)) {
        cJSON *sp = cJSON_AddObjectToObject(js, "flux_sampling");
        cJSON_AddNumberToObject(sp, "samples", (double)tb->ns);
        cJSON_AddNumberToObject(sp, "even_samples", qh[0]);
        cJSON_AddNumberToObject(sp, "odd_samples", qh[1]);
        cJSON_AddNumberToObject(sp, "relative_spread", spread);
        cJSON_AddNumberToObject(sp, "mean_abs_flux", qabs);
        cJSON_AddStringToObject(sp, "meaning",
                                "the flux's period mean over the even and the odd samples alone: "
                                "their difference relative to flux indicates the sampling's "
                                "error of flux; mean_abs_flux the mean of |instantaneous flux| "
                                "(docs/flow.md section 4)");
        /* (a mean near zero, as of a symmetric beat, is judged against the instantaneous
         * flux's size instead) */
        if (spread > 0.05 && gap > 1e-6 * qabs) {
            char w[300];
            snprintf(w, sizeof w,
                     "pumping: the flux's period mean over the even and the odd samples differ by "
                     "%.1f %%: the %zu samples a period do not resolve it (raise "
                     "run.samples_per_period)",
                     100 * spread, tb->ns);
            cJSON_AddItemToArray(warn, cJSON_CreateString(w));
        }
    }
    cJSON *ck = cJSON_AddObjectToObject(js, "flux_check");
    cJSON_AddNumberToObject(ck, "samples", (double)nc);
    cJSON_AddNumberToObject(ck, "position", xc);
    cJSON_AddNumberToObject(ck, "blake", qb);
    cJSON_AddNumberToObject(ck, "integrated", qi);
    cJSON_AddNumberToObject(ck, "relative_difference", fabs(qi - qb) / fmax(fabs(qb), 1e-300));
    cJSON_AddItemToObject(js, "net_force", cJSON_CreateDoubleArray(F, 3));
    cJSON_AddNumberToObject(js, "power_mean", P);
    cJSON_AddNumberToObject(js, "dissipation_mean", D);
    add_finite(js, "efficiency", eff);
    cJSON_AddStringToObject(js, "efficiency_definition",
                            "mu Q^2 / (P L^3): Q the mean flux, P the mean input power, L the "
                            "filament's length; flux squared over power as in Osterman & Vilfan "
                            "2011, whose normalisation and optimum were not checked (docs/flow.md "
                            "section 4)");
    cJSON_AddNumberToObject(met, "pump_flux", Qb);
    add_finite(met, "pump_efficiency", eff);
    cJSON_AddNumberToObject(met, "pump_power", P);
    int rc = 0;
    if (r->m->n_cilia >= 1) {
        cJSON_AddNumberToObject(js, "cilia", (double)K);
        cJSON_AddNumberToObject(js, "flux_per_cilium", Qpc);
        add_finite(js, "efficiency_per_cilium", effpc);
        cJSON_AddStringToObject(js, "per_cilium_definition",
                                "the mean cilium: flux Q / K, power P / K, efficiency "
                                "mu (Q/K)^2 / ((P/K) L^3) = efficiency / K; each cilium's own in "
                                "per_cilium and pumping_cilia.csv (Blake's flux of its forces)");
        cJSON_AddNumberToObject(met, "pump_flux_per_cilium", Qpc);
        add_finite(met, "pump_efficiency_per_cilium", effpc);
        cJSON *arr = cJSON_AddArrayToObject(js, "per_cilium");
        FILE *f = csv(od, "pumping_cilia.csv",
                      "cilium,x,y,flux,force_x,force_y,force_z,power,dissipation,efficiency");
        for (size_t k = 0; k < K; k++) {
            double q = blake_mean(fs, tb, k * Mc, Mc, e), ek = efficiency_of(fs, q, Pc[k]);
            cJSON *o = cJSON_CreateObject();
            cJSON_AddNumberToObject(o, "flux", q);
            cJSON_AddItemToObject(o, "net_force", cJSON_CreateDoubleArray(Fc + 3 * k, 3));
            cJSON_AddNumberToObject(o, "power_mean", Pc[k]);
            cJSON_AddNumberToObject(o, "dissipation_mean", Dc[k]);
            add_finite(o, "efficiency", ek);
            cJSON_AddItemToArray(arr, o);
            if (f)
                fprintf(f, "%zu,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g\n", k,
                        r->m->cilia[k].base[0], r->m->cilia[k].base[1], q, Fc[3 * k], Fc[3 * k + 1],
                        Fc[3 * k + 2], Pc[k], Dc[k], ek);
        }
        if (out_close(od, f, "pumping_cilia.csv"))
            rc = 1;
    }
    free(Pc);
    free(Fc);
    return rc;
}

int flow_report_write(flow_report *r, out_dir *od, cJSON *sum, cJSON *met, cJSON *warn, FILE *log)
{
    if (r->rec.failed || r->rec.complete == 0) {
        char w[300];
        snprintf(w, sizeof w, "flow outputs: %s",
                 r->rec.failed ? r->rec.err : "no complete period recorded");
        cJSON_AddItemToArray(warn, cJSON_CreateString(w)); /* printed with the others */
        return 1;
    }
    const flow_setup *fs = &r->fs;
    cJSON *fl = cJSON_AddObjectToObject(sum, "flow");
    int several = r->m->n_cilia >= 1;
    cJSON_AddStringToObject(
        fl, "coupling",
        fs->consistent
            ? (several ? "consistent: the coupled Stokeslet forces that move all the cilia"
                       : "consistent: the Stokeslet forces that move the filament")
            : (several ? "one-way: each cilium's RFT local drag put into the fluid as Stokeslets "
                         "(no cilium feels this flow; they do not interact)"
                       : "one-way: RFT's local drag put into the fluid as Stokeslets "
                         "(the filament does not feel this flow)"));
    if (several)
        cJSON_AddNumberToObject(fl, "cilia", (double)r->rec.K);
    cJSON_AddNumberToObject(fl, "regularisation", fs->fluid.eps);
    cJSON_AddNumberToObject(fl, "viscosity", fs->fluid.mu);
    cJSON_AddStringToObject(fl, "boundary",
                            fs->fluid.kind == FLOW_B_WALL   ? "wall"
                            : fs->fluid.kind == FLOW_B_FREE ? "free_surface"
                                                            : "none");
    if (fs->boundary_one_way)
        cJSON_AddStringToObject(fl, "boundary_coupling",
                                "one-way: the flow sees it, the filament's beat does not");
    cJSON_AddNumberToObject(fl, "points", (double)r->rec.last.M);
    cJSON_AddNumberToObject(fl, "samples_per_period", (double)r->rec.last.ns);
    cJSON_AddNumberToObject(fl, "period_start", r->rec.last.t0);
    int rc = 0;
    if (fs->field && write_field(r, od, fl, log))
        rc = 1;
    if (fs->tracers && write_tracers(r, od, cJSON_AddObjectToObject(sum, "tracers"), met, log))
        rc = 1;
    if (fs->pumping &&
        write_pumping(r, od, cJSON_AddObjectToObject(sum, "pumping"), met, warn, log))
        rc = 1;
    return rc;
}
