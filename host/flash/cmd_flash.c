/* cmd_flash.c: `cilium flash` (see cmd_flash.h). */
#include "cmd_flash.h"

#include "bus_host.h"
#include "flash_image.h"
#include "flash_ocr.h"
#include "ocr.h"

#include <errno.h>
#include <getopt.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>
#include <unistd.h>

extern char **environ;

static void usage(FILE *f)
{
    fprintf(f,
            "usage: cilium flash --port PORT [--board opencr] [--dry-run] [--no-jump] IMAGE\n"
            "       cilium flash --via dfu [--board opencr] [--dry-run] IMAGE\n"
            "\n"
            "Write the controller firmware into an OpenCR at 0x08040000.\n"
            "  IMAGE          build/firmware/fw_opencr.elf or .bin (an ELF is converted);\n"
            "                 checked first: vector table, addresses, size\n"
            "  --port PORT    the board's USB port (e.g. /dev/ttyACM0) in its bootloader:\n"
            "                 hold SW2 and press RESET (the LED then blinks fast)\n"
            "  --board NAME   the board (only opencr)\n"
            "  --via ROUTE    bootloader (default): the ROBOTIS bootloader's protocol on PORT;\n"
            "                 dfu: the STM32 ROM DFU loader with dfu-util (BOOT0 held at reset)\n"
            "  --dry-run      check the image and ask the board its name and version; write\n"
            "                 nothing (without --port: the image checks alone; dfu: print\n"
            "                 the dfu-util command)\n"
            "  --no-jump      stay in the bootloader afterwards (the image starts at RESET)\n"
            "Exit status: 0 flashed, 1 the flash failed, 2 bad usage or image.\n");
}

/* ---- Progress ---- */

typedef struct {
    bool tty;
    flash_stage last;
    int last_pct;
} bar;

static void on_progress(void *ctx, flash_stage s, size_t done, size_t total)
{
    bar *b = ctx;
    int pct = total ? (int)(100.0 * (double)done / (double)total) : 100;
    if (b->tty) {
        const int width = 40;
        int fill = pct * width / 100;
        fprintf(stderr, "\r%-7s [", flash_stage_name(s));
        for (int i = 0; i < width; i++)
            fputc(i < fill ? '#' : ' ', stderr);
        fprintf(stderr, "] %3d%% %zu/%zu B", pct, done, total);
        if (s == FLASH_STAGE_DONE)
            fputc('\n', stderr);
        fflush(stderr);
    } else if (s != b->last || (s == FLASH_STAGE_WRITE && pct / 25 != b->last_pct / 25)) {
        if (s == FLASH_STAGE_WRITE)
            fprintf(stderr, "cilium flash: write %3d%% (%zu/%zu bytes)\n", pct, done, total);
        else
            fprintf(stderr, "cilium flash: %s\n", flash_stage_name(s));
    }
    b->last = s;
    b->last_pct = pct;
}

/* ---- The dfu-util route ---- */

static int via_dfu(const flash_image *img, const char *path, bool dry_run)
{
    /* dfu-util writes raw bytes: an ELF goes through a temporary .bin. */
    char tmp[] = "/tmp/cilium-flash-XXXXXX";
    const char *bin_path = path;
    if (img->from_elf) {
        int fd = mkstemp(tmp);
        if (fd < 0 || write(fd, img->data, img->raw_size) != (ssize_t)img->raw_size) {
            fprintf(stderr, "cilium flash: cannot write a temporary .bin: %s\n", strerror(errno));
            if (fd >= 0) {
                close(fd);
                unlink(tmp);
            }
            return 1;
        }
        close(fd);
        bin_path = tmp;
    }
    char *args[] = { "dfu-util",         "-d", "0483:df11",      "-a", "0", "-s",
                     "0x08040000:leave", "-D", (char *)bin_path, NULL };
    if (dry_run) {
        printf("would run:");
        for (int i = 0; args[i]; i++)
            printf(" %s", args[i] == bin_path ? path : args[i]);
        printf("\n");
        if (img->from_elf)
            unlink(tmp);
        return 0;
    }
    fprintf(stderr, "cilium flash: running dfu-util (the board must be in the STM32 ROM DFU "
                    "loader, USB 0483:df11)\n");
    pid_t pid;
    int rc = posix_spawnp(&pid, "dfu-util", NULL, NULL, args, environ);
    if (rc != 0) {
        fprintf(stderr, "cilium flash: cannot run dfu-util: %s (Debian package dfu-util)\n",
                strerror(rc));
        if (img->from_elf)
            unlink(tmp);
        return 1;
    }
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR)
        ;
    if (img->from_elf)
        unlink(tmp);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        fprintf(stderr,
                "cilium flash: dfu-util failed (%s %d). Is the board in the ROM DFU loader? "
                "Hold BOOT0 (the OpenCR's BOOT button) while pressing RESET; `lsusb` then "
                "shows 0483:df11\n",
                WIFEXITED(status) ? "exit status" : "signal",
                WIFEXITED(status) ? WEXITSTATUS(status) : WTERMSIG(status));
        return 1;
    }
    fprintf(stderr, "cilium flash: done; the ROBOTIS bootloader starts the image at the next "
                    "reset\n");
    return 0;
}

/* ---- The bootloader route ---- */

static int via_bootloader(const flash_image *img, const char *port, bool dry_run, bool no_jump)
{
    char err[1024];
    bus_host *h = bus_host_open(port, 115200, err, sizeof err);
    if (!h) {
        fprintf(stderr,
                "cilium flash: no board on %s: %s. Is the OpenCR plugged in, in its "
                "bootloader? The cilium firmware has no USB port of its own: hold SW2 and "
                "press RESET, and the bootloader's port (USB 0483:5740, usually /dev/ttyACM0) "
                "appears; `cilium ports` lists the serial ports\n",
                port, err);
        return 1;
    }
    signal(SIGPIPE, SIG_IGN);
    bar b = { .tty = isatty(STDERR_FILENO) != 0, .last = (flash_stage)-1, .last_pct = -1 };
    flash_ocr_opts o = {
        .dry_run = dry_run, .no_jump = no_jump, .progress = on_progress, .progress_ctx = &b
    };
    flash_ocr_report rep;
    flash_result r =
        flash_ocr_run(&h->transport, port, img->data, img->size, &o, &rep, err, sizeof err);
    bus_host_close(h);
    if (b.tty && r != FLASH_OK)
        fputc('\n', stderr);
    if (r != FLASH_OK) {
        fprintf(stderr, "cilium flash: %s\n", err);
        return 1;
    }
    printf("board: %s, bootloader version 0x%08X\n", rep.board, (unsigned)rep.version);
    if (dry_run) {
        printf("dry run: would erase %u sector(s) and write %zu bytes (%zu padded to %u) in %u "
               "chunks, checksum 0x%08X\n",
               (unsigned)((img->size + OCR_SECTOR_SIZE - 1) / OCR_SECTOR_SIZE), img->size,
               img->raw_size, FLASH_IMAGE_ALIGN, (unsigned)rep.chunks, (unsigned)rep.sum);
        return 0;
    }
    printf("flashed %zu bytes at 0x%08X (checksum 0x%08X verified by the board; %u requests "
           "and %u chunks sent again)\n",
           img->size, OCR_APP_ADDR, (unsigned)rep.sum, (unsigned)rep.retries,
           (unsigned)rep.chunk_retries);
    printf(no_jump ? "the bootloader keeps running: press RESET to start the image\n"
                   : "the application is started\n");
    return 0;
}

int cmd_flash(int argc, char **argv)
{
    static const struct option opts[] = {
        { "port", required_argument, NULL, 'p' },
        { "board", required_argument, NULL, 'b' },
        { "via", required_argument, NULL, 'v' },
        { "dry-run", no_argument, NULL, 'n' },
        { "no-jump", no_argument, NULL, 'j' },
        { "help", no_argument, NULL, 'h' },
        { NULL, 0, NULL, 0 },
    };
    const char *port = NULL, *board = "opencr", *via = "bootloader";
    bool dry_run = false, no_jump = false;
    optind = 1;
    int c;
    while ((c = getopt_long(argc, argv, "h", opts, NULL)) != -1) {
        switch (c) {
        case 'p':
            port = optarg;
            break;
        case 'b':
            board = optarg;
            break;
        case 'v':
            via = optarg;
            break;
        case 'n':
            dry_run = true;
            break;
        case 'j':
            no_jump = true;
            break;
        case 'h':
            usage(stdout);
            return 0;
        default:
            usage(stderr);
            return 2;
        }
    }
    if (strcmp(board, "opencr") != 0) {
        fprintf(stderr,
                "cilium flash: --board %s: only opencr can be flashed (OpenRB-150: "
                "bossac --offset=0x2000, see docs/flashing.md)\n",
                board);
        return 2;
    }
    bool dfu = !strcmp(via, "dfu");
    if (!dfu && strcmp(via, "bootloader") != 0) {
        fprintf(stderr, "cilium flash: --via %s: bootloader or dfu\n", via);
        return 2;
    }
    if (optind + 1 != argc) {
        fprintf(stderr, "cilium flash: %s\n", optind >= argc ? "no IMAGE given" : "one IMAGE only");
        usage(stderr);
        return 2;
    }
    if (!dfu && !port && !dry_run) {
        fprintf(stderr, "cilium flash: --port PORT is needed (the OpenCR's USB port, e.g. "
                        "/dev/ttyACM0; `cilium ports` lists them), or --via dfu\n");
        return 2;
    }
    if (dfu && port)
        fprintf(stderr,
                "cilium flash: --via dfu finds the board by its USB ID; --port %s is "
                "not used\n",
                port);
    if (dfu && no_jump) {
        fprintf(stderr, "cilium flash: --no-jump is for the bootloader route\n");
        return 2;
    }
    const char *path = argv[optind];
    flash_image img;
    char err[1024];
    if (flash_image_load(path, &img, err, sizeof err) != 0) {
        fprintf(stderr, "cilium flash: %s\n", err);
        return 2;
    }
    fprintf(stderr, "cilium flash: %s: %zu bytes%s, stack 0x%08X, reset 0x%08X\n", path,
            img.raw_size, img.from_elf ? " (from the ELF)" : "", (unsigned)img.initial_sp,
            (unsigned)img.reset_vector);
    int rc;
    if (!dfu && !port) {
        /* --dry-run without a port: the image checks alone. */
        printf("image OK: %zu bytes for 0x%08X (%zu padded to %u), checksum 0x%08X; no port "
               "given, the board was not asked\n",
               img.raw_size, OCR_APP_ADDR, img.size, FLASH_IMAGE_ALIGN,
               (unsigned)ocr_sum(0, img.data, img.size));
        rc = 0;
    } else {
        rc = dfu ? via_dfu(&img, path, dry_run) : via_bootloader(&img, port, dry_run, no_jump);
    }
    flash_image_free(&img);
    return rc;
}
