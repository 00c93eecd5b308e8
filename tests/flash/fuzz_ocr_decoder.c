/* Fuzz target for the OpenCR bootloader frame decoder (common/ocr.h), libFuzzer's
 * LLVMFuzzerTestOneInput.
 *
 * Input: byte 0 seeds the chunking and where reply timeouts fall, the rest is the line.
 * Invariants checked (abort on failure): every frame's raw bytes are FE, len, ..., a good
 * X.25 checksum with its crc_extra, raw_len = len + 8, its payload inside raw; a frame of
 * the table re-packs to its payload and re-frames to its raw bytes (sysid and compid as
 * received aside); a rejection's bytes start with FE; the counters equal the events and the
 * bytes fed; the decoder drains after a final timeout in a bounded number of events.
 *
 * Built with -fsanitize=fuzzer under clang (the asan preset) and run briefly by ctest; with
 * gcc a small main() below replays the seed corpus (files or directories as arguments). */
#include "ocr.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#define REQUIRE(cond)                                                                              \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "%s:%d: invariant failed: %s\n", __FILE__, __LINE__, #cond);           \
            abort();                                                                               \
        }                                                                                          \
    } while (0)

static uint32_t frames, rejects;

static void check_event(const ocr_event *ev)
{
    const ocr_frame *f = &ev->frame;
    REQUIRE(f->raw_len >= 1 && f->raw_len <= OCR_FRAME_MAX && f->raw[0] == OCR_STX);
    if (ev->kind == OCR_EV_REJECT) {
        REQUIRE(ev->reason > OCR_REJECT_NONE && ev->reason < OCR_REJECT_COUNT);
        rejects++;
        return;
    }
    frames++;
    REQUIRE(f->raw_len == f->len + OCR_FRAME_OVERHEAD && f->raw[1] == f->len);
    REQUIRE(f->payload == f->raw + OCR_HEADER_SIZE && f->msgid == f->raw[5]);
    uint8_t extra, want_len;
    bool known = ocr_msg_info(f->msgid, &want_len, &extra);
    REQUIRE(known == f->known);
    REQUIRE(!known || want_len == f->len);
    uint16_t ck = ocr_x25(OCR_X25_INIT, f->raw + 1, 5 + f->len);
    ck = ocr_x25(ck, &extra, 1);
    REQUIRE((f->raw[6 + f->len] | f->raw[7 + f->len] << 8) == ck);
    uint8_t out[OCR_FRAME_MAX];
    size_t n;
    if (known) {
        uint8_t payload[OCR_PAYLOAD_MAX], len;
        REQUIRE(ocr_pack(&f->msg, payload, &len) == OCR_OK);
        REQUIRE(len == f->len && memcmp(payload, f->payload, len) == 0);
        REQUIRE(ocr_build(&f->msg, f->seq, out, sizeof out, &n) == OCR_OK);
    } else {
        REQUIRE(ocr_frame_build(f->seq, f->msgid, 0, f->payload, f->len, out, sizeof out, &n) ==
                OCR_OK);
    }
    if (f->sysid == 0 && f->compid == 0)
        REQUIRE(n == f->raw_len && memcmp(out, f->raw, n) == 0);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    uint32_t seed = data[0] * 2654435761u + 1u;
    data++;
    size--;
    static ocr_decoder d;
    ocr_decoder_init(&d);
    frames = rejects = 0;
    size_t at = 0;
    while (at < size) {
        seed ^= seed << 13;
        seed ^= seed >> 17;
        seed ^= seed << 5;
        size_t chunk = 1u + seed % 300u;
        if (chunk > size - at)
            chunk = size - at;
        const uint8_t *p = data + at;
        size_t n = chunk;
        at += chunk;
        for (size_t guard = 0;; guard++) {
            REQUIRE(guard <= 2 * OCR_FRAME_MAX + chunk);
            ocr_event ev;
            size_t used = ocr_decoder_feed(&d, p, n, &ev);
            REQUIRE(used <= n);
            p += used;
            n -= used;
            if (ev.kind == OCR_EV_NONE)
                break;
            check_event(&ev);
        }
        REQUIRE(n == 0);
        if (seed % 7u == 0)
            ocr_decoder_timeout(&d);
    }
    /* Drain: each timeout ends one candidate; the bytes it held are finite. */
    for (size_t round = 0; ocr_decoder_busy(&d); round++) {
        REQUIRE(round <= OCR_FRAME_MAX + 1);
        ocr_decoder_timeout(&d);
        for (;;) {
            ocr_event ev;
            ocr_decoder_feed(&d, NULL, 0, &ev);
            if (ev.kind == OCR_EV_NONE)
                break;
            check_event(&ev);
        }
    }
    const ocr_counters *c = &d.counters;
    REQUIRE(c->bytes == size);
    REQUIRE(c->frames == frames);
    uint32_t r = 0;
    for (int i = 1; i < OCR_REJECT_COUNT; i++)
        r += c->rejects[i];
    REQUIRE(r == rejects);
    return 0;
}

#ifndef CILIUM_LIBFUZZER
/* Replay: each argument is an input file or a directory of them. */
#include "fuzz_replay.h"

int main(int argc, char **argv)
{
    return fuzz_replay_main("fuzz_ocr_decoder", argc, argv);
}
#endif
