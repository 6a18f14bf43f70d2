/*
 * NUCLEO-F446RE board support: clocks, the ST-LINK virtual COM port, and cm_write/cm_exit
 * for the shared Cortex-M platform code.
 */
#ifndef BOARD_H
#define BOARD_H

#include <stdint.h>

/* Clock source of the PLL. The default (HSI, 16 MHz RC, +-1 % at 25 C) needs nothing on the
 * board; BOARD_HSE_BYPASS=1 uses the 8 MHz MCO that the ST-LINK feeds to PH0 (the
 * NUCLEO-64 default solder-bridge setting), which is crystal accurate. */
#ifndef BOARD_HSE_BYPASS
#define BOARD_HSE_BYPASS 0
#endif

#define BOARD_SYSCLK_HZ 180000000u
#define BOARD_UART_BAUD 115200u

typedef enum {
    BOARD_CLOCK_OK = 0,          /* 180 MHz from the PLL */
    BOARD_CLOCK_NO_HSE,          /* HSE bypass asked for but no clock on PH0: stayed on HSI */
    BOARD_CLOCK_NO_PLL_LOCK,     /* PLL did not lock: stayed on HSI */
    BOARD_CLOCK_NO_OVERDRIVE,    /* over-drive did not come up: stayed on HSI */
} board_clock_status_t;

/* Clocks (180 MHz if all goes well), then USART2 at 115200 8N1 on PA2/PA3 from whatever
 * clock it ended up with, so a failure can still be reported. */
board_clock_status_t board_init(void);
uint32_t board_sysclk_hz(void);
const char *board_clock_source(void);
const char *board_clock_status_text(board_clock_status_t s);

#endif /* BOARD_H */
