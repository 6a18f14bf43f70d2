"""The disturbance estimator of a plant file around an MPC baseline (docs/design.md,
Disturbance estimator): the same update as the generated C and the double reference,

    d_hat <- clamp(d_hat + L (x_k - x_pred), lo, hi)     (when a prediction exists)
    u_k    = the MPC's decision with d_hat as its last n_d run-time parameters
    x_pred = F(x_k, u_k, d_hat)

with L, the range and F (the prediction's one-step map, the plant file's integrator) from
the double reference of the same file, so an Ipopt MPC and MPTSC with the estimator
differ only in the optimisation. The MPC must take d the way the reference does, as its
last n_d run-time parameters (harness.ipopt_mpc, harness.sqp_mpc, harness.validated).
"""
from __future__ import annotations

import numpy as np

from .reference import Reference


class WithEstimator:
    """Controller interface of harness.simulate.run around `inner` (reset, step,
    step_timed, u_prev, set_params, spec), with d_hat and nd like the host controller."""

    def __init__(self, inner, plant):
        self.inner = inner
        self.spec = inner.spec
        self.model = Reference(plant)
        dm = self.model.plant.disturbance
        if dm is None:
            raise ValueError(f"{plant}: no disturbance model to estimate")
        self.nd = dm.nd
        self.nx = self.model.nx
        self.gain = np.asarray(dm.gain, float).reshape(self.nd, self.nx)
        self.lo, self.hi = np.asarray(dm.low, float), np.asarray(dm.high, float)
        if getattr(inner, "npar", self.model.npar) != self.model.npar:
            raise ValueError(f"{plant}: the MPC has {inner.npar} run-time parameters, the reference "
                             f"{self.model.npar}: it does not take d as the reference does")
        self.reset()

    def reset(self) -> None:
        self.inner.reset()
        self.model.reset()
        self._d = np.zeros(self.nd)
        self._pred = None
        self._apply()

    def _apply(self) -> None:
        p = np.array(self.inner.params, float)
        p[len(p) - self.nd:] = self._d
        if self.inner.set_params(p) != 0:
            raise ValueError(f"the MPC refused d_hat {list(self._d)}")

    @property
    def d_hat(self) -> list:
        return list(self._d)

    @property
    def u_prev(self):
        return self.inner.u_prev

    @u_prev.setter
    def u_prev(self, value) -> None:
        self.inner.u_prev = value

    @property
    def params(self):
        return self.inner.params

    def set_params(self, p) -> int:
        # a schedule sets the plant's own parameters; the estimates stay the estimator's
        p = np.array(p, float)
        p[len(p) - self.nd:] = self._d
        return self.inner.set_params(p)

    def _before(self, x) -> bool:
        x = np.asarray(x, float)
        if not np.all(np.isfinite(x)):
            self._pred = None          # as the C: d_hat stays, no prediction to compare with
            return False
        if self._pred is not None:
            self._d = np.clip(self._d + self.gain @ (x - self._pred), self.lo, self.hi)
            self._apply()
        return True

    def _after(self, x, r, u) -> None:
        if not np.all(np.isfinite(np.atleast_1d(u))):
            self._pred = None
            return
        self.model.d_hat = self._d
        self._pred = self.model.trajectory(x, r, u)[1]

    def step(self, x, r):
        ok = self._before(x)
        u, st = self.inner.step(x, r)
        if ok:
            self._after(x, r, u)
        return u, st

    def step_timed(self, x, r):
        ok = self._before(x)
        u, st, ns = self.inner.step_timed(x, r)
        if ok:
            self._after(x, r, u)
        return u, st, ns
