/* Physics of the emulated ECP 220 (drive 2), shared by the CAN plant emulator and the offline
 * simulator so both produce the same trajectory for the same commands.
 *
 * J2 x'' + tau_c sign(x') + d x' = 4 k1 i   (paper eq. 13 with the true, discontinuous
 * Coulomb friction instead of the controller model's tanh), integrated at 1 kHz with
 * stick-slip handling: at rest the load stays put while |4 k1 i| <= tau_c, and a velocity
 * that would change sign within a step stops at zero first. The measurement is what the
 * real DSP gives: an incremental encoder (16384 counts/rev) and a velocity estimated from
 * encoder differences over a 5 ms window. */
#ifndef ECP220_PLANT_MODEL_H
#define ECP220_PLANT_MODEL_H

#include <stdint.h>

#define ECP220_ENCODER_COUNTS 16384
#define ECP220_PLANT_HZ 1000
#define ECP220_VEL_WINDOW 5          /* samples of the DSP velocity difference */
#define ECP220_CURRENT_LIMIT 1.0     /* A, amplifier limit */

typedef struct {
    double J2, k1, tau_c, d;
} ecp220_plant_params_t;

typedef struct {
    ecp220_plant_params_t p;
    double theta, omega;             /* true load angle [rad] and velocity [rad/s] */
    double current;                  /* applied current [A] */
    int32_t hist[ECP220_VEL_WINDOW + 1];
    unsigned head;
    uint64_t steps;
} ecp220_plant_t;

void ecp220_plant_default_params(ecp220_plant_params_t *p);
/* Model mismatch on purpose, for offset tests: the load's inertia times inertia_scale and
 * extra_coulomb [N m] of Coulomb friction on top of tau_c. Returns -1 (p unchanged) for a
 * scale that is not positive or a negative torque. */
int ecp220_plant_mismatch(ecp220_plant_params_t *p, double inertia_scale, double extra_coulomb);
void ecp220_plant_init(ecp220_plant_t *pl, const ecp220_plant_params_t *p,
                       double theta0, double omega0);
/* Sets the drive current; returns 1 if it had to be clamped to +-ECP220_CURRENT_LIMIT. */
int ecp220_plant_set_current(ecp220_plant_t *pl, double amps);
/* Advances by one 1 ms step and samples the encoder. */
void ecp220_plant_step(ecp220_plant_t *pl);
int32_t ecp220_plant_counts(const ecp220_plant_t *pl);
/* DSP velocity estimate [rad/s]. */
double ecp220_plant_velocity(const ecp220_plant_t *pl);
/* Encoder counts of an angle (floor, as an incremental counter would read). */
int32_t ecp220_counts_of(double theta);
double ecp220_rad_of_counts(int32_t counts);

#endif
