/* Published bytes: the CRC-16/BUYPASS check value and every example packet of the ROBOTIS
 * e-manual's Protocol 2.0 page (emanual.robotis.com/docs/en/dxl/protocol2, cross-checked with
 * the table of docs/protocol.md section 1.5), in both directions: the builders reproduce them byte
 * for byte, and the decoder and the parsers read them back into the example's fields.
 *
 * Two of the manual's CRCs are wrong; the tests hold the correct ones:
 * - Fast Bulk Read instruction: the manual repeats the Fast Sync Read CRC 20 F2; the CRC of its
 *   bytes is 0x2DDA, sent DA 2D (docs/protocol.md section 2.3 writes "2D DA": the value's bytes
 *   high first, not wire order).
 * - Control Table Backup, restore (option 0x02): the manual shows 92 F5; the CRC is 0xF59E,
 *   sent 9E F5 (store, 16 F5, is right). Both recomputed with an independent bitwise CRC. */
#include "dxl.h"
#include "test.h"
#include "fixtures/emanual_packets.h"

#include <string.h>

/* buf[0..n) equals the expected bytes. */
static int same(const uint8_t *buf, size_t n, const uint8_t *want, size_t want_n)
{
    return n == want_n && (n == 0 || memcmp(buf, want, n) == 0);
}

#define CHECK_BYTES(buf, n, want) CHECK(same(buf, n, want, sizeof want))

/* The CRC check value, the table against the bitwise definition, the running form. */
static void test_crc(void)
{
    const uint8_t s[] = "123456789";
    CHECK_EQ(dxl_crc16(s, 9), 0xFEE8);
    for (size_t k = 0; k <= 9; k++)
        CHECK_EQ(dxl_crc16_update(dxl_crc16(s, k), s + k, 9 - k), 0xFEE8);
    /* Bitwise form of docs/protocol.md section 1.5 on every single byte and on a longer string. */
    int bad = 0;
    for (unsigned v = 0; v < 256; v++) {
        uint16_t c = (uint16_t)(v << 8);
        for (int i = 0; i < 8; i++)
            c = (uint16_t)(c & 0x8000u ? (unsigned)(c << 1) ^ 0x8005u : (unsigned)(c << 1));
        uint8_t byte = (uint8_t)v;
        bad += dxl_crc16(&byte, 1) != c;
    }
    CHECK_EQ(bad, 0);
    /* Every packet's CRC is that of its bytes before it. */
    const uint8_t *pk[] = { ping1, read_st1, swrite, fbread, restore1 };
    const size_t pn[] = { sizeof ping1, sizeof read_st1, sizeof swrite, sizeof fbread,
                          sizeof restore1 };
    for (size_t i = 0; i < 5; i++)
        CHECK_EQ(dxl_crc16(pk[i], pn[i] - 2), dxl_get_u16(pk[i] + pn[i] - 2));
}

/* Controller side: instruction builders. */
static void test_build_instructions(void)
{
    uint8_t b[64];
    size_t n = 0;
    CHECK_EQ(dxl_build_ping(b, sizeof b, 1, &n), DXL_OK);
    CHECK_BYTES(b, n, ping1);
    CHECK_EQ(dxl_build_ping(b, sizeof b, DXL_ID_BROADCAST, &n), DXL_OK);
    CHECK_BYTES(b, n, ping_bc);
    CHECK_EQ(dxl_build_read(b, sizeof b, 1, 132, 4, &n), DXL_OK);
    CHECK_BYTES(b, n, read1);
    uint8_t goal[4];
    dxl_put_u32(goal, 512);
    CHECK_EQ(dxl_build_write(b, sizeof b, 1, 116, goal, 4, &n), DXL_OK);
    CHECK_BYTES(b, n, write1);
    uint8_t vel[4];
    dxl_put_u32(vel, 200);
    CHECK_EQ(dxl_build_reg_write(b, sizeof b, 1, 104, vel, 4, &n), DXL_OK);
    CHECK_BYTES(b, n, regwrite1);
    CHECK_EQ(dxl_build_action(b, sizeof b, 1, &n), DXL_OK);
    CHECK_BYTES(b, n, action1);
    CHECK_EQ(dxl_build_factory_reset(b, sizeof b, 1, DXL_RESET_EXCEPT_ID, &n), DXL_OK);
    CHECK_BYTES(b, n, reset1);
    CHECK_EQ(dxl_build_reboot(b, sizeof b, 1, &n), DXL_OK);
    CHECK_BYTES(b, n, reboot1);
    CHECK_EQ(dxl_build_clear(b, sizeof b, 1, DXL_CLEAR_MULTI_TURN, &n), DXL_OK);
    CHECK_BYTES(b, n, clear1);
    CHECK_EQ(dxl_build_backup(b, sizeof b, 1, DXL_BACKUP_STORE, &n), DXL_OK);
    CHECK_BYTES(b, n, store1);
    CHECK_EQ(dxl_build_backup(b, sizeof b, 1, DXL_BACKUP_RESTORE, &n), DXL_OK);
    CHECK_BYTES(b, n, restore1);

    const uint8_t ids12[2] = { 1, 2 };
    CHECK_EQ(dxl_build_sync_read(b, sizeof b, 132, 4, ids12, 2, &n), DXL_OK);
    CHECK_BYTES(b, n, sread);
    uint8_t goals[8];
    dxl_put_u32(goals, 150);
    dxl_put_u32(goals + 4, 170);
    CHECK_EQ(dxl_build_sync_write(b, sizeof b, 116, 4, ids12, 2, goals, &n), DXL_OK);
    CHECK_BYTES(b, n, swrite);
    const uint8_t ids374[3] = { 3, 7, 4 };
    CHECK_EQ(dxl_build_fast_sync_read(b, sizeof b, 132, 4, ids374, 3, &n), DXL_OK);
    CHECK_BYTES(b, n, fsread);
    const dxl_bulk_read_item br[2] = { { 1, 144, 2 }, { 2, 146, 1 } };
    CHECK_EQ(dxl_build_bulk_read(b, sizeof b, br, 2, &n), DXL_OK);
    CHECK_BYTES(b, n, bread);
    const uint8_t v160[2] = { 0xA0, 0x00 }, t80[1] = { 0x50 };
    const dxl_bulk_write_item bw[2] = { { 1, 32, 2, v160 }, { 2, 31, 1, t80 } };
    CHECK_EQ(dxl_build_bulk_write(b, sizeof b, bw, 2, &n), DXL_OK);
    CHECK_BYTES(b, n, bwrite);
    const dxl_bulk_read_item fbr[3] = { { 3, 132, 4 }, { 7, 124, 2 }, { 4, 146, 1 } };
    CHECK_EQ(dxl_build_fast_bulk_read(b, sizeof b, fbr, 3, &n), DXL_OK);
    CHECK_BYTES(b, n, fbread);
}

/* Device side: status packets, and the fast replies whole and block by block. */
static void test_build_status(void)
{
    uint8_t b[64];
    size_t n = 0;
    uint8_t model[3] = { 0, 0, 0x26 };
    dxl_put_u16(model, 1030);
    CHECK_EQ(dxl_build_status(b, sizeof b, 1, 0, model, 3, &n), DXL_OK);
    CHECK_BYTES(b, n, ping_st1);
    CHECK_EQ(dxl_build_status(b, sizeof b, 2, 0, model, 3, &n), DXL_OK);
    CHECK_BYTES(b, n, ping_st2);
    uint8_t pos[4];
    dxl_put_u32(pos, 166);
    CHECK_EQ(dxl_build_status(b, sizeof b, 1, 0, pos, 4, &n), DXL_OK);
    CHECK_BYTES(b, n, read_st1);
    dxl_put_u32(pos, 2079);
    CHECK_EQ(dxl_build_status(b, sizeof b, 2, 0, pos, 4, &n), DXL_OK);
    CHECK_BYTES(b, n, sread_st2);
    CHECK_EQ(dxl_build_status(b, sizeof b, 1, 0, NULL, 0, &n), DXL_OK);
    CHECK_BYTES(b, n, ok_st1);
    uint8_t volt[2];
    dxl_put_u16(volt, 119);
    CHECK_EQ(dxl_build_status(b, sizeof b, 1, 0, volt, 2, &n), DXL_OK);
    CHECK_BYTES(b, n, bread_st1);
    const uint8_t temp[1] = { 36 };
    CHECK_EQ(dxl_build_status(b, sizeof b, 2, 0, temp, 1, &n), DXL_OK);
    CHECK_BYTES(b, n, bread_st2);

    /* Fast Sync Read reply, whole. */
    uint8_t p3[4], p7[4], p4[4];
    dxl_put_u32(p3, 166);
    dxl_put_u32(p7, 2079);
    dxl_put_u32(p4, 1023);
    const dxl_fast_block fs[3] = { { 3, 0, 4, p3 }, { 7, 0, 4, p7 }, { 4, 0, 4, p4 } };
    CHECK_EQ(dxl_build_fast_reply(b, sizeof b, fs, 3, &n), DXL_OK);
    CHECK_BYTES(b, n, fsread_st);
    /* Block by block: ID 3 writes the header and its block; ID 7, then ID 4, hear the bus and
     * append theirs (once with the convenience form, once with an explicit running CRC). */
    uint8_t bus[64];
    size_t len = 0;
    CHECK_EQ(dxl_build_fast_header(bus, sizeof bus, 12, 3, &len), DXL_OK);
    CHECK_EQ(len, 8);
    CHECK_EQ(dxl_append_fast_block(bus, sizeof bus, &len, &fs[0]), DXL_OK);
    CHECK_EQ(len, 16);
    CHECK_EQ(dxl_append_fast_block(bus, sizeof bus, &len, &fs[1]), DXL_OK);
    CHECK_EQ(dxl_build_fast_block(bus + len, sizeof bus - len, dxl_crc16(bus, len), &fs[2], &n),
             DXL_OK);
    len += n;
    CHECK_BYTES(bus, len, fsread_st);

    /* Fast Bulk Read reply. */
    uint8_t pwm[2];
    dxl_put_u16(pwm, 421);
    const uint8_t t31[1] = { 31 };
    const dxl_fast_block fb[3] = { { 3, 0, 4, p3 }, { 7, 0, 2, pwm }, { 4, 0, 1, t31 } };
    CHECK_EQ(dxl_build_fast_reply(b, sizeof b, fb, 3, &n), DXL_OK);
    CHECK_BYTES(b, n, fbread_st);
    len = 0;
    CHECK_EQ(dxl_build_fast_header(bus, sizeof bus, 7, 3, &len), DXL_OK);
    for (int k = 0; k < 3; k++)
        CHECK_EQ(dxl_append_fast_block(bus, sizeof bus, &len, &fb[k]), DXL_OK);
    CHECK_BYTES(bus, len, fbread_st);
}

/* Decode bytes that hold exactly one packet; a copy of the event in *ev. */
static uint8_t dec_buf[256];
static int decode_one(const uint8_t *bytes, size_t n, dxl_event *out)
{
    dxl_decoder d;
    dxl_event ev;
    int packets = 0, others = 0;
    dxl_decoder_init(&d, dec_buf, sizeof dec_buf);
    for (;;) {
        size_t used = dxl_decoder_feed(&d, bytes, n, &ev);
        bytes += used, n -= used;
        if (ev.kind == DXL_EV_NONE)
            break;
        if (ev.kind == DXL_EV_PACKET && packets++ == 0)
            *out = ev;
        else
            others++;
    }
    return packets == 1 && others == 0 && !dxl_decoder_busy(&d) && d.counters.packets == 1;
}

/* The decoder reads back each example's fields; raw is the wire bytes. */
static void check_packet(const uint8_t *bytes, size_t n, uint8_t id, uint8_t inst,
                         const uint8_t *params, size_t n_params)
{
    dxl_event ev;
    if (!CHECK(decode_one(bytes, n, &ev)))
        return;
    CHECK_EQ(ev.pkt.id, id);
    CHECK_EQ(ev.pkt.inst, inst);
    CHECK(!ev.pkt.is_status && !ev.pkt.is_fast);
    CHECK(same(ev.pkt.params, ev.pkt.n_params, params, n_params));
    CHECK(same(ev.pkt.raw, ev.pkt.raw_len, bytes, n));
}

static void check_status(const uint8_t *bytes, size_t n, uint8_t id, uint8_t err,
                         const uint8_t *params, size_t n_params)
{
    dxl_event ev;
    if (!CHECK(decode_one(bytes, n, &ev)))
        return;
    CHECK_EQ(ev.pkt.id, id);
    CHECK_EQ(ev.pkt.inst, DXL_INST_STATUS);
    CHECK(ev.pkt.is_status && !ev.pkt.is_fast);
    CHECK_EQ(ev.pkt.error, err);
    CHECK(same(ev.pkt.params, ev.pkt.n_params, params, n_params));
}

static void test_decode_examples(void)
{
    const uint8_t p_read[4] = { 0x84, 0, 4, 0 }, p_write[6] = { 0x74, 0, 0, 2, 0, 0 };
    const uint8_t p_reg[6] = { 0x68, 0, 0xC8, 0, 0, 0 }, p_reset[1] = { 1 };
    const uint8_t p_clear[5] = { 1, 'D', 'X', 'L', '"' }, p_store[5] = { 1, 'C', 'T', 'R', 'L' };
    const uint8_t p_restore[5] = { 2, 'C', 'T', 'R', 'L' };
    check_packet(ping1, sizeof ping1, 1, DXL_INST_PING, NULL, 0);
    check_packet(ping_bc, sizeof ping_bc, 0xFE, DXL_INST_PING, NULL, 0);
    check_packet(read1, sizeof read1, 1, DXL_INST_READ, p_read, 4);
    check_packet(write1, sizeof write1, 1, DXL_INST_WRITE, p_write, 6);
    check_packet(regwrite1, sizeof regwrite1, 1, DXL_INST_REG_WRITE, p_reg, 6);
    check_packet(action1, sizeof action1, 1, DXL_INST_ACTION, NULL, 0);
    check_packet(reset1, sizeof reset1, 1, DXL_INST_FACTORY_RESET, p_reset, 1);
    check_packet(reboot1, sizeof reboot1, 1, DXL_INST_REBOOT, NULL, 0);
    check_packet(clear1, sizeof clear1, 1, DXL_INST_CLEAR, p_clear, 5);
    check_packet(store1, sizeof store1, 1, DXL_INST_BACKUP, p_store, 5);
    check_packet(restore1, sizeof restore1, 1, DXL_INST_BACKUP, p_restore, 5);
    check_packet(sread, sizeof sread, 0xFE, DXL_INST_SYNC_READ, sread + 8, 6);
    check_packet(swrite, sizeof swrite, 0xFE, DXL_INST_SYNC_WRITE, swrite + 8, 14);
    check_packet(fsread, sizeof fsread, 0xFE, DXL_INST_FAST_SYNC_READ, fsread + 8, 7);
    check_packet(bread, sizeof bread, 0xFE, DXL_INST_BULK_READ, bread + 8, 10);
    check_packet(bwrite, sizeof bwrite, 0xFE, DXL_INST_BULK_WRITE, bwrite + 8, 13);
    check_packet(fbread, sizeof fbread, 0xFE, DXL_INST_FAST_BULK_READ, fbread + 8, 15);

    const uint8_t model[3] = { 0x06, 0x04, 0x26 }, pos166[4] = { 0xA6, 0, 0, 0 };
    const uint8_t pos2079[4] = { 0x1F, 0x08, 0, 0 }, volt[2] = { 0x77, 0 }, temp[1] = { 0x24 };
    check_status(ping_st1, sizeof ping_st1, 1, 0, model, 3);
    check_status(ping_st2, sizeof ping_st2, 2, 0, model, 3);
    check_status(read_st1, sizeof read_st1, 1, 0, pos166, 4);
    check_status(ok_st1, sizeof ok_st1, 1, 0, NULL, 0);
    check_status(sread_st2, sizeof sread_st2, 2, 0, pos2079, 4);
    check_status(bread_st1, sizeof bread_st1, 1, 0, volt, 2);
    check_status(bread_st2, sizeof bread_st2, 2, 0, temp, 1);

    /* The manual's wrong CRCs are rejected as such. */
    uint8_t wrong[sizeof fbread];
    memcpy(wrong, fbread, sizeof wrong);
    wrong[sizeof wrong - 2] = 0x20;
    wrong[sizeof wrong - 1] = 0xF2;
    dxl_decoder d;
    dxl_event ev;
    dxl_decoder_init(&d, dec_buf, sizeof dec_buf);
    CHECK_EQ(dxl_decoder_feed(&d, wrong, sizeof wrong, &ev), sizeof wrong);
    CHECK_EQ(ev.kind, DXL_EV_REJECT);
    CHECK_EQ(ev.reason, DXL_REJECT_BAD_CRC);
    CHECK(ev.id_known && ev.pkt.id == 0xFE && ev.inst_known &&
          ev.pkt.inst == DXL_INST_FAST_BULK_READ);
}

/* Device-side parsers on the instruction examples. */
static void test_parse_instructions(void)
{
    dxl_event ev;
    uint16_t addr = 0, len = 0;
    CHECK(decode_one(read1, sizeof read1, &ev));
    CHECK_EQ(dxl_parse_read(&ev.pkt, &addr, &len), DXL_OK);
    CHECK(addr == 132 && len == 4);

    dxl_write_slot w;
    CHECK(decode_one(write1, sizeof write1, &ev));
    CHECK_EQ(dxl_find_write_slot(&ev.pkt, 1, &w), DXL_OK);
    CHECK(w.addr == 116 && w.len == 4 && dxl_get_u32(w.data) == 512);
    CHECK(decode_one(swrite, sizeof swrite, &ev));
    CHECK_EQ(dxl_find_write_slot(&ev.pkt, 2, &w), DXL_OK);
    CHECK(w.addr == 116 && w.len == 4 && dxl_get_u32(w.data) == 170);
    CHECK_EQ(dxl_find_write_slot(&ev.pkt, 1, &w), DXL_OK);
    CHECK(dxl_get_u32(w.data) == 150);
    CHECK_EQ(dxl_find_write_slot(&ev.pkt, 3, &w), DXL_E_NOT_FOUND);
    CHECK(decode_one(bwrite, sizeof bwrite, &ev));
    CHECK_EQ(dxl_find_write_slot(&ev.pkt, 1, &w), DXL_OK);
    CHECK(w.addr == 32 && w.len == 2 && dxl_get_u16(w.data) == 160);
    CHECK_EQ(dxl_find_write_slot(&ev.pkt, 2, &w), DXL_OK);
    CHECK(w.addr == 31 && w.len == 1 && w.data[0] == 80);

    dxl_read_slot r;
    CHECK(decode_one(sread, sizeof sread, &ev));
    CHECK_EQ(dxl_find_read_slot(&ev.pkt, 2, &r), DXL_OK);
    CHECK(r.addr == 132 && r.len == 4 && r.index == 1 && r.count == 2);
    CHECK(decode_one(fsread, sizeof fsread, &ev));
    CHECK_EQ(dxl_find_read_slot(&ev.pkt, 4, &r), DXL_OK);
    CHECK(r.index == 2 && r.count == 3 && r.before == 8 && r.total == 12);
    CHECK(decode_one(bread, sizeof bread, &ev));
    CHECK_EQ(dxl_find_read_slot(&ev.pkt, 2, &r), DXL_OK);
    CHECK(r.addr == 146 && r.len == 1 && r.index == 1);
    CHECK(decode_one(fbread, sizeof fbread, &ev));
    CHECK_EQ(dxl_find_read_slot(&ev.pkt, 7, &r), DXL_OK);
    CHECK(r.addr == 124 && r.len == 2 && r.index == 1 && r.before == 4 && r.total == 7);
    CHECK_EQ(dxl_find_read_slot(&ev.pkt, 9, &r), DXL_E_NOT_FOUND);
    CHECK_EQ(dxl_find_write_slot(&ev.pkt, 7, &w), DXL_E_BAD_ARG);

    /* A device builds its part of the fast reply from its slot alone: ID 7 of the example. */
    uint8_t bus[64];
    size_t n = 0;
    memcpy(bus, fbread_st, 16); /* heard: header and ID 3's block */
    n = 16;
    uint8_t pwm[2];
    dxl_put_u16(pwm, 421);
    const dxl_fast_block mine = { 7, 0, r.len, pwm };
    CHECK_EQ(n, DXL_HEADER_SIZE + r.before + 4 * r.index);
    CHECK_EQ(dxl_append_fast_block(bus, sizeof bus, &n, &mine), DXL_OK);
    CHECK(same(bus, n, fbread_st, 22));
}

/* Controller side: the fast replies decode as one flagged packet, and their blocks parse with
 * every running CRC checked. */
static void test_parse_fast_replies(void)
{
    dxl_event ev;
    dxl_fast_block blk[3];
    size_t good = 99;
    CHECK(decode_one(fsread_st, sizeof fsread_st, &ev));
    CHECK(ev.pkt.is_status && ev.pkt.is_fast && ev.pkt.id == 0xFE && ev.pkt.error == 0);
    const uint16_t l444[3] = { 4, 4, 4 };
    CHECK_EQ(dxl_parse_fast_reply(ev.pkt.raw, ev.pkt.raw_len, l444, 3, blk, &good), DXL_OK);
    CHECK_EQ(good, 3);
    CHECK(blk[0].id == 3 && dxl_get_u32(blk[0].data) == 166);
    CHECK(blk[1].id == 7 && dxl_get_u32(blk[1].data) == 2079);
    CHECK(blk[2].id == 4 && dxl_get_u32(blk[2].data) == 1023);

    CHECK(decode_one(fbread_st, sizeof fbread_st, &ev));
    CHECK(ev.pkt.is_fast);
    const uint16_t l421[3] = { 4, 2, 1 };
    CHECK_EQ(dxl_parse_fast_reply(ev.pkt.raw, ev.pkt.raw_len, l421, 3, blk, &good), DXL_OK);
    CHECK(blk[0].id == 3 && dxl_get_u32(blk[0].data) == 166);
    CHECK(blk[1].id == 7 && dxl_get_u16(blk[1].data) == 421);
    CHECK(blk[2].id == 4 && blk[2].data[0] == 31 && blk[2].len == 1);
    CHECK_EQ(dxl_parse_fast_reply(fbread_st, sizeof fbread_st, l444, 3, blk, &good), DXL_E_FORMAT);

    /* A middle block corrupted: its own CRC fails, the first block is still good. */
    uint8_t bad[sizeof fsread_st];
    memcpy(bad, fsread_st, sizeof bad);
    bad[18] ^= 0x01; /* ID 7's first data byte */
    CHECK_EQ(dxl_parse_fast_reply(bad, sizeof bad, l444, 3, blk, &good), DXL_E_CRC);
    CHECK_EQ(good, 1);
    /* Device 4 missing: the reply stops after ID 7's block. */
    CHECK_EQ(dxl_parse_fast_reply(fsread_st, 24, l444, 3, blk, &good), DXL_E_TRUNCATED);
    CHECK_EQ(good, 2);
}

/* Little-endian fields against their definition (low byte first, two's complement). */
static void test_fields(void)
{
    /* 0xFDFFFF00 of docs/protocol.md section 1.6 */
    const uint8_t b[4] = { 0x00, 0xFF, 0xFF, 0xFD };
    CHECK_EQ(dxl_get_u16(b), 0xFF00);
    CHECK_EQ(dxl_get_u32(b), 0xFDFFFF00u);
    CHECK_EQ(dxl_get_s32(b), -33554688);
    const uint8_t m1[4] = { 0xFF, 0xFF, 0xFF, 0xFF }, mn[4] = { 0, 0, 0, 0x80 };
    CHECK_EQ(dxl_get_s32(m1), -1);
    CHECK_EQ(dxl_get_s32(mn), INT32_MIN);
    CHECK_EQ(dxl_get_s16(m1), -1);
    CHECK_EQ(dxl_get_s16(mn + 2), INT16_MIN);
    uint8_t o[4] = { 0 };
    dxl_put_u32(o, 0x12345678u);
    CHECK(o[0] == 0x78 && o[1] == 0x56 && o[2] == 0x34 && o[3] == 0x12);
    dxl_put_u16(o, 0xABCD);
    CHECK(o[0] == 0xCD && o[1] == 0xAB && o[2] == 0x34);
    for (unsigned w = 1; w <= 4; w *= 2) {
        memset(o, 0xEE, sizeof o);
        dxl_put_le(o, w, 0xA1B2C3D4u);
        CHECK_EQ(dxl_get_le(o, w), 0xA1B2C3D4u & (w == 4 ? 0xFFFFFFFFu : (1u << (8 * w)) - 1));
        CHECK(w == 4 || o[w] == 0xEE); /* nothing written past the field */
    }
    CHECK_EQ(dxl_get_le(b, 3), 0);
}

int main(void)
{
    test_crc();
    test_fields();
    test_build_instructions();
    test_build_status();
    test_decode_examples();
    test_parse_instructions();
    test_parse_fast_replies();
    return test_summary();
}
