"""Replay a host closed loop through a generated controller on an embedded target.

    rec = record("vanderpol", "float")            # host closed loop, every k-th (x_k, r_k)
    res = run_replay(rec, "cortex-m4f")             # build, run under QEMU, parse
    res.decisions, res.instructions, res.stack      # per row
    host = host_replay(rec)                         # the same rows through the host build

1. **Record.** The example's `simulation:` scenario runs on the host: the host build of
   the generated controller (same scalar, same overrides) against the double reference
   plant (`harness.reference`, explicit Euler). Every `stride`-th state x_k and its
   reference r_k is kept, rounded to the controller's own `real_t` exactly as the host
   shim rounds a double (float: nearest; fixed: `floor(v * 2^F + 0.5)`, clamped), so the
   target and the host build see the very same bits.
2. **Replay.** `host_tests/cortexm_fw/replay.c` feeds the rows in order to one
   controller (u_prev evolves inside it as in real use) and prints each decision (raw bits
   of u, J, V), the instruction count of its step (SysTick under `-icount shift=0`, many
   repetitions per row, see replay.c) and its stack depth (painted stack).
   `host_replay` feeds the same rows, in the same order, to the host build.
3. **Compare** (host_tests/test_cortexm_replay.py): fixed point bit for bit; float and
   double by regret against the double reference (harness.equivalence).

Build flags of the target firmware (`USER_CFLAGS`): what a user compiling the generated
C for that core would use, see targets/cortex-m-common/README.md ("Compiler flags").
"""
from __future__ import annotations

import math
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, Mapping, Optional, Sequence, Tuple

import numpy as np

from mptsc_gen import generate, host
from mptsc_gen.generate import analyse
from mptsc_gen.spec import Spec

from . import cortexm as cm
from . import simulate
from .paths import EXAMPLES, HOST_TESTS, TARGETS

FW = HOST_TESTS / "cortexm_fw"
COMMON = TARGETS / "cortex-m-common"
REPLAY_SRC = cm.CORTEXM_BUILD / "replay-src"

# -O2: the usual optimisation level for MCU code (GCC's -O3 mostly adds code size, -Os
# trades speed for it). -ffp-contract=off: ISO C semantics for float expressions, which is
# GCC's default under -std=c99 anyway (and the generated code's documented flag set has
# -std=c99); it is spelled out because GCC's GNU dialects (-std=gnu99/gnu11, the default
# of many IDE projects) default to -ffp-contract=fast, which lets the compiler fuse a*b+c
# into VFMA wherever its optimiser happens to see one: fewer instructions, but results
# that depend on the compiler version. Fused multiply-adds are explicit in the generated
# code (the runtime's MPTSC_FMA_F: one correctly rounded VFMA.F32 on the M4F), so the
# budgets measure the code as generated, not the compiler's contraction.
USER_CFLAGS: Dict[str, Tuple[str, ...]] = {
    "cortex-m4f": ("-ffp-contract=off",),
    "cortex-m3": ("-ffp-contract=off",),
    "stm32f446": ("-ffp-contract=off",),
    "cortex-m0plus": ("-ffp-contract=off",),
    "rv32imac": ("-ffp-contract=off",),
    "rv32imafc": ("-ffp-contract=off",),
}
OPT = "-O2"

# Which scalars each QEMU target runs (docs/design.md, Cortex-M replays: M4F
# float/double/fixed; the M3 has no FPU and is the fixed-point target; float on the M3
# works through libgcc's soft float and is measured for the footprint report, see
# targets/cortex-m3/README.md).
TARGET_SCALARS = {
    "cortex-m4f": ("float", "double", "fixed"),
    "cortex-m3": ("fixed", "float"),
}
# The targets added with their profiles replay the controller generated for them
# (codegen.target: the profile's layout, and on the M0+ products built for its 32-bit
# multiply); the host build they are compared with is the host build of that same C.
# Their scalars: fixed point everywhere, float where it is hardware (RV32IMAFC) and, for
# the footprint table, in software on the fixed-point cores; double only beside a
# single-precision FPU, as on the M4F.
PROFILE_TARGET_SCALARS = {
    "cortex-m0plus": ("fixed", "float"),
    "rv32imac": ("fixed", "float"),
    "rv32imafc": ("float", "fixed", "double"),
}


def target_overrides(target: str) -> Dict[str, object]:
    """The plant overrides a replay on `target` generates with: its profile, for the
    targets of PROFILE_TARGET_SCALARS; the portable C for the others."""
    return {"codegen.target": target} if target in PROFILE_TARGET_SCALARS else {}

# Replay length: every stride-th step of the scenario, about this many rows.
DEFAULT_ROWS = 300

_REFERENCES: dict = {}


def example_path(example) -> Path:
    p = Path(example)
    if p.suffix in (".yaml", ".yml"):
        return p
    # an example, else a test plant by name (budgets name both the same way)
    ex = EXAMPLES / f"{example}.yaml"
    plant = HOST_TESTS / "plants" / f"{example}.yaml"
    return plant if not ex.exists() and plant.exists() else ex


def reference_for(path: Path, overrides: Mapping = None):
    from .reference import Reference
    key = (str(path), tuple(sorted((overrides or {}).items())))
    if key not in _REFERENCES:
        _REFERENCES[key] = Reference(path, overrides=dict(overrides or {}) or None)
    return _REFERENCES[key]


# --------------------------------------------------------------------------- recording

@dataclass(frozen=True)
class Recording:
    """Rows of a host closed loop, in the controller's real_t."""
    path: Path
    scalar: str
    overrides: Tuple[Tuple[str, object], ...]
    spec: Spec
    steps: np.ndarray          # (n,) scenario step index k of each row
    X: np.ndarray              # (n, nx) states as the controller sees them, as double
    R: np.ndarray              # (n, nx) references, same
    raw_x: list                # (n, nx) the real_t values (float/double: Python floats; fixed: ints)
    raw_r: list
    # Inputs: with one, a u value is a number and UP has shape (n,); with m, a tuple of m
    # and (n, m).
    u0: Optional[object]       # the scenario's first u_prev, if it sets one (real_t value)
    UP: Optional[np.ndarray] = None   # independent rows: u_prev of each row (as double)
    raw_up: Optional[list] = None
    frac: Optional[Tuple[int, ...]] = None        # fixed: fraction bits per state
    input_fracs: Optional[Tuple[int, ...]] = None  # fixed: fraction bits per input
    cost_frac: Optional[int] = None
    viol_frac: Optional[int] = None

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def nu(self) -> int:
        return len(self.spec.inputs)

    @property
    def input_frac(self) -> int:
        """Fixed point: the fraction bits of the only input."""
        (only,) = self.input_fracs
        return only

    @property
    def key(self) -> str:
        """Short identifier for build directories."""
        over = "".join(f"-{k.split('.')[-1]}{v}" for k, v in self.overrides)
        kind = f"random{len(self.steps)}" if self.UP is not None else f"s{self.stride}"
        return f"{self.spec.name}-{self.scalar}{over}-{kind}"

    @property
    def stride(self) -> int:
        return int(self.steps[1] - self.steps[0]) if len(self.steps) > 1 else 1


def _to_q(values: np.ndarray, frac: int) -> np.ndarray:
    """The host shim's double -> Q conversion: floor(ldexp(v, f) + 0.5), clamped."""
    s = np.floor(np.ldexp(values, frac) + 0.5)
    return np.clip(s, -2.0 ** 31, 2.0 ** 31 - 1).astype(np.int64)


def record(example, scalar: str, overrides: Mapping = None, stride: Optional[int] = None,
           rows: int = DEFAULT_ROWS) -> Recording:
    """Run the scenario on the host and keep every `stride`-th (x_k, r_k) (default: about
    `rows` rows over the whole scenario)."""
    path = example_path(example)
    over = dict(overrides or {})
    ctl = host.load(path, scalar=scalar, overrides=over or None)
    spec = ctl.spec
    if spec.simulation is None:
        raise ValueError(f"{path} has no simulation: scenario to record")
    ref = reference_for(path, over)
    loop = simulate.run(ctl, spec, ref.plant_step)
    n = len(loop.u)
    stride = stride or max(1, math.ceil(n / rows))
    ks = np.arange(0, n, stride)
    return _recording(path, scalar, over, spec, ks, loop.x[ks], loop.r[ks], spec.simulation.u0)


def record_random(example, scalar: str, n: int, seed: int, overrides: Mapping = None) -> Recording:
    """n independent rows (x, r, u_prev) of harness.equivalence.random_rows: each row is
    decided by a fresh controller with that u_prev (REPLAY_HAS_UP), like host decide()."""
    from .equivalence import random_rows
    path = example_path(example)
    over = dict(overrides or {})
    spec = host.resolve_spec(path, scalar, over or None)
    X, R, UP = random_rows(spec, n, seed)
    return _recording(path, scalar, over, spec, np.arange(n), X, R, None, UP)


def _quantise(spec: Spec, scalar: str, X: np.ndarray, frac=None):
    if scalar == "float":
        X = X.astype(np.float32).astype(np.float64)
        return X, X.tolist()
    if scalar == "double":
        return X, X.tolist()
    q = np.stack([_to_q(X[:, i], f) for i, f in enumerate(frac)], axis=1)
    return np.stack([np.ldexp(q[:, i].astype(np.float64), -f) for i, f in enumerate(frac)], axis=1), q.tolist()


def _recording(path, scalar, over, spec, ks, X, R, u0, UP=None) -> Recording:
    if scalar not in ("float", "double", "fixed"):
        raise ValueError(f"unknown scalar {scalar!r}")
    frac = input_fracs = cost_frac = viol_frac = None
    nu = len(spec.inputs)
    if scalar == "fixed":
        fp = analyse(spec)[2].fixed_plan
        frac, input_fracs = tuple(fp.state_frac), tuple(i.frac for i in fp.inputs)
        cost_frac, viol_frac = fp.cost_frac, fp.viol_frac
    X, raw_x = _quantise(spec, scalar, np.asarray(X, float), frac)
    R, raw_r = _quantise(spec, scalar, np.asarray(R, float), frac)
    raw_up = None
    if UP is not None:
        UP, raw_up = _quantise(spec, scalar, np.asarray(UP, float).reshape(-1, nu), input_fracs)
        if nu == 1:
            UP, raw_up = UP[:, 0], [v[0] for v in raw_up]
    if u0 is not None:
        u0 = _quantise(spec, scalar, np.asarray(u0, float).reshape(1, nu), input_fracs)[1][0]
        u0 = u0[0] if nu == 1 else tuple(u0)
    return Recording(path=path, scalar=scalar, overrides=tuple(sorted(over.items())), spec=spec,
                     steps=np.asarray(ks), X=X, R=R, raw_x=raw_x, raw_r=raw_r, u0=u0,
                     UP=UP, raw_up=raw_up, frac=frac, input_fracs=input_fracs,
                     cost_frac=cost_frac, viol_frac=viol_frac)


# --------------------------------------------------------------------------- sources

def _c_real(value, scalar: str) -> str:
    if scalar == "fixed":
        v = int(value)
        return "(-2147483647 - 1)" if v == -2 ** 31 else str(v)
    h = float(value).hex()  # exact
    return h + ("f" if scalar == "float" else "")


def table_header(rec: Recording) -> str:
    """The replay table (see targets/cortex-m-common/cm_replay.h)."""
    real = f"{rec.name}_real_t"
    nx = len(rec.spec.states)
    rows = lambda m: ",\n".join("    {" + ", ".join(_c_real(v, rec.scalar) for v in row) + "}"  # noqa: E731
                                for row in m)
    if rec.UP is None:
        what = (f"/* Replay table: {len(rec.steps)} rows of the {rec.name} scenario (every "
                f"{rec.stride}-th step),\n * host closed loop with the {rec.scalar} controller.")
    else:
        what = (f"/* Replay table: {len(rec.steps)} independent random rows (x, r, u_prev) "
                f"for {rec.name}, {rec.scalar}.")
    lines = [
        what + " Written by host_tests/harness/replay.py. */",
        "#ifndef REPLAY_TABLE_H", "#define REPLAY_TABLE_H",
        f"#define REPLAY_ROWS {len(rec.steps)}",
        f"#define REPLAY_HAS_U0 {0 if rec.u0 is None else 1}",
        f"#define REPLAY_HAS_UP {0 if rec.UP is None else 1}",
    ]
    each = lambda v: [v] if rec.nu == 1 else list(v)  # noqa: E731  (one row's inputs)
    if rec.UP is not None:
        lines.append(f"static const {real} replay_up[REPLAY_ROWS][{rec.nu}] = {{\n"
                     + ",\n".join("    {" + ", ".join(_c_real(v, rec.scalar) for v in each(row)) + "}"
                                   for row in rec.raw_up) + "\n};")
    if rec.u0 is not None:
        lines.append(f"static const {real} replay_u0[{rec.nu}] = {{"
                     + ", ".join(_c_real(v, rec.scalar) for v in each(rec.u0)) + "};")
    lines += [
        f"static const {real} replay_x[REPLAY_ROWS][{nx}] = {{\n{rows(rec.raw_x)}\n}};",
        f"static const {real} replay_r[REPLAY_ROWS][{nx}] = {{\n{rows(rec.raw_r)}\n}};",
        "#endif", "",
    ]
    return "\n".join(lines)


def write_sources(rec: Recording, directory: Optional[Path] = None) -> Path:
    """Generated controller + replay table into build/cortexm/replay-src/<key>/."""
    out = Path(directory) if directory else REPLAY_SRC / rec.key
    out.mkdir(parents=True, exist_ok=True)
    files = generate(rec.spec)
    files["replay_table.h"] = table_header(rec)
    for name, text in files.items():
        p = out / name
        if not p.exists() or p.read_text() != text:
            p.write_text(text)
    return out


def plant_defines(rec: Recording) -> Dict[str, str]:
    """cm_replay.h finds <name>_mptsc.h and replay_table.h from these two."""
    return {"PLANT": rec.name, "PLANT_UPPER": rec.name.upper()}


def controller_source(src_dir: Path, rec: Recording) -> Path:
    return src_dir / f"{rec.name}_mptsc.c"


# --------------------------------------------------------------------------- firmware

@dataclass(frozen=True)
class Decision:
    """One decision; with several inputs u and raw_u are tuples, one value per input."""
    status: int
    index: int
    u: float        # as double
    cost: float     # as double (fixed: J, via the header's COST_TO_DOUBLE formula)
    violation: float
    raw_u: int      # bit pattern (float/double) or Q value (fixed)
    raw_cost: int
    raw_violation: int


@dataclass
class ReplayResult:
    rec: Recording
    target: str
    firmware: cm.Firmware
    output: str
    decisions: list                  # [Decision] per row
    reps: np.ndarray                 # repetitions per row's span
    spans: np.ndarray                # span of each row, instructions
    loop: float                      # the timing loop's cost per repetition (empty step included)
    known: Tuple[int, float]         # (hand count, measured) of replay_known_step
    stack: np.ndarray                # painted stack depth of each row's step, bytes
    ctl_bytes: int
    extra: dict = field(default_factory=dict)
    tick: float = 40.0               # instructions per counter tick (cm_counter.h, as printed)
    overhead: float = 34             # what a span counts besides its steps (CM_COUNTER_OVERHEAD)

    @property
    def instructions(self) -> np.ndarray:
        """Instructions of <name>_step per row (entry to return), within tick / reps."""
        return (self.spans - self.overhead) / self.reps - (self.loop - EMPTY_STEP_INSNS)

    @property
    def resolution(self) -> float:
        """Largest quantisation error of a row's count, instructions (none where the
        counter counts every instruction)."""
        if self.tick == 1:
            return 0.0
        return float(np.max(self.tick / self.reps)) + self.tick / LOOP_REPS


EMPTY_STEP_INSNS = 2       # replay_known.S
KNOWN_STEP_INSNS = 6005    # replay_known.S
LOOP_REPS = 20000          # replay.c REPLAY_LOOP_REPS


def cm_counter_overhead() -> int:
    """CM_COUNTER_OVERHEAD of the mps2 machines (cm_counter.h's first block); a replay
    reads its own target's from the firmware's output (ReplayResult.overhead)."""
    import re
    text = (COMMON / "cm_counter.h").read_text()
    return int(re.search(r"#define CM_COUNTER_OVERHEAD (\d+)u", text).group(1))


def build_replay(rec: Recording, target: str = "cortex-m4f", cflags: Sequence[str] = None,
                 name: Optional[str] = None, opt: str = OPT) -> cm.Firmware:
    src = write_sources(rec)
    flags = tuple(USER_CFLAGS[target] if cflags is None else cflags)
    return cm.build_firmware(
        target, [FW / "replay.c", FW / "replay_known.S", controller_source(src, rec)],
        name or f"replay-{rec.key}", include_dirs=[src, COMMON],
        defines=plant_defines(rec), cflags=flags, opt=opt, libm=rec.scalar != "fixed")


def decode(rec: Recording, raw_u, raw_cost: int, raw_viol: int) -> Tuple[object, float, float]:
    """(u, J, V) as double from their bit patterns; raw_u: an int, or a tuple of one per input."""
    raws = (raw_u,) if rec.nu == 1 and not isinstance(raw_u, tuple) else tuple(raw_u)
    if rec.scalar == "float":
        f = lambda b: struct.unpack("<f", struct.pack("<I", b))[0]  # noqa: E731
        us, j, v = [f(b) for b in raws], f(raw_cost), f(raw_viol)
    elif rec.scalar == "double":
        d = lambda b: struct.unpack("<d", struct.pack("<Q", b))[0]  # noqa: E731
        us, j, v = [d(b) for b in raws], d(raw_cost), d(raw_viol)
    else:
        s32 = lambda b: b - (1 << 32) if b >= 1 << 31 else b  # noqa: E731
        s64 = lambda b: b - (1 << 64) if b >= 1 << 63 else b  # noqa: E731
        us = [math.ldexp(s32(b), -f) for b, f in zip(raws, rec.input_fracs)]
        j = math.ldexp(s64(raw_cost), -rec.cost_frac) * rec.spec.sample_time
        v = math.ldexp(s64(raw_viol), -rec.viol_frac)
    return (us[0] if rec.nu == 1 else tuple(us)), j, v


def parse_output(rec: Recording, output: str) -> dict:
    rows, loop, known, head, done, counter = [], None, None, None, None, None
    for line in output.splitlines():
        f = line.split()
        if not f:
            continue
        if f[0] == "replay":
            head = f
        elif f[0] == "counter":
            counter = (int(f[1]), int(f[2]), int(f[3]), int(f[4]))
        elif f[0] == "loop":
            loop = (int(f[1]), int(f[2]))
        elif f[0] == "known":
            known = (int(f[1]), int(f[2]), int(f[3]))
        elif f[0] == "row":
            rows.append(f[1:])
        elif f[0] == "done":
            done = int(f[1])
        else:
            raise ValueError(f"unexpected replay output line: {line!r}")
    if head is None or counter is None or loop is None or known is None or done != len(rows):
        raise ValueError(f"incomplete replay output:\n{output[-2000:]}")
    if head[1] != rec.name or int(head[3]) != len(rec.steps) or len(rows) != len(rec.steps):
        raise ValueError(f"replay output is for another table: {head}, {len(rows)} rows")
    return {"head": head, "counter": counter, "loop": loop, "known": known, "rows": rows}


def run_replay(rec: Recording, target: str = "cortex-m4f", cflags: Sequence[str] = None,
               name: Optional[str] = None, timeout: float = 300.0,
               firmware: Optional[cm.Firmware] = None) -> ReplayResult:
    fw = firmware or build_replay(rec, target, cflags, name)
    run = cm.run_qemu(fw, timeout=timeout)
    if run.status != 0:
        raise RuntimeError(f"replay firmware {fw.elf.name} exited with {run.status}:\n"
                           f"{run.output[-3000:]}\n{run.stderr[-2000:]}")
    p = parse_output(rec, run.output)
    decisions, reps, spans, stack = [], [], [], []
    m = rec.nu          # a row: k status index u_1 .. u_m cost violation reps span stack
    for k, f in enumerate(p["rows"]):
        if int(f[0]) != k or len(f) != 8 + m:
            raise ValueError(f"row {f[0]} out of order (expected {k}) or not {8 + m} fields: {f}")
        us = tuple(int(v, 16) for v in f[3:3 + m])
        ru = us[0] if m == 1 else us
        rj, rv = int(f[3 + m], 16), int(f[4 + m], 16)
        u, j, v = decode(rec, ru, rj, rv)
        decisions.append(Decision(int(f[1]), int(f[2]), u, j, v, ru, rj, rv))
        reps.append(int(f[5 + m]))
        spans.append(int(f[6 + m]))
        stack.append(int(f[7 + m]))
    num, den, overhead, span1 = p["counter"]
    loop_reps, loop_span = p["loop"]
    if num == den:
        # a counter that counts every instruction: one and loop_reps empty steps give the
        # loop's cost per repetition and, exactly, the rest of a span (the counter and the
        # loop's set-up; CM_COUNTER_OVERHEAD, two back-to-back readings, leaves the set-up
        # out). With coarser ticks span1 reads 0 or one tick: the documented average is
        # what a span carries.
        overhead = span1 - (loop_span - span1) / (loop_reps - 1)
    loop = (loop_span - overhead) / loop_reps
    hand, k_reps, k_span = p["known"]
    known = (hand, (k_span - overhead) / k_reps - (loop - EMPTY_STEP_INSNS))
    return ReplayResult(rec=rec, target=target, firmware=fw, output=run.output,
                        decisions=decisions, reps=np.array(reps), spans=np.array(spans, float),
                        loop=loop, known=known, stack=np.array(stack),
                        ctl_bytes=int(p["head"][5]), tick=num / den, overhead=overhead)


# --------------------------------------------------------------------------- host side

def host_replay(rec: Recording) -> list:
    """The same rows, in order, through the host build of the same generated code
    (independent rows: host decide())."""
    ctl = host.load(rec.path, scalar=rec.scalar, overrides=dict(rec.overrides) or None)
    if rec.UP is not None:
        d = ctl.decide(rec.X, rec.R, rec.UP)
        return [Decision(int(d["status"][k]), int(d["index"][k]), _u(rec, d["u"][k]),
                         float(d["cost"][k]), float(d["violation"][k]),
                         raw_u=_raw(rec, d["u"][k]), raw_cost=-1, raw_violation=-1)
                for k in range(len(rec.X))]
    ctl.reset()
    if rec.u0 is not None:
        ctl.u_prev = _u0(rec)
    out = []
    for x, r in zip(rec.X, rec.R):
        u, status = ctl.step(x, r)
        out.append(Decision(status, ctl.index, _u(rec, u), ctl.cost, ctl.violation,
                            raw_u=_raw(rec, u), raw_cost=-1, raw_violation=-1))
    return out


def _u(rec: Recording, u):
    """A host u (a number, or an array of one per input) as Decision.u holds it."""
    return float(u) if rec.nu == 1 else tuple(float(v) for v in u)


def _u0(rec: Recording):
    """The recording's first u_prev as the host build takes it (doubles)."""
    if rec.scalar != "fixed":
        return rec.u0
    if rec.nu == 1:
        return math.ldexp(rec.u0, -rec.input_frac)
    return [math.ldexp(q, -f) for q, f in zip(rec.u0, rec.input_fracs)]


def _raw(rec: Recording, u):
    """Bit patterns of a decision's u as the target prints them (a tuple with several inputs)."""
    def one(v: float, frac: Optional[int]) -> int:
        if rec.scalar == "float":
            return struct.unpack("<I", struct.pack("<f", v))[0]
        if rec.scalar == "double":
            return struct.unpack("<Q", struct.pack("<d", v))[0]
        return int(round(math.ldexp(v, frac))) & 0xFFFFFFFF
    fracs = rec.input_fracs or (None,) * rec.nu
    if rec.nu == 1:
        return one(float(u), fracs[0])
    return tuple(one(float(v), f) for v, f in zip(u, fracs))


def u_prev_before_each_row(rec: Recording, decisions: Sequence[Decision]) -> np.ndarray:
    """The u_prev the controller held before each row: the initial one, then the last
    applied input (a BAD_INPUT step leaves it unchanged). Independent rows: their own."""
    if rec.UP is not None:
        return rec.UP.copy()
    ctl = host.load(rec.path, scalar=rec.scalar, overrides=dict(rec.overrides) or None)
    ctl.reset()
    if rec.u0 is not None:
        ctl.u_prev = _u0(rec)
    up = ctl.u_prev
    out = np.zeros(len(decisions) if rec.nu == 1 else (len(decisions), rec.nu))
    for k, d in enumerate(decisions):
        out[k] = up
        if d.status != 2:
            up = d.u
    return out


class Recorded:
    """A 'controller' whose decide() returns decisions made elsewhere (the target), for
    harness.equivalence.compare: rows must be exactly the recording's."""

    def __init__(self, rec: Recording, decisions: Sequence[Decision]):
        self.rec, self.d = rec, decisions

    def decide(self, X, R, UP):
        if not (np.array_equal(X, self.rec.X) and np.array_equal(R, self.rec.R)):
            raise ValueError("Recorded.decide: not the recorded rows")
        return {"u": np.array([d.u for d in self.d]), "index": np.array([d.index for d in self.d]),
                "status": np.array([d.status for d in self.d]),
                "cost": np.array([d.cost for d in self.d]),
                "violation": np.array([d.violation for d in self.d])}


def regret(res: ReplayResult):
    """harness.equivalence.compare of the target's decisions against the double reference,
    row by row with the u_prev the target held."""
    from .equivalence import compare
    rec = res.rec
    ref = reference_for(rec.path, dict(rec.overrides))
    UP = u_prev_before_each_row(rec, res.decisions)
    return compare(Recorded(rec, res.decisions), ref, rec.X, rec.R, UP,
                   soft=not rec.spec.hard_states)


# --------------------------------------------------------------------------- cached runs

_RESULTS: dict = {}


def replay_result(example, scalar: str, target: str, overrides: Mapping = None) -> ReplayResult:
    """record + run_replay with the default flags, once per process (tests and the
    footprint report share the runs; under pytest-xdist, conftest.SHARED_PROCESS keeps
    their files in one worker)."""
    key = (str(example_path(example)), scalar, target, tuple(sorted((overrides or {}).items())))
    if key not in _RESULTS:
        rec = record(example, scalar, overrides)
        _RESULTS[key] = run_replay(rec, target)
    return _RESULTS[key]


# --------------------------------------------------------------------------- footprint

@dataclass(frozen=True)
class Footprint:
    object_size: cm.Size          # arm-none-eabi-size of the controller object
    linked_flash: int             # what the controller adds to a linked image (libm/libgcc included)
    linked_ram: int               # same, RAM (.data + .bss: its ctl_t and any library data)
    ctl_bytes: int                # sizeof(<name>_ctl_t)
    stack_static: int             # worst call chain of <name>_step (-fstack-usage/-fcallgraph-info)
    stack_path: Tuple[str, ...]
    stack_unknown: Tuple[str, ...]  # callees without stack data (libm, libgcc), counted 0 above
    stack_measured: int           # deepest painted stack over the replay, callees included


def controller_object(res: ReplayResult) -> Path:
    (obj,) = [o for o in res.firmware.user_objects if o.stem.endswith(f"{res.rec.name}_mptsc")]
    return obj


def footprint(res: ReplayResult) -> Footprint:
    """Sizes and stack of the replay's controller (kept with the result: the budget tests
    and the footprint table ask for the same ones)."""
    if "footprint" not in res.extra:
        res.extra["footprint"] = _footprint(res)
    return res.extra["footprint"]


def _footprint(res: ReplayResult) -> Footprint:
    rec, fw = res.rec, res.firmware
    obj = controller_object(res)
    src = write_sources(rec)
    in_bytes = 2 * len(rec.spec.states) * (8 if rec.scalar == "double" else 4)
    common = dict(include_dirs=[src], cflags=USER_CFLAGS[res.target], opt=OPT,
                  libm=rec.scalar != "fixed", stack_usage=False)
    base = cm.build_firmware(res.target, [FW / "footprint.c"], f"footprint-base-{in_bytes}",
                             defines={"FOOTPRINT_IN_BYTES": in_bytes}, **common)
    with_ctl = cm.build_firmware(
        res.target, [FW / "footprint.c", obj], f"footprint-{rec.key}",
        defines={"FOOTPRINT_IN_BYTES": in_bytes, "FOOTPRINT_CONTROLLER": None,
                 **plant_defines(rec)}, **common)
    b, c = cm.size(base), cm.size(with_ctl)
    worst = cm.worst_stack(fw, f"{rec.name}_step")
    return Footprint(object_size=cm.size(obj), linked_flash=c.flash - b.flash,
                     linked_ram=c.ram - b.ram, ctl_bytes=res.ctl_bytes,
                     stack_static=worst.bytes, stack_path=worst.path,
                     stack_unknown=tuple(sorted(worst.unknown)),
                     stack_measured=int(res.stack.max()))


# --------------------------------------------------------------------------- board image

BOARD = TARGETS / "stm32f4"


def build_board_image(rec: Recording, name: Optional[str] = None) -> cm.Firmware:
    """The NUCLEO-F446RE image (targets/stm32f4) with the controller and its replay table
    as the workload (targets/cortex-m-common/cm_replay_workload.c); what
    `make -C targets/stm32f4 APP_SRCS=... flash` programs (see board_make_args)."""
    src = write_sources(rec)
    return cm.build_firmware(
        "stm32f446", [COMMON / "cm_replay_workload.c", controller_source(src, rec)],
        name or f"board-{rec.key}", include_dirs=[src], defines=plant_defines(rec),
        cflags=USER_CFLAGS["stm32f446"], opt=OPT, libm=rec.scalar != "fixed")


def board_make_args(rec: Recording, build_dir: Path, image: str) -> list:
    """Arguments of `make -C targets/stm32f4` that build the same image as
    build_board_image."""
    src = write_sources(rec)
    defines = " ".join(f"-D{k}={v}" for k, v in plant_defines(rec).items())
    return [f"BUILD={build_dir}", f"IMAGE={image}",
            f"APP_SRCS={COMMON / 'cm_replay_workload.c'} {controller_source(src, rec)}",
            f"APP_INC={src}", f"APP_CFLAGS={' '.join(USER_CFLAGS['stm32f446'])} {defines}"]


def cost_resolution(res: ReplayResult, u: np.ndarray) -> np.ndarray:
    """Per row, how far apart two candidates' costs J may be and still be ordered either
    way by a controller that computes in res.rec.scalar: the double reference's change of
    J(x_k, r_k, u) when the state is off by one unit in the last place of the scalar (ulp of
    max(|x_i|, |r_i|), each state in turn), times n_p: each Euler step rounds the state by
    up to half an ulp, and those errors add up along the horizon (at most n_p / 2 ulp at
    the end), in both candidates' costs. Near a steady state (x ~ r, J ~ 0) this is far
    above 1e-4 |J|: float cannot tell such candidates apart, whatever the target."""
    rec = res.rec
    ref = reference_for(rec.path, dict(rec.overrides))
    j0 = ref.evaluate_batch(rec.X, rec.R, u)["cost"]
    dtype = np.float32 if rec.scalar == "float" else np.float64
    tau = np.zeros(len(j0))
    for i in range(rec.X.shape[1]):
        xp = rec.X.copy()
        mag = np.maximum(np.abs(rec.X[:, i]), np.abs(rec.R[:, i])).astype(dtype)
        xp[:, i] += np.spacing(mag).astype(np.float64)
        tau += np.abs(ref.evaluate_batch(xp, rec.R, u)["cost"] - j0)
    return tau * rec.spec.n_p
