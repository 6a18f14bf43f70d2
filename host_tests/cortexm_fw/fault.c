/*
 * Provokes one kind of exception (FAULT_KIND) so the test can check that the platform
 * reports it and exits with 128 + exception number instead of hanging.
 *   1 undefined instruction   -> UsageFault escalated to HardFault (handler not enabled)
 *   2 integer divide by zero  -> same, only because the startup code sets CCR.DIV_0_TRP
 *   3 load from unmapped memory (precise BusFault)
 *   4 stack pointer off the map, then a push: the fault cannot even stack its frame
 *   5 an enabled, pending external interrupt without a driver (IRQ 5)
 */
#include <stdint.h>

#include "cm_platform.h"
#include "cm_regs.h"

#ifndef FAULT_KIND
#error "FAULT_KIND must be defined"
#endif

/* Nothing is mapped here on QEMU's mps2 machines (0x20800000..0x21000000 is the last
 * RAM-ish region below the 16 MB PSRAM; 0x30000000 is past all of them). */
#define UNMAPPED_ADDRESS 0x30000000u

static volatile uint32_t divisor;

__attribute__((noinline)) void fault_here(void);
__attribute__((noinline)) void fault_here(void)
{
#if FAULT_KIND == 1
    __asm__ volatile("udf #0");
#elif FAULT_KIND == 2
    volatile uint32_t q = 1000u / divisor;
    (void)q;
#elif FAULT_KIND == 3
    volatile uint32_t v = CM_REG32(UNMAPPED_ADDRESS);
    (void)v;
#elif FAULT_KIND == 4
    __asm__ volatile("msr msp, %0\n\tpush {r0-r3}" : : "r"(UNMAPPED_ADDRESS + 64u) : "memory");
#elif FAULT_KIND == 5
    CM_REG32(0xE000E100u) = 1u << 5; /* NVIC_ISER0: enable IRQ 5 */
    CM_REG32(0xE000E200u) = 1u << 5; /* NVIC_ISPR0: make it pending */
    __asm__ volatile("dsb\n\tisb" ::: "memory");
#else
#error "unknown FAULT_KIND"
#endif
}

int main(void);
int main(void)
{
    cm_puts("before fault\n");
    fault_here();
    cm_puts("after fault: not reached\n");
    return 0;
}
