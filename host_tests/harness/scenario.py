"""Scenario runner: any controller over an example's `simulation:` scenario.

    from harness.scenario import Controller, run_scenario
    run = run_scenario("examples/vanderpol.yaml", Controller("ipopt"))
    run = run_scenario("examples/vanderpol.yaml", Controller("mptsc-c", count=11, grid="linear"))
    run.x, run.u, run.ns, run.status_counts()

Controllers (`Controller.kind`):

| kind          | what                                                              |
|---------------|-------------------------------------------------------------------|
| `ipopt`       | Ipopt MPC, converged to tol 1e-8 every sample, validated against  |
|               | the grid MPC (harness/validated.py: a step where Ipopt fails or   |
|               | ends worse takes the grid's input, `ScenarioRun.replaced`)        |
| `ipopt-1it`   | Ipopt MPC limited to one iteration per sample                     |
| `sqp-1it`     | CasADi sqpmethod + qpOASES, one iteration per sample              |
| `sqp`         | the same SQP, converged (a check that it is the same problem)     |
| `grid`        | the brute-force grid MPC alone (harness/brute_force.py)           |
| `mptsc-ref`   | the C++/Eigen double MPTSC (a second implementation)              |
| `mptsc-c`     | the generated C (`scalar` float or double), via mptsc_gen.host    |

MPTSC kinds take `count`, `grid` and `candidate_set` (product or star; default: the
plant file's). The plant is the reference's double-precision model, stepped by the plant
file's integrator (explicit Euler unless `integrator: rk4`): zero model mismatch, Sec. III;
a run-time parameter schedule in the scenario is applied to it and to the controller.
Solve times are each controller's own C/C++ measurement of its step (ns).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Dict, Optional

import numpy as np

from mptsc_gen import host

from . import simulate
from .reference import Reference

MPC_KINDS = ("ipopt", "ipopt-1it", "sqp-1it", "sqp", "grid")
MPTSC_KINDS = ("mptsc-ref", "mptsc-c")
KINDS = MPC_KINDS + MPTSC_KINDS

_LABELS = {"ipopt": "MPC, IPOPT converged", "ipopt-1it": "MPC, IPOPT 1 iteration",
           "sqp-1it": "MPC, SQP 1 iteration", "sqp": "MPC, SQP converged", "grid": "MPC, brute-force grid"}


@dataclass(frozen=True)
class Controller:
    kind: str
    count: Optional[int] = None     # MPTSC: number of candidates (per input)
    grid: Optional[str] = None      # MPTSC: "adaptive" or "linear"
    scalar: Optional[str] = None    # mptsc-c: "float" or "double"
    refine: Optional[int] = None    # MPTSC: refinement rounds after the candidates
    candidate_set: Optional[str] = None     # MPTSC: "product" or "star" (several inputs)

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"controller kind {self.kind!r}: one of {KINDS}")
        if self.kind in MPC_KINDS and (self.count or self.grid or self.scalar or self.candidate_set or self.refine):
            raise ValueError(f"{self.kind}: count, grid, candidate_set, refine and scalar are MPTSC settings")
        if self.kind == "mptsc-ref" and self.scalar not in (None, "double"):
            raise ValueError("mptsc-ref is double precision")

    @property
    def overrides(self) -> Dict[str, object]:
        over: Dict[str, object] = {}
        if self.count is not None:
            over["candidates.count"] = self.count
        if self.grid is not None:
            over["candidates.grid"] = self.grid
        if self.refine is not None:
            over["candidates.refine"] = self.refine
        if self.candidate_set is not None:
            over["candidates.set"] = self.candidate_set
        return over

    def label(self, spec=None) -> str:
        if self.kind in _LABELS:
            return _LABELS[self.kind]
        codegen = getattr(spec, "codegen", None)
        impl = "C++ reference" if self.kind == "mptsc-ref" else f"generated C {self.scalar or (codegen.scalar if codegen else '')}"
        cand = getattr(spec, "candidates", None)
        if cand is None and spec is not None:
            # the front end's Plant (a file the generator refuses): its set of per-input grids
            grids = ", ".join(sorted({"adaptive" if i.adaptive else "linear" for i in spec.inputs}))
            counts = [str(i.count) for i in spec.inputs]
            shape = ("x" if spec.candidate_set == "product" else "+").join(counts) if len(counts) > 1 else counts[0]
            refine = f", {spec.refine} refinement rounds" if spec.refine else ""
            kind = f" {spec.candidate_set}" if len(counts) > 1 else ""
            return f"MPTSC {grids}{kind} {shape} ({spec.ncand_total} cand.{refine}, {impl})"
        n = self.count if self.count is not None else (cand.count if cand else "?")
        grid = self.grid or (cand.grid if cand else "")
        rounds = self.refine if self.refine is not None else getattr(cand, "refine", 0)
        refined = f" + {rounds} round{'s' if rounds > 1 else ''}" if rounds else ""
        return f"MPTSC {grid} {n} cand.{refined} ({impl.strip()})"


def build(plant, controller: Controller, validated: bool = True):
    """A fresh controller object (controller interface of harness.simulate.run).
    validated=False gives the converged Ipopt MPC without its grid check (for timing it:
    the check is not part of the controller)."""
    plant = Path(plant)
    k = controller.kind
    if k == "ipopt" and validated:
        from .validated import ValidatedMpc
        return ValidatedMpc(plant)
    if k == "grid":
        from .validated import GridMpc
        return GridMpc(plant)
    if k in ("ipopt", "ipopt-1it"):
        from .ipopt_mpc import IpoptMpc
        return IpoptMpc(plant, mode="converged" if k == "ipopt" else "one_iteration")
    if k in ("sqp", "sqp-1it"):
        from .sqp_mpc import SqpMpc
        return SqpMpc(plant, mode="converged" if k == "sqp" else "one_iteration")
    if k == "mptsc-ref":
        return Reference(plant, overrides=controller.overrides or None)
    return host.load(plant, scalar=controller.scalar, overrides=controller.overrides or None)


_plants: Dict[str, Reference] = {}


def plant_of(plant) -> Reference:
    """The simulation plant of a plant file (one double reference per file, cached)."""
    key = str(Path(plant).resolve())
    if key not in _plants:
        from . import mismatch
        # simulation.plant: the plant differs from the controller's model (harness.mismatch)
        _plants[key] = Reference(mismatch.true_plant_file(plant) if mismatch.has_mismatch(plant) else plant)
    return _plants[key]


@dataclass
class ScenarioRun:
    controller: Controller
    label: str
    loop: simulate.ClosedLoop
    # the validated Ipopt MPC's steps that took the grid MPC's input (None: not validated)
    replaced: Optional[list] = None

    @property
    def replaced_count(self) -> Optional[int]:
        return None if self.replaced is None else len(self.replaced)

    @property
    def t(self) -> np.ndarray:
        return self.loop.t

    @property
    def x(self) -> np.ndarray:
        return self.loop.x

    @property
    def u(self) -> np.ndarray:
        return self.loop.u

    @property
    def status(self) -> np.ndarray:
        return self.loop.status

    @property
    def ns(self) -> Optional[np.ndarray]:
        """Solve time per step [ns], measured by the controller's own C/C++ code."""
        return self.loop.ns

    def status_counts(self) -> dict:
        return self.loop.status_counts()


def run_scenario(plant, controller: Controller, timed: bool = True, instance=None,
                 progress: Optional[Callable[[int, int], None]] = None) -> ScenarioRun:
    """Closed loop of `controller` over the plant file's scenario. `instance` reuses a
    controller object built by `build` (it is reset first)."""
    ctl = instance if instance is not None else build(plant, controller)
    from . import mismatch
    ref = plant_of(plant)
    loop = simulate.run(ctl, ctl.spec, ref.plant_step, timed=timed, progress=progress, plant_params=ref.set_params,
                        measure=mismatch.measurement_of(plant, ctl.spec))
    replaced = list(ctl.replaced) if hasattr(ctl, "replaced") else None
    return ScenarioRun(controller, controller.label(ctl.spec), loop, replaced)


_runs: Dict[tuple, ScenarioRun] = {}


def cached_run(plant, controller: Controller) -> ScenarioRun:
    """run_scenario, memoised in this process: tests and the paper report share the slow
    MPC closed loops. Timed, so the per-step solve times come with it."""
    key = (str(Path(plant).resolve()), controller)
    if key not in _runs:
        _runs[key] = run_scenario(plant, controller, timed=True)
    return _runs[key]
