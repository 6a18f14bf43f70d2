/* Small helpers the two real-time programs share: absolute-time sleeping, SCHED_FIFO and
 * mlockall when the process may use them, a stop flag for SIGINT/SIGTERM. */
#ifndef ECP220_RT_H
#define ECP220_RT_H

#include <signal.h>
#include <stdint.h>
#include <stdio.h>

extern volatile sig_atomic_t ecp220_stop;

void ecp220_install_stop_handlers(void);
/* Tries SCHED_FIFO at prio and mlockall; prints one line saying what it got. */
void ecp220_rt_setup(FILE *log, const char *tag, int prio);
/* Sleeps until the CLOCK_MONOTONIC instant t_us. */
void ecp220_sleep_until_us(uint64_t t_us);
int ecp220_cmp_u32(const void *a, const void *b);
/* q-quantile (0..1) of a sorted array, nearest rank. */
uint32_t ecp220_quantile(const uint32_t *sorted, size_t n, double q);

#endif
