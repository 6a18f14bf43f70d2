/*
 * A workload that a target's benchmark main() times step by step.
 *
 * The board image (targets/stm32f4/main.c) is fixed; what it measures is linked in as one
 * object defining `cm_workload`. Today that is a loop of known length
 * (targets/stm32f4/bench_loop.c); a generated controller plugs in the same way with a
 * replay table of recorded (state, reference) pairs, e.g.
 *
 *     static vanderpol_ctl_t ctl;
 *     static void init(void) { vanderpol_init(&ctl); }
 *     static int step(uint32_t i) { return vanderpol_step(&ctl, rx[i], rr[i], u); }
 *     static void report(uint32_t i) { ...print u[0]'s bits and ctl's chosen index... }
 *     const cm_workload_t cm_workload = {"vanderpol", REPLAY_STEPS, init, step, report};
 *
 * Only step() is timed; init() and report() run outside the measured span.
 */
#ifndef CM_WORKLOAD_H
#define CM_WORKLOAD_H

#include <stdint.h>

typedef struct {
    const char *name;
    uint32_t steps;                /* step() is called for i = 0 .. steps-1 */
    void (*init)(void);            /* once, before the first step; may be NULL */
    int (*step)(uint32_t i);       /* the measured work; returns a status to print */
    void (*report)(uint32_t i);    /* after step i, prints its result; may be NULL */
} cm_workload_t;

extern const cm_workload_t cm_workload;

#endif /* CM_WORKLOAD_H */
