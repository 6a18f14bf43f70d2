"""Closed-loop simulation of an example's `simulation:` scenario and the paper's metrics.

The plant is the same model, integrator and dt as the prediction (zero model mismatch, as
in the paper's Sec. III), stepped in double precision by the reference.

`spec` is anything with the scenario's fields: the generator's Spec, or the references'
own Plant (harness.independent) for files the generator does not read yet. Inputs: with
one input u is a float and U has shape (n,), with m inputs U has shape (n, m). A
run-time parameter schedule (`simulation.parameters`, read by the front end) is applied
with set_params to the controller and, through `plant_params`, to the plant at the
start of every sample whose time has reached an entry's t_start (the values: defaults
before the first entry).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Optional

import numpy as np


@dataclass
class ClosedLoop:
    t: np.ndarray          # (n + 1,) sample times
    x: np.ndarray          # (n + 1, nx) states, x[0] = x0
    r: np.ndarray          # (n, nx) reference at each step
    u: np.ndarray          # (n,) applied inputs, (n, m) with m inputs
    status: np.ndarray     # (n,) step status
    ns: Optional[np.ndarray] = None   # (n,) solve time per step [ns], when timed
    extra: dict = field(default_factory=dict)
    params: Optional[np.ndarray] = None   # (n, npar) run-time parameters of each step, with a schedule

    def status_counts(self) -> dict:
        vals, counts = np.unique(self.status, return_counts=True)
        return {int(v): int(c) for v, c in zip(vals, counts)}


def steps_of(spec) -> int:
    return int(round(spec.simulation.duration / spec.sample_time))


def reference_table(spec) -> np.ndarray:
    n = steps_of(spec)
    return np.array([spec.simulation.reference_at(k * spec.sample_time) for k in range(n)], dtype=float)


def parameter_table(spec) -> Optional[np.ndarray]:
    """(n, npar) run-time parameters of each sample, or None without a schedule."""
    sim = spec.simulation
    if not getattr(sim, "parameters", ()):
        return None
    return np.array([sim.parameters_at(k * spec.sample_time) for k in range(steps_of(spec))], dtype=float)


def run(controller, spec, plant_step: Callable, timed: bool = False,
        progress: Optional[Callable[[int, int], None]] = None,
        plant_params: Optional[Callable] = None, measure: Optional[Callable] = None) -> ClosedLoop:
    """controller: .reset(), .step(x, r) -> (u, status) [and .step_timed(x, r) -> (u, status, ns)]
    [and .set_params(p) with a parameter schedule]; plant_step(x, u) -> next x;
    plant_params(p) sets the plant's run-time parameters (needed with a schedule)."""
    sim = spec.simulation
    n = steps_of(spec)
    nx = len(spec.states)
    m = len(spec.inputs)
    R = reference_table(spec)
    P = parameter_table(spec)
    if P is not None and plant_params is None:
        raise ValueError("the scenario has a run-time parameter schedule: pass plant_params (the plant's set_params)")
    X = np.zeros((n + 1, nx))
    U = np.zeros(n) if m == 1 else np.zeros((n, m))
    S = np.zeros(n, dtype=np.int32)
    NS = np.zeros(n) if timed else None
    X[0] = sim.x0
    controller.reset()
    if sim.u0 is not None:
        controller.u_prev = sim.u0
    x = list(sim.x0)
    applied = None
    # the controller sees measure(x) (harness.mismatch: quantisers, finite differences);
    # X records the plant's own state
    if measure is not None:
        measure.reset(sim.x0)
    seen = np.zeros((n, nx)) if measure is not None else None
    d_hat = [] if hasattr(controller, "d_hat") and getattr(controller, "nd", 0) else None
    for k in range(n):
        if P is not None and (applied is None or not np.array_equal(P[k], applied)):
            for who, set_params in (("controller", controller.set_params), ("plant", plant_params)):
                if set_params(P[k]) != 0:
                    raise ValueError(f"the {who} refused the run-time parameters {list(P[k])} at t = "
                                     f"{k * spec.sample_time}")
            applied = P[k]
        xm = x if measure is None else measure(x)
        if seen is not None:
            seen[k] = xm
        if timed:
            u, s, ns = controller.step_timed(xm, R[k])
            NS[k] = ns
        else:
            u, s = controller.step(xm, R[k])
        if d_hat is not None:
            d_hat.append(list(controller.d_hat))
        U[k], S[k] = u, s
        x = plant_step(x, u)
        X[k + 1] = x
        if progress and (k % 200 == 0 or k == n - 1):
            progress(k + 1, n)
    t = np.arange(n + 1) * spec.sample_time
    extra = {}
    if seen is not None:
        extra["measured"] = seen
    if d_hat is not None:
        extra["d_hat"] = np.array(d_hat)
    return ClosedLoop(t, X, R, U, S, NS, extra=extra, params=P)


def nrmse(y_ref: np.ndarray, y: np.ndarray) -> float:
    """Paper eq. 10, in percent: ||y_ref - y||_2 / ((max y_ref - min y_ref) sqrt(n))."""
    y_ref = np.asarray(y_ref, float)
    y = np.asarray(y, float)
    span = float(np.max(y_ref) - np.min(y_ref))
    return 100.0 * float(np.linalg.norm(y_ref - y)) / (span * np.sqrt(len(y_ref)))


def max_violation(spec, X: np.ndarray) -> float:
    """Largest excursion of any constrained state beyond its bounds (0 if none), x_0 excluded."""
    worst = 0.0
    for st in spec.states:
        col = X[1:, st.index]
        if st.max is not None:
            worst = max(worst, float(np.max(col - st.max)))
        if st.min is not None:
            worst = max(worst, float(np.max(st.min - col)))
    return max(worst, 0.0)
