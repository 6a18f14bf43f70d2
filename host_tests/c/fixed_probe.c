/*
 * Runs one fixed-point runtime operation over many inputs: reads int32 operands from
 * stdin, writes int32 results to stdout. Built with UBSan (and ASan) by
 * host_tests/test_fixed_runtime.py, so any undefined behaviour aborts the run.
 *
 *   fixed_probe OP FX FOUT N < operands > results
 *   OP: tanh sin cos exp sqrt atan recip_div recip_table clz abs sign limit_box    (one operand per item)
 *       sum product shift min max round floor round32 mulhi mullo   (two operands per item; FX
 *       is the shift s; sum and product narrow a+b and a*b by s, saturating, as the generated
 *       code's unproven narrowings do; round and floor narrow a*b by s, round32 narrows a by b
 *       bits; mulhi and mullo are the two words of the exact product mptsc_q_mul(a, b))
 * Products are mptsc_q_mul's: built with -DMPTSC_Q_MUL_HALVES=1 they are the ones of the
 * cores without a 32 x 32 -> 64 multiply.
 * With MPTSC_FIXED_COUNT_SATURATION the saturation count goes to stderr.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mptsc_fixed.h"

static int32_t one(const char *op, int32_t x, int32_t fx, int32_t fout, int *ok)
{
    if (!strcmp(op, "tanh")) return mptsc_q_tanh(x, fx);
    if (!strcmp(op, "tanh_fast")) return mptsc_q_tanh_fast(x, fx);
    if (!strcmp(op, "sin")) return mptsc_q_sin(x, fx);
    if (!strcmp(op, "cos")) return mptsc_q_cos(x, fx);
    if (!strcmp(op, "exp")) return mptsc_q_exp(x, fx, fout);
    if (!strcmp(op, "sqrt")) return mptsc_q_sqrt(x, fx, fout);
    if (!strcmp(op, "atan")) return mptsc_q_atan(x, fx);
    if (!strcmp(op, "recip_div")) return mptsc_q_recip_div(x, fx, fout);
    if (!strcmp(op, "recip_table")) return mptsc_q_recip_table(x, fx, fout);
    if (!strcmp(op, "clz")) return x == 0 ? 32 : mptsc_q_clz((uint32_t)x);
    if (!strcmp(op, "abs")) return mptsc_q_abs(x);
    if (!strcmp(op, "sign")) return mptsc_q_sign(x);
    if (!strcmp(op, "limit_box")) return mptsc_q_limit_box(x);
    *ok = 0;
    return 0;
}

static int32_t two(const char *op, int32_t a, int32_t b, int32_t s, int *ok)
{
    if (!strcmp(op, "sum")) return mptsc_q_narrow((int64_t)a + b, s);
    if (!strcmp(op, "product")) return mptsc_q_narrow(mptsc_q_mul(a, b), s);
    if (!strcmp(op, "shift")) return mptsc_q_shift(a, b);
    if (!strcmp(op, "min")) return mptsc_q_min(a, b);
    if (!strcmp(op, "max")) return mptsc_q_max(a, b);
    if (!strcmp(op, "round")) return mptsc_q_round(mptsc_q_mul(a, b), s);
    if (!strcmp(op, "floor")) return mptsc_q_floor(mptsc_q_mul(a, b), s);
    if (!strcmp(op, "mulhi")) return mptsc_q_mulhi(a, b);
    if (!strcmp(op, "mullo")) return (int32_t)(uint32_t)(uint64_t)mptsc_q_mul(a, b);
    if (!strcmp(op, "round32")) return mptsc_q_round32(a, b);
    *ok = 0;
    return 0;
}

int main(int argc, char **argv)
{
    const char *op;
    int32_t fx, fout;
    long n, k;
    int binary, ok = 1;
    int32_t *in, *out;
    if (argc != 5) {
        fprintf(stderr, "usage: fixed_probe OP FX FOUT N\n");
        return 2;
    }
    op = argv[1];
    fx = (int32_t)atol(argv[2]);
    fout = (int32_t)atol(argv[3]);
    n = atol(argv[4]);
    binary = !strcmp(op, "sum") || !strcmp(op, "product") || !strcmp(op, "shift") ||
             !strcmp(op, "min") || !strcmp(op, "max") || !strcmp(op, "round") || !strcmp(op, "floor") ||
             !strcmp(op, "round32") || !strcmp(op, "mulhi") || !strcmp(op, "mullo");
    in = malloc((size_t)n * (binary ? 2u : 1u) * sizeof *in);
    out = malloc((size_t)n * sizeof *out);
    if (!in || !out || fread(in, sizeof *in, (size_t)n * (binary ? 2u : 1u), stdin) != (size_t)n * (binary ? 2u : 1u)) {
        fprintf(stderr, "fixed_probe: short input\n");
        free(in);
        free(out);
        return 2;
    }
    for (k = 0; k < n && ok; ++k) {
        out[k] = binary ? two(op, in[2 * k], in[2 * k + 1], fx, &ok) : one(op, in[k], fx, fout, &ok);
    }
    if (!ok) {
        fprintf(stderr, "fixed_probe: unknown op %s\n", op);
        free(in);
        free(out);
        return 2;
    }
    fwrite(out, sizeof *out, (size_t)n, stdout);
#ifdef MPTSC_FIXED_COUNT_SATURATION
    fprintf(stderr, "saturations %lu\n", (unsigned long)mptsc_fixed_saturations);
#endif
    free(in);
    free(out);
    return 0;
}
