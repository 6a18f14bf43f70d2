/* Boot test: prints a greeting and returns EXIT_CODE (default 0) from main, which the
 * startup code hands to the host as QEMU's exit status. */
#include "cm_platform.h"

#ifndef EXIT_CODE
#define EXIT_CODE 0
#endif

int main(void);
int main(void)
{
    cm_puts("hello from ");
    cm_puts(FW_TARGET);
    cm_puts("\n");
    cm_puts("u32 ");
    cm_put_u32(4294967295u);
    cm_puts(" i32 ");
    cm_put_i32(-2147483647 - 1);
    cm_puts(" u64 ");
    cm_put_u64(18446744073709551615u);
    cm_puts(" i64 ");
    cm_put_i64(-9223372036854775807 - 1);
    cm_puts(" hex32 ");
    cm_put_hex32(0xdeadbeefu);
    cm_puts(" hex64 ");
    cm_put_hex64(0x0123456789abcdefu);
    cm_puts(" zero ");
    cm_put_u32(0u);
    cm_puts("\n");
    return EXIT_CODE;
}
