/* fw_link.h: the host link's line layer: assembles received bytes into lines (LF ends a
 * line, CR is ignored, a line longer than FW_LINE_MAX is dropped whole and reported) and
 * sends whole lines. The protocol on top (commands, telemetry) is in fw_app.c and the
 * docs/firmware.md section 5. Main loop only. */
#ifndef CILIUM_FW_LINK_H
#define CILIUM_FW_LINK_H

#include <stdbool.h>

#include "fw_text.h"

typedef struct {
    char buf[FW_LINE_MAX + 1];
    unsigned len;
    bool overlong;           /* the current line went past FW_LINE_MAX: drop it */
    unsigned overlong_lines; /* lines dropped for length */
} fw_link;

void fw_link_init(fw_link *k);
/* Take bytes from the board until a whole line is in; then copy it (NUL-terminated, without
 * the LF) to out[FW_LINE_MAX + 1] and return true. Returns false when no line is complete.
 * *dropped is set when an overlong line was just discarded. */
bool fw_link_poll(fw_link *k, char *out, bool *dropped);
/* Send l's text and a LF; a line that was cut (fw_line.truncated) ends in '~'. */
void fw_link_send(fw_line *l);
/* Send a constant text and a LF. */
void fw_link_puts(const char *s);

#endif
