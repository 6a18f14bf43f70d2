"""Compile-and-cache helper for the host-side C/C++ tools (references, benches)."""
from __future__ import annotations

import hashlib
import os
import shlex
import subprocess
import tempfile
from pathlib import Path
from typing import Dict, Iterable, Sequence

from mptsc_gen.files import write_atomically

from .paths import BUILD


class ToolBuildError(RuntimeError):
    pass


def pkg_config(*args: str) -> list:
    proc = subprocess.run(["pkg-config", *args], capture_output=True, text=True)
    if proc.returncode != 0:
        raise ToolBuildError(f"pkg-config {' '.join(args)} failed (is the Debian package installed? "
                             f"run `make setup`):\n{proc.stderr}")
    return proc.stdout.split()


def eigen_cflags() -> list:
    return pkg_config("--cflags", "eigen3")


def cached_build(kind: str, files: Dict[str, str], sources: Iterable[Path], cmd_tail: Sequence[str],
                 compiler: str, output_name: str, extra_inputs: Iterable[Path] = (),
                 generated_sources: Iterable[str] = ()) -> Path:
    """Write `files` into a folder keyed by the hash of everything that goes into the
    build, compile once, and return the product. `generated_sources` names entries of
    `files` to compile as well (after `sources`). Safe under parallel test workers."""
    sources = [Path(s) for s in sources]
    generated = list(generated_sources)
    h = hashlib.sha256()
    for name, text in sorted(files.items()):
        h.update(name.encode() + b"\0" + text.encode())
    for p in [*sources, *extra_inputs]:
        h.update(str(p).encode() + b"\0" + p.read_bytes())
    h.update(" ".join([compiler, *cmd_tail]).encode())
    out = BUILD / kind / h.hexdigest()[:16]
    product = out / output_name
    if product.exists():
        return product
    out.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        write_atomically(out / name, text)
    fd, tmp = tempfile.mkstemp(dir=out, suffix=Path(output_name).suffix or ".bin")
    os.close(fd)
    cmd = [compiler, *[str(s) for s in sources], *[str(out / g) for g in generated], "-I", str(out), *cmd_tail,
           "-o", tmp]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        os.unlink(tmp)
        raise ToolBuildError(f"build failed:\n  {shlex.join(cmd)}\n{proc.stderr[-4000:]}")
    os.replace(tmp, product)
    return product
