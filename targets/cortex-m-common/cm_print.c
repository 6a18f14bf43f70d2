/*
 * Number formatting on top of cm_write(): small enough that a test firmware never needs
 * newlib's printf (which would drag in malloc, stdio buffers and, on the M3, soft-float
 * double formatting).
 */
#include "cm_platform.h"

static const char cm_hex_digits[] = "0123456789abcdef";

void cm_putc(char c)
{
    cm_write(&c, 1u);
}

void cm_puts(const char *s)
{
    uint32_t n = 0u;
    while (s[n] != '\0') {
        n++;
    }
    cm_write(s, n);
}

void cm_put_u64(uint64_t v)
{
    char buf[20]; /* 2^64 - 1 has 20 decimal digits */
    uint32_t i = sizeof buf;
    do {
        buf[--i] = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v != 0u);
    cm_write(&buf[i], (uint32_t)sizeof buf - i);
}

void cm_put_u32(uint32_t v)
{
    char buf[10];
    uint32_t i = sizeof buf;
    /* 32-bit division is one instruction on ARMv7-M; keep it off the 64-bit helper. */
    do {
        buf[--i] = (char)('0' + (int)(v % 10u));
        v /= 10u;
    } while (v != 0u);
    cm_write(&buf[i], (uint32_t)sizeof buf - i);
}

void cm_put_i32(int32_t v)
{
    if (v < 0) {
        cm_putc('-');
        /* Negate in unsigned arithmetic so INT32_MIN does not overflow. */
        cm_put_u32(0u - (uint32_t)v);
    } else {
        cm_put_u32((uint32_t)v);
    }
}

void cm_put_i64(int64_t v)
{
    if (v < 0) {
        cm_putc('-');
        cm_put_u64(0u - (uint64_t)v);
    } else {
        cm_put_u64((uint64_t)v);
    }
}

void cm_put_hex32(uint32_t v)
{
    char buf[8];
    for (uint32_t i = 0u; i < 8u; i++) {
        buf[7u - i] = cm_hex_digits[(v >> (4u * i)) & 0xFu];
    }
    cm_write(buf, 8u);
}

void cm_put_hex64(uint64_t v)
{
    cm_put_hex32((uint32_t)(v >> 32));
    cm_put_hex32((uint32_t)v);
}
