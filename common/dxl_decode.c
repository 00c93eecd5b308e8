/* dxl_decode.c: the incremental Protocol 2.0 decoder and the parameter parsers (see dxl.h).
 *
 * The decoder keeps the wire bytes of the packet being received at the front of the caller's
 * buffer. When a candidate is rejected after more than its first byte was buffered (bad CRC,
 * reserved, ID, length, overflow, an unstuffed header inside its body, truncation), the bytes after
 * its first byte are rescanned: a corrupted LEN that swallowed the next packet, or a header that
 * was really garbage, then costs nothing but the rejection. Rescanned bytes stay in the buffer
 * (buf[pend_at ..]) and are consumed before new input; the candidate being rebuilt from them
 * always lies strictly before them, so one buffer suffices. The CRC is computed as the bytes
 * arrive, so a packet costs one pass over its bytes. */
#include "dxl.h"

#include <string.h>

/* ---- CRC-16/BUYPASS ---------------------------------------------------------------------------
 */

/* table[i] = CRC register after shifting the byte i through the top 8 bits (poly 0x8005); the
 * same table ROBOTIS publishes. */
static const uint16_t crc_table[256] = {
    0x0000, 0x8005, 0x800F, 0x000A, 0x801B, 0x001E, 0x0014, 0x8011, 0x8033, 0x0036, 0x003C, 0x8039,
    0x0028, 0x802D, 0x8027, 0x0022, 0x8063, 0x0066, 0x006C, 0x8069, 0x0078, 0x807D, 0x8077, 0x0072,
    0x0050, 0x8055, 0x805F, 0x005A, 0x804B, 0x004E, 0x0044, 0x8041, 0x80C3, 0x00C6, 0x00CC, 0x80C9,
    0x00D8, 0x80DD, 0x80D7, 0x00D2, 0x00F0, 0x80F5, 0x80FF, 0x00FA, 0x80EB, 0x00EE, 0x00E4, 0x80E1,
    0x00A0, 0x80A5, 0x80AF, 0x00AA, 0x80BB, 0x00BE, 0x00B4, 0x80B1, 0x8093, 0x0096, 0x009C, 0x8099,
    0x0088, 0x808D, 0x8087, 0x0082, 0x8183, 0x0186, 0x018C, 0x8189, 0x0198, 0x819D, 0x8197, 0x0192,
    0x01B0, 0x81B5, 0x81BF, 0x01BA, 0x81AB, 0x01AE, 0x01A4, 0x81A1, 0x01E0, 0x81E5, 0x81EF, 0x01EA,
    0x81FB, 0x01FE, 0x01F4, 0x81F1, 0x81D3, 0x01D6, 0x01DC, 0x81D9, 0x01C8, 0x81CD, 0x81C7, 0x01C2,
    0x0140, 0x8145, 0x814F, 0x014A, 0x815B, 0x015E, 0x0154, 0x8151, 0x8173, 0x0176, 0x017C, 0x8179,
    0x0168, 0x816D, 0x8167, 0x0162, 0x8123, 0x0126, 0x012C, 0x8129, 0x0138, 0x813D, 0x8137, 0x0132,
    0x0110, 0x8115, 0x811F, 0x011A, 0x810B, 0x010E, 0x0104, 0x8101, 0x8303, 0x0306, 0x030C, 0x8309,
    0x0318, 0x831D, 0x8317, 0x0312, 0x0330, 0x8335, 0x833F, 0x033A, 0x832B, 0x032E, 0x0324, 0x8321,
    0x0360, 0x8365, 0x836F, 0x036A, 0x837B, 0x037E, 0x0374, 0x8371, 0x8353, 0x0356, 0x035C, 0x8359,
    0x0348, 0x834D, 0x8347, 0x0342, 0x03C0, 0x83C5, 0x83CF, 0x03CA, 0x83DB, 0x03DE, 0x03D4, 0x83D1,
    0x83F3, 0x03F6, 0x03FC, 0x83F9, 0x03E8, 0x83ED, 0x83E7, 0x03E2, 0x83A3, 0x03A6, 0x03AC, 0x83A9,
    0x03B8, 0x83BD, 0x83B7, 0x03B2, 0x0390, 0x8395, 0x839F, 0x039A, 0x838B, 0x038E, 0x0384, 0x8381,
    0x0280, 0x8285, 0x828F, 0x028A, 0x829B, 0x029E, 0x0294, 0x8291, 0x82B3, 0x02B6, 0x02BC, 0x82B9,
    0x02A8, 0x82AD, 0x82A7, 0x02A2, 0x82E3, 0x02E6, 0x02EC, 0x82E9, 0x02F8, 0x82FD, 0x82F7, 0x02F2,
    0x02D0, 0x82D5, 0x82DF, 0x02DA, 0x82CB, 0x02CE, 0x02C4, 0x82C1, 0x8243, 0x0246, 0x024C, 0x8249,
    0x0258, 0x825D, 0x8257, 0x0252, 0x0270, 0x8275, 0x827F, 0x027A, 0x826B, 0x026E, 0x0264, 0x8261,
    0x0220, 0x8225, 0x822F, 0x022A, 0x823B, 0x023E, 0x0234, 0x8231, 0x8213, 0x0216, 0x021C, 0x8219,
    0x0208, 0x820D, 0x8207, 0x0202,
};

/* One byte into the running CRC. It lives here, with the decoder, so that the decoder's inner
 * loops inline it and run the CRC while they copy. */
static inline uint16_t crc_step(uint16_t crc, uint8_t b)
{
    return (uint16_t)((uint16_t)(crc << 8) ^ crc_table[((crc >> 8) ^ b) & 0xFFu]);
}

uint16_t dxl_crc16_update(uint16_t crc, const uint8_t *data, size_t n)
{
    for (size_t i = 0; i < n; i++)
        crc = crc_step(crc, data[i]);
    return crc;
}

enum {
    S_SYNC = 0, /* searching FF FF FD: buf[0..len) holds the matched prefix */
    S_RSV,      /* FF FF FD seen: next the reserved byte */
    S_ID,
    S_LEN1,
    S_LEN2,
    S_BODY, /* INST .. CRC, until len == need */
};

enum {
    F_STATUS = 1u,
    F_FAST = 2u,
};

const char *dxl_reject_str(dxl_reject r)
{
    switch (r) {
    case DXL_REJECT_NONE:
        return "none";
    case DXL_REJECT_BAD_CRC:
        return "bad CRC";
    case DXL_REJECT_BAD_LENGTH:
        return "bad length";
    case DXL_REJECT_BAD_RESERVED:
        return "reserved byte not 0";
    case DXL_REJECT_BAD_ID:
        return "bad ID";
    case DXL_REJECT_OVERFLOW:
        return "packet larger than the buffer";
    case DXL_REJECT_TRUNCATED:
        return "truncated (timeout)";
    case DXL_REJECT_INTERRUPTED:
        return "interrupted by a header";
    case DXL_REJECT_UNKNOWN_INSTRUCTION:
        return "unknown instruction";
    case DXL_REJECT_COUNT:
        break;
    }
    return "?";
}

dxl_rc dxl_decoder_init(dxl_decoder *d, uint8_t *buf, size_t cap)
{
    if (!d || !buf || cap < DXL_DECODER_MIN_CAP)
        return DXL_E_BAD_ARG;
    memset(d, 0, sizeof *d);
    d->buf = buf;
    d->cap = cap;
    return DXL_OK;
}

bool dxl_decoder_busy(const dxl_decoder *d)
{
    return d->state != S_SYNC || d->len != 0 || d->pend != 0;
}

void dxl_decoder_timeout(dxl_decoder *d)
{
    d->idle = true;
}

/* Header-pattern progress after byte b: 1 = FF, 2 = FF FF, 3 = FF FF FD. */
static inline uint8_t run_next(uint8_t run, uint8_t b)
{
    if (b == 0xFF)
        return run == 1 || run == 2 ? 2 : 1;
    return b == 0xFD && run == 2 ? 3 : 0;
}

/* Start an event of the given kind and fill the header fields of ev->pkt from the candidate. */
static void describe(const dxl_decoder *d, dxl_event *ev, dxl_event_kind kind)
{
    memset(ev, 0, sizeof *ev);
    ev->kind = kind;
    ev->pkt.raw = d->buf;
    ev->pkt.raw_len = d->len;
    if (d->len >= 5 && d->buf[4] != 0xFD && d->buf[4] != 0xFF) {
        ev->id_known = true;
        ev->pkt.id = d->buf[4];
    }
    if (d->len >= 8) {
        ev->inst_known = true;
        ev->pkt.inst = d->buf[7];
        ev->pkt.is_status = (d->flags & F_STATUS) != 0;
        ev->pkt.is_fast = (d->flags & F_FAST) != 0;
    }
}

/* Report a rejection of the buffered candidate; with rescan, queue its bytes after the first
 * for another search (ahead of any bytes still queued). */
static bool reject(dxl_decoder *d, dxl_event *ev, dxl_reject why, bool rescan)
{
    describe(d, ev, DXL_EV_REJECT);
    ev->reason = why;
    d->counters.rejects[why]++;
    if (rescan && d->len > 1) {
        /* Queued bytes lie at pend_at >= len: move them right after the candidate. */
        if (d->pend && d->pend_at != d->len)
            memmove(d->buf + d->len, d->buf + d->pend_at, d->pend);
        d->pend += d->len - 1;
        d->pend_at = 1;
    }
    d->state = S_SYNC;
    d->len = 0;
    return true;
}

/* The candidate is complete (len == need): check the CRC, then unstuff and report. */
static bool complete(dxl_decoder *d, dxl_event *ev)
{
    uint8_t *b = d->buf;
    size_t need = d->need;
    if (d->crc != dxl_get_u16(b + need - 2))
        return reject(d, ev, DXL_REJECT_BAD_CRC, true);
    if (!dxl_inst_known(b[7]))
        return reject(d, ev, DXL_REJECT_UNKNOWN_INSTRUCTION, false);

    dxl_packet *p = &ev->pkt;
    bool status = (d->flags & F_STATUS) != 0;
    describe(d, ev, DXL_EV_PACKET);
    const uint8_t *body = b + 7; /* INST [ERR] params, unstuffed */
    size_t body_len = need - 9;
    if (d->stuffed) {
        /* Unstuff after the wire bytes (before any queued rescan bytes) to keep both. */
        size_t limit = d->pend ? d->pend_at : d->cap;
        size_t out_len = body_len - d->stuffed;
        uint8_t *dst = b + 7;
        if (need + out_len <= limit) {
            dst = b + need;
        } else {
            p->raw = NULL;
            p->raw_len = 0;
        }
        body_len = dxl_unstuff(b + 7, body_len, dst);
        body = dst;
    }
    p->error = status ? body[1] : 0;
    p->params = body + (status ? 2 : 1);
    p->n_params = body_len - (status ? 2u : 1u);
    d->counters.packets++;
    if (d->flags & F_FAST)
        d->counters.fast++;
    d->state = S_SYNC;
    d->len = 0;
    return true;
}

/* One byte through the state machine; true when an event was stored in *ev. */
static bool step(dxl_decoder *d, uint8_t b, dxl_event *ev)
{
    uint8_t *buf = d->buf;
    switch (d->state) {
    case S_SYNC:
        /* Match FF FF FD, keeping the longest prefix that may still start a header. */
        if (b == 0xFF) {
            if (d->len < 2)
                buf[d->len++] = 0xFF;
            else
                d->counters.discarded++; /* FF FF FF: the first FF cannot start it */
        } else if (b == 0xFD && d->len == 2) {
            buf[d->len++] = 0xFD;
            d->state = S_RSV;
        } else {
            d->counters.discarded += (uint32_t)d->len + 1u;
            d->len = 0;
        }
        return false;
    case S_RSV:
        if (b == 0xFD) {
            /* FF FF FD FD is stuffing of a body we are not in: not a header. */
            d->counters.discarded += 4u;
            d->len = 0;
            d->state = S_SYNC;
            return false;
        }
        buf[d->len++] = b;
        if (b != 0x00)
            return reject(d, ev, DXL_REJECT_BAD_RESERVED, true);
        d->state = S_ID;
        return false;
    case S_ID:
        buf[d->len++] = b;
        if (b == 0xFD || b == 0xFF)
            return reject(d, ev, DXL_REJECT_BAD_ID, true);
        d->state = S_LEN1;
        return false;
    case S_LEN1:
        buf[d->len++] = b;
        d->state = S_LEN2;
        return false;
    case S_LEN2: {
        buf[d->len++] = b;
        size_t len_field = dxl_get_u16(buf + 5);
        if (len_field < 3)
            return reject(d, ev, DXL_REJECT_BAD_LENGTH, true);
        d->need = len_field + 7u;
        d->run = 0;
        d->stuffed = 0;
        d->flags = 0;
        d->crc = dxl_crc16_update(0, buf, 7);
        /* Too large for the buffer: report it once, then search on from its second byte. Its
         * stuffed body holds no header, so this skips it as surely as counting LEN would, and a
         * fake header (garbage, corrupted LEN) cannot swallow the packets that follow. */
        if (d->need > d->cap)
            return reject(d, ev, DXL_REJECT_OVERFLOW, true);
        d->state = S_BODY;
        return false;
    }
    case S_BODY: {
        size_t pos = d->len;
        buf[d->len++] = b;
        if (pos < d->need - 2)
            d->crc = crc_step(d->crc, b);
        if (pos == 7) {
            if (b == DXL_INST_STATUS) {
                d->flags = F_STATUS;
                if (buf[4] == DXL_ID_BROADCAST)
                    d->flags |= F_FAST;
                if (d->need < 11) /* LEN < 4: no room for ERR */
                    return reject(d, ev, DXL_REJECT_BAD_LENGTH, true);
            }
        }
        if (pos < d->need - 2 && !(d->flags & F_FAST)) {
            /* Stuffed body: after FF FF FD comes the stuffing FD, else a new header began. */
            if (d->run == 3) {
                if (b != 0xFD)
                    return reject(d, ev, DXL_REJECT_INTERRUPTED, true);
                d->stuffed++;
                d->run = 0;
            } else {
                d->run = run_next(d->run, b);
                if (d->run == 3 && pos == d->need - 3)
                    return reject(d, ev, DXL_REJECT_INTERRUPTED, true);
            }
        }
        if (d->len == d->need)
            return complete(d, ev);
        return false;
    }
    }
    return false;
}

/* After a timeout: report a packet in progress as truncated (its bytes are rescanned), drop a
 * partial header silently. True when an event was stored. */
static bool flush_idle(dxl_decoder *d, dxl_event *ev)
{
    if (d->len >= 4)
        return reject(d, ev, DXL_REJECT_TRUNCATED, true);
    d->counters.discarded += (uint32_t)d->len;
    d->len = 0;
    d->state = S_SYNC;
    d->idle = false;
    return false;
}

/* Fast path for a body: copy bytes that cannot change the state (any byte of a fast reply; in a
 * stuffed body, bytes other than FF while no header pattern is in progress), the INST byte and
 * the CRC bytes, updating the CRC; anything else goes through step(). Returns the bytes taken;
 * *done when they completed the packet (then complete() reports it). */
static size_t body_run(dxl_decoder *d, const uint8_t *in, size_t n, bool *done)
{
    size_t need = d->need, end = need - 2, len = d->len, j = 0;
    if (d->state != S_BODY)
        return 0;
    uint8_t *buf = d->buf;
    if (len == 7) {
        /* INST: a status packet needs room for ERR; the run of the stuffing check starts. */
        uint8_t b = in[0];
        if (b == DXL_INST_STATUS && (buf[4] == DXL_ID_BROADCAST || need < 11))
            return 0; /* fast replies and short statuses: step() sets them up */
        if (b == 0xFF)
            return 0;
        d->flags = b == DXL_INST_STATUS ? F_STATUS : 0;
        buf[len++] = b;
        d->crc = crc_step(d->crc, b);
        j = 1;
    }
    if (len < end) {
        size_t k = end - len < n - j ? end - len : n - j, m = 0;
        const uint8_t *src = in + j;
        uint8_t *dst = buf + len;
        uint16_t crc = d->crc;
        if (d->flags & F_FAST) {
            for (; m < k; m++)
                crc = crc_step(crc, dst[m] = src[m]);
        } else if (d->run == 0) {
            for (; m < k && src[m] != 0xFF; m++)
                crc = crc_step(crc, dst[m] = src[m]);
        }
        d->crc = crc;
        len += m;
        j += m;
    }
    if (len >= end && !(d->flags & F_FAST) && d->run != 0) {
        d->len = len;
        return j; /* a pattern in progress at the body's end: step() decides */
    }
    while (len >= end && len < need && j < n)
        buf[len++] = in[j++];
    d->len = len;
    *done = len == need;
    return j;
}

/* Fast path for a whole header FF FF FD 00 ID LEN at the start of a search, when it is valid;
 * anything unusual goes through step() byte by byte. Returns the bytes taken (0 or 7). */
static size_t header_run(dxl_decoder *d, const uint8_t *in, size_t n)
{
    if (d->state != S_SYNC || d->len != 0 || n < 7 || in[0] != 0xFF || in[1] != 0xFF ||
        in[2] != 0xFD || in[3] != 0x00 || in[4] == 0xFD || in[4] == 0xFF)
        return 0;
    size_t len_field = dxl_get_u16(in + 5);
    if (len_field < 3 || len_field + 7u > d->cap)
        return 0;
    memcpy(d->buf, in, 7);
    d->len = 7;
    d->need = len_field + 7u;
    d->run = 0;
    d->stuffed = 0;
    d->flags = 0;
    uint16_t crc = 0;
    for (int k = 0; k < 7; k++)
        crc = crc_step(crc, in[k]);
    d->crc = crc;
    d->state = S_BODY;
    return 7;
}

size_t dxl_decoder_feed(dxl_decoder *d, const uint8_t *in, size_t n, dxl_event *ev)
{
    ev->kind = DXL_EV_NONE;
    /* Bytes queued by a rejection come first, then the effect of a timeout, then new input. */
    for (;;) {
        while (d->pend) {
            uint8_t b = d->buf[d->pend_at++];
            d->pend--;
            if (step(d, b, ev))
                return 0;
        }
        if (!d->idle)
            break;
        if (flush_idle(d, ev))
            return 0;
    }
    for (size_t i = 0; i < n;) {
        bool done = false;
        size_t j = header_run(d, in + i, n - i);
        if (j == 0)
            j = body_run(d, in + i, n - i, &done);
        d->counters.bytes += (uint32_t)j;
        i += j;
        if (done) {
            complete(d, ev);
            return i;
        }
        if (i == n)
            break;
        d->counters.bytes++;
        if (step(d, in[i++], ev))
            return i;
    }
    return n;
}

/* ---- Instruction params ------------------------------------------------------------------- */

dxl_rc dxl_parse_read(const dxl_packet *p, uint16_t *addr, uint16_t *len)
{
    if (!p || p->inst != DXL_INST_READ || p->is_status)
        return DXL_E_BAD_ARG;
    if (p->n_params != 4)
        return DXL_E_FORMAT;
    if (addr)
        *addr = dxl_get_u16(p->params);
    if (len)
        *len = dxl_get_u16(p->params + 2);
    return DXL_OK;
}

/* Mark id in a 256-bit set; false if it was already there or is not a device ID. */
static bool id_once(uint32_t seen[8], uint8_t id)
{
    uint32_t bit = 1u << (id & 31u);
    if (id > DXL_ID_MAX || (seen[id >> 5] & bit))
        return false;
    seen[id >> 5] |= bit;
    return true;
}

dxl_rc dxl_find_write_slot(const dxl_packet *p, uint8_t id, dxl_write_slot *slot)
{
    if (!p || !slot || p->is_status)
        return DXL_E_BAD_ARG;
    const uint8_t *q = p->params;
    size_t n = p->n_params;
    uint32_t seen[8] = { 0 };
    bool found = false;
    switch (p->inst) {
    case DXL_INST_WRITE:
    case DXL_INST_REG_WRITE:
        if (n < 2)
            return DXL_E_FORMAT;
        slot->addr = dxl_get_u16(q);
        slot->len = (uint16_t)(n - 2);
        slot->data = q + 2;
        return DXL_OK;
    case DXL_INST_SYNC_WRITE: {
        if (n < 4)
            return DXL_E_FORMAT;
        uint16_t addr = dxl_get_u16(q), len = dxl_get_u16(q + 2);
        size_t per = (size_t)len + 1u;
        if ((n - 4) % per != 0)
            return DXL_E_FORMAT;
        for (size_t off = 4; off < n; off += per) {
            if (!id_once(seen, q[off]))
                return DXL_E_FORMAT;
            if (q[off] == id) {
                slot->addr = addr;
                slot->len = len;
                slot->data = q + off + 1;
                found = true;
            }
        }
        return found ? DXL_OK : DXL_E_NOT_FOUND;
    }
    case DXL_INST_BULK_WRITE:
        for (size_t off = 0; off < n;) {
            if (n - off < 5)
                return DXL_E_FORMAT;
            uint16_t len = dxl_get_u16(q + off + 3);
            if (n - off - 5 < len || !id_once(seen, q[off]))
                return DXL_E_FORMAT;
            if (q[off] == id) {
                slot->addr = dxl_get_u16(q + off + 1);
                slot->len = len;
                slot->data = q + off + 5;
                found = true;
            }
            off += 5u + len;
        }
        return found ? DXL_OK : DXL_E_NOT_FOUND;
    default:
        return DXL_E_BAD_ARG;
    }
}

dxl_rc dxl_find_read_slot(const dxl_packet *p, uint8_t id, dxl_read_slot *slot)
{
    if (!p || !slot || p->is_status)
        return DXL_E_BAD_ARG;
    const uint8_t *q = p->params;
    size_t n = p->n_params;
    uint32_t seen[8] = { 0 };
    bool found = false;
    size_t total = 0, count = 0;
    switch (p->inst) {
    case DXL_INST_SYNC_READ:
    case DXL_INST_FAST_SYNC_READ: {
        if (n < 4)
            return DXL_E_FORMAT;
        uint16_t addr = dxl_get_u16(q), len = dxl_get_u16(q + 2);
        for (size_t k = 4; k < n; k++) {
            if (!id_once(seen, q[k]))
                return DXL_E_FORMAT;
            if (q[k] == id) {
                slot->addr = addr;
                slot->len = len;
                slot->index = count;
                slot->before = count * len;
                found = true;
            }
            count++;
        }
        total = count * len;
        break;
    }
    case DXL_INST_BULK_READ:
    case DXL_INST_FAST_BULK_READ:
        if (n % 5 != 0)
            return DXL_E_FORMAT;
        for (size_t off = 0; off < n; off += 5) {
            uint16_t len = dxl_get_u16(q + off + 3);
            if (!id_once(seen, q[off]))
                return DXL_E_FORMAT;
            if (q[off] == id) {
                slot->addr = dxl_get_u16(q + off + 1);
                slot->len = len;
                slot->index = count;
                slot->before = total;
                found = true;
            }
            total += len;
            count++;
        }
        break;
    default:
        return DXL_E_BAD_ARG;
    }
    if (!found)
        return DXL_E_NOT_FOUND;
    slot->count = count;
    slot->total = total;
    return DXL_OK;
}

/* ---- Fast replies, controller side ------------------------------------------------------- */

dxl_rc dxl_parse_fast_reply(const uint8_t *raw, size_t raw_len, const uint16_t *data_lens,
                            size_t count, dxl_fast_block *blocks, size_t *n_good)
{
    static const uint8_t head[5] = { 0xFF, 0xFF, 0xFD, 0x00, DXL_ID_BROADCAST };
    if (n_good)
        *n_good = 0;
    if (!raw || (count && (!data_lens || !blocks)))
        return DXL_E_BAD_ARG;
    if (count == 0 || raw_len < DXL_HEADER_SIZE || memcmp(raw, head, sizeof head) != 0 ||
        raw[7] != DXL_INST_STATUS)
        return DXL_E_FORMAT;
    size_t expect = 1;
    for (size_t k = 0; k < count; k++)
        expect += (size_t)data_lens[k] + 4u;
    if (dxl_get_u16(raw + 5) != expect)
        return DXL_E_FORMAT;

    /* Walk the blocks, carrying the running CRC over every wire byte. */
    uint16_t crc = dxl_crc16(raw, DXL_HEADER_SIZE);
    size_t pos = DXL_HEADER_SIZE;
    for (size_t k = 0; k < count; k++) {
        size_t n = data_lens[k];
        if (raw_len - pos < n + 4u)
            return DXL_E_TRUNCATED;
        blocks[k].err = raw[pos];
        blocks[k].id = raw[pos + 1];
        blocks[k].len = (uint16_t)n;
        blocks[k].data = raw + pos + 2;
        crc = dxl_crc16_update(crc, raw + pos, n + 2u);
        if (crc != dxl_get_u16(raw + pos + n + 2))
            return DXL_E_CRC;
        crc = dxl_crc16_update(crc, raw + pos + n + 2, 2);
        pos += n + 4u;
        if (n_good)
            *n_good = k + 1;
    }
    return DXL_OK;
}
