/*
 * plain_ecp220.c: MPTSC for the ECP 220 drive (examples/ecp220.yaml) as a control
 * engineer would write it by hand, without a generator: one candidate at a time,
 * the model as a function f(x, u) (libm's tanhf for the friction), explicit Euler
 * x + dt*f(x, u), the stage cost (x - r)^T Q (x - r), the adaptive candidate mapping
 * evaluated every step. Benchmark baseline only (host_tests/bench/speed.py); semantics
 * of DESIGN.md section 3.
 */
#include <math.h>

#include "baselines.h"

#ifndef BASELINE_NCAND
#define BASELINE_NCAND 15
#endif

#define NX 2
#define NP 10                      /* horizon 0.1 s / dt */
#define NCAND BASELINE_NCAND

static const float dt = 0.01f;
static const float J2 = 3.39e-2f;     /* load inertia [N m s^2 / rad] */
static const float k1 = 9.5e-2f;      /* motor constant [N m / A] */
static const float tau_c = 9.39e-2f;  /* static friction torque [N m] */
static const float d = 1.93e-2f;      /* damping [N m s / rad] */
static const float beta = 5.37f;      /* friction smoothing [s / rad] */
static const float u_min = -1.0f;
static const float u_max = 1.0f;
static const float x2_min = -5.0f;
static const float x2_max = 5.0f;
static const float Q[NX][NX] = {{1.0f, 0.0f}, {0.0f, 0.006f}};
static const int order = 3;        /* adaptive grid: polynomial order m */
static const float slope = 0.0f;   /* and slope alpha */

/* x' = f(x, u) */
static void f(const float x[NX], float u, float dx[NX])
{
    dx[0] = x[1];
    dx[1] = -(tau_c * tanhf(beta * x[1]) + d * x[1]) / J2 + 4.0f * k1 * u / J2;
}

static float clamp_u(float u)
{
    return u < u_min ? u_min : (u > u_max ? u_max : u);
}

/* Paper eq. 6 on [u_min, u_max]: f(-1) = u_min, f(1) = u_max, f(0) = up, f'(0) = alpha. */
static float adaptive(float s, float up, float alpha)
{
    float m = 1.0f;
    int k;
    for (k = 0; k < order; ++k) {
        m *= fabsf(s);
    }
    if (s >= 0.0f) {
        return up + alpha * s + (u_max - up - alpha) * m;
    }
    return up + alpha * s + (u_min - up + alpha) * m;
}

int32_t plain_ecp220_ncand(void) { return NCAND; }

void plain_ecp220_init(plain_ecp220_ctl_t *ctl)
{
    ctl->u_prev[0] = 0.0f;
    ctl->alpha = slope;
    ctl->index = -1;
    ctl->cost = 0.0f;
    ctl->violation = 0.0f;
}

static int bad_input(plain_ecp220_ctl_t *ctl, float u[1])
{
    u[0] = 0.0f;   /* safe input */
    ctl->index = -1;
    ctl->cost = 0.0f;
    ctl->violation = 0.0f;
    return BASELINE_BAD_INPUT;
}

int plain_ecp220_step(plain_ecp220_ctl_t *ctl, const float x0[NX], const float r[NX], float u[1])
{
    const float up = clamp_u(ctl->u_prev[0]);
    int best = -1, best_feasible = 0;
    float best_j = 0.0f, best_v = 0.0f, best_u = 0.0f;
    int i, l, a, b;

    for (a = 0; a < NX; ++a) {
        if (!isfinite(x0[a]) || !isfinite(r[a])) {
            return bad_input(ctl, u);
        }
    }
    for (i = 0; i < NCAND; ++i) {
        const float s = -1.0f + 2.0f * (float)i / (float)(NCAND - 1);
        const float ui = clamp_u(adaptive(s, up, ctl->alpha));
        float x[NX], dx[NX], e[NX];
        float j = 0.0f, v = 0.0f;
        int feasible;
        for (a = 0; a < NX; ++a) {
            x[a] = x0[a];
        }
        for (l = 1; l <= NP; ++l) {
            float stage = 0.0f;
            f(x, ui, dx);
            for (a = 0; a < NX; ++a) {
                x[a] = x[a] + dt * dx[a];
                e[a] = x[a] - r[a];
            }
            for (a = 0; a < NX; ++a) {
                for (b = 0; b < NX; ++b) {
                    stage += e[a] * Q[a][b] * e[b];
                }
            }
            j += stage;
            if (x[1] > x2_max) {
                v += x[1] - x2_max;
            }
            if (x[1] < x2_min) {
                v += x2_min - x[1];
            }
        }
        j *= dt;
        if (!isfinite(j) || !isfinite(v)) {
            continue;   /* a diverged prediction is never chosen */
        }
        feasible = v == 0.0f;
        if (best < 0 || feasible > best_feasible ||
            (feasible == best_feasible && (feasible ? j < best_j : v < best_v))) {
            best = i;
            best_feasible = feasible;
            best_j = j;
            best_v = v;
            best_u = ui;
        }
    }
    if (best < 0) {
        return bad_input(ctl, u);
    }
    u[0] = best_u;
    ctl->u_prev[0] = best_u;
    ctl->index = best;
    ctl->cost = best_j;
    ctl->violation = best_v;
    return best_feasible ? BASELINE_OK : BASELINE_INFEASIBLE;
}
