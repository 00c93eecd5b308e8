/* ocr_boot.h: a virtual OpenCR 1.0 bootloader (the ROBOTIS one at 0x08000000), as the host sees
 * it on the board's USB CDC port, for testing `cilium flash` (docs/flashing.md). Transport-free:
 * the caller moves bytes in (ocr_boot_rx) and out (ocr_boot_tx) and gives the time; the front
 * end on a pty is `cilium mock --board opencr`.
 *
 * Modelled, as the bootloader's sources do it (docs/flashing.md section 5):
 *  - the 768 KiB application region at 0x08040000 (sectors 5-7, 256 KiB each), erased = 0xFF,
 *    programmed as 32-bit words that can only clear bits (a word programmed twice holds the
 *    AND of both values);
 *  - an ACK only when a request's resp = 1, its msg_id echoing the request, the board's own
 *    sequence numbers from 0; unknown ids answered with err 0x0001 whatever resp says;
 *  - READ_VERSION 0x17020800 then 0; READ_BOARD_NAME "OpenCR R1.0"; READ_TAG an empty ACK;
 *  - WRITE_BEGIN resets the counters of the 16 KiB RAM buffer (its bytes are kept);
 *    WRITE_PACKET appends `length` bytes (its addr ignored; a packet that would overflow the
 *    buffer is not stored but still counted); WRITE_END answers the packet count (u16) and
 *    byte count (u32) since WRITE_BEGIN; WRITE_BLOCK programs the buffer at 0x08040000 + addr
 *    as length / 4 words, one more word when (length / 4) % 4 != 0 - so the last length % 4
 *    bytes are dropped when (length / 4) % 4 == 0, and otherwise one word more than length
 *    is programmed, from whatever the buffer holds there; no bounds check on the board (here
 *    a word past the region is err 0x0014);
 *  - ERASE(length): err 0x0018 beyond 768 KiB, else ceil(length / 256 KiB) sectors from 5;
 *  - VERIFY(length, sum): the accumulator of ocr_sum() over the region from its start, answered
 *    in data[0..3], err 0x0019 on a mismatch (a length past the region sums the region only;
 *    the board would read on and fault);
 *  - READ_BLOCK: a READ_PACKET with addr, length (its low byte) and up to 128 bytes of flash;
 *  - JUMP_TO_FW: silence and the application running when the first word is not blank; an ACK
 *    (when resp = 1) and still the bootloader when it is;
 *  - reset: the bootloader stays when the reset came from the IWDG, SW2 is held or the first
 *    word is 0xFFFFFFFF; otherwise the application runs.
 * Faults (ocr_boot_faults): a dropped request, a corrupted reply byte, a slow erase, the board
 * vanishing mid-write (it comes back after a reset with its flash as left), a flash bit that
 * does not program (a verify mismatch), and the application running instead of the
 * bootloader.
 *
 * Contract: an ocr_boot is plain data (about 800 KiB: allocate it statically or on the heap),
 * initialised by ocr_boot_init(); not thread-safe. Times are microseconds on the caller's
 * monotonic clock. */
#ifndef CILIUM_OCR_BOOT_H
#define CILIUM_OCR_BOOT_H

#include "ocr.h"

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

typedef struct {
    uint32_t drop_every;    /* drop[=N]: every Nth request frame is lost (default 97) */
    uint32_t corrupt_every; /* corrupt[=N]: a byte of every Nth reply is flipped (default 7) */
    uint32_t erase_ms;      /* slow-erase[=MS]: an ERASE takes MS (default 1500) */
    uint32_t vanish_after;  /* vanish[=N]: the board is gone after the Nth WRITE_BLOCK (2) */
    int32_t stuck_offset;   /* verify[=OFF]: bit 0x10 of region byte OFF does not program
                               (stays 1; default 256); -1 none */
    bool app;               /* app: the application runs, not the bootloader; it answers
                               each input with a text line */
} ocr_boot_faults;

/* No faults. */
void ocr_boot_faults_none(ocr_boot_faults *f);

/* Parse one fault "NAME[=ARG]" into f: 0, or -1 with the reason in err. */
int ocr_boot_fault_parse(const char *spec, ocr_boot_faults *f, char *err, size_t errcap);

typedef enum {
    OCR_BOOT_LOADER, /* the bootloader answers */
    OCR_BOOT_APP,    /* the application runs (after JUMP_TO_FW or a reset with an image) */
    OCR_BOOT_GONE,   /* vanished (the vanish fault): nothing in, nothing out until a reset */
} ocr_boot_state;

typedef struct {
    uint32_t frames;       /* request frames decoded (dropped ones included) */
    uint32_t dropped;      /* of which lost to the drop fault */
    uint32_t replies;      /* frames sent */
    uint32_t corrupted;    /* of which with a flipped byte */
    uint32_t rejects;      /* candidate frames the decoder rejected */
    uint32_t erases;       /* ERASE requests */
    uint32_t write_blocks; /* WRITE_BLOCK requests */
    uint32_t verifies;     /* VERIFY requests */
    uint32_t jumps;        /* jumps into the application */
    uint32_t unknown;      /* frames with an id outside the table */
} ocr_boot_counters;

#define OCR_BOOT_OUT_CAP 4096u
#define OCR_BOOT_IN_CAP  65536u

typedef struct {
    char name[OCR_ACK_DATA];     /* READ_BOARD_NAME's answer ("OpenCR R1.0"; tests may change it) */
    uint8_t flash[OCR_APP_SIZE]; /* the application region, 0x08040000.. */
    uint8_t block[OCR_BLOCK_MAX];
    uint32_t block_received, block_total; /* bytes since the last WRITE_BLOCK / WRITE_BEGIN */
    uint16_t block_count, block_count_total;
    ocr_boot_state state;
    ocr_boot_faults faults;
    ocr_boot_counters counters;
    ocr_decoder dec;
    uint8_t seq;
    uint64_t busy_until;         /* erasing: input waits until then */
    uint8_t in[OCR_BOOT_IN_CAP]; /* input received while busy */
    size_t in_len;
    uint8_t out[OCR_BOOT_OUT_CAP]; /* replies not yet taken */
    size_t out_len;
    uint64_t out_due; /* out[] leaves no earlier than this */
} ocr_boot;

/* A board fresh from the factory: region erased, the bootloader running (or the application,
 * for the app fault, with an image assumed). */
void ocr_boot_init(ocr_boot *b, const ocr_boot_faults *f);

/* A reset: the flash and the RAM buffer are kept, pending input and output are lost, the
 * vanish fault is spent. The jump condition picks the bootloader or the application. */
void ocr_boot_reset(ocr_boot *b, bool iwdg, bool sw2);

/* Bytes from the host at now_us. Ignored while GONE. */
void ocr_boot_rx(ocr_boot *b, const uint8_t *p, size_t n, uint64_t now_us);

/* Up to cap bytes due for the host at now_us into out; the count. Also processes input that
 * waited for an erase to finish. */
size_t ocr_boot_tx(ocr_boot *b, uint64_t now_us, uint8_t *out, size_t cap);

/* When ocr_boot_tx() next has something to do (UINT64_MAX: nothing until new input). */
uint64_t ocr_boot_next_us(const ocr_boot *b);

/* The region as the CPU reads it, offset 0 = 0x08040000 (0xFF past its end). */
uint8_t ocr_boot_read(const ocr_boot *b, uint32_t offset);

#endif
