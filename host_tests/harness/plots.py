"""Figures shared by the demo and the paper report (matplotlib, Agg backend)."""
from __future__ import annotations

from pathlib import Path
from typing import Dict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from mptsc_gen.spec import Spec  # noqa: E402

from .simulate import ClosedLoop  # noqa: E402


def _save(fig, title, path):
    """Title, layout and the PNG of a finished figure (its folder made); the figure closed."""
    fig.suptitle(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def closed_loop_figure(spec: Spec, runs: Dict[str, ClosedLoop], path: Path, title: str) -> Path:
    """x1 with its reference, x2 with its bounds, and u, for each labelled run."""
    fig, axes = plt.subplots(3, 1, figsize=(9, 7.5), sharex=True)
    first = next(iter(runs.values()))
    axes[0].step(first.t[:-1], first.r[:, 0], where="post", color="k", lw=1, ls=":", label="reference")
    styles = ["-", "--", "-.", ":"]
    for k, (label, run) in enumerate(runs.items()):
        ls = styles[k % len(styles)]
        axes[0].plot(run.t, run.x[:, 0], ls, lw=1.3, label=label)
        axes[1].plot(run.t, run.x[:, 1], ls, lw=1.3, label=label)
        axes[2].step(run.t[:-1], run.u, ls, where="post", lw=1.1, label=label)
    s0, s1 = spec.states[0], spec.states[1] if len(spec.states) > 1 else None
    if s1 is not None:
        for b in (s1.min, s1.max):
            if b is not None:
                axes[1].axhline(b, color="r", lw=0.8, ls="--")
    axes[0].set_ylabel(s0.name)
    if s1 is not None:
        axes[1].set_ylabel(s1.name + ("  (bounds dashed)" if s1.constrained else ""))
    axes[2].set_ylabel(spec.input.name)
    axes[2].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    return _save(fig, title, path)


def offset_figure(spec: Spec, runs: Dict[str, ClosedLoop], path: Path, title: str, unit: float,
                  unit_name: str, zoom: float = 25.0) -> Path:
    """Tracking under model mismatch: x1 with its reference, the error x1 - r in `unit`
    (an encoder count) zoomed to +-`zoom`, the input and the estimate d_hat of the runs
    that have one."""
    import numpy as np
    fig, axes = plt.subplots(4, 1, figsize=(9, 9.5), sharex=True)
    first = next(iter(runs.values()))
    axes[0].step(first.t[:-1], first.r[:, 0], where="post", color="k", lw=1, ls=":", label="reference")
    styles = ["-", "--", "-.", ":"]
    for k, (label, run) in enumerate(runs.items()):
        # one colour per run in every panel (the d_hat panel has only some of them)
        ls, c = styles[k % len(styles)], f"C{k}"
        axes[0].plot(run.t, run.x[:, 0], ls, color=c, lw=1.3, label=label)
        err = (run.x[1:, 0] - run.r[:, 0]) / unit
        axes[1].plot(run.t[1:], err, ls, color=c, lw=1.1, label=label)
        axes[2].step(run.t[:-1], run.u, ls, color=c, where="post", lw=1.0, label=label)
        d = run.extra.get("d_hat")
        if d is not None and len(d):
            axes[3].plot(run.t[1:], np.asarray(d)[:, 0], ls, color=c, lw=1.2, label=label)
    axes[1].set_ylim(-zoom, zoom)
    axes[1].axhline(0.0, color="k", lw=0.6)
    axes[0].set_ylabel(spec.states[0].name)
    axes[1].set_ylabel(f"{spec.states[0].name} - r [{unit_name}]")
    axes[2].set_ylabel(spec.input.name)
    axes[3].set_ylabel("d_hat")
    axes[3].set_xlabel("t [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best", fontsize=8)
    axes[3].legend(loc="best", fontsize=8)
    return _save(fig, title, path)
