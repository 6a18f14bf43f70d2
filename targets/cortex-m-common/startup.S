/*
 * Reset handler and vector table shared by every Cortex-M target (ARMv7-M).
 *
 * Written in assembly because it has to run before the C environment exists: the FPU must
 * be on before any compiled code may touch an FP register (with -mfloat-abi=hard GCC is free
 * to use s-registers even in memcpy-like loops), and .data/.bss are not initialised yet.
 *
 * The build defines CM_NUM_IRQ (external interrupt lines of the part). Every exception
 * that nobody claims ends in cm_fault_entry, which reports over the platform's output and
 * exits non-zero: an unexpected interrupt or fault must never hang a test run.
 */
    .syntax unified
    .thumb

#ifndef CM_NUM_IRQ
#error "CM_NUM_IRQ (number of external interrupts of the part) must be defined"
#endif

/* ---------------------------------------------------------------- vector table */
    .section .isr_vector, "a", %progbits
    .global cm_vector_table
    .type cm_vector_table, %object
cm_vector_table:
    .word __stack_top
    .word Reset_Handler
    .word NMI_Handler
    .word HardFault_Handler
    .word MemManage_Handler
    .word BusFault_Handler
    .word UsageFault_Handler
    .word 0, 0, 0, 0            /* reserved */
    .word SVC_Handler
    .word DebugMon_Handler
    .word 0                     /* reserved */
    .word PendSV_Handler
    .word SysTick_Handler

/* External interrupts are named by number (IRQ<n>_Handler) so the same file serves every
 * part; a driver claims one by defining that symbol. */
    .altmacro
    .macro cm_irq_entry n
    .word IRQ\n\()_Handler
    .weak IRQ\n\()_Handler
    .thumb_set IRQ\n\()_Handler, cm_fault_entry
    .endm
    .set cm_irq_index, 0
    .rept CM_NUM_IRQ
    cm_irq_entry %cm_irq_index
    .set cm_irq_index, cm_irq_index + 1
    .endr
    .noaltmacro
    .size cm_vector_table, . - cm_vector_table

    .macro cm_default_handler name
    .weak \name
    .thumb_set \name, cm_fault_entry
    .endm
    cm_default_handler NMI_Handler
    cm_default_handler HardFault_Handler
    cm_default_handler MemManage_Handler
    cm_default_handler BusFault_Handler
    cm_default_handler UsageFault_Handler
    cm_default_handler SVC_Handler
    cm_default_handler DebugMon_Handler
    cm_default_handler PendSV_Handler
    cm_default_handler SysTick_Handler

/* ---------------------------------------------------------------- reset */
    .section .text.Reset_Handler, "ax", %progbits
    .global Reset_Handler
    .type Reset_Handler, %function
    .thumb_func
Reset_Handler:
    /* The core loads SP from the vector table on reset, but a debugger that jumps here
     * after loading an image may not; set it so both entries behave the same. */
    ldr     r0, =__stack_top
    msr     msp, r0

#if defined(__ARM_FP)
    /* CPACR: full access to CP10 and CP11 (the FPU). Without it the first FP instruction
     * raises a NOCP UsageFault. The barriers make the change visible to what follows. */
    ldr     r0, =0xE000ED88
    ldr     r1, [r0]
    orr     r1, r1, #(0xF << 20)
    str     r1, [r0]
    dsb
    isb
#endif

    /* CCR.DIV_0_TRP: an integer division by zero silently yields 0 on ARMv7-M. Trapping it
     * turns a fixed-point scaling bug into a reported fault instead of a wrong answer. */
    ldr     r0, =0xE000ED14
    ldr     r1, [r0]
    orr     r1, r1, #(1 << 4)
    str     r1, [r0]

    /* .data: copy initial values from their load address (flash) to RAM. */
    ldr     r0, =__data_start__
    ldr     r1, =__data_end__
    ldr     r2, =__data_load__
1:  cmp     r0, r1
    bhs     2f
    ldr     r3, [r2], #4
    str     r3, [r0], #4
    b       1b
2:
    /* .bss: zero. */
    ldr     r0, =__bss_start__
    ldr     r1, =__bss_end__
    movs    r2, #0
3:  cmp     r0, r1
    bhs     4f
    str     r2, [r0], #4
    b       3b
4:
    bl      main
    /* main's return value (r0) becomes the exit status; cm_exit never returns. */
    b       cm_exit
    .size Reset_Handler, . - Reset_Handler
    .ltorg

/* ---------------------------------------------------------------- faults */
    .section .text.cm_fault_entry, "ax", %progbits
    .global cm_fault_entry
    .type cm_fault_entry, %function
    .thumb_func
cm_fault_entry:
    /* EXC_RETURN bit 2 says which stack holds the exception frame. */
    tst     lr, #4
    ite     eq
    mrseq   r0, msp
    mrsne   r0, psp
    mov     r1, lr
    /* The fault may be a stack overflow: report from a stack of our own so the report
     * itself cannot fault again (a fault inside HardFault locks the core up, and a locked-up
     * QEMU guest just hangs). We never return, so abandoning the old stack is fine. */
    ldr     r2, =cm_fault_stack_top
    mov     sp, r2
    b       cm_fault_report
    .size cm_fault_entry, . - cm_fault_entry
    .ltorg

    .section .bss.cm_fault_stack, "aw", %nobits
    .align 3
cm_fault_stack:
    .space 512
cm_fault_stack_top:
