"""Notes and warnings about a valid plant: settings that do nothing, and controllers that
will not work as the user expects. Generation goes on (exit status 0) unless the user asks
for --strict, which makes warnings errors.

* An integrator is stable for a mode with eigenvalue lambda (Re lambda < 0) only if its
  amplification |R(dt lambda)| <= 1 (discretise.py): explicit Euler's R(z) = 1 + z needs
  dt <= -2 Re(lambda) / |lambda|^2 (dt <= 2 tau for a real mode with time constant tau),
  RK4's a little more than that (dt <= 2.79 tau). Beyond, every prediction of that mode
  grows while the plant decays: the controller scores garbage and, once the growth
  overflows, reports MPTSC_DIVERGED on every step. f is linearised at sample points of the
  declared ranges and at the simulation's x0; a mode is reported when its growth over the
  horizon exceeds HORIZON_GROWTH.
* The work per step: rollouts x horizon steps x operations per prediction step. Above
  WORK_NOTE_OPERATIONS a note says so; docs/design.md, Limits explains the figure.
"""
from __future__ import annotations

import itertools
import math
import random
from typing import Dict, List, Sequence, Tuple

import mpmath
import sympy as sp

from .discretise import NAMES, amplification
from .errors import Problem
from .scalar import scalar_for
from .spec import Spec, located_problem

# The paper's Van der Pol controller (11 rollouts x 50 steps x 21 operations) is 11,550
# operations per control step and measured 8,715 instructions on a Cortex-M4F. 200,000
# operations is some 150,000 instructions there, 0.9 ms at 168 MHz: past most sample
# times such a part serves.
WORK_NOTE_OPERATIONS = 200_000
# Points per linearisation: three values per state and input, at most this many.
MAX_POINTS = 243
# A mode is worth a warning if Euler makes it grow by more than this factor over the
# horizon: a lightly damped oscillation that Euler amplifies by 1.05 over 50 steps (a
# cart-pole's pendulum at dt = 10 ms) distorts the predictions by 5 % and never diverges.
HORIZON_GROWTH = 1.1


def notes(spec: Spec) -> Tuple[Problem, ...]:
    """Settings that are valid but do nothing as combined (severity "note")."""
    out = []
    scalar = scalar_for(spec.codegen.scalar)
    if spec.codegen.fast_math and scalar.fast_math_note:
        out.append(located_problem(spec, ("codegen", "fast_math"),
                                   f"has no effect with codegen.scalar {scalar.name}: {scalar.fast_math_note}; "
                                   "fast_math is for float and fixed", "note"))
    return tuple(out)


def work_note(spec: Spec, ops_per_step: int, rollouts: int) -> Tuple[Problem, ...]:
    steps = rollouts * spec.n_p
    total = steps * ops_per_step
    if total <= WORK_NOTE_OPERATIONS:
        return ()
    return (located_problem(spec, ("horizon",),
                            f"each control step predicts {rollouts} rollouts x {spec.n_p} steps = {steps:,} "
                            f"prediction steps of about {ops_per_step} operations, some {total:,} operations "
                            f"(the paper's Van der Pol controller: 11,550); check it fits the sample time "
                            f"of {spec.sample_time:g} s on the target (a shorter horizon or fewer candidates "
                            "cut it)", "note"),)


def work_text(spec: Spec, ops_per_step: int, rollouts: int) -> str:
    steps = rollouts * spec.n_p
    return (f"{rollouts} rollouts x {spec.n_p} steps = {steps:,} prediction steps x about {ops_per_step} "
            f"operations = {steps * ops_per_step:,} operations per control step")


# ---------------------------------------------------------------------------- Euler stability

_NUMERIC = {"Heaviside": lambda x, h=0.5: 1.0 if x > 0 else (0.0 if x < 0 else h),
            "DiracDelta": lambda *a: 0.0, "sign": lambda x: (x > 0) - (x < 0),
            "Max": max, "Min": min, "Abs": abs}


def _points(spec: Spec) -> List[Tuple[bool, Tuple[float, ...]]]:
    """Sample points (x..., u), deterministic, each marked whether it is where the plant
    runs: the simulation's x0 and the centre of the ranges; then the corners and edge
    midpoints of the declared ranges."""
    axes = []
    for st in spec.states:
        lo, hi = st.range if st.range else (st.min, st.max)
        if lo is None or hi is None:
            known = [v for v in (lo, hi) if v is not None]
            c = known[0] if known else 0.0
            lo, hi = (c - 1.0, c + 1.0) if not known else (min(c, 0.0), max(c, 0.0))
            if lo == hi:
                lo, hi = lo - 1.0, hi + 1.0
        axes.append((lo, 0.5 * (lo + hi), hi))
    u_mid = tuple(0.5 * (i.min + i.max) for i in spec.inputs)
    for i in spec.inputs:
        axes.append((i.min, 0.5 * (i.min + i.max), i.max))
    grid = list(itertools.product(*axes))
    if len(grid) > MAX_POINTS:
        grid = random.Random(0).sample(grid, MAX_POINTS)
    main = [tuple(a[1] for a in axes[:len(spec.states)]) + u_mid]
    if spec.simulation is not None and len(spec.simulation.x0) == len(spec.states):
        u0 = spec.simulation.u0 if spec.simulation.u0 is not None else spec.inputs[0].initial
        main.insert(0, tuple(spec.simulation.x0) + (u0,) * len(spec.inputs))
    return [(True, p) for p in main] + [(False, p) for p in grid]


def euler_warnings(spec: Spec) -> Tuple[Problem, ...]:
    """A warning if Euler is unstable where the plant runs (x0, the centre of the ranges),
    a note if only elsewhere in the declared ranges."""
    x, u = spec.state_symbols(), spec.input_symbols()
    params = spec.default_values()   # a run-time parameter at its default
    f = [sp.sympify(e).xreplace(params) for e in spec.dynamics]
    jac = [[sp.diff(fi, xj) for xj in x] for fi in f]
    try:
        fn = sp.lambdify(list(x) + list(u), jac, modules=[_NUMERIC, "math"])
    except Exception:          # a function lambdify cannot print: nothing to say about stability
        return ()
    dt, method = spec.sample_time, spec.integrator
    worst: Dict[bool, Tuple[float, complex, Sequence[float], Tuple[float, ...]]] = {}
    for central, point in _points(spec):
        try:
            a = fn(*point)
        except (ValueError, ZeroDivisionError, OverflowError, TypeError):
            continue          # outside a function's domain (sqrt of a negative level, say)
        if not all(isinstance(v, (int, float)) and math.isfinite(v) for row in a for v in row):
            continue          # complex (a real power of a negative level) or overflowed
        try:
            values, vectors = mpmath.eig(mpmath.matrix(a))
        except (ZeroDivisionError, ValueError, RuntimeError):
            continue          # mpmath's QR did not converge (a matrix of 1e300 next to 1): no advice there
        for k, lam in enumerate(values):
            try:
                lam = complex(lam)
            except OverflowError:
                continue
            growth = _growth(method, dt * lam)
            if lam.real >= 0 or growth <= 1 or spec.n_p * math.log(growth) <= math.log(HORIZON_GROWTH):
                continue
            limit = _stable_step(method, lam, dt)
            if central not in worst or limit < worst[central][0]:
                vec = [abs(complex(vectors[i, k])) for i in range(len(x))]
                worst[central] = (limit, lam, vec, point)
    if not worst:
        return ()
    central = True in worst
    limit, lam, vec, point = worst[central]
    top = max(vec) or 1.0
    names = [st.name for st, v in zip(spec.states, vec) if v >= 0.3 * top]
    at = ", ".join(f"{n} = {v:.4g}" for n, v in zip([s.name for s in spec.states] + [i.name for i in spec.inputs],
                                                     point))
    growth = _growth(method, dt * lam)
    rk4 = method == "euler" and _growth("rk4", dt * lam) <= 1
    where = "" if central else ", a point of the declared ranges away from x0 and their centre"
    return (located_problem(spec, ("sample_time",),
                            f"{NAMES[method].split(' (')[0]} is unstable at dt = {dt:g} s for the mode of "
                            f"{'state' if len(names) == 1 else 'states'} {', '.join(names)} (time constant "
                            f"{1 / abs(lam):.3g} s, eigenvalue {_eig_text(lam)} at {at}){where}: its predictions "
                            f"grow by {_times(growth)} per step ({_power_text(growth, spec.n_p)} over the horizon) while the "
                            "plant decays" + (", and the controller will report MPTSC_DIVERGED once they overflow"
                                              if central else "")
                            + f"; allowed: sample_time below {limit:.3g} s (the largest stable step)"
                            + (", integrator: rk4 (stable at this step)" if rk4 else "")
                            + ", or a model without that fast mode", "warning" if central else "note"),)


def _stable_step(method: str, lam: complex, dt: float) -> float:
    """The largest sample time at which the method is stable for the mode lambda (the
    stable steps are an interval from 0 for Euler and RK4 on a decaying mode)."""
    if method == "euler":
        return -2 * lam.real / abs(lam) / abs(lam)
    lo, hi = 0.0, dt
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if _growth(method, mid * lam) <= 1 else (lo, mid)
    return lo


def _growth(method: str, z: complex) -> float:
    """|R(z)|, infinite where it exceeds a double (an eigenvalue of 1e200 at dt = 1)."""
    try:
        g = abs(amplification(method, z))
    except OverflowError:
        return math.inf
    return g if math.isfinite(g) else math.inf


def _times(growth: float) -> str:
    return f"{growth:.3g}x" if math.isfinite(growth) else "more than 1e308x"


def _power_text(growth: float, n: int) -> str:
    """growth**n as text, also where it exceeds a double."""
    if not math.isfinite(growth):
        return "beyond 1e308x"
    exponent = n * math.log10(growth)
    if exponent < 300:
        return f"{growth ** n:.3g}x"
    return f"10^{exponent:.0f}x"


def _eig_text(lam: complex) -> str:
    if abs(lam.imag) <= 1e-12 * abs(lam):
        return f"{lam.real:.4g}"
    return f"{lam.real:.4g}{'+' if lam.imag >= 0 else '-'}{abs(lam.imag):.4g}i"


def warnings(spec: Spec) -> Tuple[Problem, ...]:
    return euler_warnings(spec)
