/*
 * ARMv7-M system registers used by the platform layer.
 *
 * Addresses and bit positions are from the ARMv7-M Architecture Reference Manual
 * (DDI 0403E), section B3 "System address map". They are identical on Cortex-M3, Cortex-M4
 * and the STM32F4 (which embeds a Cortex-M4 r0p1), so every target shares this file.
 * Only what the platform layer touches is defined: this is not a CMSIS replacement.
 */
#ifndef CM_REGS_H
#define CM_REGS_H

#include <stdint.h>

#define CM_REG32(addr) (*(volatile uint32_t *)(uintptr_t)(addr))

/* System Control Block (B3.2.2). */
#define SCB_ICSR   CM_REG32(0xE000ED04u) /* Interrupt Control and State */
#define SCB_ICSR_PENDSTSET (1u << 26)    /* SysTick exception pending */
#define SCB_ICSR_VECTACTIVE_MASK 0x1FFu  /* same value as IPSR in handler mode */
#define SCB_VTOR   CM_REG32(0xE000ED08u) /* Vector Table Offset */
#define SCB_CCR    CM_REG32(0xE000ED14u) /* Configuration and Control */
#define SCB_CCR_DIV_0_TRP (1u << 4)      /* integer divide by zero -> UsageFault */
#define SCB_CCR_STKALIGN  (1u << 9)      /* 8-byte stack alignment on exception entry */
#define SCB_SHPR3  CM_REG32(0xE000ED20u) /* priorities of PendSV [23:16], SysTick [31:24] */
#define SCB_SHCSR  CM_REG32(0xE000ED24u) /* System Handler Control and State */
#define SCB_CFSR   CM_REG32(0xE000ED28u) /* Configurable Fault Status (MMFSR|BFSR|UFSR) */
#define SCB_HFSR   CM_REG32(0xE000ED2Cu) /* HardFault Status */
#define SCB_MMFAR  CM_REG32(0xE000ED34u) /* MemManage Fault Address */
#define SCB_BFAR   CM_REG32(0xE000ED38u) /* BusFault Address */
#define SCB_CPACR  CM_REG32(0xE000ED88u) /* Coprocessor Access Control */

/* CFSR bits that say the exception frame itself could not be pushed, so it is not valid. */
#define SCB_CFSR_MSTKERR (1u << 4)       /* MemManage fault on stacking */
#define SCB_CFSR_STKERR  (1u << 12)      /* BusFault on stacking */
#define SCB_CFSR_MMARVALID (1u << 7)
#define SCB_CFSR_BFARVALID (1u << 15)

/* SysTick (B3.3). */
#define SYST_CSR   CM_REG32(0xE000E010u) /* Control and Status */
#define SYST_CSR_ENABLE    (1u << 0)
#define SYST_CSR_TICKINT   (1u << 1)
#define SYST_CSR_CLKSOURCE (1u << 2)     /* 1 = processor clock, 0 = external reference */
#define SYST_CSR_COUNTFLAG (1u << 16)
#define SYST_RVR   CM_REG32(0xE000E014u) /* Reload Value (24 bit) */
#define SYST_CVR   CM_REG32(0xE000E018u) /* Current Value (24 bit, counts down) */
#define SYST_MAX_RELOAD 0x00FFFFFFu

/* Debug: DEMCR gates the DWT and ITM (C1.6.5); DWT cycle counter (C1.8). */
#define DEMCR      CM_REG32(0xE000EDFCu)
#define DEMCR_TRCENA (1u << 24)
#define DWT_CTRL   CM_REG32(0xE0001000u)
#define DWT_CTRL_CYCCNTENA (1u << 0)
#define DWT_CTRL_NOCYCCNT  (1u << 25)    /* read-only: 1 if no cycle counter implemented */
#define DWT_CYCCNT CM_REG32(0xE0001004u)
#define DWT_LAR    CM_REG32(0xE0001FB0u) /* CoreSight lock; the ARMv7-M key unlocks it */
#define DWT_LAR_KEY 0xC5ACCE55u

#endif /* CM_REGS_H */
