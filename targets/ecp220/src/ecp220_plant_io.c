#include "ecp220_plant_io.h"

#include <math.h>
#include <string.h>

void ecp220_plant_fill_state(const ecp220_plant_t *pl, struct ecp220_frames_state_t *s)
{
    double v = ecp220_plant_velocity(pl);
    /* The DSP's 16-bit velocity word saturates instead of wrapping. */
    if (v > 32.767)
        v = 32.767;
    if (v < -32.768)
        v = -32.768;
    memset(s, 0, sizeof *s);
    s->position = ecp220_plant_counts(pl);
    s->velocity = ecp220_frames_state_velocity_encode(v);
}

int ecp220_plant_apply(ecp220_plant_t *pl, const struct ecp220_frames_command_t *c,
                       int *enabled)
{
    *enabled = c->enable == ECP220_FRAMES_COMMAND_ENABLE_ON_CHOICE;
    return ecp220_plant_set_current(
        pl, *enabled ? ecp220_frames_command_current_setpoint_decode(c->current_setpoint) / 1000.0
                     : 0.0);
}

int16_t ecp220_plant_current_ma(const ecp220_plant_t *pl)
{
    return (int16_t)lround(pl->current * 1000.0);
}
