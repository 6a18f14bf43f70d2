/*
 * NUCLEO-F446RE benchmark image: brings the board up at 180 MHz, then times every step of
 * the linked workload (cm_workload.h) with the DWT cycle counter and prints one line per
 * step and a summary over the ST-LINK virtual COM port (115200 8N1):
 *
 *   step <i> <status> <cycles>[ <workload report>]
 *   summary <name> steps <n> min <c> max <c> mean <c> mean_ns <t>
 *
 * The workload is whatever object defines `cm_workload`: the known loop of bench_loop.c by
 * default, a generated controller with a replay table later (see cm_workload.h). This
 * file does not change for that.
 */
#include "board.h"
#include "cm_platform.h"
#include "cm_workload.h"
#include "dwt.h"

int main(void);
int main(void)
{
    board_clock_status_t clock = board_init();
    uint32_t hz = board_sysclk_hz();

    cm_puts("\nmptsc stm32f4 benchmark\nclock ");
    cm_put_u32(hz);
    cm_puts(" Hz from ");
    cm_puts(board_clock_source());
    cm_puts(" (");
    cm_puts(board_clock_status_text(clock));
    cm_puts(")\n");
    if (!dwt_init()) {
        cm_puts("no DWT cycle counter on this part\n");
        return 3;
    }
    uint32_t overhead = dwt_overhead();
    cm_puts("workload ");
    cm_puts(cm_workload.name);
    cm_puts(" steps ");
    cm_put_u32(cm_workload.steps);
    cm_puts(" counter_overhead ");
    cm_put_u32(overhead);
    cm_puts(" (subtracted)\n");

    if (cm_workload.init != 0) {
        cm_workload.init();
    }
    uint32_t min = UINT32_MAX;
    uint32_t max = 0u;
    uint64_t sum = 0u;
    for (uint32_t i = 0u; i < cm_workload.steps; i++) {
        uint32_t c0 = dwt_cycles();
        int status = cm_workload.step(i);
        uint32_t c1 = dwt_cycles();
        uint32_t cycles = c1 - c0 - overhead;
        min = cycles < min ? cycles : min;
        max = cycles > max ? cycles : max;
        sum += cycles;
        cm_puts("step ");
        cm_put_u32(i);
        cm_puts(" ");
        cm_put_i32((int32_t)status);
        cm_puts(" ");
        cm_put_u32(cycles);
        if (cm_workload.report != 0) {
            cm_puts(" ");
            cm_workload.report(i);
        }
        cm_puts("\n");
    }
    if (cm_workload.steps == 0u) {
        cm_puts("workload has no steps\n");
        return 4;
    }
    uint64_t mean = sum / cm_workload.steps;
    cm_puts("summary ");
    cm_puts(cm_workload.name);
    cm_puts(" steps ");
    cm_put_u32(cm_workload.steps);
    cm_puts(" min ");
    cm_put_u32(min);
    cm_puts(" max ");
    cm_put_u32(max);
    cm_puts(" mean ");
    cm_put_u64(mean);
    cm_puts(" mean_ns ");
    /* ns = cycles * 1e9 / hz, in integers: hz is a multiple of 1 MHz here. */
    cm_put_u64(mean * 1000u / (hz / 1000000u));
    cm_puts("\n");
    return 0;
}
