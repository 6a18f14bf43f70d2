/*
 * Default workload of the board image: a loop of known instruction count, so the image is
 * complete and its numbers mean something before any controller is linked in. Step i runs
 * bench_loop_run(n) with n = 250 * (1 + i % 4) iterations of 4 instructions; the report
 * prints the instruction count, so cycles / instructions (the CPI at 180 MHz with 5 wait
 * states and the ART accelerator on) can be read off each line.
 */
#include "cm_platform.h"
#include "cm_workload.h"

#define BENCH_LOOP_STEPS 16u

void bench_loop_run(uint32_t n);

static uint32_t bench_loop_n(uint32_t i)
{
    return 250u * (1u + i % 4u);
}

static int bench_loop_step(uint32_t i)
{
    bench_loop_run(bench_loop_n(i));
    return 0;
}

static void bench_loop_report(uint32_t i)
{
    /* 4 per iteration plus the return; see bench_loop_asm.S. */
    cm_puts("insns ");
    cm_put_u32(4u * bench_loop_n(i) + 1u);
}

const cm_workload_t cm_workload = {
    "known_loop", BENCH_LOOP_STEPS, 0, bench_loop_step, bench_loop_report,
};
