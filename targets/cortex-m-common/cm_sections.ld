/*
 * Output sections shared by every Cortex-M target. The including script defines the
 * memory regions CODE (executable, holds the vector table and the .data load image) and
 * RAM, and the symbol __stack_size.
 *
 * Layout in RAM: .data, .bss, then the main stack as an explicit reserved section, so
 * arm-none-eabi-size and the linker itself account for it: an image whose data + bss +
 * stack do not fit fails to link instead of overflowing at run time. There is no heap:
 * nothing provides _sbrk, so a stray malloc() is a link error.
 */
ENTRY(Reset_Handler)

SECTIONS
{
    .isr_vector ORIGIN(CODE) :
    {
        /* VTOR needs the table aligned to its size rounded up to a power of two; the
         * start of the region satisfies that on every target here. */
        KEEP(*(.isr_vector))
    } > CODE

    .text :
    {
        *(.text .text.*)
        *(.rodata .rodata.*)
        /* Constructors are never run (there is no __libc_init_array call): C only. The
         * assertion below makes that a link error instead of a silent surprise. */
        KEEP(*(.init))
        KEEP(*(.fini))
        . = ALIGN(4);
    } > CODE

    .init_array : { KEEP(*(.init_array .init_array.*)) } > CODE
    .fini_array : { KEEP(*(.fini_array .fini_array.*)) } > CODE
    ASSERT(SIZEOF(.init_array) == 0, "static constructors found: the startup code does not run them")

    /* Unwind tables of libgcc helpers (64-bit division etc.). */
    .ARM.extab : { *(.ARM.extab* .gnu.linkonce.armextab.*) } > CODE
    .ARM.exidx :
    {
        __exidx_start = .;
        *(.ARM.exidx* .gnu.linkonce.armexidx.*)
        __exidx_end = .;
    } > CODE

    .data : ALIGN(4)
    {
        __data_start__ = .;
        *(.data .data.*)
        . = ALIGN(4);
        __data_end__ = .;
    } > RAM AT > CODE
    __data_load__ = LOADADDR(.data);

    .bss (NOLOAD) : ALIGN(4)
    {
        __bss_start__ = .;
        *(.bss .bss.*)
        *(COMMON)
        . = ALIGN(4);
        __bss_end__ = .;
    } > RAM

    /* AAPCS: 8-byte aligned stack at public interfaces. */
    .stack (NOLOAD) : ALIGN(8)
    {
        __stack_bottom__ = .;
        . += __stack_size;
        . = ALIGN(8);
        __stack_top = .;
    } > RAM

    __ram_start__ = ORIGIN(RAM);
    __ram_end__ = ORIGIN(RAM) + LENGTH(RAM);
    __code_end__ = LOADADDR(.data) + SIZEOF(.data);

    /* Keep the toolchain's notes and debug sections, drop what the image cannot use. */
    /DISCARD/ : { *(.note.GNU-stack) *(.gnu_debuglink) *(.ARM.attributes.discard) }
}
