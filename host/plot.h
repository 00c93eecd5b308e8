/* plot.h: PLplot helpers for the host's PNGs (cairo driver memcairo, encoded by libpng): opening a
 * page and a colour bar, shared by every report, and `cilium sim`'s outputs: the waveform overlay
 * (filament shapes over the last period) and the curvature kymograph kappa(s, t) over the last
 * period.
 *
 * Contract: plot_series keeps the most recent samples_per_period samples (a ring) of joint
 * positions and curvatures; owned by the caller (plot_series_new/_free). PLplot is not
 * thread-safe: call plot_series_write from one thread. */
#ifndef CILIUM_PLOT_H
#define CILIUM_PLOT_H

#include "sim.h"

#include <stddef.h>

/* The units of a scene's axes, from the scene schema's unit columns (scene_schema.h): length
 * as filament.length's ("m" / "L"), time as actuation.period's ("s" / "1/omega", written
 * "1/#gw" in PLplot's text escapes), curvature 1/length. */
typedef struct {
    char length[16], time[16], curvature[20];
} plot_units;

void plot_units_of(int si, plot_units *u);

/* An axis label "QUANTITY (UNIT)" into buf[cap]; returns buf. */
const char *plot_label(char *buf, size_t cap, const char *quantity, const char *unit);

/* A PNG page rendered in memory (PLplot's memcairo into an RGB raster of width x height pixels,
 * white background, colour 15 black and selected for axes and labels), encoded and written,
 * checked, by plot_page_close: 0, or -1 with err naming the file (no memory, cannot encode,
 * cannot write). Every PNG goes through it: PLplot itself does not report a failed write. The
 * encoding is libpng's at zlib level 1 without row filters (pngcairo's libpng defaults,
 * level 6 and a search over five filters per row, cost about twice the simulation of a rig
 * period, docs/speed.md section 5.2); the pixels are the same. */
typedef struct {
    char path[4096];
    unsigned char *rgb; /* [height][width][3] */
    int width, height;
} plot_page;

void plot_page_open(plot_page *pg, const char *path, int width, int height);
int plot_page_close(plot_page *pg, char *err, size_t errlen);

/* A diverging blue-white-red cmap1: white at the middle (0 of a symmetric range). */
void plot_cmap_diverging(void);

/* A colour bar of the current cmap1 from lo to hi, labelled, at the right of the page (keep
 * the plot's viewport right edge at or below 0.84). The label goes below the bar, or, when
 * longer than 16 characters (it would run off the page), along its right side. */
void plot_colorbar(double lo, double hi, const char *label);

/* The power of ten that brings values up to max_abs into [1, 1000) for printing (0 when they
 * already are, or max_abs is 0 or not finite): a map's cells and bar then show v / 10^e, and
 * the label says so. */
int plot_scale_exponent(double max_abs);

typedef struct plot_series plot_series;

plot_series *plot_series_new(const sim_model *m);
void plot_series_free(plot_series *p);

/* Add a sample: x, y [N+1] joint positions, alpha [N-1] joint angles. */
void plot_series_add(plot_series *p, const sim_model *m, double t, const double *x, const double *y,
                     const double *alpha);

/* The scene's units for the axis labels (plot_units_of): 1 SI, 0 dimensionless (the
 * default). */
void plot_series_set_si(plot_series *p, int si);

/* Write DIR/waveform.png and DIR/kymograph.png. Returns 0 or -1 with a message naming the
 * file. The waveform's curves are coloured by their time (the colour bar); the kymograph's
 * colours span -max..+max |kappa| like its colour bar, white at kappa = 0. */
int plot_series_write(const plot_series *p, const sim_model *m, const char *dir, char *err,
                      size_t errlen);

/* Curves y_k(x_k) for k < n (len[k] points each) in one PNG at path (800 x 600): each a line
 * in its own colour and line style (solid, dashed, dotted, ...), the labels in a legend at the
 * top left, axis labels and a title (either may be ""); equal: the same scale on both axes
 * (paths in a plane). Returns 0, or -1 with err naming the file (nothing finite to draw, or
 * the PNG not written). */
int plot_curves_write(const char *path, int n, const double *const *x, const double *const *y,
                      const int *len, const char *const *labels, const char *xlabel,
                      const char *ylabel, const char *title, int equal, char *err, size_t errlen);

#endif
