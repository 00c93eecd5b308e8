/* stage1.c: a first-stage image for QEMU's mps2 boards that enters the application the way the
 * OpenCR's ROBOTIS bootloader does (docs/flashing.md section 6), for the hand-off test
 * (tests/flash/test_handoff.py). The application (fw_handoff_app_<board>.elf) is linked at
 * HANDOFF_APP_BASE, as an OpenCR application sits at 0x08040000 above the bootloader.
 *
 * What it does, in the bootloader's order:
 *  1. fills the application's RAM with 0xA5 (a bootloader leaves its data behind);
 *  2. starts SysTick at 1 kHz and enables the UART0 receive interrupt, enables interrupts and
 *     lets a few ticks run (the bootloader's own timebase and USB);
 *  3. sets VTOR to the application's vector table;
 *  4. HANDOFF_LIVE: with interrupts still enabled, pends SysTick and the UART0 interrupt: the
 *     application's handlers run now, before its reset handler (what happens when a tick
 *     falls between the bootloader's VTOR write and its jump);
 *     otherwise: masks SysTick with BASEPRI (SysTick at the lowest priority), pends SysTick
 *     and the UART0 interrupt, so both are still pending when the application starts, with
 *     PRIMASK clear and SysTick running;
 *  5. loads MSP from the application's first word and jumps to its reset vector. */
#include "cortex_m.h"

#include <stdint.h>

#ifndef HANDOFF_APP_BASE
#define HANDOFF_APP_BASE 0x00040000u
#endif
#define SCB_ICSR           0xE000ED04u
#define SCB_ICSR_PENDSTSET (1u << 26)
#define SCB_VTOR           0xE000ED08u
#define SCB_SHPR3          0xE000ED20u
#define NVIC_ISPR0         0xE000E200u
#define MPS2_SYSCLK_HZ     25000000u
/* The application's RAM that stage 1 fills: everything below stage 1's own 32 KiB. */
#define APP_RAM_START 0x20000000u
#define APP_RAM_END   0x20038000u

extern uint32_t _estack[];
void Reset_Handler(void);
void SysTick_Handler(void);
void Default_Handler(void);

static volatile uint32_t ticks;

void SysTick_Handler(void)
{
    ticks++;
}

void Default_Handler(void) {}

typedef void (*vector_t)(void);
__attribute__((section(".isr_vector"), used)) static const vector_t vectors[16 + 8] = {
    (vector_t)(uintptr_t)_estack,
    Reset_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    0,
    0,
    0,
    0,
    Default_Handler,
    Default_Handler,
    0,
    Default_Handler,
    SysTick_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
};

__attribute__((noreturn)) static void jump(uint32_t sp, uint32_t pc)
{
    __asm volatile("msr msp, %0\n"
                   "bx %1\n" ::"r"(sp),
                   "r"(pc)
                   : "memory");
    __builtin_unreachable();
}

void Reset_Handler(void)
{
    ticks = 0;
    for (uint32_t a = APP_RAM_START; a < APP_RAM_END; a += 4)
        *cm_reg(a) = 0xA5A5A5A5u;
    cm_systick_start(MPS2_SYSCLK_HZ);
    cm_nvic_enable(0, 0);
    cm_irq_enable();
    while (ticks < 3u)
        cm_wfi();

    const uint32_t *app = (const uint32_t *)(uintptr_t)HANDOFF_APP_BASE;
    *cm_reg(SCB_VTOR) = HANDOFF_APP_BASE;
    cm_dsb();
#if HANDOFF_LIVE
    /* Taken at once, through the application's vector table. */
    *cm_reg(SCB_ICSR) = SCB_ICSR_PENDSTSET;
    *cm_reg(NVIC_ISPR0) = 1u;
    cm_dsb();
    __asm volatile("isb" ::: "memory");
#else
    /* SysTick at the lowest priority, masked by BASEPRI; both left pending. */
    *cm_reg(SCB_SHPR3) |= 0xFFu << 24;
    __asm volatile("msr basepri, %0" ::"r"(0x80u) : "memory");
    *cm_reg(SCB_ICSR) = SCB_ICSR_PENDSTSET;
    *cm_reg(NVIC_ISPR0) = 1u;
    cm_dsb();
#endif
    jump(app[0], app[1]);
}
