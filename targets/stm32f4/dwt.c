#include "dwt.h"

int dwt_init(void)
{
    /* The DWT is gated by DEMCR.TRCENA, which is normally set by a debugger only. */
    DEMCR |= DEMCR_TRCENA;
    /* The CoreSight lock is not implemented on the M4 (writes are ignored) but is on the
     * M7; unlocking keeps this file right for both. */
    DWT_LAR = DWT_LAR_KEY;
    if ((DWT_CTRL & DWT_CTRL_NOCYCCNT) != 0u) {
        return 0;
    }
    DWT_CYCCNT = 0u;
    DWT_CTRL |= DWT_CTRL_CYCCNTENA;
    return 1;
}

uint32_t dwt_overhead(void)
{
    uint32_t best = UINT32_MAX;
    for (uint32_t i = 0u; i < 16u; i++) {
        uint32_t c0 = dwt_cycles();
        uint32_t c1 = dwt_cycles();
        if (c1 - c0 < best) {
            best = c1 - c0;
        }
    }
    return best;
}
