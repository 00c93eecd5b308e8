/* flash_ocr.c: the OpenCR bootloader upload sequence (see flash_ocr.h). */
#include "flash_ocr.h"

#include "ocr.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

const char *flash_stage_name(flash_stage s)
{
    switch (s) {
    case FLASH_STAGE_CONNECT:
        return "connect";
    case FLASH_STAGE_ERASE:
        return "erase";
    case FLASH_STAGE_WRITE:
        return "write";
    case FLASH_STAGE_VERIFY:
        return "verify";
    case FLASH_STAGE_JUMP:
        return "jump";
    case FLASH_STAGE_DONE:
        return "done";
    }
    return "?";
}

typedef struct {
    const bus_transport *t;
    const char *port;
    const flash_ocr_opts *o;
    flash_ocr_report *rep;
    ocr_decoder dec;
    uint8_t seq;
    bool saw_bytes; /* anything came back at all */
    bool saw_frame; /* a good frame came back */
    int vectors;    /* the vector table (offset 0): 0 blank, 1 maybe written, 2 written */
    bool readback;  /* READ_BLOCK works (until the board says otherwise) */
    bool rest_read; /* img[8 KiB ..) was read back before chunk 0 was written */
    int io_error;   /* the transport's -errno when it failed */
    flash_stage stage;
    size_t done, total;
    char *err;
    size_t errcap;
} ctx;

static void progress(ctx *c, flash_stage s)
{
    c->stage = s;
    if (c->o && c->o->progress)
        c->o->progress(c->o->progress_ctx, s, c->done, c->total);
}

static int send_msg(ctx *c, const ocr_msg *m)
{
    uint8_t f[OCR_FRAME_MAX];
    size_t n;
    if (ocr_build(m, c->seq++, f, sizeof f, &n) != OCR_OK)
        return -EINVAL;
    int r = c->t->write(c->t->ctx, f, n);
    if (r < 0)
        c->io_error = r;
    return r;
}

/* Wait up to timeout_ms for a frame answering request `id`: an ACK with msg_id = id, or for
 * READ_BLOCK a READ_PACKET. 1 got it (in *reply), 0 timeout or a damaged frame came instead,
 * <0 the transport failed. */
static int await_reply(ctx *c, uint8_t id, uint32_t timeout_ms, ocr_msg *reply)
{
    uint64_t deadline = c->t->now_us(c->t->ctx) + (uint64_t)timeout_ms * 1000u;
    uint8_t buf[512];
    bool damaged = false;
    for (;;) {
        size_t got = 0;
        int r = c->t->read(c->t->ctx, buf, sizeof buf, &got, deadline);
        if (r < 0) {
            c->io_error = r;
            return r;
        }
        if (got)
            c->saw_bytes = true;
        if (got == 0)
            ocr_decoder_timeout(&c->dec);
        const uint8_t *p = buf;
        size_t left = got;
        for (;;) {
            ocr_event ev;
            size_t used = ocr_decoder_feed(&c->dec, p, left, &ev);
            p += used;
            left -= used;
            if (ev.kind == OCR_EV_NONE)
                break;
            if (ev.kind == OCR_EV_REJECT && ev.reason != OCR_REJECT_TRUNCATED) {
                /* A damaged frame: most likely the reply. Ask again now rather than at the
                 * timeout (every request here may be repeated). */
                damaged = true;
                continue;
            }
            if (ev.kind != OCR_EV_FRAME || !ev.frame.known)
                continue;
            c->saw_frame = true;
            const ocr_msg *m = &ev.frame.msg;
            bool match = (m->id == OCR_MSG_ACK && m->u.ack.msg_id == id) ||
                         (id == OCR_MSG_READ_BLOCK && m->id == OCR_MSG_READ_PACKET);
            if (match) {
                *reply = *m;
                return 1;
            }
        }
        if (damaged)
            return 0;
        if (got == 0 && c->t->now_us(c->t->ctx) >= deadline)
            return 0;
    }
}

/* Send m (resp = 1) and wait for its reply, up to FLASH_OCR_TRIES times. FLASH_OK with the
 * reply, FLASH_E_VANISHED, or FLASH_E_STOPPED after the last try. */
static flash_result request(ctx *c, const ocr_msg *m, uint32_t timeout_ms, ocr_msg *reply)
{
    for (unsigned tries = 0; tries < FLASH_OCR_TRIES; tries++) {
        if (tries)
            c->rep->retries++;
        int r = c->t->flush_input(c->t->ctx);
        if (r < 0) {
            c->io_error = r;
            return FLASH_E_VANISHED;
        }
        ocr_decoder_reset(&c->dec);
        if (send_msg(c, m) < 0)
            return FLASH_E_VANISHED;
        r = await_reply(c, m->id, timeout_ms, reply);
        if (r < 0)
            return FLASH_E_VANISHED;
        if (r > 0)
            return FLASH_OK;
    }
    return FLASH_E_STOPPED;
}

static void cmd_msg(ocr_msg *m, uint8_t id, uint8_t resp)
{
    memset(m, 0, sizeof *m);
    m->id = id;
    m->u.cmd.resp = resp;
}

static uint32_t le32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* The message for a failure of the transport or of the board to answer, in the current stage. */
static flash_result fail_io(ctx *c, flash_result r, const char *what)
{
    const char *state =
        c->vectors == 2
            ? "The image was written completely but not checked: run cilium flash again."
        : c->vectors == 1
            ? "The vector table (written last) may be in flash with the image unchecked: if "
              "the board starts a broken image after a reset, hold SW2 while pressing RESET; "
              "then run cilium flash again."
            : "The first word of the application region is written last and is still blank, "
              "so the board stays in the bootloader after a reset: reconnect it (or press "
              "RESET) and run cilium flash again; it erases and rewrites the region.";
    if (c->stage == FLASH_STAGE_CONNECT)
        state = "";
    if (r == FLASH_E_VANISHED)
        snprintf(c->err, c->errcap, "%s: the board vanished during %s (%s). %s", c->port, what,
                 strerror(-c->io_error), state);
    else
        snprintf(c->err, c->errcap,
                 "%s: the board stopped answering during %s (no reply in %u "
                 "tries). %s",
                 c->port, what, FLASH_OCR_TRIES, state);
    return r;
}

static flash_result board_error(ctx *c, const char *what, uint16_t code)
{
    snprintf(c->err, c->errcap, "%s: the bootloader reported error 0x%04X (%s) for %s", c->port,
             code, ocr_err_str(code), what);
    return FLASH_E_BOARD;
}

static flash_result connect(ctx *c)
{
    ocr_msg m, r;
    cmd_msg(&m, OCR_MSG_READ_BOARD_NAME, 1);
    flash_result res = request(c, &m, FLASH_OCR_TIMEOUT_MS, &r);
    if (res == FLASH_E_VANISHED)
        return fail_io(c, res, "the first request");
    if (res != FLASH_OK) {
        if (c->saw_bytes && !c->saw_frame) {
            snprintf(c->err, c->errcap,
                     "%s: the board answers, but not in the bootloader's protocol: the "
                     "application is running, not the bootloader. Hold SW2 and press RESET "
                     "(the bootloader then stays, its LED blinking fast), then run cilium "
                     "flash again",
                     c->port);
            return FLASH_E_APP_RUNNING;
        }
        snprintf(c->err, c->errcap,
                 "%s: no answer from a bootloader (%u tries of %u ms). Is this the OpenCR's "
                 "USB port, and is the board in its bootloader? Hold SW2 and press RESET, then "
                 "run cilium flash again (cilium ports lists the serial ports)",
                 c->port, FLASH_OCR_TRIES, FLASH_OCR_TIMEOUT_MS);
        return FLASH_E_NO_ANSWER;
    }
    size_t n = r.u.ack.length < 16 ? r.u.ack.length : 16;
    memcpy(c->rep->board, r.u.ack.data, n);
    c->rep->board[n] = 0;
    if (strncmp(c->rep->board, "OpenCR", 6) != 0) {
        snprintf(c->err, c->errcap,
                 "%s: the bootloader says it is a \"%s\", not an OpenCR: refusing to flash an "
                 "OpenCR image into it",
                 c->port, c->rep->board);
        return FLASH_E_WRONG_BOARD;
    }
    cmd_msg(&m, OCR_MSG_READ_VERSION, 1);
    res = request(c, &m, FLASH_OCR_TIMEOUT_MS, &r);
    if (res != FLASH_OK)
        return fail_io(c, res, "READ_VERSION");
    c->rep->version = le32(r.u.ack.data);
    return FLASH_OK;
}

/* One attempt at img[off .. off + len) (len <= 16 KiB, a multiple of 16) at region offset
 * off: WRITE_BEGIN, the packets, WRITE_END (its counts must match), WRITE_BLOCK. FLASH_OK,
 * FLASH_E_STOPPED (retry), or a final failure with its message. */
static flash_result write_piece(ctx *c, const uint8_t *img, uint32_t off, uint32_t len)
{
    char what[96];
    snprintf(what, sizeof what, "the write at 0x%08X", (unsigned)(OCR_APP_ADDR + off));
    ocr_msg m, r;
    cmd_msg(&m, OCR_MSG_WRITE_BEGIN, 1);
    flash_result res = request(c, &m, FLASH_OCR_TIMEOUT_MS, &r);
    if (res != FLASH_OK)
        return res == FLASH_E_VANISHED ? fail_io(c, res, what) : res;
    uint16_t packets = 0;
    for (uint32_t at = 0; at < len; at += OCR_PACKET_DATA) {
        uint32_t n = len - at < OCR_PACKET_DATA ? len - at : OCR_PACKET_DATA;
        memset(&m, 0, sizeof m);
        m.id = OCR_MSG_WRITE_PACKET;
        m.u.wpkt.addr = (uint16_t)at;
        m.u.wpkt.resp = 0;
        m.u.wpkt.length = (uint8_t)n;
        memcpy(m.u.wpkt.data, img + off + at, n);
        if (send_msg(c, &m) < 0)
            return fail_io(c, FLASH_E_VANISHED, what);
        packets++;
    }
    cmd_msg(&m, OCR_MSG_WRITE_END, 1);
    res = request(c, &m, FLASH_OCR_TIMEOUT_MS, &r);
    if (res != FLASH_OK)
        return res == FLASH_E_VANISHED ? fail_io(c, res, what) : res;
    uint16_t got_packets = (uint16_t)(r.u.ack.data[0] | r.u.ack.data[1] << 8);
    uint32_t got_bytes = le32(r.u.ack.data + 2);
    if (got_packets != packets || got_bytes != len)
        return FLASH_E_STOPPED; /* a packet was lost: nothing is programmed yet */
    memset(&m, 0, sizeof m);
    m.id = OCR_MSG_WRITE_BLOCK;
    m.u.block.addr = off;
    m.u.block.length = (uint16_t)len;
    m.u.block.resp = 1;
    if (off == 0 && c->vectors == 0)
        c->vectors = 1;
    /* Sent again when its ACK is lost: programming the same bytes again changes nothing (a
     * cell only clears bits, and these are the bits already cleared). */
    res = request(c, &m, FLASH_OCR_TIMEOUT_MS, &r);
    if (res != FLASH_OK)
        return res == FLASH_E_VANISHED ? fail_io(c, res, what) : res;
    if (r.u.ack.err_code != OCR_ERR_OK)
        return board_error(c, what, r.u.ack.err_code);
    return FLASH_OK;
}

/* img[off .. off + len) with retries: the whole piece twice, then in four parts (each the same
 * way, the part holding `off` last, so the vector table still goes in last) down to one packet:
 * a lossy link that breaks every 64-packet block still gets small ones through. */
static flash_result write_range(ctx *c, const uint8_t *img, uint32_t off, uint32_t len)
{
    flash_result res = FLASH_E_STOPPED;
    for (unsigned attempt = 0; attempt < 2; attempt++) {
        if (attempt)
            c->rep->chunk_retries++;
        res = write_piece(c, img, off, len);
        if (res != FLASH_E_STOPPED)
            return res;
    }
    if (len <= OCR_PACKET_DATA) {
        char what[96];
        snprintf(what, sizeof what, "the write at 0x%08X", (unsigned)(OCR_APP_ADDR + off));
        return fail_io(c, res, what);
    }
    uint32_t part = (len / 4u + 15u) / 16u * 16u;
    if (part < OCR_PACKET_DATA)
        part = OCR_PACKET_DATA;
    uint32_t parts = (len + part - 1u) / part;
    for (uint32_t k = parts; k-- > 0;) {
        uint32_t at = k * part;
        uint32_t n = len - at < part ? len - at : part;
        c->rep->chunk_retries++;
        res = write_range(c, img, off + at, n);
        if (res != FLASH_OK)
            return res;
    }
    return FLASH_OK;
}

/* Read img[off .. off + len) back with READ_BLOCK, 128 bytes at a time: 1 all equal, 0 a
 * difference (its offset in *bad), -1 the bootloader has no READ_BLOCK (answered 0x0001), or a
 * failure (< -1, the message set). */
static int read_back(ctx *c, const uint8_t *img, uint32_t off, uint32_t len, uint32_t *bad,
                     uint8_t *val)
{
    for (uint32_t at = off; at < off + len; at += OCR_PACKET_DATA) {
        uint32_t n = off + len - at < OCR_PACKET_DATA ? off + len - at : OCR_PACKET_DATA;
        ocr_msg m, r;
        memset(&m, 0, sizeof m);
        m.id = OCR_MSG_READ_BLOCK;
        m.u.block.addr = at;
        m.u.block.length = (uint16_t)n;
        m.u.block.resp = 1;
        flash_result res = request(c, &m, FLASH_OCR_TIMEOUT_MS, &r);
        if (res != FLASH_OK) {
            fail_io(c, res, "the read-back");
            return -2;
        }
        if (r.id == OCR_MSG_ACK)
            return -1;
        if (r.u.rpkt.addr != at || r.u.rpkt.length != n) {
            snprintf(c->err, c->errcap,
                     "%s: READ_BLOCK at 0x%08X answered for 0x%08X, %u bytes: a bootloader "
                     "this tool does not know",
                     c->port, (unsigned)(OCR_APP_ADDR + at),
                     (unsigned)(OCR_APP_ADDR + r.u.rpkt.addr), (unsigned)r.u.rpkt.length);
            return -3;
        }
        for (uint32_t i = 0; i < n; i++)
            if (r.u.rpkt.data[i] != img[at + i]) {
                *bad = at + i;
                *val = r.u.rpkt.data[i];
                return 0;
            }
    }
    return 1;
}

/* VERIFY(size, want): FLASH_OK, FLASH_E_VERIFY (the board's sum in *got), or a failure. */
static flash_result verify(ctx *c, uint32_t size, uint32_t want, uint32_t *got)
{
    ocr_msg m, r;
    memset(&m, 0, sizeof m);
    m.id = OCR_MSG_VERIFY;
    m.u.verify.length = size;
    m.u.verify.crc = want;
    m.u.verify.resp = 1;
    /* The board sums up to 768 KiB byte by byte: allow for it. */
    flash_result res = request(c, &m, FLASH_OCR_TIMEOUT_MS + size / 1024u, &r);
    if (res != FLASH_OK)
        return fail_io(c, res, "VERIFY");
    *got = le32(r.u.ack.data);
    if (r.u.ack.err_code == OCR_ERR_FLASH_CRC || *got != want)
        return FLASH_E_VERIFY;
    if (r.u.ack.err_code != OCR_ERR_OK)
        return board_error(c, "VERIFY", r.u.ack.err_code);
    return FLASH_OK;
}

static flash_result erase(ctx *c, uint32_t size)
{
    ocr_msg m, r;
    memset(&m, 0, sizeof m);
    m.id = OCR_MSG_ERASE;
    m.u.erase.length = size;
    m.u.erase.resp = 1;
    uint32_t sectors = (size + OCR_SECTOR_SIZE - 1u) / OCR_SECTOR_SIZE;
    flash_result res = request(c, &m, FLASH_OCR_TIMEOUT_MS + sectors * FLASH_OCR_ERASE_MS, &r);
    if (res != FLASH_OK)
        return fail_io(c, res, "ERASE");
    if (r.u.ack.err_code != OCR_ERR_OK)
        return board_error(c, "ERASE", r.u.ack.err_code);
    return FLASH_OK;
}

/* The board's checksum over the whole image size, with img[0 .. from) still erased, then a
 * read-back of img[from .. size) (of chunk 0 alone when from is 0 and the rest was read back
 * before). A mismatch is FLASH_E_VERIFY with its message; after the vector table is in, the
 * first sector is erased again so that the board stays in the bootloader. */
static flash_result check(ctx *c, const uint8_t *img, uint32_t size, uint32_t from)
{
    progress(c, FLASH_STAGE_VERIFY);
    uint32_t want = 0, got = 0;
    static const uint8_t ff = 0xFF;
    for (uint32_t i = 0; i < from; i++)
        want = ocr_sum(want, &ff, 1);
    want = ocr_sum(want, img + from, size - from);
    flash_result res = verify(c, size, want, &got);
    if (res != FLASH_OK && res != FLASH_E_VERIFY)
        return res;
    char why[160] = "";
    if (res == FLASH_E_VERIFY) {
        snprintf(why, sizeof why, "the board's checksum is 0x%08X, the image's 0x%08X",
                 (unsigned)got, (unsigned)want);
    } else if (c->readback) {
        uint32_t lo = from, hi = size;
        if (from == 0 && size > FLASH_OCR_CHUNK && c->rest_read)
            hi = FLASH_OCR_CHUNK;
        uint32_t bad = 0;
        uint8_t val = 0;
        int r = read_back(c, img, lo, hi - lo, &bad, &val);
        if (r < -1)
            return FLASH_E_STOPPED;
        if (r == -1) {
            c->readback = false; /* no READ_BLOCK here: the checksum alone */
        } else if (r == 0) {
            snprintf(why, sizeof why,
                     "the byte read back at 0x%08X is 0x%02X, the image has 0x%02X (the board's "
                     "checksum 0x%08X matched: it misses such errors)",
                     (unsigned)(OCR_APP_ADDR + bad), (unsigned)val, (unsigned)img[bad],
                     (unsigned)got);
            res = FLASH_E_VERIFY;
        } else {
            c->rep->read_back += hi - lo;
            if (from)
                c->rest_read = true;
        }
    }
    if (res != FLASH_E_VERIFY)
        return FLASH_OK;
    if (c->vectors == 0) {
        snprintf(c->err, c->errcap,
                 "%s: verify failed before the vector table was written: %s. The first word is "
                 "still blank, so the board stays in the bootloader; run cilium flash again (a "
                 "second failure points at the flash itself)",
                 c->port, why);
        return res;
    }
    /* Make the region unstartable again: erase the first sector (first word blank). */
    flash_result e = erase(c, 1);
    snprintf(c->err, c->errcap,
             "%s: verify failed: %s. %s Run cilium flash again (a second failure points at the "
             "flash itself)",
             c->port, why,
             e == FLASH_OK ? "The first sector was erased again, so the board stays in the "
                             "bootloader."
                           : "Erasing the first sector again failed too: the board may start "
                             "the damaged image at its next reset; hold SW2 while pressing "
                             "RESET to keep it in the bootloader.");
    return FLASH_E_VERIFY;
}

flash_result flash_ocr_run(const bus_transport *t, const char *port, const uint8_t *img,
                           size_t size, const flash_ocr_opts *o, flash_ocr_report *rep, char *err,
                           size_t errcap)
{
    ctx c;
    memset(&c, 0, sizeof c);
    memset(rep, 0, sizeof *rep);
    c.t = t;
    c.port = port;
    c.o = o;
    c.rep = rep;
    c.err = err;
    c.errcap = errcap;
    c.total = size;
    c.readback = true;
    err[0] = 0;
    ocr_decoder_init(&c.dec);
    if (size == 0 || size % 16u || size > OCR_APP_SIZE) {
        snprintf(err, errcap, "image size %zu: not a multiple of 16 in 16..%u", size, OCR_APP_SIZE);
        return FLASH_E_ARG;
    }
    rep->sum = ocr_sum(0, img, size);
    uint32_t chunks = (uint32_t)((size + FLASH_OCR_CHUNK - 1u) / FLASH_OCR_CHUNK);
    rep->chunks = chunks;

    progress(&c, FLASH_STAGE_CONNECT);
    flash_result res = connect(&c);
    if (res != FLASH_OK || (o && o->dry_run))
        return res;

    progress(&c, FLASH_STAGE_ERASE);
    res = erase(&c, (uint32_t)size);
    if (res != FLASH_OK)
        return res;

    progress(&c, FLASH_STAGE_WRITE);
    /* Every chunk but the first, then the first: the vector table goes in last. */
    for (uint32_t k = 1; k <= chunks; k++) {
        uint32_t idx = k % chunks;
        if (idx == 0 && chunks > 1) {
            /* The rest is in: check it before the image becomes startable. */
            res = check(&c, img, (uint32_t)size, FLASH_OCR_CHUNK);
            if (res != FLASH_OK)
                return res;
            progress(&c, FLASH_STAGE_WRITE);
        }
        uint32_t off = idx * FLASH_OCR_CHUNK;
        uint32_t len = (uint32_t)(size - off < FLASH_OCR_CHUNK ? size - off : FLASH_OCR_CHUNK);
        res = write_range(&c, img, off, len);
        if (res != FLASH_OK)
            return res;
        if (idx == 0)
            c.vectors = 2;
        c.done += len;
        progress(&c, FLASH_STAGE_WRITE);
    }
    res = check(&c, img, (uint32_t)size, 0);
    if (res != FLASH_OK)
        return res;

    if (!(o && o->no_jump)) {
        progress(&c, FLASH_STAGE_JUMP);
        ocr_msg m;
        cmd_msg(&m, OCR_MSG_JUMP, 0);
        if (send_msg(&c, &m) < 0)
            return fail_io(&c, FLASH_E_VANISHED, "JUMP_TO_FW");
    }
    progress(&c, FLASH_STAGE_DONE);
    return FLASH_OK;
}
