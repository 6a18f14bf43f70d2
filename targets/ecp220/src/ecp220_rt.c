#include "ecp220_rt.h"

#include <errno.h>
#include <sched.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>

volatile sig_atomic_t ecp220_stop = 0;

static void on_stop(int sig)
{
    (void)sig;
    ecp220_stop = 1;
}

void ecp220_install_stop_handlers(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop;
    sigemptyset(&sa.sa_mask);
    /* No SA_RESTART: a blocking receive must return so the loop sees the flag. */
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
}

void ecp220_rt_setup(FILE *log, const char *tag, int prio)
{
    struct sched_param sp;
    int fifo_err = 0, lock_err = 0;
    memset(&sp, 0, sizeof sp);
    sp.sched_priority = prio;
    if (prio > 0 && sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
        fifo_err = errno;
    if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
        lock_err = errno;
    fprintf(log, "%s RT sched_fifo=%d prio=%d mlockall=%d%s%s%s%s\n", tag,
            prio > 0 && !fifo_err, prio > 0 && !fifo_err ? prio : 0, !lock_err,
            fifo_err ? " sched_error=" : "", fifo_err ? strerror(fifo_err) : "",
            lock_err ? " mlock_error=" : "", lock_err ? strerror(lock_err) : "");
}

void ecp220_sleep_until_us(uint64_t t_us)
{
    struct timespec ts;
    ts.tv_sec = (time_t)(t_us / 1000000u);
    ts.tv_nsec = (long)(t_us % 1000000u) * 1000L;
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR && !ecp220_stop)
        ;
}

int ecp220_cmp_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return (x > y) - (x < y);
}

uint32_t ecp220_quantile(const uint32_t *sorted, size_t n, double q)
{
    size_t rank;
    if (n == 0)
        return 0;
    rank = (size_t)(q * (double)n + 0.999999);
    if (rank < 1)
        rank = 1;
    if (rank > n)
        rank = n;
    return sorted[rank - 1];
}
