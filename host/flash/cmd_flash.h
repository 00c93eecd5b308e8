/* cmd_flash.h: `cilium flash`, writing the controller's firmware into an OpenCR
 * (docs/flashing.md):
 *   cilium flash --port PORT [--board opencr] [--dry-run] [--no-jump] IMAGE
 *       through the ROBOTIS bootloader's own protocol on the board's USB port (flash_ocr.h),
 *       PORT opened as the bus transports open a port (host/bus_host.h: libserialport for a
 *       real tty, termios for a pty);
 *   cilium flash --via dfu [--dry-run] IMAGE
 *       through the STM32 ROM DFU loader with dfu-util (found on PATH).
 * IMAGE is an ELF (converted) or a raw .bin for 0x08040000, checked first (flash_image.h).
 * Exit status: 0 flashed, 1 the flash failed (the message says what to do), 2 bad usage or an
 * image that is not an OpenCR application.
 *
 * `cilium mock --board opencr` (flash_mock_board()) is the virtual bootloader on a pty
 * (sim/ocr_boot.h) that the tests flash. */
#ifndef CILIUM_CMD_FLASH_H
#define CILIUM_CMD_FLASH_H

/* Run `cilium flash ...`; argv[0] is "flash". */
int cmd_flash(int argc, char **argv);

/* Run `cilium mock --board NAME ...` (argv[0] is "mock"): the boards' bootloaders. */
int flash_mock_board(int argc, char **argv);

#endif
