/*
 * The smallest program around one controller step, to measure what a generated controller
 * adds to a linked image: built once with -DFOOTPRINT_CONTROLLER (and -DPLANT=<name>
 * -DPLANT_UPPER=<NAME>, the generated files on the include path) and once without; the
 * difference of the two images is the controller with every libm/libgcc routine it pulls
 * in, plus the few bytes of main() that call it. Both variants read their inputs from the
 * same FOOTPRINT_IN_BYTES of volatile RAM, so that RAM cancels out.
 */
#include <stdint.h>

#include "cm_platform.h"

#ifdef FOOTPRINT_CONTROLLER
#define CAT_(a, b) a##b
#define CAT(a, b) CAT_(a, b)
#define STR_(x) #x
#define STR(x) STR_(x)
#define HEADER_OF_(p) STR(p##_mptsc.h)
#define HEADER_OF(p) HEADER_OF_(p)
#define P(name) CAT(PLANT, name)
#define M(name) CAT(PLANT_UPPER, name)
#include HEADER_OF(PLANT)

static P(_ctl_t) ctl;
static volatile P(_real_t) footprint_in[2 * M(_NX)];
/* the baseline's buffer has the same size */
typedef char footprint_in_size_check[sizeof footprint_in == FOOTPRINT_IN_BYTES ? 1 : -1];
#else
static volatile unsigned char footprint_in[FOOTPRINT_IN_BYTES];
#endif

int main(void);
int main(void)
{
#ifdef FOOTPRINT_CONTROLLER
    P(_real_t) x[M(_NX)];
    P(_real_t) r[M(_NX)];
    P(_real_t) u[M(_NU)];
    for (int32_t i = 0; i < M(_NX); i++) {
        x[i] = footprint_in[i];
        r[i] = footprint_in[M(_NX) + i];
    }
    P(_init)(&ctl);
    int status = P(_step)(&ctl, x, r, u);
    cm_put_i32((int32_t)status);
#else
    cm_put_i32((int32_t)footprint_in[0]);
#endif
    cm_putc('\n');
    return 0;
}
