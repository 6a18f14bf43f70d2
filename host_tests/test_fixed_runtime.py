"""The fixed-point runtime (runtime/mptsc_fixed.h) against exact arithmetic and double:
every op and function at its extremes and on 10^5 random points, within the documented
bound, saturating exactly at the format limits, with ASan+UBSan aborting on any UB."""
import math
from fractions import Fraction
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT, STRICT
from harness.build import cached_build

RUNTIME = ROOT / "runtime"
PROBE_SRC = ROOT / "host_tests" / "c" / "fixed_probe.c"
I32_MIN, I32_MAX = -(2 ** 31), 2 ** 31 - 1
N = 100_000
BINARY = {"sum", "product", "shift", "min", "max", "round", "floor", "round32", "mulhi", "mullo"}
EXTREMES = [I32_MIN, I32_MIN + 1, -(2 ** 30), -2, -1, 0, 1, 2, 2 ** 30, I32_MAX - 1, I32_MAX]


def _probe(count_saturation=False, word_join=False, halves=False):
    flags = [*STRICT, "-O1", "-g", "-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-I", str(RUNTIME)]
    if count_saturation:
        flags.append("-DMPTSC_FIXED_COUNT_SATURATION")
    if word_join:        # the 32-bit cores' mptsc_q_floor, on this host
        flags.append("-DMPTSC_Q_WIDE_REGISTERS=0")
    if halves:           # the products and leading zeros of the cores without a 32 x 32 -> 64 multiply
        flags += ["-DMPTSC_Q_MUL_HALVES=1", "-DMPTSC_Q_CLZ_BUILTIN=0"]
    return cached_build("fixed_probe", {}, [PROBE_SRC], flags, "gcc", "fixed_probe",
                        extra_inputs=[RUNTIME / "mptsc_fixed.h", RUNTIME / "mptsc_fixed_tables.h"])


@pytest.fixture(scope="module", params=["native", "word-join", "halves"])
def probe(request):
    exe = _probe(word_join=request.param == "word-join", halves=request.param == "halves")

    def run(op, operands, fx=0, fout=0):
        a = np.ascontiguousarray(np.asarray(operands, dtype=np.int64).astype(np.int32))
        n = a.shape[0] // 2 if op in BINARY else a.shape[0]
        proc = subprocess.run([str(exe), op, str(fx), str(fout), str(n)], input=a.tobytes(), capture_output=True)
        assert proc.returncode == 0, proc.stderr.decode()[-3000:]
        return np.frombuffer(proc.stdout, dtype=np.int32).astype(np.int64)
    return run


def rand_raw(seed, n=N):
    rng = np.random.default_rng(seed)
    return np.concatenate([np.array(EXTREMES, np.int64), rng.integers(I32_MIN, I32_MAX, n, endpoint=True)])


def in_domain(seed, lo, hi, fx, n=N):
    rng = np.random.default_rng(seed)
    raw = np.round(rng.uniform(lo, hi, n) * 2.0 ** fx)
    return np.clip(raw, I32_MIN, I32_MAX).astype(np.int64)


def clamp(v):
    return np.minimum(np.maximum(v, I32_MIN), I32_MAX)


# ------------------------------------------------------------------ core operations

def exact_narrow(v, s):
    """Python-int reference of mptsc_q_narrow: drop s bits rounding half up, saturate."""
    out = []
    for x in v:
        x = int(x)
        if s > 0:
            x = (x + (1 << (s - 1))) >> s
        elif s < 0:
            x = x << -s
        out.append(min(max(x, I32_MIN), I32_MAX))
    return np.array(out, dtype=np.int64)


def pairs(seed):
    a, b = rand_raw(seed), rand_raw(seed + 1)
    ext = np.array([(x, y) for x in EXTREMES for y in EXTREMES], dtype=np.int64)
    return np.concatenate([np.stack([a, b], 1), ext])


def test_sums_saturate_exactly_at_the_limits(probe):
    ab = pairs(1)
    got = probe("sum", ab.ravel())
    assert np.array_equal(got, clamp(ab[:, 0] + ab[:, 1]))
    assert probe("sum", [I32_MAX, 1, I32_MIN, -1, I32_MAX - 1, 1]).tolist() == [I32_MAX, I32_MIN, I32_MAX]


@pytest.mark.parametrize("s", [0, 1, 15, 30, 31, 32, 45, 62])
def test_products_round_half_up_and_saturate(probe, s):
    ab = pairs(2)
    got = probe("product", ab.ravel(), fx=s)
    want = exact_narrow([int(x) * int(y) for x, y in ab], s)
    assert np.array_equal(got, want)


def test_products_are_exact(probe):
    ab = pairs(40)
    prods = [int(x) * int(y) for x, y in ab]
    assert np.array_equal(probe("mulhi", ab.ravel()), np.array([p >> 32 for p in prods], dtype=np.int64))
    lo = np.array([(p & 0xFFFFFFFF) - (1 << 32 if p & 0x80000000 else 0) for p in prods], dtype=np.int64)
    assert np.array_equal(probe("mullo", ab.ravel()), lo)


@pytest.mark.parametrize("s", [-31, -8, -1, 0, 1, 7, 31])
def test_shift_rounds_and_saturates(probe, s):
    a = rand_raw(3)
    got = probe("shift", np.stack([a, np.full_like(a, s)], 1).ravel())
    assert np.array_equal(got, exact_narrow(a, -s))


def test_abs_sign_min_max(probe):
    a = rand_raw(4)
    assert np.array_equal(probe("abs", a), np.minimum(np.abs(a), I32_MAX))
    assert np.array_equal(probe("sign", a), np.sign(a) * 2 ** 30)
    ab = pairs(5)
    assert np.array_equal(probe("min", ab.ravel()), np.minimum(ab[:, 0], ab[:, 1]))
    assert np.array_equal(probe("max", ab.ravel()), np.maximum(ab[:, 0], ab[:, 1]))


def _fitting(seed, s):
    """Operand pairs whose product, narrowed by s bits, fits an int32 (what the generator
    proves before it emits the non-saturating narrowings), extremes included."""
    rng = np.random.default_rng(seed)
    a, b = (rng.integers(I32_MIN, I32_MAX, N, endpoint=True) >> rng.integers(0, 32, N) for _ in range(2))
    ab = np.concatenate([np.stack([a, b], 1), pairs(seed)[-len(EXTREMES) ** 2:]])
    keep = [k for k, (x, y) in enumerate(ab) if I32_MIN <= (int(x) * int(y)) >> max(s, 0) << max(-s, 0) <= I32_MAX - 1]
    return ab[keep]


@pytest.mark.parametrize("s", [-8, 0, 1, 20, 31, 32, 33, 45, 62])
def test_proven_round_and_floor_equal_the_exact_narrowing(probe, s):
    ab = _fitting(20 + s, s)
    assert len(ab) > 1000
    prods = [int(x) * int(y) for x, y in ab]
    assert np.array_equal(probe("round", ab.ravel(), fx=s), exact_narrow(prods, s))
    floor = [(p >> s) if s >= 0 else (p << -s) for p in prods]
    assert np.array_equal(probe("floor", ab.ravel(), fx=s), np.array(floor, dtype=np.int64))


@pytest.mark.parametrize("s", [-30, -3, 0, 1, 7, 30, 31, 40])
def test_proven_round32_equals_the_exact_narrowing_for_every_word(probe, s):
    a = rand_raw(30)
    if s < 0:        # gaining bits: only words whose result fits
        a = a[(a >= -(2 ** 31 >> -s)) & (a < (2 ** 31 >> -s))]
    got = probe("round32", np.stack([a, np.full_like(a, s)], 1).ravel())
    assert np.array_equal(got, exact_narrow(a, s))      # no overflow even at INT32_MAX


def test_limit_box_is_half_the_word():
    from mptsc_gen.fixedpoint import BOX_RAW
    text = (RUNTIME / "mptsc_fixed.h").read_text()
    assert f"#define MPTSC_Q_BOX_RAW {BOX_RAW}" in text       # generator and runtime agree


def test_limit_box(probe):
    a = rand_raw(31)
    assert np.array_equal(probe("limit_box", a), np.clip(a, -(2 ** 30), 2 ** 30 - 1))


def test_table_partial_sums_fit_a_word():
    # mptsc_q_poly keeps its Horner accumulator in an int32: every partial sum of every
    # segment is bounded by the sum of the row's |d_k| (tau/2 < 1) plus one LSB per step
    import re
    text = (RUNTIME / "mptsc_fixed_tables.h").read_text()
    for name in ("TANH", "TANH_FAST", "SINQ", "EXP2", "ATAN"):
        degree = int(re.search(rf"MPTSC_{name}_DEGREE (\d+)", text).group(1))
        body = re.search(rf"#define MPTSC_{name}_TABLE \{{(.*?)\}}\n", text, re.S).group(1)
        vals = [int(v) for v in re.findall(r"-?\d+", body)]
        rows = [vals[i:i + degree + 1] for i in range(0, len(vals), degree + 1)]
        worst = max(sum(abs(c) for c in r[k:]) + degree for r in rows for k in range(degree + 1))
        assert worst < 2 ** 31, (name, worst)


def test_failed_proofs_are_counted_in_debug_builds():
    # the debug build turns every proven narrowing back into a checked one
    exe = _probe(count_saturation=True)
    ops = np.array([I32_MAX, 4, 3, 5, I32_MIN, 4, 7, 7], dtype=np.int32)
    proc = subprocess.run([str(exe), "round", "1", "0", "4"], input=ops.tobytes(), capture_output=True)
    assert proc.returncode == 0
    assert np.frombuffer(proc.stdout, dtype=np.int32).tolist() == [I32_MAX, 8, I32_MIN, 25]
    assert b"saturations 2" in proc.stderr


def test_saturations_are_counted_in_debug_builds():
    exe = _probe(count_saturation=True)
    ops = np.array([I32_MAX, 1, I32_MIN, -1, 5, 6, I32_MAX, I32_MAX], dtype=np.int32)
    proc = subprocess.run([str(exe), "sum", "0", "0", "4"], input=ops.tobytes(), capture_output=True)
    assert proc.returncode == 0
    assert b"saturations 3" in proc.stderr


# ------------------------------------------------------------------ approximations

Q30 = 2.0 ** 30


def check(name, got_raw, want, bound):
    err = np.abs(got_raw / Q30 - want)
    worst = float(np.max(err))
    print(f"\n{name}: max error {worst:.3g} (bound {np.max(bound) if np.ndim(bound) else bound:.3g})")
    assert np.all(err <= bound), (name, worst)
    return worst


@pytest.mark.parametrize("fx", [0, 8, 16, 24, 27, 30, 40, 62])
def test_tanh(probe, fx):
    for raw in (rand_raw(10 + fx), in_domain(11 + fx, -20, 20, fx)):
        x = raw / 2.0 ** fx
        check(f"tanh fx={fx}", probe("tanh", raw, fx), np.tanh(x), 2.0 ** -26)


@pytest.mark.parametrize("fx", [0, 8, 16, 22, 24, 27, 28, 30, 40, 62])
def test_tanh_fast_within_the_bound_the_generator_uses(probe, fx):
    from mptsc_gen.fixedpoint import FAST_FUNCTION_ERROR
    worst = 0.0
    for raw in (rand_raw(10 + fx), in_domain(11 + fx, -20, 20, fx), in_domain(12 + fx, -1, 1, fx)):
        x = raw / 2.0 ** fx
        worst = max(worst, check(f"tanh_fast fx={fx}", probe("tanh_fast", raw, fx), np.tanh(x),
                                 FAST_FUNCTION_ERROR["tanh"]))
    assert worst > FAST_FUNCTION_ERROR["tanh"] / 16      # the bound is not vacuous


def _table_in_numpy(name, a):
    """mptsc_q_table of the named table at Q31 arguments a, in numpy int64 (Horner with the
    high word of each product, as mptsc_q_poly)."""
    import re
    text = (RUNTIME / "mptsc_fixed_tables.h").read_text()
    seg_bits = int(re.search(rf"MPTSC_{name}_SEG_BITS (\d+)", text).group(1))
    degree = int(re.search(rf"MPTSC_{name}_DEGREE (\d+)", text).group(1))
    body = re.search(rf"#define MPTSC_{name}_TABLE \{{(.*?)\}}\n", text, re.S).group(1)
    rows = np.array([int(v) for v in re.findall(r"-?\d+", body)], dtype=np.int64).reshape(-1, degree + 1)
    a = a.astype(np.int64)
    seg = a >> (31 - seg_bits)
    tau = (a & ((1 << (31 - seg_bits)) - 1)) << seg_bits
    acc = rows[seg, degree]
    for k in range(degree - 1, -1, -1):
        acc = rows[seg, k] + ((acc * tau) >> 32)
    return acc


@pytest.mark.parametrize("fx", [0, 5, 16, 22, 24, 27])
def test_tanh_argument_in_32_bits_equals_the_64_bit_clamp(probe, fx):
    # mptsc_q_table_arg keeps |x| in a word where no bits are dropped; the reference here is
    # the clamp of the 64-bit shift it replaced, and the table evaluated in numpy
    edges = [I32_MIN, I32_MIN + 1, -1, 0, 1, I32_MAX, (1 << (4 + fx)) - 1, 1 << (4 + fx), -(1 << (4 + fx))]
    raw = np.concatenate([rand_raw(40 + fx), in_domain(41 + fx, -20, 20, fx),
                          np.array(edges, dtype=np.int64).astype(np.int32)])
    a = np.minimum(np.abs(raw.astype(np.int64)) << (27 - fx), I32_MAX)
    want = np.where(raw < 0, -1, 1) * _table_in_numpy("TANH", a)
    assert np.array_equal(probe("tanh", raw, fx).astype(np.int64), want)


@pytest.mark.parametrize("fx", [0, 8, 16, 24, 28, 30, 40, 62])
@pytest.mark.parametrize("op", ["sin", "cos"])
def test_sin_cos(probe, op, fx):
    f = np.sin if op == "sin" else np.cos
    for raw in (rand_raw(20 + fx), in_domain(21 + fx, -10, 10, fx)):
        x = raw / 2.0 ** fx
        check(f"{op} fx={fx}", probe(op, raw, fx), f(x), 2.0 ** -28 + np.abs(x) * 2.0 ** -30)


@pytest.mark.parametrize("fx,fout", [(0, 0), (16, 16), (24, 20), (27, 30), (31, 24), (20, 8), (30, 40), (8, 62)])
def test_exp(probe, fx, fout):
    lo, hi = (-25, 25) if fout < 40 else (-30, -9)
    for raw in (rand_raw(30 + fx), in_domain(31 + fx, lo, hi, fx)):
        x = raw / 2.0 ** fx
        got = probe("exp", raw, fx, fout)
        with np.errstate(over="ignore"):
            exact = np.exp(x) * 2.0 ** fout
        sat = exact >= I32_MAX
        assert np.all(got[sat] == I32_MAX)
        ok = ~sat
        if not np.any(ok):
            continue
        err = np.abs(got[ok] - exact[ok])
        bound = 0.5 + 1e-6 + exact[ok] * 2.0 ** -27
        print(f"\nexp fx={fx} fout={fout}: max LSB error {np.max(err):.3g}, relative "
              f"{np.max(err / np.maximum(exact[ok], 1)):.3g}")
        assert np.all(err <= bound)


@pytest.mark.parametrize("fx,fout", [(0, 0), (20, 20), (30, 15), (0, 16), (16, 8), (31, 31), (1, 17)])
def test_sqrt_is_the_exact_floor(probe, fx, fout):
    raw = np.abs(rand_raw(40 + fx))
    raw = raw[raw <= I32_MAX]
    got = probe("sqrt", raw, fx, fout)
    s = 2 * fout - fx
    want = [min(math.isqrt(int(v) << s if s >= 0 else int(v) >> -s), I32_MAX) for v in raw]
    assert np.array_equal(got, np.array(want, np.int64))
    assert probe("sqrt", [-1, I32_MIN], fx, fout).tolist() == [0, 0]


@pytest.mark.parametrize("fx", [0, 8, 16, 24, 28, 30, 31])
def test_atan(probe, fx):
    for raw in (rand_raw(50 + fx), in_domain(51 + fx, -3, 3, fx)):
        x = raw / 2.0 ** fx
        check(f"atan fx={fx}", probe("atan", raw, fx), np.arctan(x), 2.0 ** -28)


def test_clz(probe):
    raw = rand_raw(60)
    raw = raw[raw != 0]
    want = [32 - int(v & 0xFFFFFFFF).bit_length() for v in raw]
    assert probe("clz", raw).tolist() == want


@pytest.mark.parametrize("op", ["recip_div", "recip_table"])
@pytest.mark.parametrize("fx,fout", [(0, 30), (16, 16), (29, 26), (62, 0), (10, 40)])
def test_reciprocal_within_its_bound_and_saturating(probe, op, fx, fout):
    """1/x within 2^-27 relative plus half an output LSB, exactly saturated where the result
    leaves the format, odd in x; 0 saturates."""
    raw = rand_raw(70 + fx + 3 * fout)
    rng = np.random.default_rng(fx + fout)
    # also every power of two and its neighbours, and values whose result sits near the format's edge
    pw = np.array([s * ((1 << k) + d) for k in range(31) for d in (-1, 0, 1) for s in (1, -1)
                   if -(2 ** 31) <= s * ((1 << k) + d) < 2 ** 31], np.int64)
    edge = np.round(2.0 ** (fx + fout - 31) * rng.uniform(0.5, 4.0, 20_000))
    raw = np.concatenate([raw, pw, np.clip(edge, 1, I32_MAX).astype(np.int64)])
    raw = raw[raw != 0]
    got = probe(op, raw, fx, fout)
    exact = [Fraction(2 ** fx * 2 ** fout, int(v)) for v in raw]
    # a result beyond the format saturates: measured against the clamped exact value
    want = [min(max(e, Fraction(-I32_MAX)), Fraction(I32_MAX)) for e in exact]
    err = [abs(Fraction(int(g)) - w) for g, w in zip(got, want)]
    assert all(e <= Fraction(1, 2) + abs(w) * Fraction(1, 2 ** 27) for e, w in zip(err, want))
    assert np.all(got * np.sign(raw) >= 0)
    rel = max(float((e - Fraction(1, 2)) / max(abs(w), 1)) for e, w in zip(err, want))
    print(f"\n{op} fx={fx} fout={fout}: worst error beyond half an LSB, relative {rel:.3g} (bound 2^-27 = 7.45e-9)")
    assert probe(op, [0], fx, fout).tolist() == [I32_MAX]


def test_tables_header_is_what_the_script_writes():
    proc = subprocess.run([sys.executable, str(RUNTIME / "tools" / "make_fixed_tables.py")],
                          capture_output=True, text=True, check=True)
    assert proc.stdout == (RUNTIME / "mptsc_fixed_tables.h").read_text(), \
        "runtime/mptsc_fixed_tables.h is stale: rerun runtime/tools/make_fixed_tables.py"
