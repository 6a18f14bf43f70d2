/**
 * @file mptsc_fixed.h
 * @brief 32-bit fixed-point arithmetic and function approximations for code generated with
 *        codegen.scalar: fixed. Integer only: no float, no double, no libm. C99.
 *
 * Scaling. A signal in Q format with F fraction bits is stored as an int32_t raw value
 * and means raw / 2^F; the generator picks F per signal and per intermediate (0 <= F <= 62)
 * and documents it in the generated header. "QI.F" below names the integer bits too.
 *
 * Rounding. Dropping fraction bits rounds to nearest, ties toward +infinity (add half an
 * output LSB, then shift): error at most 1/2 LSB of the result. Exceptions are marked.
 *
 * Saturation. A result outside int32_t is clamped to INT32_MIN or INT32_MAX, never wraps.
 * Define MPTSC_FIXED_COUNT_SATURATION to count clamps in mptsc_fixed_saturations (one
 * counter per translation unit; a debug aid, not for production builds).
 *
 * Proven ranges. Generated code keeps every measurement, reference and predicted state
 * inside its box, half the range of its format (mptsc_q_limit_box, counted in
 * mptsc_fixed_limits in debug builds; docs/design.md, The box). Its interval analysis then proves that each intermediate fits its format with
 * a bit of headroom, so most narrowings skip the saturation test: mptsc_q_floor for an
 * int64 (the generator counts its error as one LSB; rounding's half would cost a carry
 * per product), mptsc_q_round32 for a word, about 2-4 instructions instead of 11 on
 * ARMv7-M. Debug builds check the proof: these then saturate and count like
 * mptsc_q_narrow, so a zero saturation count confirms it over a run.
 *
 * Shifts. Right shifts of negative values are assumed arithmetic, and converting an
 * unsigned word to int32_t wraps (both checked at compile time below; true for gcc,
 * clang, TI and IAR compilers); left shifts are written as
 * multiplications so they never hit undefined behaviour. 64-bit intermediates must not
 * overflow: the generator proves the bounds; direct users keep products within 2^62.
 *
 * Portability: only int32_t/int64_t/uint32_t/uint64_t; nothing assumes sizeof(int) or an
 * 8-bit char, so the header also serves 16-bit-char DSPs (TI C2000).
 *
 * Function approximations (all inputs in every Q format accepted; errors measured against
 * the exact function of the input value, tested over the domain by host_tests):
 *
 * | function        | domain            | result | max error                   | cost                    |
 * |-----------------|-------------------|--------|-----------------------------|-------------------------|
 * | mptsc_q_tanh    | all               | Q1.30  | 2^-26 (1.5e-8)              | 1 lookup, 5 mul-add     |
 * | mptsc_q_sin/cos | all (fx <= 62)    | Q1.30  | 2^-28 + |x| 2^-30 (reduction)| 1 lookup, 4 mul-add    |
 * | mptsc_q_exp     | all (fx <= 31)    | Q fout | 2^-27 relative + 1/2 LSB    | 1 lookup, 4 mul-add, shift |
 * | mptsc_q_sqrt    | x >= 0            | Q fout | 1 LSB (floor)               | 32 shift-subtract steps |
 * | mptsc_q_atan    | all (fx <= 31)    | Q1.30  | 2^-28                       | 1 lookup, 4 mul-add (+1 64-bit divide for |x| > 1) |
 * | mptsc_q_recip_div   | x != 0 (fx <= 62) | Q fout | 2^-27 relative + 1/2 LSB | 1 divide, 2 products, clz |
 * | mptsc_q_recip_table | x != 0 (fx <= 62) | Q fout | 2^-27 relative + 1/2 LSB | 1 lookup, 4 products, clz |
 * | abs, sign, min, max | all           | as input / Q1.30 | exact             | compare                 |
 *
 * Cost in instructions on a given core is measured by the Cortex-M footprint benchmark.
 */
#ifndef MPTSC_FIXED_H_
#define MPTSC_FIXED_H_

#include <stdint.h>

#include "mptsc_fixed_tables.h"

/* A compiler whose >> on negative values is not arithmetic, or whose conversion of an
 * unsigned word to int32_t does not wrap (two's complement), cannot run this code. */
typedef char mptsc_fixed_needs_arithmetic_shift[((((int32_t)-1) >> 1) == -1) ? 1 : -1];
typedef char mptsc_fixed_needs_twos_complement[((int32_t)(uint32_t)0xFFFFFFFFu == -1) ? 1 : -1];

#ifdef MPTSC_FIXED_COUNT_SATURATION
static uint32_t mptsc_fixed_saturations;
static uint32_t mptsc_fixed_limits;
#define MPTSC_FIXED_SATURATED() ((void)++mptsc_fixed_saturations)
#define MPTSC_FIXED_LIMITED() ((void)++mptsc_fixed_limits)
#else
#define MPTSC_FIXED_SATURATED() ((void)0)
#define MPTSC_FIXED_LIMITED() ((void)0)
#endif

#define MPTSC_Q30_ONE ((int32_t)1073741824)          /* 1.0 in Q1.30 */
#define MPTSC_Q30_HALF_PI ((int32_t)1686629713)      /* pi/2 in Q1.30 */

/* ---------------------------------------------------------------- core operations */

/** Clamp an int64 to int32 (counted as a saturation when it clamps). */
static inline int32_t mptsc_q_sat(int64_t v)
{
    if (v > (int64_t)INT32_MAX) {
        MPTSC_FIXED_SATURATED();
        return INT32_MAX;
    }
    if (v < (int64_t)INT32_MIN) {
        MPTSC_FIXED_SATURATED();
        return INT32_MIN;
    }
    return (int32_t)v;
}

/** Clamp an int64 to int32 on purpose (domain reduction): not counted. */
static inline int32_t mptsc_q_clip(int64_t v)
{
    return (v > (int64_t)INT32_MAX) ? INT32_MAX : ((v < (int64_t)INT32_MIN) ? INT32_MIN : (int32_t)v);
}

/** v * 2^s for 0 <= s <= 62, exact (the caller keeps the result within int64). */
static inline int64_t mptsc_q_lsl64(int64_t v, int32_t s)
{
    return v * ((int64_t)1 << s);
}

/* Cores whose multiply gives only the low word of a product (Thumb-1 only: ARMv6-M,
 * Cortex-M0/M0+) multiply two words into an int64 through libgcc's general 64 x 64
 * multiply, __aeabi_lmul: a call and some 45 instructions. mptsc_q_mul builds the exact
 * product from four 16 x 16 multiplies instead, about 17 instructions inline (define
 * MPTSC_Q_MUL_HALVES 0 or 1 to choose; the results are the same). Generated code calls it
 * when its target has no 32 x 32 -> 64 multiply (codegen.target, profile field mul64). */
#ifndef MPTSC_Q_MUL_HALVES
#if defined(__thumb__) && !defined(__thumb2__)
#define MPTSC_Q_MUL_HALVES 1
#else
#define MPTSC_Q_MUL_HALVES 0
#endif
#endif

/** The exact product a * b. */
static inline int64_t mptsc_q_mul(int32_t a, int32_t b)
{
#if MPTSC_Q_MUL_HALVES && defined(__GNUC__) && !defined(__clang__) && defined(__thumb__)
    /* a = a1 2^16 + a0 with a1 signed and a0 unsigned, b likewise: a b = a1 b1 2^32 +
     * (a1 b0 + a0 b1) 2^16 + a0 b0. Each product fits a word; a middle one, m, joins the
     * sum as its low half shifted up (added to the low word, carry out) and m >> 16
     * (arithmetic, added to the high word with the carry): m 2^16 = (m >> 16) 2^32 +
     * (m mod 2^16) 2^16. 17 instructions; in C, GCC's Thumb-1 code for the same sum
     * moves the 64-bit halves through the stack. GCC hands Thumb-1 inline assembly to
     * the assembler in divided syntax unless -masm-syntax-unified: switch, and back. */
    uint32_t lo;
    int32_t hi;
    uint32_t t;
    __asm__(".syntax unified\n\t"
            "uxth  %[lo], %[a]\n\t"
            "asrs  %[hi], %[a], #16\n\t"
            "uxth  %[t], %[b]\n\t"
            "asrs  %[b], %[b], #16\n\t"
            "movs  %[a], %[lo]\n\t"
            "muls  %[lo], %[t]\n\t"
            "muls  %[t], %[hi]\n\t"
            "muls  %[a], %[b]\n\t"
            "muls  %[hi], %[b]\n\t"
            "lsls  %[b], %[t], #16\n\t"
            "asrs  %[t], %[t], #16\n\t"
            "adds  %[lo], %[lo], %[b]\n\t"
            "adcs  %[hi], %[hi], %[t]\n\t"
            "lsls  %[b], %[a], #16\n\t"
            "asrs  %[a], %[a], #16\n\t"
            "adds  %[lo], %[lo], %[b]\n\t"
            "adcs  %[hi], %[hi], %[a]"
#if !defined(__ARM_ASM_SYNTAX_UNIFIED__)
            "\n\t.syntax divided"
#endif
            : [lo] "=&l"(lo), [hi] "=&l"(hi), [t] "=&l"(t), [a] "+l"(a), [b] "+l"(b)
            :
            : "cc");
    /* the word pair as one unsigned value first, then its bits as signed */
    return (int64_t)(uint64_t)(((uint64_t)(uint32_t)hi << 32) | lo);
#elif MPTSC_Q_MUL_HALVES
    /* The same sum in C (clang, other compilers). */
    const uint32_t a0 = (uint32_t)a & 0xFFFFu;
    const uint32_t b0 = (uint32_t)b & 0xFFFFu;
    const int32_t a1 = a >> 16;
    const int32_t b1 = b >> 16;
    const int32_t m1 = a1 * (int32_t)b0;
    const int32_t m2 = (int32_t)a0 * b1;
    uint32_t lo = a0 * b0;
    int32_t hi = a1 * b1;
    uint32_t t = (uint32_t)m1 << 16;
    lo += t;
    hi += (m1 >> 16) + (int32_t)(lo < t);
    t = (uint32_t)m2 << 16;
    lo += t;
    hi += (m2 >> 16) + (int32_t)(lo < t);
    return (int64_t)(uint64_t)(((uint64_t)(uint32_t)hi << 32) | lo);
#else
    return (int64_t)a * b;
#endif
}

/** The high word of the exact product a * b, floor(a * b / 2^32). */
static inline int32_t mptsc_q_mulhi(int32_t a, int32_t b)
{
    return (int32_t)(mptsc_q_mul(a, b) >> 32);
}

/** Change the fraction bits of an int64 by s: s >= 0 gains them exactly, s < 0 drops -s
 *  bits rounding toward -infinity (used inside sums with guard bits, see the generator). */
static inline int64_t mptsc_q_align64(int64_t v, int32_t s)
{
    return (s >= 0) ? mptsc_q_lsl64(v, s) : (v >> -s);
}

/** Drop s fraction bits of v (s < 0: gain -s bits), round to nearest, saturate to int32. */
static inline int32_t mptsc_q_narrow(int64_t v, int32_t s)
{
    if (s > 0) {
        return mptsc_q_sat((v + ((int64_t)1 << (s - 1))) >> s);
    }
    if (s < 0) {
        if (v > (((int64_t)INT32_MAX) >> -s)) {
            MPTSC_FIXED_SATURATED();
            return INT32_MAX;
        }
        if (v < (((int64_t)INT32_MIN) >> -s)) {
            MPTSC_FIXED_SATURATED();
            return INT32_MIN;
        }
        return (int32_t)mptsc_q_lsl64(v, -s);
    }
    return mptsc_q_sat(v);
}

/** a * 2^s (s may be negative: rounds), saturating. */
static inline int32_t mptsc_q_shift(int32_t a, int32_t s)
{
    return mptsc_q_narrow((int64_t)a, -s);
}

/** |a|, saturating (|INT32_MIN| gives INT32_MAX). */
static inline int32_t mptsc_q_abs(int32_t a)
{
    if (a == INT32_MIN) {
        MPTSC_FIXED_SATURATED();
        return INT32_MAX;
    }
    return (a < 0) ? -a : a;
}

static inline int32_t mptsc_q_min(int32_t a, int32_t b) { return (a < b) ? a : b; }
static inline int32_t mptsc_q_max(int32_t a, int32_t b) { return (a > b) ? a : b; }
static inline int32_t mptsc_q_clamp(int32_t v, int32_t lo, int32_t hi) { return (v < lo) ? lo : ((v > hi) ? hi : v); }

/** sign(a) in Q1.30: -1, 0 or 1. */
static inline int32_t mptsc_q_sign(int32_t a)
{
    return (a > 0) ? MPTSC_Q30_ONE : ((a < 0) ? -MPTSC_Q30_ONE : 0);
}

/* ---------------------------------------------------------------- proven-range operations */

/** v limited to [lo, hi]: keeps a state (or its measurement or reference) inside its
 *  declared range, where the generator's proofs hold. Counted in debug builds. */
static inline int32_t mptsc_q_limit(int32_t v, int32_t lo, int32_t hi)
{
    if (v < lo) {
        MPTSC_FIXED_LIMITED();
        return lo;
    }
    if (v > hi) {
        MPTSC_FIXED_LIMITED();
        return hi;
    }
    return v;
}

/** v limited to at least lo (at most hi): a denominator limited to its declared end,
 *  which only states beyond their ranges reach. A limit like the box's, counted with
 *  them in debug builds. */
static inline int32_t mptsc_q_limit_lo(int32_t v, int32_t lo)
{
    if (v < lo) {
        MPTSC_FIXED_LIMITED();
        return lo;
    }
    return v;
}

static inline int32_t mptsc_q_limit_hi(int32_t v, int32_t hi)
{
    if (v > hi) {
        MPTSC_FIXED_LIMITED();
        return hi;
    }
    return v;
}

/* 64-bit registers (x86-64, AArch64): shifting an int64 is one instruction, so
 * mptsc_q_floor shifts it; on 32-bit cores it joins the two words itself (define
 * MPTSC_Q_WIDE_REGISTERS 0 or 1 to choose; the results are the same). */
#ifndef MPTSC_Q_WIDE_REGISTERS
#if defined(UINTPTR_MAX) && UINTPTR_MAX > 0xFFFFFFFFu
#define MPTSC_Q_WIDE_REGISTERS 1
#else
#define MPTSC_Q_WIDE_REGISTERS 0
#endif
#endif

/** Half the range of a word: generated code limits every state to [-2^30, 2^30 - 1]. */
#define MPTSC_Q_BOX_RAW 1073741824

/** v limited to [-MPTSC_Q_BOX_RAW, MPTSC_Q_BOX_RAW - 1], the box of every state: one SSAT
 *  on cores with saturation instructions (Cortex-M3/M4/M7), two compares elsewhere. */
static inline int32_t mptsc_q_limit_box(int32_t v)
{
#if defined(__GNUC__) && defined(__ARM_FEATURE_SAT) && !defined(MPTSC_FIXED_COUNT_SATURATION)
    return (int32_t)__builtin_arm_ssat(v, 31);      /* GCC and clang; ACLE's __ssat wraps it */
#else
    return mptsc_q_limit(v, -MPTSC_Q_BOX_RAW, MPTSC_Q_BOX_RAW - 1);
#endif
}

/* A candidate's limit flag (a predicted state met its box). On cores whose SSAT sets the
 * sticky saturation flag APSR.Q (ARMv7-M and later, with GCC's ACLE intrinsics), the
 * box limit records it there: the rollout clears the flag first and reads it when the
 * horizon ends, and the per-step marks are 0 (two instructions a state and step fewer
 * on the Cortex-M3). Elsewhere each step or-s n ^ x of every state that can be limited
 * (0 unless limited). The same candidates are marked either way: the generator marks
 * every state the box can limit, and only the box limit saturates inside a rollout. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__ARM_FEATURE_SAT) && defined(__ARM_FEATURE_QBIT) && \
    !defined(MPTSC_FIXED_COUNT_SATURATION)
#define MPTSC_Q_LIMIT_SATURATION_FLAG 1
#else
#define MPTSC_Q_LIMIT_SATURATION_FLAG 0
#endif

static inline void mptsc_q_limit_start(void)
{
#if MPTSC_Q_LIMIT_SATURATION_FLAG
    __builtin_arm_set_saturation(0);
#endif
}

/** The marks of one step: `marks` itself, or 0 where the saturation flag keeps them. */
static inline int32_t mptsc_q_limit_mark(int32_t marks)
{
#if MPTSC_Q_LIMIT_SATURATION_FLAG
    (void)marks;
    return 0;
#else
    return marks;
#endif
}

/** Nonzero if a box limit saturated since mptsc_q_limit_start (saturation flag only). */
static inline int32_t mptsc_q_limit_seen(void)
{
#if MPTSC_Q_LIMIT_SATURATION_FLAG
    return (int32_t)__builtin_arm_saturation_occurred();
#else
    return 0;
#endif
}

/** v itself, but not a constant to GCC on Arm: a word the step loads once and keeps in a
 *  register (a constant that is no immediate of the core costs up to three instructions
 *  wherever it is used). */
static inline int32_t mptsc_q_opaque(int32_t v)
{
#if defined(__GNUC__) && !defined(__clang__) && defined(__arm__)
    __asm__("" : "+r"(v));
#endif
    return v;
}

/** Drop s fraction bits of v rounding toward -infinity (s < 0: gain -s bits, exact),
 *  for a result the caller has proven to fit an int32 (-62 <= s <= 62). The low word of
 *  the result is put together from v's two words in 32-bit arithmetic: GCC, knowing the
 *  value range, would otherwise keep the 64-bit value and multiply it as such later.
 *  Debug builds check the proof (saturate and count). */
static inline int32_t mptsc_q_floor(int64_t v, int32_t s)
{
#ifdef MPTSC_FIXED_COUNT_SATURATION
    return mptsc_q_sat(mptsc_q_align64(v, -s));
#elif MPTSC_Q_WIDE_REGISTERS
    return (int32_t)mptsc_q_align64(v, -s);
#else
    if ((s > 0) && (s < 32)) {
        const uint64_t w = (uint64_t)v;
        return (int32_t)(((uint32_t)w >> s) | ((uint32_t)(w >> 32) << (32 - s)));
    }
    return (int32_t)mptsc_q_align64(v, -s);
#endif
}

/** Drop s fraction bits of v (s < 0: gain -s bits), round to nearest (ties toward
 *  +infinity), for a result the caller has proven to fit an int32 (-62 <= s <= 62).
 *  No saturation test; debug builds check the proof (mptsc_q_narrow). */
static inline int32_t mptsc_q_round(int64_t v, int32_t s)
{
#ifdef MPTSC_FIXED_COUNT_SATURATION
    return mptsc_q_narrow(v, s);
#else
    return (s > 0) ? mptsc_q_floor(v + ((int64_t)1 << (s - 1)), s) : mptsc_q_floor(v, s);
#endif
}

/** mptsc_q_round of an int32 word in 32-bit arithmetic (|s| <= 30; the caller has
 *  proven that the result fits). Rounding adds the last dropped bit to the floor
 *  instead of adding half an LSB first, so it cannot overflow for any a. */
static inline int32_t mptsc_q_round32(int32_t a, int32_t s)
{
#ifdef MPTSC_FIXED_COUNT_SATURATION
    return mptsc_q_narrow((int64_t)a, s);
#else
    if ((s > 30) || (s < -30)) {
        return mptsc_q_round((int64_t)a, s);
    }
    return (s > 0) ? ((a >> s) + ((a >> (s - 1)) & 1)) : (a * ((int32_t)1 << -s));
#endif
}

/** max(0, d) of an int32 constraint excess. */
static inline int32_t mptsc_q_pos(int32_t d) { return (d > 0) ? d : 0; }

/* ---------------------------------------------------------------- approximations */

/* One segment of a piecewise polynomial table: Horner in tau/2 with Q30 coefficients of
 * powers of tau/2. tau is Q31 in [0, 1), which read as Q32 is tau/2, so each step is the
 * high word of one 32x32 multiply, truncated: the error of a step is below one Q30 LSB
 * and shrinks by at least half per later step (tau/2 < 1/2), at most 2 LSB in all. Every
 * partial sum is below 2^31 in magnitude (checked for every table by host_tests), so the
 * accumulator is a word. */
#if defined(__GNUC__) && __GNUC__ >= 8 && !defined(__clang__)
#define MPTSC_UNROLL_SHORT _Pragma("GCC unroll 8")   /* -O2 keeps short fixed loops rolled */
#else
#define MPTSC_UNROLL_SHORT
#endif

static inline int32_t mptsc_q_poly(const int32_t *row, int32_t degree, int32_t tau)
{
    int32_t acc = row[degree];
    int32_t k;
    MPTSC_UNROLL_SHORT
    for (k = degree - 1; k >= 0; --k) {
        acc = row[k] + mptsc_q_mulhi(acc, tau);
    }
    return acc;
}

/* x in [0, 2^31) covering a domain split into 2^seg_bits segments: evaluate the table. */
static inline int32_t mptsc_q_table(const int32_t *table, int32_t seg_bits, int32_t degree, int32_t x)
{
    const int32_t seg = x >> (31 - seg_bits);
    int32_t tau = (x & (((int32_t)1 << (31 - seg_bits)) - 1)) * ((int32_t)1 << seg_bits);
#if defined(__GNUC__) && !defined(__clang__) && defined(__arm__)
    /* An empty statement that may change tau, as far as GCC knows: where it can prove tau
     * non-negative (as from an argument compared rather than clamped) it widens tau as
     * unsigned and each Horner step becomes a 64 x 64 multiply, three instructions for
     * one SMULL. */
    __asm__("" : "+r"(tau));
#endif
    return mptsc_q_poly(&table[seg * (degree + 1)], degree, tau);
}

/* |x| (x with fx fraction bits) with `to` fraction bits, rounded, clipped at INT32_MAX:
 * the argument of a table over [0, 2^(31 - to)). Where no bits are dropped (fx <= to) it
 * stays in 32-bit arithmetic instead of a 64-bit shift and clamp (four instructions
 * fewer on ARMv7-M); the results are the same. */
static inline int32_t mptsc_q_table_arg(int32_t x, int32_t fx, int32_t to)
{
    if (fx > to) {
        const int64_t mag = (x < 0) ? -(int64_t)x : (int64_t)x;
        return mptsc_q_clip((mag + ((int64_t)1 << (fx - to - 1))) >> (fx - to));
    }
    {
        /* without a branch: a magnitude too large for the shift sets every bit, then the
         * sign bit is cleared (|INT32_MIN| = 2^31 in unsigned arithmetic) */
        const uint32_t mag = (x < 0) ? (0u - (uint32_t)x) : (uint32_t)x;
        const uint32_t over = ((mag >> (31 - (to - fx))) != 0u) ? 0xFFFFFFFFu : 0u;
        return (int32_t)(((mag << (to - fx)) | over) & 0x7FFFFFFFu);
    }
}

/** tanh(x), x with fx fraction bits (0 <= fx <= 62); Q1.30 result. */
static inline int32_t mptsc_q_tanh(int32_t x, int32_t fx)
{
    static const int32_t tab[] = MPTSC_TANH_TABLE;
    /* |x| in Q4.27 (rounded), clipped at 16 where tanh is 1 to within 2^-45 */
    const int32_t y = mptsc_q_table(tab, MPTSC_TANH_SEG_BITS, MPTSC_TANH_DEGREE, mptsc_q_table_arg(x, fx, 27));
    return (x < 0) ? -y : y;
}

/** tanh(x) for codegen.fast_math: a quadratic on 64 segments of [0, 8), clipped there
 *  (tanh(8) is 1 - 2.3e-7); error below 2^-15 (2.0e-5 measured, the generator's bound
 *  3.1e-5), two Horner steps where mptsc_q_tanh takes five. Q1.30 result. */
static inline int32_t mptsc_q_tanh_fast(int32_t x, int32_t fx)
{
    static const int32_t tab[] = MPTSC_TANH_FAST_TABLE;
    int32_t a;
    if (fx > 28) {
        a = mptsc_q_table_arg(x, fx, 28);
    } else {
        /* |x| limited to one LSB below 8 (a compare and a select: tanh there is within
         * 2^-fx * 5e-7 of tanh(8)), in Q3.28 */
        const uint32_t mag = (x < 0) ? (0u - (uint32_t)x) : (uint32_t)x;
        const uint32_t top = ((uint32_t)1 << (3 + fx)) - 1u;
        a = (int32_t)(((mag > top) ? top : mag) << (28 - fx));
    }
    {
        const int32_t y = mptsc_q_table(tab, MPTSC_TANH_FAST_SEG_BITS, MPTSC_TANH_FAST_DEGREE, a);
        return (x < 0) ? -y : y;
    }
}

/* sin of a phase in turns (Q32 unsigned, wraps): quadrant symmetry around one table. */
static inline int32_t mptsc_q_sin_turns(uint32_t phase)
{
    static const int32_t tab[] = MPTSC_SINQ_TABLE;
    const uint32_t quadrant = phase >> 30;
    int32_t tau = (int32_t)((phase & 0x3FFFFFFFu) << 1);    /* Q31 position in the quadrant */
    int32_t y;
    if ((quadrant & 1u) != 0u) {
        tau = INT32_MAX - tau;                               /* 1 - tau, one Q31 LSB short */
    }
    y = mptsc_q_table(tab, MPTSC_SINQ_SEG_BITS, MPTSC_SINQ_DEGREE, tau);
    return ((quadrant & 2u) != 0u) ? -y : y;
}

/* x (fx fraction bits, radians) -> turns in Q32, modulo one turn. 2^32 / (2 pi) in Q0 is
 * 683565275.58, used rounded to 683565276: phase error at most |x| 2^-30 rad plus one
 * Q32 LSB. */
static inline uint32_t mptsc_q_turns(int32_t x, int32_t fx)
{
    const int64_t p = mptsc_q_mul(x, 683565276);
    return (uint32_t)(uint64_t)(p >> fx);
}

/** sin(x), x with fx fraction bits (0 <= fx <= 62); Q1.30 result. */
static inline int32_t mptsc_q_sin(int32_t x, int32_t fx)
{
    return mptsc_q_sin_turns(mptsc_q_turns(x, fx));
}

/** cos(x), x with fx fraction bits (0 <= fx <= 62); Q1.30 result. */
static inline int32_t mptsc_q_cos(int32_t x, int32_t fx)
{
    return mptsc_q_sin_turns(mptsc_q_turns(x, fx) + 0x40000000u);
}

/** e^x, x with fx fraction bits (0 <= fx <= 31), result with fout fraction bits
 *  (0 <= fout <= 62), rounded and saturated. e^x = 2^k 2^f with k = floor(x log2 e). */
static inline int32_t mptsc_q_exp(int32_t x, int32_t fx, int32_t fout)
{
    static const int32_t tab[] = MPTSC_EXP2_TABLE;
    const int64_t y = mptsc_q_mul(x, 1549082005);           /* log2(e) in Q1.30 */
    const int32_t fy = fx + 30;
    const int64_t k = y >> fy;                              /* floor */
    const int64_t rest = y - mptsc_q_lsl64(k, fy);          /* [0, 2^fy) */
    const int32_t f31 = (int32_t)((fy >= 31) ? (rest >> (fy - 31)) : mptsc_q_lsl64(rest, 31 - fy));
    const int32_t m = mptsc_q_table(tab, MPTSC_EXP2_SEG_BITS, MPTSC_EXP2_DEGREE, f31);   /* 2^(f-1), Q1.30 */
    const int64_t s = (int64_t)29 - fout - k;               /* bits to drop from m: e^x = m 2^(k+1) */
    if (s > 62) {
        return 0;
    }
    if (s < -32) {
        MPTSC_FIXED_SATURATED();
        return INT32_MAX;
    }
    return mptsc_q_narrow((int64_t)m, (int32_t)s);
}

/** sqrt(x), x >= 0 with fx fraction bits, result with fout fraction bits, rounded down;
 *  requires 2 fout - fx <= 33. A negative x gives 0 and counts as a saturation. */
static inline int32_t mptsc_q_sqrt(int32_t x, int32_t fx, int32_t fout)
{
    const int32_t s = (2 * fout) - fx;
    uint64_t rem;
    uint64_t root = 0;
    uint64_t bit = (uint64_t)1 << 62;
    int32_t k;
    if (x < 0) {
        MPTSC_FIXED_SATURATED();
        return 0;
    }
    rem = (s >= 0) ? ((uint64_t)x << s) : ((uint64_t)x >> -s);
    /* constant time: always 32 steps of the restoring square root */
    for (k = 0; k < 32; ++k) {
        if (rem >= (root + bit)) {
            rem -= root + bit;
            root = (root >> 1) + bit;
        } else {
            root >>= 1;
        }
        bit >>= 2;
    }
    if (root > (uint64_t)INT32_MAX) {
        MPTSC_FIXED_SATURATED();
        return INT32_MAX;
    }
    return (int32_t)root;
}

/** atan(x), x with fx fraction bits (0 <= fx <= 31); Q1.30 result. */
static inline int32_t mptsc_q_atan(int32_t x, int32_t fx)
{
    static const int32_t tab[] = MPTSC_ATAN_TABLE;
    const int64_t mag = (x < 0) ? -(int64_t)x : (int64_t)x;
    const int64_t one = (int64_t)1 << fx;
    int32_t y;
    if (mag < one) {
        const int32_t tau = (int32_t)mptsc_q_lsl64(mag, 31 - fx);    /* |x| in Q31 */
        y = mptsc_q_table(tab, MPTSC_ATAN_SEG_BITS, MPTSC_ATAN_DEGREE, tau);
    } else {
        /* atan|x| = pi/2 - atan(1/|x|), 1/|x| in Q31 by one integer division (< 2^31) */
        const int32_t inv = (int32_t)((mptsc_q_lsl64(one, 31) / mag) - ((mag == one) ? 1 : 0));
        y = MPTSC_Q30_HALF_PI - mptsc_q_table(tab, MPTSC_ATAN_SEG_BITS, MPTSC_ATAN_DEGREE, inv);
    }
    return (x < 0) ? -y : y;
}

/* Leading zeros of a nonzero word: one instruction where the core has it (ARMv7-M CLZ,
 * x86, AArch64, RISC-V Zbb); elsewhere (ARMv6-M, RV32IMAC) __builtin_clz would be a
 * libgcc call, so five compares (define MPTSC_Q_CLZ_BUILTIN 0 or 1 to choose; the
 * results are the same). */
#ifndef MPTSC_Q_CLZ_BUILTIN
#if defined(__GNUC__) && (defined(__ARM_FEATURE_CLZ) || defined(__x86_64__) || defined(__i386__) || \
                          defined(__aarch64__) || defined(__riscv_zbb))
#define MPTSC_Q_CLZ_BUILTIN 1
#else
#define MPTSC_Q_CLZ_BUILTIN 0
#endif
#endif

static inline int32_t mptsc_q_clz(uint32_t w)
{
#if MPTSC_Q_CLZ_BUILTIN
    return (int32_t)__builtin_clz(w);
#else
    uint32_t v = w;   /* a copy: the parameter itself stays unmodified (MISRA C:2012 17.8) */
    int32_t n = 0;
    if (v < 0x10000u) {
        n += 16;
        v <<= 16;
    }
    if (v < 0x1000000u) {
        n += 8;
        v <<= 8;
    }
    if (v < 0x10000000u) {
        n += 4;
        v <<= 4;
    }
    if (v < 0x40000000u) {
        n += 2;
        v <<= 2;
    }
    if (v < 0x80000000u) {
        n += 1;
    }
    return n;
#endif
}

/* One Newton step for 1/v: r (Q1.30, r < 2^31) -> r (2 - v r), with m = v 2^31 in
 * [2^30, 2^31). The relative error e = 1 - v r becomes e^2 (from either side: the new r
 * is never above 1/v) plus at most 3 2^-30 of truncation. */
static inline int32_t mptsc_q_recip_step(int32_t r, int32_t m)
{
    const int32_t t = (int32_t)(mptsc_q_mul(m, r) >> 31);         /* v r in Q.30, below 2^31 */
    const int64_t y = mptsc_q_mul(r, (int32_t)((uint32_t)0x80000000u - (uint32_t)t)) >> 30;
    return (y > (int64_t)INT32_MAX) ? INT32_MAX : (int32_t)y;
}

/* The common ends of the two reciprocals: x's magnitude normalised to m = v 2^31 with v in
 * [1/2, 1), so |x| 2^-fx = v 2^(31 - fx - n); then 1/|x| = (1/v) 2^(fx + n - 31), which
 * for r = (1/v) 2^30 is r with fout + fx + n - 61 more fraction bits. */
#define MPTSC_Q_RECIP_NORMALISE(x)                                               \
    const uint32_t mag_ = ((x) < 0) ? (0u - (uint32_t)(x)) : (uint32_t)(x);      \
    const int32_t lz_ = mptsc_q_clz(mag_);                                      \
    const int32_t m_ = (int32_t)((mag_ << lz_) >> 1);                           \
    const int32_t n_ = lz_ - 1

static inline int32_t mptsc_q_recip_finish(int32_t x, int32_t r, int32_t fx, int32_t n, int32_t fout)
{
    int32_t sh = 61 - fx - n - fout;
    int32_t y;
    sh = (sh > 62) ? 62 : ((sh < -62) ? -62 : sh);
    y = mptsc_q_narrow((int64_t)r, sh);
    return (x < 0) ? -y : y;       /* y >= 0, never INT32_MIN */
}

/** 1/x, x != 0 with fx fraction bits (0 <= fx <= 62), result with fout fraction bits
 *  (0 <= fout <= 62), rounded and saturated; relative error below 2^-27 before the final
 *  rounding. The seed is one 32-bit hardware divide of the top 16 bits of |x| (relative
 *  error below 1.5 2^-15), then one Newton step (below 2.25 2^-30 + 3 2^-30); for cores
 *  with a divide instruction (profile field hw_divide). x = 0 gives INT32_MAX and counts
 *  as a saturation. */
static inline int32_t mptsc_q_recip_div(int32_t x, int32_t fx, int32_t fout)
{
    if (x == 0) {
        MPTSC_FIXED_SATURATED();
        return INT32_MAX;
    }
    {
        MPTSC_Q_RECIP_NORMALISE(x);
        /* (2^32 - 1) / floor(m 2^-15) is 2^16/v to within 1.5 2^-15, so times 2^14 it
         * is 2^30/v: below 2^31 since the divisor is at least 2^15 */
        int32_t r = (int32_t)((0xFFFFFFFFu / ((uint32_t)m_ >> 15)) << 14);
        r = mptsc_q_recip_step(r, m_);
        return mptsc_q_recip_finish(x, r, fx, n_, fout);
    }
}

/** mptsc_q_recip_div without a divide instruction: the seed is the table's constant of
 *  |x|'s top bits (relative error below 2^-7), then two Newton steps (2^-14 + 3 2^-30, then
 *  2^-28 + 3 2^-30). Same bound. */
static inline int32_t mptsc_q_recip_table(int32_t x, int32_t fx, int32_t fout)
{
    static const int32_t tab[] = MPTSC_RECIP_TABLE;
    if (x == 0) {
        MPTSC_FIXED_SATURATED();
        return INT32_MAX;
    }
    {
        MPTSC_Q_RECIP_NORMALISE(x);
        int32_t r = tab[(m_ >> (30 - MPTSC_RECIP_SEG_BITS)) - (1 << MPTSC_RECIP_SEG_BITS)];
        r = mptsc_q_recip_step(r, m_);
        r = mptsc_q_recip_step(r, m_);
        return mptsc_q_recip_finish(x, r, fx, n_, fout);
    }
}

#endif /* MPTSC_FIXED_H_ */
