/*
 * baseline_batch.c: double-precision batch ABI around one hand-written baseline of
 * baselines.h, for the decision tests (ctypes, host_tests/bench/baselines.py). Compiled
 * with -DBASELINE=<prefix>, e.g. -DBASELINE=plain_vanderpol. Not timed.
 */
#include <stddef.h>
#include <stdint.h>

#include "baselines.h"

#ifndef BASELINE
#error "compile with -DBASELINE=<prefix of baselines.h>"
#endif
#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)
#define CTL_T CAT(BASELINE, _ctl_t)

/* Open-loop decisions for n rows (x, r, u_prev), each from a fresh controller, like the
 * generated host shim's _host_batch. */
void CAT(BASELINE, _batch)(int32_t n, const double *X, const double *R, const double *UP,
    double *U, int32_t *index, int32_t *status, double *cost, double *violation)
{
    int32_t k;
    for (k = 0; k < n; ++k) {
        CTL_T ctl;
        float x[2], r[2], u[1];
        x[0] = (float)X[2 * k];
        x[1] = (float)X[2 * k + 1];
        r[0] = (float)R[2 * k];
        r[1] = (float)R[2 * k + 1];
        CAT(BASELINE, _init)(&ctl);
        ctl.u_prev[0] = (float)UP[k];
        status[k] = CAT(BASELINE, _step)(&ctl, x, r, u);
        U[k] = (double)u[0];
        index[k] = ctl.index;
        cost[k] = (double)ctl.cost;
        violation[k] = (double)ctl.violation;
    }
}

/* n steps of one controller, in order (u_prev evolves as in a closed loop); u_prev0 is its
 * first u_prev. U_PREV_AFTER[k]: ctl.u_prev after step k. */
void CAT(BASELINE, _sequence)(int32_t n, const double *X, const double *R, double u_prev0,
    double *U, int32_t *status, double *u_prev_after)
{
    CTL_T ctl;
    int32_t k;
    CAT(BASELINE, _init)(&ctl);
    ctl.u_prev[0] = (float)u_prev0;
    for (k = 0; k < n; ++k) {
        float x[2], r[2], u[1];
        x[0] = (float)X[2 * k];
        x[1] = (float)X[2 * k + 1];
        r[0] = (float)R[2 * k];
        r[1] = (float)R[2 * k + 1];
        status[k] = CAT(BASELINE, _step)(&ctl, x, r, u);
        U[k] = (double)u[0];
        u_prev_after[k] = (double)ctl.u_prev[0];
    }
}

int32_t CAT(BASELINE, _batch_ncand)(void) { return CAT(BASELINE, _ncand)(); }
