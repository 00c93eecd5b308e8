/* ocr_boot.c: the virtual OpenCR bootloader (see ocr_boot.h). */
/* strnlen */
#define _POSIX_C_SOURCE 200809L
#include "ocr_boot.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void ocr_boot_faults_none(ocr_boot_faults *f)
{
    memset(f, 0, sizeof *f);
    f->stuck_offset = -1;
}

int ocr_boot_fault_parse(const char *spec, ocr_boot_faults *f, char *err, size_t errcap)
{
    const char *eq = strchr(spec, '=');
    size_t nlen = eq ? (size_t)(eq - spec) : strlen(spec);
    long v = -1;
    if (eq) {
        char *end = NULL;
        v = strtol(eq + 1, &end, 0);
        if (eq[1] == 0 || *end != 0 || v < 0 || v > 100000000) {
            snprintf(err, errcap, "%s: the argument is a count or a time (0..100000000)", spec);
            return -1;
        }
    }
#define IS(name) (nlen == sizeof name - 1 && !strncmp(spec, name, nlen))
    if (IS("drop")) {
        f->drop_every = v < 0 ? 97u : (uint32_t)v;
    } else if (IS("corrupt")) {
        f->corrupt_every = v < 0 ? 7u : (uint32_t)v;
    } else if (IS("slow-erase")) {
        f->erase_ms = v < 0 ? 1500u : (uint32_t)v;
    } else if (IS("vanish")) {
        f->vanish_after = v < 0 ? 2u : (uint32_t)v;
    } else if (IS("verify")) {
        if (v >= (long)OCR_APP_SIZE) {
            snprintf(err, errcap, "%s: the offset is inside the 768 KiB region", spec);
            return -1;
        }
        f->stuck_offset = v < 0 ? 256 : (int32_t)v;
    } else if (IS("app") && !eq) {
        f->app = true;
    } else {
        snprintf(err, errcap,
                 "%s: unknown fault (drop[=N] corrupt[=N] slow-erase[=MS] vanish[=N] "
                 "verify[=OFFSET] app)",
                 spec);
        return -1;
    }
#undef IS
    return 0;
}

uint8_t ocr_boot_read(const ocr_boot *b, uint32_t offset)
{
    return offset < OCR_APP_SIZE ? b->flash[offset] : 0xFF;
}

static bool image_present(const ocr_boot *b)
{
    for (uint32_t i = 0; i < 4; i++)
        if (ocr_boot_read(b, i) != 0xFF)
            return true;
    return false;
}

void ocr_boot_init(ocr_boot *b, const ocr_boot_faults *f)
{
    memset(b, 0, sizeof *b);
    memset(b->flash, 0xFF, sizeof b->flash);
    snprintf(b->name, sizeof b->name, "%s", "OpenCR R1.0");
    if (f)
        b->faults = *f;
    else
        ocr_boot_faults_none(&b->faults);
    ocr_decoder_init(&b->dec);
    b->state = b->faults.app ? OCR_BOOT_APP : OCR_BOOT_LOADER;
}

void ocr_boot_reset(ocr_boot *b, bool iwdg, bool sw2)
{
    b->faults.vanish_after = 0;
    b->faults.app = false;
    b->in_len = b->out_len = 0;
    b->busy_until = 0;
    b->block_received = b->block_total = 0;
    b->block_count = b->block_count_total = 0;
    ocr_decoder_reset(&b->dec);
    b->state = iwdg || sw2 || !image_present(b) ? OCR_BOOT_LOADER : OCR_BOOT_APP;
}

/* ---- Replies ---- */

static void queue(ocr_boot *b, const uint8_t *p, size_t n, uint64_t due)
{
    if (b->out_len + n > sizeof b->out)
        return; /* the host is not reading: USB would stall; drop instead */
    memcpy(b->out + b->out_len, p, n);
    if (b->out_len == 0 || due > b->out_due)
        b->out_due = due;
    b->out_len += n;
}

static void send(ocr_boot *b, const ocr_msg *m, uint64_t due)
{
    uint8_t f[OCR_FRAME_MAX];
    size_t n;
    if (ocr_build(m, b->seq++, f, sizeof f, &n) != OCR_OK)
        return;
    b->counters.replies++;
    if (b->faults.corrupt_every && b->counters.replies % b->faults.corrupt_every == 0) {
        f[n / 2] ^= 0x20u;
        b->counters.corrupted++;
    }
    queue(b, f, n, due);
}

static void ack(ocr_boot *b, uint8_t msg_id, uint16_t err, const uint8_t *data, uint8_t len,
                uint64_t due)
{
    ocr_msg m;
    memset(&m, 0, sizeof m);
    m.id = OCR_MSG_ACK;
    m.u.ack.err_code = err;
    m.u.ack.msg_id = msg_id;
    m.u.ack.length = len;
    if (len)
        memcpy(m.u.ack.data, data, len);
    send(b, &m, due);
}

static void le32(uint8_t *p, uint32_t v)
{
    for (int i = 0; i < 4; i++)
        p[i] = (uint8_t)(v >> (8 * i));
}

/* ---- Commands ---- */

static uint16_t write_block(ocr_boot *b, uint32_t addr, uint16_t length)
{
    uint32_t words = length / 4u;
    if (words % 4u)
        words++;
    for (uint32_t i = 0; i < words; i++) {
        uint64_t at = (uint64_t)addr + 4u * i;
        if (at + 4u > OCR_APP_SIZE)
            return OCR_ERR_FLASH_WRITE;
        for (uint32_t k = 0; k < 4; k++) {
            uint32_t src = 4u * i + k;
            uint8_t v = src < OCR_BLOCK_MAX ? b->block[src] : 0;
            if (b->faults.stuck_offset >= 0 && at + k == (uint64_t)b->faults.stuck_offset)
                v |= 0x10u; /* the worn cell: its bit 4 does not program */
            b->flash[at + k] &= v;
        }
    }
    return OCR_ERR_OK;
}

static void handle(ocr_boot *b, const ocr_frame *f, uint64_t now)
{
    b->counters.frames++;
    if (b->faults.drop_every && b->counters.frames % b->faults.drop_every == 0) {
        b->counters.dropped++;
        return;
    }
    if (!f->known) {
        b->counters.unknown++;
        ack(b, f->msgid, OCR_ERR_INVALID_CMD, NULL, 0, now);
        return;
    }
    const ocr_msg *m = &f->msg;
    uint8_t data[OCR_ACK_DATA];
    memset(data, 0, sizeof data);
    switch ((ocr_msg_id)m->id) {
    case OCR_MSG_READ_VERSION:
        le32(data, OCR_BOOT_VERSION);
        if (m->u.cmd.resp == 1)
            ack(b, m->id, OCR_ERR_OK, data, 8, now);
        break;
    case OCR_MSG_READ_BOARD_NAME:
        memcpy(data, b->name, sizeof data);
        if (m->u.cmd.resp == 1)
            ack(b, m->id, OCR_ERR_OK, data, (uint8_t)strnlen(b->name, sizeof b->name), now);
        break;
    case OCR_MSG_READ_TAG:
        if (m->u.tag.resp == 1)
            ack(b, m->id, OCR_ERR_OK, NULL, 0, now);
        break;
    case OCR_MSG_WRITE_BEGIN:
        b->block_received = b->block_total = 0;
        b->block_count = b->block_count_total = 0;
        if (m->u.cmd.resp == 1)
            ack(b, m->id, OCR_ERR_OK, NULL, 0, now);
        break;
    case OCR_MSG_WRITE_PACKET: {
        uint32_t len = m->u.wpkt.length;
        if (b->block_received + len <= OCR_BLOCK_MAX) {
            uint32_t copy = len < OCR_PACKET_DATA ? len : OCR_PACKET_DATA;
            memcpy(b->block + b->block_received, m->u.wpkt.data, copy);
        }
        b->block_count++;
        b->block_received += len;
        b->block_count_total++;
        b->block_total += len;
        if (m->u.wpkt.resp == 1)
            ack(b, m->id, OCR_ERR_OK, NULL, 0, now);
        break;
    }
    case OCR_MSG_WRITE_END:
        data[0] = (uint8_t)b->block_count_total;
        data[1] = (uint8_t)(b->block_count_total >> 8);
        le32(data + 2, b->block_total);
        if (m->u.cmd.resp == 1)
            ack(b, m->id, OCR_ERR_OK, data, 6, now);
        break;
    case OCR_MSG_WRITE_BLOCK: {
        b->counters.write_blocks++;
        uint16_t err = write_block(b, m->u.block.addr, m->u.block.length);
        b->block_count = 0;
        b->block_received = 0;
        if (b->faults.vanish_after && b->counters.write_blocks >= b->faults.vanish_after) {
            b->state = OCR_BOOT_GONE;
            b->out_len = b->in_len = 0;
            return;
        }
        if (m->u.block.resp == 1)
            ack(b, m->id, err, NULL, 0, now);
        break;
    }
    case OCR_MSG_ERASE: {
        b->counters.erases++;
        uint16_t err = OCR_ERR_OK;
        uint64_t due = now;
        if (m->u.erase.length > OCR_APP_SIZE) {
            err = OCR_ERR_FLASH_SIZE;
        } else {
            uint32_t sectors = (m->u.erase.length + OCR_SECTOR_SIZE - 1u) / OCR_SECTOR_SIZE;
            memset(b->flash, 0xFF, (size_t)sectors * OCR_SECTOR_SIZE);
            due = now + (uint64_t)b->faults.erase_ms * 1000u;
            b->busy_until = due;
        }
        b->block_count = 0;
        b->block_received = 0;
        if (m->u.erase.resp == 1)
            ack(b, m->id, err, NULL, 0, due);
        break;
    }
    case OCR_MSG_VERIFY: {
        b->counters.verifies++;
        /* The board would read on past its flash (and fault); here the sum stops at the
         * region's end. */
        uint32_t n = m->u.verify.length < OCR_APP_SIZE ? m->u.verify.length : OCR_APP_SIZE;
        uint32_t c = 0;
        for (uint32_t i = 0; i < n; i++) {
            uint8_t v = ocr_boot_read(b, i);
            c = (c ^ v) + v;
        }
        le32(data, c);
        if (m->u.verify.resp == 1)
            ack(b, m->id, c == m->u.verify.crc ? OCR_ERR_OK : OCR_ERR_FLASH_CRC, data, 4, now);
        break;
    }
    case OCR_MSG_READ_BLOCK:
        if (m->u.block.resp == 1) {
            ocr_msg r;
            memset(&r, 0, sizeof r);
            r.id = OCR_MSG_READ_PACKET;
            r.u.rpkt.addr = m->u.block.addr;
            r.u.rpkt.length = (uint8_t)m->u.block.length;
            uint32_t n = m->u.block.length < OCR_PACKET_DATA ? m->u.block.length : OCR_PACKET_DATA;
            for (uint32_t i = 0; i < n; i++)
                r.u.rpkt.data[i] = ocr_boot_read(b, m->u.block.addr + i);
            send(b, &r, now);
        }
        break;
    case OCR_MSG_JUMP:
        if (image_present(b)) {
            b->counters.jumps++;
            b->state = OCR_BOOT_APP;
            b->in_len = 0;
            return;
        }
        if (m->u.cmd.resp == 1)
            ack(b, m->id, OCR_ERR_OK, NULL, 0, now);
        break;
    case OCR_MSG_ACK:
    case OCR_MSG_READ_PACKET:
        /* Board-to-host messages: the bootloader has no handler for them. */
        ack(b, m->id, OCR_ERR_INVALID_CMD, NULL, 0, now);
        break;
    }
}

/* Feed bytes to the decoder and act on each frame, until an erase makes the board busy; the
 * bytes not yet fed are returned as the count consumed. */
static size_t process(ocr_boot *b, const uint8_t *p, size_t n, uint64_t now)
{
    size_t done = 0;
    while (b->state == OCR_BOOT_LOADER) {
        if (b->busy_until > now)
            break;
        ocr_event ev;
        size_t used = ocr_decoder_feed(&b->dec, p + done, n - done, &ev);
        done += used;
        if (ev.kind == OCR_EV_NONE)
            break;
        if (ev.kind == OCR_EV_REJECT)
            b->counters.rejects++;
        else
            handle(b, &ev.frame, now);
    }
    return b->state == OCR_BOOT_LOADER ? done : n;
}

static void app_reply(ocr_boot *b, uint64_t now)
{
    static const char line[] = "ERR ? unknown command (ping set get status start stop quit)\n";
    queue(b, (const uint8_t *)line, sizeof line - 1, now);
}

void ocr_boot_rx(ocr_boot *b, const uint8_t *p, size_t n, uint64_t now_us)
{
    if (b->state == OCR_BOOT_GONE || n == 0)
        return;
    if (b->state == OCR_BOOT_APP) {
        if (b->faults.app)
            app_reply(b, now_us);
        return;
    }
    if (b->in_len == 0) {
        size_t used = process(b, p, n, now_us);
        p += used;
        n -= used;
    }
    if (n && b->state == OCR_BOOT_LOADER) {
        size_t room = sizeof b->in - b->in_len;
        size_t keep = n < room ? n : room;
        memcpy(b->in + b->in_len, p, keep);
        b->in_len += keep;
    }
}

size_t ocr_boot_tx(ocr_boot *b, uint64_t now_us, uint8_t *out, size_t cap)
{
    if (b->state == OCR_BOOT_GONE)
        return 0;
    if (b->in_len && b->busy_until <= now_us) {
        size_t used = process(b, b->in, b->in_len, now_us);
        /* processing may have dropped the input (the board vanished mid-write): keep only
         * what is left of it */
        if (used >= b->in_len) {
            b->in_len = 0;
        } else {
            memmove(b->in, b->in + used, b->in_len - used);
            b->in_len -= used;
        }
    }
    if (!b->out_len || now_us < b->out_due)
        return 0;
    size_t n = b->out_len < cap ? b->out_len : cap;
    memcpy(out, b->out, n);
    memmove(b->out, b->out + n, b->out_len - n);
    b->out_len -= n;
    return n;
}

uint64_t ocr_boot_next_us(const ocr_boot *b)
{
    if (b->state == OCR_BOOT_GONE)
        return UINT64_MAX;
    uint64_t next = UINT64_MAX;
    if (b->out_len)
        next = b->out_due;
    if (b->in_len && b->busy_until < next)
        next = b->busy_until;
    return next;
}
