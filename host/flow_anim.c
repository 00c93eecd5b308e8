/* flow_anim.c: the beat and its tracers as an animated GIF (see flow_anim.h). */
#include "flow_anim.h"

#include <gif_lib.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    unsigned char *buf;
    size_t len, cap;
    int failed;
} membuf;

static int write_mem(GifFileType *g, const GifByteType *data, int n)
{
    membuf *m = g->UserData;
    if (m->failed || n < 0)
        return 0;
    if (m->len + (size_t)n > m->cap) {
        size_t cap = m->cap ? 2 * m->cap : 65536;
        while (cap < m->len + (size_t)n)
            cap *= 2;
        unsigned char *nb = realloc(m->buf, cap);
        if (!nb) {
            m->failed = 1;
            return 0;
        }
        m->buf = nb;
        m->cap = cap;
    }
    memcpy(m->buf + m->len, data, (size_t)n);
    m->len += (size_t)n;
    return n;
}

enum { C_BLACK = 0, C_WHITE = 1, C_STREAK = 2, C_FIL = 3 };

typedef struct {
    unsigned char *px;
    int w, h;
    double x0, y0, s; /* pixel = (x - x0) * s */
} raster;

static void dot(raster *r, double x, double y, int rad, unsigned char c)
{
    int cx = (int)lround((x - r->x0) * r->s), cy = r->h - 1 - (int)lround((y - r->y0) * r->s);
    for (int dy = -rad; dy <= rad; dy++)
        for (int dx = -rad; dx <= rad; dx++) {
            int px = cx + dx, py = cy + dy;
            if (px >= 0 && px < r->w && py >= 0 && py < r->h)
                r->px[py * r->w + px] = c;
        }
}

static void segment(raster *r, double xa, double ya, double xb, double yb, int rad, unsigned char c)
{
    double len = hypot(xb - xa, yb - ya) * r->s;
    int n = (int)ceil(len) + 1;
    for (int k = 0; k <= n; k++) {
        double t = (double)k / n;
        dot(r, xa + t * (xb - xa), ya + t * (yb - ya), rad, c);
    }
}

static int fail(char *err, size_t errlen, const char *what, int code)
{
    snprintf(err, errlen, "animation: %s%s%s", what, code ? ": " : "",
             code ? GifErrorString(code) : "");
    return -1;
}

int flow_anim_gif(size_t nf, size_t P, const double *xs, size_t M, size_t Mc, const double *fy,
                  int width, int delay_cs, unsigned char **gif, size_t *len, char *err,
                  size_t errlen)
{
    *gif = NULL;
    *len = 0;
    if (nf == 0)
        return fail(err, errlen, "no frames", 0);
    if (Mc == 0 || M % Mc)
        return fail(err, errlen, "the filaments' points are not whole filaments", 0);
    /* the window: every tracer position and filament point, square, 5 % margin */
    double lo[2] = { 1e300, 1e300 }, hi[2] = { -1e300, -1e300 };
    for (size_t f = 0; f < nf; f++) {
        for (size_t p = 0; p < P; p++)
            for (int i = 0; i < 2; i++) {
                lo[i] = fmin(lo[i], xs[f * 3 * P + 3 * p + i]);
                hi[i] = fmax(hi[i], xs[f * 3 * P + 3 * p + i]);
            }
        for (size_t k = 0; k < M; k++)
            for (int i = 0; i < 2; i++) {
                lo[i] = fmin(lo[i], fy[f * 3 * M + 3 * k + i]);
                hi[i] = fmax(hi[i], fy[f * 3 * M + 3 * k + i]);
            }
    }
    double span = fmax(hi[0] - lo[0], hi[1] - lo[1]) * 1.1 + 1e-300;
    raster r = { NULL,
                 width,
                 width,
                 0.5 * (lo[0] + hi[0]) - 0.5 * span,
                 0.5 * (lo[1] + hi[1]) - 0.5 * span,
                 (width - 1) / span };
    unsigned char *streak = calloc(2 * (size_t)width * (size_t)width, 1);
    if (!streak)
        return fail(err, errlen, "out of memory", 0);
    r.px = streak + (size_t)width * (size_t)width;
    GifColorType colors[4] = {
        { 0, 0, 0 }, { 255, 255, 255 }, { 110, 110, 110 }, { 240, 200, 40 }
    };
    ColorMapObject *cm = GifMakeMapObject(4, colors);
    membuf mb = { NULL, 0, 0, 0 };
    int code = 0;
    GifFileType *g = cm ? EGifOpen(&mb, write_mem, &code) : NULL;
    if (!g) {
        GifFreeMapObject(cm);
        free(streak);
        return fail(err, errlen, "cannot start the GIF", code);
    }
    EGifSetGifVersion(g, true);
    int bad = EGifPutScreenDesc(g, width, width, 2, C_BLACK, cm) != GIF_OK;
    /* loop forever (the NETSCAPE2.0 application extension) */
    static const GifByteType loop[3] = { 1, 0, 0 };
    bad = bad || EGifPutExtensionLeader(g, APPLICATION_EXT_FUNC_CODE) != GIF_OK ||
          EGifPutExtensionBlock(g, 11, "NETSCAPE2.0") != GIF_OK ||
          EGifPutExtensionBlock(g, 3, loop) != GIF_OK || EGifPutExtensionTrailer(g) != GIF_OK;
    GraphicsControlBlock gcb = { DISPOSAL_UNSPECIFIED, false, delay_cs, NO_TRANSPARENT_COLOR };
    GifByteType ext[4];
    size_t ne = EGifGCBToExtension(&gcb, ext);
    for (size_t f = 0; f < nf && !bad; f++) {
        /* the streaks accumulate in their own layer; each frame starts from it */
        raster s = r;
        s.px = streak;
        for (size_t p = 0; p < P && f > 0; p++) {
            const double *a = xs + (f - 1) * 3 * P + 3 * p, *b = xs + f * 3 * P + 3 * p;
            segment(&s, a[0], a[1], b[0], b[1], 0, C_STREAK);
        }
        memcpy(r.px, streak, (size_t)width * (size_t)width);
        const double *fp = fy + f * 3 * M;
        for (size_t k = 0; k + 1 < M; k++)
            if ((k + 1) % Mc) /* not across two filaments */
                segment(&r, fp[3 * k], fp[3 * k + 1], fp[3 * k + 3], fp[3 * k + 4], 1, C_FIL);
        for (size_t p = 0; p < P; p++)
            dot(&r, xs[f * 3 * P + 3 * p], xs[f * 3 * P + 3 * p + 1], 1, C_WHITE);
        bad = EGifPutExtension(g, GRAPHICS_EXT_FUNC_CODE, (int)ne, ext) != GIF_OK ||
              EGifPutImageDesc(g, 0, 0, width, width, false, NULL) != GIF_OK;
        for (int y = 0; y < width && !bad; y++)
            bad = EGifPutLine(g, r.px + (size_t)y * (size_t)width, width) != GIF_OK;
    }
    int gerr = g->Error;
    int cerr = 0;
    if (EGifCloseFile(g, &cerr) != GIF_OK && !bad) {
        bad = 1;
        gerr = cerr;
    }
    GifFreeMapObject(cm);
    free(streak);
    if (bad || mb.failed) {
        free(mb.buf);
        return fail(err, errlen, mb.failed ? "out of memory" : "writing the GIF",
                    mb.failed ? 0 : gerr);
    }
    *gif = mb.buf;
    *len = mb.len;
    return 0;
}
