/*
 * speed_driver.c: times one controller on a recorded closed loop (host_tests/bench/speed.py).
 *
 * Built once per benchmark row with two headers written by speedrun.py:
 *   speed_adapter.h  includes the controller's header and defines BENCH_CTL_T, BENCH_REAL_T,
 *                    BENCH_INIT(ctl) and BENCH_STEP(ctl, x, r, u) (the controller's own step
 *                    function, in its own scalar type: float, double or Q-format int32);
 *   speed_table.h    BENCH_ROWS rows of (x_k, r_k, u_prev_k) in BENCH_REAL_T.
 * The controller is compiled in its own translation unit (no LTO), so its step is a real
 * call, as in firmware.
 *
 *   speed_driver time SECONDS   one warm-up pass, then passes over the table for at least
 *                               SECONDS (at least 5, at most 100000): prints one JSON line
 *                               with each pass's ns per step (wall clock, and the thread's
 *                               CPU time around it), and per-step times of three more
 *                               passes (TSC on x86-64, timer overhead subtracted)
 *   speed_driver count          one pass, nothing timed: for callgrind --toggle-collect=<step>
 * Each row (x_k, r_k, u_prev_k) sets ctl.u_prev before the step, so every controller sees
 * the same workload.
 */
#define _POSIX_C_SOURCE 200809L
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "speed_adapter.h"
#include "speed_table.h"

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <x86intrin.h>
#define HAVE_TSC 1
#else
#define HAVE_TSC 0
#endif

#define MAX_PASSES 100000
#define STEP_PASSES 3   /* passes whose steps are timed one by one */

static BENCH_CTL_T ctl;
static volatile long sink;   /* keeps the steps' results alive */
static int32_t status_count[3];
static double pass_ns[MAX_PASSES];
static double pass_cpu_ns[MAX_PASSES];
static double step_ticks[STEP_PASSES * BENCH_ROWS];

static double clock_ns(clockid_t id)
{
    struct timespec t;
    clock_gettime(id, &t);
    return (double)t.tv_sec * 1e9 + (double)t.tv_nsec;
}

static double now_ns(void) { return clock_ns(CLOCK_MONOTONIC); }

static uint64_t ticks(void)
{
#if HAVE_TSC
    unsigned int aux;
    uint64_t t;
    _mm_lfence();
    t = __rdtscp(&aux);
    _mm_lfence();
    return t;
#else
    return (uint64_t)now_ns();
#endif
}

static long pass(int count_status)
{
    BENCH_REAL_T u[1];
    long acc = 0;
    int32_t k;
    for (k = 0; k < BENCH_ROWS; ++k) {
        int s;
        ctl.u_prev[0] = bench_up[k];
        s = BENCH_STEP(&ctl, bench_x[k], bench_r[k], u);
        acc += (long)s + (long)ctl.index;
        if (count_status && s >= 0 && s < 3) {
            status_count[s] += 1;
        }
    }
    return acc;
}

static long pass_steps(double *out)
{
    BENCH_REAL_T u[1];
    long acc = 0;
    int32_t k;
    for (k = 0; k < BENCH_ROWS; ++k) {
        uint64_t t0, t1;
        int s;
        ctl.u_prev[0] = bench_up[k];
        t0 = ticks();
        s = BENCH_STEP(&ctl, bench_x[k], bench_r[k], u);
        t1 = ticks();
        out[k] = (double)(t1 - t0);
        acc += (long)s + (long)ctl.index;
    }
    return acc;
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : (x > y ? 1 : 0);
}

int main(int argc, char **argv)
{
    BENCH_INIT(&ctl);
    if (argc == 2 && strcmp(argv[1], "count") == 0) {
        sink += pass(1);
        printf("{\"rows\": %d, \"status\": [%d, %d, %d]}\n", BENCH_ROWS, (int)status_count[0],
               (int)status_count[1], (int)status_count[2]);
        return 0;
    }
    if (argc == 3 && strcmp(argv[1], "time") == 0) {
        const double seconds = atof(argv[2]);
        double t_start, t_end, overhead[257], ns_per_tick;
        uint64_t k_start, k_end;
        int n = 0, i;
        sink += pass(1);   /* warm-up; statuses of one pass */
        t_start = now_ns();
        k_start = ticks();
        while (n < MAX_PASSES && (n < 5 || now_ns() - t_start < seconds * 1e9)) {
            /* CPU time around wall time: a pass whose wall time exceeds its CPU time was
             * preempted (the analysis drops it) */
            const double c0 = clock_ns(CLOCK_THREAD_CPUTIME_ID), t0 = now_ns();
            double t1;
            sink += pass(0);
            t1 = now_ns();
            pass_cpu_ns[n] = (clock_ns(CLOCK_THREAD_CPUTIME_ID) - c0) / BENCH_ROWS;
            pass_ns[n++] = (t1 - t0) / BENCH_ROWS;
        }
        for (i = 0; i < STEP_PASSES; ++i) {
            sink += pass_steps(step_ticks + (ptrdiff_t)i * BENCH_ROWS);
        }
        for (i = 0; i < 257; ++i) {   /* cost of the timing itself */
            const uint64_t t0 = ticks();
            overhead[i] = (double)(ticks() - t0);
        }
        qsort(overhead, 257, sizeof overhead[0], cmp_double);
        k_end = ticks();
        t_end = now_ns();
        ns_per_tick = HAVE_TSC ? (t_end - t_start) / (double)(k_end - k_start) : 1.0;
        printf("{\"rows\": %d, \"status\": [%d, %d, %d], \"tsc\": %d, \"ns_per_tick\": %.9g, "
               "\"overhead_ticks\": %.1f, \"pass_ns\": [", BENCH_ROWS, (int)status_count[0],
               (int)status_count[1], (int)status_count[2], HAVE_TSC, ns_per_tick, overhead[128]);
        for (i = 0; i < n; ++i) {
            printf("%s%.3f", i ? ", " : "", pass_ns[i]);
        }
        printf("], \"pass_cpu_ns\": [");
        for (i = 0; i < n; ++i) {
            printf("%s%.3f", i ? ", " : "", pass_cpu_ns[i]);
        }
        printf("], \"step_ns\": [");
        for (i = 0; i < STEP_PASSES * BENCH_ROWS; ++i) {
            printf("%s%.1f", i ? ", " : "", (step_ticks[i] - overhead[128]) * ns_per_tick);
        }
        printf("]}\n");
        return 0;
    }
    fprintf(stderr, "usage: %s time SECONDS | count\n", argv[0]);
    return 2;
}
