/*
 * STM32F446RE (NUCLEO-F446RE): 512 KB flash at 0x08000000 (aliased at 0 when booting from
 * flash), 128 KB SRAM at 0x20000000 (SRAM1 112 KB + SRAM2 16 KB, contiguous). RM0390
 * "Memory map". The linker fails if code + initialised data exceed the flash or
 * data + bss + stack exceed the SRAM.
 */
MEMORY
{
    FLASH (rx) : ORIGIN = 0x08000000, LENGTH = 512K
    RAM (rw)   : ORIGIN = 0x20000000, LENGTH = 128K
}
REGION_ALIAS("CODE", FLASH);

__stack_size = DEFINED(__stack_size) ? __stack_size : 8K;

INCLUDE cm_sections.ld
