"""The disturbance model and the estimator gain (docs/design.md, Disturbance estimator).

A plant file's `disturbance:` adds unknown constants d to the model: `enter: input` adds
d_j to input j inside f (the input-disturbance model: friction, bias and gain errors
look like an input offset at steady state); `enter: {x2: c}` adds c*d to the named state
equations. The controller estimates d each step from the measured state and its own
one-step prediction, d_hat += L (x_k - F(x_{k-1}, u_{k-1}, d_hat)), and predicts with d_hat.

With every state measured, the error of the estimate obeys e_k = (I - L G) e_{k-1} to
first order, G = dF/dd the sensitivity of the one-step map to d, so the design only
needs G at the operating point: `gain: auto` places every eigenvalue of I - L G at the
stated pole, L = (1 - pole) (G^T W G)^{-1} G^T W (W the stated weights), which is the
weighted least-squares inverse of G scaled by the step each sample should take.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

import numpy as np
import sympy as sp

from . import symbols
from .discretise import discretise

DEFAULT_POLE = 0.9
# G^T W G closer to singular than this (relative to its largest eigenvalue) means some d
# hardly moves the measured states: no gain can estimate it.
MIN_CONDITION = 1e-12


@dataclass(frozen=True)
class Disturbance:
    enter: str                                  # "input" | "states"
    coefficients: Tuple[Tuple[int, float], ...]  # enter states: (state index, coefficient) of the one d
    range: Tuple[Tuple[float, float], ...]      # per d: the box the estimate is kept in
    gain: Tuple[Tuple[float, ...], ...]         # nd x nx, given or designed
    auto: bool = False
    pole: Optional[float] = None                # gain auto
    weights: Tuple[float, ...] = ()             # gain auto
    operating_point: Tuple[Tuple[float, ...], Tuple[float, ...]] = ((), ())   # (x, u) of the design

    @property
    def nd(self) -> int:
        return len(self.range)

    def describe(self, spec) -> str:
        if self.enter == "input":
            where = "added to " + ", ".join(i.name for i in spec.inputs)
        else:
            where = "in " + ", ".join(f"{spec.states[k].name} (x {c:g})" for k, c in self.coefficients)
        how = (f"pole placement at {self.pole:g} per sample (weights {', '.join(f'{w:g}' for w in self.weights)})"
               if self.auto else "given")
        return f"{self.nd} constant(s) {where}; gain {how}"


def count(enter, ninputs: int) -> int:
    return ninputs if enter == "input" else 1


def disturbed(f: Sequence[sp.Expr], dist: Optional[Disturbance], us: Sequence[sp.Symbol]) -> Tuple[sp.Expr, ...]:
    """f with the disturbance symbols d[k] in it (f itself without a disturbance model)."""
    if dist is None:
        return tuple(f)
    if dist.enter == "input":
        sub = {u: u + symbols.disturbance(j) for j, u in enumerate(us)}
        return tuple(sp.sympify(e).xreplace(sub) for e in f)
    coef = dict(dist.coefficients)
    d = symbols.disturbance(0)
    return tuple(sp.sympify(e) + sp.Rational(repr(coef[k])) * d if k in coef else sp.sympify(e)
                 for k, e in enumerate(f))


def one_step(method: str, x, f, dt) -> Tuple[sp.Expr, ...]:
    """F(x, u, d): the prediction's one-step map with its stages inlined."""
    dis = discretise(method, x, f, dt)
    out = list(dis.outputs)
    for sym, rhs in reversed(dis.stages):
        out = [e.xreplace({sym: rhs}) for e in out]
    return tuple(out)


def sensitivity(method: str, x, us, f_d, dt, nd: int, x_op, u_op) -> np.ndarray:
    """G = dF/dd (nx x nd) at (x_op, u_op, d = 0)."""
    F = one_step(method, x, f_d, dt)
    ds = [symbols.disturbance(k) for k in range(nd)]
    at = {**dict(zip(x, x_op)), **dict(zip(us, u_op)), **{d: 0 for d in ds}}
    return np.array([[_real(sp.diff(Fi, d), at) for d in ds] for Fi in F], dtype=float)


def _real(e: sp.Expr, at: dict) -> float:
    """A derivative's value at a point, NaN where it is not a finite real number (complex,
    undefined, infinite, a min or max of such): the caller reports that the disturbance's
    effect is not finite there."""
    try:
        v = complex(e.xreplace(at).evalf(30))
    except (TypeError, ValueError, ZeroDivisionError, OverflowError):
        return float("nan")
    return v.real if v.imag == 0 and np.isfinite(v.real) else float("nan")


def pole_placement(G: np.ndarray, pole: float, weights: Sequence[float]) -> np.ndarray:
    """L (nd x nx) with every eigenvalue of I - L G at `pole`; raises ValueError when some
    d does not reach the measured states."""
    W = np.diag(np.asarray(weights, float))
    with np.errstate(all="ignore"):   # an overflow is a non-finite M, refused below
        M = G.T @ W @ G
        if not np.all(np.isfinite(M)):
            raise ValueError("not finite")
        ev = np.linalg.eigvalsh(M)
        if ev.max() <= 0 or ev.min() <= MIN_CONDITION * ev.max():
            raise ValueError("singular")
        L = (1.0 - pole) * np.linalg.solve(M, G.T @ W)
    if not np.all(np.isfinite(L)):
        raise ValueError("not finite")
    return L


def error_poles(L: np.ndarray, G: np.ndarray) -> np.ndarray:
    """Eigenvalues of I - L G: how the estimate's error decays per sample (linearised)."""
    with np.errstate(all="ignore"):   # a non-finite product gives non-finite poles, refused by the caller
        A = np.eye(G.shape[1]) - L @ G
    if not np.all(np.isfinite(A)):
        return np.full(G.shape[1], np.inf)
    return np.linalg.eigvals(A)
