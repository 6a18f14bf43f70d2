"""Fixed-point plan: range analysis, Q formats, integer code and rounding-error bounds
for codegen.scalar: fixed (runtime/mptsc_fixed.h documents the arithmetic).

Ranges. States take their declared `range`, references the range of their state, the
input its box. Intervals are propagated through every (CSE'd, hoisted) expression; each
signal and each intermediate gets the Q format of a 32-bit word with one bit of headroom
over its interval: sign + integer bits + 1 + fraction bits = 32. The formats and the
error bounds below are over these ranges.

Proofs instead of saturation. Predictions leave the declared ranges where the plant does
not (a state near an edge, an input pushing outwards), and their costs must still be
right; the headroom bit is for them. The generated step limits the measurement, the
reference and every predicted state to its format's half-range, [-2^30, 2^30) raw (the
"box", mptsc_q_limit_box): more than the declared magnitude and at most twice it
(docs/design.md, The box). Besides the interval over the declared ranges, every value
carries an enclosure of what the code can compute from states in their boxes; a narrowing whose enclosure fits the format is emitted without
the saturation test (mptsc_q_round, mptsc_q_round32), the others keep it. Debug builds
(MPTSC_FIXED_COUNT_SATURATION) check every such proof at run time.

Arithmetic. A product multiplies two int32 into an exact int64. A sum aligns its terms in
an int64 accumulator with GUARD_BITS more fraction bits than its result (never more than
int64 can hold for the worst-case operands), then rounds and saturates once into its
int32 format. The cost is accumulated in int64 without the dt factor (only the order of
the candidates matters): raw J = (sum stage + terminal/dt + weight/dt * V) * 2^F_J.

Errors. Each value carries a bound on its distance from exact real arithmetic on the same
inputs (rounding 1/2 LSB, alignment, constant representation, function approximation);
iterating the update over the horizon bounds the predicted states' error, which is the
documented tolerance of every constraint decision.
"""
from __future__ import annotations

import cmath
import dataclasses
import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Dict, FrozenSet, List, Optional, Sequence, Tuple

import sympy as sp

from . import symbols
from .candidates import CandidateSet
from .errors import GenerationError
from .intervals import Interval, Unsupported, evaluate
from .code_flags import flag
from .model import Model
from .naming import Naming, comment_text
from .plan import violation_groups
from .targets import target

GUARD_BITS = 8
BOX_RAW = 1 << 30            # states are limited to [-BOX_RAW, BOX_RAW - 1] raw (MPTSC_Q_BOX_RAW)
MAX_FRAC = 62
ONE_Q30 = 1 << 30
I32_MIN, I32_MAX = -(1 << 31), (1 << 31) - 1

# approximation error of the runtime functions (mptsc_fixed.h), absolute in the result
FUNCTION_ERROR = {"tanh": 2.0 ** -26, "sin": 2.0 ** -28, "cos": 2.0 ** -28, "atan": 2.0 ** -28}
# codegen.fast_math: the cheaper approximations and their bounds (mptsc_q_tanh_fast: a
# quadratic per segment where mptsc_q_tanh has a quintic; 2.0e-5 measured). Float's
# fast_math tanh is within 7e-4.
FAST_FUNCTION_ERROR = {"tanh": 2.0 ** -15}
SUPPORTED_FUNCTIONS = "tanh, sin, cos, exp, sqrt, atan, abs, sign, min, max"
# relative error of the reciprocals before their final rounding (mptsc_q_recip_div/_table)
RECIP_ERROR = 2.0 ** -27
# On a 32-bit core the high word of a product is free and any other narrowing of it is
# not (ARMv7-M: a shift by s < 32 joins the two words, two instructions per product). A
# product whose narrowing drops 32 - HIGH_WORD_LOSS to 31 bits takes the format of its
# high word instead, at most this many bits coarser: Van der Pol's step loses 8 of its 52
# instructions on the Cortex-M3, and its states' error bounds grow 2.5 times, to 1.4e-5
# of x2's range. The plan keeps these formats only where every state's bound stays below
# HIGH_WORD_TOLERANCE of its range's magnitude (finer than a 12-bit converter, 2.4e-4) or
# does not grow: the maglev's (an unstable plant with division) is 3.6 % of x2's range
# without them and doubles with them, and its closed loop leaves the double one by
# 0.17 % NRMSE instead of 0.06 %.
HIGH_WORD_LOSS = 4
HIGH_WORD_TOLERANCE = 1e-4
# A cost term's constant keeps at least this many significant bits when the accumulator's
# alignment is moved into it (below, the shift goes to the term's word instead).
MAC_CONST_BITS = 16


# Per-candidate flag: a square root of a negative value in its prediction (and the per-step
# one of the hoisted, reference-only expressions, which every candidate starts from).
DOMAIN_FLAG = "dom"
# a candidate whose prediction met a limit (a state at its box, a denominator at its
# declared end): nonzero makes it infeasible when the horizon ends
LIMIT_FLAG = "lim"
DOMAIN_FLAG_STEP = "domr"
DOMAIN_FLAG_ESTIMATOR = "dome"      # the estimator's prediction (the update has no root)
BOUND_PREFIX = "vb"                  # the step's words of the constraint bounds


class RangeError(ValueError):
    """A value whose range cannot be held in a 32-bit word."""


def frac_for(iv: Interval) -> int:
    """Fraction bits of the int32 format holding `iv` with one bit of headroom."""
    if not iv.bounded:
        raise RangeError("is unbounded")
    m = iv.mag
    if m == 0:
        return 30
    int_bits = math.floor(math.log2(m)) + 1 + 1          # m < 2^int_bits / 2: one bit headroom
    frac = 31 - int_bits
    if frac < 0:
        raise RangeError(f"reaches {m:.6g}, which needs {int_bits + 1} bits before the binary point "
                         "(sign + integer + headroom) and so more than 32 bits")
    return min(frac, MAX_FRAC)


def qname(frac: int, bits: int = 32) -> str:
    if bits == 64:
        return f"int64, {frac} fraction bits"
    return f"Q{31 - frac}.{frac}" if frac <= 31 else f"Q-{frac - 31}.{frac}"


def i32_lit(v: int) -> str:
    if not I32_MIN <= v <= I32_MAX:
        raise OverflowError(v)
    return "INT32_MIN" if v == I32_MIN else str(v)


def i64_lit(v: int) -> str:
    return f"INT64_C({v})"


def to_raw(value, frac: int, mode: str = "nearest") -> int:
    x = Fraction(value) * (Fraction(2) ** frac)
    if mode == "floor":
        r = math.floor(x)
    elif mode == "ceil":
        r = math.ceil(x)
    else:
        r = math.floor(x + Fraction(1, 2))
    return min(max(r, I32_MIN), I32_MAX)


@dataclass
class Info:
    """A named int32 signal: C name, format, interval, enclosure, error bound."""

    name: str
    frac: int
    iv: Interval
    enc: Interval             # encloses what the code computes (see proven())
    err: float = 0.0
    poison: bool = False      # stands in for a value that could not be compiled (a reported problem)


@dataclass
class Value:
    kind: str                 # "i32" | "i64" | "const"
    frac: int
    text: str
    iv: Interval
    worst: float              # largest |value| the bits can hold (operands saturated)
    err: float
    enc: Interval             # encloses what the code computes from states in their boxes
    const: Optional[Fraction] = None
    # a product of one multiply: its two words, or its constant and word (the cost
    # accumulation moves its alignment into them, see _mac_term)
    factors: Optional[Tuple["Value", "Value"]] = None
    scaled: Optional[Tuple[Fraction, "Value"]] = None
    terms: Optional[Tuple[Tuple["Value", ...], Fraction]] = None   # a wide sum's terms and constant
    want: Optional[int] = None    # int32 format this value would be narrowed to
    deps: FrozenSet[str] = frozenset()   # the named values its text reads
    poison: bool = False          # a problem was reported inside: its parents report nothing more


def _deps(*values: "Value") -> FrozenSet[str]:
    return frozenset().union(*(v.deps for v in values))


@dataclass(frozen=True)
class Signal:
    """One row of the report: a signal or intermediate and its format."""

    name: str
    role: str
    expr: str
    iv: Interval
    frac: int
    err: float
    bits: int = 32


def product_text(a: str, b: str, mul64: bool) -> str:
    """C of the exact int64 product of two int32 values: one widening multiply on a core
    that has it (mul64), else the runtime's mptsc_q_mul, which builds it from 16-bit
    halves where the hardware multiply gives only the low word (ARMv6-M)."""
    # parenthesised: it is an operand of sums (MISRA C:2012 12.1)
    # a negative literal in parentheses: (int64_t)-c * f(x) would read as a difference
    wide = f"(int64_t)({a})" if a.startswith("-") else f"(int64_t){a}"
    return f"({wide} * {b})" if mul64 else f"mptsc_q_mul({a}, {b})"


class Compiler:
    """Compiles SymPy expressions into int32/int64 C, emitting temporaries into `lines`."""

    def __init__(self, env: Dict[sp.Symbol, Info], prefix: str, describe, signals: Optional[List[Signal]] = None,
                 comments: bool = True, mul64: bool = True, domain: str = DOMAIN_FLAG, hw_divide: bool = True,
                 problems: Optional[list] = None, high_word: bool = False, fast: bool = False):
        # every Info in env carries an enclosure of its computed value (states and
        # references are limited to their boxes), from which proven() drops saturation tests
        self.env = env
        self.prefix = prefix
        self.lines: List[str] = []
        self.defs: List[Tuple[str, FrozenSet[str]]] = []   # per line: the name it defines, what it reads
        self.count = 0
        self.describe = describe           # sympy expr -> readable text in plant names
        self.comments = comments           # describe each line (a SymPy print per line)
        self.domain = domain               # the flag a square root of a negative value sets
        self.domain_used = False
        self.signals = signals if signals is not None else []
        self.mul64 = mul64                 # the target multiplies two words into 64 bits
        self.hw_divide = hw_divide         # the target divides words in hardware (the reciprocal's seed)
        self.high_word = high_word         # narrow products by their high word (see HIGH_WORD_LOSS)
        self.fast = fast                   # codegen.fast_math: FAST_FUNCTION_ERROR's approximations
        # Problems are collected here and compilation goes on with a stand-in value, so
        # that one run reports every problem of the file (None: raise the first).
        self.problems = problems
        # the violation accumulator a limited denominator marks (the horizon step of a
        # plant with hard constraints; None elsewhere)
        self.limit_mark: Optional[str] = None
        self.limit_used = False
        # Formats that cover the enclosure too, not only the declared interval: for the
        # stage cost, whose values beyond the ranges must still order the candidates (a
        # saturated (y - y_ref)**2 scores every far prediction alike), at the price of a
        # bit or two of resolution there. The dynamics keep the declared formats: the box
        # limits their states anyway.
        self.cover = False

    # -- helpers
    def interval(self, e: sp.Expr) -> Interval:
        try:
            return evaluate(e, {s: i.iv for s, i in self.env.items()})
        except Unsupported as exc:
            raise FixedUnsupported(e, f"the function '{_plant_name(str(exc))}' has no fixed-point implementation; "
                                      f"allowed: {SUPPORTED_FUNCTIONS}") from None

    def _frac(self, e: sp.Expr, iv: Interval, enc: Optional[Interval] = None) -> int:
        try:
            f = frac_for(iv)
        except RangeError as exc:
            raise FixedRangeError(e, iv, str(exc)) from None
        if self.cover and enc is not None and enc.bounded:
            # the declared format, or as few bits coarser as the enclosure needs to fit
            # (the headroom bit is the box's; an enclosure that fits needs none more)
            while f > -30 and enc.mag + 2.0 * 2.0 ** -f > 2.0 ** (31 - f):
                f -= 1
        return f

    def _word_format(self, v: Value, frac: int) -> int:
        """frac, or the format of v's high word where that is at most HIGH_WORD_LOSS bits
        coarser and provably holds v."""
        drop = v.frac - frac
        if (self.high_word and v.kind == "i64" and 32 - HIGH_WORD_LOSS <= drop < 32 and v.frac - 32 >= -30
                and proven(v, v.frac - 32)):
            return v.frac - 32
        return frac

    def temp(self, v: Value, frac: int, e: sp.Expr, role: str = "intermediate") -> Value:
        if v.poison or (v.kind == "i32" and v.frac == frac and v.text.isidentifier()):
            return v
        name = f"{self.prefix}{self.count}"
        self.count += 1
        safe = proven(v, frac)
        text = narrow_text(v, frac, safe)
        err = v.err + narrow_error(v, frac, safe)
        what = self.describe(e) if self.comments else ""
        self.lines.append(f"const int32_t {name} = {text};   /* {comment_text(what)}: {qname(frac)}, {v.iv} */")
        self.defs.append((name, v.deps))
        self.signals.append(Signal(name, role, what, v.iv, frac, err))
        return Value("i32", frac, name, v.iv, 2.0 ** (31 - frac), err, enc=narrowed(v, frac, safe),
                     deps=frozenset({name}))

    def as_i32(self, v: Value, e: sp.Expr, frac: Optional[int] = None) -> Value:
        if frac is None:
            if v.kind == "i32":
                frac = v.frac      # already a word (a function result): keep its format
            else:
                frac = self._word_format(v, v.want if v.want is not None else self._frac(e, v.iv, v.enc))
        if v.kind == "i32" and v.frac == frac:
            return v
        if v.kind == "const":
            raw = to_raw(v.const, frac)
            return Value("i32", frac, i32_lit(raw), v.iv, abs(float(v.const)), abs(float(v.const) - raw / 2.0 ** frac),
                         enc=Interval.point(raw / 2.0 ** frac))
        if v.kind == "i32" and v.frac < frac:
            return v      # more fraction bits would add nothing but bits
        return self.temp(v, frac, e)

    def assign(self, name: str, e: sp.Expr, frac: Optional[int] = None, role: str = "intermediate",
               decl: str = "const int32_t") -> Info:
        v = self.value(e)
        if not v.poison and frac is None:
            try:
                frac = self._word_format(v, self._frac(e, v.iv, v.enc))
            except FixedProblem as exc:
                v = self._failed(exc)
        if v.poison:
            f = 30 if frac is None else frac
            return Info(name, f, POISON_IV, POISON_IV, 0.0, poison=True)
        iv = v.iv
        safe = proven(v, frac)
        text = narrow_text(v, frac, safe)
        err = v.err + max(narrow_error(v, frac, safe), 0.5 * 2.0 ** -frac)
        what = self.describe(e) if self.comments else ""
        self.lines.append(f"{decl} {name} = {text};   /* {comment_text(what)}: {qname(frac)}, {iv} */")
        self.defs.append((name, v.deps))
        self.signals.append(Signal(name, role, what, iv, frac, err))
        return Info(name, frac, iv, narrowed(v, frac, safe), err)

    # -- the translation
    def _failed(self, exc: "FixedProblem") -> Value:
        if self.problems is None:
            raise exc
        self.problems.append(exc)
        return Value("i32", 30, "0", POISON_IV, 2.0, 0.0, enc=POISON_IV, poison=True)

    def value(self, e: sp.Expr, wide: bool = False) -> Value:
        """The C value of e; `wide` keeps a top-level sum in int64 (cost terms, which are
        accumulated in int64 and need its resolution). A problem inside is reported (see
        `problems`) once, at the innermost subexpression: its parents get a stand-in."""
        try:
            return self._value(e, wide)
        except FixedProblem as exc:
            return self._failed(exc)

    def _value(self, e: sp.Expr, wide: bool) -> Value:
        if e.is_Symbol:
            i = self.env[e]
            if i.poison:
                return Value("i32", i.frac, "0", POISON_IV, 2.0, 0.0, enc=POISON_IV, poison=True)
            return Value("i32", i.frac, i.name, i.iv, 2.0 ** (31 - i.frac), i.err, enc=i.enc, deps=frozenset({i.name}))
        if e.is_Number or e.is_NumberSymbol:
            c = Fraction(int(e.p), int(e.q)) if e.is_Rational else Fraction(float(e))
            return Value("const", 0, "", Interval.point(float(c)), abs(float(c)), 0.0, const=c,
                         enc=Interval.point(float(c)))
        if e.is_Add:
            return self._sum(e, word=not wide)
        if e.is_Mul:
            return self._product(e)
        if e.is_Pow:
            return self._power(e)
        return self._function(e)

    def _sum(self, e: sp.Expr, word: bool = True) -> Value:
        terms = [self.value(a) for a in e.args]      # first, so the innermost bad range is named
        bad = _poisoned(terms)
        if bad:
            return bad
        iv = self.interval(e)
        const = sum((t.const for t in terms if t.kind == "const"), Fraction(0))
        parts = [t for t in terms if t.kind != "const"]
        reach = sum((t.enc for t in parts), Interval.point(float(const)))
        # a wide sum (the stage cost itself) is accumulated in int64, never narrowed: its
        # resolution need not give way to its enclosure
        want = self._frac(e, iv, reach if word else None)
        if word and parts:
            w = self._word_sum(parts, const, iv, want)
            if w is not None:
                return w
        worst = sum(t.worst for t in parts) + abs(float(const))
        # guard bits below the result, but never more fraction bits than the finest term
        # has (a sum of words is then exact without any shift), nor more than int64 holds
        finest = max((t.frac for t in parts), default=want)
        acc = min(want + GUARD_BITS, finest, 61 - math.ceil(math.log2(max(worst, 2.0 ** -60))))
        texts, err, enc, deps = _aligned(parts, const, acc, lambda t, s: None if s <= -63 else align_text(t, s),
                                         i64_lit)
        text = " + ".join(texts) if texts else "INT64_C(0)"
        return Value("i64", acc, f"({text})", iv, worst, err, want=want, enc=enc, deps=deps,
                     terms=(tuple(parts), const))

    def _word_sum(self, parts: List[Value], const: Fraction, iv: Interval, want: int) -> Optional[Value]:
        """The sum in 32-bit arithmetic, when the enclosures prove that the partial sums
        stay below 2^31 at a resolution no coarser than the result's: terms are aligned to
        that resolution (down: floor, like the int64 path), then added as words. On
        ARMv7-M this saves the 64-bit shifts and carries of the int64 accumulator, for
        fewer guard bits (the error bound accounts for them)."""
        if not all(t.enc.bounded for t in parts):
            return None
        bound = sum(t.enc.mag for t in parts) + abs(float(const))
        # each term's alignment lowers it by less than 2^HIGH_WORD_LOSS result LSBs
        bound = bound * (1 + 2.0 ** -40) + 2.0 ** -60 + 2.0 ** -want * (len(parts) * 2 ** HIGH_WORD_LOSS + 1)
        room = math.ceil(31 - math.log2(bound)) - 1          # largest k with bound * 2^k < 2^31
        while bound * 2.0 ** room >= 2.0 ** 31 - 1:
            room -= 1
        acc = min(want + GUARD_BITS, max(t.frac for t in parts), room)
        if acc < want:
            return None
        # shifts a word can take in 32-bit arithmetic, and mptsc_q_floor's range
        if not all(-30 <= acc - t.frac <= 30 if t.kind == "i32" else acc - t.frac >= -62 for t in parts):
            return None

        def word(t: Value, s: int):
            if t.kind != "i32":
                up = 32 + s
                if self.high_word and 0 < up <= HIGH_WORD_LOSS:
                    # the high word, then back to the sum's format (an add of a shifted
                    # register on ARMv7-M): up LSBs coarser, see HIGH_WORD_LOSS
                    return f"(mptsc_q_floor({t.text}, 32) * {1 << up})", 2.0 ** up
                return f"mptsc_q_floor({t.text}, {-s})"
            # parenthesised: a term of a sum (MISRA C:2012 12.1)
            return t.text if s == 0 else (f"({t.text} * {1 << s})" if s > 0 else f"({t.text} >> {-s})")
        texts, err, enc, deps = _aligned(parts, const, acc, word, i32_lit)
        return Value("i32", acc, f"({' + '.join(texts)})", iv, 2.0 ** (31 - acc), err, want=want, enc=enc,
                     deps=deps)

    def _product(self, e: sp.Expr) -> Value:
        coeff, rest = e.as_coeff_Mul()
        factors = list(sp.Mul.make_args(rest))
        c = Fraction(str(coeff)) if coeff.is_Rational else Fraction(float(coeff))
        vals = [(f, self.as_i32(self.value(f), f)) for f in factors]
        bad = _poisoned([v for _, v in vals])
        if bad:
            return bad
        p_expr, p = vals[0]
        for k, (f, v) in enumerate(vals[1:], start=1):
            if p.kind == "i64":
                p = self.as_i32(p, p_expr)
            iv = p.iv * v.iv
            err = p.iv.mag * v.err + v.iv.mag * p.err + p.err * v.err
            p = Value("i64", p.frac + v.frac, product_text(p.text, v.text, self.mul64), iv, p.worst * v.worst, err,
                      enc=p.enc * v.enc, deps=_deps(p, v), factors=(p, v))
            p_expr = sp.Mul(*[g for g, _ in vals[:k + 1]])
        if c == 1:
            return p
        if c == -1:
            if p.kind == "i32" and p.enc.lo > -2.0 ** (31 - p.frac):
                return Value("i32", p.frac, f"(-{p.text})", -p.iv, p.worst, p.err, enc=-p.enc,   # never INT32_MIN
                             deps=p.deps)
            if p.kind == "i32":
                return Value("i64", p.frac, f"-(int64_t){p.text}", -p.iv, p.worst, p.err, enc=-p.enc, deps=p.deps)
            return Value("i64", p.frac, f"-({p.text})", -p.iv, p.worst, p.err, enc=-p.enc, deps=p.deps)
        if p.kind == "i64":
            p = self.as_i32(p, p_expr)
        cf = min(30 - math.floor(math.log2(abs(c))), MAX_FRAC)
        craw = to_raw(c, cf)
        cerr = abs(float(c) - craw / 2.0 ** cf)
        iv = Interval.point(float(c)) * p.iv
        err = abs(float(c)) * p.err + cerr * p.iv.mag
        return Value("i64", p.frac + cf, product_text(i32_lit(craw), p.text, self.mul64), iv,
                     abs(float(c)) * p.worst * 1.000001, err, enc=Interval.point(craw / 2.0 ** cf) * p.enc,
                     deps=p.deps, scaled=(c, p))

    def _power(self, e: sp.Expr) -> Value:
        b, n = e.base, e.exp
        if n == sp.S.Half:
            return self._sqrt(b, e)
        half = n.is_Rational and n.q == 2
        if n.is_Rational and n < 0 and (n.is_Integer or half):
            return self._reciprocal(b if n == -1 else sp.Pow(b, -n), e)
        if half:
            # x^(k + 1/2) = x^k sqrt(x): the square root's domain flag covers x < 0
            k = int(n - sp.S.Half)
            return self._product(sp.Mul(b if k == 1 else sp.Pow(b, k, evaluate=False), sp.sqrt(b), evaluate=False))
        if not (n.is_Integer and int(n) >= 2):
            raise FixedUnsupported(e, f"the power {sp.sstr(n)} has no fixed-point implementation; allowed: integer "
                                      "powers, half-integer powers (x**1.5, sqrt(x)**3) of non-negative values, "
                                      f"division and the functions {SUPPORTED_FUNCTIONS}")
        base = self.as_i32(self.value(b), b)
        if base.poison:
            return base
        p = base
        for k in range(2, int(n) + 1):
            if p.kind == "i64":
                p = self.as_i32(p, sp.Pow(b, k - 1, evaluate=False))
            iv = self.interval(sp.Pow(b, k, evaluate=False))
            err = p.iv.mag * base.err + base.iv.mag * p.err + p.err * base.err
            enc = p.enc * base.enc
            if k % 2 == 0 and p.kind == "i32" and p.text == base.text:
                enc = Interval(max(enc.lo, 0.0), enc.hi)      # a square: the same word times itself
            p = Value("i64", p.frac + base.frac, product_text(p.text, base.text, self.mul64), iv,
                      p.worst * base.worst, err, enc=enc, deps=_deps(p, base), factors=(p, base))
        return p

    def _reciprocal(self, den: sp.Expr, e: sp.Expr) -> Value:
        """1/den, where the denominator provably keeps its sign over the declared ranges.
        Over the boxes (predictions beyond the ranges) it may reach 0: there it is first
        limited to the declared side's end, so the reciprocal stays within its format and
        nothing changes inside the ranges, where the error bounds hold."""
        d = self.as_i32(self.value(den), den)
        if d.poison:
            return d
        div = self.interval(den)
        if not div.bounded or div.lo <= 0 <= div.hi:
            raise FixedDivision(den, div, e)
        positive = div.lo > 0
        if not d.enc.bounded or d.enc.lo <= 0 <= d.enc.hi:
            end = to_raw(div.lo, d.frac, "floor") if positive else to_raw(div.hi, d.frac, "ceil")
            if end == 0:
                raise FixedRangeError(den, div, f"comes within one LSB of its format ({qname(d.frac)}) of 0")
            lim = end / 2.0 ** d.frac
            enc = d.enc if d.enc.bounded else clip(d.enc, d.frac)
            if self.limit_mark is not None:
                # the limit changes the prediction, which then no longer follows the
                # plant: like a state limited to its box, the candidate is not feasible
                if not d.text.isidentifier():
                    d = self.temp(d, d.frac, den)
                cmp = "<" if positive else ">"
                self.lines.append(f"{self.limit_mark} |= {flag(f'{d.text} {cmp} {i32_lit(end)}')};   "
                                  f"/* the denominator limited */")
                self.defs.append((None, d.deps))
                self.limit_used = True
            if positive:
                text, enc = f"mptsc_q_limit_lo({d.text}, {i32_lit(end)})", Interval(lim, max(enc.hi, lim))
            else:
                text, enc = f"mptsc_q_limit_hi({d.text}, {i32_lit(end)})", Interval(min(enc.lo, lim), lim)
            d = dataclasses.replace(d, text=text, enc=enc)
        iv = self.interval(e)
        fout = self._frac(e, iv)
        # Inside the declared ranges the exact denominator D has |D| >= dmin; the computed
        # one, D', is within d.err of it (limiting it to the declared side only brings it
        # closer) and |D'| >= cmin, its enclosure's least magnitude: |1/D - 1/D'| =
        # |D - D'| / |D D'|, finite even where the horizon's error bound outgrows dmin.
        dmin = min(abs(div.lo), abs(div.hi))
        cmin = min(abs(d.enc.lo), abs(d.enc.hi))
        near = max(cmin, dmin - d.err)
        err = d.err / (dmin * near) + RECIP_ERROR / near + 0.5 * 2.0 ** -fout
        r = Interval(1.0 / d.enc.hi, 1.0 / d.enc.lo)
        enc = clip(widen(r, r.mag * 2 * RECIP_ERROR + 2.0 ** -fout), fout)
        fn = "mptsc_q_recip_div" if self.hw_divide else "mptsc_q_recip_table"
        v = Value("i32", fout, f"{fn}({d.text}, {d.frac}, {fout})", iv, 2.0 ** (31 - fout), err, enc=enc,
                  deps=d.deps)
        return self.temp(v, fout, e)

    def _sqrt(self, b: sp.Expr, e: sp.Expr) -> Value:
        arg = self.as_i32(self.value(b), b)
        if arg.poison:
            return arg
        if arg.enc.lo < 0:
            # Where the argument may be negative, double gives NaN and that candidate loses
            # (it is never chosen while another stays finite). Integers have no NaN: the
            # candidate carries a flag instead, which the selection reads as not finite.
            if not arg.text.isidentifier():
                arg = self.temp(arg, arg.frac, b)
            self.lines.append(f"{self.domain} |= {flag(f'{arg.text} < 0')};   /* sqrt of a negative value */")
            self.defs.append((None, arg.deps))
            self.domain_used = True
        iv = self.interval(e)
        fout = min(self._frac(e, iv), (33 + arg.frac) // 2)
        err = math.sqrt(arg.err) + 2.0 ** -fout
        a = arg.enc
        enc = Interval(0.0, math.sqrt(max(a.hi, 0.0)) * (1 + 2.0 ** -40) + 2.0 ** -fout) if a.bounded else UNBOUNDED
        v = Value("i32", fout, f"mptsc_q_sqrt({arg.text}, {arg.frac}, {fout})", iv, 2.0 ** (31 - fout), err,
                  enc=clip(enc, fout), deps=arg.deps)
        return self.temp(v, fout, e)

    def _function(self, e: sp.Expr) -> Value:
        name = type(e).__name__
        if name in ("Max", "Min"):
            raw = [self.value(a) for a in e.args]
            bad = _poisoned(raw)
            if bad:
                return bad
            words = [self.as_i32(v, a) for v, a in zip(raw, e.args) if v.kind != "const"]
            frac = min(v.frac for v in words)
            # constants straight into the common format; words rescaled to it
            vals = [self.as_i32(v, a, frac) if v.kind == "const" else self.as_i32(self.as_i32(v, a), a, frac)
                    for v, a in zip(raw, e.args)]
            fn = "mptsc_q_max" if name == "Max" else "mptsc_q_min"
            text = vals[-1].text
            for v in reversed(vals[:-1]):
                text = f"{fn}({v.text}, {text})"
            iv = self.interval(e)
            pick = max if name == "Max" else min
            enc = Interval(pick(v.enc.lo for v in vals), pick(v.enc.hi for v in vals))
            return Value("i32", frac, text, iv, 2.0 ** (31 - frac), max(v.err for v in vals), enc=enc,
                         deps=_deps(*vals))
        if name in ("Abs", "sign", "tanh", "sin", "cos", "atan", "exp"):
            a0 = self.value(e.args[0])
            if a0.poison:
                return a0
        if name == "Abs":
            a = self.as_i32(a0, e.args[0])
            enc = Interval(0.0 if a.enc.lo < 0 < a.enc.hi else min(abs(a.enc.lo), abs(a.enc.hi)), a.enc.mag)
            return Value("i32", a.frac, f"mptsc_q_abs({a.text})", self.interval(e), a.worst, a.err, enc=enc,
                         deps=a.deps)
        if name == "sign":
            a = self.as_i32(a0, e.args[0])
            err = 2.0 if a.iv.lo <= 0 <= a.iv.hi and a.err > 0 else 0.0
            return Value("i32", 30, f"mptsc_q_sign({a.text})", self.interval(e), 2.0, err, enc=Interval(-1.0, 1.0),
                         deps=a.deps)
        if name in ("tanh", "sin", "cos", "atan"):
            arg = self.as_i32(a0, e.args[0])
            if name == "atan" and arg.frac > 31:
                arg = self.as_i32(arg, e.args[0], 31)
            fast = self.fast and name in FAST_FUNCTION_ERROR
            bound = FAST_FUNCTION_ERROR[name] if fast else FUNCTION_ERROR[name]
            err = arg.err + bound
            if name in ("sin", "cos"):
                err += arg.iv.mag * 2.0 ** -30
            # the approximations stay within their function's range plus their error
            top = math.pi / 2 if name == "atan" else 1.0
            enc = widen(Interval(-top, top), bound + 2.0 ** -30)
            fn = f"mptsc_q_{name}_fast" if fast else f"mptsc_q_{name}"
            return Value("i32", 30, f"{fn}({arg.text}, {arg.frac})", self.interval(e), 2.0, err, enc=enc,
                         deps=arg.deps)
        if name == "exp":
            arg = self.as_i32(a0, e.args[0])
            if arg.frac > 31:
                arg = self.as_i32(arg, e.args[0], 31)
            iv = self.interval(e)
            fout = self._frac(e, iv)
            err = iv.hi * (arg.err + 2.0 ** -27) + 0.5 * 2.0 ** -fout
            hi = math.exp(min(arg.enc.hi, 700.0)) * (1 + 2.0 ** -26) + 2.0 ** -fout if arg.enc.bounded else math.inf
            return Value("i32", fout, f"mptsc_q_exp({arg.text}, {arg.frac}, {fout})", iv, 2.0 ** (31 - fout), err,
                         enc=clip(Interval(0.0, hi), fout), deps=arg.deps)
        raise FixedUnsupported(e, f"the function '{_plant_name(name)}' has no fixed-point implementation; "
                                  f"allowed: {SUPPORTED_FUNCTIONS}")


def _aligned(parts: Sequence[Value], const: Fraction, acc: int, term_text, const_text):
    """The terms of a sum aligned to `acc` fraction bits (down: floor) and its constant
    rounded to them: their C texts (term_text(t, s) gives None for a term that falls
    below one accumulator LSB and is dropped, or (text, n) for an alignment that lowers
    the term by less than n LSBs instead of one), the sum's error bound, its enclosure and the
    named values the kept terms read."""
    texts, err, enc, slack = [], sum(t.err for t in parts), Interval.point(float(const)), 0.0
    deps: FrozenSet[str] = frozenset()
    for t in parts:
        s = acc - t.frac
        text = term_text(t, s)
        if text is None:
            err += t.worst
            slack += t.worst
            continue
        lsbs = 1.0
        if isinstance(text, tuple):
            text, lsbs = text           # an alignment that floors to a coarser grid
        deps |= t.deps
        enc = enc + t.enc
        if s < 0:
            err += lsbs * 2.0 ** -acc
            slack += lsbs * 2.0 ** -acc
        texts.append(text)
    if const:
        texts.append(const_text(math.floor(const * Fraction(2) ** acc + Fraction(1, 2))))
        err += 0.5 * 2.0 ** -acc
        slack += 0.5 * 2.0 ** -acc
    return texts, err, widen(enc, slack), deps


def _accumulated(v: Value, cost_frac: int) -> list:
    """The line adding a cost term to j at cost_frac bits (see _constant_accumulated for
    a constant)."""
    if v.kind == "const":
        return _constant_accumulated(v.const, cost_frac)
    return [(f"j += {align_text(v, cost_frac - v.frac)};", None, v.deps)]


def _constant_accumulated(const: Fraction, cost_frac: int) -> list:
    """The line adding a constant to j at cost_frac bits: none for 0 (a terminal cost of
    0), else its literal, rounded."""
    raw = math.floor(const * Fraction(2) ** cost_frac + Fraction(1, 2))
    return [(f"j += {i64_lit(raw)};", None, frozenset())] if raw else []


def _mac_term(t: Value, s: int, mul64: bool) -> Tuple[str, float]:
    """int64 C text of cost term t with s fewer fraction bits (s < 0: more), and the error
    that adds. j += (int64_t)a * b is one multiply-accumulate (ARMv7-M SMLAL, RISC-V two
    multiplies and an add), where shifting the 64-bit product first and adding it costs
    some six instructions on a 32-bit core: so a product's alignment goes into its
    factors (a constant's spare bits, its words floored), in the split with the fewest
    shifts of a word (each an instruction), then the least error, among those that at
    most double the term's error bound."""
    if s <= 0 or (t.factors is None and t.scaled is None):
        return align_text(t, -s), (2.0 ** (s - t.frac) if s > 0 else 0.0)

    def shifted(v: Value, k: int) -> str:
        return v.text if k == 0 else f"({v.text} >> {k})"
    options = []        # (error, shifts, text)
    if t.scaled is not None:
        c, p = t.scaled
        cf0 = t.frac - p.frac           # the constant's fraction bits in _product
        for sc in range(0, s + 1):
            sw = s - sc
            craw = to_raw(c, cf0 - sc)
            exact = Fraction(craw) / Fraction(2) ** (cf0 - sc) == c
            if sw > 30 or craw == 0 or not (exact or abs(craw) >= 2 ** MAC_CONST_BITS):
                continue
            cval = craw / 2.0 ** (cf0 - sc)
            e = abs(float(c) - cval) * p.iv.mag + (abs(cval) * 2.0 ** (sw - p.frac) if sw else 0.0)
            options.append((e, int(sw > 0), product_text(i32_lit(craw), shifted(p, sw), mul64)))
    else:
        a, b = t.factors
        for sa in range(0, s + 1):
            sb = s - sa
            if sa > 30 or sb > 30:
                continue
            da = 2.0 ** (sa - a.frac) if sa else 0.0
            db = 2.0 ** (sb - b.frac) if sb else 0.0
            e = da * b.iv.mag + a.iv.mag * db + da * db
            shifts = len({(v.text, k) for v, k in ((a, sa), (b, sb)) if k})
            options.append((e, shifts, product_text(shifted(a, sa), shifted(b, sb), mul64)))
    # at most doubling the term's error bound (an operand floored to a grid far coarser
    # than its own error would cost the cost's resolution instead)
    floor_err = 2.0 ** (s - t.frac)
    options = [o for o in options if o[0] <= max(t.err, floor_err)]
    if not options:
        return align_text(t, -s), floor_err
    e, _, text = min(options, key=lambda o: (o[1], o[0]))
    return text, e


def _plant_name(name: str) -> str:
    return {"Abs": "abs", "Max": "max", "Min": "min"}.get(name, name)


def align_text(v: Value, s: int) -> str:
    """int64 text of v with s more fraction bits (s < 0: fewer, floor)."""
    base = f"(int64_t){v.text}" if v.kind == "i32" else v.text
    if s == 0:
        return base
    return f"mptsc_q_align64({base}, {s})"


UNBOUNDED = Interval(-math.inf, math.inf)


def widen(iv: Interval, d: float) -> Interval:
    return iv + Interval(-d, d) if d else iv


def clip(iv: Interval, frac: int) -> Interval:
    """iv limited to what an int32 with `frac` fraction bits holds (a saturated value)."""
    top = 2.0 ** (31 - frac)
    return Interval(min(max(iv.lo, -top), top), max(min(iv.hi, top), -top))


def box(frac: int) -> Interval:
    """What a limited state can be: [-2^30, 2^30 - 1] raw."""
    return Interval(-BOX_RAW / 2.0 ** frac, (BOX_RAW - 1) / 2.0 ** frac)


def limit_text(name: str) -> str:
    return f"mptsc_q_limit_box({name})"


def proven(v: Value, frac: int) -> bool:
    """Whether v provably fits an int32 with `frac` fraction bits after rounding: its
    enclosure, widened by one output LSB, stays inside the format (INT32_MAX is one LSB
    short of 2^(31 - frac))."""
    return v.enc.bounded and v.enc.mag + 2.0 * 2.0 ** -frac <= 2.0 ** (31 - frac)


def narrowed(v: Value, frac: int, safe: bool) -> Interval:
    """Enclosure of v after narrowing to `frac` fraction bits (rounding moves it by less
    than an LSB; an unproven narrowing saturates)."""
    enc = widen(v.enc, 2.0 ** -frac)
    # rounding to a grid that holds 0 never crosses it: a non-negative value stays so
    if v.enc.lo >= 0:
        enc = Interval(max(enc.lo, 0.0), enc.hi)
    if v.enc.hi <= 0:
        enc = Interval(enc.lo, min(enc.hi, 0.0))
    return enc if safe else clip(enc, frac)


def narrow_error(v: Value, frac: int, safe: bool) -> float:
    """What narrow_text's narrowing adds to v's error bound: a proven narrowing of an int64
    floors (less than an LSB: on ARMv7-M the rounding half costs two moves and the carry
    of every product, some 13 % of a Van der Pol step), the others round (half an LSB)."""
    if v.kind == "const" or (v.kind == "i32" and v.frac <= frac):
        return 0.0
    return (1.0 if safe and v.kind != "i32" else 0.5) * 2.0 ** -frac


def narrow_text(v: Value, frac: int, safe: bool = False) -> str:
    """C text of v narrowed to an int32 with `frac` fraction bits; `safe` (see proven())
    leaves out the saturation test."""
    if v.kind == "const":
        return i32_lit(to_raw(v.const, frac))
    if v.kind == "i32":
        if v.frac == frac:
            return v.text
        if safe:
            return f"mptsc_q_round32({v.text}, {v.frac - frac})"
        return f"mptsc_q_shift({v.text}, {frac - v.frac})"
    drop = v.frac - frac
    fn = "mptsc_q_floor" if safe else "mptsc_q_narrow"
    if drop > 62:
        return f"{fn}(mptsc_q_align64({v.text}, {-(drop - 62)}), 62)"
    return f"{fn}({v.text}, {drop})"


class FixedProblem(Exception):
    """A subexpression fixed point cannot compute (reported with its plant field)."""


class FixedUnsupported(FixedProblem):
    def __init__(self, expr, message):
        super().__init__(message)
        self.expr = expr
        self.message = message


class FixedRangeError(FixedProblem):
    def __init__(self, expr, iv, message):
        super().__init__(message)
        self.expr = expr
        self.iv = iv
        self.message = message


class FixedDivision(FixedProblem):
    """A denominator whose range over the declared ranges holds 0."""

    def __init__(self, expr, iv, quotient):
        super().__init__(f"division by a value that reaches {iv}")
        self.expr = expr
        self.iv = iv
        self.quotient = quotient       # the reciprocal, whose field is the one to name


POISON_IV = Interval(-1.0, 1.0)


def _poisoned(values: Sequence[Value]) -> Optional[Value]:
    return next((v for v in values if v.poison), None)


# ---------------------------------------------------------------------------- the plan

@dataclass(frozen=True)
class FixedInput:
    """One input in its Q format: the box, initial and safe values, slope and its column
    of the candidate table (a in the input's format, b and c in Q1.30)."""

    frac: int
    lo: int
    hi: int
    initial: int
    safe: int
    alpha: int
    a: Tuple[int, ...]
    b: Tuple[int, ...]
    c: Tuple[int, ...]


@dataclass(frozen=True)
class FixedPlan:
    state_frac: Tuple[int, ...]
    cost_frac: int
    viol_frac: int
    inputs: Tuple["FixedInput", ...]
    ref_hoist_lines: Tuple[str, ...]
    cand_hoist_lines: Tuple[str, ...]
    step_lines: Tuple[str, ...]
    terminal_lines: Tuple[str, ...]
    soft_lines: Tuple[str, ...]
    signals: Tuple[Signal, ...]
    state_error: Tuple[float, ...]       # bound on predicted-state error over the horizon
    reads: FrozenSet[str] = frozenset()  # every name the kept lines read
    dropped: FrozenSet[str] = frozenset()   # definitions dropped because nothing read them
    mul64: bool = True                   # products as one widening multiply (else mptsc_q_mul)
    domain: bool = False                 # candidates carry DOMAIN_FLAG (a sqrt may see a negative value)
    # run-time parameters: each one's format and accepted raw [lo, hi], and the lines that
    # derive the parameter-only hoists (set_params), with the kp kept (index, local)
    param_frac: Tuple[int, ...] = ()
    param_raw: Tuple[Tuple[int, int], ...] = ()
    param_lines: Tuple[str, ...] = ()
    param_kept: Tuple[Tuple[int, str], ...] = ()
    derive_reads: FrozenSet[str] = frozenset()      # names the derivation reads
    step_reads: FrozenSet[str] = frozenset()        # names the step's own lines read
    limited: bool = False                # candidates carry LIMIT_FLAG (a prediction may meet a limit)
    limit_lines: Tuple[str, ...] = ()    # after the horizon: the flag makes V positive
    limit_marks: Tuple[Tuple[str, str], ...] = ()   # (next, limited) locals of the states a step marks
    estimator: Optional["FixedEstimator"] = None   # with a disturbance model

    @property
    def input_frac(self) -> int:
        """The fraction bits of the only input (a plant with one)."""
        (only,) = self.inputs
        return only.frac


@dataclass(frozen=True)
class FixedEstimator:
    """The disturbance estimator in Q formats: each d_hat in the format of its declared
    range (raw bounds of the clamp), the update's and the prediction's lines and the
    one-step error bounds of d_hat and x_pred."""

    frac: Tuple[int, ...]
    lo: Tuple[int, ...]
    hi: Tuple[int, ...]
    update_lines: Tuple[str, ...]
    predict_lines: Tuple[str, ...]
    d_error: Tuple[float, ...]
    x_pred_error: Tuple[float, ...]


def _origin(model: Model, e: sp.Expr):
    """The plant field an expression most likely comes from (for error locations)."""
    spec = model.spec
    e = _expand(model, e)
    names = {str(s) for s in e.free_symbols}
    fn = {type(a).__name__ for a in sp.preorder_traversal(e) if isinstance(a, sp.Function)}
    fields = [(("dynamics", st.name), d) for st, d in zip(spec.states, spec.dynamics)]
    if spec.cost.stage is not None:
        fields.append((("cost", "stage"), spec.cost.stage))
    if spec.cost.terminal is not None:
        fields.append((("cost", "terminal"), spec.cost.terminal))
    params = spec.parameter_values()
    for path, d in fields:
        if sp.sympify(d).subs(params).has(e):
            return path
    def functions(d):
        return {type(a).__name__ for a in sp.preorder_traversal(d) if isinstance(a, sp.Function)}

    for path, d in fields:   # the same functions of the same symbols
        if fn and fn <= functions(d) and names and names <= {str(s) for s in d.free_symbols}:
            return path
    for path, d in fields:
        if fn and fn <= functions(d):
            return path
    for path, d in fields:
        if names and names <= {str(s) for s in d.free_symbols}:
            return path
    return ("cost",) if spec.cost.Q is not None else ("dynamics",)


def plan_fixed(model: Model, table: CandidateSet, names: Dict[sp.Symbol, str]) -> FixedPlan:
    spec = model.spec
    problems: list = []
    try:
        plan = _plan(model, table, names, problems, high_word=False)
    except OverflowError:
        raise GenerationError.at(spec, ("codegen", "scalar"),
                                 "a constant of the model exceeds the range of double once parameters and the "
                                 "sample time are folded; allowed: constants a 32-bit fixed-point format can "
                                 "hold") from None
    except (FixedProblem, GenerationError) as exc:
        problems.append(exc)
    if problems:
        raise _all_at_once(model, problems) from None
    prof = None if spec.codegen.target is None else target(spec.codegen.target)
    if prof is None or not prof.wide_registers:
        cheaper = _plan(model, table, names, [], high_word=True)
        if all(e <= max(b, HIGH_WORD_TOLERANCE * max(abs(st.range[0]), abs(st.range[1])))
               for e, b, st in zip(cheaper.state_error, plan.state_error, spec.states)):
            return cheaper
    return plan


def _all_at_once(model: Model, found: list) -> GenerationError:
    """Every problem found, each once, as one error sorted by line (the horizon step is
    compiled several times for its error bound, and meets the same problem each time)."""
    errors, seen, met = [], set(), set()
    for exc in found:
        # the same problem met again (each compilation of the step, each of a long
        # horizon's steps) is skipped before the search for the user's text, which costs
        # a SymPy cancel per subexpression of the plant file
        again = None if isinstance(exc, GenerationError) else \
            (type(exc), getattr(exc, "quotient", None), exc.expr, getattr(exc, "message", ""))
        if again is not None:
            if again in met:
                continue
            met.add(again)
        g = exc if isinstance(exc, GenerationError) else _located(model, exc)
        # one division the user wrote is one problem, however many forms the model has of it
        key = (_origin(model, exc.quotient), _user_text(model, exc.expr)) if isinstance(exc, FixedDivision) else str(g)
        if key not in seen:
            seen.add(key)
            errors.append(g)
    if len(errors) == 1:
        return errors[0]
    if all(g.problems for g in errors):
        problems = sorted((p for g in errors for p in g.problems), key=lambda p: (p.line or 0, p.column or 0))
        return GenerationError("", problems)
    return GenerationError("\n".join(str(g) for g in errors))


def _located(model: Model, exc: "FixedProblem") -> GenerationError:
    spec = model.spec
    drivers = sorted(_expand(model, exc.expr).free_symbols, key=lambda s: model.spec.name_of(s) or str(s))
    where = _origin(model, exc.quotient if isinstance(exc, FixedDivision) else exc.expr)
    if isinstance(exc, FixedDivision):
        iv = exc.iv
        try:
            iv = evaluate(_user_expr(model, exc.expr), _declared(model))
        except (Unsupported, KeyError, ValueError, OverflowError):
            pass
        reach = f"reaches {iv}" if iv.bounded else "is unbounded"
        return GenerationError.at(
            spec, where,
            f"found division by {_user_text(model, exc.expr)}, which {reach}, 0 included, over the declared "
            f"ranges ({_drivers(model, drivers)}); allowed for codegen.scalar fixed: denominators whose range "
            "excludes 0 (narrow the ranges that let it reach 0, or write the model without that division)")
    if isinstance(exc, FixedRangeError):
        return GenerationError.at(
            spec, where,
            f"the subexpression {_user_text(model, exc.expr)} {exc.message} over the declared ranges "
            f"({_drivers(model, drivers)}); allowed: ranges that keep every intermediate within +-2^30; "
            "narrow the state ranges or rescale the model")
    return GenerationError.at(spec, where, exc.message)


def _declared(model: Model) -> Dict[sp.Symbol, Interval]:
    """Every plant symbol's interval over the declared ranges."""
    spec = model.spec
    env = {}
    for k, st in enumerate(spec.states):
        if st.range is not None:
            env[symbols.state(k)] = env[symbols.reference(k)] = Interval(*st.range)
    for k, inp in enumerate(spec.inputs):
        env[symbols.input_(k)] = env[symbols.input_prev(k)] = Interval(inp.min, inp.max)
    return env


def _user_text(model: Model, e: sp.Expr, folded: bool = False):
    """e as the user wrote it, with parameter names ('M + m - m*cos(theta)**2', not
    '1.1 - 0.1*cos(theta)**2'): the smallest subexpression of a plant field that folds to
    e or to a constant multiple of it (the same zeros, the same ranges up to scale), else e
    in the user's names with its folded constants."""
    target = _expand(model, e)
    spec = model.spec
    params = spec.parameter_values()
    names = target.free_symbols
    fields = list(spec.dynamics) + [c for c in (spec.cost.stage, spec.cost.terminal) if c is not None]
    best = None
    tried = 0
    for d in fields:
        subs = []
        for sub in sp.preorder_traversal(sp.sympify(d)):
            if isinstance(sub, sp.Expr) and not sub.is_Atom:
                subs.append(sub)
                if sub.is_Pow and sub.exp.is_number and sub.exp < 0:
                    subs.append(sp.Pow(sub.base, -sub.exp))     # a denominator as written
        for sub in subs:
            if tried > 400:
                break
            sub_folded = sub.subs(params)
            if sub_folded.free_symbols != names:
                continue
            tried += 1
            constant = _ratio_is_constant(sub_folded, target, names)
            if constant is None:   # no probe point evaluates: SymPy decides
                try:
                    q = sp.cancel(sub_folded / target)
                except Exception:  # pragma: no cover - SymPy's own limits
                    continue
                constant = bool(q.is_number and q != 0)
            if constant and (best is None or sp.count_ops(sub) < sp.count_ops(best)):
                best = sub
    if folded:
        return target if best is None else best.subs(params)
    if best is None:
        return _describe(model, e)
    return "'" + spec.display(best) + "'"


_PROBES = (0.3137, 0.7251, 1.1913, 0.5821)


def _ratio_is_constant(a: sp.Expr, b: sp.Expr, names) -> Optional[bool]:
    """Whether a / b is a nonzero constant, from its values at three points of the symbols
    (equal to 1e-9), where they evaluate to finite reals; None where fewer than two do.
    SymPy's cancel takes minutes on a model with huge constants (a heat of reaction of
    1e19), and this only picks the text an error message quotes."""
    syms = sorted(names, key=str)
    ratios = []
    for shift in range(3):
        pt = {x: sp.Float(_PROBES[(k + shift) % len(_PROBES)] + 0.1 * k) for k, x in enumerate(syms)}
        try:
            va, vb = complex(a.evalf(20, subs=pt)), complex(b.evalf(20, subs=pt))
        except (TypeError, ValueError, ZeroDivisionError, OverflowError):
            continue
        if cmath.isfinite(va) and cmath.isfinite(vb) and vb != 0 and va.imag == 0 and vb.imag == 0:
            ratios.append(va.real / vb.real)
    if len(ratios) < 2:
        return None
    return ratios[0] != 0 and all(abs(r - ratios[0]) <= 1e-9 * abs(ratios[0]) for r in ratios)


def _user_expr(model: Model, e: sp.Expr) -> sp.Expr:
    """The folded form of what _user_text prints (for its range: the model may hold a
    scaled copy of the user's denominator)."""
    return _user_text(model, e, folded=True)


def _describe(model: Model, e: sp.Expr) -> str:
    e = _expand(model, e)
    # a 300-digit integer says less than its 4-digit float
    e = e.replace(lambda a: a.is_Rational and max(len(str(a.p)), len(str(a.q))) > 12, lambda a: sp.Float(a, 4))
    return "'" + model.spec.display(e) + "'"


def _expand(model: Model, e: sp.Expr) -> sp.Expr:
    """e with hoisted symbols and temporaries replaced by what they stand for, until only
    the plant's own symbols are left (temporaries are defined before they are used, so
    this ends)."""
    sub = {s: x for s, x in list(model.ref_hoists) + list(model.cand_hoists)}
    for blk in (model.update_block, model.stage_block, model.terminal_block):
        if blk is not None:
            sub.update({s: x for s, x in blk.assignments})
    out = e
    for _ in range(len(sub) + 1):
        new = out.xreplace(sub)
        if new == out:
            break
        out = new
    return out


def _drivers(model: Model, syms) -> str:
    spec = model.spec
    parts = []
    where = {s: st for s, st in zip(model.x, spec.states)}
    where.update({s: st for s, st in zip(model.r, spec.states)})
    for s in syms:
        n = spec.name_of(s) or str(s)
        st = where.get(s)
        if st is not None and st.range:
            parts.append(f"{n} in [{st.range[0]:g}, {st.range[1]:g}]")
        elif s in model.us:
            i = spec.inputs[model.us.index(s)]
            parts.append(f"{n} in [{i.min:g}, {i.max:g}]")
        else:
            parts.append(n)
    return ", ".join(parts) if parts else "constants only"


def _declared_frac(spec, path, iv: Interval) -> int:
    """The Q format of a declared range, or a located error for one no int32 holds."""
    try:
        return frac_for(iv)
    except RangeError as exc:
        raise GenerationError.at(spec, path, f"found a range that {exc}; allowed for codegen.scalar fixed: "
                                 "magnitudes below 2^30 = 1.07e9 (rescale the state or input)") from None


def _plan(model: Model, table: CandidateSet, names: Dict[sp.Symbol, str], problems: list,
          high_word: bool) -> FixedPlan:
    """The plan; `high_word`: narrow products by their high word (HIGH_WORD_LOSS)."""
    spec = model.spec
    missing = [st for st in spec.states if st.range is None]
    for st in missing:
        problems.append(GenerationError.at(spec, ("states", st.name),
                                           f"found state '{st.name}' without range; allowed for codegen.scalar "
                                           f"fixed: every state with range: [low, high] (the fixed-point scaling)"))
    declared = []
    for st in spec.states:
        if st.range is not None:
            declared.append((("states", st.name, "range"), Interval(*st.range)))
    for inp in spec.inputs:
        declared.append((("inputs", inp.name), Interval(inp.min, inp.max)))
    for path, iv in declared:
        try:
            _declared_frac(spec, path, iv)
        except GenerationError as exc:
            problems.append(exc)
    if problems:
        # without a format for every signal nothing else can be analysed
        raise problems.pop()
    signals: List[Signal] = []
    describe = lambda e: _describe(model, e)  # noqa: E731
    prof = None if spec.codegen.target is None else target(spec.codegen.target)
    mul64 = prof is None or prof.mul64
    # the portable controller, like its products, takes the divide of the 32-bit cores that have one
    hw_divide = prof is None or prof.hw_divide
    kw = dict(mul64=mul64, hw_divide=hw_divide, problems=problems, high_word=high_word, fast=spec.codegen.fast_math)
    env: Dict[sp.Symbol, Info] = {}
    state_frac = []
    for s, st in zip(model.x, spec.states):
        iv = Interval(*st.range)
        f = _declared_frac(spec, ("states", st.name, "range"), iv)
        state_frac.append(f)
        env[s] = Info(names[s], f, iv, box(f))
        signals.append(Signal(names[s], "state", st.name, iv, f, 0.0))
    for s, st, f in zip(model.r, spec.states, state_frac):
        env[s] = Info(names[s], f, Interval(*st.range), box(f))
    boxes = []
    for k, (u, inp) in enumerate(zip(model.us, spec.inputs)):
        u_iv = Interval(inp.min, inp.max)
        uf = _declared_frac(spec, ("inputs", inp.name), u_iv)
        u_lo = to_raw(Fraction(repr(inp.min)), uf, "ceil")
        u_hi = to_raw(Fraction(repr(inp.max)), uf, "floor")
        clamped = Interval(u_lo / 2.0 ** uf, u_hi / 2.0 ** uf)
        env[u] = Info(names[u], uf, u_iv, clamped)
        prev = symbols.input_prev(k)         # a move cost reads clamp(u_prev), in the box too
        env[prev] = Info(names[prev], uf, u_iv, clamped)
        signals.append(Signal(names[u], "input", inp.name, u_iv, uf, 0.0))
        boxes.append((uf, u_lo, u_hi))

    # run-time parameters: their range is their interval (set_params refuses the rest), and
    # what depends on them alone is computed once per set_params
    param_frac, param_raw = [], []
    for k, p in enumerate(spec.parameters):
        if not p.runtime:
            continue
        if p.range is None:
            raise GenerationError.at(spec, ("parameters", p.name),
                                     f"found run-time parameter '{p.name}' without range; allowed for codegen.scalar "
                                     "fixed: range: [low, high] (its fixed-point format, and the values set_params "
                                     "accepts)")
        iv = Interval(*p.range)
        f = _declared_frac(spec, ("parameters", p.name, "range"), iv)
        lo = to_raw(Fraction(repr(p.range[0])), f, "ceil")
        hi = to_raw(Fraction(repr(p.range[1])), f, "floor")
        sym = symbols.parameter(k)
        env[sym] = Info(names[sym], f, iv, Interval(lo / 2.0 ** f, hi / 2.0 ** f))
        signals.append(Signal(names[sym], "run-time parameter", p.name, iv, f, 0.0))
        param_frac.append(f)
        param_raw.append((lo, hi))
    param_c = Compiler(env, "kq", describe, signals, mul64=mul64)
    for sym, e in model.param_hoists:
        env[sym] = param_c.assign(sym.name, e, role="parameter hoist")
    if param_c.domain_used:
        raise GenerationError.at(spec, ("parameters",), "found a square root of a run-time parameter expression "
                                 "that may be negative within the ranges; allowed for codegen.scalar fixed: "
                                 "ranges where it is not")
    dist = spec.disturbance
    d_bounds = []
    if dist is not None:
        # d_hat is kept in its range by the update's clamp: the horizon reads nothing wider
        for j, (lo, hi) in enumerate(dist.range):
            d_iv = Interval(lo, hi)
            df = _declared_frac(spec, ("disturbance", "range"), d_iv)
            d_lo, d_hi = to_raw(Fraction(repr(lo)), df, "ceil"), to_raw(Fraction(repr(hi)), df, "floor")
            d = symbols.disturbance(j)
            env[d] = Info(names[d], df, d_iv, Interval(d_lo / 2.0 ** df, d_hi / 2.0 ** df))
            signals.append(Signal(names[d], "disturbance estimate", f"d_hat[{j}]", d_iv, df, 0.0))
            d_bounds.append((df, d_lo, d_hi))

    # per-step and per-candidate hoists
    ref_c = Compiler(env, "rq", describe, signals, domain=DOMAIN_FLAG_STEP, **kw)
    for sym, e in model.ref_hoists:
        env[sym] = ref_c.assign(sym.name, e)
    cand_c = Compiler(env, "pq", describe, signals, **kw)
    for sym, e in model.cand_hoists:
        env[sym] = cand_c.assign(sym.name, e)

    def horizon_step(state_err: Sequence[float], record: bool):
        """Lines of one horizon step and the error bound of the next state."""
        local = dict(env)
        for s, e in zip(model.x, state_err):
            local[s] = dataclasses.replace(local[s], err=e)
        # the error recursion only needs the bounds: no text for comments (which costs a
        # SymPy print per assignment and step)
        c = Compiler(local, "q", describe, signals if record else [], comments=record, **kw)
        if spec.hard_states:
            c.limit_mark = LIMIT_FLAG
        for sym, e in model.update_block.assignments:
            local[sym] = c.assign(sym.name, e)
        nxt = []
        for st, s, e, f in zip(spec.states, model.x, model.update_block.outputs, state_frac):
            nxt.append(c.assign(Naming.next_local(st.name), e, frac=f, role="next state"))
        return c, local, nxt

    # iterate the error recursion over the horizon (x_0 is exact)
    err = [0.0] * len(model.x)
    worst = [0.0] * len(model.x)
    for _ in range(spec.n_p):
        _, _, nxt = horizon_step(err, record=False)
        new = [n.err for n in nxt]
        if new == err:
            break         # a fixed point of the recursion: every later step gives the same bound
        err = new
        worst = [max(w, e) for w, e in zip(worst, err)]

    c, local, nxt = horizon_step(worst, record=True)
    n_update = len(c.lines)
    # the stage is scored on the new state, which the copies below put in the same locals
    c.cover = True
    for sym, e in model.stage_block.assignments:
        local[sym] = c.assign(sym.name, e)
    stage = c.value(model.stage_block.outputs[0], wide=True)
    if stage.terms is not None:
        stage_parts, stage_const = stage.terms
    elif stage.kind == "const":
        stage_parts, stage_const = (), stage.const
    else:
        stage_parts, stage_const = (stage,), Fraction(0)
    update_lines = _coded(c, 0, n_update) + [
        (f"{names[s]} = {limit_text(Naming.next_local(st.name))};", None, frozenset({Naming.next_local(st.name)}))
        for s, st in zip(model.x, spec.states)]
    stage_lines = _coded(c, n_update)

    # cost accumulator: n_p stages + terminal/dt + soft penalty must fit int64 at F_J
    dt = model.dt
    term_val, term_lines, term_comp = None, [], None
    if model.terminal_block is not None:
        term_comp = Compiler(dict(local), "eq", describe, signals, **kw)
        for sym, e in model.terminal_block.assignments:
            term_comp.env[sym] = term_comp.assign(sym.name, e)
        term_val = term_comp.value(sp.expand(model.terminal_block.outputs[0] / dt), wide=True)
    # the enclosures bound what is accumulated (a saturated value stays in its clipped
    # enclosure), often far below the formats' ends: fraction bits of J are kept that way
    def reach(v: Value) -> float:
        return min(v.worst, v.enc.mag) if v.enc.bounded else v.worst
    j_bound = spec.n_p * reach(stage) + (reach(term_val) if term_val else 0.0)
    constrained = [(st, s, f) for st, s, f in zip(spec.states, model.x, state_frac) if st.constrained]
    viol_frac = max((f for _, _, f in constrained), default=30)
    groups = violation_groups(spec)
    # each accumulator's bound: every step, every state of it at the far edge of its box
    g_bound = [spec.n_p * sum(2.0 ** (32 - state_frac[k]) for k in g.states) for g in groups]
    v_bound = sum(g_bound)
    soft_lines: List[str] = []
    for g, b in zip(groups, g_bound):
        if g.weight is not None:
            j_bound += float(Fraction(repr(g.weight)) / Fraction(dt)) * b
    # J at the resolution of its coarsest term, where that is finer than the stage's own
    # sum: each term is then accumulated without a shift of its 64-bit product (_mac_term)
    room = 61 - math.ceil(math.log2(max(j_bound, 1.0)))
    coarsest = min((t.frac for t in stage_parts), default=stage.frac)
    cost_frac = min(room, max(stage.frac, coarsest))
    if cost_frac < 0:
        problems.append(GenerationError.at(spec, ("cost",), f"the cost reaches {j_bound:.3g} over the horizon, which "
                                           "int64 cannot accumulate with the stage's resolution; allowed: smaller "
                                           "ranges or weights"))
        cost_frac = 0
    stage_err = sum(t.err for t in stage_parts)
    for t in stage_parts:
        if t.frac - cost_frac > 62:
            stage_err += reach(t)         # below one LSB of J
            continue
        text, e = _mac_term(t, t.frac - cost_frac, mul64)
        stage_err += e
        stage_lines.append((f"j += {text};", None, t.deps))
    if stage_const:
        stage_lines += _constant_accumulated(stage_const, cost_frac)
        stage_err += 0.5 * 2.0 ** -cost_frac

    # Excesses in 32-bit: the state lies in its box and its bounds in its range, both
    # within 2^30 in magnitude, so a difference fits; at most one side is positive. The
    # bounds are words of the step, opaque to the compiler (mptsc_q_opaque): GCC would
    # build a bound that is no immediate of the core's anew in every step (three
    # instructions on ARMv7-M for Van der Pol's 0.3).
    viol: Dict[str, List[str]] = {g.name: [] for g in groups}
    viol_reads: Dict[str, set] = {g.name: set() for g in groups}
    group_of = {k: g.name for g in groups for k in g.states}
    bound_lines: Coded = []

    def bound(raw: int, group: str) -> str:
        name = f"{BOUND_PREFIX}{len(bound_lines)}"
        bound_lines.append((f"const int32_t {name} = mptsc_q_opaque({i32_lit(raw)});", name, frozenset()))
        viol_reads[group].add(name)
        return name
    for st, s, f in constrained:
        x = names[s]
        group = group_of[st.index]
        terms = viol[group]
        sides = []
        hi = to_raw(Fraction(repr(st.max)), f, "floor") if st.max is not None else None
        lo = to_raw(Fraction(repr(st.min)), f, "ceil") if st.min is not None else None
        if hi is not None and lo == -hi:
            # a symmetric box: one excess of |x| (x is in its box, so -x cannot overflow)
            terms.append(_excess(f"mptsc_q_pos((({x} < 0) ? -{x} : {x}) - {bound(hi, group)})", viol_frac - f))
            continue
        if st.max is not None:
            sides.append(f"mptsc_q_pos({x} - {bound(hi, group)})")
        if st.min is not None:
            # 0 - x would be an operation without effect (MISRA C:2012 2.2); x is in its box
            sides.append(f"mptsc_q_pos(-{x})" if lo == 0 else f"mptsc_q_pos({bound(lo, group)} - {x})")
        terms.append(_excess(" + ".join(sides), viol_frac - f))
    stage_lines += [(f"{name} += " + " + ".join(terms) + ";", None, frozenset(viol_reads[name]))
                    for name, terms in viol.items()]
    # A prediction limited to its box is no longer the plant's (the double trajectory goes
    # on beyond it), so it must not be called feasible: the limit sets a flag that adds one
    # LSB of V when the horizon ends. Each step marks it with n ^ x (0 unless limited: two
    # instructions, where a 64-bit add per step costs some seven) of every state whose
    # next value does not provably stay in its box, or, on cores whose box limit sets
    # the saturation flag, that flag does (mptsc_q_limit_start and _seen; the view places
    # them): a state bounded on both sides is marked too, though its excess already says
    # so, because the flag cannot tell the states apart. Without hard constraints there
    # is no feasibility to protect.
    boxed = []
    if spec.hard_states:
        for st, s, n, f in zip(spec.states, model.x, nxt, state_frac):
            inside = n.enc.bounded and box(f).lo <= n.enc.lo and n.enc.hi <= box(f).hi
            if not inside:
                boxed.append((Naming.next_local(st.name), names[s]))
    limited = bool(boxed) or c.limit_used
    limit_lines = (f"v += (({LIMIT_FLAG} != 0) ? 1 : 0);   /* a prediction met a limit: not feasible */",) \
        if limited else ()
    v_bound += 2.0 ** -viol_frac if limited else 0.0

    if term_val is not None:
        term_lines = _coded(term_comp) + _accumulated(term_val, cost_frac)
    for g, b in zip(groups, g_bound):
        if g.weight is None:
            continue
        w = Fraction(repr(g.weight)) / Fraction(dt)
        try:
            vf32 = frac_for(Interval(0.0, b))
        except RangeError as exc:
            st = spec.states[g.states[0]]
            problems.append(GenerationError.at(
                spec, ("states", st.name, "soft"),
                f"found a soft state whose violation over the horizon (n_p x the box beyond its bounds) {exc}; "
                f"allowed for codegen.scalar fixed: a narrower range of '{st.name}', or a hard bound"))
            continue
        wf = min(30 - math.floor(math.log2(float(w))), MAX_FRAC)
        weighted = product_text(i32_lit(to_raw(w, wf)), f"mptsc_q_narrow({g.name}, {viol_frac - vf32})", mul64)
        soft_lines.append(f"j += mptsc_q_align64({weighted}, {cost_frac - (wf + vf32)});")
    if not spec.hard_states and len(groups) > 1:
        # every state soft: the reported violation is the total V
        soft_lines.append("v += " + " + ".join(g.name for g in groups[1:]) + ";")

    # a term below one LSB of its sum is dropped (_aligned): what only it read goes too
    coded = (_coded(param_c), _coded(ref_c) + bound_lines, _coded(cand_c), update_lines + stage_lines, term_lines)
    param_lines, ref_lines, cand_lines, step_lines, term_lines, dropped, reads = _live(*coded)
    kept_text = [set(param_lines), set(ref_lines), set(cand_lines), set(step_lines), set(term_lines)]
    group_reads = [frozenset().union(*(deps for text, _, deps in g if text in kt))
                   for g, kt in zip(coded, kept_text)]
    # a kept hoist is read by the step (from ctl->kp), not by the lines that derive it
    kept = tuple((k, sym.name) for k, (sym, _) in enumerate(model.param_hoists) if sym.name in reads)
    signals = [sg for sg in signals if sg.name not in dropped]

    # candidates: a in the input format, b and c in Q1.30; alpha in the input format
    fixed_inputs = tuple(
        FixedInput(uf, lo, hi, to_raw(Fraction(repr(inp.initial)), uf), to_raw(Fraction(repr(inp.safe)), uf),
                   to_raw(Fraction(repr(col.slope)), uf), tuple(to_raw(a, uf) for a in col.a),
                   tuple(to_raw(b, 30) for b in col.b), tuple(to_raw(cc, 30) for cc in col.c))
        for inp, col, (uf, lo, hi) in zip(spec.inputs, table.columns, boxes))
    signals.append(Signal("j", "cost accumulator", "sum of stage costs (dt dropped)",
                          Interval(0.0, j_bound), cost_frac, stage_err * spec.n_p, bits=64))
    for k, (g, b) in enumerate(zip(groups, g_bound)):
        what = "sum of constraint excesses" + ("" if len(groups) == 1 else " of the hard states" if g.weight is None
                                               else f" of the states of soft weight {g.weight:g}")
        signals.append(Signal(g.name, "violation accumulator", what,
                              Interval(0.0, v_bound if k == 0 and not spec.hard_states else b), viol_frac, 0.0,
                              bits=64))
    per_step = ref_c.domain_used
    domain = per_step or cand_c.domain_used or c.domain_used or (term_comp is not None and term_comp.domain_used)
    if per_step:
        ref_lines = (f"int32_t {DOMAIN_FLAG_STEP} = 0;",) + tuple(ref_lines)
    if domain:
        cand_lines = (f"int32_t {DOMAIN_FLAG} = {DOMAIN_FLAG_STEP if per_step else 0};",) + tuple(cand_lines)
    if limited:
        cand_lines = (f"int32_t {LIMIT_FLAG} = 0;",) + tuple(cand_lines)
    estimator = None
    if dist is not None:
        estimator = _estimator(model, env, state_frac, boxes, d_bounds, signals, describe, mul64)
    return FixedPlan(
        state_frac=tuple(state_frac), cost_frac=cost_frac, viol_frac=viol_frac, inputs=fixed_inputs,
        ref_hoist_lines=ref_lines, cand_hoist_lines=cand_lines, step_lines=step_lines,
        terminal_lines=term_lines, soft_lines=tuple(soft_lines),
        signals=tuple(signals), state_error=tuple(worst), reads=reads, dropped=dropped, mul64=mul64,
        domain=domain, limited=limited, limit_lines=limit_lines, limit_marks=tuple(boxed), param_frac=tuple(param_frac), param_raw=tuple(param_raw), param_lines=tuple(param_lines),
        param_kept=kept, derive_reads=group_reads[0], step_reads=frozenset().union(*group_reads[1:]),
        estimator=estimator)



def _estimator(model: Model, env: Dict[sp.Symbol, Info], state_frac, boxes, d_bounds, signals,
               describe, mul64: bool) -> FixedEstimator:
    """The estimator's integer code (docs/design.md, Disturbance estimator). It reads the
    measurement as the step limited it, and x_pred, which is stored limited to the box as
    well: the innovation of two boxed values fits int64 with room, and every enclosure
    below is over the boxes. The sum before the clamp is narrowed with saturation where
    it is not proven to fit: a saturated value lies beyond the range (one headroom bit),
    so the clamp gives what it gives on the exact sum."""
    spec = model.spec
    dist = spec.disturbance
    measured = {}
    for s, st, f in zip(model.x, spec.states, state_frac):
        measured[s] = Info(Naming.measured_local(st.name), f, Interval(*st.range), box(f))
    x_pred = [sp.Symbol(f"ctl->x_pred[{k}]", real=True) for k in range(len(model.x))]
    held = [sp.Symbol(f"ctl->d_hat[{j}]", real=True) for j in range(dist.nd)]
    upd_env: Dict[sp.Symbol, Info] = dict(measured)
    for k, (xp, st, f) in enumerate(zip(x_pred, spec.states, state_frac)):
        upd_env[xp] = Info(xp.name, f, Interval(*st.range), box(f))
    for j, h in enumerate(held):
        d = env[symbols.disturbance(j)]
        upd_env[h] = dataclasses.replace(d, name=h.name)
    uc = Compiler(upd_env, "ei", describe, signals, mul64=mul64, domain=DOMAIN_FLAG_ESTIMATOR)
    d_error = []
    update: List[str] = []
    for j, (row, (df, lo, hi)) in enumerate(zip(dist.gain, d_bounds)):
        e = held[j] + sp.Add(*[sp.Rational(repr(g)) * (x - xp) for x, xp, g in zip(model.x, x_pred, row) if g != 0])
        v = uc.assign(f"dn{j}", e, frac=df, role="estimator: d_hat + L (x - x_pred)")
        update.append(f"ctl->d_hat[{j}] = mptsc_q_clamp({v.name}, {i32_lit(lo)}, {i32_lit(hi)});")
        d_error.append(v.err)
    update_lines = ("if (ctl->predicted != 0) {   /* innovation: the measurement minus the model's prediction of it */",
                    *("    " + ln for ln in uc.lines + update), "}")
    # the prediction from the applied input, which the clamp left in its box
    best = [Naming.best_input_local(i.name) if len(spec.inputs) > 1 else "best_u" for i in spec.inputs]
    pred_env: Dict[sp.Symbol, Info] = dict(measured)
    for u, inp, b, (uf, u_lo, u_hi) in zip(model.us, spec.inputs, best, boxes):
        pred_env[u] = Info(b, uf, Interval(inp.min, inp.max), Interval(u_lo / 2.0 ** uf, u_hi / 2.0 ** uf))
    for j in range(dist.nd):
        pred_env[symbols.disturbance(j)] = env[symbols.disturbance(j)]
    from .plan import predictor_block
    block = predictor_block(model)
    pc = Compiler(pred_env, "ep", describe, signals, mul64=mul64, domain=DOMAIN_FLAG_ESTIMATOR)
    for sym, e in block.assignments:
        pred_env[sym] = pc.assign(sym.name, e)
    outs = [pc.assign(f"xp{k}", e, frac=f, role="estimator: x_pred")
            for k, (e, f) in enumerate(zip(block.outputs, state_frac))]
    # a square root of a negative value in the prediction: no prediction, so no update
    # from it next step (the horizon's candidates would carry the same flag)
    dome_decl = (f"    int32_t {DOMAIN_FLAG_ESTIMATOR} = 0;",) if pc.domain_used else ()
    predict = ("{   /* the next measurement as the model predicts it from the applied input */", *dome_decl,
               *("    " + ln for ln in pc.lines),
               *(f"    ctl->x_pred[{k}] = {limit_text(o.name)};" for k, o in enumerate(outs)),
               f"    ctl->predicted = {flag(f'{DOMAIN_FLAG_ESTIMATOR} == 0')};" if pc.domain_used
               else "    ctl->predicted = 1;", "}")
    return FixedEstimator(tuple(f for f, _, _ in d_bounds), tuple(lo for _, lo, _ in d_bounds),
                          tuple(hi for _, _, hi in d_bounds), update_lines, predict,
                          tuple(d_error), tuple(o.err for o in outs))


Coded = List[Tuple[str, Optional[str], FrozenSet[str]]]     # (line, the name it defines, what it reads)


def _coded(comp: Compiler, start: int = 0, end: Optional[int] = None) -> Coded:
    return [(text, name, deps) for text, (name, deps) in zip(comp.lines[start:end], comp.defs[start:end])]


def _live(*groups: Coded):
    """The groups' lines without the definitions nothing reads (statements, which define
    nothing, are what is read from), and the names dropped."""
    live: set = set()
    keep = set()
    flat = [(g, k, line) for g, group in enumerate(groups) for k, line in enumerate(group)]
    for g, k, (_, name, deps) in reversed(flat):
        if name is None or name in live:
            keep.add((g, k))
            live |= deps
    dropped = {name for g, k, (_, name, _) in flat if (g, k) not in keep and name is not None}
    return tuple(tuple(text for k, (text, _, _) in enumerate(group) if (g, k) in keep)
                 for g, group in enumerate(groups)) + (frozenset(dropped), frozenset(live))


def _excess(sides: str, shift: int) -> str:
    """int64 text of a state's excess (int32 `sides`) with `shift` more fraction bits."""
    return f"(int64_t)({sides})" if shift == 0 else f"mptsc_q_lsl64({sides}, {shift})"

