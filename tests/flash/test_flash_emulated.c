/* test_flash_emulated: `cilium flash`'s upload sequence (host/flash/flash_ocr.h) against the
 * virtual bootloader (sim/ocr_boot.h) in-process, on a virtual clock (so a 1.5 s erase or a
 * 500 ms timeout costs no wall time). The independent truth is the image itself: after a run
 * the emulator's flash cells must equal the padded image byte for byte, and the rest of the
 * region must be erased. Every fault ends in a successful retry or in its own message; an
 * interrupted flash leaves a board that stays in the bootloader and the next run repairs it.
 * The real build/firmware/fw_opencr.bin is flashed when the firmware preset has built it. */
#include "flash_image.h"
#include "flash_ocr.h"
#include "ocr_boot.h"
#include "test.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

static ocr_boot board;

/* A bus_transport onto the emulator with virtual time. */
typedef struct {
    ocr_boot *b;
    uint64_t now;
    uint32_t writes;
} vlink;

static int v_write(void *ctx, const uint8_t *p, size_t n)
{
    vlink *v = ctx;
    if (v->b->state == OCR_BOOT_GONE)
        return -EIO;
    v->now += 10 + n / 64; /* USB full speed: about 1 MB/s */
    v->writes++;
    ocr_boot_rx(v->b, p, n, v->now);
    return 0;
}

static int v_read(void *ctx, uint8_t *buf, size_t cap, size_t *got, uint64_t deadline)
{
    vlink *v = ctx;
    *got = 0;
    for (;;) {
        if (v->b->state == OCR_BOOT_GONE)
            return -EIO;
        *got = ocr_boot_tx(v->b, v->now, buf, cap);
        if (*got)
            return 0;
        uint64_t next = ocr_boot_next_us(v->b);
        if (next > deadline) {
            if (v->now < deadline)
                v->now = deadline;
            return 0;
        }
        v->now = next > v->now ? next : v->now + 1;
    }
}

static int v_flush(void *ctx)
{
    vlink *v = ctx;
    if (v->b->state == OCR_BOOT_GONE)
        return -EIO;
    uint8_t junk[OCR_BOOT_OUT_CAP];
    while (ocr_boot_tx(v->b, v->now, junk, sizeof junk))
        ;
    return 0;
}

static uint64_t v_now(void *ctx)
{
    return ((vlink *)ctx)->now;
}

static vlink link_state;
static bus_transport vt = {
    .ctx = &link_state, .write = v_write, .read = v_read, .flush_input = v_flush, .now_us = v_now
};

static char err[1024];
static flash_ocr_report rep;

static flash_result run(const uint8_t *img, size_t size, bool dry, bool no_jump)
{
    link_state.b = &board;
    flash_ocr_opts o = { .dry_run = dry, .no_jump = no_jump };
    return flash_ocr_run(&vt, "emu", img, size, &o, &rep, err, sizeof err);
}

/* The flash cells equal img[0..size) and the rest of the region is erased. */
static bool flash_is(const uint8_t *img, size_t size)
{
    if (memcmp(board.flash, img, size) != 0)
        return false;
    for (size_t i = size; i < OCR_APP_SIZE; i++)
        if (board.flash[i] != 0xFF)
            return false;
    return true;
}

/* A synthetic application: a valid vector table, then pseudo-random bytes. */
static uint8_t *make_image(size_t size, uint32_t seed)
{
    uint8_t *p = malloc(size);
    for (size_t i = 0; i < size; i++) {
        seed = seed * 1664525u + 1013904223u;
        p[i] = (uint8_t)(seed >> 24);
    }
    uint32_t sp = 0x20050000u, rv = 0x08040201u;
    memcpy(p, &sp, 4);
    memcpy(p + 4, &rv, 4);
    return p;
}

static void test_sizes(void)
{
    size_t sizes[] = { 16, 8192, 8192 + 16, 3 * 8192 + 4096, 300000, OCR_APP_SIZE };
    for (size_t i = 0; i < sizeof sizes / sizeof sizes[0]; i++) {
        uint8_t *img = make_image(sizes[i], (uint32_t)i);
        ocr_boot_init(&board, NULL);
        memset(board.flash, 0x00, sizeof board.flash); /* whatever was there before */
        flash_result r = run(img, sizes[i], false, false);
        CHECK_EQ(r, FLASH_OK);
        if (r != FLASH_OK)
            fprintf(stderr, "    %s\n", err);
        /* Beyond the erased sectors the old contents stay. */
        size_t sectors = (sizes[i] + OCR_SECTOR_SIZE - 1) / OCR_SECTOR_SIZE;
        CHECK(memcmp(board.flash, img, sizes[i]) == 0);
        bool rest_erased = true;
        for (size_t k = sizes[i]; k < sectors * OCR_SECTOR_SIZE; k++)
            rest_erased = rest_erased && board.flash[k] == 0xFF;
        CHECK(rest_erased);
        CHECK_EQ(board.state, OCR_BOOT_APP);
        CHECK_EQ(board.counters.jumps, 1);
        CHECK_EQ(rep.retries, 0);
        CHECK_EQ(rep.sum, ocr_sum(0, img, sizes[i]));
        CHECK_EQ(board.counters.verifies, sizes[i] > 8192 ? 2 : 1);
        free(img);
    }
    /* The bootloader's own rounding would have lost a tail or written past the image: a
     * 8194-byte image written as opencr_ld does (unpadded) loses its last 2 bytes; the 16-byte
     * padding of flash_image_load avoids it (checked above for every size). */
}

/* The real firmware image, loaded and padded like `cilium flash` does. */
static void test_real_image(void)
{
    static const char *path = CILIUM_FW_DIR "/fw_opencr.bin";
    flash_image img;
    char e[512];
    if (flash_image_load(path, &img, e, sizeof e) != 0) {
        printf("fw_opencr.bin not built (%s): real-image case skipped\n", e);
        return;
    }
    CHECK_EQ(img.size % 16, 0);
    CHECK(img.size - img.raw_size < 16);
    ocr_boot_init(&board, NULL);
    CHECK_EQ(run(img.data, img.size, false, false), FLASH_OK);
    CHECK(flash_is(img.data, img.size));
    /* The padding is 0xFF. */
    bool pad = true;
    for (size_t i = img.raw_size; i < img.size; i++)
        pad = pad && board.flash[i] == 0xFF;
    CHECK(pad);
    CHECK_EQ(board.state, OCR_BOOT_APP);
    /* The ELF converts to the same bytes as objcopy's .bin. */
    flash_image elf;
    if (flash_image_load(CILIUM_FW_DIR "/fw_opencr.elf", &elf, e, sizeof e) == 0) {
        CHECK(elf.from_elf);
        CHECK_EQ(elf.raw_size, img.raw_size);
        CHECK(elf.raw_size == img.raw_size && memcmp(elf.data, img.data, img.size) == 0);
        flash_image_free(&elf);
    } else {
        CHECK(!"fw_opencr.elf loads");
        fprintf(stderr, "    %s\n", e);
    }
    flash_image_free(&img);
}

static void test_modes(void)
{
    uint8_t *img = make_image(20000, 7);
    ocr_boot_init(&board, NULL);
    CHECK_EQ(run(img, 20000, true, false), FLASH_OK);
    CHECK_EQ(board.counters.erases, 0);
    CHECK_EQ(board.counters.write_blocks, 0);
    CHECK(strcmp(rep.board, "OpenCR R1.0") == 0);
    CHECK_EQ(rep.version, OCR_BOOT_VERSION);
    CHECK(flash_is(img, 0));
    /* --no-jump: flashed, bootloader still running. */
    CHECK_EQ(run(img, 20000, false, true), FLASH_OK);
    CHECK(flash_is(img, 20000));
    CHECK_EQ(board.state, OCR_BOOT_LOADER);
    CHECK_EQ(board.counters.jumps, 0);
    /* A size the bootloader would round: refused before the port is touched. */
    uint32_t writes = link_state.writes;
    CHECK_EQ(run(img, 20001, false, false), FLASH_E_ARG);
    CHECK_EQ(link_state.writes, writes);
    /* Another board's bootloader is refused before anything is erased. */
    ocr_boot_init(&board, NULL);
    snprintf(board.name, sizeof board.name, "OpenRB-150");
    CHECK_EQ(run(img, 20000, false, false), FLASH_E_WRONG_BOARD);
    CHECK(strstr(err, "OpenRB-150") != NULL);
    CHECK_EQ(board.counters.erases, 0);
    free(img);
}

static void test_faults(void)
{
    uint8_t *img = make_image(5 * 8192 + 1008, 11);
    size_t size = 5 * 8192 + 1008;
    ocr_boot_faults f;

    /* Lost requests and corrupted replies: retried until the flash is right. */
    uint32_t drops[] = { 97, 31, 13 };
    for (size_t i = 0; i < 3; i++) {
        ocr_boot_faults_none(&f);
        f.drop_every = drops[i];
        ocr_boot_init(&board, &f);
        flash_result r = run(img, size, false, false);
        CHECK_EQ(r, FLASH_OK);
        if (r != FLASH_OK)
            fprintf(stderr, "    drop=%u: %s\n", drops[i], err);
        CHECK(flash_is(img, size));
        CHECK(board.counters.dropped > 0);
        CHECK(rep.retries + rep.chunk_retries > 0);
    }
    ocr_boot_faults_none(&f);
    f.corrupt_every = 3;
    ocr_boot_init(&board, &f);
    CHECK_EQ(run(img, size, false, false), FLASH_OK);
    CHECK(flash_is(img, size));
    CHECK(board.counters.corrupted > 0 && rep.retries > 0);

    /* Every request lost: the board stops answering; first word still blank. */
    ocr_boot_faults_none(&f);
    f.drop_every = 1;
    ocr_boot_init(&board, &f);
    CHECK_EQ(run(img, size, false, false), FLASH_E_NO_ANSWER);
    CHECK(strstr(err, "SW2") != NULL);

    /* A slow erase (1.5 s, three times the reply timeout): waited for. */
    ocr_boot_faults_none(&f);
    f.erase_ms = 1500;
    ocr_boot_init(&board, &f);
    CHECK_EQ(run(img, size, false, false), FLASH_OK);
    CHECK(flash_is(img, size));
    CHECK_EQ(rep.retries, 0);
    /* Slower than the erase timeout: the message names the stage. */
    f.erase_ms = FLASH_OCR_TIMEOUT_MS + FLASH_OCR_ERASE_MS + 1000;
    ocr_boot_init(&board, &f);
    CHECK_EQ(run(img, size, false, false), FLASH_E_STOPPED);
    CHECK(strstr(err, "ERASE") != NULL);

    /* The board vanishes mid-write: the message says so; after a reset the bootloader runs
     * (the first word is blank) and the next run repairs the flash. */
    ocr_boot_faults_none(&f);
    f.vanish_after = 3;
    ocr_boot_init(&board, &f);
    CHECK_EQ(run(img, size, false, false), FLASH_E_VANISHED);
    CHECK(strstr(err, "vanished") != NULL && strstr(err, "run cilium flash again") != NULL);
    CHECK_EQ(board.flash[0], 0xFF);
    ocr_boot_reset(&board, false, false);
    CHECK_EQ(board.state, OCR_BOOT_LOADER);
    CHECK_EQ(run(img, size, false, false), FLASH_OK);
    CHECK(flash_is(img, size));
    /* Vanishing on the last block (the vector table): written, not checked. */
    ocr_boot_faults_none(&f);
    f.vanish_after = 6;
    ocr_boot_init(&board, &f);
    CHECK_EQ(run(img, size, false, false), FLASH_E_VANISHED);
    CHECK(strstr(err, "may be in flash") != NULL && strstr(err, "SW2") != NULL);

    /* A flash cell whose bit 4 does not program, in the second chunk: the first check catches
     * it before the vector table is written; in the first chunk: the final check, then the
     * first sector is erased again. Either way the board stays in the bootloader after a
     * reset. Of each, one place where the board's checksum sees the error and one where it
     * is blind and only the read-back finds it. */
    uint8_t *seen = malloc(size);
    for (int chunk = 1; chunk >= 0; chunk--) {
        for (int blind = 0; blind < 2; blind++) {
            int32_t off = -1;
            for (uint32_t i = (uint32_t)chunk * 8192u + 64u; off < 0 && i < size; i++) {
                if (img[i] & 0x10u)
                    continue;
                /* What the check's VERIFY sums: the image, chunk 0 erased in the first
                 * check, with the bad bit as the board holds it. */
                memcpy(seen, img, size);
                if (chunk == 1)
                    memset(seen, 0xFF, 8192);
                uint32_t want = ocr_sum(0, seen, size);
                seen[i] |= 0x10u;
                if ((ocr_sum(0, seen, size) == want) == (blind == 1))
                    off = (int32_t)i;
            }
            CHECK(off >= 0);
            ocr_boot_faults_none(&f);
            f.stuck_offset = off;
            ocr_boot_init(&board, &f);
            CHECK_EQ(run(img, size, false, false), FLASH_E_VERIFY);
            CHECK(strstr(err, "verify failed") != NULL);
            if (!CHECK(strstr(err, blind ? "read back" : "the board's checksum is") != NULL))
                fprintf(stderr, "    %s\n", err);
            CHECK(chunk == 1 || strstr(err, "erased again") != NULL);
            CHECK_EQ(board.flash[0], 0xFF);
            CHECK_EQ(board.counters.jumps, 0);
            ocr_boot_reset(&board, false, false);
            CHECK_EQ(board.state, OCR_BOOT_LOADER);
        }
    }
    free(seen);
    /* A clean run reads every byte back once. */
    ocr_boot_init(&board, NULL);
    CHECK_EQ(run(img, size, false, false), FLASH_OK);
    CHECK_EQ(rep.read_back, size);

    /* The application has the port: it answers text. */
    ocr_boot_faults_none(&f);
    f.app = true;
    ocr_boot_init(&board, &f);
    CHECK_EQ(run(img, size, false, false), FLASH_E_APP_RUNNING);
    CHECK(strstr(err, "application is running") != NULL && strstr(err, "SW2") != NULL);
    /* A silent application (or none): no answer. */
    ocr_boot_init(&board, NULL);
    board.flash[0] = 0;
    ocr_boot_reset(&board, false, false);
    CHECK_EQ(board.state, OCR_BOOT_APP);
    CHECK_EQ(run(img, size, false, false), FLASH_E_NO_ANSWER);
    CHECK(strstr(err, "no answer") != NULL);
    free(img);
}

int main(void)
{
    test_sizes();
    test_real_image();
    test_modes();
    test_faults();
    return test_summary();
}
