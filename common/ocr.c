/* ocr.c: the OpenCR bootloader protocol codec (see ocr.h). */
#include "ocr.h"

#include <string.h>

/* ---- The message table --------------------------------------------------------------------- */

typedef struct {
    uint8_t len, crc_extra;
    const char *name;
} msg_row;

static const msg_row msg_table[OCR_MSG_LAST - OCR_MSG_FIRST + 1u] = {
    { 20, 192, "ACK" },           { 9, 166, "READ_VERSION" }, { 9, 140, "READ_BOARD_NAME" },
    { 10, 126, "READ_TAG" },      { 9, 8, "WRITE_BEGIN" },    { 9, 48, "WRITE_END" },
    { 132, 233, "WRITE_PACKET" }, { 7, 226, "WRITE_BLOCK" },  { 13, 13, "ERASE" },
    { 17, 31, "VERIFY" },         { 134, 9, "READ_PACKET" },  { 7, 131, "READ_BLOCK" },
    { 9, 37, "JUMP_TO_FW" },
};

static const msg_row *row_of(uint8_t id)
{
    if (id < OCR_MSG_FIRST || id > OCR_MSG_LAST)
        return NULL;
    return &msg_table[id - OCR_MSG_FIRST];
}

bool ocr_msg_info(uint8_t id, uint8_t *len, uint8_t *crc_extra)
{
    const msg_row *r = row_of(id);
    if (len)
        *len = r ? r->len : 0;
    if (crc_extra)
        *crc_extra = r ? r->crc_extra : 0;
    return r != NULL;
}

const char *ocr_msg_name(uint8_t id)
{
    const msg_row *r = row_of(id);
    return r ? r->name : "?";
}

const char *ocr_rc_str(ocr_rc rc)
{
    switch (rc) {
    case OCR_OK:
        return "ok";
    case OCR_E_NOSPACE:
        return "output buffer too small";
    case OCR_E_UNKNOWN:
        return "message id not in the table";
    case OCR_E_LENGTH:
        return "payload length differs from the message's";
    case OCR_E_ARG:
        return "field out of range";
    }
    return "?";
}

const char *ocr_err_str(uint16_t err)
{
    switch (err) {
    case OCR_ERR_OK:
        return "OK";
    case OCR_ERR_INVALID_CMD:
        return "invalid command";
    case OCR_ERR_FLASH_WRITE:
        return "flash write error";
    case OCR_ERR_FLASH_ERASE:
        return "flash erase error";
    case OCR_ERR_FLASH_SIZE:
        return "size beyond the application region";
    case OCR_ERR_FLASH_CRC:
        return "checksum mismatch";
    }
    return "?";
}

const char *ocr_reject_str(ocr_reject r)
{
    switch (r) {
    case OCR_REJECT_NONE:
        return "none";
    case OCR_REJECT_CHECKSUM:
        return "bad checksum";
    case OCR_REJECT_LENGTH:
        return "wrong payload length for the message id";
    case OCR_REJECT_TRUNCATED:
        return "truncated frame";
    case OCR_REJECT_COUNT:
        break;
    }
    return "?";
}

/* ---- Checksums ------------------------------------------------------------------------------ */

uint16_t ocr_x25(uint16_t crc, const uint8_t *p, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        uint8_t t = (uint8_t)(p[i] ^ (uint8_t)(crc & 0xFFu));
        t = (uint8_t)(t ^ (uint8_t)(t << 4));
        crc = (uint16_t)((crc >> 8) ^ ((uint16_t)t << 8) ^ ((uint16_t)t << 3) ^ (t >> 4));
    }
    return crc;
}

uint32_t ocr_sum(uint32_t c, const uint8_t *p, size_t n)
{
    for (size_t i = 0; i < n; i++)
        c = (c ^ p[i]) + p[i];
    return c;
}

/* ---- Packing ----------------------------------------------------------------------------------
 */

static void put16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}

static void put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static uint16_t get16(const uint8_t *p)
{
    return (uint16_t)(p[0] | (uint16_t)p[1] << 8);
}

static uint32_t get32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

ocr_rc ocr_pack(const ocr_msg *m, uint8_t *p, uint8_t *len)
{
    const msg_row *r = row_of(m->id);
    *len = 0;
    if (!r)
        return OCR_E_UNKNOWN;
    memset(p, 0, r->len);
    switch ((ocr_msg_id)m->id) {
    case OCR_MSG_ACK:
        put16(p, m->u.ack.err_code);
        p[2] = m->u.ack.msg_id;
        p[3] = m->u.ack.length;
        memcpy(p + 4, m->u.ack.data, OCR_ACK_DATA);
        break;
    case OCR_MSG_READ_VERSION:
    case OCR_MSG_READ_BOARD_NAME:
    case OCR_MSG_WRITE_BEGIN:
    case OCR_MSG_WRITE_END:
    case OCR_MSG_JUMP:
        p[0] = m->u.cmd.resp;
        memcpy(p + 1, m->u.cmd.param, 8);
        break;
    case OCR_MSG_READ_TAG:
        p[0] = m->u.tag.resp;
        p[1] = m->u.tag.type;
        memcpy(p + 2, m->u.tag.param, 8);
        break;
    case OCR_MSG_WRITE_PACKET:
        put16(p, m->u.wpkt.addr);
        p[2] = m->u.wpkt.resp;
        p[3] = m->u.wpkt.length;
        memcpy(p + 4, m->u.wpkt.data, OCR_PACKET_DATA);
        break;
    case OCR_MSG_WRITE_BLOCK:
    case OCR_MSG_READ_BLOCK:
        put32(p, m->u.block.addr);
        put16(p + 4, m->u.block.length);
        p[6] = m->u.block.resp;
        break;
    case OCR_MSG_ERASE:
        put32(p, m->u.erase.length);
        p[4] = m->u.erase.resp;
        memcpy(p + 5, m->u.erase.param, 8);
        break;
    case OCR_MSG_VERIFY:
        put32(p, m->u.verify.length);
        put32(p + 4, m->u.verify.crc);
        p[8] = m->u.verify.resp;
        memcpy(p + 9, m->u.verify.param, 8);
        break;
    case OCR_MSG_READ_PACKET:
        put32(p, m->u.rpkt.addr);
        p[4] = m->u.rpkt.resp;
        p[5] = m->u.rpkt.length;
        memcpy(p + 6, m->u.rpkt.data, OCR_PACKET_DATA);
        break;
    }
    *len = r->len;
    return OCR_OK;
}

ocr_rc ocr_unpack(uint8_t id, const uint8_t *p, size_t len, ocr_msg *m)
{
    const msg_row *r = row_of(id);
    memset(m, 0, sizeof *m);
    m->id = id;
    if (!r)
        return OCR_E_UNKNOWN;
    if (len != r->len)
        return OCR_E_LENGTH;
    switch ((ocr_msg_id)id) {
    case OCR_MSG_ACK:
        m->u.ack.err_code = get16(p);
        m->u.ack.msg_id = p[2];
        m->u.ack.length = p[3];
        memcpy(m->u.ack.data, p + 4, OCR_ACK_DATA);
        break;
    case OCR_MSG_READ_VERSION:
    case OCR_MSG_READ_BOARD_NAME:
    case OCR_MSG_WRITE_BEGIN:
    case OCR_MSG_WRITE_END:
    case OCR_MSG_JUMP:
        m->u.cmd.resp = p[0];
        memcpy(m->u.cmd.param, p + 1, 8);
        break;
    case OCR_MSG_READ_TAG:
        m->u.tag.resp = p[0];
        m->u.tag.type = p[1];
        memcpy(m->u.tag.param, p + 2, 8);
        break;
    case OCR_MSG_WRITE_PACKET:
        m->u.wpkt.addr = get16(p);
        m->u.wpkt.resp = p[2];
        m->u.wpkt.length = p[3];
        memcpy(m->u.wpkt.data, p + 4, OCR_PACKET_DATA);
        break;
    case OCR_MSG_WRITE_BLOCK:
    case OCR_MSG_READ_BLOCK:
        m->u.block.addr = get32(p);
        m->u.block.length = get16(p + 4);
        m->u.block.resp = p[6];
        break;
    case OCR_MSG_ERASE:
        m->u.erase.length = get32(p);
        m->u.erase.resp = p[4];
        memcpy(m->u.erase.param, p + 5, 8);
        break;
    case OCR_MSG_VERIFY:
        m->u.verify.length = get32(p);
        m->u.verify.crc = get32(p + 4);
        m->u.verify.resp = p[8];
        memcpy(m->u.verify.param, p + 9, 8);
        break;
    case OCR_MSG_READ_PACKET:
        m->u.rpkt.addr = get32(p);
        m->u.rpkt.resp = p[4];
        m->u.rpkt.length = p[5];
        memcpy(m->u.rpkt.data, p + 6, OCR_PACKET_DATA);
        break;
    }
    return OCR_OK;
}

ocr_rc ocr_frame_build(uint8_t seq, uint8_t msgid, uint8_t crc_extra, const uint8_t *payload,
                       size_t len, uint8_t *out, size_t cap, size_t *out_len)
{
    *out_len = 0;
    if (len > OCR_PAYLOAD_MAX)
        return OCR_E_LENGTH;
    if (cap < len + OCR_FRAME_OVERHEAD)
        return OCR_E_NOSPACE;
    out[0] = OCR_STX;
    out[1] = (uint8_t)len;
    out[2] = seq;
    out[3] = 0;
    out[4] = 0;
    out[5] = msgid;
    if (len)
        memcpy(out + OCR_HEADER_SIZE, payload, len);
    uint16_t ck = ocr_x25(OCR_X25_INIT, out + 1, OCR_HEADER_SIZE - 1u + len);
    ck = ocr_x25(ck, &crc_extra, 1);
    put16(out + OCR_HEADER_SIZE + len, ck);
    *out_len = len + OCR_FRAME_OVERHEAD;
    return OCR_OK;
}

ocr_rc ocr_build(const ocr_msg *m, uint8_t seq, uint8_t *out, size_t cap, size_t *out_len)
{
    uint8_t payload[OCR_PAYLOAD_MAX];
    uint8_t len;
    *out_len = 0;
    ocr_rc rc = ocr_pack(m, payload, &len);
    if (rc != OCR_OK)
        return rc;
    return ocr_frame_build(seq, m->id, row_of(m->id)->crc_extra, payload, len, out, cap, out_len);
}

/* ---- Decoder ----------------------------------------------------------------------------------
 * Invariant: len + rs_n <= OCR_FRAME_MAX (bytes are taken from rescan before new input, and a
 * rejection moves at most len - 1 bytes back), so a rescan never overflows. */

void ocr_decoder_init(ocr_decoder *d)
{
    memset(d, 0, sizeof *d);
}

void ocr_decoder_reset(ocr_decoder *d)
{
    ocr_counters c = d->counters;
    ocr_decoder_init(d);
    d->counters = c;
}

bool ocr_decoder_busy(const ocr_decoder *d)
{
    return (!d->done && d->len > 0) || d->rs_n > 0;
}

void ocr_decoder_timeout(ocr_decoder *d)
{
    if (!d->done && d->len > 0)
        d->timed_out = true;
}

/* Report the candidate buf[0..len) as rejected and put its bytes after the FE back for a
 * rescan, ahead of those still waiting. */
static void reject(ocr_decoder *d, ocr_reject why, ocr_event *ev)
{
    size_t back = d->len - 1u;
    memmove(d->rescan + back, d->rescan + d->rs_at, d->rs_n);
    memcpy(d->rescan, d->buf + 1, back);
    d->rs_at = 0;
    d->rs_n += back;
    ev->kind = OCR_EV_REJECT;
    ev->reason = why;
    ev->frame.raw = d->buf;
    ev->frame.raw_len = d->len;
    ev->frame.msgid = d->len >= OCR_HEADER_SIZE ? d->buf[5] : 0;
    d->counters.rejects[why]++;
    d->done = true;
}

/* The header is complete (len == OCR_HEADER_SIZE): a table id must have its length. */
static bool header_ok(const ocr_decoder *d)
{
    uint8_t want;
    return !ocr_msg_info(d->buf[5], &want, NULL) || want == d->buf[1];
}

static void complete(ocr_decoder *d, ocr_event *ev)
{
    size_t plen = d->buf[1];
    uint8_t extra;
    bool known = ocr_msg_info(d->buf[5], NULL, &extra);
    uint16_t ck = ocr_x25(OCR_X25_INIT, d->buf + 1, OCR_HEADER_SIZE - 1u + plen);
    ck = ocr_x25(ck, &extra, 1);
    if (ck != get16(d->buf + OCR_HEADER_SIZE + plen)) {
        reject(d, OCR_REJECT_CHECKSUM, ev);
        return;
    }
    ocr_frame *f = &ev->frame;
    f->seq = d->buf[2];
    f->sysid = d->buf[3];
    f->compid = d->buf[4];
    f->msgid = d->buf[5];
    f->known = known;
    f->payload = d->buf + OCR_HEADER_SIZE;
    f->len = plen;
    f->raw = d->buf;
    f->raw_len = d->len;
    if (known)
        (void)ocr_unpack(f->msgid, f->payload, plen, &f->msg);
    else
        f->msg.id = f->msgid;
    ev->kind = OCR_EV_FRAME;
    d->counters.frames++;
    if (!known)
        d->counters.unknown++;
    d->done = true;
}

size_t ocr_decoder_feed(ocr_decoder *d, const uint8_t *in, size_t n, ocr_event *ev)
{
    memset(ev, 0, sizeof *ev);
    if (d->done) {
        d->done = false;
        d->len = 0;
    }
    if (d->timed_out) {
        d->timed_out = false;
        if (d->len > 0) {
            reject(d, OCR_REJECT_TRUNCATED, ev);
            return 0;
        }
    }
    size_t used = 0;
    for (;;) {
        uint8_t b;
        if (d->rs_n > 0) {
            b = d->rescan[d->rs_at++];
            d->rs_n--;
            if (d->rs_n == 0)
                d->rs_at = 0;
        } else if (used < n) {
            b = in[used++];
            d->counters.bytes++;
        } else {
            return used;
        }
        if (d->len == 0 && b != OCR_STX) {
            d->counters.discarded++;
            continue;
        }
        d->buf[d->len++] = b;
        if (d->len == OCR_HEADER_SIZE && !header_ok(d)) {
            reject(d, OCR_REJECT_LENGTH, ev);
            return used;
        }
        if (d->len >= 2 && d->len == (size_t)d->buf[1] + OCR_FRAME_OVERHEAD) {
            complete(d, ev);
            return used;
        }
    }
}
