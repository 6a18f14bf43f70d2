"""Beyond the paper: offset-free tracking of the ECP 220 under model mismatch
(host_tests/plants/ecp220_mismatch.yaml: +20 % inertia, Coulomb friction, a 16384-count
encoder and a one-sample-late finite-difference velocity), MPTSC and the converged Ipopt
MPC, each with and without the same disturbance estimator (harness.estimated)."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Dict, List

import numpy as np

from harness import mismatch, plots
from harness.estimated import WithEstimator
from harness.ipopt_mpc import IpoptMpc
from harness.paths import HOST_TESTS
from harness.scenario import Controller
from harness.simulate import ClosedLoop
from mptsc_gen import host

PLANT = HOST_TESTS / "plants" / "ecp220_mismatch.yaml"
COUNT = 2 * math.pi / 16384          # the simulated encoder's resolution [rad]
RUNS = ("MPTSC", "MPTSC + estimator", "MPC (IPOPT)", "MPC (IPOPT) + estimator")
TASKS = len(RUNS) + 1


@dataclass
class OffsetResults:
    plant: Path
    loops: Dict[str, ClosedLoop] = field(default_factory=dict)
    settled: Dict[str, np.ndarray] = field(default_factory=dict)   # counts, per reference step
    figure: Path = None


def run(out: Path, tick: Callable[[str], None], plant: Path = PLANT) -> OffsetResults:
    spec = host.resolve_spec(plant)
    plain = mismatch.without_disturbance(plant)
    res = OffsetResults(plant)
    builders = {
        "MPTSC": lambda: (mismatch.closed_loop(plain, Controller("mptsc-c"), plant)),
        "MPTSC + estimator": lambda: mismatch.closed_loop(plant, Controller("mptsc-c")),
        # converged to 1e-8 every sample, without the grid check of the paper's MPC
        # reference: the comparison here is the offset, not the optimum
        "MPC (IPOPT)": lambda: mismatch.closed_loop(plain, IpoptMpc(plain), plant),
        "MPC (IPOPT) + estimator": lambda: mismatch.closed_loop(plant, WithEstimator(IpoptMpc(plant), plant)),
    }
    for label in RUNS:
        loop = res.loops[label] = builders[label]()
        res.settled[label] = mismatch.settled_errors(loop, spec) / COUNT
        tick(f"offset: {label}")
    res.figure = plots.offset_figure(spec, res.loops, out / "offset_ecp220_mismatch.png",
                                     "ECP 220 under model mismatch: with and without the disturbance estimator",
                                     COUNT, "counts")
    tick("offset: figure")
    return res


def section(res: OffsetResults, out: Path) -> List[str]:
    import os
    spec = host.resolve_spec(res.plant)
    steps = [r[0] for _, r in spec.simulation.reference]
    md = ["## Beyond the paper: offset-free tracking under model mismatch", "",
          "The ECP 220 model against a plant it does not describe (`host_tests/plants/ecp220_mismatch.yaml`): "
          "20 % more inertia, 0.02 N m of Coulomb friction beside the model's tanh friction, a 16384 "
          "counts/rev encoder and the velocity by finite differences of the encoder, one sample late. "
          "Without a disturbance model both MPCs, MPTSC and Ipopt alike, creep towards the reference and are "
          "still several counts off when it changes; with the input-disturbance estimator of the plant file (`disturbance: {enter: input, gain: auto, pole: "
          "0.8}`; docs/design.md, Disturbance estimator) both settle within about an encoder count. The "
          "Ipopt MPC takes d_hat as its last run-time parameters and runs the same update "
          "(`harness/estimated.py`: the same gain, range and one-step prediction as the generated C); "
          "it is converged to 1e-8 every sample, without the grid check of the MPC reference above.", "",
          f"![offset]({os.path.relpath(res.figure, out)})", "",
          "| controller | " + " | ".join(f"settled x1 - r after the step to {s:g} rad [counts]" for s in steps)
          + " | statuses |", "|---|" + "---:|" * len(steps) + "---|"]
    for label, loop in res.loops.items():
        counts = ", ".join(f"{k}: {v}" for k, v in sorted(loop.status_counts().items()))
        md.append(f"| {label} | " + " | ".join(f"{e:.2f}" for e in res.settled[label]) + f" | {counts} |")
    md += ["", "Settled: the largest |x1 - r| over the last 0.5 s before each reference change and the end.", ""]
    return md
