/* flow_anim.h: the `animation` output (docs/flow.md section 2): the beat with its tracers as
 * an animated GIF (giflib), drawn on a raster by hand: the filament in yellow, each tracer's path
 * so far as a grey streak (the paper's maximum-intensity projection, building up) and its
 * position in white, on black.
 *
 * Contract: pure drawing into a memory buffer (*gif, *len: malloc'd, the caller frees), the
 * caller writes it (checked). Inputs are caller-owned: frames [nf] times; tracers xs
 * [nf][3 P] (beat plane: x, y used); the filaments' points fy [nf][3 M], Mc to a filament (M a
 * multiple of Mc; several cilia: one line each, in the order of the points). Returns 0, or -1
 * with err (giflib's message, no memory, Mc not dividing M). */
#ifndef CILIUM_FLOW_ANIM_H
#define CILIUM_FLOW_ANIM_H

#include <stddef.h>

int flow_anim_gif(size_t nf, size_t P, const double *xs, size_t M, size_t Mc, const double *fy,
                  int width, int delay_cs, unsigned char **gif, size_t *len, char *err,
                  size_t errlen);

#endif
