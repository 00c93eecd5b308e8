/* flash_image.c: image loading and checks for `cilium flash` (see flash_image.h). ELF files are
 * read with libelf (elfutils). */
#include "flash_image.h"

#include "ocr.h"

#include <errno.h>
#include <fcntl.h>
#include <gelf.h>
#include <libelf.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static uint32_t rd32(const uint8_t *p)
{
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

int flash_image_check(const uint8_t *bin, size_t size, const char *name, char *err, size_t errcap)
{
    if (size < 8) {
        snprintf(err, errcap, "%s: %zu bytes: too short for a vector table (8 bytes at least)",
                 name, size);
        return -1;
    }
    if (size > OCR_APP_SIZE) {
        snprintf(err, errcap,
                 "%s: %zu bytes: larger than the OpenCR application region (%u bytes at "
                 "0x%08X)",
                 name, size, OCR_APP_SIZE, OCR_APP_ADDR);
        return -1;
    }
    uint32_t sp = rd32(bin), rv = rd32(bin + 4);
    if (sp <= OCR_RAM_ADDR || sp > OCR_RAM_ADDR + OCR_RAM_SIZE || sp % 4u) {
        snprintf(err, errcap,
                 "%s: initial stack pointer 0x%08X (first word) is not a word-aligned address "
                 "in the OpenCR's RAM (0x%08X..0x%08X): not a Cortex-M application image",
                 name, (unsigned)sp, OCR_RAM_ADDR, OCR_RAM_ADDR + OCR_RAM_SIZE);
        return -1;
    }
    if (!(rv & 1u)) {
        snprintf(err, errcap,
                 "%s: reset vector 0x%08X (second word) lacks the Thumb bit: a Cortex-M "
                 "image's vectors are odd",
                 name, (unsigned)rv);
        return -1;
    }
    uint32_t entry = rv & ~1u;
    if (entry < OCR_APP_ADDR || entry >= OCR_APP_ADDR + OCR_APP_SIZE) {
        const char *hint = entry < 0x08000000u ? " (an image linked for address 0, e.g. mps2?)"
                           : entry < OCR_APP_ADDR
                               ? " (linked for 0x08000000: it would overwrite the bootloader)"
                               : "";
        snprintf(err, errcap,
                 "%s: reset vector 0x%08X is outside the OpenCR application region "
                 "0x%08X..0x%08X%s: the image must be linked for 0x%08X",
                 name, (unsigned)rv, OCR_APP_ADDR, OCR_APP_ADDR + OCR_APP_SIZE, hint, OCR_APP_ADDR);
        return -1;
    }
    if (entry >= OCR_APP_ADDR + size) {
        snprintf(err, errcap,
                 "%s: reset vector 0x%08X points past the image's end (0x%08X): truncated "
                 "image?",
                 name, (unsigned)rv, (unsigned)(OCR_APP_ADDR + size));
        return -1;
    }
    return 0;
}

/* The PT_LOAD segments with file contents of an ELF, as one binary from 0x08040000. */
static int elf_to_bin(int fd, const char *path, uint8_t **out, size_t *out_size, char *err,
                      size_t errcap)
{
    if (elf_version(EV_CURRENT) == EV_NONE) {
        snprintf(err, errcap, "%s: libelf: %s", path, elf_errmsg(-1));
        return -1;
    }
    Elf *e = elf_begin(fd, ELF_C_READ, NULL);
    if (!e) {
        snprintf(err, errcap, "%s: not a readable ELF file: %s", path, elf_errmsg(-1));
        return -1;
    }
    int rc = -1;
    uint8_t *bin = NULL;
    GElf_Ehdr eh;
    size_t nph = 0;
    if (!gelf_getehdr(e, &eh) || elf_getphdrnum(e, &nph) != 0) {
        snprintf(err, errcap, "%s: bad ELF header: %s", path, elf_errmsg(-1));
        goto done;
    }
    if (gelf_getclass(e) != ELFCLASS32 || eh.e_machine != EM_ARM) {
        snprintf(err, errcap,
                 "%s: an ELF for another machine (class %d, machine %u), not 32-bit "
                 "ARM",
                 path, gelf_getclass(e), (unsigned)eh.e_machine);
        goto done;
    }
    uint64_t lo = UINT64_MAX, hi = 0;
    for (size_t i = 0; i < nph; i++) {
        GElf_Phdr ph;
        if (!gelf_getphdr(e, (int)i, &ph))
            continue;
        if (ph.p_type != PT_LOAD || ph.p_filesz == 0)
            continue;
        uint64_t a = ph.p_paddr, b = ph.p_paddr + ph.p_filesz;
        if (a < OCR_APP_ADDR || b > (uint64_t)OCR_APP_ADDR + OCR_APP_SIZE) {
            snprintf(err, errcap,
                     "%s: a loadable segment at 0x%08llX..0x%08llX lies outside the OpenCR "
                     "application region 0x%08X..0x%08X: the image must be linked for "
                     "0x%08X (firmware/boards/opencr/memory.ld)",
                     path, (unsigned long long)a, (unsigned long long)b, OCR_APP_ADDR,
                     OCR_APP_ADDR + OCR_APP_SIZE, OCR_APP_ADDR);
            goto done;
        }
        lo = a < lo ? a : lo;
        hi = b > hi ? b : hi;
    }
    if (lo == UINT64_MAX) {
        snprintf(err, errcap, "%s: the ELF has no loadable contents", path);
        goto done;
    }
    if (lo != OCR_APP_ADDR) {
        snprintf(err, errcap,
                 "%s: the image starts at 0x%08llX, not at 0x%08X where the bootloader looks "
                 "for the vector table",
                 path, (unsigned long long)lo, OCR_APP_ADDR);
        goto done;
    }
    size_t size = (size_t)(hi - lo);
    bin = malloc(size);
    if (!bin) {
        snprintf(err, errcap, "%s: out of memory", path);
        goto done;
    }
    memset(bin, 0xFF, size);
    for (size_t i = 0; i < nph; i++) {
        GElf_Phdr ph;
        if (!gelf_getphdr(e, (int)i, &ph) || ph.p_type != PT_LOAD || ph.p_filesz == 0)
            continue;
        if (pread(fd, bin + (ph.p_paddr - lo), ph.p_filesz, (off_t)ph.p_offset) !=
            (ssize_t)ph.p_filesz) {
            snprintf(err, errcap, "%s: cannot read a segment: %s", path,
                     errno ? strerror(errno) : "short file");
            goto done;
        }
    }
    *out = bin;
    *out_size = size;
    bin = NULL;
    rc = 0;
done:
    free(bin);
    elf_end(e);
    return rc;
}

int flash_image_load(const char *path, flash_image *img, char *err, size_t errcap)
{
    memset(img, 0, sizeof *img);
    int fd = open(path, O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
        snprintf(err, errcap, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    struct stat st;
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        snprintf(err, errcap, "%s: not a regular file", path);
        close(fd);
        return -1;
    }
    uint8_t magic[4] = { 0 };
    ssize_t m = pread(fd, magic, 4, 0);
    uint8_t *bin = NULL;
    size_t size = 0;
    if (m == 4 && !memcmp(magic, ELFMAG, SELFMAG)) {
        if (elf_to_bin(fd, path, &bin, &size, err, errcap) != 0) {
            close(fd);
            return -1;
        }
        img->from_elf = true;
    } else {
        if (st.st_size > (off_t)OCR_APP_SIZE) {
            snprintf(err, errcap,
                     "%s: %lld bytes: larger than the OpenCR application region (%u bytes at "
                     "0x%08X)",
                     path, (long long)st.st_size, OCR_APP_SIZE, OCR_APP_ADDR);
            close(fd);
            return -1;
        }
        size = (size_t)st.st_size;
        bin = malloc(size ? size : 1);
        if (!bin || (size && pread(fd, bin, size, 0) != (ssize_t)size)) {
            snprintf(err, errcap, "%s: cannot read: %s", path, bin ? strerror(errno) : "no memory");
            free(bin);
            close(fd);
            return -1;
        }
    }
    close(fd);
    if (flash_image_check(bin, size, path, err, errcap) != 0) {
        free(bin);
        return -1;
    }
    size_t padded = (size + FLASH_IMAGE_ALIGN - 1u) / FLASH_IMAGE_ALIGN * FLASH_IMAGE_ALIGN;
    if (padded > OCR_APP_SIZE)
        padded = OCR_APP_SIZE; /* 768 KiB is a multiple of 16 */
    uint8_t *p = realloc(bin, padded);
    if (!p) {
        snprintf(err, errcap, "%s: out of memory", path);
        free(bin);
        return -1;
    }
    memset(p + size, 0xFF, padded - size);
    img->data = p;
    img->size = padded;
    img->raw_size = size;
    img->initial_sp = rd32(p);
    img->reset_vector = rd32(p + 4);
    return 0;
}

void flash_image_free(flash_image *img)
{
    free(img->data);
    img->data = NULL;
    img->size = img->raw_size = 0;
}
