/*
 * Step-shaped functions (the signature of <name>_step) of known instruction count, for
 * the timing loop of replay.c. Counted by hand; host_tests/test_cortexm_replay.py relies
 * on these numbers.
 */
    .syntax unified
    .thumb

/* replay_empty_step: 2 instructions (movs, bx). Its span is the timing loop's own cost. */
    .section .text.replay_empty_step, "ax", %progbits
    .global replay_empty_step
    .type replay_empty_step, %function
    .thumb_func
replay_empty_step:
    movs    r0, #0
    bx      lr
    .size replay_empty_step, . - replay_empty_step

/* replay_known_step: movw + 3001 * (subs, bne) + movs + bx = 6005 instructions. */
    .section .text.replay_known_step, "ax", %progbits
    .global replay_known_step
    .type replay_known_step, %function
    .thumb_func
replay_known_step:
    movw    r12, #3001
1:  subs    r12, r12, #1
    bne     1b
    movs    r0, #0
    bx      lr
    .size replay_known_step, . - replay_known_step
