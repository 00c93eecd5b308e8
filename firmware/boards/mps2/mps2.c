/* mps2.c: board layer for the Arm MPS2 FPGA images run by QEMU (mps2-an500: Cortex-M7,
 * mps2-an385: Cortex-M3); the same source for both, built with each core's flags.
 *
 * Peripherals (Arm AN385/AN500 application notes; QEMU hw/arm/mps2.c):
 *  - SYSCLK 25 MHz, fixed (no clock tree to set up); SysTick on the processor clock.
 *  - CMSDK APB UART0 at 0x40004000 (RX IRQ 0): the Dynamixel bus (QEMU's first -serial).
 *  - CMSDK APB UART1 at 0x40005000 (RX IRQ 2): the host link (QEMU's second -serial).
 *  - FPGA IO LED0 at 0x40028000 bit 0.
 * The CMSDK UART has a one-byte RX holding register and no shift-register-empty flag; there
 * is no direction pin and no bus power switch, so those are no-ops here. Exit and the
 * software watchdog use semihosting (QEMU -semihosting-config enable=on,target=native). */
#include "../board.h"
#include "../common/cortex_m.h"
#include "../common/board_rx.h"
#include "../common/vectors.h"
#include "../../fw_config.h"

#define MPS2_SYSCLK_HZ 25000000u

/* CMSDK APB UART registers (offsets) and bits. */
#define UART_DATA         0x00u
#define UART_STATE        0x04u
#define UART_CTRL         0x08u
#define UART_INTSTATUS    0x0Cu /* read: status; write 1: clear (INTCLEAR) */
#define UART_BAUDDIV      0x10u
#define UART_STATE_TXFULL (1u << 0)
#define UART_STATE_RXFULL (1u << 1)
#define UART_STATE_RXOVR  (1u << 3)
#define UART_CTRL_TXEN    (1u << 0)
#define UART_CTRL_RXEN    (1u << 1)
#define UART_CTRL_RXINTEN (1u << 3)
#define UART_INT_RX       (1u << 1)

#define UART0_BASE   0x40004000u
#define UART1_BASE   0x40005000u
#define UART0_RX_IRQ 0u
#define UART1_RX_IRQ 2u
#define FPGAIO_LED0  0x40028000u

#define LINK_BAUD 115200u /* nominal: QEMU has no baud timing */

static volatile uint32_t millis;
static volatile uint32_t watchdog_left; /* ms; 0 = not started */
static uint32_t watchdog_period;

static inline volatile uint32_t *uart(uint32_t base, uint32_t off)
{
    return cm_reg(base + off);
}

static void uart_setup(uint32_t base, uint32_t baud)
{
    uint32_t div = MPS2_SYSCLK_HZ / baud;
    *uart(base, UART_CTRL) = 0;
    *uart(base, UART_BAUDDIV) = div < 16u ? 16u : div; /* the CMSDK UART needs >= 16 */
    *uart(base, UART_CTRL) = UART_CTRL_TXEN | UART_CTRL_RXEN | UART_CTRL_RXINTEN;
}

/* RX ISR body: clear the interrupt first, then drain, so a byte arriving during the drain
 * raises it again instead of being stranded in the holding register. */
static void uart_rx_isr(uint32_t base, ring_t *r, volatile uint32_t *overruns)
{
    *uart(base, UART_INTSTATUS) = UART_INT_RX;
    uint32_t state;
    while ((state = *uart(base, UART_STATE)) & UART_STATE_RXFULL) {
        ring_put(r, (uint8_t)*uart(base, UART_DATA));
        if (state & UART_STATE_RXOVR) {
            *uart(base, UART_STATE) = UART_STATE_RXOVR;
            (*overruns)++;
        }
    }
}

void IRQ0_Handler(void)
{
    uart_rx_isr(UART0_BASE, &board_bus_rx, &board_uart_overruns[0]);
}

void IRQ2_Handler(void)
{
    uart_rx_isr(UART1_BASE, &board_link_rx, &board_uart_overruns[1]);
}

void SysTick_Handler(void)
{
    millis++;
    /* Software watchdog: end the emulation when the main loop stopped kicking. */
    uint32_t left = watchdog_left;
    if (left != 0u) {
        if (left == 1u)
            cm_semihost_exit(BOARD_EXIT_WATCHDOG);
        watchdog_left = left - 1u;
    }
}

static void uart_write(uint32_t base, const uint8_t *buf, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        while (*uart(base, UART_STATE) & UART_STATE_TXFULL)
            ;
        *uart(base, UART_DATA) = buf[i];
    }
    /* No transmission-complete flag on the CMSDK UART: the holding register emptying is
     * the closest (under QEMU the byte has then been handed to the chardev). */
    while (*uart(base, UART_STATE) & UART_STATE_TXFULL)
        ;
}

void board_init(uint32_t bus_baud)
{
    board_rx_init();
    uart_setup(UART0_BASE, bus_baud);
    uart_setup(UART1_BASE, LINK_BAUD);
    cm_nvic_enable(UART0_RX_IRQ, 1);
    cm_nvic_enable(UART1_RX_IRQ, 2);
    cm_systick_start(MPS2_SYSCLK_HZ);
    cm_irq_enable();
}

const char *board_reset_cause(void)
{
    return NULL; /* the QEMU machines have no reset flags; their watchdog ends the run */
}

const char *board_name(void)
{
#if defined(BOARD_MPS2_AN500)
    return "mps2_an500";
#else
    return "mps2_an385";
#endif
}

uint32_t board_millis(void)
{
    return millis;
}

void board_idle(void)
{
    cm_wfi();
}

void board_led(bool on)
{
    *cm_reg(FPGAIO_LED0) = on ? 1u : 0u;
}

void board_bus_set_baud(uint32_t baud)
{
    uart_setup(UART0_BASE, baud);
}

void board_bus_power(bool on)
{
    (void)on; /* no power switch on mps2 */
}

void board_bus_write(const uint8_t *buf, size_t n)
{
    /* Direction pin: none here (QEMU's UART is full duplex). */
    uart_write(UART0_BASE, buf, n);
    board_bus_tx_total += (uint32_t)n;
}

void board_link_write(const uint8_t *buf, size_t n)
{
    uart_write(UART1_BASE, buf, n);
}

void board_watchdog_start(uint32_t timeout_ms)
{
    watchdog_period = timeout_ms + 1u; /* +1: expiry is at the transition to 1 */
    watchdog_left = watchdog_period;
}

void board_watchdog_kick(void)
{
    if (watchdog_period != 0u)
        watchdog_left = watchdog_period;
}

void board_exit(int code)
{
    cm_semihost_exit(code);
}
