/* dxl.c: Protocol 2.0 byte stuffing, packet builders and names (see dxl.h). The CRC, the decoder
 * and the parsers are in dxl_decode.c. */
#include "dxl.h"

#include <string.h>

/* ---- Names ------------------------------------------------------------------------------------
 */

const char *dxl_inst_str(uint8_t inst)
{
    switch (inst) {
    case DXL_INST_PING:
        return "PING";
    case DXL_INST_READ:
        return "READ";
    case DXL_INST_WRITE:
        return "WRITE";
    case DXL_INST_REG_WRITE:
        return "REG_WRITE";
    case DXL_INST_ACTION:
        return "ACTION";
    case DXL_INST_FACTORY_RESET:
        return "FACTORY_RESET";
    case DXL_INST_REBOOT:
        return "REBOOT";
    case DXL_INST_CLEAR:
        return "CLEAR";
    case DXL_INST_BACKUP:
        return "CONTROL_TABLE_BACKUP";
    case DXL_INST_STATUS:
        return "STATUS";
    case DXL_INST_SYNC_READ:
        return "SYNC_READ";
    case DXL_INST_SYNC_WRITE:
        return "SYNC_WRITE";
    case DXL_INST_FAST_SYNC_READ:
        return "FAST_SYNC_READ";
    case DXL_INST_BULK_READ:
        return "BULK_READ";
    case DXL_INST_BULK_WRITE:
        return "BULK_WRITE";
    case DXL_INST_FAST_BULK_READ:
        return "FAST_BULK_READ";
    }
    return "?";
}

bool dxl_inst_known(uint8_t inst)
{
    return dxl_inst_str(inst)[0] != '?';
}

/* ---- Byte stuffing -----------------------------------------------------------------------------
 */

dxl_rc dxl_stuff(const uint8_t *in, size_t n, uint8_t *out, size_t cap, size_t *out_len)
{
    size_t o = 0;
    unsigned run = 0; /* 0, 1 or 2 trailing FF bytes written */
    if (out_len)
        *out_len = 0;
    if ((n && !in) || (cap && !out))
        return DXL_E_BAD_ARG;
    for (size_t i = 0; i < n; i++) {
        uint8_t b = in[i];
        if (o >= cap)
            return DXL_E_NOSPACE;
        out[o++] = b;
        if (b == 0xFF) {
            run = run < 2 ? run + 1 : 2;
        } else if (b == 0xFD && run == 2) {
            if (o >= cap)
                return DXL_E_NOSPACE;
            out[o++] = 0xFD;
            run = 0;
        } else {
            run = 0;
        }
    }
    if (out_len)
        *out_len = o;
    return DXL_OK;
}

size_t dxl_unstuff(const uint8_t *in, size_t n, uint8_t *out)
{
    size_t o = 0;
    unsigned run = 0; /* trailing FF FF (FD) seen in the wire bytes */
    for (size_t i = 0; i < n; i++) {
        uint8_t b = in[i];
        if (run == 3) {
            run = 0;
            if (b == 0xFD)
                continue; /* the stuffing byte */
        }
        out[o++] = b;
        if (b == 0xFF)
            run = run < 2 ? run + 1 : 2;
        else if (b == 0xFD && run == 2)
            run = 3;
        else
            run = 0;
    }
    return o;
}

/* ---- Packet writer ------------------------------------------------------------------------------
 */

/* Writes a packet into buf[0..cap): header, stuffed body, then LEN and CRC. Bytes past cap are
 * counted but not written, so the builders need no capacity arithmetic of their own. */
typedef struct {
    uint8_t *buf;
    size_t cap;
    size_t pos;
    unsigned run; /* trailing FF bytes of the body, for stuffing */
    bool stuff;
} writer;

static void wr_raw(writer *w, uint8_t b)
{
    if (w->pos < w->cap)
        w->buf[w->pos] = b;
    w->pos++;
}

/* One body byte (INST..last param), stuffed when the writer stuffs. */
static void wr_body(writer *w, uint8_t b)
{
    wr_raw(w, b);
    if (!w->stuff)
        return;
    if (b == 0xFF) {
        w->run = w->run < 2 ? w->run + 1 : 2;
    } else if (b == 0xFD && w->run == 2) {
        wr_raw(w, 0xFD);
        w->run = 0;
    } else {
        w->run = 0;
    }
}

static void wr_bytes(writer *w, const uint8_t *p, size_t n)
{
    for (size_t i = 0; i < n; i++)
        wr_body(w, p[i]);
}

static void wr_u16(writer *w, uint16_t v)
{
    wr_body(w, (uint8_t)(v & 0xFFu));
    wr_body(w, (uint8_t)(v >> 8));
}

/* Header FF FF FD 00 ID LEN(placeholder) INST. */
static void wr_begin(writer *w, uint8_t *buf, size_t cap, uint8_t id, uint8_t inst, bool stuff)
{
    w->buf = buf;
    w->cap = cap;
    w->pos = 0;
    w->run = 0;
    w->stuff = stuff;
    wr_raw(w, 0xFF);
    wr_raw(w, 0xFF);
    wr_raw(w, 0xFD);
    wr_raw(w, 0x00);
    wr_raw(w, id);
    wr_raw(w, 0x00);
    wr_raw(w, 0x00);
    wr_body(w, inst);
}

/* Patch LEN, append the CRC, report the length. */
static dxl_rc wr_end(writer *w, size_t *out_len)
{
    size_t len = w->pos - 7u + 2u;
    if (len > DXL_LEN_MAX)
        return DXL_E_TOO_LONG;
    if (w->pos + 2u > w->cap)
        return DXL_E_NOSPACE;
    dxl_put_u16(w->buf + 5, (uint16_t)len);
    uint16_t crc = dxl_crc16(w->buf, w->pos);
    wr_raw(w, (uint8_t)(crc & 0xFFu));
    wr_raw(w, (uint8_t)(crc >> 8));
    if (out_len)
        *out_len = w->pos;
    return DXL_OK;
}

static bool id_device(uint8_t id)
{
    return id <= DXL_ID_MAX;
}

static bool id_target(uint8_t id)
{
    return id <= DXL_ID_MAX || id == DXL_ID_BROADCAST;
}

/* Common argument checks of the builders; zeroes *out_len. */
static dxl_rc check_out(uint8_t *buf, size_t cap, size_t *out_len)
{
    if (out_len)
        *out_len = 0;
    if (!out_len || (cap && !buf))
        return DXL_E_BAD_ARG;
    return DXL_OK;
}

/* check_out, then the checks of a packet that carries one addressed payload of n bytes (data
 * may be NULL only when n is 0; id_ok: the packet's ID is valid for its kind), in the order
 * their errors are reported: bad argument, bad ID, too long. */
static dxl_rc check_payload(uint8_t *buf, size_t cap, size_t *out_len, const uint8_t *data,
                            size_t n, bool id_ok)
{
    dxl_rc rc = check_out(buf, cap, out_len);
    if (rc != DXL_OK)
        return rc;
    if (n && !data)
        return DXL_E_BAD_ARG;
    if (!id_ok)
        return DXL_E_BAD_ID;
    if (n > DXL_LEN_MAX)
        return DXL_E_TOO_LONG;
    return DXL_OK;
}

/* Each of ids[0..count) a device ID, at most once. */
static dxl_rc check_id_list(const uint8_t *ids, size_t count, size_t stride)
{
    uint32_t seen[8] = { 0 };
    if (count == 0 || !ids)
        return DXL_E_BAD_ARG;
    for (size_t k = 0; k < count; k++) {
        uint8_t id = ids[k * stride];
        if (!id_device(id))
            return DXL_E_BAD_ID;
        if (seen[id >> 5] & (1u << (id & 31u)))
            return DXL_E_BAD_ARG;
        seen[id >> 5] |= 1u << (id & 31u);
    }
    return DXL_OK;
}

/* ---- Instruction packets ------------------------------------------------------------------------
 */

dxl_rc dxl_build_instruction(uint8_t *buf, size_t cap, uint8_t id, uint8_t inst,
                             const uint8_t *params, size_t n_params, size_t *out_len)
{
    dxl_rc rc = check_payload(buf, cap, out_len, params, n_params, id_target(id));
    if (rc != DXL_OK)
        return rc;
    if (cap < DXL_INST_OVERHEAD + n_params)
        return DXL_E_NOSPACE;
    writer w;
    wr_begin(&w, buf, cap, id, inst, true);
    wr_bytes(&w, params, n_params);
    return wr_end(&w, out_len);
}

dxl_rc dxl_build_ping(uint8_t *buf, size_t cap, uint8_t id, size_t *out_len)
{
    return dxl_build_instruction(buf, cap, id, DXL_INST_PING, NULL, 0, out_len);
}

dxl_rc dxl_build_read(uint8_t *buf, size_t cap, uint8_t id, uint16_t addr, uint16_t n,
                      size_t *out_len)
{
    uint8_t p[4];
    if (!id_device(id)) {
        if (out_len)
            *out_len = 0;
        return DXL_E_BAD_ID;
    }
    dxl_put_u16(p, addr);
    dxl_put_u16(p + 2, n);
    return dxl_build_instruction(buf, cap, id, DXL_INST_READ, p, sizeof p, out_len);
}

/* WRITE and REG_WRITE: addr(2) then the data. */
static dxl_rc build_write(uint8_t *buf, size_t cap, uint8_t id, uint8_t inst, uint16_t addr,
                          const uint8_t *data, size_t n, size_t *out_len)
{
    dxl_rc rc = check_payload(buf, cap, out_len, data, n, id_target(id));
    if (rc != DXL_OK)
        return rc;
    writer w;
    wr_begin(&w, buf, cap, id, inst, true);
    wr_u16(&w, addr);
    wr_bytes(&w, data, n);
    return wr_end(&w, out_len);
}

dxl_rc dxl_build_write(uint8_t *buf, size_t cap, uint8_t id, uint16_t addr, const uint8_t *data,
                       size_t n, size_t *out_len)
{
    return build_write(buf, cap, id, DXL_INST_WRITE, addr, data, n, out_len);
}

dxl_rc dxl_build_reg_write(uint8_t *buf, size_t cap, uint8_t id, uint16_t addr, const uint8_t *data,
                           size_t n, size_t *out_len)
{
    return build_write(buf, cap, id, DXL_INST_REG_WRITE, addr, data, n, out_len);
}

dxl_rc dxl_build_action(uint8_t *buf, size_t cap, uint8_t id, size_t *out_len)
{
    return dxl_build_instruction(buf, cap, id, DXL_INST_ACTION, NULL, 0, out_len);
}

dxl_rc dxl_build_factory_reset(uint8_t *buf, size_t cap, uint8_t id, uint8_t option,
                               size_t *out_len)
{
    if (option != DXL_RESET_EXCEPT_ID && option != DXL_RESET_EXCEPT_ID_BAUD &&
        option != DXL_RESET_ALL) {
        if (out_len)
            *out_len = 0;
        return DXL_E_BAD_ARG;
    }
    return dxl_build_instruction(buf, cap, id, DXL_INST_FACTORY_RESET, &option, 1, out_len);
}

dxl_rc dxl_build_reboot(uint8_t *buf, size_t cap, uint8_t id, size_t *out_len)
{
    return dxl_build_instruction(buf, cap, id, DXL_INST_REBOOT, NULL, 0, out_len);
}

dxl_rc dxl_build_clear(uint8_t *buf, size_t cap, uint8_t id, uint8_t option, size_t *out_len)
{
    uint8_t p[5] = { option, 0x44, 0x58, 0x4C, 0x22 }; /* option, "DXL\"" */
    if (option == 0) {
        if (out_len)
            *out_len = 0;
        return DXL_E_BAD_ARG;
    }
    return dxl_build_instruction(buf, cap, id, DXL_INST_CLEAR, p, sizeof p, out_len);
}

dxl_rc dxl_build_backup(uint8_t *buf, size_t cap, uint8_t id, uint8_t op, size_t *out_len)
{
    uint8_t p[5] = { op, 0x43, 0x54, 0x52, 0x4C }; /* op, "CTRL" */
    if (op != DXL_BACKUP_STORE && op != DXL_BACKUP_RESTORE) {
        if (out_len)
            *out_len = 0;
        return DXL_E_BAD_ARG;
    }
    return dxl_build_instruction(buf, cap, id, DXL_INST_BACKUP, p, sizeof p, out_len);
}

/* SYNC_READ and FAST_SYNC_READ: addr(2) len(2) then the IDs. */
static dxl_rc build_sync_read(uint8_t *buf, size_t cap, uint8_t inst, uint16_t addr, uint16_t n,
                              const uint8_t *ids, size_t count, size_t *out_len)
{
    dxl_rc rc = check_out(buf, cap, out_len);
    if (rc == DXL_OK)
        rc = check_id_list(ids, count, 1);
    if (rc != DXL_OK)
        return rc;
    writer w;
    wr_begin(&w, buf, cap, DXL_ID_BROADCAST, inst, true);
    wr_u16(&w, addr);
    wr_u16(&w, n);
    wr_bytes(&w, ids, count);
    return wr_end(&w, out_len);
}

dxl_rc dxl_build_sync_read(uint8_t *buf, size_t cap, uint16_t addr, uint16_t n, const uint8_t *ids,
                           size_t count, size_t *out_len)
{
    return build_sync_read(buf, cap, DXL_INST_SYNC_READ, addr, n, ids, count, out_len);
}

dxl_rc dxl_build_fast_sync_read(uint8_t *buf, size_t cap, uint16_t addr, uint16_t n,
                                const uint8_t *ids, size_t count, size_t *out_len)
{
    return build_sync_read(buf, cap, DXL_INST_FAST_SYNC_READ, addr, n, ids, count, out_len);
}

dxl_rc dxl_build_sync_write(uint8_t *buf, size_t cap, uint16_t addr, uint16_t n, const uint8_t *ids,
                            size_t count, const uint8_t *data, size_t *out_len)
{
    dxl_rc rc = check_out(buf, cap, out_len);
    if (rc == DXL_OK)
        rc = check_id_list(ids, count, 1);
    if (rc != DXL_OK)
        return rc;
    if (n && !data)
        return DXL_E_BAD_ARG;
    if (count > DXL_LEN_MAX / ((size_t)n + 1u))
        return DXL_E_TOO_LONG;
    writer w;
    wr_begin(&w, buf, cap, DXL_ID_BROADCAST, DXL_INST_SYNC_WRITE, true);
    wr_u16(&w, addr);
    wr_u16(&w, n);
    for (size_t k = 0; k < count && w.pos <= cap; k++) {
        wr_body(&w, ids[k]);
        wr_bytes(&w, data + k * n, n);
    }
    return w.pos > cap ? DXL_E_NOSPACE : wr_end(&w, out_len);
}

/* BULK_READ and FAST_BULK_READ: per device ID addr(2) len(2). */
static dxl_rc build_bulk_read(uint8_t *buf, size_t cap, uint8_t inst,
                              const dxl_bulk_read_item *items, size_t count, size_t *out_len)
{
    dxl_rc rc = check_out(buf, cap, out_len);
    if (rc != DXL_OK)
        return rc;
    if (!items || count == 0)
        return DXL_E_BAD_ARG;
    rc = check_id_list(&items[0].id, count, sizeof items[0]);
    if (rc != DXL_OK)
        return rc;
    if (count > DXL_LEN_MAX / 5u)
        return DXL_E_TOO_LONG;
    writer w;
    wr_begin(&w, buf, cap, DXL_ID_BROADCAST, inst, true);
    for (size_t k = 0; k < count; k++) {
        wr_body(&w, items[k].id);
        wr_u16(&w, items[k].addr);
        wr_u16(&w, items[k].len);
    }
    return wr_end(&w, out_len);
}

dxl_rc dxl_build_bulk_read(uint8_t *buf, size_t cap, const dxl_bulk_read_item *items, size_t count,
                           size_t *out_len)
{
    return build_bulk_read(buf, cap, DXL_INST_BULK_READ, items, count, out_len);
}

dxl_rc dxl_build_fast_bulk_read(uint8_t *buf, size_t cap, const dxl_bulk_read_item *items,
                                size_t count, size_t *out_len)
{
    return build_bulk_read(buf, cap, DXL_INST_FAST_BULK_READ, items, count, out_len);
}

dxl_rc dxl_build_bulk_write(uint8_t *buf, size_t cap, const dxl_bulk_write_item *items,
                            size_t count, size_t *out_len)
{
    dxl_rc rc = check_out(buf, cap, out_len);
    if (rc != DXL_OK)
        return rc;
    if (!items || count == 0)
        return DXL_E_BAD_ARG;
    rc = check_id_list(&items[0].id, count, sizeof items[0]);
    if (rc != DXL_OK)
        return rc;
    size_t body = 0;
    for (size_t k = 0; k < count; k++) {
        if (items[k].len && !items[k].data)
            return DXL_E_BAD_ARG;
        body += 5u + items[k].len;
        if (body > DXL_LEN_MAX)
            return DXL_E_TOO_LONG;
    }
    writer w;
    wr_begin(&w, buf, cap, DXL_ID_BROADCAST, DXL_INST_BULK_WRITE, true);
    for (size_t k = 0; k < count && w.pos <= cap; k++) {
        wr_body(&w, items[k].id);
        wr_u16(&w, items[k].addr);
        wr_u16(&w, items[k].len);
        wr_bytes(&w, items[k].data, items[k].len);
    }
    return w.pos > cap ? DXL_E_NOSPACE : wr_end(&w, out_len);
}

/* ---- Status packets ----------------------------------------------------------------------------
 */

dxl_rc dxl_build_status(uint8_t *buf, size_t cap, uint8_t id, uint8_t err, const uint8_t *params,
                        size_t n_params, size_t *out_len)
{
    dxl_rc rc = check_payload(buf, cap, out_len, params, n_params, id_device(id));
    if (rc != DXL_OK)
        return rc;
    if (cap < DXL_STATUS_OVERHEAD + n_params)
        return DXL_E_NOSPACE;
    writer w;
    wr_begin(&w, buf, cap, id, DXL_INST_STATUS, true);
    wr_body(&w, err);
    wr_bytes(&w, params, n_params);
    return wr_end(&w, out_len);
}

/* LEN of a combined fast reply: INST + per block ERR ID DATA CRC(2). */
static dxl_rc fast_len(size_t data_total, size_t count, size_t *len)
{
    if (count == 0)
        return DXL_E_BAD_ARG;
    if (count > DXL_LEN_MAX / 4u || data_total > DXL_LEN_MAX)
        return DXL_E_TOO_LONG;
    *len = 1u + data_total + 4u * count;
    return *len > DXL_LEN_MAX ? DXL_E_TOO_LONG : DXL_OK;
}

dxl_rc dxl_build_fast_header(uint8_t *buf, size_t cap, size_t data_total, size_t count,
                             size_t *out_len)
{
    size_t len;
    dxl_rc rc = check_out(buf, cap, out_len);
    if (rc == DXL_OK)
        rc = fast_len(data_total, count, &len);
    if (rc != DXL_OK)
        return rc;
    if (cap < DXL_HEADER_SIZE)
        return DXL_E_NOSPACE;
    const uint8_t h[DXL_HEADER_SIZE] = { 0xFF,
                                         0xFF,
                                         0xFD,
                                         0x00,
                                         DXL_ID_BROADCAST,
                                         (uint8_t)(len & 0xFFu),
                                         (uint8_t)(len >> 8),
                                         DXL_INST_STATUS };
    memcpy(buf, h, sizeof h);
    *out_len = sizeof h;
    return DXL_OK;
}

dxl_rc dxl_build_fast_block(uint8_t *buf, size_t cap, uint16_t crc_before, const dxl_fast_block *b,
                            size_t *out_len)
{
    dxl_rc rc = check_out(buf, cap, out_len);
    if (rc != DXL_OK)
        return rc;
    if (!b || (b->len && !b->data))
        return DXL_E_BAD_ARG;
    if (!id_device(b->id))
        return DXL_E_BAD_ID;
    size_t n = (size_t)b->len + 4u;
    if (cap < n)
        return DXL_E_NOSPACE;
    buf[0] = b->err;
    buf[1] = b->id;
    if (b->len)
        memcpy(buf + 2, b->data, b->len);
    uint16_t crc = dxl_crc16_update(crc_before, buf, n - 2u);
    dxl_put_u16(buf + n - 2u, crc);
    *out_len = n;
    return DXL_OK;
}

dxl_rc dxl_append_fast_block(uint8_t *buf, size_t cap, size_t *len, const dxl_fast_block *b)
{
    size_t n;
    if (!buf || !len || *len > cap)
        return DXL_E_BAD_ARG;
    dxl_rc rc = dxl_build_fast_block(buf + *len, cap - *len, dxl_crc16(buf, *len), b, &n);
    if (rc == DXL_OK)
        *len += n;
    return rc;
}

dxl_rc dxl_build_fast_reply(uint8_t *buf, size_t cap, const dxl_fast_block *blocks, size_t count,
                            size_t *out_len)
{
    size_t total = 0, len = 0;
    dxl_rc rc = check_out(buf, cap, out_len);
    if (rc != DXL_OK)
        return rc;
    if (!blocks)
        return DXL_E_BAD_ARG;
    for (size_t k = 0; k < count; k++)
        total += blocks[k].len;
    rc = dxl_build_fast_header(buf, cap, total, count, &len);
    /* One running CRC across the blocks (dxl_append_fast_block would recompute it each time). */
    uint16_t crc = rc == DXL_OK ? dxl_crc16(buf, len) : 0;
    for (size_t k = 0; k < count && rc == DXL_OK; k++) {
        size_t n;
        rc = dxl_build_fast_block(buf + len, cap - len, crc, &blocks[k], &n);
        if (rc == DXL_OK) {
            crc = dxl_crc16_update(crc, buf + len, n);
            len += n;
        }
    }
    if (rc != DXL_OK)
        return rc;
    *out_len = len;
    return DXL_OK;
}
