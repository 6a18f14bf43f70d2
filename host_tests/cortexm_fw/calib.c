/*
 * Instruction counter calibration: measures the hand-counted loops of calib_loops.S for
 * several lengths and prints one line per measurement; host_tests/test_cortexm_platform.py
 * checks them against the hand counts.
 *
 *   pairs <count> <sum> <zero> <one>       back-to-back readings (the counter's overhead):
 *                                          sum of the differences, how many were 0 and
 *                                          how many were one tick
 *   loop <name> <n> <insns>                one span around one call of the loop
 *   masked <name> <n> <insns>              same, with interrupts masked (PRIMASK)
 *   rep <name> <n> <reps> <insns>          one span around <reps> calls
 */
#include "cm_counter.h"
#include "cm_platform.h"

void calib_alu(uint32_t n);
void calib_mem(uint32_t n);
void calib_pad3(uint32_t n);
#if defined(__ARM_FP)
void calib_fpu(uint32_t n);
#endif

typedef void (*calib_fn)(uint32_t n);

static void measure(const char *name, calib_fn fn, uint32_t n)
{
    uint64_t t0 = cm_counter_read();
    fn(n);
    uint64_t t1 = cm_counter_read();
    cm_puts("loop ");
    cm_puts(name);
    cm_puts(" ");
    cm_put_u32(n);
    cm_puts(" ");
    cm_put_u64(t1 - t0);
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

/* 8.4e8 instructions: more than one SysTick wrap (6.7e8), less than two, for the masked
 * measurement. */
#define MASKED_N 210000000u
/* 1.4e9 instructions: two wraps with the interrupt enabled. */
#define LONG_N 350000000u
#define PAIRS 4000u

static const uint32_t lengths[] = {
    1u, 2u, 3u, 7u, 10u, 33u, 100u, 1000u, 4567u, 10000u, 100000u, 1000000u, 10000000u,
};

int main(void);
int main(void)
{
    cm_counter_start();

    /* A pair's position relative to the tick edges is shifted by a pseudo-random padding
     * of 3 * (1..16) + 1 instructions, so the pairs sample all 40 phases and their mean
     * converges to the true overhead (one pair alone only says "0 or 1 tick"). */
    uint32_t rng = 0x12345678u;
    uint64_t pair_sum = 0u;
    uint32_t pair_zero = 0u;
    uint32_t pair_one = 0u;
    for (uint32_t k = 0u; k < PAIRS; k++) {
        rng ^= rng << 13;
        rng ^= rng >> 17;
        rng ^= rng << 5;
        calib_pad3(1u + (rng & 15u));
        uint64_t t0 = cm_counter_read();
        uint64_t t1 = cm_counter_read();
        uint64_t d = t1 - t0;
        pair_sum += d;
        pair_zero += d == 0u ? 1u : 0u;
        pair_one += d == CM_COUNTER_INSNS_PER_TICK ? 1u : 0u;
    }
    cm_puts("pairs ");
    cm_put_u32(PAIRS);
    cm_puts(" ");
    cm_put_u64(pair_sum);
    cm_puts(" ");
    cm_put_u32(pair_zero);
    cm_puts(" ");
    cm_put_u32(pair_one);
    cm_puts("\n");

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

    /* With interrupts masked the wrap interrupt cannot run; one wrap inside the span must
     * still be counted (from the SysTick pending bit). */
    __asm__ volatile("cpsid i" ::: "memory");
    uint64_t m0 = cm_counter_read();
    calib_alu(MASKED_N);
    uint64_t m1 = cm_counter_read();
    __asm__ volatile("cpsie i" ::: "memory");
    cm_puts("masked alu ");
    cm_put_u32(MASKED_N);
    cm_puts(" ");
    cm_put_u64(m1 - m0);
    cm_puts("\n");
    /* The wrap that was pending is taken now; readings must carry on from where they were
     * and not count it a second time. */
    measure("alu", calib_alu, 1000u);

    measure_reps("alu", calib_alu, 3u, 1000u);
    measure_reps("mem", calib_mem, 1u, 1000u);
    return 0;
}
