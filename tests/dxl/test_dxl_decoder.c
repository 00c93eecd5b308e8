/* Property tests of the Protocol 2.0 codec on random packets from a seeded xorshift PRNG:
 * builder -> decoder round trips in any chunking, byte stuffing against a second formulation
 * (the vendor SDK's input-indexed rule), detection of every single-byte corruption with
 * recovery of the next packet, garbage between packets, overflow of a small buffer, truncation
 * by timeout, and the group-instruction parsers against the builders. */
#include "dxl.h"
#include "test.h"

#include <stdlib.h>
#include <string.h>

/* ---- PRNG (xorshift64*) ---- */
static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static uint32_t rnd(void)
{
    rng_state ^= rng_state >> 12;
    rng_state ^= rng_state << 25;
    rng_state ^= rng_state >> 27;
    return (uint32_t)((rng_state * 0x2545F4914F6CDD1Dull) >> 32);
}
static uint32_t rnd_below(uint32_t n)
{
    return rnd() % n;
}

/* Bytes biased towards the header and stuffing patterns. */
static void fill_tricky(uint8_t *p, size_t n)
{
    static const uint8_t pats[][4] = {
        { 0xFF, 0xFF, 0xFD, 0x00 }, { 0xFF, 0xFF, 0xFD, 0xFD }, { 0xFF, 0xFF, 0xFF, 0xFD },
        { 0xFD, 0xFD, 0xFF, 0xFF }, { 0xFF, 0xFD, 0xFF, 0xFF },
    };
    size_t i = 0;
    while (i < n) {
        uint32_t r = rnd_below(8);
        if (r == 0 && n - i >= 3) {
            const uint8_t *q = pats[rnd_below(5)];
            size_t k = n - i < 4 ? n - i : 4;
            memcpy(p + i, q, k);
            i += k;
        } else if (r == 1) {
            p[i++] = 0xFF;
        } else if (r == 2) {
            p[i++] = 0xFD;
        } else {
            p[i++] = (uint8_t)rnd();
        }
    }
}

/* ---- Random packets ---- */
#define MAXP 200
typedef struct {
    uint8_t id, inst, err;
    bool status, fast;
    uint8_t params[MAXP + 64];
    size_t n;
    uint8_t wire[DXL_STATUS_SIZE_MAX(MAXP + 64)];
    size_t wire_len;
} pkt;

static const uint8_t insts[] = { 0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x08, 0x10,
                                 0x20, 0x82, 0x83, 0x8A, 0x92, 0x93, 0x9A };

static void random_packet(pkt *p, size_t maxp)
{
    uint32_t kind = rnd_below(10);
    memset(p, 0, sizeof *p);
    if (kind < 2) { /* combined fast reply */
        dxl_fast_block blk[6];
        uint8_t data[6][12];
        size_t count = 1 + rnd_below(6);
        uint8_t used[256] = { 0 };
        for (size_t k = 0; k < count; k++) {
            uint8_t id;
            do {
                id = (uint8_t)rnd_below(253);
            } while (used[id]);
            used[id] = 1;
            blk[k].id = id;
            blk[k].err = (uint8_t)(rnd_below(4) ? 0 : rnd());
            blk[k].len = (uint16_t)rnd_below(13);
            fill_tricky(data[k], blk[k].len);
            blk[k].data = data[k];
        }
        dxl_build_fast_reply(p->wire, sizeof p->wire, blk, count, &p->wire_len);
        p->id = DXL_ID_BROADCAST;
        p->inst = DXL_INST_STATUS;
        p->status = p->fast = true;
        p->err = blk[0].err;
        p->n = p->wire_len - 11;
        memcpy(p->params, p->wire + 9, p->n);
        return;
    }
    p->n = rnd_below(4) ? rnd_below(16) : rnd_below((uint32_t)maxp + 1);
    fill_tricky(p->params, p->n);
    if (kind < 5) {
        p->status = true;
        p->inst = DXL_INST_STATUS;
        p->id = (uint8_t)rnd_below(253);
        p->err = (uint8_t)(rnd_below(3) ? 0 : rnd());
        dxl_build_status(p->wire, sizeof p->wire, p->id, p->err, p->params, p->n, &p->wire_len);
    } else {
        p->inst = insts[rnd_below(sizeof insts)];
        p->id = rnd_below(8) ? (uint8_t)rnd_below(253) : DXL_ID_BROADCAST;
        dxl_build_instruction(p->wire, sizeof p->wire, p->id, p->inst, p->params, p->n,
                              &p->wire_len);
    }
}

/* ---- Decoding into a log ---- */
typedef struct {
    dxl_event_kind kind;
    dxl_reject reason;
    uint8_t id, inst, err;
    bool status, fast, raw_ok;
    size_t n, raw_len;
    uint8_t params[MAXP + 64];
} rec;

#define MAXREC 4000
static rec log_a[MAXREC], log_b[MAXREC];
static uint8_t dbuf[70000];

/* Feed stream[0..n) to a fresh decoder with capacity cap in chunks (chunk 0: random 1..64),
 * calling the timeout before each offset listed in cuts[] and at the end; log every event.
 * Checks the counters. Returns the number of events. */
static size_t run(const uint8_t *stream, size_t n, size_t cap, size_t chunk, const size_t *cuts,
                  size_t n_cuts, rec *out)
{
    dxl_decoder d;
    dxl_event ev;
    size_t nev = 0, pos = 0, cut = 0, packets = 0, rejects = 0;
    CHECK_EQ(dxl_decoder_init(&d, dbuf, cap), DXL_OK);
    for (;;) {
        size_t stop = cut < n_cuts ? cuts[cut] : n;
        size_t want = chunk ? chunk : 1 + rnd_below(64);
        if (want > stop - pos)
            want = stop - pos;
        const uint8_t *p = stream + pos;
        size_t left = want;
        bool timed_out = false;
        if (want == 0) {
            dxl_decoder_timeout(&d);
            timed_out = true;
        }
        for (;;) {
            size_t used = dxl_decoder_feed(&d, p, left, &ev);
            p += used, left -= used;
            if (ev.kind == DXL_EV_NONE)
                break;
            if (nev < MAXREC) {
                rec *r = &out[nev];
                memset(r, 0, sizeof *r);
                r->kind = ev.kind;
                r->reason = ev.reason;
                r->raw_len = ev.pkt.raw_len;
                if (ev.kind == DXL_EV_PACKET) {
                    r->id = ev.pkt.id;
                    r->inst = ev.pkt.inst;
                    r->err = ev.pkt.error;
                    r->status = ev.pkt.is_status;
                    r->fast = ev.pkt.is_fast;
                    r->n = ev.pkt.n_params;
                    if (r->n <= sizeof r->params)
                        memcpy(r->params, ev.pkt.params, r->n);
                    /* raw is the packet's wire bytes: a CRC-consistent frame with its LEN. */
                    r->raw_ok = ev.pkt.raw && ev.pkt.raw_len == dxl_get_u16(ev.pkt.raw + 5) + 7u &&
                                dxl_crc16(ev.pkt.raw, ev.pkt.raw_len - 2) ==
                                    dxl_get_u16(ev.pkt.raw + ev.pkt.raw_len - 2);
                }
            }
            nev++;
            if (ev.kind == DXL_EV_PACKET)
                packets++;
            else
                rejects++;
        }
        pos += want;
        if (timed_out) {
            if (cut >= n_cuts)
                break;
            cut++;
        }
    }
    size_t sum = 0;
    for (int r = 1; r < DXL_REJECT_COUNT; r++)
        sum += d.counters.rejects[r];
    CHECK_EQ(d.counters.bytes, n);
    CHECK_EQ(d.counters.packets, packets);
    CHECK_EQ(sum, rejects);
    CHECK(!dxl_decoder_busy(&d));
    return nev;
}

static bool rec_is(const rec *r, const pkt *p)
{
    return r->kind == DXL_EV_PACKET && r->id == p->id && r->inst == p->inst && r->err == p->err &&
           r->status == p->status && r->fast == p->fast && r->n == p->n &&
           (p->n == 0 || memcmp(r->params, p->params, p->n) == 0);
}

static bool same_logs(const rec *a, size_t na, const rec *b, size_t nb)
{
    if (na != nb)
        return false;
    for (size_t i = 0; i < na && i < MAXREC; i++)
        if (a[i].kind != b[i].kind || a[i].reason != b[i].reason || a[i].n != b[i].n ||
            a[i].raw_len != b[i].raw_len || a[i].id != b[i].id ||
            memcmp(a[i].params, b[i].params, a[i].n) != 0)
            return false;
    return true;
}

/* ---- Tests ---- */

static uint8_t stream[400000];
static pkt pk[400];

/* Random packets back to back decode to themselves, whatever the chunking. */
static void test_round_trip(void)
{
    size_t n = 0, np = 300;
    for (size_t i = 0; i < np; i++) {
        random_packet(&pk[i], MAXP);
        memcpy(stream + n, pk[i].wire, pk[i].wire_len);
        n += pk[i].wire_len;
    }
    const size_t chunks[3] = { 1, 0, n };
    size_t first = 0;
    for (int c = 0; c < 3; c++) {
        rec *log = c == 0 ? log_a : log_b;
        size_t nev = run(stream, n, 1024, chunks[c], NULL, 0, log);
        CHECK_EQ(nev, np);
        int bad = 0, raw_bad = 0;
        for (size_t i = 0; i < np && i < nev; i++) {
            bad += !rec_is(&log[i], &pk[i]);
            raw_bad += !log[i].raw_ok || log[i].raw_len != pk[i].wire_len;
        }
        CHECK_EQ(bad, 0);
        CHECK_EQ(raw_bad, 0);
        if (c == 0)
            first = nev;
        else
            CHECK(same_logs(log_a, first, log_b, nev));
    }
    /* raw is exactly the wire bytes. */
    dxl_decoder d;
    dxl_event ev;
    int bad = 0;
    dxl_decoder_init(&d, dbuf, 1024);
    for (size_t i = 0; i < 50; i++) {
        size_t used = dxl_decoder_feed(&d, pk[i].wire, pk[i].wire_len, &ev);
        bad += used != pk[i].wire_len || ev.kind != DXL_EV_PACKET ||
               ev.pkt.raw_len != pk[i].wire_len ||
               memcmp(ev.pkt.raw, pk[i].wire, pk[i].wire_len) != 0;
    }
    CHECK_EQ(bad, 0);
}

/* SDK formulation: copy, and after an input FF FF FD (by input index) add an FD. */
static size_t stuff_ref(const uint8_t *in, size_t n, uint8_t *out)
{
    size_t o = 0;
    for (size_t i = 0; i < n; i++) {
        out[o++] = in[i];
        if (i >= 2 && in[i] == 0xFD && in[i - 1] == 0xFF && in[i - 2] == 0xFF)
            out[o++] = 0xFD;
    }
    return o;
}

static void test_stuffing(void)
{
    /* docs/protocol.md section 1.6: data FF FF FD -> FF FF FD FD, FF FF FD FD -> FF FF FD FD FD;
     * and the value 0xFDFFFF00 written to Goal Position. */
    uint8_t out[64];
    size_t n;
    const uint8_t a[3] = { 0xFF, 0xFF, 0xFD }, a_s[4] = { 0xFF, 0xFF, 0xFD, 0xFD };
    const uint8_t b[4] = { 0xFF, 0xFF, 0xFD, 0xFD }, b_s[5] = { 0xFF, 0xFF, 0xFD, 0xFD, 0xFD };
    CHECK_EQ(dxl_stuff(a, 3, out, sizeof out, &n), DXL_OK);
    CHECK(n == 4 && memcmp(out, a_s, 4) == 0);
    CHECK_EQ(dxl_stuff(b, 4, out, sizeof out, &n), DXL_OK);
    CHECK(n == 5 && memcmp(out, b_s, 5) == 0);
    CHECK_EQ(dxl_stuff(a, 3, out, 3, &n), DXL_E_NOSPACE);
    CHECK_EQ(dxl_unstuff(b_s, 5, out), 4);
    CHECK(memcmp(out, b, 4) == 0);

    uint8_t val[4], w[32];
    dxl_put_u32(val, 0xFDFFFF00u);
    CHECK_EQ(dxl_build_write(w, sizeof w, 1, 116, val, 4, &n), DXL_OK);
    const uint8_t body[] = { 0x03, 0x74, 0x00, 0x00, 0xFF, 0xFF, 0xFD, 0xFD };
    CHECK_EQ(n, 7 + sizeof body + 2);
    CHECK_EQ(dxl_get_u16(w + 5), sizeof body + 2); /* LEN counts the stuffing byte */
    CHECK(memcmp(w + 7, body, sizeof body) == 0);
    CHECK_EQ(dxl_get_u16(w + n - 2), dxl_crc16(w, n - 2)); /* CRC over the stuffed bytes */

    /* Random data: agrees with the SDK rule, inverts, and leaves no header in the body. */
    int bad = 0;
    for (int t = 0; t < 3000; t++) {
        uint8_t in[48], s[80], r[80], u[80];
        size_t len = rnd_below(49), sn, rn;
        fill_tricky(in, len);
        if (dxl_stuff(in, len, s, sizeof s, &sn) != DXL_OK) {
            bad++;
            continue;
        }
        rn = stuff_ref(in, len, r);
        bad += sn != rn || memcmp(s, r, sn) != 0;
        bad += sn > DXL_STUFFED_MAX(len);
        bad += dxl_unstuff(s, sn, u) != len || memcmp(u, in, len) != 0;
        for (size_t i = 2; i < sn; i++)
            if (s[i - 2] == 0xFF && s[i - 1] == 0xFF && s[i] == 0xFD)
                bad += i + 1 >= sn || s[i + 1] != 0xFD;
        bad += dxl_unstuff(s, sn, s) != len || memcmp(s, in, len) != 0; /* in place */
    }
    CHECK_EQ(bad, 0);
}

/* Every single-byte corruption of a packet is detected, and the next packet is recovered. */
static void test_corruption(void)
{
    int undetected = 0, lost = 0, trials = 0;
    pkt q;
    static pkt p;
    for (int t = 0; t < 60; t++) {
        random_packet(&p, 40);
        random_packet(&q, 40);
        for (size_t i = 0; i < p.wire_len; i++) {
            for (int k = 0; k < 6; k++) {
                size_t n = 0;
                memcpy(stream, p.wire, p.wire_len);
                stream[i] ^= (uint8_t)(1 + rnd_below(255));
                n = p.wire_len;
                memcpy(stream + n, q.wire, q.wire_len);
                n += q.wire_len;
                size_t nev = run(stream, n, 70000, 0, NULL, 0, log_a);
                size_t q_seen = 0, others = 0, rejects = 0;
                for (size_t e = 0; e < nev; e++) {
                    if (log_a[e].kind == DXL_EV_REJECT)
                        rejects++;
                    else if (rec_is(&log_a[e], &q))
                        q_seen++;
                    else
                        others++;
                }
                /* Never accepted; reported, except a broken FF FF FD (or a reserved byte
                 * turned into the stuffing FD): then no header was ever seen. */
                undetected += others != 0 || (rejects == 0 && i >= 4);
                lost += q_seen != 1;
                trials++;
            }
        }
    }
    printf("corruption: %d trials, %d undetected, %d next packets lost\n", trials, undetected,
           lost);
    CHECK(trials > 1000);
    CHECK_EQ(undetected, 0);
    CHECK_EQ(lost, 0);
}

/* Garbage between packets (random bytes and header fragments): every packet still arrives, in
 * order, and the events do not depend on the chunking. */
static void test_garbage(void)
{
    static const uint8_t frags[][7] = {
        { 0xFF },
        { 0xFF, 0xFF },
        { 0xFF, 0xFF, 0xFD },
        { 0xFF, 0xFF, 0xFD, 0xFD },
        { 0xFF, 0xFF, 0xFD, 0x00 },
        { 0xFF, 0xFF, 0xFD, 0x00, 0x01 },
        { 0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x05 },
        { 0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x40, 0x00 },
        { 0xFF, 0xFF, 0xFD, 0x07 },
        { 0xFF, 0xFF, 0xFD, 0x00, 0xFD },
        { 0xFD, 0xFD },
    };
    static const size_t frag_len[] = { 1, 1 + 1, 3, 4, 4, 5, 6, 7, 4, 5, 2 };
    for (int round = 0; round < 2; round++) {
        size_t cap = round == 0 ? 1024 : 300; /* the second overflows on fake LENs */
        size_t n = 0, np = 200;
        for (size_t i = 0; i < np; i++) {
            size_t g = rnd_below(4);
            for (size_t j = 0; j < g; j++) {
                if (rnd_below(2)) {
                    size_t f = rnd_below(sizeof frag_len / sizeof frag_len[0]);
                    memcpy(stream + n, frags[f], frag_len[f]);
                    n += frag_len[f];
                } else {
                    stream[n++] = (uint8_t)rnd();
                }
            }
            random_packet(&pk[i], 120);
            memcpy(stream + n, pk[i].wire, pk[i].wire_len);
            n += pk[i].wire_len;
        }
        size_t na = run(stream, n, cap, 1, NULL, 0, log_a);
        size_t nb = run(stream, n, cap, 0, NULL, 0, log_b);
        CHECK(same_logs(log_a, na, log_b, nb));
        size_t k = 0, rejects = 0, strays = 0;
        for (size_t e = 0; e < na && e < MAXREC; e++) {
            if (log_a[e].kind == DXL_EV_REJECT)
                rejects++;
            else if (k < np && rec_is(&log_a[e], &pk[k]))
                k++;
            else
                strays++;
        }
        CHECK_EQ(k, np);
        CHECK_EQ(strays, 0);
        CHECK(rejects > 10);
    }
}

/* A packet larger than the buffer is reported once and the next one is decoded. */
static void test_overflow(void)
{
    uint8_t params[100], big[200], small[32];
    size_t nb, ns, n = 0;
    for (size_t i = 0; i < sizeof params; i++)
        params[i] = (uint8_t)(i % 3 ? 0xFF : 0xFD); /* plenty of stuffing */
    params[sizeof params - 1] = 0x11;
    CHECK_EQ(dxl_build_write(big, sizeof big, 5, 200, params, sizeof params, &nb), DXL_OK);
    CHECK_EQ(dxl_build_ping(small, sizeof small, 9, &ns), DXL_OK);
    memcpy(stream, big, nb);
    memcpy(stream + nb, small, ns);
    n = nb + ns;
    /* A fast reply too large, with data free of header patterns. */
    uint8_t data[3][30];
    dxl_fast_block blk[3];
    for (int k = 0; k < 3; k++) {
        for (int j = 0; j < 30; j++)
            data[k][j] = (uint8_t)(j * 7 + k);
        blk[k] = (dxl_fast_block){ (uint8_t)(10 + k), 0, 30, data[k] };
    }
    size_t nf;
    CHECK_EQ(dxl_build_fast_reply(stream + n, 200, blk, 3, &nf), DXL_OK);
    n += nf;
    memcpy(stream + n, small, ns);
    n += ns;
    for (int c = 0; c < 2; c++) {
        size_t nev = run(stream, n, 48, c ? 0 : 1, NULL, 0, log_a);
        CHECK_EQ(nev, 4);
        CHECK(log_a[0].kind == DXL_EV_REJECT && log_a[0].reason == DXL_REJECT_OVERFLOW);
        CHECK_EQ(log_a[0].raw_len, 7);
        CHECK(log_a[1].kind == DXL_EV_PACKET && log_a[1].id == 9);
        CHECK(log_a[2].kind == DXL_EV_REJECT && log_a[2].reason == DXL_REJECT_OVERFLOW);
        CHECK(log_a[3].kind == DXL_EV_PACKET && log_a[3].id == 9);
    }
    /* Just fits: decoded, the unstuffed params kept in place (no room after: raw is NULL). */
    dxl_decoder d;
    dxl_event ev;
    dxl_decoder_init(&d, dbuf, nb);
    CHECK_EQ(dxl_decoder_feed(&d, big, nb, &ev), nb);
    CHECK_EQ(ev.kind, DXL_EV_PACKET);
    CHECK(ev.pkt.raw == NULL && ev.pkt.n_params == sizeof params + 2);
    CHECK(memcmp(ev.pkt.params + 2, params, sizeof params) == 0);
    /* With room, both. */
    dxl_decoder_init(&d, dbuf, 2 * nb);
    CHECK_EQ(dxl_decoder_feed(&d, big, nb, &ev), nb);
    CHECK(ev.kind == DXL_EV_PACKET && ev.pkt.raw && ev.pkt.raw_len == nb);
    CHECK(memcmp(ev.pkt.raw, big, nb) == 0 && memcmp(ev.pkt.params + 2, params, 100) == 0);
}

/* A packet cut at any byte and followed by silence is reported truncated once (when its
 * header was complete), and the next packet is decoded; without the silence, the next packet
 * is still recovered. */
static void test_truncation(void)
{
    static pkt p, q;
    int bad = 0;
    for (int t = 0; t < 30; t++) {
        do {
            random_packet(&p, 60);
        } while (p.fast);
        random_packet(&q, 60);
        for (size_t k = 1; k < p.wire_len; k++) {
            memcpy(stream, p.wire, k);
            memcpy(stream + k, q.wire, q.wire_len);
            size_t cut = k;
            size_t nev = run(stream, k + q.wire_len, 1024, 0, &cut, 1, log_a);
            if (k >= 4) {
                bad += nev != 2 || log_a[0].kind != DXL_EV_REJECT ||
                       log_a[0].reason != DXL_REJECT_TRUNCATED || log_a[0].raw_len != k;
            } else {
                bad += nev != 1;
            }
            bad += !rec_is(&log_a[nev - 1], &q);
            /* No silence: q arrives (maybe after the final timeout), exactly once. */
            nev = run(stream, k + q.wire_len, 1024, 0, NULL, 0, log_a);
            size_t seen = 0;
            for (size_t e = 0; e < nev; e++)
                seen += rec_is(&log_a[e], &q);
            bad += seen != 1;
        }
    }
    CHECK_EQ(bad, 0);
}

/* Each rejection reason, with what is known of the packet, and the next packet after it. */
static void check_reject(const uint8_t *bad, size_t nbad, dxl_reject why, bool id_known)
{
    uint8_t next[16];
    size_t nn, n;
    dxl_build_ping(next, sizeof next, 42, &nn);
    memcpy(stream, bad, nbad);
    memcpy(stream + nbad, next, nn);
    n = nbad + nn;
    dxl_decoder d;
    dxl_event ev;
    dxl_decoder_init(&d, dbuf, 256);
    const uint8_t *p = stream;
    int reasons = 0, got_next = 0, other = 0;
    bool idk = false;
    for (;;) {
        size_t used = dxl_decoder_feed(&d, p, n, &ev);
        p += used, n -= used;
        if (ev.kind == DXL_EV_NONE)
            break;
        if (ev.kind == DXL_EV_REJECT && ev.reason == why) {
            reasons++;
            idk = ev.id_known;
        } else if (ev.kind == DXL_EV_PACKET && ev.pkt.id == 42) {
            got_next++;
        } else {
            other++;
        }
    }
    CHECK_EQ(reasons, 1);
    CHECK_EQ(got_next, 1);
    CHECK_EQ(other, 0);
    CHECK_EQ(idk, id_known);
    CHECK_EQ(d.counters.rejects[why], 1);
}

static void test_reasons(void)
{
    uint8_t b[32];
    size_t n;
    const uint8_t p3[3] = { 1, 2, 3 };
    /* Unknown instruction 0x07, good CRC: a device answers it with Instruction Error. */
    CHECK_EQ(dxl_build_instruction(b, sizeof b, 3, 0x07, p3, 3, &n), DXL_OK);
    check_reject(b, n, DXL_REJECT_UNKNOWN_INSTRUCTION, true);
    /* Bad CRC. */
    CHECK_EQ(dxl_build_read(b, sizeof b, 3, 132, 4, &n), DXL_OK);
    b[n - 1] ^= 0x40;
    check_reject(b, n, DXL_REJECT_BAD_CRC, true);
    /* LEN 2; status with LEN 3. */
    const uint8_t len2[] = { 0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x02, 0x00, 0x01, 0x00 };
    check_reject(len2, sizeof len2, DXL_REJECT_BAD_LENGTH, true);
    const uint8_t st3[] = { 0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x03, 0x00, 0x55, 0x00, 0x00 };
    check_reject(st3, sizeof st3, DXL_REJECT_BAD_LENGTH, true);
    /* Reserved byte 0x01; ID 0xFD and 0xFF. */
    const uint8_t rsv[] = { 0xFF, 0xFF, 0xFD, 0x01, 0x01, 0x03, 0x00, 0x01 };
    check_reject(rsv, sizeof rsv, DXL_REJECT_BAD_RESERVED, false);
    const uint8_t idfd[] = { 0xFF, 0xFF, 0xFD, 0x00, 0xFD, 0x03, 0x00 };
    check_reject(idfd, sizeof idfd, DXL_REJECT_BAD_ID, false);
    const uint8_t idff[] = { 0xFF, 0xFF, 0xFD, 0x00, 0xFF, 0x03, 0x00 };
    check_reject(idff, sizeof idff, DXL_REJECT_BAD_ID, false);
    /* A packet cut short by the next one: its header appears, unstuffed, inside the body. */
    const uint8_t hdr[] = {
        0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x20, 0x00, 0x03, 0x74, 0x00, 0xFF, 0xFF
    };
    check_reject(hdr, sizeof hdr, DXL_REJECT_INTERRUPTED, true);

    /* FF FF FD FD outside a packet is stuffing, not a header: nothing reported. */
    dxl_decoder d;
    dxl_event ev;
    const uint8_t stuffing[] = { 0xFF, 0xFF, 0xFD, 0xFD, 0x00, 0x01, 0x03, 0x00, 0x01 };
    dxl_decoder_init(&d, dbuf, 256);
    CHECK_EQ(dxl_decoder_feed(&d, stuffing, sizeof stuffing, &ev), sizeof stuffing);
    CHECK_EQ(ev.kind, DXL_EV_NONE);
    CHECK(!dxl_decoder_busy(&d));
    CHECK_EQ(d.counters.discarded, sizeof stuffing);
    /* A timeout with nothing in progress reports nothing. */
    dxl_decoder_timeout(&d);
    CHECK_EQ(dxl_decoder_feed(&d, NULL, 0, &ev), 0);
    CHECK_EQ(ev.kind, DXL_EV_NONE);
    CHECK_EQ(dxl_decoder_init(&d, dbuf, DXL_DECODER_MIN_CAP - 1), DXL_E_BAD_ARG);
}

/* Builders never write past cap and report each bad argument. */
static void test_builder_errors(void)
{
    uint8_t b[300];
    size_t n = 123;
    const uint8_t data[4] = { 0xFF, 0xFF, 0xFD, 0x00 };
    size_t full;
    CHECK_EQ(dxl_build_write(b, sizeof b, 1, 7, data, 4, &full), DXL_OK);
    int bad = 0;
    for (size_t cap = 0; cap < full; cap++) {
        memset(b, 0xAA, sizeof b);
        bad += dxl_build_write(b, cap, 1, 7, data, 4, &n) != DXL_E_NOSPACE || n != 0;
        for (size_t i = cap; i < sizeof b; i++)
            bad += b[i] != 0xAA;
    }
    CHECK_EQ(bad, 0);
    const uint8_t ids[3] = { 1, 2, 1 };
    CHECK_EQ(dxl_build_read(b, sizeof b, DXL_ID_BROADCAST, 0, 1, &n), DXL_E_BAD_ID);
    CHECK_EQ(dxl_build_ping(b, sizeof b, 0xFD, &n), DXL_E_BAD_ID);
    CHECK_EQ(dxl_build_ping(b, sizeof b, 0xFF, &n), DXL_E_BAD_ID);
    CHECK_EQ(dxl_build_ping(b, sizeof b, 253, &n), DXL_E_BAD_ID);
    CHECK_EQ(dxl_build_ping(b, sizeof b, 252, &n), DXL_OK);
    CHECK_EQ(dxl_build_status(b, sizeof b, DXL_ID_BROADCAST, 0, NULL, 0, &n), DXL_E_BAD_ID);
    CHECK_EQ(dxl_build_factory_reset(b, sizeof b, 1, 0x03, &n), DXL_E_BAD_ARG);
    CHECK_EQ(dxl_build_backup(b, sizeof b, 1, 0x03, &n), DXL_E_BAD_ARG);
    CHECK_EQ(dxl_build_clear(b, sizeof b, 1, 0, &n), DXL_E_BAD_ARG);
    CHECK_EQ(dxl_build_sync_read(b, sizeof b, 0, 4, ids, 3, &n), DXL_E_BAD_ARG); /* dup */
    CHECK_EQ(dxl_build_sync_read(b, sizeof b, 0, 4, ids, 0, &n), DXL_E_BAD_ARG);
    CHECK_EQ(dxl_build_sync_read(b, sizeof b, 0, 4, ids, 2, &n), DXL_OK);
    const uint8_t bcast[1] = { DXL_ID_BROADCAST };
    CHECK_EQ(dxl_build_fast_sync_read(b, sizeof b, 0, 4, bcast, 1, &n), DXL_E_BAD_ID);
    CHECK_EQ(dxl_build_sync_write(b, sizeof b, 0, 4, ids, 2, NULL, &n), DXL_E_BAD_ARG);
    const dxl_bulk_read_item dup[2] = { { 1, 0, 1 }, { 1, 4, 1 } };
    CHECK_EQ(dxl_build_bulk_read(b, sizeof b, dup, 2, &n), DXL_E_BAD_ARG);
    CHECK_EQ(dxl_build_instruction(b, sizeof b, 1, 0x03, NULL, 5, &n), DXL_E_BAD_ARG);
    /* LEN beyond 16 bits. */
    static uint8_t huge[70000], zeros[65536];
    CHECK_EQ(dxl_build_write(huge, sizeof huge, 1, 0, zeros, 65531, &n), DXL_E_TOO_LONG);
    CHECK_EQ(dxl_build_write(huge, sizeof huge, 1, 0, zeros, 65530, &n), DXL_OK);
    CHECK_EQ(dxl_get_u16(huge + 5), 65535);
    /* The size macros are exact for the worst case, (FF FF FD) repeated. */
    static uint8_t pat[300], out[500];
    for (size_t i = 0; i < sizeof pat; i++)
        pat[i] = i % 3 == 2 ? 0xFD : 0xFF;
    for (size_t k = 0; k <= 100; k += 7) {
        bad += dxl_build_instruction(out, sizeof out, 1, 0x03, pat, 3 * k, &n) != DXL_OK ||
               n != DXL_INST_SIZE_MAX(3 * k);
        bad += dxl_build_status(out, sizeof out, 1, 0, pat, 3 * k, &n) != DXL_OK ||
               n != DXL_STATUS_SIZE_MAX(3 * k);
        bad += dxl_build_instruction(out, DXL_INST_SIZE_MAX(3 * k) - 1, 1, 0x03, pat, 3 * k, &n) !=
               DXL_E_NOSPACE;
    }
    CHECK_EQ(bad, 0);
    /* A fast reply that does not fit. */
    const dxl_fast_block blk = { 1, 0, 4, data };
    for (size_t cap = 0; cap < 16; cap++)
        bad += dxl_build_fast_reply(b, cap, &blk, 1, &n) != DXL_E_NOSPACE;
    CHECK_EQ(bad, 0);
    CHECK_EQ(dxl_build_fast_reply(b, 16, &blk, 1, &n), DXL_OK);
    CHECK_EQ(n, 16);
}

/* Random group instructions: each device finds its part; devices that build the fast reply
 * block by block from their slots alone produce the builder's whole reply, which parses back. */
static void test_groups(void)
{
    int bad = 0;
    for (int t = 0; t < 300; t++) {
        uint8_t ids[20], data[20 * 8], used[256] = { 0 };
        size_t count = 1 + rnd_below(20);
        uint16_t len = (uint16_t)rnd_below(9), addr = (uint16_t)rnd();
        for (size_t k = 0; k < count; k++) {
            do {
                ids[k] = (uint8_t)rnd_below(253);
            } while (used[ids[k]]);
            used[ids[k]] = 1;
        }
        fill_tricky(data, count * len);
        uint8_t w[400];
        size_t n;
        dxl_event ev;
        dxl_decoder d;
        if (dxl_build_sync_write(w, sizeof w, addr, len, ids, count, data, &n) != DXL_OK) {
            bad++;
            continue;
        }
        dxl_decoder_init(&d, dbuf, 1024);
        bad += dxl_decoder_feed(&d, w, n, &ev) != n || ev.kind != DXL_EV_PACKET;
        for (size_t k = 0; k < count; k++) {
            dxl_write_slot s;
            bad += dxl_find_write_slot(&ev.pkt, ids[k], &s) != DXL_OK || s.addr != addr ||
                   s.len != len || (len && memcmp(s.data, data + k * len, len) != 0);
        }
        /* Bulk read with random lengths, then the fast reply built device by device. */
        dxl_bulk_read_item items[20];
        uint16_t lens[20];
        dxl_fast_block blk[20];
        uint8_t vals[20][8];
        for (size_t k = 0; k < count; k++) {
            items[k] = (dxl_bulk_read_item){ ids[k], (uint16_t)rnd(), (uint16_t)rnd_below(9) };
            lens[k] = items[k].len;
            fill_tricky(vals[k], lens[k]);
            blk[k] = (dxl_fast_block){ ids[k], (uint8_t)rnd_below(2), lens[k], vals[k] };
        }
        bad += dxl_build_fast_bulk_read(w, sizeof w, items, count, &n) != DXL_OK;
        dxl_decoder_init(&d, dbuf, 1024);
        bad += dxl_decoder_feed(&d, w, n, &ev) != n || ev.kind != DXL_EV_PACKET;
        uint8_t bus[400], whole[400];
        size_t bus_len = 0, whole_len = 0;
        for (size_t k = 0; k < count; k++) {
            dxl_read_slot s;
            bad += dxl_find_read_slot(&ev.pkt, ids[k], &s) != DXL_OK || s.index != k ||
                   s.count != count || s.addr != items[k].addr || s.len != items[k].len;
            if (s.index == 0)
                bad += dxl_build_fast_header(bus, sizeof bus, s.total, s.count, &bus_len) != DXL_OK;
            bad += bus_len != DXL_HEADER_SIZE + s.before + 4 * s.index;
            bad += dxl_append_fast_block(bus, sizeof bus, &bus_len, &blk[k]) != DXL_OK;
        }
        bad += dxl_build_fast_reply(whole, sizeof whole, blk, count, &whole_len) != DXL_OK;
        bad += bus_len != whole_len || memcmp(bus, whole, bus_len) != 0;
        dxl_decoder_init(&d, dbuf, 1024);
        bad += dxl_decoder_feed(&d, bus, bus_len, &ev) != bus_len || ev.kind != DXL_EV_PACKET ||
               !ev.pkt.is_fast;
        dxl_fast_block got[20];
        size_t good;
        bad +=
            dxl_parse_fast_reply(ev.pkt.raw, ev.pkt.raw_len, lens, count, got, &good) != DXL_OK ||
            good != count;
        for (size_t k = 0; k < count; k++)
            bad += got[k].id != ids[k] || got[k].err != blk[k].err || got[k].len != lens[k] ||
                   (lens[k] && memcmp(got[k].data, vals[k], lens[k]) != 0);
    }
    CHECK_EQ(bad, 0);
}

int main(int argc, char **argv)
{
    if (argc > 1)
        rng_state = strtoull(argv[1], NULL, 0) | 1u;
    test_stuffing();
    test_round_trip();
    test_corruption();
    test_garbage();
    test_overflow();
    test_truncation();
    test_reasons();
    test_builder_errors();
    test_groups();
    return test_summary();
}
