"""Build firmware for the embedded targets and run it under QEMU.

Targets (see targets/*/README.md), every one a profile (targets/<folder>/target.toml):

- ``cortex-m4f``: QEMU ``mps2-an386``, Cortex-M4 with FPv4-SP-D16, hard-float ABI.
- ``cortex-m3``:  QEMU ``mps2-an385``, Cortex-M3, no FPU, soft-float ABI.
- ``cortex-m0plus``: QEMU ``microbit`` (a Cortex-M0: ARMv6-M like the M0+), no FPU.
- ``rv32imac``, ``rv32imafc``: QEMU ``virt`` (qemu-system-riscv32), picolibc.
- ``stm32f446``:  NUCLEO-F446RE board image (cannot run here; built and size-checked).

A firmware is the target's platform sources (startup, vector table, output, counter)
plus the caller's sources, compiled one object at a time (so ``-fstack-usage`` and
``-fcallgraph-info`` files land next to each object) and linked with the target's linker
script into ``build/cortexm/<target>/<name>/`` (``build/cortexm/worker-<id>/...`` in a
pytest-xdist worker, see paths.per_worker). Nothing is written anywhere else.

The QEMU run uses ``-icount shift=0`` so time is instruction count (1 instruction = 1 ns)
and the firmware's counter (targets/cortex-m-common/cm_counter.h: SysTick on Arm, minstret
on RISC-V) reads instructions; output comes over semihosting on QEMU's stdout, the exit
status is main's return value (128 + exception number after a fault or trap).

The binutils (size, nm, objdump) of a target are its compiler's: an ELF file is read with
the tools of the architecture its header names.

Missing tools raise :class:`ToolchainMissing` naming the Debian package: a test that
needs them must fail, never skip.
"""
from __future__ import annotations

import hashlib
import json
import re
import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Iterator, Mapping, Sequence, Union

from mptsc_gen.targets import profiles

from .paths import BUILD, TARGETS, per_worker

CORTEXM_BUILD = per_worker(BUILD / "cortexm")
COMMON = TARGETS / "cortex-m-common"

RISCV_COMMON = TARGETS / "riscv-common"

# Debian package that provides each tool: reported when a tool is missing.
TOOLS = {
    "arm-none-eabi-gcc": "gcc-arm-none-eabi (and libnewlib-arm-none-eabi)",
    "arm-none-eabi-size": "binutils-arm-none-eabi",
    "arm-none-eabi-nm": "binutils-arm-none-eabi",
    "arm-none-eabi-objdump": "binutils-arm-none-eabi",
    "arm-none-eabi-objcopy": "binutils-arm-none-eabi",
    "arm-none-eabi-readelf": "binutils-arm-none-eabi",
    "qemu-system-arm": "qemu-system-arm",
    "riscv64-unknown-elf-gcc": "gcc-riscv64-unknown-elf (and picolibc-riscv64-unknown-elf)",
    "riscv64-unknown-elf-size": "binutils-riscv64-unknown-elf",
    "riscv64-unknown-elf-nm": "binutils-riscv64-unknown-elf",
    "riscv64-unknown-elf-objdump": "binutils-riscv64-unknown-elf",
    "riscv64-unknown-elf-objcopy": "binutils-riscv64-unknown-elf",
    "riscv64-unknown-elf-readelf": "binutils-riscv64-unknown-elf",
    "qemu-system-riscv32": "qemu-system-misc",
}
# ELF e_machine -> the binutils prefix that reads it
_ELF_MACHINE_TOOLS = {0x28: "arm-none-eabi-", 0xF3: "riscv64-unknown-elf-"}

# The warning set of docs/design.md, Portability and compiler flags: platform code and
# generated code both pass it.
WARNING_FLAGS = (
    "-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Wconversion", "-Wdouble-promotion",
    "-Wshadow", "-Werror",
)
# -g costs no flash (debug sections are not loaded) and makes the map and faults readable.
CODE_FLAGS = ("-ffunction-sections", "-fdata-sections", "-g")
LINK_FLAGS = (
    # The startup code is ours; the C library contributes libc/libm routines (memcpy,
    # tanhf) only: newlib-nano on Arm, picolibc on RISC-V (its specs are in the profile's
    # cflags, since it also provides the headers).
    "-nostartfiles", "-Wl,--gc-sections", "-Wl,--fatal-warnings",
)

Pathish = Union[str, Path]


class ToolchainMissing(RuntimeError):
    """A cross tool or QEMU is not installed."""


class BuildError(RuntimeError):
    """Compiling or linking failed; the message carries the command and its output."""


class QemuTimeout(RuntimeError):
    """The firmware did not exit in time (a hang, or a run longer than expected)."""

    def __init__(self, message: str, output: str, stderr: str):
        super().__init__(message)
        self.output = output
        self.stderr = stderr


@dataclass(frozen=True)
class Target:
    name: str
    cpu_flags: tuple[str, ...]     # for compiling and linking (selects the multilib)
    linker_script: Path
    num_irq: int                   # external interrupts: size of the vector table
    platform_sources: tuple[Path, ...]
    include_dirs: tuple[Path, ...]
    defines: tuple[str, ...]
    qemu_machine: str | None       # None: real hardware only
    hard_float: bool
    flash_bytes: int               # capacity of the code region
    ram_bytes: int
    tool_prefix: str = "arm-none-eabi-"        # of gcc, size, nm, objdump
    link_flags: tuple[str, ...] = ("--specs=nano.specs",)
    qemu_system: str = "qemu-system-arm"
    qemu_args: tuple[str, ...] = ()            # -cpu, firmware loading

    @property
    def runs_in_qemu(self) -> bool:
        return self.qemu_machine is not None

    @property
    def arch(self) -> str:
        return "riscv" if self.tool_prefix.startswith("riscv") else "arm"


_QEMU_SOURCES = tuple(COMMON / f for f in (
    "startup.S", "cm_print.c", "cm_fault.c", "cm_semihost.c", "cm_counter.c"))
_STM32_DIR = TARGETS / "stm32f4"
# The platforms a profile names (targets/<folder>/target.toml, `platform`): the startup
# and I/O code each needs. The board's main() runs the workload the caller's sources
# define (cm_workload.h). RISC-V shares the platform interface and its printing,
# semihosting and replay glue with the Cortex-M code (cm_platform.h), so the same test
# firmware runs on both.
_PLATFORMS = {
    "qemu-mps2": (_QEMU_SOURCES, (COMMON,)),
    "qemu-microbit": (tuple(COMMON / f for f in (
        "startup_armv6m.S", "cm_print.c", "cm_fault.c", "cm_semihost.c", "cm_counter.c")), (COMMON,)),
    "qemu-riscv-virt": (tuple(RISCV_COMMON / f for f in (
        "rv_start.S", "rv_trap.c", "rv_semihost_trap.S", "rv_counter.c")) +
        tuple(COMMON / f for f in ("cm_print.c", "cm_semihost.c")), (COMMON, RISCV_COMMON)),
    "stm32f4": (tuple(COMMON / f for f in ("startup.S", "cm_print.c", "cm_fault.c")) +
                tuple(_STM32_DIR / f for f in ("board.c", "dwt.c", "main.c")), (COMMON, _STM32_DIR)),
}
# QEMU options beyond the machine: RISC-V virt would otherwise start OpenSBI, which sits
# where the image goes; with -bios none the hart starts at the image.
_PLATFORM_QEMU_ARGS = {"qemu-riscv-virt": ("-bios", "none")}


def _from_profile(p) -> Target:
    sources, includes = _PLATFORMS[p.platform]
    prefix = p.compiler[:-len("gcc")] if p.compiler.endswith("gcc") else p.compiler
    riscv = prefix.startswith("riscv")
    return Target(name=p.name, cpu_flags=p.cflags, linker_script=p.linker_script, num_irq=p.num_irq,
                  platform_sources=sources, include_dirs=includes, defines=(), qemu_machine=p.qemu_machine,
                  hard_float=p.hard_float, flash_bytes=p.flash_bytes, ram_bytes=p.ram_bytes,
                  tool_prefix=prefix, link_flags=() if riscv else ("--specs=nano.specs",),
                  qemu_system=p.qemu_system or "qemu-system-arm",
                  qemu_args=(*(("-cpu", p.qemu_cpu) if p.qemu_cpu else ()),
                             *_PLATFORM_QEMU_ARGS.get(p.platform, ())))


# Every Cortex-M profile: compiler flags, linker script, memory and QEMU machine come
# from its target.toml, which the generator and the Makefiles read too.
TARGET_TABLE: dict[str, Target] = {name: _from_profile(p) for name, p in profiles().items() if p.platform}


def target(name: str | Target) -> Target:
    if isinstance(name, Target):
        return name
    try:
        return TARGET_TABLE[name]
    except KeyError:
        raise ValueError(f"unknown firmware target {name!r}; known: {sorted(TARGET_TABLE)}")


def require_tools(*tools: str) -> dict[str, str]:
    """Paths of the named tools (default: all); ToolchainMissing if any is absent."""
    names = tools or tuple(TOOLS)
    found, missing = {}, []
    for tool in names:
        path = shutil.which(tool)
        if path is None:
            missing.append(f"{tool} (Debian package {TOOLS.get(tool, '?')})")
        else:
            found[tool] = path
    if missing:
        raise ToolchainMissing(
            "missing firmware tools: " + ", ".join(missing) + "; run `make setup`")
    return found


def _run(cmd: Sequence[str], what: str) -> subprocess.CompletedProcess:
    proc = subprocess.run(list(cmd), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          text=True)
    if proc.returncode != 0:
        raise BuildError(f"{what} failed ({proc.returncode}):\n  {' '.join(map(str, cmd))}\n"
                         f"{proc.stdout}")
    return proc


@dataclass(frozen=True)
class Firmware:
    target: Target
    name: str
    out_dir: Path
    elf: Path
    map_file: Path
    objects: tuple[Path, ...]
    stack_usage_files: tuple[Path, ...]    # .su, one per C object (if enabled)
    callgraph_files: tuple[Path, ...]      # .ci, one per C object (if enabled)
    # Objects of the caller's sources only (not the platform's), e.g. for the footprint
    # of a controller object.
    user_objects: tuple[Path, ...] = field(default=())


def build_firmware(
    target_name: str | Target,
    sources: Iterable[Pathish],
    name: str,
    *,
    include_dirs: Iterable[Pathish] = (),
    defines: Mapping[str, object] | Iterable[str] = (),
    cflags: Iterable[str] = (),
    ldflags: Iterable[str] = (),
    opt: str = "-O2",
    stack_usage: bool = True,
    platform: bool = True,
    out_dir: Pathish | None = None,
    libm: bool = True,
) -> Firmware:
    """Compile ``sources`` with the target's platform code and link an ELF.

    A source ending in ``.o`` is an object compiled before (with the same target flags);
    it is linked as it is, and has no stack-usage files here.

    ``defines``: {"NAME": value} (value None for a bare -DNAME) or "NAME=value" strings.
    ``platform=False`` links only ``sources`` (they must then bring their own startup).
    ``libm=False`` links without -lm (proves fixed-point code needs no libm).
    The build directory is wiped first so stale objects can never leak into an image.
    """
    tgt = target(target_name)
    gcc = require_tools(tgt.tool_prefix + "gcc")[tgt.tool_prefix + "gcc"]
    if not re.fullmatch(r"[A-Za-z0-9_.-]+", name):
        raise ValueError(f"firmware name {name!r}: use letters, digits, '_', '.', '-'")
    out = Path(out_dir) if out_dir is not None else CORTEXM_BUILD / tgt.name / name
    out = out.resolve()
    # The directory is wiped below, so it must be a subdirectory of build/cortexm, never
    # build/cortexm itself or anything outside it.
    if CORTEXM_BUILD.resolve() not in out.parents:
        raise ValueError(f"{out} is not inside {CORTEXM_BUILD}: build outputs stay there")
    if out.exists():
        shutil.rmtree(out)
    obj_dir = out / "obj"
    obj_dir.mkdir(parents=True)

    if isinstance(defines, Mapping):
        define_flags = [f"-D{k}" if v is None else f"-D{k}={v}" for k, v in defines.items()]
    else:
        define_flags = [f"-D{d}" for d in defines]
    define_flags = [f"-DCM_NUM_IRQ={tgt.num_irq}", *(f"-D{d}" for d in tgt.defines),
                    *define_flags]
    incs = [f"-I{Path(d).resolve()}" for d in (*include_dirs, *tgt.include_dirs)]
    compile_flags = [*tgt.cpu_flags, opt, *WARNING_FLAGS, *CODE_FLAGS, *incs, *define_flags,
                     *cflags]

    user_sources = [Path(s).resolve() for s in sources]
    all_sources = [*(tgt.platform_sources if platform else ()), *user_sources]
    objects, user_objects, su_files, ci_files = [], [], [], []
    for index, src in enumerate(all_sources):
        if not src.is_file():
            raise BuildError(f"source not found: {src}")
        if src.suffix == ".o":
            # an object compiled elsewhere (e.g. by another firmware of the same flags):
            # linked as it is
            objects.append(src)
            if src in user_sources:
                user_objects.append(src)
            continue
        obj = obj_dir / f"{index:02d}_{src.stem}.o"
        extra = []
        if stack_usage and src.suffix == ".c":
            extra = ["-fstack-usage", "-fcallgraph-info=su"]
        _run([gcc, *compile_flags, *extra, "-c", str(src), "-o", str(obj)],
             f"compiling {src.name} for {tgt.name}")
        objects.append(obj)
        if src in user_sources:
            user_objects.append(obj)
        if extra:
            su_files.append(obj.with_suffix(".su"))
            ci_files.append(obj.with_suffix(".ci"))

    elf = out / f"{name}.elf"
    map_file = out / f"{name}.map"
    _run([gcc, *tgt.cpu_flags, opt, *LINK_FLAGS, *tgt.link_flags, f"-L{COMMON}",
          f"-T{tgt.linker_script}", f"-Wl,-Map={map_file}", *ldflags,
          *map(str, objects), *(["-lm"] if libm else []), "-o", str(elf)],
         f"linking {name} for {tgt.name}")
    return Firmware(target=tgt, name=name, out_dir=out, elf=elf, map_file=map_file,
                    objects=tuple(objects), stack_usage_files=tuple(su_files),
                    callgraph_files=tuple(ci_files), user_objects=tuple(user_objects))


@dataclass(frozen=True)
class QemuRun:
    """Result of one QEMU run. Unpacks as ``status, output = run_qemu(...)``."""
    status: int
    output: str              # what the firmware wrote (semihosting stdout)
    stderr: str = ""         # QEMU's own diagnostics (and SYS_WRITE0 text, if any)
    command: tuple[str, ...] = ()

    def __iter__(self) -> Iterator:
        return iter((self.status, self.output))


def qemu_command(target_name: str | Target, elf: Pathish,
                 extra_args: Iterable[str] = ()) -> list[str]:
    tgt = target(target_name)
    if tgt.qemu_machine is None:
        raise ValueError(f"target {tgt.name} is real hardware; it does not run in QEMU")
    return [tgt.qemu_system, "-M", tgt.qemu_machine, *tgt.qemu_args, "-nographic",
            "-semihosting-config", "enable=on,target=native", "-icount", "shift=0",
            *extra_args, "-kernel", str(elf)]


# Where run_qemu keeps the output of runs that exited 0, by the ELF's bytes and the QEMU
# command: a run under -icount is deterministic, so the same image on the same machine
# prints the same. None (the tests) runs QEMU every time; `make bench` sets it, so that a
# rerun after a change only runs the images the change touched.
RUN_CACHE: Path | None = None


def _cache_file(elf: Path, cmd: Sequence[str]) -> Path:
    h = hashlib.sha256(elf.read_bytes())
    h.update(json.dumps([c for c in cmd if c != str(elf)]).encode())
    return RUN_CACHE / f"{elf.stem}-{h.hexdigest()[:24]}.json"


def run_qemu(firmware: Firmware | Pathish, target_name: str | Target | None = None, *,
             timeout: float = 120.0, extra_args: Iterable[str] = ()) -> QemuRun:
    """Run an ELF on its QEMU machine until it exits; QemuTimeout after ``timeout`` s
    (with RUN_CACHE set, the output of an identical earlier run that exited 0)."""
    if isinstance(firmware, Firmware):
        elf, tgt = firmware.elf, firmware.target
    else:
        if target_name is None:
            raise ValueError("run_qemu(elf_path) needs target_name")
        elf, tgt = Path(firmware), target(target_name)
    if target_name is not None and target(target_name) != tgt:
        raise ValueError(f"{elf} was built for {tgt.name}, not {target(target_name).name}")
    require_tools(tgt.qemu_system)
    cmd = qemu_command(tgt, elf, extra_args)
    cached = _cache_file(elf, cmd) if RUN_CACHE is not None else None
    if cached is not None and cached.is_file():
        saved = json.loads(cached.read_text())
        return QemuRun(status=0, output=saved["output"], stderr=saved["stderr"], command=tuple(cmd))
    try:
        proc = subprocess.run(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, timeout=timeout)
    except subprocess.TimeoutExpired as exc:  # subprocess.run has killed QEMU by now
        out = (exc.stdout or b"").decode(errors="replace")
        err = (exc.stderr or b"").decode(errors="replace")
        raise QemuTimeout(f"{elf.name} on {tgt.qemu_machine} did not exit within "
                          f"{timeout} s; output so far:\n{out[-2000:]}\n{err[-2000:]}",
                          out, err) from None
    run = QemuRun(status=proc.returncode, output=proc.stdout.decode(errors="replace"),
                  stderr=proc.stderr.decode(errors="replace"), command=tuple(cmd))
    if cached is not None and run.status == 0:
        cached.parent.mkdir(parents=True, exist_ok=True)
        tmp = cached.with_suffix(".tmp")
        tmp.write_text(json.dumps({"output": run.output, "stderr": run.stderr}))
        tmp.replace(cached)
    return run


# --------------------------------------------------------------------------- footprint

def _elf_tool(p: Path, tool: str) -> str:
    """The path of `tool` (size, nm, ...) of the binutils that read the ELF file p."""
    with open(p, "rb") as f:
        head = f.read(20)
    if head[:4] != b"\x7fELF":
        raise BuildError(f"{p} is not an ELF file")
    machine = int.from_bytes(head[18:20], "little")
    if machine not in _ELF_MACHINE_TOOLS:
        raise BuildError(f"{p}: ELF machine {machine:#x} is none of the targets'")
    name = _ELF_MACHINE_TOOLS[machine] + tool
    return require_tools(name)[name]


@dataclass(frozen=True)
class Size:
    """Berkeley-format numbers of <prefix>-size, in bytes."""
    text: int     # code, read-only data, vector table, unwind tables
    data: int     # initialised data: occupies flash (load image) and RAM
    bss: int      # zeroed and reserved RAM, including the stack the linker script reserves

    @property
    def flash(self) -> int:
        return self.text + self.data

    @property
    def ram(self) -> int:
        return self.data + self.bss


def size(path: Pathish | Firmware) -> Size:
    """Sizes of an ELF image or an object file (for an object, the sum of its sections)."""
    p = path.elf if isinstance(path, Firmware) else Path(path)
    tool = _elf_tool(p, "size")
    out = _run([tool, "-B", "-d", str(p)], f"size of {p.name}").stdout
    lines = [ln for ln in out.splitlines() if ln.strip()]
    if len(lines) < 2 or not lines[0].split()[:3] == ["text", "data", "bss"]:
        raise BuildError(f"unexpected {Path(tool).name} output:\n{out}")
    text, data, bss = (int(v) for v in lines[1].split()[:3])
    return Size(text=text, data=data, bss=bss)


def section_sizes(path: Pathish | Firmware) -> dict[str, int]:
    """Size of every section (size -A), including non-allocated ones."""
    p = path.elf if isinstance(path, Firmware) else Path(path)
    tool = _elf_tool(p, "size")
    out = _run([tool, "-A", "-d", str(p)], f"size -A of {p.name}").stdout
    sizes = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 3 and parts[1].isdigit() and parts[0] != "Total":
            sizes[parts[0]] = int(parts[1])
    return sizes


def symbols(path: Pathish | Firmware) -> dict[str, tuple[int, int, str]]:
    """{name: (address, size, type letter)} from nm (defined and undefined)."""
    p = path.elf if isinstance(path, Firmware) else Path(path)
    tool = _elf_tool(p, "nm")
    out = _run([tool, "-S", str(p)], f"nm of {p.name}").stdout
    syms = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 4:
            syms[parts[3]] = (int(parts[0], 16), int(parts[1], 16), parts[2])
        elif len(parts) == 3:
            syms[parts[2]] = (int(parts[0], 16), 0, parts[1])
        elif len(parts) == 2:  # undefined: "U name"
            syms[parts[1]] = (0, 0, parts[0])
    return syms


def disassemble(path: Pathish | Firmware, function: str | None = None) -> str:
    """objdump -d text of the image, or only of one function."""
    p = path.elf if isinstance(path, Firmware) else Path(path)
    tool = _elf_tool(p, "objdump")
    args = [tool, "-d", "--no-show-raw-insn"]
    if function is not None:
        args.append(f"--disassemble={function}")
    return _run([*args, str(p)], f"objdump of {p.name}").stdout


@dataclass(frozen=True)
class StackUsage:
    """One line of a GCC -fstack-usage file."""
    function: str
    file: str
    line: int
    bytes: int
    qualifier: str      # "static", "dynamic" or "dynamic,bounded"

    @property
    def bounded(self) -> bool:
        return self.qualifier in ("static", "dynamic,bounded")


_SU_LINE = re.compile(r"^(?P<loc>.*):(?P<line>\d+):(?P<col>\d+):(?P<fn>\S+)\t(?P<bytes>\d+)"
                      r"\t(?P<q>\S+)$")


def parse_stack_usage(files: Iterable[Pathish] | Firmware) -> list[StackUsage]:
    """All entries of the given .su files (or of a firmware's)."""
    paths = files.stack_usage_files if isinstance(files, Firmware) else files
    entries = []
    for path in paths:
        for raw in Path(path).read_text().splitlines():
            if not raw.strip():
                continue
            m = _SU_LINE.match(raw)
            if m is None:
                raise ValueError(f"{path}: not a -fstack-usage line: {raw!r}")
            entries.append(StackUsage(function=m["fn"], file=m["loc"], line=int(m["line"]),
                                      bytes=int(m["bytes"]), qualifier=m["q"]))
    return entries


def stack_usage_by_function(files: Iterable[Pathish] | Firmware) -> dict[str, StackUsage]:
    """{function: entry}; ValueError if two files define the same (static) name."""
    table: dict[str, StackUsage] = {}
    for e in parse_stack_usage(files):
        if e.function in table:
            raise ValueError(f"function {e.function} appears in {table[e.function].file} "
                             f"and {e.file}; use parse_stack_usage()")
        table[e.function] = e
    return table


@dataclass(frozen=True)
class WorstStack:
    """Deepest call chain from a root, from -fcallgraph-info=su call graphs."""
    bytes: int                  # sum of the frames along ``path``
    path: tuple[str, ...]       # root first
    unknown: frozenset[str]     # callees without stack data (libgcc/libm, indirect calls)


_CI_NODE = re.compile(r'node: \{ title: "(?P<t>[^"]+)" label: "(?P<l>[^"]*)"')
_CI_EDGE = re.compile(r'edge: \{ sourcename: "(?P<s>[^"]+)" targetname: "(?P<t>[^"]+)"')
_CI_BYTES = re.compile(r"\\n(\d+) bytes \((static|dynamic,bounded|dynamic)\)")


def worst_stack(files: Iterable[Pathish] | Firmware, root: str) -> WorstStack:
    """Worst-case stack of ``root`` and everything it calls (per-object call graphs joined
    by function name). Callees outside the compiled sources are listed in ``unknown`` and
    counted as 0 bytes: the caller decides whether that is acceptable. Recursion or an
    unbounded dynamic frame raises ValueError, as no finite bound exists."""
    paths = files.callgraph_files if isinstance(files, Firmware) else files
    frame: dict[str, int] = {}
    calls: dict[str, set[str]] = {}
    for path in paths:
        text = Path(path).read_text()
        for m in _CI_NODE.finditer(text):
            b = _CI_BYTES.search(m["l"])
            if b is not None:
                if b.group(2) == "dynamic":
                    raise ValueError(f"{m['t']} has an unbounded dynamic stack frame")
                frame[m["t"]] = int(b.group(1))
        for m in _CI_EDGE.finditer(text):
            calls.setdefault(m["s"], set()).add(m["t"])
    if root not in frame:
        raise ValueError(f"no stack data for {root!r} in the call graphs")

    memo: dict[str, tuple[int, tuple[str, ...], frozenset[str]]] = {}

    def visit(fn: str, active: tuple[str, ...]):
        if fn in active:
            raise ValueError("recursion: " + " -> ".join((*active, fn)))
        if fn in memo:
            return memo[fn]
        if fn not in frame:
            result = (0, (fn,), frozenset({fn}))
        else:
            best, best_path, unknown = 0, (), frozenset()
            for callee in sorted(calls.get(fn, ())):
                b, p, u = visit(callee, (*active, fn))
                unknown |= u
                if b > best or not best_path:
                    best, best_path = b, p
            result = (frame[fn] + best, (fn, *best_path), unknown)
        memo[fn] = result
        return result

    total, chain, unknown = visit(root, ())
    return WorstStack(bytes=total, path=chain, unknown=unknown)
