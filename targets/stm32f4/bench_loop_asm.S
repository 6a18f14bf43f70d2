/* bench_loop_run(n), n >= 1: exactly 4 n + 1 instructions (the same body as the QEMU
 * calibration loop calib_alu), kept in assembly so the count does not depend on the
 * compiler. */
    .syntax unified
    .thumb
    .section .text.bench_loop_run, "ax", %progbits
    .global bench_loop_run
    .type bench_loop_run, %function
    .thumb_func
bench_loop_run:
1:  adds    r1, r1, #1
    eors    r2, r2, r1
    subs    r0, r0, #1
    bne     1b
    bx      lr
    .size bench_loop_run, . - bench_loop_run
