/* The part of the controller that the CAN app and the offline simulator share: measurement
 * from a State frame, the position reference of the scenario, one call of the generated
 * MPTSC controller and the Command it turns into. Sharing it is what lets a test demand
 * that the rig's trajectory equals the offline one. */
#ifndef ECP220_LOOP_H
#define ECP220_LOOP_H

#include <stddef.h>
#include <stdint.h>
#include "ecp220_mptsc.h"
#include "ecp220_frames.h"

#if ECP220_NX != 2 || ECP220_NU != 1
#error "the ECP 220 app expects states (position, velocity) and one input (current)"
#endif

#define ECP220_MAX_REF 64

/* Piecewise-constant reference: from t[i] on, r = r[i] (the example's simulation block). */
typedef struct {
    int n;
    double t[ECP220_MAX_REF];
    double r[ECP220_MAX_REF][ECP220_NX];
} ecp220_ref_t;

/* Parses "t,r1,r2;t,r1,r2;..." with ascending t. Returns 0, or -1 with a message. */
int ecp220_ref_parse(ecp220_ref_t *ref, const char *text, char *err, size_t errlen);
void ecp220_ref_at(const ecp220_ref_t *ref, double t, ecp220_real_t r[ECP220_NX]);

/* The controller's velocity: the encoder counts differenced over the plant ticks since the
 * State the previous control step used. The DSP's own estimate (the State's Velocity, a
 * 5 ms window) covers half a 10 ms period, so a load that creeps at less than one count
 * per 5 ms (77 mrad/s) reads 0 in most periods and 77 mrad/s in the rest, at whatever
 * instant an edge falls in the window: against static friction the disturbance estimator
 * then lets the creep run past the reference, by up to 3.8 counts with 1 to 8 ms of
 * latency in the offline emulator (0.19 to 0.41 counts over the period: ecp220_sim
 * --latency-us, test_ecp220_rig.py). A period without a step (held, skipped) keeps the
 * counts, and the next difference spans it: falling back to the DSP there read a creep as
 * 0 just as the load broke away (ecp220_sim --skip: one skipped period anywhere in three
 * 4 s segments left 15 of 1,200 positions more than a count off, 10 with the difference).
 * The DSP's estimate is the fallback where no difference is known: the first State, after
 * the safe state, a plant that stalled. */
typedef struct {
    int32_t counts;          /* of the State the previous step used */
    int have;                /* counts is known */
} ecp220_velocity_t;

/* No State since the safe state: the next measurement takes the DSP's velocity. */
void ecp220_velocity_forget(ecp220_velocity_t *v);

/* x1 [rad] from encoder counts; x2 [rad/s] the counts' difference over `ticks` plant ticks
 * since the State the previous step used, or the DSP velocity when ticks is 0 or no such
 * State is known. Remembers s for the next step. */
void ecp220_measure(ecp220_velocity_t *v, const struct ecp220_frames_state_t *s, int ticks,
                    ecp220_real_t x[ECP220_NX]);

/* A period without a controller step (held: no State arrived; skipped: a missed deadline).
 * The disturbance estimator's prediction is of the State after the last step: the next
 * State is compared with nothing rather than with a prediction for an earlier instant,
 * which would read the lost period's motion as disturbance. */
void ecp220_missed_period(ecp220_ctl_t *ctl);

typedef struct {
    ecp220_real_t u;         /* what the controller asked for [A] */
    int status;              /* MPTSC_* of ecp220_step */
    int16_t current_ma;      /* what goes on the bus */
} ecp220_decision_t;

/* One control step; fills the Command (Enable on) and the decision. */
void ecp220_control(ecp220_ctl_t *ctl, const ecp220_real_t x[ECP220_NX],
                    const ecp220_real_t r[ECP220_NX], struct ecp220_frames_command_t *cmd,
                    ecp220_decision_t *dec);
/* Command of the safe state: zero current, Enable off. */
void ecp220_safe_command(struct ecp220_frames_command_t *cmd);

#endif
