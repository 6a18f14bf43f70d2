"""Interval arithmetic over SymPy expressions (for fixed-point range analysis).

Bounds are computed in double precision and widened outward by a few ulps at every
operation, so they enclose the exact range of each subexpression over the given input
boxes (up to the usual dependency over-approximation of interval arithmetic).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Dict, Mapping

import sympy as sp


def _down(v: float) -> float:
    # an exact zero stays zero: with gradual underflow, a sum or product is 0 only if exact
    if v == 0 or v == -math.inf:
        return v
    return math.nextafter(math.nextafter(v, -math.inf), -math.inf)


def _up(v: float) -> float:
    if v == 0 or v == math.inf:
        return v
    return math.nextafter(math.nextafter(v, math.inf), math.inf)


@dataclass(frozen=True)
class Interval:
    lo: float
    hi: float

    @staticmethod
    def point(v: float) -> "Interval":
        return Interval(float(v), float(v))

    @property
    def mag(self) -> float:
        return max(abs(self.lo), abs(self.hi))

    @property
    def bounded(self) -> bool:
        return math.isfinite(self.lo) and math.isfinite(self.hi)

    def __add__(self, o: "Interval") -> "Interval":
        return Interval(_down(self.lo + o.lo), _up(self.hi + o.hi))

    def __neg__(self) -> "Interval":
        return Interval(-self.hi, -self.lo)

    def __mul__(self, o: "Interval") -> "Interval":
        ps = [_prod(a, b) for a in (self.lo, self.hi) for b in (o.lo, o.hi)]
        return Interval(_down(min(ps)), _up(max(ps)))

    def union(self, o: "Interval") -> "Interval":
        return Interval(min(self.lo, o.lo), max(self.hi, o.hi))

    def contains(self, v: float) -> bool:
        return self.lo <= v <= self.hi

    def __str__(self) -> str:
        return f"[{self.lo:.6g}, {self.hi:.6g}]"


def _prod(a: float, b: float) -> float:
    if a == 0 or b == 0:
        return 0.0
    return a * b


def _monotone(f: Callable[[float], float], x: Interval, increasing: bool = True) -> Interval:
    a, b = (f(x.lo), f(x.hi)) if x.bounded else (f(max(x.lo, -1e300)), f(min(x.hi, 1e300)))
    lo, hi = (a, b) if increasing else (b, a)
    return Interval(_down(lo), _up(hi))


def _pow_int(x: Interval, n: int) -> Interval:
    if n == 0:
        return Interval.point(1.0)
    if n < 0:
        return _recip(_pow_int(x, -n))
    if n % 2 == 1:
        return Interval(_down(x.lo ** n), _up(x.hi ** n))
    lo = 0.0 if x.lo <= 0 <= x.hi else min(x.lo ** n, x.hi ** n)
    return Interval(_down(lo), _up(max(x.lo ** n, x.hi ** n)))


def _recip(x: Interval) -> Interval:
    if x.lo <= 0 <= x.hi:
        return Interval(-math.inf, math.inf)
    return Interval(_down(1.0 / x.hi), _up(1.0 / x.lo))


def _periodic(f, x: Interval, peak: float) -> Interval:
    """sin/cos: the extremes are at the ends or at peaks/troughs inside the interval."""
    if not x.bounded or x.hi - x.lo >= 2 * math.pi:
        return Interval(-1.0, 1.0)
    vals = [f(x.lo), f(x.hi)]
    k = math.ceil((x.lo - peak) / math.pi)
    while peak + k * math.pi <= x.hi:
        vals.append(f(peak + k * math.pi))
        k += 1
    return Interval(max(-1.0, _down(min(vals))), min(1.0, _up(max(vals))))


def _safe(f):
    def g(v):
        try:
            return f(v)
        except OverflowError:
            return math.inf
    return g


FUNCTIONS: Dict[str, Callable[[Interval], Interval]] = {
    "tanh": lambda x: _monotone(math.tanh, x),
    "atan": lambda x: _monotone(math.atan, x),
    "exp": lambda x: _monotone(_safe(math.exp), x),
    "sin": lambda x: _periodic(math.sin, x, math.pi / 2),
    "cos": lambda x: _periodic(math.cos, x, 0.0),
    "Abs": lambda x: Interval(0.0 if x.lo <= 0 <= x.hi else min(abs(x.lo), abs(x.hi)), x.mag),
    "sign": lambda x: Interval(-1.0 if x.lo < 0 else (0.0 if x.lo == 0 else 1.0),
                               1.0 if x.hi > 0 else (0.0 if x.hi == 0 else -1.0)),
}


class Unsupported(ValueError):
    pass


def evaluate(e: sp.Expr, env: Mapping[sp.Symbol, Interval]) -> Interval:
    """Interval enclosure of `e` over the boxes in `env`."""
    if e.is_Symbol:
        if e not in env:
            raise KeyError(f"no interval for {e}")
        return env[e]
    if e.is_Number or e.is_NumberSymbol:
        v = float(e)
        return Interval(_down(v), _up(v)) if not float(v).is_integer() else Interval.point(v)
    if e.is_Add:
        out = Interval.point(0.0)
        for a in e.args:
            out = out + evaluate(a, env)
        return out
    if e.is_Mul:
        out = Interval.point(1.0)
        for a in e.args:
            out = out * evaluate(a, env)
        return out
    if e.is_Pow:
        base = evaluate(e.base, env)
        if e.exp.is_Integer:
            return _pow_int(base, int(e.exp))
        if e.exp == sp.S.Half:
            lo = max(base.lo, 0.0)
            return Interval(_down(math.sqrt(lo)), _up(math.sqrt(max(base.hi, 0.0))))
        if e.exp.is_Rational and e.exp.q == 2:
            # x^(k/2) = sqrt(x)^k, defined for x >= 0 (the negative part is a domain error)
            root = Interval(_down(math.sqrt(max(base.lo, 0.0))), _up(math.sqrt(max(base.hi, 0.0))))
            return _pow_int(root, int(e.exp.p))
        raise Unsupported(f"power {sp.sstr(e.exp)}")
    name = type(e).__name__
    if name in ("Max", "Min"):
        vals = [evaluate(a, env) for a in e.args]
        pick = max if name == "Max" else min
        return Interval(pick(v.lo for v in vals), pick(v.hi for v in vals))
    if name in FUNCTIONS:
        return FUNCTIONS[name](evaluate(e.args[0], env))
    raise Unsupported(name)
