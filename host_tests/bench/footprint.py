"""BENCHMARKS.md section `footprint`: the generated controllers on every firmware target.

    make bench BENCH=footprint
    PYTHONPATH=host_tests .venv/bin/python -m bench footprint

One table for every example x scalar x target. The targets are the firmware profiles that
QEMU runs (targets/<folder>/target.toml: Cortex-M4F, M3, M0+, RV32IMAC, RV32IMAFC); each
row is the controller generated for that profile (codegen.target), fed the example's
`simulation:` scenario as recorded on the host (harness/replay.py), and reports

- instructions per step, median and max over the replay (QEMU -icount; SysTick on Arm,
  minstret on RISC-V; `<name>_step` itself, entry to return),
- the time of the longest step at the profile's clock (`clock_hz`, the `clock_part` it is
  typical of), at one instruction per cycle, and that time as a share of the sample time,
- flash: the controller object (text + data; its const tables are in text) and what it
  adds to a linked image (the libm/libgcc routines it pulls in included),
- RAM: sizeof(<name>_ctl_t) (the generated code has no .data/.bss of its own) and what
  the linked image adds (library data such as newlib's reent struct behind tanhf),
- stack of the step: worst call chain from -fstack-usage/-fcallgraph-info, and the deepest
  painted stack over the replay (callees included).

A configuration the generator refuses (fixed point for a plant whose values need more
than 32 bits) is a row that says so, with the generator's reason. After the table: the
NUCLEO-F446RE images and every budget of harness/budgets.py against the measurement the
tests assert it on. QEMU runs are cached under build/cortexm/runs (cortexm.RUN_CACHE) by
image and command, so a rerun only runs what changed.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Sequence, Tuple

HERE = Path(__file__).resolve().parent
if str(HERE.parent) not in sys.path:
    sys.path.insert(0, str(HERE.parent))

import numpy as np  # noqa: E402

from harness import budgets, replay  # noqa: E402
from harness import cortexm as cm  # noqa: E402

NAME = "footprint"
TITLE = "Firmware footprint: instructions, time, flash, RAM and stack per control step on every target"
# Every example of examples/ (a test keeps this equal to the folder), the paper's first.
EXAMPLES = ("vanderpol", "ecp220", "heater", "quadtank", "tclab2", "cartpole", "maglev")
# The QEMU targets, in the order of the table; each runs the scalars harness/replay.py
# lists for it.
TARGETS = ("cortex-m4f", "cortex-m3", "cortex-m0plus", "rv32imac", "rv32imafc")
SHORT = {"cortex-m4f": "M4F", "cortex-m3": "M3", "cortex-m0plus": "M0+", "rv32imac": "RV32IMAC",
         "rv32imafc": "RV32IMAFC"}
# The scalar a firmware would use on each core: fixed point without an FPU, float with one
# (the README's summary).
NATIVE = {"cortex-m4f": "float", "cortex-m3": "fixed", "cortex-m0plus": "fixed", "rv32imac": "fixed",
          "rv32imafc": "float"}
FAST_MATH = budgets.FAST_MATH
# codegen.fast_math replaces libm's tanh: the rows of the example that has one, on the
# cores with a single-precision FPU (where it is budgeted)
FAST_MATH_ROWS = (("ecp220", "float", "cortex-m4f"), ("ecp220", "float", "rv32imafc"), ("ecp220", "fixed", "cortex-m3"))
FIXED_AIM = 2.0   # fixed on M3 vs float on M4F, each with fast_math where it has one, docs/design.md


def scalars(target: str) -> Tuple[str, ...]:
    return {**replay.TARGET_SCALARS, **replay.PROFILE_TARGET_SCALARS}[target]


@dataclass
class Row:
    example: str
    scalar: str
    target: str
    overrides: tuple = ()
    refused: str = ""              # the generator's reason, for a configuration it refuses
    rows: int = 0                  # replay rows
    median: float = 0.0
    max: float = 0.0
    resolution: float = 0.0
    object_flash: int = 0
    linked_flash: int = 0
    ctl_bytes: int = 0
    linked_ram: int = 0
    stack_static: int = 0
    stack_unknown: tuple = ()
    stack_measured: int = 0
    clock_hz: int = 0
    sample_time: float = 0.0

    @property
    def label(self) -> str:
        return self.scalar + (" + fast_math" if self.overrides else "")

    @property
    def seconds_max(self) -> float:
        """The longest step at the profile's clock, one instruction per cycle."""
        return self.max / self.clock_hz

    @property
    def load(self) -> float:
        """seconds_max as a share of the sample time."""
        return self.seconds_max / self.sample_time


def configurations() -> List[tuple]:
    """(example, scalar, target, overrides) of every row, in table order."""
    out = []
    for ex in EXAMPLES:
        for tg in TARGETS:
            for sc in scalars(tg):
                out.append((ex, sc, tg, ()))
                if (ex, sc, tg) in FAST_MATH_ROWS:
                    out.append((ex, sc, tg, FAST_MATH))
    return out


def generator_refuses(example: str, scalar: str, overrides: dict) -> str:
    """The generator's reason if it refuses the configuration, else ''."""
    from mptsc_gen import generate
    from mptsc_gen.errors import MptscError
    from mptsc_gen.spec import load_spec
    path = replay.example_path(example)
    try:
        generate(load_spec(path, {**overrides, "codegen.scalar": scalar}))
    except MptscError as exc:
        # the file as the repository names it, not where this checkout is
        shown = path.relative_to(replay.EXAMPLES.parent) if path.is_relative_to(replay.EXAMPLES.parent) else path
        return " ".join(str(exc).replace(str(path), str(shown)).split())
    return ""


def measure(example: str, scalar: str, target: str, overrides: Sequence = ()) -> Row:
    from mptsc_gen.targets import target as profile
    over = {"codegen.target": target, **dict(overrides)}
    clock = profile(target).clock_hz
    why = generator_refuses(example, scalar, over)
    if why:
        return Row(example, scalar, target, tuple(overrides), refused=why, clock_hz=clock)
    res = replay.replay_result(example, scalar, target, over)
    fp = replay.footprint(res)
    ins = res.instructions
    return Row(example, scalar, target, tuple(overrides), rows=len(res.rec.steps),
               median=float(np.median(ins)), max=float(ins.max()), resolution=res.resolution,
               object_flash=fp.object_size.text + fp.object_size.data, linked_flash=fp.linked_flash,
               ctl_bytes=fp.ctl_bytes, linked_ram=fp.linked_ram, stack_static=fp.stack_static,
               stack_unknown=fp.stack_unknown, stack_measured=fp.stack_measured, clock_hz=clock,
               sample_time=res.rec.spec.sample_time)


def measure_all(progress=None) -> List[Row]:
    """Every row; progress(what) before each, progress(None) after it."""
    rows = []
    for c in configurations():
        if progress:
            progress(f"{c[0]} {c[1]}{' + fast_math' if c[3] else ''} {SHORT[c[2]]}")
        rows.append(measure(*c))
        if progress:
            progress(None)
    return rows


# --------------------------------------------------------------------------- formatting

def _tool_version(cmd) -> str:
    try:
        return subprocess.run(cmd, capture_output=True, text=True, check=True).stdout.splitlines()[0]
    except (OSError, subprocess.CalledProcessError, IndexError):
        return "?"


def _unknown(names) -> str:
    """Callees without stack data, libgcc's (soft float: __aeabi_*, __adddf3, ...) summarised."""
    soft = [n for n in names if n.startswith("__")]
    rest = [n for n in names if n not in soft]
    return ", ".join(rest + (["libgcc soft float"] if soft else []))


def _us(seconds: float) -> str:
    us = seconds * 1e6
    return f"{us:,.2f}" if us < 10 else f"{us:,.1f}" if us < 1000 else f"{us:,.0f}"


def _time(seconds: float) -> str:
    return f"{_us(seconds)} µs" if seconds < 1e-3 else f"{seconds * 1e3:,.1f} ms"


def _pct(share: float) -> str:
    p = 100 * share
    return f"{p:.3f}" if p < 0.1 else f"{p:.2f}" if p < 10 else f"{p:,.0f}"


def _line(r: Row) -> str:
    head = f"| {r.example} | {r.label} | {SHORT[r.target]} |"
    if r.refused:
        return head + " refused (below) |" + " – |" * 6
    static = f"{r.stack_static}" + (f" + {_unknown(r.stack_unknown)}" if r.stack_unknown else "")
    return (head + f" {r.median:,.0f} | {r.max:,.0f} | {_us(r.seconds_max)} | {_pct(r.load)} | "
            f"{r.object_flash:,} / {r.linked_flash:,} | {r.ctl_bytes} / {r.linked_ram} | "
            f"{static} / {r.stack_measured} |")


def targets_table(rows: Sequence[Row]) -> List[str]:
    from mptsc_gen.targets import target as profile
    lines = ["| target | QEMU machine | compiler flags | counter | clock for the time column |",
             "|---|---|---|---|---:|"]
    for tg in TARGETS:
        p = profile(tg)
        res = [r.resolution for r in rows if r.target == tg and not r.refused and r.median < 100_000]
        counter = "minstret, exact" if tg.startswith("rv") else \
            f"SysTick, ±{max(res or [0.0]):.1f} below 100,000"
        machine = p.qemu_machine + (f" (`-cpu {p.qemu_cpu}`)" if p.qemu_cpu else "")
        lines.append(f"| {SHORT[tg]} (`{tg}`) | {machine} | `{' '.join(p.cflags)}` | {counter} | "
                     f"{p.clock_hz / 1e6:g} MHz: {p.clock_part} |")
    return lines


def budget_lines(rows: Sequence[Row]) -> Tuple[List[str], bool]:
    """Every budget of harness/budgets.py against what its test measures; (lines, all met)."""
    checks: Dict[tuple, dict] = {}          # case -> {what: (limit, measured)}
    tests: Dict[tuple, str] = {}
    for case, limit in budgets.CORTEXM_BUDGETS.items():
        tg, sc, ex, *extra = case
        res = replay.replay_result(ex, sc, tg, dict(*extra))      # the portable C, as tested
        checks.setdefault(case, {})["insns"] = (limit, float(res.instructions.max()))
        tests[case] = "test_cortexm_replay"
    for case in budgets.CORTEXM_STACK_CASES:
        tg, sc, ex, *extra = case
        res = replay.replay_result(ex, sc, tg, dict(*extra))
        worst = cm.worst_stack(res.firmware, f"{ex}_step")
        checks.setdefault(case, {})["stack"] = (budgets.STACK_BUDGET, max(worst.bytes, int(res.stack.max())))
        tests[case] = "test_cortexm_replay"
    by = {(r.target, r.scalar, r.example) + ((r.overrides,) if r.overrides else ()): r for r in rows}
    for case, (insns, flash) in budgets.PROFILE_TARGET_BUDGETS.items():
        r = by.get(case) or measure(case[2], case[1], case[0], case[3] if len(case) > 3 else ())
        checks[case] = {"insns": (insns, r.max), "flash": (flash, r.object_flash),
                        "stack": (budgets.stack_budget(case), max(r.stack_static, r.stack_measured))}
        tests[case] = "test_firmware_replay"
    lines = ["| configuration | asserted by | insns max: limit / measured | object flash [B] "
             "| step stack [B] | |", "|---|---|---:|---:|---:|---|"]
    ok = True
    for case, c in checks.items():
        tg, sc, ex, *extra = case
        met = all(got <= limit for limit, got in c.values())
        ok &= met
        cell = lambda k: f"{c[k][0]:,} / {c[k][1]:,.0f}" if k in c else "–"  # noqa: E731
        lines.append(f"| {ex} {sc}{' + fast_math' if extra else ''} on {SHORT[tg]} | {tests[case]} | "
                     f"{cell('insns')} | {cell('flash')} | {cell('stack')} | {'met' if met else '**NOT met**'} |")
    return lines, ok


def section(rows: Optional[List[Row]] = None, seconds: Optional[float] = None, extras: bool = True) -> str:
    """The markdown; extras: the board images and the budgets after the table."""
    rows = rows if rows is not None else measure_all()
    ran = [r for r in rows if not r.refused]
    tools = [_tool_version([t, "--version"]) for t in
             ("arm-none-eabi-gcc", "riscv64-unknown-elf-gcc", "qemu-system-arm", "qemu-system-riscv32")]
    qemu = f"`{tools[2]}` (qemu-system-arm and -riscv32)" if tools[2] == tools[3] else f"`{tools[2]}`, `{tools[3]}`"
    flags = " ".join(("-std=c99", replay.OPT, *replay.USER_CFLAGS["cortex-m4f"]))
    steps = {r.example: r.rows for r in ran}
    took = f" ({len(rows)} rows in {seconds:.0f} s)" if seconds is not None else ""
    lines = [
        f"## {TITLE}",
        "",
        f"Reproduce: `make bench BENCH=footprint`{took}; QEMU instruction counts are deterministic, "
        "whatever the machine, and the QEMU runs are cached by image under `build/cortexm/runs`. "
        "Each row is the controller generated for the target (`codegen.target`: its profile in "
        "`targets/<folder>/target.toml`), fed the example's `simulation:` scenario recorded on the host "
        "(every k-th state and reference, in order, through one controller; rows per replay: "
        + ", ".join(f"{k} {v}" for k, v in steps.items()) + "). "
        f"Compilers `{tools[0]}` and `{tools[1]}`, `{flags}` plus the profile's flags; "
        f"{qemu}.",
        "",
        *targets_table(rows),
        "",
        "Instructions: `<name>_step` itself (entry to return), median and max over the replay. "
        "Time: the max at the target's clock above, at one instruction per cycle: these single-issue "
        "in-order cores do not beat that, and flash wait states, loads and stores, taken branches and "
        "divides add cycles, so read it as a lower bound; % dt: that time as a share "
        "of the plant's sample time. Flash: the controller object (text + data) / what it adds to a "
        "linked image, libm and libgcc included. RAM: `sizeof(<name>_ctl_t)` / what the linked image "
        "adds. Stack of the step: worst call chain from `-fstack-usage` (callees without stack data "
        "named) / deepest painted stack over the replay (callees included).",
        "",
        "| example | scalar | target | insns median | insns max | time max [µs] | % dt "
        "| flash object / linked [B] | RAM ctl_t / linked [B] | stack static / measured [B] |",
        "|---|---|---|---:|---:|---:|---:|---:|---:|---:|",
        *(_line(r) for r in rows),
        "",
    ]
    refused: Dict[tuple, list] = {}
    for r in rows:
        if r.refused:
            refused.setdefault((r.example, r.label, r.refused), []).append(SHORT[r.target])
    for (ex, label, why), where in refused.items():
        lines += [f"Refused: {ex} {label} (on {', '.join(where)}), the generator says: {why}", ""]
    if not extras:
        return "\n".join(lines) + "\n"
    lines += ["NUCLEO-F446RE images (`targets/stm32f4`: board code, the portable controller, its replay "
              "table; float; the part has 512 KB flash and 128 KB RAM, of which the image reserves 8 KB "
              "of stack):", ""]
    for ex in ("vanderpol", "ecp220"):
        rec = replay.replay_result(ex, "float", "cortex-m4f").rec
        sz = cm.size(replay.build_board_image(rec))
        lines.append(f"- {ex}: flash {sz.flash:,} B, RAM {sz.ram:,} B ({len(rec.steps)} replay rows)")
    table, ok = budget_lines(rows)
    lines += ["", "Budgets (`host_tests/harness/budgets.py`, asserted by the tests named; Cortex-M4F/M3 "
              "on the portable C, the others on the C generated for the profile" +
              ("; all met):" if ok else "; **some not met**):"), "", *table, ""]
    by = {(r.example, r.scalar, r.target, r.overrides): r for r in rows}
    for ex in ("vanderpol", "ecp220"):
        q = by.get((ex, "fixed", "cortex-m3", FAST_MATH)) or by.get((ex, "fixed", "cortex-m3", ()))
        f = by.get((ex, "float", "cortex-m4f", FAST_MATH)) or by.get((ex, "float", "cortex-m4f", ()))
        if q and f and not q.refused and not f.refused:
            lines.append(f"- {ex} {q.label} on M3 (reported, aim at most {FIXED_AIM}x the float count on "
                         f"M4F): max {q.max:,.0f} = {q.max / f.max:.2f}x {f.label} on M4F.")
    over = [r for r in ran if max(r.stack_static, r.stack_measured) > budgets.STACK_BUDGET]
    if over:
        lines.append(f"- Steps above {budgets.STACK_BUDGET} B of stack (the several-input examples keep "
                     "every evaluated candidate's inputs for the refinement rounds; double in software "
                     "adds libgcc's frames): "
                     + ", ".join(f"{r.example} {r.label} on {SHORT[r.target]} "
                                 f"{max(r.stack_static, r.stack_measured)} B" for r in over) + ".")
    return "\n".join(lines) + "\n"


def summary(rows: Sequence[Row]) -> str:
    """README's table: each example on each target in the scalar a firmware would use there."""
    by = {(r.example, r.scalar, r.target, r.overrides): r for r in rows}
    head = "| example | " + " | ".join(f"{SHORT[t]} {NATIVE[t]}" for t in TARGETS) + " |"
    lines = ["Each cell: max instructions per step / time at the target's clock (one instruction per "
             "cycle: " + ", ".join(f"{SHORT[t]} {_mhz(t)} MHz" for t in TARGETS) + ") / controller "
             "flash. Every scalar, RAM, stack, the clocks' parts and the budgets: "
             "[BENCHMARKS.md](BENCHMARKS.md#firmware-footprint-instructions-time-flash-ram-and-stack-"
             "per-control-step-on-every-target) (`make bench BENCH=footprint`).", "",
             head, "|---|" + "---:|" * len(TARGETS)]
    for ex in EXAMPLES:
        cells = []
        for tg in TARGETS:
            r = by.get((ex, NATIVE[tg], tg, ()))
            if r is None:
                cells.append("")
            elif r.refused:
                cells.append("refused (no int32 format)" if NATIVE[tg] == "fixed" else "refused")
            else:
                cells.append(f"{r.max:,.0f} / {_time(r.seconds_max)} / {r.object_flash:,} B")
        lines.append(f"| {ex} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _mhz(target: str) -> str:
    from mptsc_gen.targets import target as profile
    return f"{profile(target).clock_hz / 1e6:g}"


# --------------------------------------------------------------------------- bench interface

_LAST: Dict[str, object] = {}


def run(args=None) -> str:
    """bench package interface: the section's markdown (and, for readme(), its rows)."""
    from tqdm import tqdm
    cm.RUN_CACHE = cm.CORTEXM_BUILD / "runs"
    t0 = time.monotonic()
    with tqdm(total=len(configurations()), desc="bench footprint", unit="row") as bar:
        def step(what):
            if what is None:
                bar.update()
            else:
                bar.set_postfix_str(what)
        rows = measure_all(progress=step)
    seconds = time.monotonic() - t0
    _LAST["rows"] = rows
    return section(rows, seconds)


def readme(args=None) -> str:
    """The README block of this section (bench/__main__.py writes it), from run()'s rows."""
    return summary(_LAST["rows"])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", help="write the section to this file instead of stdout")
    args = ap.parse_args(argv)
    text = run(args)
    if args.out:
        Path(args.out).write_text(text)
    else:
        sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    import os
    os.environ.setdefault("MPTSC_HOST_CACHE", str(HERE.parents[1] / "build" / "host"))
    sys.exit(main())
