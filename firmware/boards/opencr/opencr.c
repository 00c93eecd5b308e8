/* opencr.c: board layer for the ROBOTIS OpenCR 1.0 (STM32F746ZG, Cortex-M7), the rig's
 * controller. Compile-only here: it has never run on a board in this project (no hardware,
 * and QEMU 7.2 has no STM32F7 model). Register names as in ST RM0385.
 *
 *  - Clock: HSE 25 MHz -> PLL (M 25, N 432, P 2) -> SYSCLK 216 MHz with over-drive, flash
 *    7 wait states; APB1 54 MHz, APB2 108 MHz. If HSE or the PLL does not start within a
 *    bounded wait, the board stays on HSI 16 MHz and computes its dividers from that.
 *  - Dynamixel TTL: USART3 on PC10 (TX) / PC11 (RX), AF7, IRQ 39 (Arduino Serial3). The
 *    direction buffer is driven by PC9 (high = transmit; OpenCR drv_dxl.c) and the DXL power
 *    FET by PF15 (high = on; BDPIN_DXL_PWR_EN, Arduino pin 32).
 *  - Host link: USART6 on PC6 (TX) / PC7 (RX), AF8, IRQ 71: the Arduino header's D1/D0
 *    (Serial1), at 1 Mbit/s 8N1 through a 3.3 V USB-serial adapter (FTDI, CP210x). (OpenCR's own
 * USB port is a CDC device; a USB stack is out of scope.)
 *  - LED: PG12 (USER LED 1, active low).
 *  - Watchdog: IWDG on the 32 kHz LSI. board_exit() resets (SCB AIRCR). */
#include "../board.h"
#include "opencr_reset.h"
#include "../common/cortex_m.h"
#include "../common/board_rx.h"
#include "../common/vectors.h"
#include "../../fw_config.h"

/* RCC, PWR, FLASH (RM0385 section 5, 4, 3). */
#define RCC_BASE            0x40023800u
#define RCC_CR              (RCC_BASE + 0x00u)
#define RCC_PLLCFGR         (RCC_BASE + 0x04u)
#define RCC_CFGR            (RCC_BASE + 0x08u)
#define RCC_AHB1ENR         (RCC_BASE + 0x30u)
#define RCC_APB1ENR         (RCC_BASE + 0x40u)
#define RCC_APB2ENR         (RCC_BASE + 0x44u)
#define RCC_CSR             (RCC_BASE + 0x74u)
#define RCC_CR_HSEON        (1u << 16)
#define RCC_CR_HSERDY       (1u << 17)
#define RCC_CR_PLLON        (1u << 24)
#define RCC_CR_PLLRDY       (1u << 25)
#define RCC_PLLCFGR_SRC_HSE (1u << 22)
#define RCC_CFGR_SW_PLL     2u
#define RCC_CFGR_SWS_HSI    (0u << 2)
#define RCC_CFGR_SWS_MASK   (3u << 2)
#define RCC_CFGR_SWS_PLL    (2u << 2)
#define RCC_CFGR_PPRE1_DIV4 (5u << 10)
#define RCC_CFGR_PPRE2_DIV2 (4u << 13)
#define RCC_AHB1ENR_GPIOC   (1u << 2)
#define RCC_AHB1ENR_GPIOF   (1u << 5)
#define RCC_AHB1ENR_GPIOG   (1u << 6)
#define RCC_APB1ENR_USART3  (1u << 18)
#define RCC_APB1ENR_PWR     (1u << 28)
#define RCC_APB2ENR_USART6  (1u << 5)

#define PWR_CR1            0x40007000u
#define PWR_CSR1           0x40007004u
#define PWR_CR1_VOS_SCALE1 (3u << 14)
#define PWR_CR1_ODEN       (1u << 16)
#define PWR_CR1_ODSWEN     (1u << 17)
#define PWR_CSR1_ODRDY     (1u << 16)
#define PWR_CSR1_ODSWRDY   (1u << 17)

#define FLASH_ACR             0x40023C00u
#define FLASH_ACR_LATENCY_7WS 7u
#define FLASH_ACR_PRFTEN      (1u << 8)
#define FLASH_ACR_ARTEN       (1u << 9)

/* GPIO (RM0385 section 6). */
#define GPIOC_BASE    0x40020800u
#define GPIOF_BASE    0x40021400u
#define GPIOG_BASE    0x40021800u
#define GPIO_MODER    0x00u
#define GPIO_OSPEEDR  0x08u
#define GPIO_PUPDR    0x0Cu
#define GPIO_BSRR     0x18u
#define GPIO_AFRL     0x20u
#define GPIO_AFRH     0x24u
#define GPIO_MODE_OUT 1u
#define GPIO_MODE_AF  2u

/* USART v2 (RM0385 section 31). */
#define USART3_BASE            0x40004800u
#define USART6_BASE            0x40011400u
#define USART_CR1              0x00u
#define USART_CR3              0x08u
#define USART_BRR              0x0Cu
#define USART_ISR              0x1Cu
#define USART_ICR              0x20u
#define USART_RDR              0x24u
#define USART_TDR              0x28u
#define USART_CR1_UE           (1u << 0)
#define USART_CR1_RE           (1u << 2)
#define USART_CR1_TE           (1u << 3)
#define USART_CR1_RXNEIE       (1u << 5)
#define USART_CR1_OVER8        (1u << 15)
#define USART_ISR_PE           (1u << 0)
#define USART_ISR_FE           (1u << 1)
#define USART_ISR_NF           (1u << 2)
#define USART_ISR_ORE          (1u << 3)
#define USART_ISR_RXNE         (1u << 5)
#define USART_ISR_TC           (1u << 6)
#define USART_ISR_TXE          (1u << 7)
#define USART_ICR_CLEAR_ERRORS 0xFu /* PECF FECF NCF ORECF */
#define USART3_IRQ             39u
#define USART6_IRQ             71u

/* IWDG (RM0385 section 27). */
#define IWDG_KR         0x40003000u
#define IWDG_PR         0x40003004u
#define IWDG_RLR        0x40003008u
#define IWDG_KEY_UNLOCK 0x5555u
#define IWDG_KEY_RELOAD 0xAAAAu
#define IWDG_KEY_START  0xCCCCu

#define LINK_BAUD  115200u
#define CLOCK_WAIT 1000000u /* bounded polls while clocks start */

static volatile uint32_t millis;
static uint32_t core_hz = 16000000u, apb1_hz = 16000000u, apb2_hz = 16000000u;

static inline volatile uint32_t *reg(uint32_t addr)
{
    return cm_reg(addr);
}

static bool wait_set(uint32_t addr, uint32_t mask, uint32_t value)
{
    for (uint32_t i = 0; i < CLOCK_WAIT; i++)
        if ((*reg(addr) & mask) == value)
            return true;
    return false;
}

/* 216 MHz from HSE, or stay on HSI when anything does not come up. */
static void clock_init(void)
{
    /* The bootloader may already run from the PLL: back to HSI and PLL off first, since
     * PLLCFGR must only be written while the PLL is off (RM0385 5.3.2). */
    /* CFGR = 0: SYSCLK = HSI and every bus prescaler 1, so the HSI fallback below runs
     * everything at 16 MHz. */
    *reg(RCC_CFGR) = 0;
    if (!wait_set(RCC_CFGR, RCC_CFGR_SWS_MASK, RCC_CFGR_SWS_HSI))
        return;
    *reg(RCC_CR) &= ~RCC_CR_PLLON;
    if (!wait_set(RCC_CR, RCC_CR_PLLRDY, 0))
        return;
    *reg(RCC_APB1ENR) |= RCC_APB1ENR_PWR;
    *reg(RCC_CR) |= RCC_CR_HSEON;
    if (!wait_set(RCC_CR, RCC_CR_HSERDY, RCC_CR_HSERDY))
        return;
    *reg(PWR_CR1) |= PWR_CR1_VOS_SCALE1;
    *reg(RCC_PLLCFGR) = 25u | 432u << 6 | 0u << 16 /* P = 2 */ | RCC_PLLCFGR_SRC_HSE | 9u << 24;
    *reg(RCC_CR) |= RCC_CR_PLLON;
    if (!wait_set(RCC_CR, RCC_CR_PLLRDY, RCC_CR_PLLRDY))
        return;
    *reg(PWR_CR1) |= PWR_CR1_ODEN;
    if (!wait_set(PWR_CSR1, PWR_CSR1_ODRDY, PWR_CSR1_ODRDY))
        return;
    *reg(PWR_CR1) |= PWR_CR1_ODSWEN;
    if (!wait_set(PWR_CSR1, PWR_CSR1_ODSWRDY, PWR_CSR1_ODSWRDY))
        return;
    *reg(FLASH_ACR) = FLASH_ACR_LATENCY_7WS | FLASH_ACR_PRFTEN | FLASH_ACR_ARTEN;
    *reg(RCC_CFGR) = RCC_CFGR_PPRE1_DIV4 | RCC_CFGR_PPRE2_DIV2 | RCC_CFGR_SW_PLL;
    if (!wait_set(RCC_CFGR, RCC_CFGR_SWS_MASK, RCC_CFGR_SWS_PLL))
        return;
    core_hz = 216000000u;
    apb1_hz = 54000000u;
    apb2_hz = 108000000u;
}

static void gpio_mode(uint32_t base, unsigned pin, uint32_t mode, uint32_t af)
{
    uint32_t shift2 = 2u * pin;
    *reg(base + GPIO_MODER) = (*reg(base + GPIO_MODER) & ~(3u << shift2)) | mode << shift2;
    *reg(base + GPIO_OSPEEDR) |= 2u << shift2; /* high speed */
    if (mode == GPIO_MODE_AF) {
        uint32_t afr = pin < 8u ? GPIO_AFRL : GPIO_AFRH;
        uint32_t shift4 = 4u * (pin % 8u);
        *reg(base + afr) = (*reg(base + afr) & ~(15u << shift4)) | af << shift4;
        *reg(base + GPIO_PUPDR) = (*reg(base + GPIO_PUPDR) & ~(3u << shift2)) | 1u << shift2;
    }
}

static void gpio_write(uint32_t base, unsigned pin, bool high)
{
    *reg(base + GPIO_BSRR) = high ? 1u << pin : 1u << (pin + 16u);
}

static void usart_setup(uint32_t base, uint32_t clock_hz, uint32_t baud)
{
    uint32_t cr1 = USART_CR1_UE | USART_CR1_RE | USART_CR1_TE | USART_CR1_RXNEIE;
    uint32_t brr = (clock_hz + baud / 2u) / baud; /* oversampling by 16: BRR = USARTDIV */
    if (brr < 16u) {
        /* Above fck/16 (3.375 Mbit/s on APB1): oversampling by 8, USARTDIV = 2 fck / baud,
         * BRR[2:0] = USARTDIV[3:0] >> 1 and BRR[3] = 0 (RM0385 31.5.4). */
        uint32_t div = (2u * clock_hz + baud / 2u) / baud;
        brr = (div & 0xFFF0u) | ((div & 0xFu) >> 1);
        cr1 |= USART_CR1_OVER8;
    }
    *reg(base + USART_CR1) = 0;
    *reg(base + USART_BRR) = brr;
    *reg(base + USART_CR3) = 0;
    *reg(base + USART_ICR) = USART_ICR_CLEAR_ERRORS;
    *reg(base + USART_CR1) = cr1;
}

/* RX ISR body: clear error flags (an overrun lost a byte: count it), then move bytes. */
static void usart_rx_isr(uint32_t base, ring_t *r, volatile uint32_t *overruns)
{
    uint32_t isr = *reg(base + USART_ISR);
    if (isr & (USART_ISR_ORE | USART_ISR_FE | USART_ISR_NF | USART_ISR_PE)) {
        if (isr & USART_ISR_ORE)
            (*overruns)++;
        *reg(base + USART_ICR) = USART_ICR_CLEAR_ERRORS;
    }
    while (*reg(base + USART_ISR) & USART_ISR_RXNE)
        ring_put(r, (uint8_t)*reg(base + USART_RDR));
}

void IRQ39_Handler(void)
{
    usart_rx_isr(USART3_BASE, &board_bus_rx, &board_uart_overruns[0]);
}

void IRQ71_Handler(void)
{
    usart_rx_isr(USART6_BASE, &board_link_rx, &board_uart_overruns[1]);
}

void SysTick_Handler(void)
{
    millis++;
}

static void usart_send(uint32_t base, const uint8_t *buf, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        while (!(*reg(base + USART_ISR) & USART_ISR_TXE))
            ;
        *reg(base + USART_TDR) = buf[i];
    }
}

/* RCC_CSR as found at start (the flags are cleared right after: opencr_reset.h). */
static uint32_t reset_csr;

const char *board_reset_cause(void)
{
    return opencr_reset_cause(reset_csr);
}

void board_init(uint32_t bus_baud)
{
    reset_csr = *reg(RCC_CSR);
    *reg(RCC_CSR) |= OPENCR_RCC_CSR_RMVF;
    clock_init();
    *reg(RCC_AHB1ENR) |= RCC_AHB1ENR_GPIOC | RCC_AHB1ENR_GPIOF | RCC_AHB1ENR_GPIOG;
    *reg(RCC_APB1ENR) |= RCC_APB1ENR_USART3;
    *reg(RCC_APB2ENR) |= RCC_APB2ENR_USART6;
    cm_dsb();

    gpio_write(GPIOC_BASE, 9, false); /* direction: receive */
    gpio_mode(GPIOC_BASE, 9, GPIO_MODE_OUT, 0);
    gpio_write(GPIOG_BASE, 12, true); /* LED off (active low) */
    gpio_mode(GPIOG_BASE, 12, GPIO_MODE_OUT, 0);
    gpio_mode(GPIOF_BASE, 15, GPIO_MODE_OUT, 0);
    gpio_mode(GPIOC_BASE, 10, GPIO_MODE_AF, 7);
    gpio_mode(GPIOC_BASE, 11, GPIO_MODE_AF, 7);
    gpio_mode(GPIOC_BASE, 6, GPIO_MODE_AF, 8);
    gpio_mode(GPIOC_BASE, 7, GPIO_MODE_AF, 8);

    board_rx_init();
    usart_setup(USART3_BASE, apb1_hz, bus_baud);
    usart_setup(USART6_BASE, apb2_hz, LINK_BAUD);
    cm_nvic_enable(USART3_IRQ, 1);
    cm_nvic_enable(USART6_IRQ, 2);
    cm_systick_start(core_hz);
    cm_irq_enable();
    board_bus_power(true);
}

const char *board_name(void)
{
    return "opencr";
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
    gpio_write(GPIOG_BASE, 12, !on);
}

void board_bus_set_baud(uint32_t baud)
{
    usart_setup(USART3_BASE, apb1_hz, baud);
}

void board_bus_power(bool on)
{
    gpio_write(GPIOF_BASE, 15, on);
}

void board_bus_write(const uint8_t *buf, size_t n)
{
    gpio_write(GPIOC_BASE, 9, true); /* drive the bus */
    usart_send(USART3_BASE, buf, n);
    /* Turn the bus around only once the last stop bit has left the shift register (TC),
     * with interrupts masked so nothing delays the switch into the servo's reply. */
    cm_irq_disable();
    while (!(*reg(USART3_BASE + USART_ISR) & USART_ISR_TC))
        ;
    gpio_write(GPIOC_BASE, 9, false);
    cm_irq_enable();
    board_bus_tx_total += (uint32_t)n;
}

void board_link_write(const uint8_t *buf, size_t n)
{
    usart_send(USART6_BASE, buf, n);
}

void board_watchdog_start(uint32_t timeout_ms)
{
    /* LSI 32 kHz / 64 = 500 Hz: 2 ms per count, at most 4095 counts (8.19 s). */
    uint32_t counts = timeout_ms / 2u;
    if (counts > 4095u)
        counts = 4095u;
    *reg(IWDG_KR) = IWDG_KEY_START;
    *reg(IWDG_KR) = IWDG_KEY_UNLOCK;
    *reg(IWDG_PR) = 4u;
    *reg(IWDG_RLR) = counts;
    *reg(IWDG_KR) = IWDG_KEY_RELOAD;
}

void board_watchdog_kick(void)
{
    *reg(IWDG_KR) = IWDG_KEY_RELOAD;
}

void board_exit(int code)
{
    (void)code;
    board_bus_power(false);
    cm_system_reset();
}
