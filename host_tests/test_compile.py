"""Every example x scalar x grid x unroll compiles warning-free with the strict flags on
gcc and clang (both loop layouts), arm-none-eabi-gcc (Cortex-M4F and Cortex-M0+) and
riscv64-unknown-elf-gcc (RV32IMAC, RV32IMAFC; compile only), and runs clean under
ASan+UBSan."""
import itertools
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from conftest import EXAMPLES, ROOT, STRICT
from harness import mismatch
from mptsc_gen import generate, load_spec
from mptsc_gen.targets import profiles
from mptsc_gen.view import RUNTIME_VERSION

DRIVER = Path(__file__).parent / "c" / "sanitize_driver.c"
PLANTS = Path(__file__).parent / "plants"
ARM = ["-mcpu=cortex-m4", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard", "-mthumb"]

VARIANTS = [(ex, sc, grid, unroll) for ex, sc, grid, unroll in itertools.product(
    EXAMPLES, ["float", "double", "fixed"], ["adaptive", "linear"], ["full", "none"])]
VARIANTS += [("vanderpol", "float", "adaptive", 7), ("ecp220", "double", "linear", 3),
             ("vanderpol", "fixed", "adaptive", 4), ("heater", "fixed", "adaptive", "full")]
# the examples of division by signals, in fixed point (their scalar) and float
VARIANTS += [(ex, sc, "adaptive", "none") for ex in ("cartpole", "maglev") for sc in ("fixed", "float")]
# refinement rounds (the last field): every scalar, and with the pruned sequential loop
VARIANTS += [(ex, sc, "adaptive", "full", 2) for ex in ("vanderpol", "ecp220") for sc in ("float", "double", "fixed")]
VARIANTS += [("vanderpol", "float", "adaptive", "none", 1, True), ("heater", "fixed", "linear", 3, 3, True)]
# a hard state beside a soft one (its own accumulator), and a run-time parameter (ctl->param,
# set_params and the parameter-only hoists in ctl->kp)
MIXED = {"vdp_mixed": ROOT / "host_tests" / "plants" / "vanderpol_mixed.yaml",
          "heater_rt": ROOT / "host_tests" / "plants" / "heater_runtime.yaml"}
VARIANTS += [(ex, sc, "adaptive", "full") for ex in MIXED for sc in ("float", "double", "fixed")]
VARIANTS += [("vdp_mixed", "float", "linear", "none", 1, True), ("heater_rt", "fixed", "adaptive", "none", 1)]
# disturbance estimators (the update before the selection, the prediction after it) in
# both layouts, with refinement rounds and with the pruned sequential loop
DISTURBED = {"ecp220_mismatch": PLANTS / "ecp220_mismatch.yaml", "heater_mismatch": PLANTS / "heater_mismatch.yaml"}
VARIANTS += [(ex, sc, grid, unroll) for ex, sc, grid, unroll in itertools.product(
    DISTURBED, ["float", "double", "fixed"], ["adaptive", "linear"], ["full", "none"])]
VARIANTS += [("ecp220_mismatch", "float", "adaptive", "full", 2), ("heater_mismatch", "double", "linear", 3, 1, True),
             ("ecp220_mismatch", "fixed", "adaptive", "full", 2), ("heater_mismatch", "fixed", "linear", 3, 1, True)]

IDS = ["-".join(map(str, v[:4])) + (f"-refine{v[4]}" if len(v) > 4 else "") + ("-pruned" if len(v) > 5 else "")
       for v in VARIANTS]


@pytest.fixture(scope="module")
def generated(tmp_path_factory):
    cache = {}

    def get(variant):
        if variant not in cache:
            ex, sc, grid, unroll, refine, pruning = (tuple(variant) + (0, False))[:6]
            spec = load_spec(MIXED.get(ex) or {**EXAMPLES, **DISTURBED}.get(ex, ROOT / "examples" / f"{ex}.yaml"), {
                "codegen.scalar": sc, "candidates.grid": grid, "codegen.unroll": unroll, "candidates.refine": refine,
                **({"codegen.pruning": True} if pruning else {})})
            d = tmp_path_factory.mktemp("-".join(map(str, variant)))
            for name, text in generate(spec).items():
                (d / name).write_text(text)
            cache[variant] = (spec, d)
        return cache[variant]
    return get


def run(cmd, cwd=None):
    proc = subprocess.run([str(c) for c in cmd], cwd=cwd, capture_output=True, text=True)
    assert proc.returncode == 0, f"{' '.join(map(str, cmd))}\n{proc.stdout}\n{proc.stderr}"
    return proc


@pytest.mark.parametrize("variant", VARIANTS, ids=IDS)
def test_gcc_strict(generated, variant):
    spec, d = generated(variant)
    for opt in ("-O0", "-O2"):
        run(["gcc", *STRICT, opt, "-c", d / f"{spec.name}_mptsc.c", "-o", d / f"host{opt}.o"])


def _layouts(spec):
    """-D flags selecting each loop layout the C holds (both under codegen.layout auto)."""
    if spec.codegen.layout != "auto":
        return [[]]
    return [[f"-D{spec.name.upper()}_LOCKSTEP={k}"] for k in (0, 1)]


@pytest.mark.parametrize("variant", VARIANTS, ids=IDS)
def test_gcc_strict_sequential_layout(generated, variant):
    spec, d = generated(variant)
    for flags in _layouts(spec):
        run(["gcc", *STRICT, *flags, "-O2", "-c", d / f"{spec.name}_mptsc.c", "-o", d / "host-layout.o"])


@pytest.mark.parametrize("variant", VARIANTS, ids=IDS)
def test_clang_strict(generated, variant):
    assert shutil.which("clang"), "clang missing: run `make setup`"
    spec, d = generated(variant)
    for flags in _layouts(spec):
        run(["clang", *STRICT, *flags, "-O2", "-c", d / f"{spec.name}_mptsc.c", "-o", d / "clang.o"])


@pytest.mark.parametrize("variant", VARIANTS, ids=IDS)
def test_arm_none_eabi_strict(generated, variant):
    assert shutil.which("arm-none-eabi-gcc"), "arm-none-eabi-gcc missing: run `make setup`"
    spec, d = generated(variant)
    run(["arm-none-eabi-gcc", *STRICT, *ARM, "-O2", "-c", d / f"{spec.name}_mptsc.c", "-o", d / "arm.o"])


@pytest.mark.parametrize("variant", VARIANTS, ids=IDS)
def test_cross_compilers_of_the_other_cores_strict(generated, variant):
    # the portable C (on RISC-V, both layouts: nothing there selects one)
    spec, d = generated(variant)
    for name in ("cortex-m0plus", "rv32imac", "rv32imafc"):
        p = profiles()[name]
        assert shutil.which(p.compiler), f"{p.compiler} missing: run `make setup`"
        for flags in (_layouts(spec) if p.compiler.startswith("riscv") else [[]]):
            run([p.compiler, *STRICT, *p.cflags, *flags, "-O2", "-c", d / f"{spec.name}_mptsc.c", "-o", d / "x.o"])


@pytest.mark.parametrize("variant", VARIANTS, ids=IDS)
def test_runs_under_address_and_undefined_sanitizers(generated, variant):
    spec, d = generated(variant)
    exe = d / "sanitized"
    run(["gcc", *STRICT, "-O1", "-g", "-fsanitize=address,undefined", "-fno-sanitize-recover=all",
         "-fno-omit-frame-pointer", f"-DPLANT={spec.name}", f"-DPLANT_UPPER={spec.name.upper()}",
         f'-DPLANT_HEADER="{spec.name}_mptsc.h"', *(["-DPLANT_FIXED"] if spec.codegen.scalar == "fixed" else []),
         "-I", d, DRIVER, d / f"{spec.name}_mptsc.c", "-lm", "-o", exe])
    proc = run([exe])
    assert "failures=0" in proc.stdout


def test_cpp_compiler_accepts_the_header(generated):
    spec, d = generated(VARIANTS[0])
    src = d / "use.cpp"
    src.write_text(f'#include "{spec.name}_mptsc.h"\nint main() {{ {spec.name}_ctl_t c; {spec.name}_init(&c); return c.index + 1; }}\n')
    run(["g++", "-std=c++11", "-Wall", "-Wextra", "-Werror", "-c", src, "-I", d, "-o", d / "use.o"])


def test_runtime_version_mismatch_is_refused(generated, tmp_path):
    spec, d = generated(VARIANTS[0])
    for name in (f"{spec.name}_mptsc.h", f"{spec.name}_mptsc.c"):
        shutil.copy(d / name, tmp_path / name)
    runtime, n = re.subn(r"#define MPTSC_RUNTIME_VERSION (\d+)", lambda m: f"#define MPTSC_RUNTIME_VERSION {int(m[1]) + 1}",
                         (d / "mptsc_runtime.h").read_text())
    assert n == 1
    (tmp_path / "mptsc_runtime.h").write_text(runtime)
    proc = subprocess.run(["gcc", "-std=c99", "-c", str(tmp_path / f"{spec.name}_mptsc.c"), "-o", str(tmp_path / "x.o")],
                          capture_output=True, text=True)
    assert proc.returncode != 0 and f"needs mptsc_runtime.h version {RUNTIME_VERSION}" in proc.stderr


def test_fast_math_is_refused(generated):
    spec, d = generated(VARIANTS[0])
    proc = subprocess.run(["gcc", "-std=c99", "-ffast-math", "-c", str(d / f"{spec.name}_mptsc.c"), "-o", "/dev/null"],
                          capture_output=True, text=True)
    assert proc.returncode != 0 and "IEEE NaN/Inf" in proc.stderr


@pytest.mark.parametrize("scalar", ["float", "fixed"])
def test_two_input_estimator_strict_on_every_compiler_and_layout(scalar, tmp_path):
    # two inputs (two estimates, the best inputs by name) and square roots in the
    # prediction (fixed point: a negative level leaves no prediction); the sanitizer
    # driver above takes one input, so this plant has its own test
    path = mismatch.with_disturbance(ROOT / "examples" / "quadtank.yaml",
                                     {"enter": "input", "range": [-2.0, 2.0], "gain": "auto", "pole": 0.8})
    spec = load_spec(path, {"codegen.scalar": scalar})
    for name, text in generate(spec).items():
        (tmp_path / name).write_text(text)
    src = tmp_path / f"{spec.name}_mptsc.c"
    assert "d_hat[1]" in src.read_text()
    for flags in _layouts(spec):
        for cc in ("gcc", "clang"):
            run([cc, *STRICT, *flags, "-O2", "-c", src, "-o", tmp_path / "x.o"])
    run(["arm-none-eabi-gcc", *STRICT, *ARM, "-O2", "-c", src, "-o", tmp_path / "arm.o"])
