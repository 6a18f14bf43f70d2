/*
 * DWT cycle counter (ARMv7-M DWT_CYCCNT): counts core clock cycles, 32 bits, so it wraps
 * after 2^32 / 180 MHz = 23.8 s; differences of two readings are right across one wrap
 * with unsigned arithmetic. Unlike the QEMU instruction counter these are real cycles:
 * flash wait states, the ART cache, FPU divides and pipeline refills all count.
 */
#ifndef DWT_H
#define DWT_H

#include <stdint.h>

#include "cm_regs.h"

/* 1 if the counter runs, 0 if the part has none (DWT_CTRL.NOCYCCNT). */
int dwt_init(void);

static inline uint32_t dwt_cycles(void)
{
    return DWT_CYCCNT;
}

/* Cycles between two back-to-back dwt_cycles() readings (the least of several tries, so
 * an interrupt cannot inflate it); subtract it from a measured span. */
uint32_t dwt_overhead(void);

#endif /* DWT_H */
