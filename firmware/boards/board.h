/* board.h: the board layer's contract, the only hardware interface the application (app/)
 * sees. One implementation per board (boards/<board>/): mps2_an500 and mps2_an385 under
 * QEMU, opencr (STM32F746) on the rig.
 *
 * Two serial channels:
 *  - the Dynamixel bus (half duplex on real hardware: direction pin, bus power switch);
 *  - the host link (full duplex, ASCII lines; see docs/firmware.md section 5).
 * Receive is interrupt driven: the RX ISR only moves bytes from the UART into a static
 * ring buffer (sizes in fw_config.h) and counts overruns; everything else runs in the main
 * loop. Transmit is polled: board_bus_write() switches the bus to transmit, sends, waits
 * until the last stop bit has left the shift register, then switches back to receive, so
 * the servo's reply (after its Return Delay Time) is never talked over.
 *
 * Time: a 1 kHz SysTick; board_millis() wraps after 49 days. Under QEMU SysTicks are
 * dropped when the host is loaded (docs/firmware.md section 4.2), so guest time runs slower than
 * wall time but never faster.
 *
 * No function here may be called from an ISR except board_millis(). Buffers passed in are
 * owned by the caller and only read/written during the call. */
#ifndef CILIUM_BOARD_H
#define CILIUM_BOARD_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

/* Counters kept by the drivers (read with board_counters()). */
typedef struct {
    uint32_t bus_rx_overruns;  /* bytes lost on the bus: ring full or UART overrun */
    uint32_t link_rx_overruns; /* bytes lost on the host link */
    uint32_t bus_rx_bytes;     /* bytes received on the bus */
    uint32_t bus_tx_bytes;     /* bytes sent on the bus */
} board_counters_t;

/* Clocks, SysTick (1 kHz), both UARTs (bus at `bus_baud`, host link at the board's fixed
 * rate), LED, bus power on. Interrupts are enabled on return. */
void board_init(uint32_t bus_baud);

/* The board's name, for the BOOT line ("mps2_an500", "mps2_an385", "opencr"). */
const char *board_name(void);

/* Why the board last reset ("pin", "power-on", "software", "watchdog", ...), or NULL when the
 * board cannot tell (the QEMU boards). OpenCR: from RCC_CSR, read and cleared by board_init
 * (boards/opencr/opencr_reset.h). */
const char *board_reset_cause(void);

/* Milliseconds since board_init (1 kHz SysTick). ISR-safe. */
uint32_t board_millis(void);

/* Sleep until the next interrupt (SysTick at the latest, so at most 1 ms). */
void board_idle(void);

void board_led(bool on);

/* Dynamixel bus. */
void board_bus_set_baud(uint32_t baud);
void board_bus_power(bool on);
/* Send n bytes (blocking; returns when the last bit is on the wire). Bytes already
 * received and not yet read are kept; call board_bus_flush_rx() first to drop them. */
void board_bus_write(const uint8_t *buf, size_t n);
/* Copy up to cap received bytes into buf, without waiting; returns the count. */
size_t board_bus_read(uint8_t *buf, size_t cap);
/* Drop every received byte not yet read. */
void board_bus_flush_rx(void);

/* Host link. */
void board_link_write(const uint8_t *buf, size_t n); /* blocking */
size_t board_link_read(uint8_t *buf, size_t cap);    /* without waiting */

void board_counters(board_counters_t *out);

/* Watchdog: once started it must be kicked at least every timeout_ms or the board resets
 * (OpenCR: the IWDG; QEMU boards: a software watchdog in the SysTick ISR that ends the
 * emulation with exit code BOARD_EXIT_WATCHDOG). It cannot be stopped. */
void board_watchdog_start(uint32_t timeout_ms);
void board_watchdog_kick(void);

/* Exit codes seen by QEMU through semihosting SYS_EXIT_EXTENDED. */
enum {
    BOARD_EXIT_OK = 0,
    BOARD_EXIT_FAILURE = 1,
    BOARD_EXIT_WATCHDOG = 3,
    BOARD_EXIT_FAULT = 4, /* HardFault or another unexpected exception */
};

/* End: on QEMU boards the emulator exits with `code` (semihosting); on hardware, a system
 * reset. Does not return. */
void board_exit(int code) __attribute__((noreturn));

#endif
