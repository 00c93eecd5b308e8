/* test_opencr_reset: the OpenCR's reset cause (firmware/boards/opencr/opencr_reset.h), compiled
 * for the host, against RM0385's RCC_CSR: its value after a power-on reset is 0x0E000000
 * (BORRSTF, PINRSTF, PORRSTF); a software or watchdog reset also pulls NRST, so PINRSTF comes
 * with them; the ROBOTIS bootloader clears every flag after an IWDG reset. */
#include "opencr_reset.h"
#include "test.h"

#include <string.h>

static int is(uint32_t csr, const char *want)
{
    const char *got = opencr_reset_cause(csr);
    int ok = CHECK(strcmp(got, want) == 0);
    if (!ok)
        fprintf(stderr, "    0x%08X: %s, expected %s\n", (unsigned)csr, got, want);
    return ok;
}

int main(void)
{
    is(0x0E000000u, "power-on"); /* RM0385's reset value */
    is(OPENCR_RCC_CSR_PINRSTF, "pin");
    is(OPENCR_RCC_CSR_SFTRSTF | OPENCR_RCC_CSR_PINRSTF, "software");
    is(OPENCR_RCC_CSR_IWDGRSTF | OPENCR_RCC_CSR_PINRSTF, "watchdog");
    is(OPENCR_RCC_CSR_IWDGRSTF | OPENCR_RCC_CSR_PORRSTF, "watchdog");
    is(OPENCR_RCC_CSR_WWDGRSTF | OPENCR_RCC_CSR_PINRSTF, "window-watchdog");
    is(OPENCR_RCC_CSR_LPWRRSTF | OPENCR_RCC_CSR_PINRSTF, "low-power");
    is(OPENCR_RCC_CSR_BORRSTF | OPENCR_RCC_CSR_PINRSTF, "power-on");
    /* Flags cleared by the bootloader (IWDG), then JUMP_TO_FW; RMVF and the low bits (LSI
     * on/ready) are not reset flags. */
    is(0, "watchdog");
    is(0x00000003u, "watchdog");
    is(OPENCR_RCC_CSR_PINRSTF | 0x3u, "pin");
    return test_summary();
}
