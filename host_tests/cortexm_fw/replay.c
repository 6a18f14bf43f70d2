/*
 * Replays recorded (state, reference, u_prev) rows through a generated controller and
 * prints each decision as "k index status u_raw", for comparison with the host build.
 * Built with -DPLANT=<name> -DPLANT_UPPER=<NAME> -DPLANT_HEADER='"<name>_mptsc.h"' and
 * a replay table header (-DREPLAY_HEADER='"replay.h"') that defines REPLAY_ROWS and
 * replay_x/replay_r/replay_up in the controller's own real_t.
 */
#include <stdint.h>

#include "cm_platform.h"
#include PLANT_HEADER
#include REPLAY_HEADER

#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)
#define P(name) CAT(PLANT, name)
#define M(name) CAT(PLANT_UPPER, name)

int main(void)
{
    static P(_ctl_t) ctl;
    int32_t k;
    for (k = 0; k < REPLAY_ROWS; ++k) {
        P(_real_t) u[M(_NU)];
        int status;
        P(_init)(&ctl);
        ctl.u_prev[0] = replay_up[k];
        status = P(_step)(&ctl, replay_x[k], replay_r[k], u);
        cm_put_i32(k);
        cm_puts(" ");
        cm_put_i32(ctl.index);
        cm_puts(" ");
        cm_put_i32((int32_t)status);
        cm_puts(" ");
        cm_put_i32((int32_t)u[0]);
        cm_puts("\n");
    }
    return 0;
}
