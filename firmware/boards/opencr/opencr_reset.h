/* opencr_reset.h: why the OpenCR's STM32F746 last reset, from the RCC_CSR reset flags
 * (RM0385 section 5.3.21), for the BOOT line and `status` (docs/flashing.md section 7).
 *
 * The flags accumulate until software clears them (RMVF). The ROBOTIS bootloader reads them
 * only for the IWDG flag, and clears them all when it is set - then it stays in the
 * bootloader. So an application that clears the flags at every start (board_init does) and
 * then finds none at all was started by JUMP_TO_FW after a watchdog reset (e.g. by
 * `cilium flash`): "watchdog". The IWDG flag itself reaches the application only behind
 * another bootloader or none.
 *
 * Pure: usable on the host (tests/flash/test_opencr_reset.c). */
#ifndef CILIUM_OPENCR_RESET_H
#define CILIUM_OPENCR_RESET_H

#include <stdint.h>

#define OPENCR_RCC_CSR_RMVF     (1u << 24)
#define OPENCR_RCC_CSR_BORRSTF  (1u << 25)
#define OPENCR_RCC_CSR_PINRSTF  (1u << 26)
#define OPENCR_RCC_CSR_PORRSTF  (1u << 27)
#define OPENCR_RCC_CSR_SFTRSTF  (1u << 28)
#define OPENCR_RCC_CSR_IWDGRSTF (1u << 29)
#define OPENCR_RCC_CSR_WWDGRSTF (1u << 30)
#define OPENCR_RCC_CSR_LPWRRSTF (1u << 31)

/* "watchdog" (IWDG, or no flag: see above), "window-watchdog", "low-power", "power-on"
 * (POR or brown-out), "software" (SYSRESETREQ: board_exit, a fault), "pin" (RESET
 * button). The most telling flag wins: a power-on or software reset also sets PINRSTF. */
const char *opencr_reset_cause(uint32_t csr);

#endif
