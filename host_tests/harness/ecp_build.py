"""Builds the ECP 220 target (targets/ecp220/Makefile) for the host tests.

The Makefile does the work (cantools at build time, mptsc-gen, static binaries); this only
runs it and turns a failure into an error that shows make's output."""
import os
import re
import subprocess
import sys
from pathlib import Path

from .paths import BUILD, HOST_TESTS, ROOT, per_worker

TARGET = ROOT / "targets" / "ecp220"
OUT = per_worker(BUILD / "ecp220")
DBC = TARGET / "ecp220.dbc"
VENV_BIN = Path(sys.executable).parent
# *_est: the controller with an input-disturbance estimator (targets/ecp220/Makefile)
BINARIES = ("ecp220_ctl", "ecp220_plant", "ecp220_inject", "ecp220_sim", "ecp220_ctl_est", "ecp220_sim_est")
E2E_H = TARGET / "src" / "ecp220_e2e.h"
E2E_TEST = HOST_TESTS / "c" / "ecp220_e2e_test.c"


class BuildError(RuntimeError):
    pass


def make(*goals: str) -> None:
    env = dict(os.environ)
    # The venv of the interpreter running the tests provides cantools and mptsc-gen, also when
    # it is not the project's .venv.
    env.setdefault("CANTOOLS", str(VENV_BIN / "cantools"))
    env.setdefault("MPTSC_GEN", str(VENV_BIN / "mptsc-gen"))
    cmd = ["make", "-s", "-C", str(TARGET), f"OUT={OUT}", *goals]
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if proc.returncode != 0:
        raise BuildError(f"{' '.join(cmd)} failed (exit {proc.returncode}):\n"
                         f"{proc.stdout}\n{proc.stderr}")


def build_probe() -> Path:
    make("probe")
    return OUT / "ecp220_dbc_probe"


def build_binaries() -> dict:
    make("all")
    return {name: OUT / name for name in BINARIES}


def e2e_params() -> tuple[int, int]:
    """(MAX_DELTA, RESYNC_FRAMES) of the alive-counter check, read from ecp220_e2e.h so the
    tests that predict counts use the numbers the driver is built with."""
    text = E2E_H.read_text()
    vals = []
    for name in ("ECP220_SEQ_MAX_DELTA", "ECP220_SEQ_RESYNC_FRAMES"):
        m = re.search(rf"#define {name} (\d+)u\b", text)
        if not m:
            raise BuildError(f"{E2E_H} defines no {name}")
        vals.append(int(m.group(1)))
    return vals[0], vals[1]


def build_e2e_test(compiler: str, flags=(), tag: str = "") -> Path:
    """The exhaustive alive-counter test (host_tests/c/ecp220_e2e_test.c) linked with the
    driver's ecp220_e2e.c; flags may select other parameters or the old rule."""
    out_dir = OUT / "e2e_test"
    out_dir.mkdir(parents=True, exist_ok=True)
    exe = out_dir / f"ecp220_e2e_test_{compiler}{('_' + tag) if tag else ''}"
    cmd = [compiler, *flags, "-I", str(TARGET / "src"), str(E2E_TEST),
           str(TARGET / "src" / "ecp220_e2e.c"), "-o", str(exe)]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise BuildError(f"{' '.join(cmd)} failed (exit {proc.returncode}):\n{proc.stderr}")
    return exe
