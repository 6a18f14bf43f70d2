#include "ecp220_plant_model.h"

#include <math.h>

#define TWO_PI 6.283185307179586
#define H (1.0 / ECP220_PLANT_HZ)

void ecp220_plant_default_params(ecp220_plant_params_t *p)
{
    /* Paper, Sec. III-B. */
    p->J2 = 3.39e-2;
    p->k1 = 9.5e-2;
    p->tau_c = 9.39e-2;
    p->d = 1.93e-2;
}

int ecp220_plant_mismatch(ecp220_plant_params_t *p, double inertia_scale, double extra_coulomb)
{
    if (!(inertia_scale > 0.0) || !(extra_coulomb >= 0.0))
        return -1;
    p->J2 *= inertia_scale;
    p->tau_c += extra_coulomb;
    return 0;
}

int32_t ecp220_counts_of(double theta)
{
    return (int32_t)floor(theta * (ECP220_ENCODER_COUNTS / TWO_PI));
}

double ecp220_rad_of_counts(int32_t counts)
{
    return (double)counts * (TWO_PI / ECP220_ENCODER_COUNTS);
}

void ecp220_plant_init(ecp220_plant_t *pl, const ecp220_plant_params_t *p,
                       double theta0, double omega0)
{
    unsigned i;
    int32_t c0 = ecp220_counts_of(theta0);
    pl->p = *p;
    pl->theta = theta0;
    pl->omega = omega0;
    pl->current = 0.0;
    pl->head = 0;
    pl->steps = 0;
    /* A DSP that has been sampling a load at rest: no start-up velocity spike. */
    for (i = 0; i <= ECP220_VEL_WINDOW; i++)
        pl->hist[i] = c0;
}

int ecp220_plant_set_current(ecp220_plant_t *pl, double amps)
{
    int clamped = 1;
    if (amps != amps)                 /* NaN: an amplifier without a valid set-point is off */
        amps = 0.0;
    else if (amps > ECP220_CURRENT_LIMIT)
        amps = ECP220_CURRENT_LIMIT;
    else if (amps < -ECP220_CURRENT_LIMIT)
        amps = -ECP220_CURRENT_LIMIT;
    else
        clamped = 0;
    pl->current = amps;
    return clamped;
}

static double sgn(double v)
{
    return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0);
}

void ecp220_plant_step(ecp220_plant_t *pl)
{
    const ecp220_plant_params_t *p = &pl->p;
    double drive = 4.0 * p->k1 * pl->current;
    double w = pl->omega, wn, acc;

    if (w == 0.0) {
        if (fabs(drive) <= p->tau_c) {
            wn = 0.0;                        /* static friction holds the load */
        } else {
            acc = (drive - p->tau_c * sgn(drive)) / p->J2;
            wn = H * acc;
        }
    } else {
        acc = (drive - p->tau_c * sgn(w) - p->d * w) / p->J2;
        wn = w + H * acc;
        if (wn * w < 0.0)
            wn = 0.0;                        /* friction cannot reverse the motion by itself */
    }
    pl->theta += 0.5 * H * (w + wn);
    pl->omega = wn;
    pl->steps++;
    pl->head = (pl->head + 1u) % (ECP220_VEL_WINDOW + 1u);
    pl->hist[pl->head] = ecp220_counts_of(pl->theta);
}

int32_t ecp220_plant_counts(const ecp220_plant_t *pl)
{
    return pl->hist[pl->head];
}

double ecp220_plant_velocity(const ecp220_plant_t *pl)
{
    unsigned oldest = (pl->head + 1u) % (ECP220_VEL_WINDOW + 1u);
    int32_t diff = pl->hist[pl->head] - pl->hist[oldest];
    return ecp220_rad_of_counts(diff) * (ECP220_PLANT_HZ / (double)ECP220_VEL_WINDOW);
}
