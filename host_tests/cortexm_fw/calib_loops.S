/*
 * Loops of known instruction count for calibrating the SysTick instruction counter.
 * Each takes n >= 1 in r0 and executes exactly (per iteration) * n + (fixed) instructions,
 * counted by hand below; the host test relies on these numbers, so keep them in sync.
 * Under QEMU -icount every instruction counts 1, whatever its cycle cost on silicon, so the
 * loops deliberately mix single-cycle ALU operations with loads, stores, multiplies and
 * divides.
 */
    .syntax unified
    .thumb

/* calib_alu(n): 4 per iteration, 1 fixed (bx). */
    .section .text.calib_alu, "ax", %progbits
    .global calib_alu
    .type calib_alu, %function
    .thumb_func
calib_alu:
1:  adds    r1, r1, #1
    eors    r2, r2, r1
    subs    r0, r0, #1
    bne     1b
    bx      lr
    .size calib_alu, . - calib_alu

/* calib_pad3(n): 3 per iteration, 1 fixed. Used as padding that shifts the phase against
 * the SysTick edges; 3 is coprime to 40, so random paddings reach every phase. */
    .section .text.calib_pad3, "ax", %progbits
    .global calib_pad3
    .type calib_pad3, %function
    .thumb_func
calib_pad3:
1:  adds    r1, r1, #1
    subs    r0, r0, #1
    bne     1b
    bx      lr
    .size calib_pad3, . - calib_pad3

/* calib_mem(n): 10 per iteration, 4 fixed (push, ldr, pop, bx). */
    .section .text.calib_mem, "ax", %progbits
    .global calib_mem
    .type calib_mem, %function
    .thumb_func
calib_mem:
    push    {r4, r5}
    ldr     r3, =calib_scratch
1:  ldr     r1, [r3]
    mul     r2, r1, r1
    udiv    r2, r2, r0
    str     r2, [r3, #4]
    adds    r1, r1, #3
    str     r1, [r3]
    eor     r4, r4, r2
    add     r5, r5, r4, lsl #1
    subs    r0, r0, #1
    bne     1b
    pop     {r4, r5}
    bx      lr
    .size calib_mem, . - calib_mem
    .ltorg

#if defined(__ARM_FP)
/* calib_fpu(n): 5 per iteration, 3 fixed (vmov, vmov, bx). VDIV takes 14 cycles on a real
 * M4F and counts 1 here. */
    .section .text.calib_fpu, "ax", %progbits
    .global calib_fpu
    .type calib_fpu, %function
    .thumb_func
calib_fpu:
    vmov.f32 s0, #1.0
    vmov.f32 s1, #1.5
1:  vmul.f32 s2, s0, s1
    vadd.f32 s0, s2, s1
    vdiv.f32 s0, s0, s1
    subs    r0, r0, #1
    bne     1b
    bx      lr
    .size calib_fpu, . - calib_fpu
#endif

    .section .bss.calib_scratch, "aw", %nobits
    .align 2
calib_scratch:
    .space 8
