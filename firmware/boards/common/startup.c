/* startup.c: vector table and reset handler, the same for every Cortex-M board. Reset masks
 * interrupts and stops what a bootloader may have left running (SysTick, external interrupts,
 * a pending SysTick or PendSV, a BASEPRI mask; tests/flash/test_handoff.py), copies .data from
 * flash, zeroes .bss, enables the FPU when the build uses one, points VTOR at this table (the
 * OpenCR bootloader leaves it at its own) and calls main(). Symbols come
 * from boards/common/sections.ld. */
#include "vectors.h"

#include "../board.h"
#include "contract.h"
#include "cortex_m.h"

#include <stdint.h>
#include <string.h>

extern uint32_t _sidata[], _sdata[], _edata[], _sbss[], _ebss[], _estack[];
int main(void);

/* Any exception a board did not claim: end the run (QEMU exits with BOARD_EXIT_FAULT, so a
 * fault fails a test at once; hardware resets). */
static void default_handler(void)
{
    board_exit(BOARD_EXIT_FAULT);
}

#define WEAK_DEFAULT __attribute__((weak, alias("default_handler")))
void NMI_Handler(void) WEAK_DEFAULT;
void HardFault_Handler(void) WEAK_DEFAULT;
void MemManage_Handler(void) WEAK_DEFAULT;
void BusFault_Handler(void) WEAK_DEFAULT;
void UsageFault_Handler(void) WEAK_DEFAULT;
void SVC_Handler(void) WEAK_DEFAULT;
void DebugMon_Handler(void) WEAK_DEFAULT;
void PendSV_Handler(void) WEAK_DEFAULT;
void SysTick_Handler(void) WEAK_DEFAULT;
#define VECTORS_X(n) void IRQ##n##_Handler(void) WEAK_DEFAULT;
VECTORS_ALL_IRQS
#undef VECTORS_X

typedef void (*vector_t)(void);

__attribute__((section(".isr_vector"), used)) static const vector_t vector_table[] = {
    (vector_t)(uintptr_t)_estack,
    Reset_Handler,
    NMI_Handler,
    HardFault_Handler,
    MemManage_Handler,
    BusFault_Handler,
    UsageFault_Handler,
    0,
    0,
    0,
    0,
    SVC_Handler,
    DebugMon_Handler,
    0,
    PendSV_Handler,
    SysTick_Handler,
#define VECTORS_X(n) IRQ##n##_Handler,
    VECTORS_ALL_IRQS
#undef VECTORS_X
};

_Static_assert(sizeof vector_table / sizeof vector_table[0] == 16 + VECTORS_IRQ_COUNT,
               "vector table size");

#define CM_SCB_VTOR           0xE000ED08u
#define CM_SCB_ICSR           0xE000ED04u
#define CM_SCB_ICSR_PENDSTCLR (1u << 25)
#define CM_SCB_ICSR_PENDSVCLR (1u << 27)

void Reset_Handler(void)
{
    /* A bootloader may jump here with interrupts live (OpenCR's runs USB and SysTick):
     * mask them until board_init() has set up its own. */
    cm_irq_disable();
    cm_quiesce();
    /* A SysTick or PendSV left pending by the bootloader's timebase would fire as soon as
     * board_init() enables interrupts; stopping SysTick does not clear it. */
    *cm_reg(CM_SCB_ICSR) = CM_SCB_ICSR_PENDSTCLR | CM_SCB_ICSR_PENDSVCLR;
#if defined(__ARM_ARCH_7M__) || defined(__ARM_ARCH_7EM__)
    /* A BASEPRI left set masks SysTick for good: board_millis() would never advance (the
     * hand-off test's masked variant froze at 0 ms without this). ARMv6-M has no BASEPRI. */
    __asm volatile("msr basepri, %0" ::"r"(0u) : "memory");
#endif
    /* .data: initial values from flash; .bss: zero. */
    size_t data_bytes = (size_t)((uintptr_t)_edata - (uintptr_t)_sdata);
    memcpy(_sdata, _sidata, data_bytes);
    memset(_sbss, 0, (size_t)((uintptr_t)_ebss - (uintptr_t)_sbss));

#if defined(__ARM_FP)
    /* Full access to CP10 and CP11 before any floating-point instruction runs. */
    *cm_reg(CM_SCB_CPACR) |= 0xFu << 20;
    cm_dsb();
    __asm volatile("isb" ::: "memory");
#endif
    *cm_reg(CM_SCB_VTOR) = (uint32_t)(uintptr_t)vector_table;
    cm_dsb();

    int rc = main();
    board_exit(rc);
}

/* The firmware's contract hook (common/contract.h): a broken contract is a fault, like an
 * unexpected exception (a QEMU test fails at once; a board resets, the servo's torque off). */
void contract_failed(const char *file, int line, const char *cond)
{
    (void)file;
    (void)line;
    (void)cond;
    board_exit(BOARD_EXIT_FAULT);
}
