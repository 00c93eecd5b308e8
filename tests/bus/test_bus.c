/* Transactions of common/bus over an in-memory pipe transport with a virtual clock, against
 * a scripted responder built from the dxl codec's device-side parsers and status builders.
 * Independent truths: the e-manual's packet bytes (docs/protocol.md section 1.5) for what the bus
 * sends and for two literal replies; the responder's own memory for what reads return; the timeout
 * formula worked by hand; the virtual clock for where each deadline falls. */
#include "bus.h"
#include "dxl.h"
#include "test.h"

#include <string.h>

/* ---- The responder: up to 4 devices with 700 bytes of control table each ---------------- */

typedef enum {
    F_NONE,      /* correct reply */
    F_SILENT,    /* no reply */
    F_ECHO,      /* the instruction echoed first (half-duplex adapter) */
    F_GARBAGE,   /* junk bytes first */
    F_JUNK_ONLY, /* junk bytes instead of the reply */
    F_CRC,       /* last CRC byte flipped */
    F_WRONG_ID,  /* the reply comes from another ID */
    F_ERROR,     /* the ERR byte is `err`; no params when an error number is set */
    F_CUT,       /* the last `arg` bytes never come */
    F_SHORT,     /* `arg` params fewer */
    F_LONG,      /* `arg` params more */
    F_LATE,      /* the reply arrives `arg` us after the write */
    F_STALE,     /* first a late reply to an earlier READ of 2 bytes from the same ID */
} fault;

typedef struct {
    fault f;
    uint8_t err;
    int arg;
    int target; /* group reads: which device's reply (index in the list) gets the fault */
} step;

#define NDEV 4
static const uint8_t dev_ids[NDEV] = { 1, 2, 3, 7 };

typedef struct {
    uint64_t now; /* virtual microseconds */
    /* Bytes on their way to the bus, available from avail_at. */
    uint8_t rx[8192];
    size_t rx_len, rx_pos;
    uint64_t avail_at;
    size_t chunk; /* most bytes one read returns (exercise chunking) */
    /* What the bus sent. */
    uint8_t sent[4096];
    size_t sent_len; /* the last write */
    unsigned writes, flushes;
    /* Behaviour per instruction received (then F_NONE). */
    step script[8];
    unsigned n_script, pos;
    /* Devices. */
    bool present[NDEV];
    uint8_t mem[NDEV][700];
    uint16_t model;
    uint8_t fw;
    uint32_t baud;
    bool noise; /* the line never goes quiet: junk at 1 Mbaud (10 us a byte) */
} pipe_t;

static int dev_index(uint8_t id)
{
    for (int k = 0; k < NDEV; k++)
        if (dev_ids[k] == id)
            return k;
    return -1;
}

static void queue(pipe_t *p, const uint8_t *b, size_t n)
{
    if (p->rx_len + n > sizeof p->rx)
        n = sizeof p->rx - p->rx_len;
    memcpy(p->rx + p->rx_len, b, n);
    p->rx_len += n;
}

static const uint8_t junk[] = { 0x00, 0x13, 0xFF, 0xFF, 0x42, 0xFD, 0x99, 0xFF };

/* Emit one status packet of device id with params, with fault s applied. */
static void reply(pipe_t *p, const step *s, uint8_t id, uint8_t err, const uint8_t *params,
                  size_t n)
{
    uint8_t pkt[2048];
    size_t len = 0;
    uint8_t extra[2048];
    if (s->f == F_SILENT)
        return;
    if (s->f == F_JUNK_ONLY) {
        queue(p, junk, sizeof junk);
        return;
    }
    if (s->f == F_WRONG_ID)
        id = (uint8_t)(id + 10);
    if (s->f == F_ERROR) {
        err = s->err;
        if (err & DXL_ERR_NUMBER_MASK)
            n = 0;
    }
    if (s->f == F_SHORT)
        n -= (size_t)s->arg;
    if (s->f == F_LONG) {
        memcpy(extra, params, n);
        memset(extra + n, 0xAB, (size_t)s->arg);
        params = extra;
        n += (size_t)s->arg;
    }
    CHECK(dxl_build_status(pkt, sizeof pkt, id, err, params, n, &len) == DXL_OK);
    if (s->f == F_CRC)
        pkt[len - 1] ^= 0x01;
    if (s->f == F_CUT)
        len -= (size_t)s->arg;
    if (s->f == F_GARBAGE)
        queue(p, junk, sizeof junk);
    if (s->f == F_STALE) {
        uint8_t old[32];
        size_t olen = 0;
        const uint8_t two[2] = { 0xEE, 0xEE };
        CHECK(dxl_build_status(old, sizeof old, id, 0, two, 2, &olen) == DXL_OK);
        queue(p, old, olen);
    }
    queue(p, pkt, len);
}

/* The device side: act on one instruction packet the bus sent. */
static void respond(pipe_t *p, const dxl_packet *in)
{
    step none = { F_NONE, 0, 0, 0 };
    step s = p->pos < p->n_script ? p->script[p->pos] : none;
    p->pos++;
    p->rx_len = p->rx_pos = 0;
    p->avail_at = p->now + (s.f == F_LATE ? (uint64_t)s.arg : 0u);
    if (s.f == F_ECHO)
        queue(p, in->raw, in->raw_len);
    int k = dev_index(in->id);
    bool unicast = k >= 0 && p->present[k];
    switch (in->inst) {
    case DXL_INST_PING: {
        uint8_t v[3] = { (uint8_t)(p->model & 0xFF), (uint8_t)(p->model >> 8), p->fw };
        if (unicast)
            reply(p, &s, in->id, 0, v, 3);
        /* Broadcast: every present device, in ID order; the fault hits the target'th. */
        for (int d = 0, i = 0; in->id == DXL_ID_BROADCAST && d < NDEV; d++)
            if (p->present[d])
                reply(p, i++ == s.target ? &s : &none, dev_ids[d], 0, v, 3);
        break;
    }
    case DXL_INST_READ: {
        uint16_t addr, len;
        if (unicast && dxl_parse_read(in, &addr, &len) == DXL_OK && addr + len <= 700)
            reply(p, &s, in->id, 0, p->mem[k] + addr, len);
        break;
    }
    case DXL_INST_WRITE:
    case DXL_INST_REG_WRITE:
    case DXL_INST_SYNC_WRITE: {
        for (int d = 0; d < NDEV; d++) {
            dxl_write_slot w;
            if (!p->present[d])
                continue;
            if (in->inst != DXL_INST_SYNC_WRITE && d != k && in->id != DXL_ID_BROADCAST)
                continue;
            if (dxl_find_write_slot(in, dev_ids[d], &w) == DXL_OK && w.addr + w.len <= 700 &&
                in->inst != DXL_INST_REG_WRITE)
                memcpy(p->mem[d] + w.addr, w.data, w.len);
        }
        if (unicast && in->inst != DXL_INST_SYNC_WRITE)
            reply(p, &s, in->id, 0, NULL, 0);
        break;
    }
    case DXL_INST_ACTION:
    case DXL_INST_REBOOT:
    case DXL_INST_FACTORY_RESET:
        if (unicast)
            reply(p, &s, in->id, 0, NULL, 0);
        break;
    case DXL_INST_SYNC_READ:
    case DXL_INST_BULK_READ:
        /* Replies in list order: each present listed device's slot, by its index. */
        {
            size_t count = 0;
            dxl_read_slot slots[NDEV];
            int who[NDEV];
            for (int d = 0; d < NDEV; d++) {
                dxl_read_slot sl;
                if (p->present[d] && dxl_find_read_slot(in, dev_ids[d], &sl) == DXL_OK) {
                    slots[count] = sl;
                    who[count] = d;
                    count++;
                }
            }
            for (size_t i = 0; i < NDEV; i++) /* by list index */
                for (size_t j = 0; j < count; j++)
                    if (slots[j].index == i) {
                        const step *f = (int)i == s.target ? &s : &none;
                        reply(p, f, dev_ids[who[j]], 0, p->mem[who[j]] + slots[j].addr,
                              slots[j].len);
                    }
        }
        break;
    case DXL_INST_FAST_SYNC_READ: {
        /* As on a real bus: the first device sends the header for every listed device, each
         * appends its block; an absent device stops the chain there. */
        if (s.f == F_SILENT || in->n_params < 5)
            break;
        uint16_t len = dxl_get_u16(in->params + 2);
        size_t count = in->n_params - 4;
        uint8_t pkt[2048];
        size_t n = 0;
        CHECK(dxl_build_fast_header(pkt, sizeof pkt, count * len, count, &n) == DXL_OK);
        for (size_t i = 0; i < count; i++) {
            int d = dev_index(in->params[4 + i]);
            dxl_read_slot sl;
            if (d < 0 || !p->present[d] || dxl_find_read_slot(in, dev_ids[d], &sl) != DXL_OK)
                break;
            dxl_fast_block blk = { dev_ids[d], 0, sl.len, p->mem[d] + sl.addr };
            if (s.f == F_ERROR && s.target == (int)i)
                blk.err = s.err;
            CHECK(dxl_append_fast_block(pkt, sizeof pkt, &n, &blk) == DXL_OK);
        }
        if (n == 8)
            break; /* the first device is absent: nothing at all */
        if (s.f == F_CRC)
            pkt[8 + 1 + 2] ^= 0x10; /* a data byte of the first block */
        if (s.f == F_CUT)
            n -= (size_t)s.arg;
        if (s.f == F_GARBAGE)
            queue(p, junk, sizeof junk);
        queue(p, pkt, n);
        break;
    }
    default:
        break;
    }
}

/* ---- The transport ---- */

static int p_write(void *ctx, const uint8_t *data, size_t n)
{
    pipe_t *p = ctx;
    p->writes++;
    memcpy(p->sent, data, n < sizeof p->sent ? n : sizeof p->sent);
    p->sent_len = n;
    /* Decode what was sent with the codec, as a device would. */
    uint8_t buf[2048];
    dxl_decoder d;
    dxl_decoder_init(&d, buf, sizeof buf);
    const uint8_t *q = data;
    size_t left = n;
    for (;;) {
        dxl_event ev;
        size_t used = dxl_decoder_feed(&d, q, left, &ev);
        q += used;
        left -= used;
        if (ev.kind == DXL_EV_NONE)
            break;
        if (ev.kind == DXL_EV_PACKET && !ev.pkt.is_status)
            respond(p, &ev.pkt);
    }
    return 0;
}

static int p_read(void *ctx, uint8_t *buf, size_t cap, size_t *got, uint64_t deadline)
{
    pipe_t *p = ctx;
    *got = 0;
    if (p->noise) {
        size_t n = cap < sizeof junk ? cap : sizeof junk;
        memcpy(buf, junk, n);
        p->now += 10u * n;
        *got = n;
        return 0;
    }
    if (p->rx_pos < p->rx_len && p->avail_at <= deadline) {
        if (p->now < p->avail_at)
            p->now = p->avail_at;
        size_t n = p->rx_len - p->rx_pos;
        if (n > cap)
            n = cap;
        if (n > p->chunk)
            n = p->chunk;
        memcpy(buf, p->rx + p->rx_pos, n);
        p->rx_pos += n;
        *got = n;
        return 0;
    }
    if (p->now < deadline)
        p->now = deadline;
    return 0;
}

static int p_flush(void *ctx)
{
    pipe_t *p = ctx;
    p->flushes++;
    p->rx_len = p->rx_pos = 0;
    return 0;
}

static int p_baud(void *ctx, uint32_t baud)
{
    pipe_t *p = ctx;
    p->baud = baud;
    return 0;
}

static uint64_t p_now(void *ctx)
{
    return ((pipe_t *)ctx)->now;
}

static pipe_t P;
static bus_transport T = { &P, p_write, p_read, p_flush, p_baud, p_now };
static uint8_t work[BUS_WORK_SIZE];
static bus B;

/* Fresh devices 1, 2, 3 present (7 absent), memory filled with a pattern, and a fresh bus. */
static void reset(void)
{
    memset(&P, 0, sizeof P);
    P.chunk = 5;
    P.now = 1000000;
    P.model = 1060;
    P.fw = 52;
    for (int d = 0; d < NDEV; d++) {
        P.present[d] = dev_ids[d] != 7;
        for (int a = 0; a < 700; a++)
            P.mem[d][a] = (uint8_t)(a * 3 + d * 50 + 1);
    }
    bus_config c = bus_config_default();
    c.baud = 1000000;
    c.latency_us = 1000;
    c.return_delay_us = 0;
    c.margin_us = 2000;
    CHECK(bus_init(&B, &T, work, sizeof work, &c) == BUS_OK);
}

static void script(step s)
{
    P.script[P.n_script++] = s;
}

/* The last packet sent equals the e-manual's bytes. */
static int sent_is(const uint8_t *want, size_t n)
{
    if (P.sent_len == n && memcmp(P.sent, want, n) == 0)
        return 1;
    fprintf(stderr, "    sent:");
    for (size_t i = 0; i < P.sent_len; i++)
        fprintf(stderr, " %02X", P.sent[i]);
    fprintf(stderr, "\n");
    return 0;
}

/* ---- Tests ---- */

/* What goes out: the e-manual's packets (docs/protocol.md section 1.5), byte for byte. */
static void test_packets_out(void)
{
    reset();
    static const uint8_t ping[] = { 0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x03, 0x00, 0x01, 0x19, 0x4E };
    static const uint8_t read4[] = { 0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x07, 0x00,
                                     0x02, 0x84, 0x00, 0x04, 0x00, 0x1D, 0x15 };
    static const uint8_t write512[] = { 0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x09, 0x00, 0x03,
                                        0x74, 0x00, 0x00, 0x02, 0x00, 0x00, 0xCA, 0x89 };
    static const uint8_t sync_read[] = { 0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x09, 0x00, 0x82,
                                         0x84, 0x00, 0x04, 0x00, 0x01, 0x02, 0xCE, 0xFA };
    static const uint8_t reboot[] = { 0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x03, 0x00, 0x08, 0x2F, 0x4E };
    static const uint8_t reset1[] = { 0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x04,
                                      0x00, 0x06, 0x01, 0xA1, 0xE6 };
    CHECK_EQ(bus_ping(&B, 1, NULL), BUS_OK);
    CHECK(sent_is(ping, sizeof ping));
    uint32_t v = 0;
    CHECK_EQ(bus_read32(&B, 1, 132, &v), BUS_OK);
    CHECK(sent_is(read4, sizeof read4));
    CHECK_EQ(bus_write32(&B, 1, 116, 512), BUS_OK);
    CHECK(sent_is(write512, sizeof write512));
    uint8_t data[8];
    CHECK_EQ(bus_sync_read(&B, 132, 4, (const uint8_t[]){ 1, 2 }, 2, data, NULL), BUS_OK);
    CHECK(sent_is(sync_read, sizeof sync_read));
    CHECK_EQ(bus_reboot(&B, 1), BUS_OK);
    CHECK(sent_is(reboot, sizeof reboot));
    CHECK_EQ(bus_factory_reset(&B, 1, 0x01), BUS_OK);
    CHECK(sent_is(reset1, sizeof reset1));
    CHECK_EQ(B.stats.transactions, 6);
    CHECK_EQ(B.stats.retries, 0);
}

/* The e-manual's literal replies: ping of an XM430 (model 1030, firmware 38) and an empty OK. */
static int literal_write(void *ctx, const uint8_t *data, size_t n)
{
    pipe_t *p = ctx;
    static const uint8_t ping_reply[] = { 0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x07, 0x00,
                                          0x55, 0x00, 0x06, 0x04, 0x26, 0x65, 0x5D };
    static const uint8_t ok_reply[] = { 0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x04,
                                        0x00, 0x55, 0x00, 0xA1, 0x0C };
    p->writes++;
    p->rx_len = p->rx_pos = 0;
    p->avail_at = p->now;
    if (n > 7 && data[7] == DXL_INST_PING)
        queue(p, ping_reply, sizeof ping_reply);
    else
        queue(p, ok_reply, sizeof ok_reply);
    return 0;
}

static void test_literal_replies(void)
{
    reset();
    bus_transport lt = T;
    lt.write = literal_write;
    bus b;
    CHECK(bus_init(&b, &lt, work, sizeof work, &B.config) == BUS_OK);
    bus_ping_info info = { 0, 0 };
    CHECK_EQ(bus_ping(&b, 1, &info), BUS_OK);
    CHECK_EQ(info.model, 1030);
    CHECK_EQ(info.firmware, 38);
    CHECK_EQ(bus_write8(&b, 1, 64, 1), BUS_OK);
    CHECK_EQ(bus_action(&b, 1), BUS_OK);
}

/* Reads and writes of every width round-trip through the responder's memory, including the
 * value 0xFDFFFF00 whose bytes 00 FF FF FD need stuffing both ways. */
static void test_read_write_widths(void)
{
    reset();
    bus_ping_info info;
    CHECK_EQ(bus_ping(&B, 2, &info), BUS_OK);
    CHECK_EQ(info.model, 1060);
    CHECK_EQ(info.firmware, 52);

    uint8_t v8 = 0;
    uint16_t v16 = 0;
    uint32_t v32 = 0;
    CHECK_EQ(bus_read8(&B, 1, 10, &v8), BUS_OK);
    CHECK_EQ(v8, P.mem[0][10]);
    CHECK_EQ(bus_read16(&B, 2, 20, &v16), BUS_OK);
    CHECK_EQ(v16, P.mem[1][20] | P.mem[1][21] << 8);
    CHECK_EQ(bus_write8(&B, 1, 64, 0xA5), BUS_OK);
    CHECK_EQ(P.mem[0][64], 0xA5);
    CHECK_EQ(bus_write16(&B, 2, 100, 0xBEEF), BUS_OK);
    CHECK_EQ(bus_read16(&B, 2, 100, &v16), BUS_OK);
    CHECK_EQ(v16, 0xBEEF);
    CHECK_EQ(bus_write32(&B, 3, 116, 0xFDFFFF00u), BUS_OK);
    CHECK(P.mem[2][116] == 0x00 && P.mem[2][117] == 0xFF && P.mem[2][118] == 0xFF &&
          P.mem[2][119] == 0xFD);
    CHECK_EQ(bus_read32(&B, 3, 116, &v32), BUS_OK);
    CHECK_EQ(v32, 0xFDFFFF00u);

    /* N bytes, larger than one transport chunk and stuffed: a run of FF FF FD inside. */
    uint8_t in[300], out[300];
    for (int i = 0; i < 300; i++)
        out[i] = (i % 3 == 2) ? 0xFD : 0xFF;
    CHECK_EQ(bus_write(&B, 1, 200, out, 300), BUS_OK);
    CHECK(memcmp(P.mem[0] + 200, out, 300) == 0);
    CHECK_EQ(bus_read(&B, 1, 200, in, 300), BUS_OK);
    CHECK(memcmp(in, out, 300) == 0);

    /* Reg write is stored by the device, not applied (the responder keeps memory unchanged). */
    uint8_t before = P.mem[0][65];
    CHECK_EQ(bus_reg_write(&B, 1, 65, (const uint8_t[]){ 0x5A }, 1), BUS_OK);
    CHECK_EQ(P.mem[0][65], before);
    CHECK_EQ(P.sent[7], DXL_INST_REG_WRITE);
    CHECK_EQ(bus_action(&B, 1), BUS_OK);
    CHECK_EQ(P.sent[7], DXL_INST_ACTION);
    CHECK_EQ(B.stats.retries, 0);
    CHECK_EQ(B.stats.timeouts, 0);
}

/* The timeout formula, worked by hand, and the deadline each attempt really uses. */
static void test_timeout_formula(void)
{
    bus_config c = bus_config_default();
    /* Defaults: 57600 baud, 16 ms latency, 500 us return delay, 3 ms margin. READ of 4 bytes:
     * 14 bytes out, 11 + 4 + 1 (stuffing allowance) in; 30 x 10 / 57600 s = 5208.3 us -> 5209. */
    CHECK_EQ(bus_timeout_us(&c, 14, 16, 1), 16000 + 500 + 5209 + 3000);
    /* 4.5 Mbaud, latency 1 ms, return delay 0, margin 2 ms: 30 bytes = 66.7 us -> 67. */
    c.baud = 4500000;
    c.latency_us = 1000;
    c.return_delay_us = 0;
    c.margin_us = 2000;
    CHECK_EQ(bus_timeout_us(&c, 14, 16, 1), 1000 + 67 + 2000);
    /* Three replies each after 250 us: 3 x 250 added. 1 Mbaud: 100 bytes = 1000 us. */
    c.baud = 1000000;
    c.return_delay_us = 250;
    CHECK_EQ(bus_timeout_us(&c, 40, 60, 3), 1000 + 750 + 1000 + 2000);

    /* On the bus (1 Mbaud, 1 ms latency, 2 ms margin, no return delay): a READ of 4 bytes from
     * a silent device waits exactly the formula's time per attempt: 14 + 16 bytes = 300 us. */
    reset();
    B.config.retries = 0;
    P.present[0] = false;
    uint64_t t0 = P.now;
    CHECK_EQ(bus_read32(&B, 1, 132, NULL), BUS_ERR_TIMEOUT);
    CHECK_EQ(P.now - t0, 1000 + 300 + 2000);
    /* A reply just inside the deadline is taken; one just after it is not. */
    reset();
    B.config.retries = 0;
    uint32_t v;
    script((step){ F_LATE, 0, 3300 - 1, 0 });
    CHECK_EQ(bus_read32(&B, 1, 132, &v), BUS_OK);
    reset();
    B.config.retries = 0;
    script((step){ F_LATE, 0, 3300 + 1, 0 });
    CHECK_EQ(bus_read32(&B, 1, 132, &v), BUS_ERR_TIMEOUT);
    /* Changing the baud goes to the transport and into the formula. */
    reset();
    CHECK_EQ(bus_set_baud(&B, 57600), BUS_OK);
    CHECK_EQ(P.baud, 57600);
    CHECK_EQ(B.config.baud, 57600);
    B.config.retries = 0;
    P.present[0] = false;
    t0 = P.now;
    CHECK_EQ(bus_read32(&B, 1, 132, NULL), BUS_ERR_TIMEOUT);
    CHECK_EQ(P.now - t0, 1000 + 5209 + 2000);
}

/* Each failure is reported as itself. */
static void test_failure_reasons(void)
{
    uint32_t v = 0;

    /* Timeout: nothing comes. */
    reset();
    script((step){ F_SILENT, 0, 0, 0 });
    B.config.retries = 0;
    CHECK_EQ(bus_read32(&B, 1, 132, &v), BUS_ERR_TIMEOUT);
    CHECK_EQ(B.last.error, BUS_ERR_TIMEOUT);
    CHECK_EQ(B.stats.timeouts, 1);

    /* CRC. */
    reset();
    B.config.retries = 0;
    script((step){ F_CRC, 0, 0, 0 });
    CHECK_EQ(bus_read32(&B, 1, 132, &v), BUS_ERR_CRC);
    CHECK_EQ(B.stats.crc_errors, 1);

    /* Wrong ID: a valid status from ID 11 instead of 1; last.id names it. */
    reset();
    B.config.retries = 0;
    script((step){ F_WRONG_ID, 0, 0, 0 });
    CHECK_EQ(bus_read32(&B, 1, 132, &v), BUS_ERR_WRONG_ID);
    CHECK_EQ(B.last.id, 11);
    CHECK_EQ(B.stats.wrong_ids, 1);

    /* Echo of our own packet is skipped: the read succeeds. */
    reset();
    script((step){ F_ECHO, 0, 0, 0 });
    v = 0;
    CHECK_EQ(bus_read32(&B, 1, 132, &v), BUS_OK);
    CHECK_EQ(v, (uint32_t)P.mem[0][132] | (uint32_t)P.mem[0][133] << 8 |
                    (uint32_t)P.mem[0][134] << 16 | (uint32_t)P.mem[0][135] << 24);
    CHECK_EQ(B.stats.echoes, 1);
    CHECK_EQ(B.stats.retries, 0);
    /* Echo and then nothing: a timeout, not a reply. */
    reset();
    B.config.retries = 0;
    script((step){ F_ECHO, 0, 0, 0 });
    P.present[0] = false;
    CHECK_EQ(bus_read32(&B, 1, 132, &v), BUS_ERR_TIMEOUT);
    CHECK_EQ(B.stats.echoes, 1);

    /* Garbage before the reply: resynchronised, every junk byte counted. */
    reset();
    script((step){ F_GARBAGE, 0, 0, 0 });
    CHECK_EQ(bus_read32(&B, 1, 132, &v), BUS_OK);
    CHECK_EQ(B.stats.garbage_bytes, sizeof junk);
    /* Only garbage: reported as such (the typical baud mismatch). */
    reset();
    B.config.retries = 0;
    script((step){ F_JUNK_ONLY, 0, 0, 0 });
    CHECK_EQ(bus_read32(&B, 1, 132, &v), BUS_ERR_GARBAGE);

    /* Endless noise: the attempt still ends at its deadline, as garbage. */
    reset();
    B.config.retries = 1;
    P.noise = true;
    uint64_t t0 = P.now;
    CHECK_EQ(bus_read32(&B, 1, 132, &v), BUS_ERR_GARBAGE);
    CHECK_EQ(B.last.attempts, 2);
    CHECK(P.now - t0 >= 2u * 3300u && P.now - t0 < 2u * 3300u + 200u);

    /* A stale reply of the wrong size from the same ID, then the real one: the real one. */
    reset();
    B.config.retries = 0;
    script((step){ F_STALE, 0, 0, 0 });
    v = 0;
    CHECK_EQ(bus_read32(&B, 1, 132, &v), BUS_OK);
    CHECK_EQ(v, dxl_get_u32(P.mem[0] + 132));
    CHECK_EQ(B.stats.truncated, 1);

    /* Status error with the alert bit: 0x87 = alert + access error; not retried. */
    reset();
    script((step){ F_ERROR, 0x87, 0, 0 });
    v = 12345;
    CHECK_EQ(bus_read32(&B, 1, 132, &v), BUS_ERR_STATUS);
    CHECK_EQ(B.last.status, 0x87);
    CHECK_EQ(v, 12345);
    CHECK_EQ(P.writes, 1);
    CHECK_EQ(B.stats.status_errors, 1);
    /* Alert alone: the data is valid and returned. */
    reset();
    script((step){ F_ERROR, 0x80, 0, 0 });
    uint16_t v16 = 0;
    CHECK_EQ(bus_read16(&B, 1, 20, &v16), BUS_ERR_ALERT);
    CHECK_EQ(B.last.status, 0x80);
    CHECK_EQ(v16, P.mem[0][20] | P.mem[0][21] << 8);
    /* Status error on a write. */
    reset();
    script((step){ F_ERROR, 0x04, 0, 0 });
    CHECK_EQ(bus_write32(&B, 1, 116, 9999), BUS_ERR_STATUS);
    CHECK_EQ(B.last.status, 0x04);

    /* A short reply: fewer params than asked. */
    reset();
    B.config.retries = 0;
    script((step){ F_SHORT, 0, 2, 0 });
    CHECK_EQ(bus_read32(&B, 1, 132, &v), BUS_ERR_TRUNCATED);
    CHECK_EQ(B.stats.truncated, 1);
    /* A packet cut off: the last 3 bytes never come. */
    reset();
    B.config.retries = 0;
    script((step){ F_CUT, 0, 3, 0 });
    CHECK_EQ(bus_read32(&B, 1, 132, &v), BUS_ERR_TRUNCATED);
    /* Too many params: overflow, not retried. */
    reset();
    script((step){ F_LONG, 0, 2, 0 });
    CHECK_EQ(bus_read32(&B, 1, 132, &v), BUS_ERR_OVERFLOW);
    CHECK_EQ(P.writes, 1);

    /* Arguments. */
    reset();
    CHECK_EQ(bus_ping(&B, 253, NULL), BUS_ERR_ARG);
    CHECK_EQ(bus_read(&B, 1, 0, (uint8_t[1]){ 0 }, 0), BUS_ERR_ARG);
    uint8_t v8;
    CHECK_EQ(bus_read8(&B, BUS_ID_BROADCAST, 0, &v8), BUS_ERR_ARG);
    CHECK_EQ(P.writes, 0);
    uint8_t small[40];
    bus b2;
    CHECK_EQ(bus_init(&b2, &T, small, sizeof small, &B.config), BUS_OK);
    uint8_t big[64];
    CHECK_EQ(bus_read(&b2, 1, 0, big, 64), BUS_ERR_ARG); /* the reply cannot fit */
    CHECK_EQ(P.writes, 0);
    CHECK(strcmp(bus_error_name(BUS_ERR_CRC), bus_error_name(BUS_ERR_TIMEOUT)) != 0);
    for (int e = 0; e <= BUS_ERR_COUNT; e++)
        CHECK(bus_error_name((bus_error)e) != NULL);
}

/* Retries: a budget of r extra attempts, used only for failures on the line. */
static void test_retry_budget(void)
{
    /* Two silent attempts then a good one: success on the third with retries = 2. */
    reset();
    B.config.retries = 2;
    script((step){ F_SILENT, 0, 0, 0 });
    script((step){ F_CRC, 0, 0, 0 });
    uint32_t v;
    CHECK_EQ(bus_read32(&B, 1, 132, &v), BUS_OK);
    CHECK_EQ(P.writes, 3);
    CHECK_EQ(B.last.attempts, 3);
    CHECK_EQ(B.stats.retries, 2);
    CHECK_EQ(B.stats.timeouts, 1);
    CHECK_EQ(B.stats.crc_errors, 1);
    CHECK_EQ(P.flushes, 3); /* input flushed before every write */
    /* The same with retries = 1: the budget runs out, the last reason is returned. */
    reset();
    B.config.retries = 1;
    script((step){ F_SILENT, 0, 0, 0 });
    script((step){ F_CRC, 0, 0, 0 });
    CHECK_EQ(bus_read32(&B, 1, 132, &v), BUS_ERR_CRC);
    CHECK_EQ(P.writes, 2);
    CHECK_EQ(B.last.attempts, 2);
    /* An absent device: 1 + retries attempts, each its full timeout. */
    reset();
    B.config.retries = 4;
    P.present[0] = false;
    uint64_t t0 = P.now;
    CHECK_EQ(bus_ping(&B, 1, NULL), BUS_ERR_TIMEOUT);
    CHECK_EQ(P.writes, 5);
    CHECK_EQ(B.stats.timeouts, 5);
    CHECK_EQ(P.now - t0, 5u * bus_timeout_us(&B.config, 10, 15, 1));
    /* No retry for a status error or when retries = 0. */
    reset();
    B.config.retries = 3;
    script((step){ F_ERROR, 0x02, 0, 0 });
    CHECK_EQ(bus_action(&B, 1), BUS_ERR_STATUS);
    CHECK_EQ(P.writes, 1);
}

/* Replies only where a device sends them. */
static void test_reply_rules(void)
{
    reset();
    uint64_t t0 = P.now;
    CHECK_EQ(bus_write16(&B, BUS_ID_BROADCAST, 100, 0x1234), BUS_OK);
    CHECK_EQ(P.now, t0); /* no wait at all */
    for (int d = 0; d < 3; d++)
        CHECK_EQ(P.mem[d][100] | P.mem[d][101] << 8, 0x1234);
    /* Status Return Level 1: writes are not answered, so not awaited; reads still are. */
    B.config.return_level = 1;
    CHECK_EQ(bus_write8(&B, 1, 64, 1), BUS_OK);
    CHECK_EQ(P.now, t0);
    uint8_t v;
    CHECK_EQ(bus_read8(&B, 1, 64, &v), BUS_OK);
    CHECK_EQ(v, 1);
    /* Level 0: a read could never be answered. */
    B.config.return_level = 0;
    CHECK_EQ(bus_read8(&B, 1, 64, &v), BUS_ERR_ARG);
    /* Sync write: broadcast, no reply; every listed device gets its own bytes. */
    reset();
    const uint8_t ids[3] = { 1, 2, 3 };
    const uint8_t data[12] = { 1, 0, 0, 0, 2, 0, 0, 0, 0x00, 0xFF, 0xFF, 0xFD };
    t0 = P.now;
    CHECK_EQ(bus_sync_write(&B, 116, 4, ids, 3, data), BUS_OK);
    CHECK_EQ(P.now, t0);
    CHECK(memcmp(P.mem[0] + 116, data, 4) == 0);
    CHECK(memcmp(P.mem[1] + 116, data + 4, 4) == 0);
    CHECK(memcmp(P.mem[2] + 116, data + 8, 4) == 0);
}

/* Sync read, fast sync read and bulk read: data per device, failures per device. */
static void test_group_reads(void)
{
    const uint8_t ids[3] = { 3, 1, 2 };
    uint8_t data[12];
    bus_reply rep[3];
    /* All answer (in list order 3, 1, 2). */
    for (int fast = 0; fast < 2; fast++) {
        reset();
        memset(data, 0, sizeof data);
        bus_error e = fast ? bus_fast_sync_read(&B, 132, 4, ids, 3, data, rep)
                           : bus_sync_read(&B, 132, 4, ids, 3, data, rep);
        CHECK_EQ(e, BUS_OK);
        CHECK(memcmp(data, P.mem[2] + 132, 4) == 0);
        CHECK(memcmp(data + 4, P.mem[0] + 132, 4) == 0);
        CHECK(memcmp(data + 8, P.mem[1] + 132, 4) == 0);
        CHECK(rep[0].error == BUS_OK && rep[1].error == BUS_OK && rep[2].error == BUS_OK);
        CHECK_EQ(P.sent[7], fast ? DXL_INST_FAST_SYNC_READ : DXL_INST_SYNC_READ);
        /* With the echo in front, and garbage. */
        reset();
        script((step){ F_ECHO, 0, 0, 0 });
        e = fast ? bus_fast_sync_read(&B, 132, 4, ids, 3, data, rep)
                 : bus_sync_read(&B, 132, 4, ids, 3, data, rep);
        CHECK_EQ(e, BUS_OK);
        CHECK_EQ(B.stats.echoes, 1);
        reset();
        script((step){ F_GARBAGE, 0, 0, 0 });
        e = fast ? bus_fast_sync_read(&B, 132, 4, ids, 3, data, rep)
                 : bus_sync_read(&B, 132, 4, ids, 3, data, rep);
        CHECK_EQ(e, BUS_OK);
        /* Device 2 (third in the list) reports an error: the others' data is still there. */
        reset();
        script((step){ F_ERROR, 0x06, 0, 2 });
        memset(data, 0, sizeof data);
        e = fast ? bus_fast_sync_read(&B, 132, 4, ids, 3, data, rep)
                 : bus_sync_read(&B, 132, 4, ids, 3, data, rep);
        CHECK_EQ(e, BUS_ERR_STATUS);
        CHECK_EQ(B.last.id, 2);
        CHECK_EQ(rep[2].error, BUS_ERR_STATUS);
        CHECK_EQ(rep[2].status, 0x06);
        CHECK(rep[0].error == BUS_OK && rep[1].error == BUS_OK);
        CHECK(memcmp(data, P.mem[2] + 132, 4) == 0);
        CHECK_EQ(P.writes, 1);
    }

    /* A stale 2-byte reply from the second device before its real one. */
    reset();
    B.config.retries = 0;
    script((step){ F_STALE, 0, 0, 1 });
    CHECK_EQ(bus_sync_read(&B, 132, 4, ids, 3, data, rep), BUS_OK);
    CHECK(memcmp(data + 4, P.mem[0] + 132, 4) == 0);

    /* Data FF FF FD in every block: stuffed in normal replies, not in the fast one (2.3). */
    for (int fast = 0; fast < 2; fast++) {
        reset();
        for (int d = 0; d < 3; d++)
            memcpy(P.mem[d] + 132, (const uint8_t[]){ 0xFF, 0xFF, 0xFD, (uint8_t)d }, 4);
        memset(data, 0, sizeof data);
        bus_error e = fast ? bus_fast_sync_read(&B, 132, 4, ids, 3, data, rep)
                           : bus_sync_read(&B, 132, 4, ids, 3, data, rep);
        CHECK_EQ(e, BUS_OK);
        CHECK(memcmp(data, P.mem[2] + 132, 4) == 0);
        CHECK(memcmp(data + 8, P.mem[1] + 132, 4) == 0);
    }

    /* Sync read with device 7 absent: its entry times out, the others answered. */
    reset();
    const uint8_t ids4[3] = { 1, 7, 2 };
    B.config.retries = 0;
    CHECK_EQ(bus_sync_read(&B, 132, 4, ids4, 3, data, rep), BUS_ERR_TIMEOUT);
    CHECK_EQ(B.last.id, 7);
    CHECK(rep[0].error == BUS_OK && rep[1].error == BUS_ERR_TIMEOUT && rep[2].error == BUS_OK);
    CHECK(memcmp(data + 8, P.mem[1] + 132, 4) == 0);
    /* Sync read where the first device's reply has a bad CRC. */
    reset();
    B.config.retries = 0;
    script((step){ F_CRC, 0, 0, 0 });
    CHECK_EQ(bus_sync_read(&B, 132, 4, ids, 3, data, rep), BUS_ERR_CRC);
    CHECK_EQ(B.last.id, 3);
    CHECK(rep[1].error == BUS_OK && rep[2].error == BUS_OK);
    /* ... retried once: fine on the second attempt. */
    reset();
    B.config.retries = 1;
    script((step){ F_CRC, 0, 0, 0 });
    CHECK_EQ(bus_sync_read(&B, 132, 4, ids, 3, data, rep), BUS_OK);
    CHECK_EQ(P.writes, 2);

    /* Fast sync read: a bad byte in block 0, and a reply cut short. */
    reset();
    B.config.retries = 0;
    script((step){ F_CRC, 0, 0, 0 });
    CHECK_EQ(bus_fast_sync_read(&B, 132, 4, ids, 3, data, rep), BUS_ERR_CRC);
    reset();
    B.config.retries = 0;
    script((step){ F_CUT, 0, 2, 0 });
    CHECK_EQ(bus_fast_sync_read(&B, 132, 4, ids, 3, data, rep), BUS_ERR_TRUNCATED);
    /* Fast sync read with device 7 (second) absent: the combined packet stops after the first
     * block; that block's data is still delivered. */
    reset();
    B.config.retries = 0;
    memset(data, 0, sizeof data);
    CHECK_EQ(bus_fast_sync_read(&B, 132, 4, ids4, 3, data, rep), BUS_ERR_TRUNCATED);
    CHECK_EQ(B.last.id, 7);
    CHECK(rep[0].error == BUS_OK && rep[1].error == BUS_ERR_TRUNCATED &&
          rep[2].error == BUS_ERR_TRUNCATED);
    CHECK(memcmp(data, P.mem[0] + 132, 4) == 0);

    /* Bulk read: each device its own address and length. */
    reset();
    uint8_t a[4], b[1], c[2];
    bus_bulk_item items[3] = { { 2, 132, 4, a, { BUS_OK, 0 } },
                               { 1, 64, 1, b, { BUS_OK, 0 } },
                               { 3, 126, 2, c, { BUS_OK, 0 } } };
    CHECK_EQ(bus_bulk_read(&B, items, 3), BUS_OK);
    CHECK(memcmp(a, P.mem[1] + 132, 4) == 0);
    CHECK_EQ(b[0], P.mem[0][64]);
    CHECK(memcmp(c, P.mem[2] + 126, 2) == 0);
    CHECK_EQ(P.sent[7], DXL_INST_BULK_READ);
    /* ... with the second device's reply short. */
    reset();
    B.config.retries = 0;
    script((step){ F_SHORT, 0, 1, 1 });
    items[1].len = 2;
    CHECK_EQ(bus_bulk_read(&B, items, 3), BUS_ERR_TRUNCATED);
    CHECK_EQ(items[1].reply.error, BUS_ERR_TRUNCATED);
    CHECK(items[0].reply.error == BUS_OK && items[2].reply.error == BUS_OK);

    /* Arguments: too many devices, none. */
    uint8_t many[BUS_GROUP_MAX + 1] = { 0 };
    CHECK_EQ(bus_sync_read(&B, 0, 1, many, BUS_GROUP_MAX + 1, data, NULL), BUS_ERR_ARG);
    CHECK_EQ(bus_sync_read(&B, 0, 1, ids, 0, data, NULL), BUS_ERR_ARG);
    CHECK_EQ(bus_sync_write(&B, 0, 1, ids, 0, data), BUS_ERR_ARG);
}

/* Broadcast ping: everyone present, after the whole window; faults lose only one answer. */
static void test_broadcast_ping(void)
{
    reset();
    bus_ping_reply found[4];
    size_t n = 99;
    uint64_t t0 = P.now;
    CHECK_EQ(bus_ping_broadcast(&B, found, 4, &n, 0), BUS_OK);
    CHECK_EQ(n, 3);
    CHECK(found[0].id == 1 && found[1].id == 2 && found[2].id == 3);
    CHECK(found[1].info.model == 1060 && found[1].info.firmware == 52 && found[1].status == 0);
    CHECK_EQ(P.now - t0, bus_scan_window_us(&B.config));
    CHECK_EQ(P.writes, 1);
    /* The default window by hand (1 Mbaud, 1 ms latency, 2 ms margin, no return delay):
     * 10 bytes out + 253 x 15 in = 3805 bytes = 38 050 us, plus 253 x 3 ms. */
    CHECK_EQ(bus_scan_window_us(&B.config), 1000 + 38050 + 2000 + 253 * 3000);
    /* An explicit window; a CRC error on the second answer; the echo first. */
    reset();
    script((step){ F_CRC, 0, 0, 1 });
    t0 = P.now;
    CHECK_EQ(bus_ping_broadcast(&B, found, 4, &n, 5000), BUS_OK);
    CHECK_EQ(P.now - t0, 5000);
    CHECK_EQ(n, 2);
    CHECK(found[0].id == 1 && found[1].id == 3);
    CHECK_EQ(B.stats.crc_errors, 1);
    reset();
    script((step){ F_ECHO, 0, 0, 0 });
    CHECK_EQ(bus_ping_broadcast(&B, found, 4, &n, 5000), BUS_OK);
    CHECK_EQ(n, 3);
    /* More answers than room: the first ones kept. */
    reset();
    CHECK_EQ(bus_ping_broadcast(&B, found, 2, &n, 5000), BUS_ERR_OVERFLOW);
    CHECK_EQ(n, 3);
    CHECK(found[0].id == 1 && found[1].id == 2);
    /* Nobody: a timeout, not retried; only garbage: garbage. */
    reset();
    for (int d = 0; d < NDEV; d++)
        P.present[d] = false;
    CHECK_EQ(bus_ping_broadcast(&B, found, 4, &n, 5000), BUS_ERR_TIMEOUT);
    CHECK_EQ(n, 0);
    CHECK_EQ(P.writes, 1);
    reset();
    P.noise = true;
    CHECK_EQ(bus_ping_broadcast(&B, found, 4, &n, 5000), BUS_ERR_GARBAGE);
}

int main(void)
{
    test_packets_out();
    test_literal_replies();
    test_read_write_widths();
    test_timeout_formula();
    test_failure_reasons();
    test_retry_budget();
    test_reply_rules();
    test_group_reads();
    test_broadcast_ping();
    return test_summary();
}
