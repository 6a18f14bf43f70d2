"""The paper's figures for one plant file (PNG, matplotlib Agg)."""
from __future__ import annotations

from pathlib import Path
from typing import Dict, List, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from mptsc_gen.candidates import adaptive_map  # noqa: E402

from harness.plots import closed_loop_figure  # noqa: E402,F401  (Figs. 3/6)


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def adaptive_mapping(spec, path: Path, u_prevs: Sequence[float] = (-0.5, 0.0, 0.6)) -> Path:
    """Fig. 1: the adaptive mapping f(s) (eqs. 6-7) for three previous inputs, with the
    candidates of the plant file's N marked, and the identity-like linear mapping in gray."""
    inp, cand = spec.input, spec.candidates
    s = np.linspace(-1, 1, 401)
    si = np.linspace(-1, 1, cand.count)
    fig, ax = plt.subplots(figsize=(6, 4.6))
    lin = inp.min + (s + 1) / 2 * (inp.max - inp.min)
    ax.plot(s, lin, color="0.6", lw=2, label="linear (eq. 5)")
    for up in u_prevs:
        curve = [adaptive_map(v, up, cand.slope, cand.order, inp.min, inp.max) for v in s]
        pts = [adaptive_map(v, up, cand.slope, cand.order, inp.min, inp.max) for v in si]
        line, = ax.plot(s, curve, lw=1.5, label=f"$u_{{k-1}}$ = {up:g}")
        ax.plot(si, pts, "o", color=line.get_color(), ms=4)
        ax.axhline(up, color=line.get_color(), lw=0.6, ls=":")
    ax.set_xlabel("normalised linear input $s$")
    ax.set_ylabel(f"candidate input {inp.name}")
    ax.set_title(f"{spec.name}: adaptive mapping, m = {cand.order}, α = {cand.slope:g}, "
                 f"{cand.count} candidates (dots)", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


def trajectory_set(ref, run, path: Path, instants: Sequence[int]) -> Path:
    """Fig. 2: the predicted x1 trajectories of every candidate at six sampling instants
    of a closed loop, the chosen one in black, the closed loop that followed dashed."""
    spec = ref.spec
    dt, n_p = spec.sample_time, spec.n_p
    cand = spec.candidates
    # own y scale per panel: over a short horizon (ECP: 0.1 s) the fan is narrow
    fig, axes = plt.subplots(2, 3, figsize=(11, 6))
    cmap = plt.get_cmap("coolwarm")
    for ax, k in zip(axes.ravel(), instants):
        x, r = run.x[k], run.loop.r[k]
        u_prev = run.u[k - 1] if k > 0 else spec.input.initial
        t = (k + np.arange(n_p + 1)) * dt
        for u in ref.candidates(u_prev, cand.slope, cand.count, cand.grid == "adaptive"):
            tr = ref.trajectory(x, r, u)
            c = cmap((u - spec.input.min) / (spec.input.max - spec.input.min))
            ax.plot(t, tr[:, 0], color=c, lw=0.8)
        chosen = ref.trajectory(x, r, run.u[k])
        ax.plot(t, chosen[:, 0], color="k", lw=1.8, label=f"chosen u = {run.u[k]:.3f}")
        end = min(k + n_p, len(run.x) - 1)
        ax.plot(np.arange(k, end + 1) * dt, run.x[k:end + 1, 0], "--", color="tab:green", lw=1.2, label="closed loop")
        ax.set_title(f"k = {k} (t = {k * dt:.2f} s), $u_{{k-1}}$ = {u_prev:.3f}, r = {r[0]:g}", fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    for ax in axes[1]:
        ax.set_xlabel("t [s]")
    for ax in axes[:, 0]:
        ax.set_ylabel(spec.states[0].name)
    fig.suptitle(f"{spec.name}: predicted trajectories of the {cand.count} {cand.grid} candidates "
                 f"(colour = input, blue u_min .. red u_max), t_p = {spec.horizon:g} s", fontsize=10)
    return _save(fig, path)


def nrmse_versus_count(name: str, counts: Sequence[int], nrmse: Dict[str, List[float]], path: Path,
                       limit=None) -> Path:
    """Figs. 4/7: NRMSE of x1 against the converged MPC over the number of candidates."""
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for grid, marker in (("linear", "s"), ("adaptive", "o")):
        if grid in nrmse:
            ax.semilogy(counts, nrmse[grid], marker + "-", ms=4, label=f"MPTSC {grid}")
    if limit is not None:
        n, value = limit
        ax.semilogy([n], [value], "kv", ms=7, label=f"test limit at N = {n}: {value:g} %")
    ax.set_xlabel("number of candidates N")
    ax.set_ylabel("NRMSE of x1 vs MPC [%]")
    ax.set_xticks(list(counts)[::2])
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"{name}: deviation of MPTSC from the MPC (IPOPT converged), eq. 10", fontsize=10)
    return _save(fig, path)
