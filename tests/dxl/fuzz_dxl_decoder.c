/* Fuzz target for the Protocol 2.0 decoder (libFuzzer's LLVMFuzzerTestOneInput).
 *
 * Input: byte 0 picks the decoder's capacity (16 + 4 * byte: 16..1036), byte 1 seeds the
 * chunking and where timeouts fall, the rest is the line. The decoder's buffer is allocated at
 * exactly that capacity, so ASan catches any write or read past it. Invariants checked (abort on
 * failure): every event points inside the buffer; every packet has a valid ID and a known
 * instruction, its raw bytes are a CRC-valid frame of its LEN, and re-encoding its fields with
 * the builders gives those raw bytes again (a fast reply: its header, its ERR, and a one-block
 * parse); the counters equal the events seen and the bytes fed; the decoder drains in a bounded
 * number of events and is idle after a final timeout. The parsers run on every packet.
 *
 * Built with -fsanitize=fuzzer under clang (the asan preset) and run briefly by ctest; with gcc
 * a small main() below replays the seed corpus (files or directories given as arguments). */
#include "dxl.h"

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

static uint8_t reenc[DXL_PACKET_MAX + 16];

static bool inside(const uint8_t *p, size_t n, const uint8_t *buf, size_t cap)
{
    return p >= buf && n <= cap && (size_t)(p - buf) <= cap - n;
}

/* Invariants of one packet event. */
static void check_packet(const dxl_packet *p, const uint8_t *buf, size_t cap)
{
    REQUIRE(p->id <= DXL_ID_MAX || p->id == DXL_ID_BROADCAST);
    REQUIRE(dxl_inst_known(p->inst));
    REQUIRE(p->is_status == (p->inst == DXL_INST_STATUS));
    REQUIRE(p->is_fast == (p->is_status && p->id == DXL_ID_BROADCAST));
    REQUIRE(p->n_params == 0 || inside(p->params, p->n_params, buf, cap));
    size_t n = 0;
    if (p->raw) {
        REQUIRE(inside(p->raw, p->raw_len, buf, cap));
        REQUIRE(p->raw_len >= DXL_INST_OVERHEAD);
        REQUIRE(p->raw_len == dxl_get_u16(p->raw + 5) + 7u);
        REQUIRE(dxl_crc16(p->raw, p->raw_len - 2) == dxl_get_u16(p->raw + p->raw_len - 2));
        REQUIRE(p->raw[4] == p->id && p->raw[7] == p->inst);
    }
    if (p->is_fast) {
        /* Never unstuffed: the fields are the raw bytes, and one block spans them all. */
        REQUIRE(p->raw && p->raw_len >= DXL_STATUS_OVERHEAD);
        REQUIRE(p->error == p->raw[8] && p->params == p->raw + 9);
        REQUIRE(p->n_params == p->raw_len - DXL_STATUS_OVERHEAD);
        if (p->raw_len >= DXL_STATUS_OVERHEAD + 1) {
            uint16_t len = (uint16_t)(p->raw_len - 12);
            dxl_fast_block b;
            size_t good;
            REQUIRE(dxl_parse_fast_reply(p->raw, p->raw_len, &len, 1, &b, &good) == DXL_OK);
            REQUIRE(good == 1 && b.err == p->raw[8] && b.id == p->raw[9]);
        }
        return;
    }
    dxl_rc rc = p->is_status ? dxl_build_status(reenc, sizeof reenc, p->id, p->error, p->params,
                                                p->n_params, &n)
                             : dxl_build_instruction(reenc, sizeof reenc, p->id, p->inst, p->params,
                                                     p->n_params, &n);
    REQUIRE(rc == DXL_OK);
    if (p->raw)
        REQUIRE(n == p->raw_len && memcmp(reenc, p->raw, n) == 0);

    /* The device-side parsers must stay inside the params whatever they hold. */
    uint16_t a, l;
    dxl_write_slot w;
    dxl_read_slot r;
    for (unsigned id = 0; id < 4; id++) {
        if (dxl_find_write_slot(p, (uint8_t)id, &w) == DXL_OK)
            REQUIRE(w.len == 0 || inside(w.data, w.len, buf, cap));
        if (dxl_find_read_slot(p, (uint8_t)id, &r) == DXL_OK)
            REQUIRE(r.index < r.count && r.before <= r.total);
    }
    if (dxl_parse_read(p, &a, &l) == DXL_OK)
        REQUIRE(p->n_params == 4);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 2)
        return 0;
    size_t cap = 16u + 4u * data[0];
    uint32_t seed = 0x9E3779B9u ^ data[1];
    data += 2, size -= 2;
    uint8_t *buf = malloc(cap);
    REQUIRE(buf);
    dxl_decoder d;
    REQUIRE(dxl_decoder_init(&d, buf, cap) == DXL_OK);

    size_t pos = 0, packets = 0, rejects = 0, events = 0;
    bool last = false;
    while (!last) {
        /* Next chunk of 0..31 bytes, then a timeout one time in eight, and always at the end. */
        seed ^= seed << 13, seed ^= seed >> 17, seed ^= seed << 5;
        size_t k = seed % 32u;
        if (k > size - pos)
            k = size - pos;
        const uint8_t *p = data + pos;
        size_t left = k;
        pos += k;
        last = pos == size;
        for (int pass = 0; pass < 2; pass++) {
            for (;;) {
                dxl_event ev;
                size_t used = dxl_decoder_feed(&d, p, left, &ev);
                REQUIRE(used <= left);
                p += used, left -= used;
                if (ev.kind == DXL_EV_NONE) {
                    REQUIRE(left == 0);
                    break;
                }
                events++;
                REQUIRE(events <= 2 * size + 16); /* every event consumes or drops a byte */
                if (ev.kind == DXL_EV_PACKET) {
                    packets++;
                    check_packet(&ev.pkt, buf, cap);
                } else {
                    REQUIRE(ev.kind == DXL_EV_REJECT);
                    REQUIRE(ev.reason > DXL_REJECT_NONE && ev.reason < DXL_REJECT_COUNT);
                    REQUIRE(inside(ev.pkt.raw, ev.pkt.raw_len, buf, cap));
                    REQUIRE(ev.pkt.raw_len >= 4);
                    REQUIRE(!ev.id_known || ev.pkt.id == ev.pkt.raw[4]);
                    rejects++;
                }
            }
            if (pass == 0 && (last || (seed >> 29) == 0))
                dxl_decoder_timeout(&d);
            else
                break;
        }
    }
    uint32_t sum = 0;
    for (int r = 1; r < DXL_REJECT_COUNT; r++)
        sum += d.counters.rejects[r];
    REQUIRE(d.counters.bytes == size);
    REQUIRE(d.counters.packets == packets);
    REQUIRE(sum == rejects);
    REQUIRE(!dxl_decoder_busy(&d));
    free(buf);
    return 0;
}

#ifndef CILIUM_LIBFUZZER
/* Replay: each argument is an input file or a directory of them. */
#include "fuzz_replay.h"

int main(int argc, char **argv)
{
    return fuzz_replay_main("fuzz_dxl_decoder", argc, argv);
}
#endif
