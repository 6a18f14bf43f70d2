"""`make demo`: generate the Van der Pol controller, build it, run the closed loop of the
generated float C against the double reference, print a summary and write a plot."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from harness import simulate  # noqa: E402
from harness.paths import BUILD, EXAMPLES, ROOT  # noqa: E402
from harness.plots import closed_loop_figure  # noqa: E402
from harness.reference import Reference  # noqa: E402
from mptsc_gen import host  # noqa: E402


def main() -> int:
    plant = EXAMPLES / "vanderpol.yaml"
    out = BUILD / "demo"
    print(f"1. mptsc-gen {plant.relative_to(ROOT)} -o {(out / 'vanderpol').relative_to(ROOT)}")
    subprocess.run([sys.executable, "-m", "mptsc_gen", str(plant), "-o", str(out / "vanderpol")], check=True)

    print("2. building the generated float C (host) and the C++/Eigen double reference")
    ctl = host.load(plant, scalar="float")
    ref = Reference(plant)
    spec = ctl.spec

    print(f"3. closed loop over the scenario: {spec.simulation.duration:g} s, "
          f"{simulate.steps_of(spec)} steps")
    gen = simulate.run(ctl, spec, ref.plant_step, timed=True)
    dbl = simulate.run(ref, spec, ref.plant_step)
    # timing: repeat the recorded closed loop a few times, keep the median per step
    reps = [gen.ns]
    for _ in range(4):
        reps.append(simulate.run(ctl, spec, ref.plant_step, timed=True).ns)
    ns = np.median(np.vstack(reps), axis=0)

    e = simulate.nrmse(dbl.x[:, 0], gen.x[:, 0])
    viol = simulate.max_violation(spec, gen.x)
    png = closed_loop_figure(spec, {"generated C (float)": gen, "C++ reference (double)": dbl},
                             out / "vanderpol_closed_loop.png",
                             f"Van der Pol, adaptive MPTSC, {spec.candidates.count} candidates")
    counts = gen.status_counts()
    print()
    print("Summary (Van der Pol, %d %s candidates, horizon %d samples, float)" %
          (spec.candidates.count, spec.candidates.grid, spec.n_p))
    print(f"  NRMSE of x1, float C vs double reference : {e:.6f} %   (paper eq. 10)")
    print(f"  max constraint violation |x2| <= 0.3     : {viol:.3g}")
    print(f"  steps OK / infeasible / bad input        : {counts.get(0, 0)} / {counts.get(1, 0)} / {counts.get(2, 0)}")
    print(f"  time per step (generated float C)        : median {np.median(ns) / 1000:.2f} us, "
          f"p99 {np.percentile(ns, 99) / 1000:.2f} us  (this machine, -O2, noisy)")
    print(f"  plot                                     : {png.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
