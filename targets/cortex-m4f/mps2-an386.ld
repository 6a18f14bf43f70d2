/*
 * QEMU mps2-an386 (Cortex-M4 with FPv4-SP-D16), memory map as QEMU models it
 * (hw/arm/mps2.c, following the AN385/AN386 application notes):
 *   0x00000000..0x003fffff  ZBT SSRAM1, 4 MB  (code; the CPU boots from here, and QEMU's
 *                                              -kernel loads the ELF into it)
 *   0x20000000..0x203fffff  ZBT SSRAM2&3, 4 MB (data)
 * Both are plain RAM to QEMU; the split mirrors a real MCU's flash/RAM, so .data really is
 * copied at reset as it would be from flash.
 */
MEMORY
{
    CODE (rx) : ORIGIN = 0x00000000, LENGTH = 4M
    RAM (rw)  : ORIGIN = 0x20000000, LENGTH = 4M
}

__stack_size = DEFINED(__stack_size) ? __stack_size : 64K;

INCLUDE cm_sections.ld
