/*
 * Single-precision arithmetic whose exact result the host recomputes (IEEE-754 binary32,
 * round to nearest for every operation). On the M4F it must run on the FPU (the test checks
 * the disassembly and that no __aeabi_f* helper is linked); on the M3 the same source runs
 * on libgcc's soft float and must give the same bits.
 *
 * The inputs are volatile so the compiler cannot fold the computation at build time.
 */
#include <stdint.h>
#include <string.h>

#include "cm_platform.h"

static volatile float in_a = 2.0f;
static volatile float in_b = 0.1f;
static volatile uint32_t in_n = 1000u;

static uint32_t bits(float f)
{
    uint32_t u;
    memcpy(&u, &f, sizeof u);
    return u;
}

static void put_float(const char *name, float f)
{
    cm_puts(name);
    cm_puts(" ");
    cm_put_hex32(bits(f));
    cm_puts("\n");
}

int main(void);
int main(void)
{
    float a = in_a;
    float b = in_b;
    uint32_t n = in_n;

    /* Newton iteration for sqrt(a): divisions and additions. */
    float x = a;
    for (int i = 0; i < 6; i++) {
        x = 0.5f * (x + a / x);
    }
    /* Harmonic-like sum: integer to float conversion, division, accumulation. */
    float s = 0.0f;
    for (uint32_t i = 1u; i <= n; i++) {
        s += b / (float)i;
    }
    /* Subtraction, multiplication and a float-to-integer conversion. */
    float p = x * s - b;
    int32_t q = (int32_t)(p * 1000.0f);

    put_float("sqrt", x);
    put_float("sum", s);
    put_float("prod", p);
    cm_puts("trunc ");
    cm_put_i32(q);
    cm_puts("\n");
    return 0;
}
