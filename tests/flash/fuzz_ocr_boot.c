/* Fuzz target for the virtual OpenCR bootloader (sim/ocr_boot.h), libFuzzer's
 * LLVMFuzzerTestOneInput.
 *
 * Input: a sequence of records, each one byte choosing a message (150..162 by the byte mod 14,
 * 13 = an id outside the table), one byte of time to let pass (x 50 ms), then the message's
 * payload (zero-padded at the end of the input); each record is framed with its crc_extra so
 * that the handlers run, not only the checksum. The first byte picks the faults. Invariants
 * (abort on failure): everything the board sends decodes into good frames of the table (ACK or
 * READ_PACKET), never a rejection; every ACK echoes a message id that was sent; a WRITE_BLOCK
 * only clears bits; the board ends in a defined state, and a reset brings the bootloader back
 * exactly when the first word is blank.
 *
 * Built with -fsanitize=fuzzer under clang (the asan preset) and run briefly by ctest; with gcc
 * a small main() below replays the seed corpus (files or directories as arguments). */
#include "ocr_boot.h"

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

static ocr_boot board;
static uint8_t before[OCR_APP_SIZE];
static ocr_decoder dec;
static bool sent[256];

static void drain(uint64_t now)
{
    uint8_t out[OCR_BOOT_OUT_CAP];
    for (;;) {
        size_t n = ocr_boot_tx(&board, now, out, sizeof out);
        if (!n)
            return;
        const uint8_t *p = out;
        for (;;) {
            ocr_event ev;
            size_t used = ocr_decoder_feed(&dec, p, n, &ev);
            p += used;
            n -= used;
            if (ev.kind == OCR_EV_NONE)
                break;
            REQUIRE(ev.kind == OCR_EV_FRAME);
            REQUIRE(ev.frame.known);
            REQUIRE(ev.frame.msgid == OCR_MSG_ACK || ev.frame.msgid == OCR_MSG_READ_PACKET);
            if (ev.frame.msgid == OCR_MSG_ACK)
                REQUIRE(sent[ev.frame.msg.u.ack.msg_id]);
        }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    ocr_boot_faults f;
    ocr_boot_faults_none(&f);
    if (data[0] & 1)
        f.drop_every = 3;
    if (data[0] & 2)
        f.erase_ms = 100;
    if (data[0] & 4)
        f.vanish_after = 2;
    if (data[0] & 8)
        f.stuck_offset = 20;
    ocr_boot_init(&board, &f);
    ocr_decoder_init(&dec);
    memset(sent, 0, sizeof sent);
    uint64_t now = 0;
    size_t at = 1;
    while (at + 2 <= size) {
        uint8_t pick = (uint8_t)(data[at] % 14u);
        uint8_t id = (uint8_t)(pick == 13 ? 200 : OCR_MSG_FIRST + pick);
        now += (uint64_t)data[at + 1] * 50000u;
        at += 2;
        uint8_t len = 9, extra = 0;
        ocr_msg_info(id, &len, &extra);
        uint8_t payload[OCR_PAYLOAD_MAX] = { 0 };
        size_t take = size - at < len ? size - at : len;
        memcpy(payload, data + at, take);
        at += take;
        uint8_t frame[OCR_FRAME_MAX];
        size_t n;
        REQUIRE(ocr_frame_build(0, id, extra, payload, len, frame, sizeof frame, &n) == OCR_OK);
        sent[id] = true;
        /* A WRITE_BLOCK only clears bits, inside its words (length + one word). */
        size_t lo = 0, hi = 0;
        if (id == OCR_MSG_WRITE_BLOCK) {
            uint32_t addr = (uint32_t)payload[0] | (uint32_t)payload[1] << 8 |
                            (uint32_t)payload[2] << 16 | (uint32_t)payload[3] << 24;
            uint32_t blen = (uint32_t)payload[4] | (uint32_t)payload[5] << 8;
            lo = addr < OCR_APP_SIZE ? addr : OCR_APP_SIZE;
            hi = (uint64_t)addr + blen + 4u < OCR_APP_SIZE ? addr + blen + 4u : OCR_APP_SIZE;
            memcpy(before + lo, board.flash + lo, hi - lo);
        }
        ocr_boot_rx(&board, frame, n, now);
        drain(now);
        for (size_t i = lo; i < hi; i++)
            REQUIRE((board.flash[i] & ~before[i]) == 0);
        REQUIRE(board.state == OCR_BOOT_LOADER || board.state == OCR_BOOT_APP ||
                board.state == OCR_BOOT_GONE);
    }
    drain(now + 10000000u);
    ocr_boot_reset(&board, false, false);
    bool blank = board.flash[0] == 0xFF && board.flash[1] == 0xFF && board.flash[2] == 0xFF &&
                 board.flash[3] == 0xFF;
    REQUIRE(blank == (board.state == OCR_BOOT_LOADER));
    return 0;
}

#ifndef CILIUM_LIBFUZZER
/* Replay: each argument is an input file or a directory of them. */
#include "fuzz_replay.h"

int main(int argc, char **argv)
{
    return fuzz_replay_main("fuzz_ocr_boot", argc, argv);
}
#endif
