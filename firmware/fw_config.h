/* fw_config.h: compile-time sizes and defaults of the firmware. Every buffer in the firmware
 * is static and sized here (no malloc anywhere). Times in milliseconds. */
#ifndef CILIUM_FW_CONFIG_H
#define CILIUM_FW_CONFIG_H

/* Receive rings filled by the UART ISRs; powers of two. 4 KiB on the bus: a 256 B ring
 * overflowed once in 40 QEMU runs under a burst (docs/firmware.md section 4.3). */
#define FW_BUS_RX_RING  4096u
#define FW_LINK_RX_RING 1024u

/* Largest Dynamixel packet the firmware builds or accepts (header through CRC). The
 * firmware's own transactions need < 32 B; the margin covers a stuffed status packet. */
#define FW_DXL_PACKET_MAX 128u

/* Longest host-link command line (without the newline); longer lines are rejected whole. */
#define FW_LINE_MAX 120u
/* Longest line the firmware sends (STOPPED/COUNTERS with every counter is about 190). */
#define FW_OUT_LINE_MAX 256u

/* Defaults (changeable on the host link; see docs/firmware.md section 5.2). */
#define FW_DEFAULT_ID       1u
#define FW_DEFAULT_BAUD     57600u
#define FW_DEFAULT_DT_MS    10u   /* control period: 100 Hz */
#define FW_DEFAULT_STOP_MS  500u  /* ramp to centre on stop */
#define FW_BRINGUP_RETRY_MS 1000u /* between attempts; each pings 1 + FW_BUS_RETRIES times */
#define FW_CRC_BUDGET       8u    /* CRC errors tolerated in a run before it is stopped */

/* Margin added to the bus layer's timeout (which it computes from baud rate, packet sizes and
 * return delay). Under QEMU the "servo" is a host process behind a socket: 50 ms was enough on
 * a loaded host in docs/firmware.md section 4.2, but one timeout was seen here with 50 ms while two
 * sanitizer builds ran, so 100 ms. On the rig the servo is on a UART: the bus default, 3 ms. */
#if defined(BOARD_OPENCR)
#define FW_BUS_TIMEOUT_MS 3u
#else
#define FW_BUS_TIMEOUT_MS 100u
#endif
#define FW_BUS_RETRIES 2u

/* Watchdog: generous against a 10 ms loop, short against a hang. It is fed before every bus
 * transaction, each bounded by (1 + FW_BUS_RETRIES) timeouts (< 350 ms under QEMU). */
#define FW_WATCHDOG_MS 500u

#endif
