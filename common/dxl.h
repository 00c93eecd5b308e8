/* dxl.h: the Dynamixel Protocol 2.0 codec (docs/protocol.md sections 1-2). CRC-16, byte stuffing,
 * packet builders for every instruction and for status packets (including the combined reply of
 * Fast Sync Read / Fast Bulk Read, whole or block by block), a byte-fed incremental decoder for
 * both directions, parsers of instruction parameters for the device side and of fast replies for
 * the controller side, and little-endian field helpers.
 *
 * Contract:
 * - Freestanding C11: no I/O, no allocation, no clock, no globals (the CRC table is const data).
 *   Every function is reentrant; all may run in an ISR, but one dxl_decoder must be used by one
 *   context at a time (it is plain data owned by the caller).
 * - Buffers are caller-owned with an explicit capacity. A builder never writes past `cap`; it
 *   returns DXL_OK and the number of bytes written in *out_len, or an error code, in which case
 *   *out_len is 0 and the buffer content is unspecified.
 * - "Wire bytes" are the bytes as sent on the line: header FF FF FD 00, ID, LEN (little-endian,
 *   counting INST through CRC after stuffing), INST, [ERR], stuffed params, CRC low byte first.
 * - IDs: a device ID is 0..252 (DXL_ID_MAX); DXL_ID_BROADCAST (0xFE) is accepted where the
 *   protocol allows it (PING, WRITE, REG_WRITE, ACTION, FACTORY_RESET, REBOOT, CLEAR, BACKUP; the
 *   group instructions always use it). 0xFD and 0xFF are never IDs.
 * - Addresses and lengths are control-table byte addresses and byte counts (uint16_t on the
 *   wire). Multi-byte values are little-endian (dxl_get_u16() etc.).
 * - Decoder events point into the decoder's buffer; they stay valid until the next call on that
 *   decoder (dxl_decoder_feed, _timeout). */
#ifndef CILIUM_DXL_H
#define CILIUM_DXL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* ---- Protocol constants ------------------------------------------------------------------- */

#define DXL_ID_MAX       0xFCu /* highest device ID (252) */
#define DXL_ID_BROADCAST 0xFEu

/* Bytes of a packet besides its params: FF FF FD 00, ID, LEN_L, LEN_H, INST, CRC_L, CRC_H. */
#define DXL_INST_OVERHEAD   10u
#define DXL_STATUS_OVERHEAD 11u /* plus the ERR byte */
#define DXL_HEADER_SIZE     8u  /* FF FF FD 00 ID LEN_L LEN_H INST */
/* Largest LEN (16-bit field) and so the largest packet on the wire (LEN + 7). */
#define DXL_LEN_MAX    0xFFFFu
#define DXL_PACKET_MAX (DXL_LEN_MAX + 7u)
/* The DynamixelSDK's packet limit (header through CRC): a sensible decoder buffer size. */
#define DXL_SDK_PACKET_MAX 1024u
/* Smallest buffer dxl_decoder_init() accepts (an empty status packet is 11 bytes). */
#define DXL_DECODER_MIN_CAP 16u

/* Worst-case size after stuffing of n body bytes (every 3 bytes may gain one FD). */
#define DXL_STUFFED_MAX(n) ((n) + (n) / 3u)
/* Buffer size that always holds an instruction packet with n params (before stuffing): the
 * stuffed body INST + params gains at most one byte in three. */
#define DXL_INST_SIZE_MAX(n) (DXL_INST_OVERHEAD + (n) + ((n) + 1u) / 3u)
/* Buffer size that always holds a status packet with n params (before stuffing). */
#define DXL_STATUS_SIZE_MAX(n) (DXL_STATUS_OVERHEAD + (n) + ((n) + 2u) / 3u)

/* Instruction codes (docs/protocol.md section 2.1). */
typedef enum {
    DXL_INST_PING = 0x01,
    DXL_INST_READ = 0x02,
    DXL_INST_WRITE = 0x03,
    DXL_INST_REG_WRITE = 0x04,
    DXL_INST_ACTION = 0x05,
    DXL_INST_FACTORY_RESET = 0x06,
    DXL_INST_REBOOT = 0x08,
    DXL_INST_CLEAR = 0x10,
    DXL_INST_BACKUP = 0x20, /* CONTROL_TABLE_BACKUP */
    DXL_INST_STATUS = 0x55,
    DXL_INST_SYNC_READ = 0x82,
    DXL_INST_SYNC_WRITE = 0x83,
    DXL_INST_FAST_SYNC_READ = 0x8A,
    DXL_INST_BULK_READ = 0x92,
    DXL_INST_BULK_WRITE = 0x93,
    DXL_INST_FAST_BULK_READ = 0x9A,
} dxl_inst;

/* FACTORY_RESET options. */
typedef enum {
    DXL_RESET_EXCEPT_ID = 0x01,
    DXL_RESET_EXCEPT_ID_BAUD = 0x02,
    DXL_RESET_ALL = 0xFF,
} dxl_reset_option;

/* CLEAR options: 0x01 folds a multi-turn Present Position back into one turn. */
#define DXL_CLEAR_MULTI_TURN 0x01u

/* CONTROL_TABLE_BACKUP operations. */
typedef enum {
    DXL_BACKUP_STORE = 0x01,
    DXL_BACKUP_RESTORE = 0x02,
} dxl_backup_op;

/* Status packet error byte (docs/protocol.md section 2.4): bit 7 is the hardware alert, bits 0-6 a
 * number. */
#define DXL_ERR_ALERT       0x80u
#define DXL_ERR_NUMBER_MASK 0x7Fu
#define DXL_ERR_RESULT_FAIL 0x01u
#define DXL_ERR_INSTRUCTION 0x02u
#define DXL_ERR_CRC         0x03u
#define DXL_ERR_DATA_RANGE  0x04u
#define DXL_ERR_DATA_LENGTH 0x05u
#define DXL_ERR_DATA_LIMIT  0x06u
#define DXL_ERR_ACCESS      0x07u

/* Result of builders and parsers. */
typedef enum {
    DXL_OK = 0,
    DXL_E_NOSPACE,   /* the output buffer is too small */
    DXL_E_BAD_ID,    /* an ID out of range, or broadcast where the instruction forbids it */
    DXL_E_BAD_ARG,   /* an argument out of range: option byte, no devices, duplicate ID, NULL */
    DXL_E_TOO_LONG,  /* the packet's LEN would not fit in 16 bits */
    DXL_E_FORMAT,    /* parse: the params do not have the instruction's layout */
    DXL_E_NOT_FOUND, /* parse: the ID is not listed in the group instruction */
    DXL_E_CRC,       /* fast reply parse: a block's running CRC does not match */
    DXL_E_TRUNCATED, /* fast reply parse: fewer bytes than the listed blocks need */
} dxl_rc;

/* Short English name of an instruction ("?" if unknown); dxl_reject_str names a rejection. */
const char *dxl_inst_str(uint8_t inst);

/* True for the instruction codes of docs/protocol.md section 2.1 (including STATUS). */
bool dxl_inst_known(uint8_t inst);

/* ---- Little-endian fields ------------------------------------------------------------------ */

static inline uint16_t dxl_get_u16(const uint8_t *p)
{
    return (uint16_t)(p[0] | (uint16_t)(p[1] << 8));
}
static inline uint32_t dxl_get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}
static inline void dxl_put_u16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)(v >> 8);
}
static inline void dxl_put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)((v >> 8) & 0xFFu);
    p[2] = (uint8_t)((v >> 16) & 0xFFu);
    p[3] = (uint8_t)(v >> 24);
}
/* Two's complement signed views (Present Position, Present Velocity, Present Load, ...). */
static inline int16_t dxl_get_s16(const uint8_t *p)
{
    uint16_t u = dxl_get_u16(p);
    return u < 0x8000u ? (int16_t)u : (int16_t)(-(int32_t)(0x10000u - u));
}
static inline int32_t dxl_get_s32(const uint8_t *p)
{
    uint32_t u = dxl_get_u32(p);
    return u < 0x80000000u ? (int32_t)u : -(int32_t)(0xFFFFFFFFu - u) - 1;
}
/* A field of `width` bytes (1, 2 or 4; other widths read 0 / write nothing), zero-extended. */
static inline uint32_t dxl_get_le(const uint8_t *p, unsigned width)
{
    return width == 1 ? p[0] : width == 2 ? dxl_get_u16(p) : width == 4 ? dxl_get_u32(p) : 0u;
}
static inline void dxl_put_le(uint8_t *p, unsigned width, uint32_t v)
{
    if (width == 1)
        p[0] = (uint8_t)(v & 0xFFu);
    else if (width == 2)
        dxl_put_u16(p, (uint16_t)(v & 0xFFFFu));
    else if (width == 4)
        dxl_put_u32(p, v);
}

/* ---- CRC-16 (CRC-16/BUYPASS: poly 0x8005, init 0, no reflection, no final XOR) ------------- */

/* Running form: the CRC of (earlier bytes ++ data[0..n)) given crc = the CRC of the earlier
 * bytes (0 to start). dxl_crc16_update(0, "123456789", 9) == 0xFEE8. */
uint16_t dxl_crc16_update(uint16_t crc, const uint8_t *data, size_t n);
static inline uint16_t dxl_crc16(const uint8_t *data, size_t n)
{
    return dxl_crc16_update(0, data, n);
}

/* ---- Byte stuffing (docs/protocol.md section 1.6) ---- */

/* Stuff a packet body (INST through the last param): after every FF FF FD in the input an
 * extra FD is written. Writes at most cap bytes to out (out must not overlap in). */
dxl_rc dxl_stuff(const uint8_t *in, size_t n, uint8_t *out, size_t cap, size_t *out_len);

/* Unstuff a body as received: drop the FD that follows each FF FF FD (in the wire bytes).
 * out may equal in (in place); out needs n bytes. Returns the unstuffed length. Bytes FF FF FD
 * not followed by FD are copied unchanged (dxl_stuff never produces them). */
size_t dxl_unstuff(const uint8_t *in, size_t n, uint8_t *out);

/* ---- Instruction packets (controller -> device) ------------------------------------------- */

/* Generic: any instruction code with the given params (stuffed here). id 0..252 or 0xFE. No
 * check that the params suit the instruction: this is the builder the others use, and what a
 * test uses to make odd packets. */
dxl_rc dxl_build_instruction(uint8_t *buf, size_t cap, uint8_t id, uint8_t inst,
                             const uint8_t *params, size_t n_params, size_t *out_len);

dxl_rc dxl_build_ping(uint8_t *buf, size_t cap, uint8_t id, size_t *out_len);
/* READ n bytes from addr; id 0..252 (a broadcast READ is never executed). */
dxl_rc dxl_build_read(uint8_t *buf, size_t cap, uint8_t id, uint16_t addr, uint16_t n,
                      size_t *out_len);
/* WRITE / REG_WRITE n bytes of data at addr. */
dxl_rc dxl_build_write(uint8_t *buf, size_t cap, uint8_t id, uint16_t addr, const uint8_t *data,
                       size_t n, size_t *out_len);
dxl_rc dxl_build_reg_write(uint8_t *buf, size_t cap, uint8_t id, uint16_t addr, const uint8_t *data,
                           size_t n, size_t *out_len);
dxl_rc dxl_build_action(uint8_t *buf, size_t cap, uint8_t id, size_t *out_len);
/* option: a dxl_reset_option (anything else is DXL_E_BAD_ARG). */
dxl_rc dxl_build_factory_reset(uint8_t *buf, size_t cap, uint8_t id, uint8_t option,
                               size_t *out_len);
dxl_rc dxl_build_reboot(uint8_t *buf, size_t cap, uint8_t id, size_t *out_len);
/* CLEAR with option (DXL_CLEAR_MULTI_TURN) and the magic "DXL\"" (44 58 4C 22). option 0 is
 * DXL_E_BAD_ARG. */
dxl_rc dxl_build_clear(uint8_t *buf, size_t cap, uint8_t id, uint8_t option, size_t *out_len);
/* CONTROL_TABLE_BACKUP with op (dxl_backup_op) and the magic "CTRL" (43 54 52 4C). */
dxl_rc dxl_build_backup(uint8_t *buf, size_t cap, uint8_t id, uint8_t op, size_t *out_len);

/* SYNC_READ / FAST_SYNC_READ: n bytes at addr from each of ids[0..count) (each 0..252, no
 * duplicates, count >= 1). The packet ID is the broadcast ID. */
dxl_rc dxl_build_sync_read(uint8_t *buf, size_t cap, uint16_t addr, uint16_t n, const uint8_t *ids,
                           size_t count, size_t *out_len);
dxl_rc dxl_build_fast_sync_read(uint8_t *buf, size_t cap, uint16_t addr, uint16_t n,
                                const uint8_t *ids, size_t count, size_t *out_len);
/* SYNC_WRITE: n bytes at addr to each of ids[0..count); device k's bytes are
 * data[k*n .. k*n + n). */
dxl_rc dxl_build_sync_write(uint8_t *buf, size_t cap, uint16_t addr, uint16_t n, const uint8_t *ids,
                            size_t count, const uint8_t *data, size_t *out_len);

/* One device of a BULK_READ / FAST_BULK_READ: read len bytes at addr from id. */
typedef struct {
    uint8_t id;
    uint16_t addr;
    uint16_t len;
} dxl_bulk_read_item;

/* One device of a BULK_WRITE: write len bytes data[0..len) at addr of id. */
typedef struct {
    uint8_t id;
    uint16_t addr;
    uint16_t len;
    const uint8_t *data;
} dxl_bulk_write_item;

/* BULK_READ / FAST_BULK_READ / BULK_WRITE over items[0..count) (count >= 1, IDs 0..252, each at
 * most once). */
dxl_rc dxl_build_bulk_read(uint8_t *buf, size_t cap, const dxl_bulk_read_item *items, size_t count,
                           size_t *out_len);
dxl_rc dxl_build_fast_bulk_read(uint8_t *buf, size_t cap, const dxl_bulk_read_item *items,
                                size_t count, size_t *out_len);
dxl_rc dxl_build_bulk_write(uint8_t *buf, size_t cap, const dxl_bulk_write_item *items,
                            size_t count, size_t *out_len);

/* ---- Status packets (device -> controller) ------------------------------------------------ */

/* A status packet from id (0..252) with error byte err and params (stuffed here). */
dxl_rc dxl_build_status(uint8_t *buf, size_t cap, uint8_t id, uint8_t err, const uint8_t *params,
                        size_t n_params, size_t *out_len);

/* One device's block of a combined Fast Sync Read / Fast Bulk Read reply
 * (docs/protocol.md section 2.3). */
typedef struct {
    uint8_t id;
    uint8_t err;
    uint16_t len;        /* bytes of data */
    const uint8_t *data; /* len bytes */
} dxl_fast_block;

/* The whole combined reply: header with the broadcast ID, then ERR ID DATA CRC per block, each
 * CRC the running CRC from the first header byte; LEN = 1 + sum(len_k + 4); never stuffed. */
dxl_rc dxl_build_fast_reply(uint8_t *buf, size_t cap, const dxl_fast_block *blocks, size_t count,
                            size_t *out_len);

/* Block by block, as on a bus of several devices: the first device writes the 8-byte header
 * (FF FF FD 00 FE LEN_L LEN_H 55) for count blocks carrying data_total data bytes in all; each
 * device then appends its block after the wire bytes heard so far. */
dxl_rc dxl_build_fast_header(uint8_t *buf, size_t cap, size_t data_total, size_t count,
                             size_t *out_len);
/* Write one block (ERR ID DATA CRC, len + 4 bytes) into buf, given crc_before = the running CRC
 * of every wire byte before it (dxl_crc16 of the header and the earlier blocks). */
dxl_rc dxl_build_fast_block(uint8_t *buf, size_t cap, uint16_t crc_before, const dxl_fast_block *b,
                            size_t *out_len);
/* Append one block to the reply held in buf[0..*len) (the header and earlier blocks as heard):
 * computes the running CRC of buf[0..*len) and advances *len past the new block. */
dxl_rc dxl_append_fast_block(uint8_t *buf, size_t cap, size_t *len, const dxl_fast_block *b);

/* Parse a combined fast reply from its wire bytes raw[0..raw_len) (header included), given the
 * data length of each expected block: fills blocks[0..count) (data pointing into raw) and checks
 * every running CRC. *n_good (may be NULL) is the number of leading blocks that are complete
 * with a good CRC, so a reply cut short by a missing device still yields the earlier blocks.
 * Returns DXL_OK (all blocks good and LEN as expected), DXL_E_FORMAT (not a fast reply header,
 * or LEN disagrees with data_lens), DXL_E_TRUNCATED (raw ends before block *n_good is complete)
 * or DXL_E_CRC (block *n_good has a bad CRC). The caller checks the IDs against its list. */
dxl_rc dxl_parse_fast_reply(const uint8_t *raw, size_t raw_len, const uint16_t *data_lens,
                            size_t count, dxl_fast_block *blocks, size_t *n_good);

/* ---- Decoder --------------------------------------------------------------------------------- */

/* Why the decoder rejected bytes. */
typedef enum {
    DXL_REJECT_NONE = 0,
    DXL_REJECT_BAD_CRC,      /* CRC mismatch over the bytes as received */
    DXL_REJECT_BAD_LENGTH,   /* LEN < 3, or < 4 for a status packet */
    DXL_REJECT_BAD_RESERVED, /* FF FF FD followed by neither 00 nor FD (stuffing) */
    DXL_REJECT_BAD_ID,       /* ID 0xFD or 0xFF */
    DXL_REJECT_OVERFLOW,     /* LEN + 7 exceeds the decoder's buffer: reported once at its
                                header, then its bytes are searched for the next header (a
                                stuffed body holds none) */
    DXL_REJECT_TRUNCATED,    /* dxl_decoder_timeout() in the middle of a packet (once its
                                FF FF FD 00 was seen; a partial header is dropped silently) */
    DXL_REJECT_INTERRUPTED,  /* a header FF FF FD (not stuffed) inside a stuffed body: the packet
                                was cut short by a new one, or its sender does not stuff */
    DXL_REJECT_UNKNOWN_INSTRUCTION, /* good CRC, but the instruction code is not in 2.1 */
    DXL_REJECT_COUNT
} dxl_reject;

const char *dxl_reject_str(dxl_reject r);

/* A decoded packet. Pointers into the decoder's buffer, valid until the next decoder call. */
typedef struct {
    uint8_t id;
    uint8_t inst;  /* instruction code; DXL_INST_STATUS for a status packet */
    uint8_t error; /* status packets: the ERR byte (fast reply: the first block's); else 0 */
    bool is_status;
    bool is_fast; /* combined Fast Sync/Bulk Read reply (status with ID 0xFE): not unstuffed;
                     params are the bytes after the first ERR up to the final CRC; parse it with
                     dxl_parse_fast_reply(raw, raw_len, ...) */
    const uint8_t *params; /* unstuffed params (after ERR for a status packet) */
    size_t n_params;
    /* The packet's wire bytes, header through CRC. A stuffed packet is unstuffed into the buffer
     * after its wire bytes; when that does not fit, it is unstuffed in place and raw is NULL
     * (raw_len 0): give the decoder twice the largest stuffed packet to always keep both. */
    const uint8_t *raw;
    size_t raw_len;
} dxl_packet;

typedef enum {
    DXL_EV_NONE = 0, /* nothing (more) to report */
    DXL_EV_PACKET,   /* a whole packet with a good CRC: ev.pkt */
    DXL_EV_REJECT,   /* bytes rejected: ev.reason, and what is known of the packet */
} dxl_event_kind;

typedef struct {
    dxl_event_kind kind;
    dxl_reject reason; /* DXL_EV_REJECT */
    /* DXL_EV_PACKET: the packet. DXL_EV_REJECT: pkt.raw/raw_len are the rejected bytes as
     * buffered (for OVERFLOW only the header); pkt.id is meaningful when id_known (every reason
     * but BAD_RESERVED and BAD_ID), pkt.inst when inst_known (CRC: a device answers a bad CRC
     * addressed to it with DXL_ERR_CRC, an unknown instruction with DXL_ERR_INSTRUCTION). */
    dxl_packet pkt;
    bool id_known;
    bool inst_known;
} dxl_event;

/* Counters since init (wrap modulo 2^32). Every event is counted exactly once. */
typedef struct {
    uint32_t bytes;     /* bytes fed */
    uint32_t discarded; /* bytes dropped while searching for a header (a byte rescanned after
                           a rejection can be counted again) */
    uint32_t packets;   /* DXL_EV_PACKET events */
    uint32_t fast;      /* of which combined fast replies */
    uint32_t rejects[DXL_REJECT_COUNT]; /* DXL_EV_REJECT events by reason (index 0 unused) */
} dxl_counters;

/* Decoder state: caller-allocated plain data; fields other than `counters` are private. */
typedef struct {
    uint8_t *buf; /* caller's buffer, cap bytes: the packet being received */
    size_t cap;
    size_t len;     /* bytes of the current candidate in buf[0..len) */
    size_t need;    /* wire bytes of the current packet (LEN + 7) once its header is known */
    size_t pend_at; /* buffered bytes awaiting a rescan: buf[pend_at .. pend_at + pend) */
    size_t pend;
    size_t stuffed; /* stuffing bytes seen in the current body */
    uint16_t crc;   /* running CRC of the current packet's bytes so far */
    uint8_t state;  /* private state machine */
    uint8_t run;    /* header-pattern progress (FF, FF FF, FF FF FD) inside a stuffed body */
    uint8_t flags;  /* status / fast reply of the current packet */
    bool idle;      /* dxl_decoder_timeout() seen and not yet acted upon */
    dxl_counters counters;
} dxl_decoder;

/* Start a decoder on the caller's buffer buf[0..cap) (cap >= DXL_DECODER_MIN_CAP; packets larger
 * than cap are reported as DXL_REJECT_OVERFLOW and not delivered). Counters are zeroed. */
dxl_rc dxl_decoder_init(dxl_decoder *d, uint8_t *buf, size_t cap);

/* Feed in[0..n) (any chunking; in may be NULL when n is 0). Processing stops right after the
 * first event, which is stored in *ev (ev->kind == DXL_EV_NONE if none); returns the number of
 * input bytes consumed. One call may report an event without consuming input (bytes buffered by
 * an earlier rejection are rescanned first), so loop until no event is left:
 *
 *     for (;;) {
 *         size_t used = dxl_decoder_feed(&d, p, n, &ev);
 *         p += used, n -= used;
 *         if (ev.kind == DXL_EV_NONE)
 *             break;          // n is now 0
 *         handle(&ev);
 *     }
 *
 * Work per call is O(n + cap): rescanning buffered bytes never exceeds the buffer. */
size_t dxl_decoder_feed(dxl_decoder *d, const uint8_t *in, size_t n, dxl_event *ev);

/* The caller's inter-byte timeout expired (docs/protocol.md section 1.1: 1.5 ms on a device):
 * everything buffered is final. A packet in progress is reported as DXL_REJECT_TRUNCATED (and its
 * bytes rescanned for complete packets) by the following dxl_decoder_feed() calls: drain them with
 * the loop above and n = 0. Harmless when nothing is in progress. */
void dxl_decoder_timeout(dxl_decoder *d);

/* True while a packet or a partial header is in progress or buffered bytes await a rescan: the
 * caller needs to run its inter-byte timer. */
bool dxl_decoder_busy(const dxl_decoder *d);

/* ---- Instruction params, device side -------------------------------------------------------- */

/* READ: addr and length. DXL_E_FORMAT unless exactly 4 params. */
dxl_rc dxl_parse_read(const dxl_packet *p, uint16_t *addr, uint16_t *len);

/* What one device must write for a WRITE, REG_WRITE, SYNC_WRITE or BULK_WRITE packet. */
typedef struct {
    uint16_t addr;
    uint16_t len;
    const uint8_t *data; /* len bytes, inside the packet's params */
} dxl_write_slot;

/* Find device id's part of a write packet (WRITE and REG_WRITE: the whole packet, id unused).
 * DXL_E_FORMAT for malformed params, DXL_E_NOT_FOUND if id is not listed, DXL_E_BAD_ARG for
 * another instruction. */
dxl_rc dxl_find_write_slot(const dxl_packet *p, uint8_t id, dxl_write_slot *slot);

/* What one device must read and where it answers, for a SYNC_READ, FAST_SYNC_READ, BULK_READ or
 * FAST_BULK_READ packet. */
typedef struct {
    uint16_t addr;
    uint16_t len;
    size_t index;  /* position in the list: replies go out in list order; 0 sends the header */
    size_t count;  /* devices listed */
    size_t before; /* fast: data bytes of the devices listed before this one */
    size_t total;  /* fast: data bytes of all listed devices (for dxl_build_fast_header) */
} dxl_read_slot;

/* Find device id in a group read packet. DXL_E_FORMAT for malformed params (including a
 * duplicate ID in a bulk read), DXL_E_NOT_FOUND if not listed, DXL_E_BAD_ARG for another
 * instruction. */
dxl_rc dxl_find_read_slot(const dxl_packet *p, uint8_t id, dxl_read_slot *slot);

#endif
