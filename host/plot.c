/* plot.c: PLplot helpers (see plot.h). */
#include "plot.h"

#include "out.h"
#include "scene_schema.h"

#include <math.h>
#include <plplot/plplot.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct plot_series {
    size_t N;
    int si;               /* axis units: SI or dimensionless */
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

/* A unit of the schema in PLplot's text: omega as the Greek letter. */
static void unit_text(char *buf, size_t cap, const char *unit)
{
    const char *w = strstr(unit, "omega");
    if (w)
        snprintf(buf, cap, "%.*s#gw%s", (int)(w - unit), unit, w + 5);
    else
        snprintf(buf, cap, "%s", unit);
}

void plot_units_of(int si, plot_units *u)
{
    const scene_key *len = scene_schema_find("filament.length");
    const scene_key *per = scene_schema_find("actuation.period");
    unit_text(u->length, sizeof u->length, len ? (si ? len->unit_si : len->unit_dim) : "?");
    unit_text(u->time, sizeof u->time, per ? (si ? per->unit_si : per->unit_dim) : "?");
    snprintf(u->curvature, sizeof u->curvature, "1/%s", u->length);
}

const char *plot_label(char *buf, size_t cap, const char *quantity, const char *unit)
{
    snprintf(buf, cap, "%s (%s)", quantity, unit);
    return buf;
}

void plot_page_open(plot_page *pg, const char *path, int width, int height)
{
    snprintf(pg->path, sizeof pg->path, "%s", path);
    pg->width = width;
    pg->height = height;
    /* memcairo draws over the raster it is given: start from white */
    pg->rgb = malloc((size_t)width * (size_t)height * 3);
    if (pg->rgb)
        memset(pg->rgb, 255, (size_t)width * (size_t)height * 3);
    static unsigned char dummy[3 * 4 * 4]; /* no memory: draw into a tiny page, report at close */
    plsdev("memcairo");
    plsmem(pg->rgb ? width : 4, pg->rgb ? height : 4, pg->rgb ? pg->rgb : dummy);
    plscolbg(255, 255, 255);
    plinit();
    plscol0(15, 0, 0, 0);
    plcol0(15);
}

/* libpng's output into a growing buffer */
typedef struct {
    unsigned char *p;
    size_t len, cap;
    int oom;
} png_mem;

static void png_mem_write(png_structp png, png_bytep data, png_size_t n)
{
    png_mem *m = png_get_io_ptr(png);
    if (m->oom)
        return;
    if (m->len + n > m->cap) {
        size_t cap = m->cap ? m->cap : 65536;
        while (cap < m->len + n)
            cap *= 2;
        unsigned char *q = realloc(m->p, cap);
        if (!q) {
            m->oom = 1;
            return;
        }
        m->p = q;
        m->cap = cap;
    }
    memcpy(m->p + m->len, data, n);
    m->len += n;
}

static void png_mem_flush(png_structp png)
{
    (void)png;
}

/* The raster as a PNG (8-bit RGB) into *m; 0, or -1 (libpng's error, no memory). */
static int png_encode(const plot_page *pg, png_mem *m)
{
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    if (!info) {
        png_destroy_write_struct(&png, NULL);
        return -1;
    }
    if (setjmp(png_jmpbuf(png))) { /* libpng's errors end here */
        png_destroy_write_struct(&png, &info);
        return -1;
    }
    png_set_write_fn(png, m, png_mem_write, png_mem_flush);
    png_set_compression_level(png, 1);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
    png_set_IHDR(png, info, (png_uint_32)pg->width, (png_uint_32)pg->height, 8, PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_BASE, PNG_FILTER_TYPE_BASE);
    png_write_info(png, info);
    for (int y = 0; y < pg->height; y++)
        png_write_row(png, pg->rgb + (size_t)y * (size_t)pg->width * 3);
    png_write_end(png, NULL);
    png_destroy_write_struct(&png, &info);
    return m->oom ? -1 : 0;
}

int plot_page_close(plot_page *pg, char *err, size_t errlen)
{
    plend(); /* memcairo copies the drawing into the raster here */
    png_mem m = { NULL, 0, 0, 0 };
    int rc = 0;
    if (!pg->rgb || png_encode(pg, &m)) {
        snprintf(err, errlen, "%s: the plot was not rendered (out of memory?)", pg->path);
        rc = -1;
    } else {
        rc = out_write_path(pg->path, m.p, m.len, err, errlen);
    }
    free(m.p);
    free(pg->rgb);
    pg->rgb = NULL;
    return rc;
}

void plot_cmap_diverging(void)
{
    static const double pos[] = { 0.0, 0.5, 1.0 }, r[] = { 0.13, 1.0, 0.70 },
                        g[] = { 0.30, 1.0, 0.09 }, b[] = { 0.68, 1.0, 0.17 };
    plscmap1n(256);
    plscmap1l(1, 3, pos, r, g, b, NULL);
}

void plot_series_set_si(plot_series *p, int si)
{
    if (p)
        p->si = si;
}

int plot_scale_exponent(double max_abs)
{
    if (!(max_abs > 0.0) || !isfinite(max_abs) || (max_abs >= 1.0 && max_abs < 1000.0))
        return 0;
    return (int)floor(log10(max_abs));
}

void plot_colorbar(double lo, double hi, const char *label)
{
    if (!(hi > lo))
        return;
    PLFLT cw, ch;
    PLINT lopt = strlen(label) > 16 ? PL_COLORBAR_LABEL_RIGHT : PL_COLORBAR_LABEL_BOTTOM, nv = 2;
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

/* A page for dir/name; 0, or -1 when the path does not fit. */
static int start(plot_page *pg, const char *dir, const char *name, char *err, size_t errlen)
{
    char path[4096];
    int k = snprintf(path, sizeof path, "%s/%s", dir, name);
    if (k < 0 || (size_t)k >= sizeof path) {
        snprintf(err, errlen, "%.200s.../%s: path too long", dir, name);
        return -1;
    }
    plot_page_open(pg, path, 900, 700);
    return 0;
}

int plot_series_write(const plot_series *p, const sim_model *m, const char *dir, char *err,
                      size_t errlen)
{
    size_t N = p->N;
    if (p->count < 2 || N < 2) {
        snprintf(err, errlen, "too few samples or joints to plot");
        return -1;
    }
    plot_units u;
    plot_units_of(p->si, &u);
    char xl[64], yl[64], tl[64], kl[64];
    plot_label(xl, sizeof xl, "x", u.length);
    plot_label(yl, sizeof yl, "y", u.length);
    plot_label(tl, sizeof tl, "t", u.time);
    plot_label(kl, sizeof kl, "#gk", u.curvature);
    double t0 = p->t[ring(p, 0)], t1 = p->t[ring(p, p->count - 1)];

    /* waveform: every shape of the last period, equal axes, coloured by time (the bar) */
    double lo = 0, hi = 0;
    for (int j = 0; j < p->count; j++) {
        const double *xy = p->xy + ring(p, j) * 2 * (N + 1);
        for (size_t k = 0; k < 2 * (N + 1); k++) {
            lo = fmin(lo, xy[k]);
            hi = fmax(hi, xy[k]);
        }
    }
    double pad = 0.05 * (hi - lo + 1e-12);
    plot_page pg;
    if (start(&pg, dir, "waveform.png", err, errlen))
        return -1;
    static const double pos[] = { 0.0, 0.25, 0.5, 0.75, 1.0 },
                        r[] = { 0.27, 0.23, 0.13, 0.37, 0.99 },
                        g[] = { 0.00, 0.32, 0.57, 0.79, 0.91 },
                        b[] = { 0.33, 0.55, 0.55, 0.36, 0.14 }; /* dark violet to yellow */
    plscmap1n(256);
    plscmap1l(1, 5, pos, r, g, b, NULL);
    pladv(0);
    plvpas(0.1, 0.74, 0.1, 0.9, 1.0); /* square: equal scales on the equal ranges */
    plwind(lo - pad, hi + pad, lo - pad, hi + pad);
    plbox("bcnst", 0, 0, "bcnstv", 0, 0);
    pllab(xl, yl, "waveform over the last period, coloured by time");
    int stride = p->count > 40 ? p->count / 40 : 1;
    for (int j = 0; j < p->count; j += stride) {
        const double *xy = p->xy + ring(p, j) * 2 * (N + 1);
        plcol1(t1 > t0 ? (p->t[ring(p, j)] - t0) / (t1 - t0) : 0.0);
        plline((PLINT)(N + 1), xy, xy + N + 1);
    }
    plot_colorbar(t0, t1, tl);
    if (plot_page_close(&pg, err, errlen))
        return -1;

    /* kymograph: kappa over (t, s), image columns t, rows s; the colours span -kmax..kmax, as
     * the colour bar says (plimagefr's value range; plimage would stretch min..max) */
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
    /* cell edges: time samples equally spaced; joints at s_i / L, edges half-way between */
    double L = 0.0;
    for (size_t k = 0; k < N; k++)
        L += m->h[k];
    double *xg = malloc(((size_t)p->count + 1 + nj + 1) * sizeof *xg), *yg = xg + p->count + 1;
    if (!xg) {
        free(rows);
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    double dt = p->count > 1 ? (t1 - t0) / (p->count - 1) : 1.0;
    for (int j = 0; j <= p->count; j++)
        xg[j] = t0 + (j - 0.5) * dt;
    /* joint i sits at p_i = (h_0 + ... + h_i) / L; its cell spans half-way to its neighbours
     * (the end cells as wide as their neighbour gap) */
    double sprev = 0.0, sp = 0.0;
    for (size_t i = 0; i < nj; i++) {
        sprev = sp;
        sp += m->h[i] / L;
        if (i > 0)
            yg[i] = 0.5 * (sprev + sp);
    }
    double first = m->h[0] / L, gap0 = nj > 1 ? m->h[1] / L : first;
    double gapn = nj > 1 ? sp - sprev : first;
    yg[0] = first - 0.5 * gap0;
    yg[nj] = sp + 0.5 * gapn;
    if (start(&pg, dir, "kymograph.png", err, errlen)) {
        free(rows);
        free(xg);
        return -1;
    }
    plot_cmap_diverging();
    pladv(0);
    plvpor(0.1, 0.74, 0.1, 0.9);
    plwind(xg[0], xg[p->count], yg[0], yg[nj]);
    char sl[64];
    plot_label(sl, sizeof sl, "arc length s of the joints, base to tip", "L");
    pllab(tl, sl, "curvature #gk(s, t), last period");
    PLcGrid grid = { xg, yg, NULL, p->count + 1, (PLINT)nj + 1, 0 };
    plimagefr((PLFLT_MATRIX)rows, p->count, (PLINT)nj, xg[0], xg[p->count], yg[0], yg[nj], -kmax,
              kmax, -kmax, kmax, pltr1, &grid);
    plcol0(15);
    plbox("bcnst", 0, 0, "bcnstv", 0, 0);
    plot_colorbar(-kmax, kmax, kl);
    free(rows);
    free(xg);
    return plot_page_close(&pg, err, errlen);
}

int plot_curves_write(const char *path, int n, const double *const *x, const double *const *y,
                      const int *len, const char *const *labels, const char *xlabel,
                      const char *ylabel, const char *title, int equal, char *err, size_t errlen)
{
    enum { MAXC = 16 };
    double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY;
    for (int k = 0; k < n; k++)
        for (int i = 0; i < len[k]; i++)
            if (isfinite(x[k][i]) && isfinite(y[k][i])) {
                xlo = fmin(xlo, x[k][i]);
                xhi = fmax(xhi, x[k][i]);
                ylo = fmin(ylo, y[k][i]);
                yhi = fmax(yhi, y[k][i]);
            }
    if (n < 1 || n > MAXC || !(xhi >= xlo) || !(yhi >= ylo)) {
        snprintf(err, errlen, "%s: nothing finite to draw (%d curves, at most %d)", path, n, MAXC);
        return -1;
    }
    double xpad = xhi > xlo ? 0.05 * (xhi - xlo) : 0.05 * fabs(xhi) + 1e-12;
    double ypad = yhi > ylo ? 0.05 * (yhi - ylo) : 0.05 * fabs(yhi) + 1e-12;
    if (equal) { /* the same scale: pad the shorter side to the longer one's span */
        double w = xhi - xlo + 2 * xpad, h = yhi - ylo + 2 * ypad;
        if (w > h)
            ypad += (w - h) / 2;
        else
            xpad += (h - w) / 2;
    }
    double head = 0.07 * (double)n * (yhi - ylo + 2 * ypad); /* room for the legend */
    plot_page pg;
    plot_page_open(&pg, path, 800, 600);
    plschr(0, 0.9);
    plenv(xlo - xpad, xhi + xpad, ylo - ypad, yhi + ypad + head, equal ? 1 : 0, 0);
    pllab(xlabel ? xlabel : "", ylabel ? ylabel : "", title ? title : "");
    static const PLINT palette[] = { 15, 1, 9, 3, 8, 13, 10, 12 };
    const char *names[MAXC];
    PLINT opts[MAXC], lcol[MAXC], lsty[MAXC], tcol[MAXC];
    PLFLT lwid[MAXC];
    for (int k = 0; k < n; k++) {
        lcol[k] = palette[k % 8];
        lsty[k] = 1 + k % 8;
        lwid[k] = 2.0;
        tcol[k] = 15;
        opts[k] = PL_LEGEND_LINE;
        names[k] = labels && labels[k] ? labels[k] : "";
        plcol0(lcol[k]);
        pllsty(lsty[k]);
        plwidth(lwid[k]);
        plline(len[k], x[k], y[k]);
    }
    pllsty(1);
    plwidth(1.0);
    plcol0(15);
    PLFLT lw, lh;
    pllegend(&lw, &lh, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
             PL_POSITION_TOP | PL_POSITION_LEFT | PL_POSITION_INSIDE, 0.02, 0.02, 0.1, 0, 15, 1, 0,
             0, n, opts, 1.0, 0.8, 2.0, 0.0, tcol, names, NULL, NULL, NULL, NULL, lcol, lsty, lwid,
             NULL, NULL, NULL, NULL);
    return plot_page_close(&pg, err, errlen);
}
