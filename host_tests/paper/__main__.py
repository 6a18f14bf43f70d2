"""`make paper`: reproduce the paper's Sec. III results for both examples into
build/paper/ (report.md and PNG figures). Usage: PYTHONPATH=host_tests python -m paper
[--out DIR] [--first 10] [--runs 3] [--counts 3-25]."""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

HOST_TESTS = Path(__file__).resolve().parents[1]
if str(HOST_TESTS) not in sys.path:
    sys.path.insert(0, str(HOST_TESTS))

from tqdm import tqdm  # noqa: E402

from harness import machine, timing_table  # noqa: E402
from harness.paths import BUILD, EXAMPLES  # noqa: E402
from harness.scenario import Controller, cached_run, plant_of  # noqa: E402
from harness.timing import measure_rows  # noqa: E402
from paper import experiments, figures, offset, report, rollouts  # noqa: E402

PLANTS = ("vanderpol", "ecp220")
# NRMSE over rollouts per step, the paper's grid against refinement rounds and the
# several-input sets
ROLLOUT_PLANTS = ("vanderpol", "ecp220", "quadtank")


def _counts(text: str):
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def _fig2_instants(run, spec, n=6):
    """Six instants spread over the first transition (until x1 is within 2 % of the first
    reference step), where the trajectory set is most telling."""
    x1 = run.x[:, 0]
    r1 = run.loop.r[0, 0]
    step = abs(r1 - x1[0]) or 1.0
    k_settle = next((k for k in range(len(x1)) if abs(x1[k] - r1) <= 0.02 * step), len(x1) - 1)
    spacing = max(1, k_settle // n)
    return [i * spacing for i in range(n)]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m paper", description=__doc__)
    ap.add_argument("--out", type=Path, default=BUILD / "paper")
    ap.add_argument("--first", type=int, default=10, help="first open-loop solves per timing row")
    ap.add_argument("--runs", type=int, default=3, help="closed-loop simulations per timing row")
    ap.add_argument("--counts", type=_counts, default=_counts("3-25"), help="N range of Figs. 4/7, e.g. 3-25")
    args = ap.parse_args(argv)
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.monotonic()
    info = machine.description()
    timing_rows = [(EXAMPLES / f"{p}.yaml", c) for p in PLANTS for c in timing_table.table_rows()]
    per_plant = len(experiments.CLOSED_LOOP_KINDS) + 3 + 2 * len(args.counts) + 1 + 4
    results, sweeps = {}, {}
    total = len(PLANTS) * per_plant + len(timing_rows) + offset.TASKS + sum(rollouts.tasks(EXAMPLES / f"{p}.yaml")
                                                             for p in ROLLOUT_PLANTS)
    with tqdm(total=total, desc="paper", unit="task") as bar:
        def tick(what):
            bar.set_postfix_str(what[-60:])
            bar.update()

        for name in PLANTS:
            res = results[name] = experiments.new(name, EXAMPLES / f"{name}.yaml")
            experiments.closed_loops(res, tick)
            experiments.sweep(res, args.counts, tick)
            experiments.grid_check(res)
            tick(f"{name}: IPOPT vs 2001-point grid")
            spec, n0 = res.spec, res.spec.candidates.count
            res.figures["fig1"] = figures.adaptive_mapping(spec, out / f"fig1_{name}_adaptive_mapping.png")
            tick(f"{name}: Fig. 1")
            ref_run = cached_run(res.path, Controller("mptsc-ref"))
            res.figures["fig2"] = figures.trajectory_set(plant_of(res.path), ref_run,
                                                         out / f"fig2_{name}_trajectory_set.png",
                                                         _fig2_instants(ref_run, spec))
            tick(f"{name}: Fig. 2")
            fig_cl, fig_nrmse = report.FIGS[name]
            loops = {"MPC (IPOPT converged)": res.mpc.loop,
                     f"MPTSC linear, {n0} cand.": res.run_of("mptsc-c", n0, "linear").loop,
                     f"MPTSC adaptive, {n0} cand.": res.run_of("mptsc-c", n0, "adaptive").loop}
            num = fig_cl.split()[-1]
            res.figures["closed"] = figures.closed_loop_figure(
                spec, loops, out / f"fig{num}_{name}_closed_loop.png",
                f"{report.TITLE[name]}: MPC vs MPTSC ({n0} candidates)")
            tick(f"{name}: {fig_cl}")
            num = fig_nrmse.split()[-1]
            res.figures["nrmse"] = figures.nrmse_versus_count(
                report.TITLE[name], res.counts, res.sweep, out / f"fig{num}_{name}_nrmse.png",
                limit=(n0, report.NRMSE_LIMIT[name]))
            tick(f"{name}: {fig_nrmse}")
        for name in ROLLOUT_PLANTS:
            sw = sweeps[name] = rollouts.sweep(name, EXAMPLES / f"{name}.yaml", tick)
            rollouts.figure(sw, out / f"rollouts_{name}_nrmse.png", report.TITLE.get(name, name))
        offsets = offset.run(out, tick)
        rows = measure_rows(timing_rows, first=args.first, runs=args.runs, progress=lambda w: tick("timing " + w))
    seconds = time.monotonic() - t0
    text = report.render(out, results, rows, info, args.first, args.runs, seconds, "make paper", sweeps,
                         offset.section(offsets, out))
    (out / "report.md").write_text(text, encoding="utf-8")
    print(f"paper: {out / 'report.md'} and {len(list(out.glob('*.png')))} figures, {seconds / 60:.1f} min")
    return 0


if __name__ == "__main__":
    sys.exit(main())
