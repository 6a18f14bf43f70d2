"""Builds the ECP 220 target (targets/ecp220/Makefile) for the host tests.

The Makefile does the work (cantools at build time, mptsc-gen, static binaries); this only
runs it and turns a failure into an error that shows make's output."""
import os
import subprocess
import sys
from pathlib import Path

from .paths import BUILD, ROOT

TARGET = ROOT / "targets" / "ecp220"
OUT = BUILD / "ecp220"
DBC = TARGET / "ecp220.dbc"
VENV_BIN = Path(sys.executable).parent
BINARIES = ("ecp220_ctl", "ecp220_plant", "ecp220_inject", "ecp220_sim")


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
