"""SymPy expression -> C (float/double) or C++ (double) text.

Built on SymPy's C99 code printer; what we change and why:

* literals: the shortest decimal that round-trips to the target type (at most 9
  significant digits for float, 17 for double), with the type's suffix, so no
  constant is silently promoted to double (-Wdouble-promotion) and none loses bits;
* integer powers become products (x*x*x), never pow();
* functions get the float variants (tanhf) for float, std:: for C++;
* min/max/sign call the runtime's NaN-propagating versions: C's fmax(NaN, 1) is 1,
  which would let a diverged prediction look finite (docs/design.md, Non-finite predictions);
* Rational coefficients print as one literal (0.01f*x), never as (1.0/100.0)*x;
* with fma=True, sums of products print as nested MPTSC_FMA_F/_D(a, b, c): a fused
  multiply-add where the target has a fast one (the runtime decides), a*b + c elsewhere,
  independent of the compiler's -ffp-contract and -std settings;
* with fast=True, tanh/exp call the runtime's documented approximations (fast_math);
* every product or quotient that is an operand of a sum is parenthesised, as is every
  comparison under ?: -- MISRA C:2012 rule 12.1 wants precedence made explicit wherever
  operators of different precedence meet (docs/misra.md).
"""
from __future__ import annotations

import math
import struct
from typing import Dict, Mapping, Optional

import sympy as sp
from sympy.printing.c import C99CodePrinter
from sympy.printing.precedence import PRECEDENCE, precedence

from .model import fusable, latency, split_product
from .symbols import is_model_symbol

MATH_FUNCTIONS = ("sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh",
                  "exp", "log", "sqrt")


FLT_MAX = 3.4028234663852886e38
FLT_MIN = 1.1754943508222875e-38      # the smallest normal float


class ConstantRangeError(ValueError):
    """A constant of the model that the C type cannot hold."""

    def __init__(self, value: float, single: bool):
        self.value, self.single = value, single
        super().__init__(f"constant {value!r} outside the range of {'float' if single else 'double'}")


def float32(value: float) -> float:
    return struct.unpack("<f", struct.pack("<f", value))[0]


def literal(value: float, single: bool = False) -> str:
    """C (and C++) literal of `value` as a float (`single`) or a double."""
    try:
        value = float(value)
    except OverflowError:
        raise ConstantRangeError(math.inf, single) from None
    if not math.isfinite(value):
        raise ConstantRangeError(value, single)
    if single and value != 0 and not (FLT_MIN <= abs(value) <= FLT_MAX):
        raise ConstantRangeError(value, single)     # it would overflow, or flush to zero
    if single:
        target = float32(value)
        for digits in range(6, 10):
            text = "%.*g" % (digits, target)
            if float32(float(text)) == target:
                break
        suffix = "f"
    else:
        text = repr(value)
        suffix = ""
    if "e" in text:
        mant, exp = text.split("e")
        if "." not in mant:
            mant += ".0"
        text = f"{mant}e{int(exp)}"
    elif "." not in text:
        text += ".0"
    return text + suffix


def _binds_tighter_than_a_sum(text: str) -> bool:
    """Whether `text` has a * or / outside any parentheses (after a leading sign)."""
    depth = 0
    for ch in text.lstrip("-"):
        if ch in "([":
            depth += 1
        elif ch in ")]":
            depth -= 1
        elif depth == 0 and ch in "*/":
            return True
    return False


class CExprPrinter(C99CodePrinter):
    """Prints one expression; `names` maps SymPy symbols to C identifiers."""

    def __init__(self, single: bool = True, names: Mapping[sp.Symbol, str] = None, cxx: bool = False,
                 fma: bool = False, fast: bool = False, latency_order: bool = False):
        super().__init__({"strict": False})
        self.single = single and not cxx       # float (suffix f, tanhf) or double
        self.cxx = cxx
        self.fma = fma and not cxx
        # the approximations are float's (runtime/mptsc_fastmath.h); double keeps libm
        self.fast = fast and self.single
        # lock-step layout: the slowest product enters the multiply-add chain last, so
        # the chain does not wait for it
        self.latency_order = latency_order
        self.names: Dict[sp.Symbol, str] = dict(names or {})
        self.used_functions: set = set()

    # -- numbers
    def _lit(self, v) -> str:
        return literal(v, self.single)

    def _print_Integer(self, e):
        return self._lit(int(e))

    def _print_Rational(self, e):
        return self._lit(sp.Float(e, 30))

    def _print_Float(self, e):
        return self._lit(e)

    def _print_NumberSymbol(self, e):
        return self._lit(sp.Float(e.evalf(30), 30))

    _print_Pi = _print_NumberSymbol
    _print_Exp1 = _print_NumberSymbol

    def _print_Zero(self, e):
        return self._lit(0)

    def _print_One(self, e):
        return self._lit(1)

    def _print_NegativeOne(self, e):
        return self._lit(-1)

    def _print_Half(self, e):
        return self._lit(0.5)

    # -- names
    def _print_Symbol(self, e):
        if e in self.names:
            return self.names[e]
        if is_model_symbol(e):       # x[0] would print as C's x[0]: every one must be named
            raise ValueError(f"no C name for the model symbol {e}")
        return super()._print_Symbol(e)

    def _print_Dummy(self, e):
        if e in self.names:
            return self.names[e]
        return super()._print_Dummy(e)

    # -- arithmetic
    # -- fused multiply-adds
    def _scaled_tanh(self, t: sp.Expr):
        """fast_math: c * tanh(b * s) -> (s, b, c), printed as one scaled approximation
        whose coefficients absorb b and c at compile time."""
        if not self.fast:
            return None
        coeff, rest = t.as_coeff_Mul() if t.is_Mul else (sp.S.One, t)
        if not isinstance(rest, sp.tanh):
            return None
        b, s = rest.args[0].as_coeff_Mul()
        return s, b, coeff

    def _fusable(self, t: sp.Expr) -> bool:
        # a scaled fast tanh is one call, not a product to fuse
        return self._scaled_tanh(t) is None and fusable(t)

    def _plain_sum(self, e, order=None) -> str:
        """a + (b*c) - (d/e): SymPy's term order and signs, products parenthesised."""
        out = []
        for k, term in enumerate(self._as_ordered_terms(e, order=order)):
            t = self._print(term)
            sign = "-" if t.startswith("-") and not term.is_Add else "+"
            if sign == "-":
                t = t[1:]
            wrap = term.is_Add or precedence(term) < PRECEDENCE["Add"] or _binds_tighter_than_a_sum(t)
            if k == 0:
                t = t if sign == "+" else f"-{t}"
                out.append(f"({t})" if wrap else t)
            else:
                out.append(f" {sign} ({t})" if wrap else f" {sign} {t}")
        return "".join(out)

    def _print_Add(self, e, order=None):
        if not self.fma:
            return self._plain_sum(e, order)
        terms = list(e.args)
        candidates = [t for t in terms if self._fusable(t)]
        if not candidates:
            return self._plain_sum(e, order)
        if self.latency_order:
            t = max(candidates, key=latency)
        else:
            t = candidates[-1]
        rest = [u for u in terms if u is not t]
        a, b = split_product(t)
        self.used_functions.add("fma")
        macro = "MPTSC_FMA_F" if self.single else "MPTSC_FMA_D"
        rest_text = self._print(sp.Add(*rest, evaluate=False)) if len(rest) > 1 else self._print(rest[0])
        return f"{macro}({self._print(a)}, {self._print(b)}, {rest_text})"

    def _print_scaled_tanh(self, e) -> Optional[str]:
        scaled = self._scaled_tanh(e)
        if scaled is None:
            return None
        s, b, c = scaled
        self.used_functions.add("fast_tanh")
        return f"mptsc_fast_tanh_scaled_f({self._print(s)}, {self._lit(b)}, {self._lit(c)})"

    def _print_Mul(self, e):
        scaled = self._print_scaled_tanh(e)
        if scaled is not None:
            return scaled
        coeff, rest = e.as_coeff_Mul()
        if coeff.is_negative:
            inner = self._print_Mul(-e) if not (-e).is_Atom else self._print(-e)
            return "-" + inner
        num, den = [], []
        for f in sp.Mul.make_args(rest):
            if f.is_Pow and f.exp.is_Integer and f.exp.is_negative:
                den.append(f.base if f.exp == -1 else sp.Pow(f.base, -f.exp, evaluate=False))
            elif f != 1:
                num.append(f)
        parts = [] if coeff == 1 else [self._print(coeff)]
        parts += [self.parenthesize(f, PRECEDENCE["Mul"]) for f in num]
        text = "*".join(parts) if parts else self._lit(1)
        if den:
            if len(den) == 1:
                text += "/" + self.parenthesize(den[0], PRECEDENCE["Mul"], strict=True)
            else:
                text += "/(" + "*".join(self.parenthesize(d, PRECEDENCE["Mul"]) for d in den) + ")"
        return text

    def _print_Pow(self, e):
        b, x = e.base, e.exp
        if x.is_Integer:
            n = int(x)
            if n == 0:
                return self._lit(1)
            base = self.parenthesize(b, PRECEDENCE["Mul"]) if not b.is_Atom else self._print(b)
            prod = "*".join([base] * abs(n))
            if n > 0:
                return prod
            return f"{self._lit(1)}/" + (prod if abs(n) == 1 else f"({prod})")
        if x == sp.S.Half:
            return self._func("sqrt", [b])
        if x == -sp.S.Half:
            return f"{self._lit(1)}/" + self._func("sqrt", [b])
        return self._func("pow", [b, x])

    def parenthesize(self, item, level, strict=False):
        # Our Pow prints as a product, so it binds like a Mul, not tighter.
        if isinstance(item, sp.Pow) and item.exp.is_Integer and abs(int(item.exp)) >= 2:
            prec = PRECEDENCE["Mul"]
            text = self._print(item)
            return f"({text})" if prec < level or (strict and prec == level) or item.exp < 0 else text
        if isinstance(item, sp.Mul) and item.as_coeff_Mul()[0].is_negative:
            return f"({self._print(item)})"
        if isinstance(item, sp.Number) and item.is_negative:
            return f"({self._print(item)})"
        return super().parenthesize(item, level, strict)

    # -- functions
    def _func(self, name: str, args) -> str:
        self.used_functions.add(name)
        if self.cxx:
            cname = f"std::{name}"
        elif self.single:
            cname = name + "f"
        else:
            cname = name
        return f"{cname}(" + ", ".join(self._print(a) for a in args) + ")"

    def _runtime(self, name: str, args) -> str:
        self.used_functions.add(name)
        suffix = "f" if self.single else "d"
        return f"mptsc_{name}_{suffix}(" + ", ".join(self._print(a) for a in args) + ")"

    def _print_Abs(self, e):
        return self._func("fabs", e.args)

    def _print_sign(self, e):
        return self._runtime("sign", e.args)

    def _nary(self, name, args):
        args = list(args)
        text = self._print(args[-1])
        for a in reversed(args[:-1]):
            suffix = "f" if self.single else "d"
            self.used_functions.add(name)
            text = f"mptsc_{name}_{suffix}({self._print(a)}, {text})"
        return text

    def _print_Max(self, e):
        return self._nary("max", e.args)

    def _print_Min(self, e):
        return self._nary("min", e.args)

    def _print_Heaviside(self, e):
        # derivative of max/min/abs in the reference model's Jacobians
        x = self._print(e.args[0])
        h0 = self._print(e.args[1]) if len(e.args) > 1 else self._lit(0.5)
        return f"((({x}) > 0) ? {self._lit(1)} : ((({x}) < 0) ? {self._lit(0)} : {h0}))"

    def _print_DiracDelta(self, e):
        # derivative of sign(): zero almost everywhere
        return self._lit(0)

    def _print_Function(self, e):
        name = type(e).__name__
        raise ValueError(f"no C translation for the function '{name}'")


FAST_FUNCTIONS = ("tanh", "exp")


def _make_math(name):
    def method(self, e):
        scaled = self._print_scaled_tanh(e) if name == "tanh" else None
        if scaled is not None:
            return scaled
        if self.fast and name in FAST_FUNCTIONS:
            return self._runtime(f"fast_{name}", e.args)
        return self._func(name, e.args)
    method.__name__ = f"_print_{name}"
    return method


for _name in MATH_FUNCTIONS:
    setattr(CExprPrinter, f"_print_{_name}", _make_math(_name))
