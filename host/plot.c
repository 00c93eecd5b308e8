/* plot.c: PLplot helpers (see plot.h). */
#include "plot.h"

#include <math.h>
#include <plplot/plplot.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct plot_series {
    size_t N;
    int cap, count, head; /* ring of cap samples */
    double *t;            /* [cap] */
    double *xy;           /* [cap][2(N+1)] */
    double *kappa;        /* [cap][N-1] */
};

plot_series *plot_series_new(const sim_model *m)
{
    size_t N = m->fil.n_links;
    int cap = m->samples_per_period;
    plot_series *p = calloc(1, sizeof *p);
    if (!p)
        return NULL;
    p->N = N;
    p->cap = cap;
    p->t = calloc((size_t)cap * (1 + 2 * (N + 1) + N), sizeof(double));
    if (!p->t) {
        free(p);
        return NULL;
    }
    p->xy = p->t + cap;
    p->kappa = p->xy + (size_t)cap * 2 * (N + 1);
    return p;
}

void plot_series_free(plot_series *p)
{
    if (!p)
        return;
    free(p->t);
    free(p);
}

void plot_series_add(plot_series *p, const sim_model *m, double t, const double *x, const double *y,
                     const double *alpha)
{
    if (!p)
        return;
    size_t N = p->N, s = (size_t)p->head;
    p->t[s] = t;
    for (size_t k = 0; k <= N; k++) {
        p->xy[s * 2 * (N + 1) + k] = x[k];
        p->xy[s * 2 * (N + 1) + N + 1 + k] = y[k];
    }
    for (size_t i = 0; i + 1 < N; i++)
        p->kappa[s * N + i] = alpha[i] / fil_joint_length(&m->fil, i);
    p->head = (p->head + 1) % p->cap;
    if (p->count < p->cap)
        p->count++;
}

/* Ring index of the j-th oldest sample. */
static size_t ring(const plot_series *p, int j)
{
    return (size_t)((p->head - p->count + j + 2 * p->cap) % p->cap);
}

void plot_open(const char *path, int width, int height)
{
    plsdev("pngcairo");
    plsfnam(path);
    plspage(0, 0, width, height, 0, 0);
    plscolbg(255, 255, 255);
    plinit();
    plscol0(15, 0, 0, 0); /* colour 15 black, for axes and labels on the white background */
    plcol0(15);
}

void plot_colorbar(double lo, double hi, const char *label)
{
    if (!(hi > lo))
        return;
    PLFLT cw, ch;
    PLINT lopt = PL_COLORBAR_LABEL_BOTTOM, nv = 2;
    const char *labels[] = { label }, *aopts[] = { "bcvtm" };
    PLFLT vals[2] = { lo, hi }, *rows[1] = { vals };
    PLFLT ticks = 0;
    PLINT sub = 0;
    plcol0(15);
    plcolorbar(&cw, &ch, PL_COLORBAR_GRADIENT,
               PL_POSITION_RIGHT | PL_POSITION_OUTSIDE | PL_POSITION_VIEWPORT, 0.04, 0.0, 0.04,
               0.76, 0, 1, 1, 0.0, 0.0, 0, 0.0, 1, &lopt, labels, 1, aopts, &ticks, &sub, &nv,
               (PLFLT_MATRIX)rows);
}

static void start(const char *dir, const char *name)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    plot_open(path, 900, 700);
}

int plot_series_write(const plot_series *p, const sim_model *m, const char *dir, char *err,
                      size_t errlen)
{
    size_t N = p->N;
    if (p->count < 2 || N < 2) {
        snprintf(err, errlen, "too few samples or joints to plot");
        return -1;
    }
    /* waveform: every shape of the last period, equal axes */
    double lo = 0, hi = 0;
    for (int j = 0; j < p->count; j++) {
        const double *xy = p->xy + ring(p, j) * 2 * (N + 1);
        for (size_t k = 0; k < 2 * (N + 1); k++) {
            lo = fmin(lo, xy[k]);
            hi = fmax(hi, xy[k]);
        }
    }
    double pad = 0.05 * (hi - lo + 1e-12);
    start(dir, "waveform.png");
    plenv(lo - pad, hi + pad, lo - pad, hi + pad, 1, 0);
    pllab("x", "y", "waveform over the last period");
    plcol0(15);
    int stride = p->count > 40 ? p->count / 40 : 1;
    for (int j = 0; j < p->count; j += stride) {
        const double *xy = p->xy + ring(p, j) * 2 * (N + 1);
        plcol0(1 + (j / stride) % 14);
        plline((PLINT)(N + 1), xy, xy + N + 1);
    }
    plend();

    /* kymograph: kappa over (t, s), image columns t, rows s */
    size_t nj = N - 1;
    double **rows = malloc((size_t)p->count * sizeof *rows);
    if (!rows) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    double kmax = 1e-300;
    for (int j = 0; j < p->count; j++) {
        rows[j] = p->kappa + ring(p, j) * N;
        for (size_t i = 0; i < nj; i++)
            kmax = fmax(kmax, fabs(rows[j][i]));
    }
    double L = 0.0;
    for (size_t k = 0; k < N; k++)
        L += m->h[k];
    double t0 = p->t[ring(p, 0)], t1 = p->t[ring(p, p->count - 1)];
    start(dir, "kymograph.png");
    pladv(0);
    plvpor(0.1, 0.82, 0.1, 0.9);
    plwind(t0, t1, 0.0, 1.0);
    plbox("bcnst", 0, 0, "bcnstv", 0, 0);
    pllab("t", "s / L", "curvature kappa(s, t), last period");
    plimage((PLFLT_MATRIX)rows, p->count, (PLINT)nj, t0, t1, m->h[0] / L, 1.0 - m->h[N - 1] / L,
            -kmax, kmax, t0, t1, m->h[0] / L, 1.0 - m->h[N - 1] / L);
    plot_colorbar(-kmax, kmax, "kappa");
    plend();
    free(rows);
    return 0;
}
