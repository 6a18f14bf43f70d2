/*
 * A complete host program around the generated Van der Pol controller: what firmware
 * does every sample (read state, step, apply), with the plant simulated in double by
 * explicit Euler. Build (see README.md):
 *
 *   mptsc-gen examples/vanderpol.yaml -o build/vanderpol
 *   cc -std=c99 -O2 -Ibuild/vanderpol targets/host/vanderpol_closed_loop.c \
 *      build/vanderpol/vanderpol_mptsc.c -o vdp && ./vdp
 */
#include <stdio.h>

#include "vanderpol_mptsc.h"

/* The plant: x1' = x2, x2' = -(x1^2 - 1) x2 - x1 + u, one Euler step of dt. */
static void plant_step(double x[2], double u)
{
    const double dt = (double)VANDERPOL_DT;
    const double x1 = x[0], x2 = x[1];
    x[0] = x1 + dt * x2;
    x[1] = x2 + dt * (-(x1 * x1 - 1.0) * x2 - x1 + u);
}

int main(void)
{
    static vanderpol_ctl_t ctl;           /* all controller state; static, no heap */
    double plant[2] = {0.0, 0.0};
    double worst_x2 = 0.0;
    int k, counts[3] = {0, 0, 0};

    vanderpol_init(&ctl);
    for (k = 0; k < 1600; ++k) {          /* 16 s at 100 Hz */
        vanderpol_real_t x[VANDERPOL_NX], r[VANDERPOL_NX], u[VANDERPOL_NU];
        int status;

        x[VANDERPOL_X_X1] = (vanderpol_real_t)plant[0];     /* "read the sensors" */
        x[VANDERPOL_X_X2] = (vanderpol_real_t)plant[1];
        r[VANDERPOL_X_X1] = (vanderpol_real_t)(k < 800 ? 0.8 : -0.5);
        r[VANDERPOL_X_X2] = (vanderpol_real_t)0.0;

        status = vanderpol_step(&ctl, x, r, u);
        if (status == MPTSC_BAD_INPUT) {
            fprintf(stderr, "step %d: bad measurement, safe input applied\n", k);
        }
        counts[status]++;
        plant_step(plant, (double)u[VANDERPOL_U_U]);       /* "write the actuator" */
        if (plant[1] > worst_x2) worst_x2 = plant[1];
        if (-plant[1] > worst_x2) worst_x2 = -plant[1];
    }
    printf("final x1 %.4f (reference -0.5), max |x2| %.4f (limit 0.3), ok %d, infeasible %d, bad %d\n",
           plant[0], worst_x2, counts[0], counts[1], counts[2]);
    return (plant[0] > -0.52 && plant[0] < -0.48 && worst_x2 <= 0.3 + 1e-6) ? 0 : 1;
}
