/*
 * A generated controller over a replay table as a cm_workload (cm_workload.h), for a board
 * image such as targets/stm32f4: the board's main() times every step and prints
 *
 *   step <i> <status> <cycles> <index> <u> <cost> <violation>
 *
 * with the decision in the raw hex bits of cm_replay.h, so its lines compare with the
 * QEMU replay and the host build. Build with -DPLANT=<name> -DPLANT_UPPER=<NAME> and the
 * generated files plus replay_table.h on the include path (see cm_replay.h); only
 * <name>_step is inside the timed span.
 */
#include "cm_replay.h"
#include "cm_workload.h"

#if defined(REPLAY_HAS_UP) && REPLAY_HAS_UP
#error "cm_replay_workload.c times sequential replay tables only (REPLAY_HAS_UP is 0)"
#endif

static cm_replay_ctl_t cm_replay_ctl;
static cm_replay_real_t cm_replay_u[M(_NU)];

static void cm_replay_workload_init(void)
{
    cm_replay_init(&cm_replay_ctl);
}

static int cm_replay_workload_step(uint32_t i)
{
    return P(_step)(&cm_replay_ctl, replay_x[i], replay_r[i], cm_replay_u);
}

static void cm_replay_workload_report(uint32_t i)
{
    (void)i;
    cm_replay_put_decision(&cm_replay_ctl, cm_replay_u);
}

const cm_workload_t cm_workload = {
    CM_REPLAY_NAME, (uint32_t)REPLAY_ROWS, cm_replay_workload_init, cm_replay_workload_step,
    cm_replay_workload_report,
};
