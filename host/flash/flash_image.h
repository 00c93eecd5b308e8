/* flash_image.h: loading and checking an OpenCR application image before anything touches the
 * board (docs/flashing.md section 3).
 *
 * An ELF (recognised by its magic) is converted as objcopy -O binary does, from its PT_LOAD
 * segments with file contents, placed at their physical (load) addresses; gaps read 0xFF (the
 * erased value). Every such segment must lie inside the application region 0x08040000 +
 * 768 KiB, and the lowest must start at 0x08040000. Anything else is taken as a raw .bin
 * meant for 0x08040000.
 *
 * Checks on the binary (the vector table's first two words): size 8 .. 768 KiB; the initial
 * stack pointer inside the RAM 0x20000000 + 320 KiB (the top included) and word aligned; the
 * reset vector with the Thumb bit set, inside the region and inside the image.
 *
 * Contract: flash_image_load() allocates img->data (freed by flash_image_free()); on failure
 * it returns -1 with the reason in err (naming the file and what is wrong) and nothing to
 * free. The loaded data is padded with 0xFF to a multiple of FLASH_IMAGE_ALIGN (the
 * bootloader's WRITE_BLOCK rounding, docs/flashing.md section 5); raw_size is the size
 * before padding. */
#ifndef CILIUM_FLASH_IMAGE_H
#define CILIUM_FLASH_IMAGE_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#define FLASH_IMAGE_ALIGN 16u

typedef struct {
    uint8_t *data;
    size_t size;     /* padded */
    size_t raw_size; /* as converted or read */
    bool from_elf;
    uint32_t initial_sp, reset_vector;
} flash_image;

int flash_image_load(const char *path, flash_image *img, char *err, size_t errcap);

/* The checks alone on a binary for 0x08040000 (used by flash_image_load): 0, or -1 with the
 * reason (prefixed by `name`). */
int flash_image_check(const uint8_t *bin, size_t size, const char *name, char *err, size_t errcap);

void flash_image_free(flash_image *img);

#endif
