/*
 * Clock tree and UART of the NUCLEO-F446RE, from RM0390 (no ST HAL).
 *
 * Target: SYSCLK = HCLK = 180 MHz, APB1 = 45 MHz, APB2 = 90 MHz (the part's limits).
 *   PLL input 2 MHz (HSI 16 / M 8, or HSE 8 / M 4): the recommended VCO input, lowest jitter
 *   VCO 360 MHz (N 180), SYSCLK = VCO / P 2 = 180 MHz
 *   Q 8 -> 45 MHz and R 2 -> 180 MHz feed peripherals this image does not use (USB would
 *   need 48 MHz from PLLSAI); they are set to legal values only.
 * 180 MHz needs voltage scale 1 plus over-drive, and 5 flash wait states (RM0390 flash
 * latency table, 2.7-3.6 V: 150 < HCLK <= 180 MHz).
 *
 * The waits that depend on the board (HSE present) or on analog start-up (PLL lock,
 * over-drive) are bounded: a board without the MCO link, or a part that will not lock, stays
 * on the 16 MHz HSI and says so over the UART instead of hanging silently.
 */
#include "board.h"

#include "cm_platform.h"
#include "stm32f446_regs.h"

/* Iterations of a polling loop (a few cycles each at 16 MHz): HSE and PLL start within
 * about 2 ms and 0.1 ms (datasheet), so 1e6 polls is a generous bound. */
#define BOARD_READY_POLLS 1000000u

#if BOARD_HSE_BYPASS
#define BOARD_PLLM 4u  /* 8 MHz MCO / 4 = 2 MHz */
#else
#define BOARD_PLLM 8u  /* 16 MHz HSI / 8 = 2 MHz */
#endif
#define BOARD_PLLN 180u
#define BOARD_PLLP 2u
#define BOARD_PLLQ 8u
#define BOARD_PLLR 2u
#define BOARD_FLASH_WAIT_STATES 5u
#define BOARD_HSI_HZ 16000000u

/* Defined in startup.S. */
extern const uint32_t cm_vector_table[];

static uint32_t board_sysclk = BOARD_HSI_HZ;
static uint32_t board_apb1 = BOARD_HSI_HZ;
static const char *board_source = "HSI";

static int board_wait(volatile uint32_t *reg, uint32_t mask)
{
    for (uint32_t i = 0u; i < BOARD_READY_POLLS; i++) {
        if ((*reg & mask) == mask) {
            return 1;
        }
    }
    return 0;
}

static board_clock_status_t board_clock_init(void)
{
    /* Out of reset the core runs from HSI with all prescalers at 1 and 0 wait states,
     * which is the state every early return below leaves it in. */
    RCC_CR |= RCC_CR_HSION;
    while ((RCC_CR & RCC_CR_HSIRDY) == 0u) {
        /* HSI is what the core is running on after reset: it is ready. */
    }
    uint32_t pll_source = 0u;
#if BOARD_HSE_BYPASS
    RCC_CR |= RCC_CR_HSEBYP; /* must be set before HSEON */
    RCC_CR |= RCC_CR_HSEON;
    if (!board_wait(&RCC_CR, RCC_CR_HSERDY)) {
        RCC_CR &= ~(RCC_CR_HSEON | RCC_CR_HSEBYP);
        return BOARD_CLOCK_NO_HSE;
    }
    pll_source = RCC_PLLCFGR_PLLSRC_HSE;
#endif

    /* VOS may only be changed while the PLL is off, and takes effect when it is on. */
    RCC_APB1ENR |= RCC_APB1ENR_PWREN;
    (void)RCC_APB1ENR; /* read back: the PWR clock must be running before PWR_CR is written */
    PWR_CR = (PWR_CR & ~PWR_CR_VOS_MASK) | PWR_CR_VOS_SCALE1;

    RCC_CR &= ~RCC_CR_PLLON;
    RCC_PLLCFGR = (BOARD_PLLM << RCC_PLLCFGR_PLLM_SHIFT)
        | (BOARD_PLLN << RCC_PLLCFGR_PLLN_SHIFT)
        | ((BOARD_PLLP / 2u - 1u) << RCC_PLLCFGR_PLLP_SHIFT)
        | pll_source
        | (BOARD_PLLQ << RCC_PLLCFGR_PLLQ_SHIFT)
        | (BOARD_PLLR << RCC_PLLCFGR_PLLR_SHIFT);
    RCC_CR |= RCC_CR_PLLON;

    /* Over-drive, in the order RM0390 ("Entering Over-drive mode") prescribes: ODEN, wait
     * ODRDY, ODSWEN, wait ODSWRDY; all while still running from HSI/HSE. */
    PWR_CR |= PWR_CR_ODEN;
    if (!board_wait(&PWR_CSR, PWR_CSR_ODRDY)) {
        return BOARD_CLOCK_NO_OVERDRIVE;
    }
    PWR_CR |= PWR_CR_ODSWEN;
    if (!board_wait(&PWR_CSR, PWR_CSR_ODSWRDY)) {
        return BOARD_CLOCK_NO_OVERDRIVE;
    }

    if (!board_wait(&RCC_CR, RCC_CR_PLLRDY)) {
        return BOARD_CLOCK_NO_PLL_LOCK;
    }
    /* Wait states before the clock goes up, and read back: the new latency must be in
     * effect before the first fetch at 180 MHz. */
    FLASH_ACR = FLASH_ACR_PRFTEN | FLASH_ACR_ICEN | FLASH_ACR_DCEN | BOARD_FLASH_WAIT_STATES;
    while ((FLASH_ACR & FLASH_ACR_LATENCY_MASK) != BOARD_FLASH_WAIT_STATES) {
    }
    /* APB dividers before the switch, so neither bus ever runs above its limit. */
    RCC_CFGR = (RCC_CFGR & ~(RCC_CFGR_PPRE1_MASK | RCC_CFGR_PPRE2_MASK))
        | RCC_CFGR_HPRE_DIV1 | RCC_CFGR_PPRE1_DIV4 | RCC_CFGR_PPRE2_DIV2;
    RCC_CFGR = (RCC_CFGR & ~RCC_CFGR_SW_MASK) | RCC_CFGR_SW_PLLP;
    /* The switch completes within a few cycles of both clocks once the PLL is locked. */
    while ((RCC_CFGR & RCC_CFGR_SWS_MASK) != RCC_CFGR_SWS_PLLP) {
    }
    board_sysclk = BOARD_SYSCLK_HZ;
    board_apb1 = BOARD_SYSCLK_HZ / 4u;
    board_source = BOARD_HSE_BYPASS ? "HSE bypass 8 MHz (ST-LINK MCO)" : "HSI 16 MHz";
    return BOARD_CLOCK_OK;
}

static void board_uart_init(void)
{
    RCC_AHB1ENR |= RCC_AHB1ENR_GPIOAEN;
    RCC_APB1ENR |= RCC_APB1ENR_USART2EN;
    (void)RCC_APB1ENR;

    /* PA2 = USART2_TX, PA3 = USART2_RX, both AF7; these are wired to the ST-LINK's virtual
     * COM port on the NUCLEO-64. RX gets a pull-up so an unconnected line idles high. */
    GPIOA_MODER = (GPIOA_MODER & ~((3u << 4) | (3u << 6)))
        | (GPIO_MODE_AF << 4) | (GPIO_MODE_AF << 6);
    GPIOA_OSPEEDR = (GPIOA_OSPEEDR & ~((3u << 4) | (3u << 6)))
        | (GPIO_SPEED_MEDIUM << 4) | (GPIO_SPEED_MEDIUM << 6);
    GPIOA_PUPDR = (GPIOA_PUPDR & ~(3u << 6)) | (GPIO_PULL_UP << 6);
    GPIOA_AFRL = (GPIOA_AFRL & ~((0xFu << 8) | (0xFu << 12)))
        | (GPIO_AF7_USART2 << 8) | (GPIO_AF7_USART2 << 12);

    /* Oversampling by 16: BRR = f_APB1 / baud, rounded (mantissa and 4-bit fraction in one
     * number). 45 MHz: 391 -> 115090 baud, -0.09 %. */
    USART2_CR1 = 0u;
    USART2_BRR = (board_apb1 + BOARD_UART_BAUD / 2u) / BOARD_UART_BAUD;
    USART2_CR1 = USART_CR1_UE | USART_CR1_TE | USART_CR1_RE;
}

board_clock_status_t board_init(void)
{
    /* The image may be started by a debugger or a bootloader at an address other than the
     * flash alias at 0: point the vector table at our own. */
    SCB_VTOR = (uint32_t)(uintptr_t)cm_vector_table;
    board_clock_status_t status = board_clock_init();
    board_uart_init();
    return status;
}

uint32_t board_sysclk_hz(void)
{
    return board_sysclk;
}

const char *board_clock_source(void)
{
    return board_source;
}

const char *board_clock_status_text(board_clock_status_t s)
{
    switch (s) {
    case BOARD_CLOCK_OK:
        return "ok";
    case BOARD_CLOCK_NO_HSE:
        return "no HSE clock on PH0 (ST-LINK MCO): running on HSI 16 MHz";
    case BOARD_CLOCK_NO_PLL_LOCK:
        return "PLL did not lock: running on HSI 16 MHz";
    case BOARD_CLOCK_NO_OVERDRIVE:
        return "over-drive not ready: running on HSI 16 MHz";
    }
    return "unknown";
}

/* ---- cm_platform.h output: polled USART2 ---------------------------------------------- */

void cm_write(const char *s, uint32_t n)
{
    for (uint32_t i = 0u; i < n; i++) {
        /* Terminals expect CR LF; the host-side parsers accept either. */
        if (s[i] == '\n') {
            while ((USART2_SR & USART_SR_TXE) == 0u) {
            }
            USART2_DR = (uint32_t)'\r';
        }
        while ((USART2_SR & USART_SR_TXE) == 0u) {
        }
        USART2_DR = (uint32_t)(unsigned char)s[i];
    }
}

void cm_flush(void)
{
    while ((USART2_SR & USART_SR_TC) == 0u) {
    }
}

void cm_exit(int status)
{
    cm_puts("\n*** exit ");
    cm_put_i32((int32_t)status);
    cm_puts("\n");
    cm_flush();
    if ((DHCSR & DHCSR_C_DEBUGEN) != 0u) {
        /* A debugger is attached: stop where it can see the status in r0. */
        register int r0 __asm__("r0") = status;
        __asm__ volatile("bkpt 0" : : "r"(r0));
    }
    for (;;) {
        /* There is nowhere to return to on bare metal: idle until reset. */
        __asm__ volatile("wfi");
    }
}
