/* opencr_reset.c: the reset cause from RCC_CSR (see opencr_reset.h). */
#include "opencr_reset.h"

const char *opencr_reset_cause(uint32_t csr)
{
    if (csr & OPENCR_RCC_CSR_IWDGRSTF)
        return "watchdog";
    if (csr & OPENCR_RCC_CSR_WWDGRSTF)
        return "window-watchdog";
    if (csr & OPENCR_RCC_CSR_LPWRRSTF)
        return "low-power";
    if (csr & (OPENCR_RCC_CSR_PORRSTF | OPENCR_RCC_CSR_BORRSTF))
        return "power-on";
    if (csr & OPENCR_RCC_CSR_SFTRSTF)
        return "software";
    if (csr & OPENCR_RCC_CSR_PINRSTF)
        return "pin";
    /* No flag: the ROBOTIS bootloader cleared them, which it does after an IWDG reset. */
    return "watchdog";
}
