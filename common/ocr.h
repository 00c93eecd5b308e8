/* ocr.h: the OpenCR bootloader's upload protocol (what ROBOTIS' opencr_ld speaks over the
 * board's USB CDC port; docs/flashing.md section 5): MAVLink 1.0 framing with CRC_EXTRA, the
 * X.25 checksum, every message of the bootloader's table (ids 150-162) packed and unpacked in
 * its wire layout, a byte-fed frame decoder with reject reasons, and the bootloader's VERIFY
 * accumulator.
 *
 * Contract:
 * - Freestanding C11: no I/O, no allocation, no clock, no globals (the message table is const
 *   data). Reentrant; one ocr_decoder is used by one context at a time (plain data owned by
 *   the caller, buffers inside it).
 * - A frame on the wire: FE, len, seq, sysid, compid, msgid, payload[len], ck_lo, ck_hi. The
 *   checksum is CRC-16/MCRF4XX (X.25: reflected poly 0x8408, init 0xFFFF, no final xor) over
 *   len..msgid, the payload, then the message's crc_extra byte. Frames built here carry
 *   sysid = compid = 0, as both the bootloader and opencr_ld send.
 * - Payload fields are in MAVLink wire order (largest type first), little-endian, always the
 *   message's full length (ocr_msg_len()).
 * - Builders never write past `cap`; they return OCR_OK and the frame size in *out_len, or an
 *   error with *out_len 0. Parsers fill an ocr_msg from a payload.
 * - An id outside the table is framed with crc_extra 0 (what a generated MAVLink parser does
 *   with an id it has no entry for) and any length; the decoder delivers such frames with
 *   known = false, so that the bootloader can answer them with OCR_ERR_INVALID_CMD.
 * - Decoder events point into the decoder; they stay valid until its next call. */
#ifndef CILIUM_OCR_H
#define CILIUM_OCR_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define OCR_STX            0xFEu
#define OCR_HEADER_SIZE    6u /* FE len seq sysid compid msgid */
#define OCR_FRAME_OVERHEAD 8u /* header + 2 checksum bytes */
#define OCR_PAYLOAD_MAX    255u
#define OCR_FRAME_MAX      (OCR_FRAME_OVERHEAD + OCR_PAYLOAD_MAX)

/* The OpenCR memory map (application region) and the bootloader's limits. */
#define OCR_APP_ADDR     0x08040000u
#define OCR_APP_SIZE     (768u * 1024u)
#define OCR_SECTOR_SIZE  (256u * 1024u) /* sectors 5, 6, 7 of the STM32F746 */
#define OCR_BLOCK_MAX    (16u * 1024u)  /* the bootloader's RAM buffer for one block */
#define OCR_PACKET_DATA  128u           /* data bytes of one WRITE_PACKET / READ_PACKET */
#define OCR_ACK_DATA     16u
#define OCR_RAM_ADDR     0x20000000u
#define OCR_RAM_SIZE     (320u * 1024u)
#define OCR_BOOT_VERSION 0x17020800u

/* Message ids. */
typedef enum {
    OCR_MSG_ACK = 150,
    OCR_MSG_READ_VERSION = 151,
    OCR_MSG_READ_BOARD_NAME = 152,
    OCR_MSG_READ_TAG = 153,
    OCR_MSG_WRITE_BEGIN = 154,
    OCR_MSG_WRITE_END = 155,
    OCR_MSG_WRITE_PACKET = 156,
    OCR_MSG_WRITE_BLOCK = 157,
    OCR_MSG_ERASE = 158,
    OCR_MSG_VERIFY = 159,
    OCR_MSG_READ_PACKET = 160,
    OCR_MSG_READ_BLOCK = 161,
    OCR_MSG_JUMP = 162,
} ocr_msg_id;

#define OCR_MSG_FIRST 150u
#define OCR_MSG_LAST  162u

/* The bootloader's error codes (an ACK's err_code). */
typedef enum {
    OCR_ERR_OK = 0x0000,
    OCR_ERR_INVALID_CMD = 0x0001,
    OCR_ERR_FLASH_WRITE = 0x0014,
    OCR_ERR_FLASH_ERASE = 0x0016,
    OCR_ERR_FLASH_SIZE = 0x0018,
    OCR_ERR_FLASH_CRC = 0x0019,
} ocr_err;

/* Results of the builders and parsers. */
typedef enum {
    OCR_OK = 0,
    OCR_E_NOSPACE, /* output buffer too small */
    OCR_E_UNKNOWN, /* id not in the table (ocr_pack / ocr_unpack) */
    OCR_E_LENGTH,  /* payload length differs from the table's, or > OCR_PAYLOAD_MAX */
    OCR_E_ARG,     /* a field out of range (a data length over its array) */
} ocr_rc;

const char *ocr_rc_str(ocr_rc rc);
/* "READ_BOARD_NAME" etc., "?" for an id outside the table. */
const char *ocr_msg_name(uint8_t id);
/* "OK", "invalid command", "flash write error", ..., "?" for another code. */
const char *ocr_err_str(uint16_t err);
/* Payload length and crc_extra of a message id; false (and 0, 0) for an id outside the
 * table. */
bool ocr_msg_info(uint8_t id, uint8_t *len, uint8_t *crc_extra);

/* ---- Checksums -------------------------------------------------------------------------- */

#define OCR_X25_INIT 0xFFFFu
/* Fold n bytes into a running X.25 checksum (start from OCR_X25_INIT). */
uint16_t ocr_x25(uint16_t crc, const uint8_t *p, size_t n);

/* The bootloader's VERIFY accumulator: for each byte b, c = (c XOR b) + b mod 2^32, from 0
 * (bytes 00 01 02 FF give 0x1FC). Fold n bytes into c. */
uint32_t ocr_sum(uint32_t c, const uint8_t *p, size_t n);

/* ---- Messages ---------------------------------------------------------------------------- */

/* One message, the fields of its table row. Which member is meaningful follows `id`:
 *   ACK                          ack
 *   READ_VERSION, READ_BOARD_NAME, WRITE_BEGIN, WRITE_END, JUMP   cmd
 *   READ_TAG                     tag
 *   WRITE_PACKET                 wpkt
 *   WRITE_BLOCK, READ_BLOCK      block
 *   ERASE                        erase
 *   VERIFY                       verify
 *   READ_PACKET                  rpkt
 * An unknown id (decoder only) has none; its payload is in ocr_frame.payload. */
typedef struct {
    uint8_t id;
    union {
        struct {
            uint16_t err_code;
            uint8_t msg_id;
            uint8_t length;
            uint8_t data[OCR_ACK_DATA];
        } ack;
        struct {
            uint8_t resp;
            uint8_t param[8];
        } cmd;
        struct {
            uint8_t resp;
            uint8_t type;
            uint8_t param[8];
        } tag;
        struct {
            uint16_t addr;
            uint8_t resp;
            uint8_t length;
            uint8_t data[OCR_PACKET_DATA];
        } wpkt;
        struct {
            uint32_t addr;
            uint16_t length;
            uint8_t resp;
        } block;
        struct {
            uint32_t length;
            uint8_t resp;
            uint8_t param[8];
        } erase;
        struct {
            uint32_t length;
            uint32_t crc;
            uint8_t resp;
            uint8_t param[8];
        } verify;
        struct {
            uint32_t addr;
            uint8_t resp;
            uint8_t length;
            uint8_t data[OCR_PACKET_DATA];
        } rpkt;
    } u;
} ocr_msg;

/* Payload of m in its wire layout into payload[0..OCR_PAYLOAD_MAX); its length in *len.
 * OCR_E_UNKNOWN for an id outside the table. Fields are copied as they are (a data array is
 * always sent whole; `length` is only a field). */
ocr_rc ocr_pack(const ocr_msg *m, uint8_t *payload, uint8_t *len);

/* The fields of message `id` from its payload (exactly the table's length, else
 * OCR_E_LENGTH; OCR_E_UNKNOWN outside the table). */
ocr_rc ocr_unpack(uint8_t id, const uint8_t *payload, size_t len, ocr_msg *m);

/* Frame any payload as message `msgid` with sequence number seq and the given crc_extra
 * (ocr_msg_info()'s for a table id, 0 for another). */
ocr_rc ocr_frame_build(uint8_t seq, uint8_t msgid, uint8_t crc_extra, const uint8_t *payload,
                       size_t len, uint8_t *out, size_t cap, size_t *out_len);

/* Pack and frame m (the usual builder). A buffer of OCR_FRAME_MAX bytes always suffices. */
ocr_rc ocr_build(const ocr_msg *m, uint8_t seq, uint8_t *out, size_t cap, size_t *out_len);

/* ---- Decoder ------------------------------------------------------------------------------ */

typedef enum {
    OCR_REJECT_NONE = 0,
    OCR_REJECT_CHECKSUM,  /* the X.25 checksum does not match */
    OCR_REJECT_LENGTH,    /* a table id with another payload length than the table's */
    OCR_REJECT_TRUNCATED, /* ocr_decoder_timeout() in the middle of a frame */
    OCR_REJECT_COUNT
} ocr_reject;

const char *ocr_reject_str(ocr_reject r);

/* A received frame. */
typedef struct {
    uint8_t seq, sysid, compid, msgid;
    bool known;             /* msgid is in the table (msg is then filled) */
    ocr_msg msg;            /* the fields, when known */
    const uint8_t *payload; /* the payload bytes as received */
    size_t len;
    const uint8_t *raw; /* the whole frame, FE through the checksum */
    size_t raw_len;
} ocr_frame;

typedef enum {
    OCR_EV_NONE = 0,
    OCR_EV_FRAME,  /* a frame with a good checksum: ev.frame */
    OCR_EV_REJECT, /* a candidate frame rejected: ev.reason; ev.frame.raw/raw_len its bytes,
                      ev.frame.msgid meaningful when its header was complete */
} ocr_event_kind;

typedef struct {
    ocr_event_kind kind;
    ocr_reject reason;
    ocr_frame frame;
} ocr_event;

/* Counters since init (wrap modulo 2^32). */
typedef struct {
    uint32_t bytes;     /* bytes fed */
    uint32_t discarded; /* bytes skipped while looking for FE (a rescanned byte counts again) */
    uint32_t frames;    /* OCR_EV_FRAME events */
    uint32_t unknown;   /* of which with an id outside the table */
    uint32_t rejects[OCR_REJECT_COUNT]; /* OCR_EV_REJECT events by reason (index 0 unused) */
} ocr_counters;

/* Decoder state: caller-allocated plain data; fields other than `counters` are private. After
 * a rejection the candidate's bytes after its FE are searched again for a frame (a frame that
 * lost a byte swallows the start of the next one, which is then still found). */
typedef struct {
    uint8_t buf[OCR_FRAME_MAX]; /* the candidate frame */
    size_t len;
    uint8_t rescan[OCR_FRAME_MAX]; /* bytes waiting to be searched again */
    size_t rs_at, rs_n;
    bool done;      /* buf holds the last event's frame: start afresh at the next call */
    bool timed_out; /* ocr_decoder_timeout() seen and not yet acted upon */
    ocr_counters counters;
} ocr_decoder;

void ocr_decoder_init(ocr_decoder *d);
/* Drop any partial frame and waiting bytes (counters kept). */
void ocr_decoder_reset(ocr_decoder *d);

/* Feed in[0..n) (any chunking; in may be NULL when n is 0). Stops right after the first event,
 * stored in *ev (OCR_EV_NONE if none), and returns the input bytes consumed. Bytes waiting for
 * a rescan are processed before new input, so loop until OCR_EV_NONE:
 *
 *     for (;;) {
 *         size_t used = ocr_decoder_feed(&d, p, n, &ev);
 *         p += used, n -= used;
 *         if (ev.kind == OCR_EV_NONE)
 *             break;          // n is now 0
 *         handle(&ev);
 *     }
 */
size_t ocr_decoder_feed(ocr_decoder *d, const uint8_t *in, size_t n, ocr_event *ev);

/* The caller's reply timeout expired: a frame in progress is given up (OCR_REJECT_TRUNCATED,
 * reported by the next ocr_decoder_feed(), after which its later bytes are searched again).
 * Harmless when nothing is in progress. */
void ocr_decoder_timeout(ocr_decoder *d);

/* True while a frame is in progress or bytes wait to be searched again. */
bool ocr_decoder_busy(const ocr_decoder *d);

#endif
