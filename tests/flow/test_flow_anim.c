/* test_flow_anim: the animation's GIF read back with giflib's decoder: as many frames as
 * drawn, the size asked for, a loop extension, and at known places the colours drawn: a
 * tracer's position white, the filaments yellow (two of them: one line each, none between), the
 * path behind a tracer grey, the rest black. */
#include "flow_anim.h"
#include "test.h"

#include <gif_lib.h>
#include <string.h>

typedef struct {
    const unsigned char *buf;
    size_t len, pos;
} reader;

static int read_mem(GifFileType *g, GifByteType *out, int n)
{
    reader *r = g->UserData;
    size_t k = (size_t)n <= r->len - r->pos ? (size_t)n : r->len - r->pos;
    memcpy(out, r->buf + r->pos, k);
    r->pos += k;
    return (int)k;
}

/* The colour at world (x, y) in frame f: the window is square about the data with 10 % room */
static int colour_at(const SavedImage *im, const ColorMapObject *cm, int w, double x, double y,
                     const double *lo, double span)
{
    int px = (int)lround((x - lo[0]) / span * (w - 1)),
        py = w - 1 - (int)lround((y - lo[1]) / span * (w - 1));
    const GifColorType *c = &cm->Colors[im->RasterBits[py * w + px]];
    return (c->Red << 16) | (c->Green << 8) | c->Blue;
}

int main(void)
{
    enum { NF = 5, P = 2, MC = 3, M = 2 * MC, W = 200 };
    double xs[NF][3 * P], fy[NF][3 * M];
    for (int f = 0; f < NF; f++) {
        /* tracer 0 moves along x from (0.2, 0.8) to (0.6, 0.8); tracer 1 sits at (0.9, 0.1) */
        double t0[3] = { 0.2 + 0.1 * f, 0.8, 0.0 }, t1[3] = { 0.9, 0.1, 0.0 };
        memcpy(xs[f], t0, sizeof t0);
        memcpy(xs[f] + 3, t1, sizeof t1);
        /* the filaments: the segments (0, 0) to (0.4, 0.4) and (0.5, 0.1) to (0.7, 0.1) */
        for (int k = 0; k < MC; k++) {
            fy[f][3 * k] = fy[f][3 * k + 1] = 0.2 * k;
            fy[f][3 * k + 2] = 0.0;
            fy[f][3 * (MC + k)] = 0.5 + 0.1 * k;
            fy[f][3 * (MC + k) + 1] = 0.1;
            fy[f][3 * (MC + k) + 2] = 0.0;
        }
    }
    unsigned char *gif;
    size_t len;
    char err[200];
    CHECK(flow_anim_gif(NF, P, xs[0], M, 4, fy[0], W, 10, &gif, &len, err, sizeof err) == -1);
    CHECK(strstr(err, "whole filaments") != NULL);
    if (!CHECK(flow_anim_gif(NF, P, xs[0], M, MC, fy[0], W, 10, &gif, &len, err, sizeof err) == 0))
        return test_summary();
    reader rd = { gif, len, 0 };
    int code = 0;
    GifFileType *g = DGifOpen(&rd, read_mem, &code);
    if (!CHECK(g != NULL) || !CHECK(DGifSlurp(g) == GIF_OK))
        return test_summary();
    CHECK_EQ(g->ImageCount, NF);
    CHECK_EQ(g->SWidth, W);
    CHECK_EQ(g->SHeight, W);
    int loop = 0;
    for (int i = 0; i < g->ImageCount; i++)
        for (int e = 0; e < g->SavedImages[i].ExtensionBlockCount; e++) {
            const ExtensionBlock *b = &g->SavedImages[i].ExtensionBlocks[e];
            if (b->Function == APPLICATION_EXT_FUNC_CODE && b->ByteCount == 11 &&
                !memcmp(b->Bytes, "NETSCAPE2.0", 11))
                loop = 1;
        }
    CHECK(loop);
    /* the window the drawing used: data from (0, 0) to (0.9, 0.8), span 0.9 * 1.1 */
    double span = 0.9 * 1.1, lo[2] = { 0.45 - 0.5 * span, 0.4 - 0.5 * span };
    const ColorMapObject *cm = g->SColorMap;
    const SavedImage *last = &g->SavedImages[NF - 1];
    int white = 0xffffff, black = 0, fil = (240 << 16) | (200 << 8) | 40, grey = 0x6e6e6e;
    CHECK_EQ(colour_at(last, cm, W, 0.6, 0.8, lo, span), white); /* tracer 0 now */
    CHECK_EQ(colour_at(last, cm, W, 0.9, 0.1, lo, span), white); /* tracer 1 */
    CHECK_EQ(colour_at(last, cm, W, 0.3, 0.8, lo, span), grey);  /* tracer 0's path */
    CHECK_EQ(colour_at(last, cm, W, 0.3, 0.3, lo, span), fil);   /* the filament */
    CHECK_EQ(colour_at(last, cm, W, 0.6, 0.1, lo, span), fil);   /* the second one */
    /* nothing from the first filament's tip (0.4, 0.4) to the second's base (0.5, 0.1) */
    CHECK_EQ(colour_at(last, cm, W, 0.45, 0.25, lo, span), black);
    CHECK_EQ(colour_at(last, cm, W, 0.6, 0.3, lo, span), black);
    /* the first frame: no path yet */
    CHECK_EQ(colour_at(&g->SavedImages[0], cm, W, 0.4, 0.8, lo, span), black);
    DGifCloseFile(g, &code);
    free(gif);
    return test_summary();
}
