/*
 * Instruction counter calibration: measures the hand-counted loops of calib_loops.S for
 * several lengths and prints one line per measurement; host_tests/test_cortexm_platform.py
 * checks them against the hand counts.
 *
 *   pair <k> <insns>                       back-to-back readings (the counter's overhead)
 *   loop <name> <n> <insns> <ticks>        one span around one call of the loop
 *   rep <name> <n> <reps> <insns>          one span around <reps> calls
 */
#include "cm_counter.h"
#include "cm_platform.h"

void calib_alu(uint32_t n);
void calib_mem(uint32_t n);
#if defined(__ARM_FP)
void calib_fpu(uint32_t n);
#endif

typedef void (*calib_fn)(uint32_t n);

static void measure(const char *name, calib_fn fn, uint32_t n)
{
    uint64_t c0 = cm_counter_ticks();
    fn(n);
    uint64_t c1 = cm_counter_ticks();
    cm_puts("loop ");
    cm_puts(name);
    cm_puts(" ");
    cm_put_u32(n);
    cm_puts(" ");
    cm_put_u64((c1 - c0) * CM_COUNTER_INSNS_PER_TICK);
    cm_puts(" ");
    cm_put_u64(c1 - c0);
    cm_puts("\n");
}

static void measure_reps(const char *name, calib_fn fn, uint32_t n, uint32_t reps)
{
    uint64_t t0 = cm_counter_read();
    for (uint32_t i = 0u; i < reps; i++) {
        fn(n);
    }
    uint64_t t1 = cm_counter_read();
    cm_puts("rep ");
    cm_puts(name);
    cm_puts(" ");
    cm_put_u32(n);
    cm_puts(" ");
    cm_put_u32(reps);
    cm_puts(" ");
    cm_put_u64(t1 - t0);
    cm_puts("\n");
}

static const uint32_t lengths[] = {
    1u, 2u, 3u, 7u, 10u, 33u, 100u, 1000u, 4567u, 10000u, 100000u, 1000000u, 10000000u,
};

int main(void);
int main(void)
{
    cm_counter_start();

    for (uint32_t k = 0u; k < 64u; k++) {
        uint64_t t0 = cm_counter_read();
        uint64_t t1 = cm_counter_read();
        cm_puts("pair ");
        cm_put_u32(k);
        cm_puts(" ");
        cm_put_u64(t1 - t0);
        cm_puts("\n");
    }

    for (uint32_t i = 0u; i < sizeof lengths / sizeof lengths[0]; i++) {
        measure("alu", calib_alu, lengths[i]);
        measure("mem", calib_mem, lengths[i]);
#if defined(__ARM_FP)
        measure("fpu", calib_fpu, lengths[i]);
#endif
    }
    /* Longer than one SysTick wrap (2^24 ticks = 671,088,640 instructions): exercises the
     * wrap interrupt that extends the 24-bit counter. */
    measure("alu", calib_alu, LONG_N);

    measure_reps("alu", calib_alu, 3u, 1000u);
    measure_reps("mem", calib_mem, 1u, 1000u);
    return 0;
}
