/* test_ocr_codec: the OpenCR bootloader protocol codec (common/ocr.h) against its independent
 * truths: the published X.25 check value, the worked READ_BOARD_NAME exchange byte for byte,
 * the accumulator's published example, the table's byte offsets for every message, round
 * trips through the decoder in every chunking, and every single-byte corruption of a frame
 * detected (with the decoder finding the next good frame). */
#include "ocr.h"
#include "test.h"

#include <stdlib.h>
#include <string.h>

static const uint8_t ex_request[] = { 0xfe, 0x09, 0x00, 0x00, 0x00, 0x98, 0x01, 0x00, 0x00,
                                      0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x9d, 0xe7 };
static const uint8_t ex_reply[] = { 0xfe, 0x14, 0x00, 0x00, 0x00, 0x96, 0x00, 0x00, 0x98, 0x0b,
                                    0x4f, 0x70, 0x65, 0x6e, 0x43, 0x52, 0x20, 0x52, 0x31, 0x2e,
                                    0x30, 0x00, 0x00, 0x00, 0x00, 0x00, 0x54, 0xc2 };

static uint32_t rng_state = 12345u;
static uint32_t rnd(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 17;
    rng_state ^= rng_state << 5;
    return rng_state;
}

/* Decode a whole byte string in chunks of 1..max_chunk (0: all at once); collect the frames
 * (their messages) and count rejects. */
typedef struct {
    ocr_msg msgs[64];
    uint8_t seqs[64];
    size_t n;
    size_t rejects;
    size_t unknown;
} decoded;

static void decode_all(const uint8_t *p, size_t n, size_t max_chunk, bool timeout, decoded *out)
{
    static ocr_decoder d;
    ocr_decoder_init(&d);
    memset(out, 0, sizeof *out);
    size_t at = 0;
    for (int final = 0; final < 2; final++) {
        while (at < n || final) {
            size_t chunk = n - at;
            if (max_chunk && chunk > 0) {
                size_t c = 1u + rnd() % max_chunk;
                chunk = c < chunk ? c : chunk;
            }
            const uint8_t *q = p + at;
            size_t left = chunk;
            at += chunk;
            for (;;) {
                ocr_event ev;
                size_t used = ocr_decoder_feed(&d, q, left, &ev);
                q += used;
                left -= used;
                if (ev.kind == OCR_EV_NONE)
                    break;
                if (ev.kind == OCR_EV_REJECT) {
                    out->rejects++;
                } else if (!ev.frame.known) {
                    out->unknown++;
                } else if (out->n < 64) {
                    out->seqs[out->n] = ev.frame.seq;
                    out->msgs[out->n++] = ev.frame.msg;
                }
            }
            if (final) {
                if (!timeout || !ocr_decoder_busy(&d))
                    break;
                ocr_decoder_timeout(&d);
            }
        }
    }
}

static void test_checksums(void)
{
    CHECK_EQ(ocr_x25(OCR_X25_INIT, (const uint8_t *)"123456789", 9), 0x6F91);
    static const uint8_t b[] = { 0x00, 0x01, 0x02, 0xFF };
    CHECK_EQ(ocr_sum(0, b, 4), 0x1FC);
    /* The accumulator folds: two halves give the whole. */
    CHECK_EQ(ocr_sum(ocr_sum(0, b, 2), b + 2, 2), 0x1FC);
    /* Its blind spot: after 08 the sum is 0x10 (bit 4 set), and then 10 and 00 both leave
     * 0x10: (0x10 ^ 0x10) + 0x10 = (0x10 ^ 0x00) + 0x00. A flipped bit goes unseen whenever
     * the running sum has that bit equal to the byte's. */
    static const uint8_t x[] = { 0x08, 0x10 }, y[] = { 0x08, 0x00 };
    CHECK_EQ(ocr_sum(0, x, 2), 0x10);
    CHECK_EQ(ocr_sum(0, y, 2), 0x10);
}

static void test_worked_example(void)
{
    ocr_msg m;
    memset(&m, 0, sizeof m);
    m.id = OCR_MSG_READ_BOARD_NAME;
    m.u.cmd.resp = 1;
    uint8_t out[OCR_FRAME_MAX];
    size_t n = 0;
    CHECK_EQ(ocr_build(&m, 0, out, sizeof out, &n), OCR_OK);
    CHECK_EQ(n, sizeof ex_request);
    CHECK(n == sizeof ex_request && memcmp(out, ex_request, n) == 0);

    memset(&m, 0, sizeof m);
    m.id = OCR_MSG_ACK;
    m.u.ack.err_code = 0;
    m.u.ack.msg_id = OCR_MSG_READ_BOARD_NAME;
    m.u.ack.length = 11;
    memcpy(m.u.ack.data, "OpenCR R1.0", 11);
    CHECK_EQ(ocr_build(&m, 0, out, sizeof out, &n), OCR_OK);
    CHECK_EQ(n, sizeof ex_reply);
    CHECK(n == sizeof ex_reply && memcmp(out, ex_reply, n) == 0);

    /* Decoded: the reply's fields. */
    decoded dd;
    decode_all(ex_reply, sizeof ex_reply, 0, true, &dd);
    CHECK_EQ(dd.n, 1);
    CHECK_EQ(dd.rejects, 0);
    CHECK_EQ(dd.msgs[0].id, OCR_MSG_ACK);
    CHECK_EQ(dd.msgs[0].u.ack.err_code, 0);
    CHECK_EQ(dd.msgs[0].u.ack.msg_id, 152);
    CHECK_EQ(dd.msgs[0].u.ack.length, 11);
    CHECK(memcmp(dd.msgs[0].u.ack.data, "OpenCR R1.0", 12) == 0);
    /* Too small a buffer. */
    CHECK_EQ(ocr_build(&m, 0, out, sizeof ex_reply - 1, &n), OCR_E_NOSPACE);
    CHECK_EQ(n, 0);
}

/* Every message with distinct field values: its bytes at the table's offsets. */
static void put_le(uint8_t *p, uint32_t v, int n)
{
    for (int i = 0; i < n; i++)
        p[i] = (uint8_t)(v >> (8 * i));
}

static void fill_bytes(uint8_t *p, size_t n, uint8_t base)
{
    for (size_t i = 0; i < n; i++)
        p[i] = (uint8_t)(base + 7u * i);
}

/* A message of id with fields derived from k, and the payload the table says it has. */
static size_t example(uint8_t id, uint32_t k, ocr_msg *m, uint8_t *want)
{
    memset(m, 0, sizeof *m);
    memset(want, 0, OCR_PAYLOAD_MAX);
    m->id = id;
    uint32_t a = 0x11223344u ^ k * 2654435761u, b = 0xA5A55A5Au + k;
    uint8_t r = (uint8_t)(k & 1u);
    switch (id) {
    case OCR_MSG_ACK:
        m->u.ack.err_code = (uint16_t)a;
        m->u.ack.msg_id = (uint8_t)(150 + k % 13);
        m->u.ack.length = (uint8_t)(k % 17);
        fill_bytes(m->u.ack.data, 16, (uint8_t)k);
        put_le(want, (uint16_t)a, 2);
        want[2] = m->u.ack.msg_id;
        want[3] = m->u.ack.length;
        fill_bytes(want + 4, 16, (uint8_t)k);
        return 20;
    case OCR_MSG_READ_VERSION:
    case OCR_MSG_READ_BOARD_NAME:
    case OCR_MSG_WRITE_BEGIN:
    case OCR_MSG_WRITE_END:
    case OCR_MSG_JUMP:
        m->u.cmd.resp = r;
        fill_bytes(m->u.cmd.param, 8, (uint8_t)b);
        want[0] = r;
        fill_bytes(want + 1, 8, (uint8_t)b);
        return 9;
    case OCR_MSG_READ_TAG:
        m->u.tag.resp = r;
        m->u.tag.type = (uint8_t)a;
        fill_bytes(m->u.tag.param, 8, (uint8_t)b);
        want[0] = r;
        want[1] = (uint8_t)a;
        fill_bytes(want + 2, 8, (uint8_t)b);
        return 10;
    case OCR_MSG_WRITE_PACKET:
        m->u.wpkt.addr = (uint16_t)a;
        m->u.wpkt.resp = r;
        m->u.wpkt.length = (uint8_t)(k % 129);
        fill_bytes(m->u.wpkt.data, 128, (uint8_t)b);
        put_le(want, (uint16_t)a, 2);
        want[2] = r;
        want[3] = m->u.wpkt.length;
        fill_bytes(want + 4, 128, (uint8_t)b);
        return 132;
    case OCR_MSG_WRITE_BLOCK:
    case OCR_MSG_READ_BLOCK:
        m->u.block.addr = a;
        m->u.block.length = (uint16_t)b;
        m->u.block.resp = r;
        put_le(want, a, 4);
        put_le(want + 4, (uint16_t)b, 2);
        want[6] = r;
        return 7;
    case OCR_MSG_ERASE:
        m->u.erase.length = a;
        m->u.erase.resp = r;
        fill_bytes(m->u.erase.param, 8, (uint8_t)b);
        put_le(want, a, 4);
        want[4] = r;
        fill_bytes(want + 5, 8, (uint8_t)b);
        return 13;
    case OCR_MSG_VERIFY:
        m->u.verify.length = a;
        m->u.verify.crc = b;
        m->u.verify.resp = r;
        fill_bytes(m->u.verify.param, 8, (uint8_t)a);
        put_le(want, a, 4);
        put_le(want + 4, b, 4);
        want[8] = r;
        fill_bytes(want + 9, 8, (uint8_t)a);
        return 17;
    case OCR_MSG_READ_PACKET:
        m->u.rpkt.addr = a;
        m->u.rpkt.resp = r;
        m->u.rpkt.length = (uint8_t)(k % 129);
        fill_bytes(m->u.rpkt.data, 128, (uint8_t)b);
        put_le(want, a, 4);
        want[4] = r;
        want[5] = m->u.rpkt.length;
        fill_bytes(want + 6, 128, (uint8_t)b);
        return 134;
    }
    return 0;
}

/* The table's crc_extra bytes, as published (independent of the codec's table). */
static const uint8_t table_extra[13] = { 192, 166, 140, 126, 8, 48, 233, 226, 13, 31, 9, 131, 37 };

static void test_layouts(void)
{
    for (uint8_t id = OCR_MSG_FIRST; id <= OCR_MSG_LAST; id++) {
        ocr_msg m, back;
        uint8_t want[OCR_PAYLOAD_MAX], payload[OCR_PAYLOAD_MAX], len;
        size_t wlen = example(id, id * 31u, &m, want);
        CHECK_EQ(ocr_pack(&m, payload, &len), OCR_OK);
        CHECK_EQ(len, wlen);
        CHECK(memcmp(payload, want, wlen) == 0);
        CHECK_EQ(ocr_unpack(id, want, wlen, &back), OCR_OK);
        CHECK(memcmp(&back, &m, sizeof m) == 0);
        CHECK_EQ(ocr_unpack(id, want, wlen - 1, &back), OCR_E_LENGTH);
        /* The frame: the checksum over len..msgid, payload and the published crc_extra. */
        uint8_t frame[OCR_FRAME_MAX];
        size_t n;
        CHECK_EQ(ocr_build(&m, 7, frame, sizeof frame, &n), OCR_OK);
        CHECK_EQ(n, wlen + 8);
        uint16_t ck = ocr_x25(OCR_X25_INIT, frame + 1, 5 + wlen);
        ck = ocr_x25(ck, &table_extra[id - OCR_MSG_FIRST], 1);
        CHECK_EQ(frame[6 + wlen] | frame[7 + wlen] << 8, ck);
        CHECK(strcmp(ocr_msg_name(id), "?") != 0);
    }
    ocr_msg m;
    memset(&m, 0, sizeof m);
    m.id = 149;
    uint8_t p[OCR_PAYLOAD_MAX], len;
    CHECK_EQ(ocr_pack(&m, p, &len), OCR_E_UNKNOWN);
    m.id = 163;
    CHECK_EQ(ocr_pack(&m, p, &len), OCR_E_UNKNOWN);
    CHECK(strcmp(ocr_msg_name(163), "?") == 0);
}

/* A stream of messages (every id, several times) with noise between, decoded in chunkings of
 * every size from 1 byte to the whole. */
static void test_round_trips(void)
{
    static uint8_t stream[64 * OCR_FRAME_MAX];
    ocr_msg sent[52];
    size_t n = 0, at = 0;
    for (uint32_t k = 0; k < 52; k++) {
        uint8_t want[OCR_PAYLOAD_MAX];
        uint8_t id = (uint8_t)(OCR_MSG_FIRST + k % 13u);
        example(id, k, &sent[n], want);
        size_t fl;
        CHECK_EQ(ocr_build(&sent[n], (uint8_t)k, stream + at, sizeof stream - at, &fl), OCR_OK);
        at += fl;
        n++;
        /* Noise that holds no FE. */
        for (uint32_t j = 0; j < k % 4u; j++)
            stream[at++] = (uint8_t)(0x10u + j);
    }
    size_t chunks[] = { 1, 2, 3, 7, 64, 263, 1000, 0 };
    for (size_t c = 0; c < sizeof chunks / sizeof chunks[0]; c++) {
        decoded d;
        decode_all(stream, at, chunks[c], true, &d);
        CHECK_EQ(d.n, n);
        CHECK_EQ(d.rejects, 0);
        int same = d.n == n;
        for (size_t i = 0; same && i < n; i++)
            same = memcmp(&d.msgs[i], &sent[i], sizeof sent[i]) == 0 && d.seqs[i] == (uint8_t)i;
        CHECK(same);
    }
}

/* Every byte of one frame of each id XORed with every value 1..255, followed by a good
 * frame: never a frame of the table from the corrupted bytes, and the good one always found. */
static void test_corruption(void)
{
    long undetected = 0, lost_next = 0, cases = 0;
    uint8_t good[OCR_FRAME_MAX];
    size_t good_len;
    {
        ocr_msg m;
        memset(&m, 0, sizeof m);
        m.id = OCR_MSG_READ_VERSION;
        m.u.cmd.resp = 1;
        ocr_build(&m, 0, good, sizeof good, &good_len);
    }
    for (uint8_t id = OCR_MSG_FIRST; id <= OCR_MSG_LAST; id++) {
        ocr_msg m;
        uint8_t want[OCR_PAYLOAD_MAX];
        example(id, 5u * id, &m, want);
        uint8_t frame[2 * OCR_FRAME_MAX];
        size_t n;
        ocr_build(&m, 3, frame, sizeof frame, &n);
        for (size_t pos = 0; pos < n; pos++) {
            for (unsigned x = 1; x < 256; x++) {
                uint8_t buf[2 * OCR_FRAME_MAX + 300];
                memcpy(buf, frame, n);
                buf[pos] ^= (uint8_t)x;
                /* A corrupted length byte may make the frame longer: the reply timeout ends
                 * it, then the good frame follows. */
                decoded d;
                static ocr_decoder dec;
                ocr_decoder_init(&dec);
                memset(&d, 0, sizeof d);
                int frames = 0, goods = 0;
                const uint8_t *parts[2] = { buf, good };
                size_t lens[2] = { n, good_len };
                for (int part = 0; part < 2; part++) {
                    const uint8_t *q = parts[part];
                    size_t left = lens[part];
                    for (int round = 0; round < 4; round++) {
                        for (;;) {
                            ocr_event ev;
                            size_t used = ocr_decoder_feed(&dec, q, left, &ev);
                            q += used;
                            left -= used;
                            if (ev.kind == OCR_EV_NONE)
                                break;
                            if (ev.kind == OCR_EV_FRAME) {
                                if (ev.frame.raw_len == good_len &&
                                    memcmp(ev.frame.raw, good, good_len) == 0)
                                    goods++;
                                else
                                    frames++;
                            }
                        }
                        if (!ocr_decoder_busy(&dec))
                            break;
                        ocr_decoder_timeout(&dec);
                    }
                }
                cases++;
                if (frames)
                    undetected++;
                if (goods != 1)
                    lost_next++;
            }
        }
    }
    printf("corruption: %ld cases, %ld undetected, %ld with the next frame lost\n", cases,
           undetected, lost_next);
    CHECK(cases > 0);
    CHECK_EQ(undetected, 0);
    CHECK_EQ(lost_next, 0);
}

static void test_rejects(void)
{
    /* A table id with a wrong length: rejected at its header. */
    uint8_t f[OCR_FRAME_MAX];
    size_t n;
    uint8_t payload[10] = { 1 };
    ocr_frame_build(0, OCR_MSG_READ_VERSION, 166, payload, 10, f, sizeof f, &n);
    static ocr_decoder d;
    ocr_decoder_init(&d);
    ocr_event ev;
    size_t used = ocr_decoder_feed(&d, f, n, &ev);
    CHECK_EQ(ev.kind, OCR_EV_REJECT);
    CHECK_EQ(ev.reason, OCR_REJECT_LENGTH);
    CHECK_EQ(used, 6);
    /* An unknown id framed with crc_extra 0: delivered as unknown. */
    ocr_decoder_init(&d);
    ocr_frame_build(9, 200, 0, payload, 3, f, sizeof f, &n);
    used = ocr_decoder_feed(&d, f, n, &ev);
    CHECK_EQ(ev.kind, OCR_EV_FRAME);
    CHECK(!ev.frame.known);
    CHECK_EQ(ev.frame.msgid, 200);
    CHECK_EQ(ev.frame.len, 3);
    CHECK_EQ(ev.frame.seq, 9);
    CHECK_EQ(d.counters.unknown, 1);
    /* A partial frame then the timeout: TRUNCATED, reported by the next feed. */
    ocr_decoder_init(&d);
    used = ocr_decoder_feed(&d, ex_reply, 10, &ev);
    CHECK_EQ(ev.kind, OCR_EV_NONE);
    CHECK(ocr_decoder_busy(&d));
    ocr_decoder_timeout(&d);
    used = ocr_decoder_feed(&d, NULL, 0, &ev);
    CHECK_EQ(ev.kind, OCR_EV_REJECT);
    CHECK_EQ(ev.reason, OCR_REJECT_TRUNCATED);
    CHECK_EQ(ev.frame.raw_len, 10);
    used = ocr_decoder_feed(&d, NULL, 0, &ev);
    CHECK_EQ(ev.kind, OCR_EV_NONE);
    CHECK(!ocr_decoder_busy(&d));
    /* A frame that lost a byte swallows the next one's start; the next is still found. */
    uint8_t two[2 * sizeof ex_reply];
    memcpy(two, ex_reply, 12);
    memcpy(two + 12, ex_reply + 13, sizeof ex_reply - 13);
    memcpy(two + sizeof ex_reply - 1, ex_reply, sizeof ex_reply);
    decoded dd;
    decode_all(two, 2 * sizeof ex_reply - 1, 1, true, &dd);
    CHECK_EQ(dd.n, 1);
    CHECK_EQ(dd.rejects, 1);
    CHECK_EQ(d.counters.rejects[OCR_REJECT_TRUNCATED], 1);
    /* Names. */
    CHECK(strcmp(ocr_err_str(OCR_ERR_FLASH_CRC), "checksum mismatch") == 0);
    CHECK(strcmp(ocr_reject_str(OCR_REJECT_CHECKSUM), "bad checksum") == 0);
}

int main(void)
{
    test_checksums();
    test_worked_example();
    test_layouts();
    test_round_trips();
    test_rejects();
    test_corruption();
    return test_summary();
}
