"""Target profiles: what a target is, in one file per target (targets/<folder>/target.toml).

The generator reads the facts that shape the code (the loop layout, the SIMD vector size
of the lock-step lanes, how far to unroll, what an operation costs in fixed point); the
test harness and the Makefiles read the same file for compiler flags, linker script,
memory and the QEMU machine (`python3 -m mptsc_gen.target_info NAME FIELD` prints a field
for make). Adding a target is one new profile plus its startup code.

Without codegen.target the controller is portable: both layouts, chosen when compiled
(lock-step with the host profile's facts, sequential with the Cortex-M4F profile's).
"""
from __future__ import annotations

import sys
from dataclasses import dataclass, fields
from functools import lru_cache
from pathlib import Path
from typing import Dict, Optional, Tuple

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover - Python 3.9 and 3.10
    import tomli as tomllib

from .resources import targets_dir

PORTABLE_LOCKSTEP = "host"          # the profiles a portable controller takes its facts from
PORTABLE_SEQUENTIAL = "cortex-m4f"


@dataclass(frozen=True)
class Target:
    name: str
    description: str
    compiler: str
    cflags: Tuple[str, ...]
    layout: str                     # "lockstep" | "sequential"
    vector_bytes: int               # lock-step lanes are padded to whole vectors of this size
    steps_per_pass: int             # lock-step: steps per pass over the lanes
    unroll_ops_limit: int           # full unrolling of the sequential horizon up to this many operations
    fixed_op_weight: int            # a fixed-point operation, in units of that limit
    hard_float: bool                # float in hardware
    hw_divide: bool                 # 32-bit integer divide in hardware
    mul64: bool                     # 32 x 32 -> 64-bit multiply in hardware
    clock_hz: int                   # a typical clock of the class of part (time per step tables)
    folder: Path
    clock_part: str = ""          # the parts clock_hz is typical of, as the footprint table states it
    # 64-bit registers: shifting an int64 costs what shifting a word does, so fixed point
    # keeps every product's finest format instead of narrowing by its high word
    wide_registers: bool = False
    qemu_machine: Optional[str] = None
    qemu_system: Optional[str] = None   # the QEMU program of that machine, e.g. "qemu-system-riscv32"
    qemu_cpu: Optional[str] = None      # -cpu, where the machine's default core is not the target's
    platform: Optional[str] = None  # startup and I/O code: "qemu-mps2", "qemu-microbit", "qemu-riscv-virt", "stm32f4"
    linker_script: Optional[Path] = None
    num_irq: int = 0
    flash_bytes: int = 0
    ram_bytes: int = 0


@lru_cache(maxsize=None)
def profiles() -> Dict[str, Target]:
    """Every target profile, by name."""
    out = {}
    for path in sorted(targets_dir().glob("*/target.toml")):
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
        known = {f.name for f in fields(Target)} - {"folder"}
        unknown = set(raw) - known
        if unknown:
            raise ValueError(f"{path}: unknown fields {sorted(unknown)}")
        raw["cflags"] = tuple(raw.get("cflags", ()))
        if raw.get("linker_script"):
            raw["linker_script"] = path.parent / raw["linker_script"]
        out[raw["name"]] = Target(folder=path.parent, **raw)
    return out


def target(name: str) -> Target:
    try:
        return profiles()[name]
    except KeyError:
        raise ValueError(f"unknown target {name!r}; known: {', '.join(sorted(profiles()))}") from None
