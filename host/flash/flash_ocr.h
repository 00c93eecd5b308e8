/* flash_ocr.h: writing an application image into an OpenCR through its ROBOTIS bootloader
 * (common/ocr.h; docs/flashing.md sections 2 and 5), over any byte transport (common/bus.h's
 * bus_transport: a tty through host/bus_host.h, or the emulator in-process in the tests).
 *
 * The sequence: READ_BOARD_NAME (the board must be an OpenCR), READ_VERSION, ERASE of the
 * image's sectors, then the 8 KiB chunks - every chunk but the first, a check of those, the
 * first chunk (the vector table) last, a check of the whole - and JUMP_TO_FW. Each chunk is
 * WRITE_BEGIN, up to 64 WRITE_PACKETs of 128 bytes without replies, WRITE_END (whose packet
 * and byte counts show a lost packet before anything is programmed), WRITE_BLOCK; a chunk is
 * tried twice, then in quarters (recursively, down to one packet), a request that gets no
 * reply up to 3 times. A check is the board's VERIFY checksum and then a read-back of the
 * bytes with READ_BLOCK: the checksum (c = (c ^ b) + b) is blind to a flipped bit whenever
 * that bit of the running sum equals it, so half of all single-bit errors pass it; a
 * bootloader without READ_BLOCK leaves the checksum alone. Because the first word at
 * 0x08040000 stays blank until the very end, a board that loses power or its USB link
 * mid-write stays in the bootloader after the next reset, and the next run repairs it; a
 * failed final VERIFY erases the first sector again for the same reason.
 *
 * Contract: the image is caller-owned and already checked (flash_image.h); its size is a
 * multiple of 16 bytes. Times come from the transport's clock. Messages go into the caller's
 * buffer, naming what failed and what to do; nothing is printed except through the progress
 * callback. */
#ifndef CILIUM_FLASH_OCR_H
#define CILIUM_FLASH_OCR_H

#include "bus.h"

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define FLASH_OCR_CHUNK      8192u
#define FLASH_OCR_TIMEOUT_MS 500u  /* a reply to any request but ERASE */
#define FLASH_OCR_ERASE_MS   4000u /* per 256 KiB sector, plus one FLASH_OCR_TIMEOUT_MS */
#define FLASH_OCR_TRIES      3u

typedef enum {
    FLASH_OK = 0,
    FLASH_E_NO_ANSWER,   /* nothing came back: no bootloader on the port */
    FLASH_E_APP_RUNNING, /* bytes came back but no frame: an application has the port */
    FLASH_E_WRONG_BOARD, /* a bootloader of another board */
    FLASH_E_BOARD,       /* the bootloader reported an error (err code in the message) */
    FLASH_E_VERIFY,      /* the board's checksum differs from the image's */
    FLASH_E_VANISHED,    /* the port failed: the board went away */
    FLASH_E_STOPPED,     /* the board stopped answering in the middle */
    FLASH_E_ARG,         /* the image size is not a multiple of 16 in 16 .. 768 KiB */
} flash_result;

typedef enum {
    FLASH_STAGE_CONNECT,
    FLASH_STAGE_ERASE,
    FLASH_STAGE_WRITE,
    FLASH_STAGE_VERIFY,
    FLASH_STAGE_JUMP,
    FLASH_STAGE_DONE,
} flash_stage;

const char *flash_stage_name(flash_stage s);

typedef struct {
    bool dry_run; /* only READ_BOARD_NAME and READ_VERSION */
    bool no_jump; /* leave the board in the bootloader */
    /* Progress: the stage, bytes written so far and in all (ctx is progress_ctx). */
    void (*progress)(void *ctx, flash_stage stage, size_t done, size_t total);
    void *progress_ctx;
} flash_ocr_opts;

/* What the run learnt, for the report. */
typedef struct {
    char board[17];         /* the board's name */
    uint32_t version;       /* the bootloader's version word */
    uint32_t sum;           /* the image's checksum (ocr_sum) */
    uint32_t retries;       /* requests sent again after a missing or bad reply */
    uint32_t chunk_retries; /* chunks written again */
    uint32_t chunks;
    uint32_t read_back; /* bytes read back with READ_BLOCK and compared (0: the
                           bootloader has no READ_BLOCK; the checksum alone) */
} flash_ocr_report;

/* Flash img[0..size) (size a multiple of 16, at most 768 KiB) at 0x08040000. `port` names the
 * port in messages. FLASH_OK, or the failure with a message in err. */
flash_result flash_ocr_run(const bus_transport *t, const char *port, const uint8_t *img,
                           size_t size, const flash_ocr_opts *o, flash_ocr_report *rep, char *err,
                           size_t errcap);

#endif
