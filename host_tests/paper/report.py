"""build/paper/report.md from the experiments, the timing rows and the figures."""
from __future__ import annotations

import os
import subprocess
from pathlib import Path
from typing import Dict, List, Sequence

import numpy as np

from harness import brute_force, simulate, timing_table
from harness.ipopt_mpc import DEFAULT_PENALTY, PENALTIES
from harness.paths import ROOT
from harness.timing import _us
from harness.validated import replaced_note

from .experiments import PlantResults

TITLE = {"vanderpol": "Van der Pol oscillator", "ecp220": "ECP 220 industrial plant emulator",
         "quadtank": "Quadruple tank (Johansson 2000, two pumps)"}
FIGS = {"vanderpol": ("Fig. 3", "Fig. 4"), "ecp220": ("Fig. 6", "Fig. 7")}
# the limits the paper's findings are checked against (host_tests/test_paper_results.py;
# docs/design.md, NRMSE)
NRMSE_LIMIT = {"vanderpol": 0.5, "ecp220": 0.2}
LINEAR_FACTOR = 5.0
# the validated MPC against the grid MPC alone (host_tests/test_nonsmooth_mpc.py)
GRID_AGREEMENT = 0.02


def _git() -> str:
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                             text=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                               capture_output=True, text=True).stdout.strip()
        return rev + (" (with uncommitted changes)" if dirty else "")
    except OSError:
        return "?"


def _rel(path: Path, out: Path) -> str:
    return os.path.relpath(path, out)


def _criteria(results: Dict[str, PlantResults]) -> List[str]:
    lines = ["| criterion | measured | verdict |", "|---|---:|---|"]

    def add(what, value, ok):
        lines.append(f"| {what} | {value} | {'holds' if ok else '**does not hold**'} |")

    for name, res in results.items():
        spec = res.spec
        x2 = spec.states[1]
        v = simulate.max_violation(spec, res.mpc.x)
        add(f"{name}: IPOPT converged closed loop keeps |{x2.name}| ≤ {x2.max:g} within 1e-6", f"{v:.2g}", v <= 1e-6)
        n0 = spec.candidates.count
        e = res.nrmse(res.run_of("mptsc-c", n0, "adaptive"))
        add(f"{name}: adaptive MPTSC {n0} cand. vs IPOPT, NRMSE x1 ≤ {NRMSE_LIMIT[name]} %",
            f"{e:.4f} % ({replaced_note(res.mpc)})", e <= NRMSE_LIMIT[name])
        if res.grid is not None:
            g = res.mpc_vs_grid()
            add(f"{name}: IPOPT converged (validated) vs the brute-force grid MPC, NRMSE x1 ≤ {GRID_AGREEMENT} %",
                f"{g:.5f} % ({replaced_note(res.mpc)})", g <= GRID_AGREEMENT)
        g = res.grid_check
        if g:
            worst = max(g["worst relative J excess"], g["worst relative V excess"])
            add(f"{name}: IPOPT converged never worse than a {g['points']}-point grid by > 1e-6 relative "
                f"({g['rows']} random states, {g['feasible rows']} with a feasible grid input)", f"{worst:.2g}",
                worst <= 1e-6)
    if "vanderpol" in results:
        res = results["vanderpol"]
        lin = res.nrmse(res.run_of("mptsc-c", 11, "linear"))
        ada = res.nrmse(res.run_of("mptsc-c", 11, "adaptive"))
        add("vanderpol: linear 11 cand. at least 5x worse than adaptive 11 (Fig. 4)",
            f"{lin / ada:.1f}x ({replaced_note(res.mpc)})", lin >= LINEAR_FACTOR * ada)
    return lines


def _sweep_table(results: Dict[str, PlantResults]) -> List[str]:
    names = list(results)
    notes = {n: replaced_note(results[n].mpc) for n in names}
    head = "| N | " + " | ".join(f"{n} linear ({notes[n]}) | {n} adaptive ({notes[n]})" for n in names) + " |"
    lines = [head, "|---:|" + "---:|" * (2 * len(names))]
    counts = results[names[0]].counts
    for i, n in enumerate(counts):
        cells = []
        for name in names:
            s = results[name].sweep
            cells += [f"{s['linear'][i]:.3g}", f"{s['adaptive'][i]:.3g}"]
        lines.append(f"| {n} | " + " | ".join(cells) + " |")
    return lines


def _rollouts_section(out: Path, sweeps) -> List[str]:
    from . import rollouts
    md = ["## Beyond the paper: equal rollouts, better tracking", "",
          "A rollout is one candidate's horizon, simulated and scored: the cost of a step is close to "
          "rollouts x (one horizon). At equal rollouts per step, a coarser grid followed by refinement "
          "rounds (`candidates.refine: R`, the midpoints between the best so far and its evaluated "
          "neighbours, 2 per input per round) tracks the MPC more closely than the paper's grid; with two "
          "inputs, the star set (each input's grid with the other held at its previous value) costs 2c - 1 "
          "rollouts where the product costs c^2. Generated float C over each plant file's scenario, "
          "against the converged Ipopt MPC.", ""]
    for name, sw in sweeps.items():
        s = sw.shipped
        md += [f"### {TITLE.get(name, name)}", "",
               f"![NRMSE over rollouts]({_rel(sw.figure, out)})", "",
               f"The plant file ships {s.count}" + (f" + {s.refine} rounds" if s.refine else "")
               + f" ({s.rollouts} rollouts): NRMSE " + ", ".join(f"{st} {v:.4f} %" for st, v in zip(sw.tracked,
                                                                                                s.nrmse))
               + f" ({sw.mpc_note}). Every NRMSE below is against that MPC reference.", ""]
        md += rollouts.table(sw) + [""]
    return md


def render(out: Path, results: Dict[str, PlantResults], rows: Sequence, machine: Dict[str, str],
           first: int, runs: int, seconds: float, command: str, sweeps=None, offset_lines=None) -> str:
    md = ["# MPTSC against MPC: the paper's results reproduced", "",
          f"Generated by `{command}` at commit {_git()} in {seconds / 60:.1f} min. Paper: Makarow et al., "
          "*Model Predictive Trajectory Set Control with Adaptive Input Domain Discretization*, Sec. III.", "",
          "## Machine", ""]
    md += [f"- {k}: {v}" for k, v in machine.items()]
    md += ["- this machine is shared (2 cores, other engineers compiling and testing): timings are noisy; "
           "medians and the ratios measured in the same run are the numbers to compare", "",
           "## Set-up", "",
           "- Plant = the same explicit-Euler model with the same dt as the prediction (zero model mismatch, "
           "as the paper's Sec. III), in double; scenarios = the `simulation:` blocks of "
           "`examples/vanderpol.yaml` and `examples/ecp220.yaml`.",
           "- **MPC, IPOPT** (`host_tests/reference/ipopt_mpc.hpp`): control horizon 1, u constant over the "
           "horizon, single shooting over the references' own model (`harness/independent.py`); exact "
           "gradient and constraint Jacobian from forward sensitivities; Hessian d²L/du² by central differences of that exact "
           "gradient (not exact; Ipopt's L-BFGS is the alternative, same optima, ~4x slower here); state box "
           f"as hard constraints with an l1 exact-penalty slack per horizon step, weight {DEFAULT_PENALTY:g} "
           f"({', '.join(f'{k} {v:g}' for k, v in PENALTIES.items())}: its multipliers are larger); "
           "warm start from the previous solution (primal and multipliers). *Converged*: tol 1e-8. "
           "*1 iteration*: max_iter 1. Debian's Ipopt uses MUMPS (the paper: MA57).",
           "- **The MPC reference is validated**: every step of IPOPT converged is also solved by a brute-force "
           f"grid MPC (control horizon 1, the same J + rho V_hard; {brute_force.MPC_POINTS[1]:,} points for one "
           f"input, then a pattern search from the 3 best local minima to 1e-7 of the box, some "
           f"{brute_force.rollouts_per_step(1):,} rollouts per step); a step where IPOPT fails or ends worse than "
           "the grid's best by more than 1e-6 relative takes the grid's input, and their count is given beside "
           "every NRMSE. Non-smooth cost terms "
           "(|e|, max, min) enter IPOPT's NLP as epigraph slacks (docs/design.md, MPC baselines).",
           "- **MPC, SQP**: CasADi `sqpmethod` + qpOASES, exact Hessian (regularised), l1-merit line search, "
           "the same problem and slacks, warm started, one iteration per sample.",
           "- **MPTSC**: the generated C (float, host gcc -O2) unless said otherwise; adaptive grid m = 3, α = 0.",
           "- NRMSE: eq. 10 on x1, against the IPOPT converged closed loop.", ""]
    md += ["## The paper's findings, checked", ""] + _criteria(results) + [""]
    for name, res in results.items():
        spec = res.spec
        n0 = spec.candidates.count
        fig_cl, fig_nrmse = FIGS.get(name, ("closed loop", "NRMSE"))
        md += [f"## {TITLE.get(name, name)}", "",
               f"Scenario: x0 = {list(spec.simulation.x0)}, references "
               + ", ".join(f"{r[0]:g} from t = {t:g} s" for t, r in spec.simulation.reference)
               + f", {spec.simulation.duration:g} s; t_p = {spec.horizon:g} s (n_p = {spec.n_p}), "
               f"box {spec.states[1].min:g} ≤ {spec.states[1].name} ≤ {spec.states[1].max:g}.", "",
               f"Fig. 1: adaptive mapping. ![Fig. 1]({_rel(res.figures['fig1'], out)})", "",
               f"Fig. 2: trajectory set over six samples (adaptive, {n0} candidates, C++ double reference). "
               f"![Fig. 2]({_rel(res.figures['fig2'], out)})", "",
               f"{fig_cl}: closed loop, MPC vs MPTSC linear vs adaptive, {n0} candidates. "
               f"![{fig_cl}]({_rel(res.figures['closed'], out)})", "",
               f"{fig_nrmse}: NRMSE of x1 vs MPC over N. ![{fig_nrmse}]({_rel(res.figures['nrmse'], out)})", "",
               f"Closed loops at the plant file's N against IPOPT converged, validated step by step against "
               f"the brute-force grid MPC ({replaced_note(res.mpc)}):", "",
               f"| controller | NRMSE x1 vs MPC ({replaced_note(res.mpc)}) | max state violation | statuses | "
               "median solve time |",
               "|---|---:|---:|---|---:|"]
        for label, run in res.runs.items():
            counts = ", ".join(f"{timing_table._STATUS.get(k, k)} {v}" for k, v in sorted(run.status_counts().items()))
            e = "—" if run is res.mpc else f"{res.nrmse(run):.4f} %"
            if run is res.mpc and res.grid is not None:
                e = f"— ({res.mpc_vs_grid():.5f} % from the grid MPC)"
            md.append(f"| {label} | {e} | {simulate.max_violation(spec, run.x):.2g} | {counts} | "
                      f"{_us(float(np.median(run.ns)) / 1e3)} µs |")
        md.append("")
    md += ["## NRMSE of x1 vs MPC [%] over the number of candidates (Figs. 4/7)", "",
           "Generated float C, both grids, over each plant's whole scenario.", ""] + _sweep_table(results) + [""]
    if sweeps:
        md += _rollouts_section(out, sweeps)
    if offset_lines:
        md += list(offset_lines)
    md += ["## Tables I/II: computation time", "",
           f"Each row in its own process. First open loop: the first step (k = 0) of a freshly built "
           f"controller, {first} times (the paper: ten initial problems). Closed loop: every step of {runs} "
           f"scenario simulations (the paper: three). Times are each controller's own C/C++ clock around its "
           f"step (CasADi's `t_wall_total` for SQP). The paper's IPOPT row is 1 iteration per sample "
           f"(\"Both IPOPT and SQP are limited to a single optimization iteration\"); our converged row has no "
           f"paper counterpart.", ""]
    for name in results:
        md.append(timing_table.markdown(name, [r for r in rows if Path(r.plant).stem == name]))
    md += ["## Differences from the paper", "",
           "- CPU and linear solver: a shared 2-core KVM guest instead of an i7-6700, MUMPS instead of HSL MA57; "
           "Ipopt's per-iteration overhead with MUMPS on these ~150-variable KKT systems dominates its times.",
           "- MPTSC is timed as the generated float C; the paper's was C++.",
           "- The 1-iteration solvers are timing rows: their closed loops are listed above for honesty, the "
           "IPOPT 1-iteration loop in particular is far from the converged one (an interior-point step from "
           "a warm start is not a real-time iteration).", ""]
    return "\n".join(md)
