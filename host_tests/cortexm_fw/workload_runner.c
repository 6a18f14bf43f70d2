/*
 * QEMU stand-in for the board image's main() (targets/stm32f4/main.c): runs the linked
 * cm_workload step by step and prints the same line per step,
 *
 *   step <i> <status> <insns> [report]
 *
 * with the SysTick instruction counter (one span per step, +-40) in place of the DWT
 * cycle counter. Lets the tests run the very workload object the board image links
 * (cm_replay_workload.c) on the same core, and check its decisions.
 */
#include "cm_counter.h"
#include "cm_platform.h"
#include "cm_workload.h"

int main(void);
int main(void)
{
    cm_counter_start();
    cm_puts("workload ");
    cm_puts(cm_workload.name);
    cm_puts(" steps ");
    cm_put_u32(cm_workload.steps);
    cm_putc('\n');
    if (cm_workload.init != 0) {
        cm_workload.init();
    }
    for (uint32_t i = 0u; i < cm_workload.steps; i++) {
        uint64_t t0 = cm_counter_read();
        int status = cm_workload.step(i);
        uint64_t t1 = cm_counter_read();
        cm_puts("step ");
        cm_put_u32(i);
        cm_putc(' ');
        cm_put_i32((int32_t)status);
        cm_putc(' ');
        cm_put_u64(t1 - t0);
        if (cm_workload.report != 0) {
            cm_putc(' ');
            cm_workload.report(i);
        }
        cm_putc('\n');
    }
    return 0;
}
