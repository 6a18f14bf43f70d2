/* How the emulated plant's physics meet the DBC signals; used by the CAN emulator and the
 * offline simulator alike so both quantise and clamp identically. */
#ifndef ECP220_PLANT_IO_H
#define ECP220_PLANT_IO_H

#include "ecp220_frames.h"
#include "ecp220_plant_model.h"

void ecp220_plant_fill_state(const ecp220_plant_t *pl, struct ecp220_frames_state_t *s);
/* Applies a Command (Enable off means zero current). Sets *enabled; returns 1 if the
 * set-point had to be clamped. */
int ecp220_plant_apply(ecp220_plant_t *pl, const struct ecp220_frames_command_t *c,
                       int *enabled);
int16_t ecp220_plant_current_ma(const ecp220_plant_t *pl);

#endif
