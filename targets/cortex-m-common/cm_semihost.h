/*
 * Arm semihosting (Semihosting for AArch32 and AArch64, version 2.0) as used on the QEMU
 * machines. On M-profile the trap is BKPT 0xAB; r0 = operation, r1 = argument.
 *
 * Caution on real hardware: without a debugger attached, BKPT raises a HardFault, so only
 * the QEMU targets link this file; the board uses its UART.
 */
#ifndef CM_SEMIHOST_H
#define CM_SEMIHOST_H

#include <stdint.h>

#define SH_SYS_OPEN          0x01u
#define SH_SYS_WRITE0        0x04u
#define SH_SYS_WRITE         0x05u
#define SH_SYS_EXIT          0x18u
#define SH_SYS_EXIT_EXTENDED 0x20u

/* Reason codes of SYS_EXIT (semihosting spec, table "Exception type"). */
#define SH_ADP_STOPPED_APPLICATION_EXIT   0x20026u
#define SH_ADP_STOPPED_RUNTIME_ERROR_UNKNOWN 0x20023u

uint32_t cm_semihost_call(uint32_t op, const void *arg);

#endif /* CM_SEMIHOST_H */
