#include "ecp220_loop.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include "ecp220_plant_model.h"

int ecp220_ref_parse(ecp220_ref_t *ref, const char *text, char *err, size_t errlen)
{
    const char *p = text;
    char *end;
    int i;

    ref->n = 0;
    while (*p) {
        if (ref->n >= ECP220_MAX_REF) {
            snprintf(err, errlen, "reference: more than %d points", ECP220_MAX_REF);
            return -1;
        }
        errno = 0;
        ref->t[ref->n] = strtod(p, &end);
        if (end == p || errno) {
            snprintf(err, errlen, "reference point %d: expected a start time at '%s'",
                     ref->n + 1, p);
            return -1;
        }
        p = end;
        for (i = 0; i < ECP220_NX; i++) {
            if (*p != ',') {
                snprintf(err, errlen, "reference point %d: expected ',' and %d state values "
                         "after the time, found '%s'", ref->n + 1, ECP220_NX, p);
                return -1;
            }
            p++;
            ref->r[ref->n][i] = strtod(p, &end);
            if (end == p || !isfinite(ref->r[ref->n][i])) {
                snprintf(err, errlen, "reference point %d: value %d is not a finite number "
                         "at '%s'", ref->n + 1, i + 1, p);
                return -1;
            }
            p = end;
        }
        if (ref->n > 0 && !(ref->t[ref->n] > ref->t[ref->n - 1])) {
            snprintf(err, errlen, "reference point %d: start times must ascend", ref->n + 1);
            return -1;
        }
        ref->n++;
        if (*p == ';')
            p++;
        else if (*p) {
            snprintf(err, errlen, "reference: expected ';' between points, found '%s'", p);
            return -1;
        }
    }
    if (ref->n == 0) {
        snprintf(err, errlen, "reference: no points given (format t,x1,x2;t,x1,x2;...)");
        return -1;
    }
    return 0;
}

void ecp220_ref_at(const ecp220_ref_t *ref, double t, ecp220_real_t r[ECP220_NX])
{
    int i, k = 0;
    /* The tiny slack makes t = k*dt land on a step given as a decimal start time. */
    for (i = 0; i < ref->n; i++)
        if (ref->t[i] <= t + 1e-9)
            k = i;
    for (i = 0; i < ECP220_NX; i++)
        r[i] = (ecp220_real_t)ref->r[k][i];
}

void ecp220_velocity_forget(ecp220_velocity_t *v)
{
    v->have = 0;
}

void ecp220_measure(ecp220_velocity_t *v, const struct ecp220_frames_state_t *s, int ticks,
                    ecp220_real_t x[ECP220_NX])
{
    x[0] = (ecp220_real_t)ecp220_rad_of_counts(s->position);
    if (v->have && ticks > 0)
        x[1] = (ecp220_real_t)(ecp220_rad_of_counts(s->position - v->counts) *
                               (ECP220_PLANT_HZ / (double)ticks));
    else
        x[1] = (ecp220_real_t)ecp220_frames_state_velocity_decode(s->velocity);
    v->counts = s->position;
    v->have = 1;
}

void ecp220_missed_period(ecp220_ctl_t *ctl)
{
#ifdef ECP220_ND
    ctl->predicted = 0;
#else
    (void)ctl;
#endif
}

void ecp220_control(ecp220_ctl_t *ctl, const ecp220_real_t x[ECP220_NX],
                    const ecp220_real_t r[ECP220_NX], struct ecp220_frames_command_t *cmd,
                    ecp220_decision_t *dec)
{
    ecp220_real_t u[ECP220_NU];
    double ma;

    dec->status = ecp220_step(ctl, x, r, u);
    dec->u = u[0];
    ma = 1000.0 * (double)u[0];
    /* The generated controller keeps u within its bounds; the clamp only guards the int16
     * signal against a NaN or a future spec with a wider input range. */
    if (!(ma >= -1000.0))
        ma = ma != ma ? 0.0 : -1000.0;
    if (ma > 1000.0)
        ma = 1000.0;
    memset(cmd, 0, sizeof *cmd);
    cmd->enable = ECP220_FRAMES_COMMAND_ENABLE_ON_CHOICE;
    cmd->current_setpoint = ecp220_frames_command_current_setpoint_encode(ma);
    dec->current_ma = cmd->current_setpoint;
}

void ecp220_safe_command(struct ecp220_frames_command_t *cmd)
{
    memset(cmd, 0, sizeof *cmd);
    cmd->enable = ECP220_FRAMES_COMMAND_ENABLE_OFF_CHOICE;
    cmd->current_setpoint = 0;
}
