/* test_ocr_boot: the virtual OpenCR bootloader (sim/ocr_boot.h), one quirk at a time, checked
 * against the behaviour its header states (the bootloader's sources): ACK only for resp = 1,
 * WRITE_PACKET's addr ignored, the 16 KiB buffer, WRITE_BLOCK's word count (tail dropped /
 * one word more), ERASE's size limit and sector count, the VERIFY accumulator against a
 * direct sum, READ_BLOCK's reply, JUMP's silence, unknown ids, the reset's jump condition,
 * and the faults. */
#include "ocr_boot.h"
#include "test.h"

#include <string.h>

static ocr_boot board;
static uint64_t now_us;

/* Send m; collect the replies in rep[] (up to 4), letting virtual time run 10 s. */
static size_t exchange(ocr_boot *b, const ocr_msg *m, ocr_msg *rep, size_t cap)
{
    uint8_t f[OCR_FRAME_MAX];
    size_t n;
    ocr_build(m, 0, f, sizeof f, &n);
    ocr_boot_rx(b, f, n, now_us);
    static ocr_decoder d;
    ocr_decoder_init(&d);
    size_t got = 0;
    for (int step = 0; step < 1000; step++) {
        uint8_t out[OCR_BOOT_OUT_CAP];
        size_t k = ocr_boot_tx(b, now_us, out, sizeof out);
        const uint8_t *p = out;
        while (k || ocr_decoder_busy(&d)) {
            ocr_event ev;
            size_t used = ocr_decoder_feed(&d, p, k, &ev);
            p += used;
            k -= used;
            if (ev.kind == OCR_EV_NONE)
                break;
            if (ev.kind == OCR_EV_FRAME && got < cap)
                rep[got++] = ev.frame.msg;
        }
        uint64_t next = ocr_boot_next_us(b);
        if (next == UINT64_MAX)
            break;
        now_us = next > now_us ? next : now_us + 10;
    }
    return got;
}

static ocr_msg cmd(uint8_t id, uint8_t resp)
{
    ocr_msg m;
    memset(&m, 0, sizeof m);
    m.id = id;
    m.u.cmd.resp = resp;
    return m;
}

static void packet(ocr_boot *b, uint16_t addr, const uint8_t *data, uint8_t len)
{
    ocr_msg m, r[4];
    memset(&m, 0, sizeof m);
    m.id = OCR_MSG_WRITE_PACKET;
    m.u.wpkt.addr = addr;
    m.u.wpkt.length = len;
    memcpy(m.u.wpkt.data, data, len);
    CHECK_EQ(exchange(b, &m, r, 4), 0);
}

static uint16_t block(ocr_boot *b, uint32_t addr, uint16_t len)
{
    ocr_msg m, r[4];
    memset(&m, 0, sizeof m);
    m.id = OCR_MSG_WRITE_BLOCK;
    m.u.block.addr = addr;
    m.u.block.length = len;
    m.u.block.resp = 1;
    size_t n = exchange(b, &m, r, 4);
    CHECK_EQ(n, 1);
    return n ? r[0].u.ack.err_code : 0xFFFF;
}

static void test_identity(void)
{
    ocr_boot_init(&board, NULL);
    ocr_msg m = cmd(OCR_MSG_READ_BOARD_NAME, 1), r[4];
    CHECK_EQ(exchange(&board, &m, r, 4), 1);
    CHECK_EQ(r[0].id, OCR_MSG_ACK);
    CHECK_EQ(r[0].u.ack.msg_id, OCR_MSG_READ_BOARD_NAME);
    CHECK_EQ(r[0].u.ack.length, 11);
    CHECK(memcmp(r[0].u.ack.data, "OpenCR R1.0", 12) == 0);
    /* resp = 0 (or 2): no ACK at all. */
    m = cmd(OCR_MSG_READ_BOARD_NAME, 0);
    CHECK_EQ(exchange(&board, &m, r, 4), 0);
    m = cmd(OCR_MSG_READ_VERSION, 2);
    CHECK_EQ(exchange(&board, &m, r, 4), 0);
    m = cmd(OCR_MSG_READ_VERSION, 1);
    CHECK_EQ(exchange(&board, &m, r, 4), 1);
    CHECK_EQ(r[0].u.ack.length, 8);
    static const uint8_t ver[8] = { 0x00, 0x08, 0x02, 0x17, 0, 0, 0, 0 };
    CHECK(memcmp(r[0].u.ack.data, ver, 8) == 0);
    m.id = OCR_MSG_READ_TAG;
    m.u.tag.resp = 1;
    CHECK_EQ(exchange(&board, &m, r, 4), 1);
    CHECK_EQ(r[0].u.ack.length, 0);
    /* An unknown id: 0x0001 whatever resp says. */
    uint8_t f[OCR_FRAME_MAX], payload[4] = { 0 };
    size_t n;
    ocr_frame_build(0, 170, 0, payload, 4, f, sizeof f, &n);
    ocr_boot_rx(&board, f, n, now_us);
    uint8_t out[256];
    size_t k = ocr_boot_tx(&board, now_us, out, sizeof out);
    static ocr_decoder d;
    ocr_decoder_init(&d);
    ocr_event ev;
    ocr_decoder_feed(&d, out, k, &ev);
    CHECK_EQ(ev.kind, OCR_EV_FRAME);
    CHECK_EQ(ev.frame.msg.u.ack.err_code, OCR_ERR_INVALID_CMD);
    CHECK_EQ(ev.frame.msg.u.ack.msg_id, 170);
    CHECK_EQ(board.counters.unknown, 1);
}

static void test_write_quirks(void)
{
    ocr_boot_init(&board, NULL);
    ocr_msg m = cmd(OCR_MSG_WRITE_BEGIN, 1), r[4];
    CHECK_EQ(exchange(&board, &m, r, 4), 1);
    uint8_t data[128];
    for (int i = 0; i < 128; i++)
        data[i] = (uint8_t)i;
    /* addr is ignored: packets land in arrival order. */
    packet(&board, 5000, data, 4);
    packet(&board, 0, data + 4, 4);
    m = cmd(OCR_MSG_WRITE_END, 1);
    CHECK_EQ(exchange(&board, &m, r, 4), 1);
    CHECK_EQ(r[0].u.ack.length, 6);
    CHECK_EQ(r[0].u.ack.data[0] | r[0].u.ack.data[1] << 8, 2);
    CHECK_EQ(r[0].u.ack.data[2], 8);
    /* 8 bytes = 2 words, 2 % 4 != 0: one word more (buffer bytes 8..11, still zero). */
    CHECK_EQ(block(&board, 0, 8), OCR_ERR_OK);
    for (int i = 0; i < 8; i++)
        CHECK_EQ(board.flash[i], i);
    CHECK_EQ(board.flash[8], 0);
    CHECK_EQ(board.flash[11], 0);
    CHECK_EQ(board.flash[12], 0xFF);

    /* 16 * 4 + 2 bytes: 16 words, 16 % 4 == 0: the 2 tail bytes are dropped. */
    m = cmd(OCR_MSG_WRITE_BEGIN, 1);
    exchange(&board, &m, r, 4);
    packet(&board, 0, data, 66);
    CHECK_EQ(block(&board, 0x1000, 66), OCR_ERR_OK);
    CHECK_EQ(board.flash[0x1000 + 63], 63);
    CHECK_EQ(board.flash[0x1000 + 64], 0xFF);
    CHECK_EQ(board.flash[0x1000 + 65], 0xFF);
    /* A multiple of 16 bytes is written exactly. */
    m = cmd(OCR_MSG_WRITE_BEGIN, 1);
    exchange(&board, &m, r, 4);
    packet(&board, 0, data, 32);
    CHECK_EQ(block(&board, 0x2000, 32), OCR_ERR_OK);
    CHECK_EQ(board.flash[0x2000 + 31], 31);
    CHECK_EQ(board.flash[0x2000 + 32], 0xFF);
    /* Programming clears bits only: a second write gives the AND. */
    uint8_t v[16];
    memset(v, 0x0F, sizeof v);
    m = cmd(OCR_MSG_WRITE_BEGIN, 1);
    exchange(&board, &m, r, 4);
    packet(&board, 0, v, 16);
    block(&board, 0x2000, 16);
    CHECK_EQ(board.flash[0x2000 + 5], 5 & 0x0F);
    CHECK_EQ(board.flash[0x2000 + 0x1F], 0x1F);

    /* The 16 KiB buffer: the packet that would overflow it is counted but not stored. */
    m = cmd(OCR_MSG_WRITE_BEGIN, 1);
    exchange(&board, &m, r, 4);
    for (int i = 0; i < 128; i++)
        packet(&board, 0, data, 128);
    memset(v, 0xAA, sizeof v);
    packet(&board, 0, v, 16);
    m = cmd(OCR_MSG_WRITE_END, 1);
    exchange(&board, &m, r, 4);
    CHECK_EQ(r[0].u.ack.data[0] | r[0].u.ack.data[1] << 8, 129);
    uint32_t total = (uint32_t)r[0].u.ack.data[2] | (uint32_t)r[0].u.ack.data[3] << 8 |
                     (uint32_t)r[0].u.ack.data[4] << 16;
    CHECK_EQ(total, 16384 + 16);
    CHECK_EQ(board.block[16383], 127);
    /* No bounds check on the board; here a word past the region is a write error. */
    CHECK_EQ(block(&board, OCR_APP_SIZE - 8, 16), OCR_ERR_FLASH_WRITE);
}

static void test_erase_verify_read(void)
{
    ocr_boot_init(&board, NULL);
    memset(board.flash, 0x00, sizeof board.flash);
    ocr_msg m, r[4];
    memset(&m, 0, sizeof m);
    m.id = OCR_MSG_ERASE;
    m.u.erase.resp = 1;
    m.u.erase.length = OCR_APP_SIZE + 1;
    CHECK_EQ(exchange(&board, &m, r, 4), 1);
    CHECK_EQ(r[0].u.ack.err_code, OCR_ERR_FLASH_SIZE);
    CHECK_EQ(board.flash[0], 0x00);
    /* 256 KiB + 1: two sectors. */
    m.u.erase.length = OCR_SECTOR_SIZE + 1;
    CHECK_EQ(exchange(&board, &m, r, 4), 1);
    CHECK_EQ(r[0].u.ack.err_code, OCR_ERR_OK);
    CHECK_EQ(board.flash[0], 0xFF);
    CHECK_EQ(board.flash[2 * OCR_SECTOR_SIZE - 1], 0xFF);
    CHECK_EQ(board.flash[2 * OCR_SECTOR_SIZE], 0x00);
    /* VERIFY: the published example 00 01 02 FF -> 0x1FC, and a direct sum of a longer run. */
    board.flash[0] = 0x00;
    board.flash[1] = 0x01;
    board.flash[2] = 0x02;
    board.flash[3] = 0xFF;
    memset(&m, 0, sizeof m);
    m.id = OCR_MSG_VERIFY;
    m.u.verify.resp = 1;
    m.u.verify.length = 4;
    m.u.verify.crc = 0x1FC;
    CHECK_EQ(exchange(&board, &m, r, 4), 1);
    CHECK_EQ(r[0].u.ack.err_code, OCR_ERR_OK);
    CHECK_EQ(r[0].u.ack.length, 4);
    m.u.verify.crc = 0x1FD;
    exchange(&board, &m, r, 4);
    CHECK_EQ(r[0].u.ack.err_code, OCR_ERR_FLASH_CRC);
    CHECK_EQ(r[0].u.ack.data[0] | r[0].u.ack.data[1] << 8, 0x1FC);
    uint32_t c = 0;
    for (uint32_t i = 0; i < 3000; i++) {
        board.flash[i] = (uint8_t)(i * 37u + 1u);
        c = (c ^ board.flash[i]) + board.flash[i];
    }
    m.u.verify.length = 3000;
    m.u.verify.crc = c;
    exchange(&board, &m, r, 4);
    CHECK_EQ(r[0].u.ack.err_code, OCR_ERR_OK);
    /* READ_BLOCK: one READ_PACKET with the bytes. */
    memset(&m, 0, sizeof m);
    m.id = OCR_MSG_READ_BLOCK;
    m.u.block.addr = 100;
    m.u.block.length = 20;
    m.u.block.resp = 1;
    CHECK_EQ(exchange(&board, &m, r, 4), 1);
    CHECK_EQ(r[0].id, OCR_MSG_READ_PACKET);
    CHECK_EQ(r[0].u.rpkt.addr, 100);
    CHECK_EQ(r[0].u.rpkt.length, 20);
    CHECK(memcmp(r[0].u.rpkt.data, board.flash + 100, 20) == 0);
    m.u.block.resp = 0;
    CHECK_EQ(exchange(&board, &m, r, 4), 0);
}

static void test_jump_and_reset(void)
{
    ocr_boot_init(&board, NULL);
    /* Blank first word: no jump; an ACK when asked. */
    ocr_msg m = cmd(OCR_MSG_JUMP, 1), r[4];
    CHECK_EQ(exchange(&board, &m, r, 4), 1);
    CHECK_EQ(board.state, OCR_BOOT_LOADER);
    board.flash[0] = 0x00;
    CHECK_EQ(exchange(&board, &m, r, 4), 0); /* silence */
    CHECK_EQ(board.state, OCR_BOOT_APP);
    CHECK_EQ(board.counters.jumps, 1);
    /* The application ignores the protocol. */
    m = cmd(OCR_MSG_READ_BOARD_NAME, 1);
    CHECK_EQ(exchange(&board, &m, r, 4), 0);
    /* Resets: an image runs unless the IWDG reset it or SW2 is held. */
    ocr_boot_reset(&board, false, false);
    CHECK_EQ(board.state, OCR_BOOT_APP);
    ocr_boot_reset(&board, true, false);
    CHECK_EQ(board.state, OCR_BOOT_LOADER);
    ocr_boot_reset(&board, false, true);
    CHECK_EQ(board.state, OCR_BOOT_LOADER);
    memset(board.flash, 0xFF, 4);
    ocr_boot_reset(&board, false, false);
    CHECK_EQ(board.state, OCR_BOOT_LOADER);
}

static void test_faults(void)
{
    ocr_boot_faults f;
    char err[200];
    ocr_boot_faults_none(&f);
    CHECK_EQ(ocr_boot_fault_parse("drop=2", &f, err, sizeof err), 0);
    CHECK_EQ(ocr_boot_fault_parse("slow-erase=2000", &f, err, sizeof err), 0);
    CHECK_EQ(ocr_boot_fault_parse("nonsense", &f, err, sizeof err), -1);
    CHECK(strstr(err, "unknown fault") != NULL);
    CHECK_EQ(ocr_boot_fault_parse("verify=999999999", &f, err, sizeof err), -1);
    ocr_boot_init(&board, &f);
    now_us = 0;
    /* Every 2nd request is lost. */
    ocr_msg m = cmd(OCR_MSG_READ_VERSION, 1), r[4];
    CHECK_EQ(exchange(&board, &m, r, 4), 1);
    CHECK_EQ(exchange(&board, &m, r, 4), 0);
    CHECK_EQ(board.counters.dropped, 1);
    /* The slow erase: the ACK leaves 2 s later, and a request sent meanwhile waits. */
    memset(&m, 0, sizeof m);
    m.id = OCR_MSG_ERASE;
    m.u.erase.length = 1;
    m.u.erase.resp = 1;
    uint8_t fr[OCR_FRAME_MAX];
    size_t n;
    ocr_build(&m, 0, fr, sizeof fr, &n);
    uint64_t t0 = now_us;
    ocr_boot_rx(&board, fr, n, t0);
    uint8_t out[256];
    CHECK_EQ(ocr_boot_tx(&board, t0 + 1999000, out, sizeof out), 0);
    CHECK(ocr_boot_tx(&board, t0 + 2000000, out, sizeof out) > 0);
    /* Corrupted replies: every one of them here. */
    ocr_boot_faults_none(&f);
    f.corrupt_every = 1;
    ocr_boot_init(&board, &f);
    m = cmd(OCR_MSG_READ_VERSION, 1);
    CHECK_EQ(exchange(&board, &m, r, 4), 0);
    CHECK_EQ(board.counters.corrupted, 1);
    /* The worn cell: its bit 4 stays 1 when programmed to 0; its neighbours program. */
    ocr_boot_faults_none(&f);
    f.stuck_offset = 10;
    ocr_boot_init(&board, &f);
    m = cmd(OCR_MSG_WRITE_BEGIN, 1);
    exchange(&board, &m, r, 4);
    uint8_t zeros[16] = { 0 };
    packet(&board, 0, zeros, 16);
    CHECK_EQ(block(&board, 0, 16), OCR_ERR_OK);
    CHECK_EQ(ocr_boot_read(&board, 10), 0x10);
    CHECK_EQ(ocr_boot_read(&board, 9), 0x00);
    /* Vanish after the first WRITE_BLOCK, back after a reset with the flash kept. */
    ocr_boot_faults_none(&f);
    f.vanish_after = 1;
    ocr_boot_init(&board, &f);
    m = cmd(OCR_MSG_WRITE_BEGIN, 1);
    exchange(&board, &m, r, 4);
    uint8_t d[16] = { 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16 };
    packet(&board, 0, d, 16);
    memset(&m, 0, sizeof m);
    m.id = OCR_MSG_WRITE_BLOCK;
    m.u.block.addr = 64;
    m.u.block.length = 16;
    m.u.block.resp = 1;
    CHECK_EQ(exchange(&board, &m, r, 4), 0);
    CHECK_EQ(board.state, OCR_BOOT_GONE);
    ocr_boot_reset(&board, false, false);
    CHECK_EQ(board.state, OCR_BOOT_LOADER); /* the first word is blank */
    CHECK_EQ(board.flash[64], 1);
    /* The application fault: text, no frames. */
    ocr_boot_faults_none(&f);
    f.app = true;
    ocr_boot_init(&board, &f);
    m = cmd(OCR_MSG_READ_BOARD_NAME, 1);
    ocr_build(&m, 0, fr, sizeof fr, &n);
    ocr_boot_rx(&board, fr, n, 0);
    size_t k = ocr_boot_tx(&board, 0, out, sizeof out);
    CHECK(k > 0 && memcmp(out, "ERR", 3) == 0);
}

int main(void)
{
    test_identity();
    test_write_quirks();
    test_erase_verify_read();
    test_jump_and_reset();
    test_faults();
    return test_summary();
}
