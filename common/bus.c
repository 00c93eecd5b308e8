/* bus.c: Protocol 2.0 transactions over a bus_transport (bus.h). Packets are built and
 * decoded by the dxl codec; this file adds timing, retries, the skipping of echo and garbage,
 * and the mapping of what came back onto one precise bus_error. */
#include "bus.h"

#include "dxl.h"

#include <string.h>

/* Group reads keep per-device bookkeeping on the stack; this bounds it (documented in bus.h). */
#define GROUP_MAX BUS_GROUP_MAX

/* Bytes read from the transport per call: small, so a reply is handled as soon as it ends. */
#define CHUNK 64u

bus_config bus_config_default(void)
{
    bus_config c = {
        .baud = 57600u,
        .latency_us = 16000u,
        .return_delay_us = 500u,
        .margin_us = 3000u,
        .retries = 2u,
        .return_level = 2u,
    };
    return c;
}

const char *bus_error_name(bus_error e)
{
    switch (e) {
    case BUS_OK:
        return "ok";
    case BUS_ERR_TIMEOUT:
        return "timeout (no reply)";
    case BUS_ERR_CRC:
        return "CRC error in the reply";
    case BUS_ERR_WRONG_ID:
        return "reply from the wrong ID";
    case BUS_ERR_STATUS:
        return "device reported an error";
    case BUS_ERR_ALERT:
        return "device alert (hardware error status set)";
    case BUS_ERR_TRUNCATED:
        return "truncated reply";
    case BUS_ERR_OVERFLOW:
        return "reply too long";
    case BUS_ERR_GARBAGE:
        return "garbage on the line (baud mismatch?)";
    case BUS_ERR_TRANSPORT:
        return "transport error";
    case BUS_ERR_ARG:
        return "bad argument";
    case BUS_ERR_COUNT:
        break;
    }
    return "unknown error";
}

uint32_t bus_timeout_us(const bus_config *c, size_t bytes_out, size_t bytes_in, unsigned replies)
{
    uint64_t baud = c->baud ? c->baud : 1u;
    uint64_t bits = ((uint64_t)bytes_out + (uint64_t)bytes_in) * 10u * 1000000u;
    uint64_t t = (uint64_t)c->latency_us + (uint64_t)replies * c->return_delay_us +
                 (bits + baud - 1u) / baud + c->margin_us;
    return t > UINT32_MAX ? UINT32_MAX : (uint32_t)t;
}

bus_error bus_init(bus *b, const bus_transport *t, uint8_t *work, size_t cap,
                   const bus_config *config)
{
    if (!b || !t || !work || !t->write || !t->read || !t->flush_input || !t->now_us)
        return BUS_ERR_ARG;
    if (cap < 2u * DXL_DECODER_MIN_CAP)
        return BUS_ERR_ARG;
    bus_config c = config ? *config : bus_config_default();
    if (c.baud == 0u || c.return_level > 2u)
        return BUS_ERR_ARG;
    memset(b, 0, sizeof *b);
    b->transport = t;
    b->config = c;
    b->work = work;
    b->work_cap = cap;
    return BUS_OK;
}

bus_error bus_set_baud(bus *b, uint32_t baud)
{
    if (!b || baud == 0u)
        return BUS_ERR_ARG;
    memset(&b->last, 0, sizeof b->last);
    if (!b->transport->set_baud) {
        b->last.error = BUS_ERR_TRANSPORT;
        return BUS_ERR_TRANSPORT;
    }
    int r = b->transport->set_baud(b->transport->ctx, baud);
    if (r != 0) {
        b->stats.transport_errors++;
        b->last.transport_code = r;
        b->last.error = BUS_ERR_TRANSPORT;
        return BUS_ERR_TRANSPORT;
    }
    b->config.baud = baud;
    return BUS_OK;
}

/* ---- Receiving: one attempt's bytes, until a status packet, a failure or the deadline ---- */

typedef struct {
    bus *b;
    dxl_decoder dec;
    uint64_t deadline;
    uint8_t chunk[CHUNK]; /* bytes read and not yet fed */
    size_t chunk_len, chunk_pos;
    uint32_t discarded; /* decoder's discarded count already added to the statistics */
    bool saw_garbage;   /* bytes that framed no packet */
    bool saw_wrong_id;  /* a valid status packet from an ID not asked */
    bool expired;       /* the deadline has passed: feed what was read, then stop */
    bool timed_out;     /* ... and the decoder was told: only buffered events remain */
    uint8_t wrong_id;
    uint8_t crc_id; /* for BUS_ERR_CRC: the ID in the damaged packet, if known */
    bool crc_id_known;
} rx;

static void rx_start(rx *r, bus *b, uint8_t *buf, size_t cap, uint64_t deadline)
{
    memset(r, 0, sizeof *r);
    r->b = b;
    r->deadline = deadline;
    (void)dxl_decoder_init(&r->dec, buf, cap);
}

/* Caller-visible outcome of rx_next(). */
typedef enum {
    RX_PACKET,    /* *pkt is a status packet (echo and other instruction packets skipped) */
    RX_CRC,       /* a packet with a bad CRC (r->crc_id if r->crc_id_known) */
    RX_OVERFLOW,  /* a packet larger than the receive buffer */
    RX_END,       /* deadline passed, nothing more: see rx_end_error() */
    RX_TRUNCATED, /* at the deadline, a packet was in progress (pkt->raw: its bytes) */
    RX_TRANSPORT, /* transport read failed: r->b->last.transport_code */
} rx_outcome;

/* Why an attempt that got no (more) status packet ended. */
static bus_error rx_end_error(const rx *r)
{
    if (r->saw_wrong_id)
        return BUS_ERR_WRONG_ID;
    if (r->saw_garbage)
        return BUS_ERR_GARBAGE;
    return BUS_ERR_TIMEOUT;
}

/* Account for the decoder's discarded bytes since last time. */
static void rx_count_garbage(rx *r)
{
    uint32_t d = r->dec.counters.discarded - r->discarded;
    if (d) {
        r->b->stats.garbage_bytes += d;
        r->saw_garbage = true;
        r->discarded = r->dec.counters.discarded;
    }
}

/* Act on one decoder event; true when it is something for the caller (set *out). */
static bool rx_event(rx *r, const dxl_event *ev, dxl_packet *pkt, rx_outcome *out)
{
    bus_stats *s = &r->b->stats;
    if (ev->kind == DXL_EV_PACKET) {
        if (!ev->pkt.is_status) {
            s->echoes++; /* our own instruction echoed by a half-duplex adapter, or another */
            return false;
        }
        *pkt = ev->pkt;
        *out = RX_PACKET;
        return true;
    }
    /* A rejected instruction packet (CRC, oversize) is a damaged echo, not a reply. */
    if (ev->inst_known && ev->pkt.inst != DXL_INST_STATUS) {
        s->echoes++;
        return false;
    }
    switch (ev->reason) {
    case DXL_REJECT_BAD_CRC:
        s->crc_errors++;
        r->crc_id = ev->pkt.id;
        r->crc_id_known = ev->id_known;
        *out = RX_CRC;
        return true;
    case DXL_REJECT_OVERFLOW:
        *out = RX_OVERFLOW;
        return true;
    case DXL_REJECT_TRUNCATED:
        s->truncated++;
        *pkt = ev->pkt; /* raw bytes as far as they came: a fast reply's leading blocks */
        *out = RX_TRUNCATED;
        return true;
    default:
        /* Bad length, reserved byte, ID, an interrupted or unknown packet: noise. */
        s->garbage_bytes += (uint32_t)ev->pkt.raw_len;
        r->saw_garbage = true;
        return false;
    }
}

/* The next thing of interest in this attempt. */
static rx_outcome rx_next(rx *r, dxl_packet *pkt)
{
    const bus_transport *t = r->b->transport;
    for (;;) {
        /* Feed what is buffered; stop at the first event for the caller. */
        for (;;) {
            dxl_event ev;
            size_t used = dxl_decoder_feed(&r->dec, r->chunk + r->chunk_pos,
                                           r->chunk_len - r->chunk_pos, &ev);
            r->chunk_pos += used;
            rx_count_garbage(r);
            if (ev.kind == DXL_EV_NONE)
                break;
            rx_outcome out;
            if (rx_event(r, &ev, pkt, &out))
                return out;
        }
        if (r->timed_out)
            return RX_END;
        if (r->expired) {
            /* Deadline: whatever is buffered is final (a packet in progress is truncated). */
            r->timed_out = true;
            dxl_decoder_timeout(&r->dec);
            continue;
        }
        /* Everything fed: read more until the deadline. A line that never goes quiet (noise
         * at a wrong baud) still ends at the deadline, since the clock is checked after every
         * read, not only after an empty one. */
        r->chunk_pos = r->chunk_len = 0;
        size_t got = 0;
        int rc = t->read(t->ctx, r->chunk, sizeof r->chunk, &got, r->deadline);
        if (rc != 0) {
            r->b->stats.transport_errors++;
            r->b->last.transport_code = rc;
            return RX_TRANSPORT;
        }
        r->chunk_len = got;
        if (t->now_us(t->ctx) >= r->deadline)
            r->expired = true;
    }
}

/* ---- Transactions ------------------------------------------------------------------------ */

/* One transaction: how to build its packet and what reply it expects. */
typedef struct op op;
struct op {
    /* Build the instruction packet into buf[0..cap). */
    dxl_rc (*build)(const op *o, uint8_t *buf, size_t cap, size_t *len);
    /* Receive and check the replies of one attempt (NULL: no reply expected). */
    bus_error (*collect)(op *o, rx *r);
    size_t bytes_in;   /* expected reply bytes, for the timeout */
    size_t packet_max; /* largest single packet expected, for the receive buffer */
    unsigned replies;  /* status packets expected */
    /* Parameters. */
    uint8_t id, inst, option;
    uint16_t addr, len;
    const uint8_t *wdata;
    uint8_t *rdata;
    const uint8_t *ids;
    size_t n;
    bus_reply *group;     /* group reads: n outcomes */
    bus_bulk_item *items; /* bulk read */
    bus_ping_info *ping;
    bus_ping_reply *found; /* broadcast ping: up to n replies, *count of them */
    size_t *count;
    uint32_t window_us; /* non-zero: this timeout instead of the formula, and no retry */
};

static bool retryable(bus_error e)
{
    return e == BUS_ERR_TIMEOUT || e == BUS_ERR_CRC || e == BUS_ERR_WRONG_ID ||
           e == BUS_ERR_TRUNCATED || e == BUS_ERR_GARBAGE;
}

/* Build, send and (when a reply is expected) receive, with retries. */
static bus_error run(bus *b, op *o)
{
    memset(&b->last, 0, sizeof b->last);
    b->last.id = o->id;
    b->stats.transactions++;
    size_t tx_len = 0;
    if (o->build(o, b->work, b->work_cap, &tx_len) != DXL_OK) {
        b->last.error = BUS_ERR_ARG;
        return BUS_ERR_ARG;
    }
    /* The receive buffer (after the packet) must hold the echo and the largest reply. */
    uint8_t *rx_buf = b->work + tx_len;
    size_t rx_cap = b->work_cap - tx_len;
    if (o->collect && (rx_cap < o->packet_max || rx_cap < tx_len || rx_cap < DXL_DECODER_MIN_CAP)) {
        b->last.error = BUS_ERR_ARG;
        return BUS_ERR_ARG;
    }
    const bus_transport *t = b->transport;
    uint32_t timeout =
        o->window_us ? o->window_us : bus_timeout_us(&b->config, tx_len, o->bytes_in, o->replies);
    unsigned retries = o->window_us ? 0u : b->config.retries;
    bus_error e = BUS_OK;
    for (unsigned attempt = 0; attempt <= retries; attempt++) {
        b->last.attempts = (uint8_t)(attempt + 1u);
        b->stats.attempts++;
        if (attempt > 0u)
            b->stats.retries++;
        /* Drop stale input (a late reply to an earlier attempt), then send. */
        int rc = t->flush_input(t->ctx);
        uint64_t deadline = t->now_us(t->ctx) + timeout;
        if (rc == 0)
            rc = t->write(t->ctx, b->work, tx_len);
        if (rc != 0) {
            b->stats.transport_errors++;
            b->last.transport_code = rc;
            e = BUS_ERR_TRANSPORT;
            break;
        }
        if (!o->collect) {
            e = BUS_OK;
            break;
        }
        rx r;
        rx_start(&r, b, rx_buf, rx_cap, deadline);
        b->last.id = o->id;
        e = o->collect(o, &r);
        if (e == BUS_ERR_TIMEOUT)
            b->stats.timeouts++;
        if (!retryable(e))
            break;
    }
    b->last.error = e;
    return e;
}

/* The ERR byte of a reply as a bus_error (and the statistics). */
static bus_error status_error(bus *b, uint8_t err)
{
    if (err == 0u)
        return BUS_OK;
    b->stats.status_errors++;
    b->last.status = err;
    return (err & BUS_STATUS_ERROR_MASK) ? BUS_ERR_STATUS : BUS_ERR_ALERT;
}

/* Wait for the one status packet from o->id carrying exactly `want` params; copy them to dst. */
static bus_error collect_one(bus *b, rx *r, uint8_t id, uint8_t *dst, size_t want)
{
    bus_error mismatch = BUS_OK; /* a reply from id of the wrong size, seen earlier */
    for (;;) {
        dxl_packet p;
        switch (rx_next(r, &p)) {
        case RX_PACKET:
            break;
        case RX_CRC:
            return BUS_ERR_CRC;
        case RX_OVERFLOW:
            return BUS_ERR_OVERFLOW;
        case RX_TRUNCATED:
            return BUS_ERR_TRUNCATED;
        case RX_TRANSPORT:
            return BUS_ERR_TRANSPORT;
        case RX_END:
            if (mismatch != BUS_OK)
                return mismatch;
            if (r->saw_wrong_id)
                b->last.id = r->wrong_id;
            return rx_end_error(r);
        }
        if (p.is_fast || p.id != id) {
            b->stats.wrong_ids++;
            r->saw_wrong_id = true;
            r->wrong_id = p.id;
            continue;
        }
        if (p.error & BUS_STATUS_ERROR_MASK)
            return status_error(b, p.error); /* an error reply may carry no params */
        if (p.n_params != want) {
            /* The wrong size: perhaps a late reply to an earlier transaction that slipped past
             * the flush (an FTDI adapter holds bytes up to its latency timer). Keep listening;
             * if nothing better comes, this is the answer. */
            if (p.n_params < want)
                b->stats.truncated++;
            mismatch = p.n_params < want ? BUS_ERR_TRUNCATED : BUS_ERR_OVERFLOW;
            continue;
        }
        b->last.status = p.error;
        if (want)
            memcpy(dst, p.params, want);
        return status_error(b, p.error);
    }
}

/* Expected bytes of a stuffed status packet with n params (worst case). */
static size_t status_bytes(size_t n)
{
    return DXL_STATUS_OVERHEAD + n + n / 3u;
}

/* Fill in the reply expectation of a transaction with one status packet of n params. */
static void expect_one(op *o, size_t n)
{
    o->bytes_in = status_bytes(n);
    o->packet_max = DXL_STATUS_SIZE_MAX(n);
    o->replies = 1;
}

/* ---- Ping ---- */

static dxl_rc build_ping(const op *o, uint8_t *buf, size_t cap, size_t *len)
{
    return dxl_build_ping(buf, cap, o->id, len);
}

static bus_error collect_ping(op *o, rx *r)
{
    uint8_t p[3] = { 0, 0, 0 }; /* collect_one fills it only on success */
    bus_error e = collect_one(r->b, r, o->id, p, sizeof p);
    if ((e == BUS_OK || e == BUS_ERR_ALERT) && o->ping) {
        o->ping->model = dxl_get_u16(p);
        o->ping->firmware = p[2];
    }
    return e;
}

bus_error bus_ping(bus *b, uint8_t id, bus_ping_info *info)
{
    if (!b || id > BUS_ID_MAX)
        return BUS_ERR_ARG;
    op o = { .build = build_ping, .collect = collect_ping, .id = id, .ping = info };
    expect_one(&o, 3);
    return run(b, &o);
}

/* Broadcast ping: every status packet in the window, in order of arrival. */
static bus_error collect_scan(op *o, rx *r)
{
    bus *b = r->b;
    *o->count = 0;
    bool crc = false;
    for (;;) {
        dxl_packet p;
        rx_outcome out = rx_next(r, &p);
        if (out == RX_TRANSPORT)
            return BUS_ERR_TRANSPORT;
        if (out == RX_END)
            break;
        if (out == RX_CRC || out == RX_TRUNCATED || out == RX_OVERFLOW) {
            crc = crc || out == RX_CRC; /* two devices answering at once, or noise */
            continue;
        }
        if (p.is_fast || p.id > BUS_ID_MAX || p.n_params != 3u) {
            b->stats.wrong_ids++;
            continue;
        }
        if (p.error)
            b->stats.status_errors++;
        if (*o->count < o->n) {
            bus_ping_reply *f = &o->found[*o->count];
            f->id = p.id;
            f->status = p.error;
            f->info.model = dxl_get_u16(p.params);
            f->info.firmware = p.params[2];
        }
        (*o->count)++;
    }
    if (*o->count > 0u)
        return *o->count > o->n ? BUS_ERR_OVERFLOW : BUS_OK;
    return crc ? BUS_ERR_CRC : rx_end_error(r);
}

uint32_t bus_scan_window_us(const bus_config *c)
{
    uint64_t t =
        bus_timeout_us(c, DXL_INST_OVERHEAD, (BUS_ID_MAX + 1u) * status_bytes(3), BUS_ID_MAX + 1u) +
        (uint64_t)(BUS_ID_MAX + 1u) * 3000u;
    return t > UINT32_MAX ? UINT32_MAX : (uint32_t)t;
}

bus_error bus_ping_broadcast(bus *b, bus_ping_reply *found, size_t cap, size_t *count,
                             uint32_t window_us)
{
    if (!b || !count || (cap > 0u && !found))
        return BUS_ERR_ARG;
    op o = { .build = build_ping,
             .collect = collect_scan,
             .id = BUS_ID_BROADCAST,
             .found = found,
             .n = cap,
             .count = count };
    o.packet_max = DXL_STATUS_SIZE_MAX(3);
    o.window_us = window_us ? window_us : bus_scan_window_us(&b->config);
    *count = 0;
    return run(b, &o);
}

/* ---- Read ---- */

static dxl_rc build_read(const op *o, uint8_t *buf, size_t cap, size_t *len)
{
    return dxl_build_read(buf, cap, o->id, o->addr, o->len, len);
}

static bus_error collect_read(op *o, rx *r)
{
    return collect_one(r->b, r, o->id, o->rdata, o->len);
}

bus_error bus_read(bus *b, uint8_t id, uint16_t addr, uint8_t *data, uint16_t len)
{
    if (!b || !data || id > BUS_ID_MAX || len == 0u || len > BUS_PACKET_MAX - 11u ||
        b->config.return_level < 1u)
        return BUS_ERR_ARG;
    op o = { .build = build_read,
             .collect = collect_read,
             .id = id,
             .addr = addr,
             .len = len,
             .rdata = data };
    expect_one(&o, len);
    return run(b, &o);
}

bus_error bus_read8(bus *b, uint8_t id, uint16_t addr, uint8_t *value)
{
    uint8_t v[1];
    bus_error e = bus_read(b, id, addr, v, 1);
    if ((e == BUS_OK || e == BUS_ERR_ALERT) && value)
        *value = v[0];
    return e;
}

bus_error bus_read16(bus *b, uint8_t id, uint16_t addr, uint16_t *value)
{
    uint8_t v[2];
    bus_error e = bus_read(b, id, addr, v, 2);
    if ((e == BUS_OK || e == BUS_ERR_ALERT) && value)
        *value = dxl_get_u16(v);
    return e;
}

bus_error bus_read32(bus *b, uint8_t id, uint16_t addr, uint32_t *value)
{
    uint8_t v[4];
    bus_error e = bus_read(b, id, addr, v, 4);
    if ((e == BUS_OK || e == BUS_ERR_ALERT) && value)
        *value = dxl_get_u32(v);
    return e;
}

/* ---- Write, reg write, action, reboot, factory reset: an empty status reply ---- */

static bus_error collect_empty(op *o, rx *r)
{
    return collect_one(r->b, r, o->id, NULL, 0);
}

static dxl_rc build_write(const op *o, uint8_t *buf, size_t cap, size_t *len)
{
    if (o->inst == DXL_INST_REG_WRITE)
        return dxl_build_reg_write(buf, cap, o->id, o->addr, o->wdata, o->len, len);
    return dxl_build_write(buf, cap, o->id, o->addr, o->wdata, o->len, len);
}

static dxl_rc build_simple(const op *o, uint8_t *buf, size_t cap, size_t *len)
{
    switch (o->inst) {
    case DXL_INST_ACTION:
        return dxl_build_action(buf, cap, o->id, len);
    case DXL_INST_REBOOT:
        return dxl_build_reboot(buf, cap, o->id, len);
    default:
        return dxl_build_factory_reset(buf, cap, o->id, o->option, len);
    }
}

/* Run an instruction whose reply is an empty status packet, sent by a unicast target only
 * when the Status Return Level is 2. */
static bus_error run_empty(bus *b, op *o)
{
    if (o->id != BUS_ID_BROADCAST && b->config.return_level >= 2u) {
        o->collect = collect_empty;
        expect_one(o, 0);
    }
    return run(b, o);
}

static bool valid_target(uint8_t id)
{
    return id <= BUS_ID_MAX || id == BUS_ID_BROADCAST;
}

static bus_error write_common(bus *b, uint8_t inst, uint8_t id, uint16_t addr, const uint8_t *data,
                              uint16_t len)
{
    if (!b || !data || !valid_target(id) || len == 0u || len > BUS_PACKET_MAX - 12u)
        return BUS_ERR_ARG;
    op o = {
        .build = build_write, .inst = inst, .id = id, .addr = addr, .len = len, .wdata = data
    };
    return run_empty(b, &o);
}

bus_error bus_write(bus *b, uint8_t id, uint16_t addr, const uint8_t *data, uint16_t len)
{
    return write_common(b, DXL_INST_WRITE, id, addr, data, len);
}

bus_error bus_reg_write(bus *b, uint8_t id, uint16_t addr, const uint8_t *data, uint16_t len)
{
    return write_common(b, DXL_INST_REG_WRITE, id, addr, data, len);
}

bus_error bus_write8(bus *b, uint8_t id, uint16_t addr, uint8_t value)
{
    return bus_write(b, id, addr, &value, 1);
}

bus_error bus_write16(bus *b, uint8_t id, uint16_t addr, uint16_t value)
{
    uint8_t v[2];
    dxl_put_u16(v, value);
    return bus_write(b, id, addr, v, 2);
}

bus_error bus_write32(bus *b, uint8_t id, uint16_t addr, uint32_t value)
{
    uint8_t v[4];
    dxl_put_u32(v, value);
    return bus_write(b, id, addr, v, 4);
}

static bus_error simple(bus *b, uint8_t inst, uint8_t id, uint8_t option)
{
    if (!b || !valid_target(id))
        return BUS_ERR_ARG;
    op o = { .build = build_simple, .inst = inst, .id = id, .option = option };
    return run_empty(b, &o);
}

bus_error bus_action(bus *b, uint8_t id)
{
    return simple(b, DXL_INST_ACTION, id, 0);
}

bus_error bus_reboot(bus *b, uint8_t id)
{
    return simple(b, DXL_INST_REBOOT, id, 0);
}

bus_error bus_factory_reset(bus *b, uint8_t id, uint8_t option)
{
    return simple(b, DXL_INST_FACTORY_RESET, id, option);
}

/* ---- Sync write ---- */

static dxl_rc build_sync_write(const op *o, uint8_t *buf, size_t cap, size_t *len)
{
    return dxl_build_sync_write(buf, cap, o->addr, o->len, o->ids, o->n, o->wdata, len);
}

bus_error bus_sync_write(bus *b, uint16_t addr, uint16_t len, const uint8_t *ids, size_t n,
                         const uint8_t *data)
{
    if (!b || !ids || !data || n == 0u || n > GROUP_MAX || len == 0u)
        return BUS_ERR_ARG;
    op o = { .build = build_sync_write,
             .id = BUS_ID_BROADCAST,
             .addr = addr,
             .len = len,
             .ids = ids,
             .n = n,
             .wdata = data };
    return run(b, &o);
}

/* ---- Group reads ---- */

/* Index of id in ids[0..n), or n. */
static size_t find_id(const uint8_t *ids, size_t n, uint8_t id)
{
    for (size_t k = 0; k < n; k++)
        if (ids[k] == id)
            return k;
    return n;
}

/* Collect one status packet per listed device (any order), each with lens[k] params copied to
 * dst[k]. Outcomes into rep[k]; the first failure in list order is returned, its ID in last.id. */
static bus_error collect_group(bus *b, rx *r, const uint8_t *ids, size_t n, const uint16_t *lens,
                               uint8_t *const *dst, bus_reply *rep)
{
    bool done[GROUP_MAX];
    size_t remaining = n;
    for (size_t k = 0; k < n; k++) {
        done[k] = false;
        rep[k].error = BUS_ERR_TIMEOUT;
        rep[k].status = 0;
    }
    bool crc_unknown = false, truncated = false;
    while (remaining > 0u) {
        dxl_packet p;
        rx_outcome out = rx_next(r, &p);
        if (out == RX_TRANSPORT) {
            for (size_t k = 0; k < n; k++)
                if (!done[k])
                    rep[k].error = BUS_ERR_TRANSPORT;
            break;
        }
        if (out == RX_OVERFLOW) {
            for (size_t k = 0; k < n; k++)
                if (!done[k])
                    rep[k].error = BUS_ERR_OVERFLOW;
            break;
        }
        if (out == RX_END)
            break;
        if (out == RX_TRUNCATED) {
            truncated = true;
            continue;
        }
        if (out == RX_CRC) {
            size_t k = r->crc_id_known ? find_id(ids, n, r->crc_id) : n;
            if (k < n && !done[k])
                rep[k].error = BUS_ERR_CRC;
            else
                crc_unknown = true;
            continue;
        }
        size_t k = p.is_fast ? n : find_id(ids, n, p.id);
        if (k == n || done[k]) {
            b->stats.wrong_ids++;
            r->saw_wrong_id = true;
            r->wrong_id = p.id;
            continue;
        }
        rep[k].status = p.error;
        if (!(p.error & BUS_STATUS_ERROR_MASK) && p.n_params != lens[k]) {
            /* The wrong size (a stale reply?): noted, and the device may still answer. */
            if (p.n_params < lens[k])
                b->stats.truncated++;
            rep[k].error = p.n_params < lens[k] ? BUS_ERR_TRUNCATED : BUS_ERR_OVERFLOW;
            continue;
        }
        done[k] = true;
        remaining--;
        if (!(p.error & BUS_STATUS_ERROR_MASK))
            memcpy(dst[k], p.params, lens[k]);
        rep[k].error = status_error(b, p.error);
    }
    /* Devices that never answered: the most telling thing seen on the line. */
    bus_error missing = truncated ? BUS_ERR_TRUNCATED : crc_unknown ? BUS_ERR_CRC : rx_end_error(r);
    for (size_t k = 0; k < n; k++)
        if (!done[k] && rep[k].error == BUS_ERR_TIMEOUT)
            rep[k].error = missing;
    for (size_t k = 0; k < n; k++)
        if (rep[k].error != BUS_OK) {
            b->last.id = ids[k];
            b->last.status = rep[k].status;
            return rep[k].error;
        }
    return BUS_OK;
}

static dxl_rc build_sync_read(const op *o, uint8_t *buf, size_t cap, size_t *len)
{
    if (o->inst == DXL_INST_FAST_SYNC_READ)
        return dxl_build_fast_sync_read(buf, cap, o->addr, o->len, o->ids, o->n, len);
    return dxl_build_sync_read(buf, cap, o->addr, o->len, o->ids, o->n, len);
}

static bus_error collect_sync_read(op *o, rx *r)
{
    uint16_t lens[GROUP_MAX];
    uint8_t *dst[GROUP_MAX];
    for (size_t k = 0; k < o->n; k++) {
        lens[k] = o->len;
        dst[k] = o->rdata + k * o->len;
    }
    return collect_group(r->b, r, o->ids, o->n, lens, dst, o->group);
}

/* Deliver the blocks of a combined fast reply from its wire bytes raw[0..n) (complete, or cut
 * short at the deadline): blocks before the first bad one are used when their ID is the one
 * listed; the rest get the reason. Only outcomes still BUS_ERR_TIMEOUT are set. */
static void fast_blocks(bus *b, rx *r, const uint8_t *raw, size_t n_raw, bool complete,
                        const uint8_t *ids, size_t n, const uint16_t *lens, uint8_t *const *dst,
                        bus_reply *rep)
{
    dxl_fast_block blocks[GROUP_MAX];
    size_t good = 0;
    dxl_rc rc = dxl_parse_fast_reply(raw, n_raw, lens, n, blocks, &good);
    for (size_t k = 0; k < good && k < n; k++) {
        if (blocks[k].id != ids[k]) {
            b->stats.wrong_ids++;
            r->saw_wrong_id = true;
            r->wrong_id = blocks[k].id;
            rep[k].error = BUS_ERR_WRONG_ID;
            continue;
        }
        rep[k].status = blocks[k].err;
        if (!(blocks[k].err & BUS_STATUS_ERROR_MASK))
            memcpy(dst[k], blocks[k].data, lens[k]);
        rep[k].error = status_error(b, blocks[k].err);
    }
    /* The rest: a bad running CRC, or cut short; in a complete packet, a LEN other than the
     * listed devices need means too few or too many bytes. */
    bus_error rest = BUS_ERR_TRUNCATED;
    if (rc == DXL_E_CRC) {
        rest = BUS_ERR_CRC;
        b->stats.crc_errors++;
    } else if (complete && rc == DXL_E_FORMAT && n_raw >= 7u) {
        size_t want = 1u;
        for (size_t k = 0; k < n; k++)
            want += (size_t)lens[k] + 4u;
        if (dxl_get_u16(raw + 5) > want)
            rest = BUS_ERR_OVERFLOW;
    }
    if (complete && rest == BUS_ERR_TRUNCATED && rc != DXL_OK)
        b->stats.truncated++;
    for (size_t k = good; k < n; k++)
        if (rep[k].error == BUS_ERR_TIMEOUT)
            rep[k].error = rest;
}

/* The combined reply of a fast read: one packet, parsed block by block. */
static bus_error collect_fast(bus *b, rx *r, const uint8_t *ids, size_t n, const uint16_t *lens,
                              uint8_t *const *dst, bus_reply *rep)
{
    for (size_t k = 0; k < n; k++) {
        rep[k].error = BUS_ERR_TIMEOUT;
        rep[k].status = 0;
    }
    bus_error e = BUS_OK;
    for (;;) {
        dxl_packet p;
        rx_outcome out = rx_next(r, &p);
        if (out == RX_PACKET && !p.is_fast) {
            /* A normal status packet: a device that does not know the fast instruction
             * answers with an error; anything else is from the wrong place. */
            size_t k = find_id(ids, n, p.id);
            if (k < n && (p.error & BUS_STATUS_ERROR_MASK)) {
                rep[k].status = p.error;
                rep[k].error = status_error(b, p.error);
                e = rep[k].error;
                break;
            }
            b->stats.wrong_ids++;
            r->saw_wrong_id = true;
            r->wrong_id = p.id;
            continue;
        }
        if (out == RX_PACKET) {
            fast_blocks(b, r, p.raw, p.raw_len, true, ids, n, lens, dst, rep);
            break;
        }
        if (out == RX_TRUNCATED && p.raw_len >= DXL_HEADER_SIZE && p.id == BUS_ID_BROADCAST &&
            p.raw[7] == DXL_INST_STATUS) {
            /* Cut short (a device did not answer): the blocks before the gap are good. */
            fast_blocks(b, r, p.raw, p.raw_len, false, ids, n, lens, dst, rep);
            break;
        }
        if (out == RX_END)
            e = rx_end_error(r);
        else
            e = out == RX_CRC         ? BUS_ERR_CRC
                : out == RX_OVERFLOW  ? BUS_ERR_OVERFLOW
                : out == RX_TRUNCATED ? BUS_ERR_TRUNCATED
                                      : BUS_ERR_TRANSPORT;
        break;
    }
    /* Devices without an outcome share the attempt's. */
    if (e != BUS_OK)
        for (size_t k = 0; k < n; k++)
            if (rep[k].error == BUS_ERR_TIMEOUT)
                rep[k].error = e;
    for (size_t k = 0; k < n; k++)
        if (rep[k].error != BUS_OK) {
            b->last.id = rep[k].error == BUS_ERR_WRONG_ID && r->saw_wrong_id ? r->wrong_id : ids[k];
            b->last.status = rep[k].status;
            return rep[k].error;
        }
    return BUS_OK;
}

static bus_error collect_fast_sync_read(op *o, rx *r)
{
    uint16_t lens[GROUP_MAX];
    uint8_t *dst[GROUP_MAX];
    for (size_t k = 0; k < o->n; k++) {
        lens[k] = o->len;
        dst[k] = o->rdata + k * o->len;
    }
    return collect_fast(r->b, r, o->ids, o->n, lens, dst, o->group);
}

static bus_error sync_read_common(bus *b, uint8_t inst, uint16_t addr, uint16_t len,
                                  const uint8_t *ids, size_t n, uint8_t *data, bus_reply *replies)
{
    if (!b || !ids || !data || n == 0u || n > GROUP_MAX || len == 0u || len > BUS_PACKET_MAX - 11u)
        return BUS_ERR_ARG;
    bus_reply local[GROUP_MAX];
    op o = { .build = build_sync_read,
             .inst = inst,
             .id = BUS_ID_BROADCAST,
             .addr = addr,
             .len = len,
             .ids = ids,
             .n = n,
             .rdata = data,
             .group = replies ? replies : local };
    o.replies = (unsigned)n;
    if (inst == DXL_INST_FAST_SYNC_READ) {
        o.collect = collect_fast_sync_read;
        o.bytes_in = DXL_HEADER_SIZE + n * ((size_t)len + 4u);
        o.packet_max = o.bytes_in;
    } else {
        o.collect = collect_sync_read;
        o.bytes_in = n * status_bytes(len);
        o.packet_max = DXL_STATUS_SIZE_MAX(len);
    }
    return run(b, &o);
}

bus_error bus_sync_read(bus *b, uint16_t addr, uint16_t len, const uint8_t *ids, size_t n,
                        uint8_t *data, bus_reply *replies)
{
    return sync_read_common(b, DXL_INST_SYNC_READ, addr, len, ids, n, data, replies);
}

bus_error bus_fast_sync_read(bus *b, uint16_t addr, uint16_t len, const uint8_t *ids, size_t n,
                             uint8_t *data, bus_reply *replies)
{
    return sync_read_common(b, DXL_INST_FAST_SYNC_READ, addr, len, ids, n, data, replies);
}

/* ---- Bulk read ---- */

static dxl_rc build_bulk_read(const op *o, uint8_t *buf, size_t cap, size_t *len)
{
    dxl_bulk_read_item it[GROUP_MAX];
    for (size_t k = 0; k < o->n; k++) {
        it[k].id = o->items[k].id;
        it[k].addr = o->items[k].addr;
        it[k].len = o->items[k].len;
    }
    return dxl_build_bulk_read(buf, cap, it, o->n, len);
}

static bus_error collect_bulk_read(op *o, rx *r)
{
    uint8_t ids[GROUP_MAX];
    uint16_t lens[GROUP_MAX];
    uint8_t *dst[GROUP_MAX];
    bus_reply rep[GROUP_MAX];
    for (size_t k = 0; k < o->n; k++) {
        ids[k] = o->items[k].id;
        lens[k] = o->items[k].len;
        dst[k] = o->items[k].data;
    }
    bus_error e = collect_group(r->b, r, ids, o->n, lens, dst, rep);
    for (size_t k = 0; k < o->n; k++)
        o->items[k].reply = rep[k];
    return e;
}

bus_error bus_bulk_read(bus *b, bus_bulk_item *items, size_t n)
{
    if (!b || !items || n == 0u || n > GROUP_MAX)
        return BUS_ERR_ARG;
    op o = { .build = build_bulk_read,
             .collect = collect_bulk_read,
             .id = BUS_ID_BROADCAST,
             .items = items,
             .n = n };
    o.replies = (unsigned)n;
    for (size_t k = 0; k < n; k++) {
        if (!items[k].data || items[k].len == 0u || items[k].len > BUS_PACKET_MAX - 11u)
            return BUS_ERR_ARG;
        o.bytes_in += status_bytes(items[k].len);
        if (DXL_STATUS_SIZE_MAX(items[k].len) > o.packet_max)
            o.packet_max = DXL_STATUS_SIZE_MAX(items[k].len);
    }
    return run(b, &o);
}
