"""Every external program the tests run, and the Debian package that provides it.

A fresh machine gets only what `make setup` installs (APT_PACKAGES in the Makefile, and
the project's .venv). host_tests/conftest.py records every program a test session starts
(through subprocess) and fails the session if one is not listed here; test_setup.py
checks that each listed package is in APT_PACKAGES or is part of every Debian system
(Essential or Priority required). Together: a test that starts a program nobody installs
cannot pass on the developer's machine and then fail on a fresh one.
"""
from __future__ import annotations

import os
import re
import shutil
import sys
from pathlib import Path
from typing import Dict, Iterable, List, Optional, Set

from .paths import ROOT

# program -> Debian package (the package that owns the program's path)
PROGRAMS: Dict[str, str] = {
    "gcc": "gcc", "g++": "g++", "cc": "gcc", "c++": "g++", "clang": "clang", "make": "make",
    "pkg-config": "pkg-config", "cppcheck": "cppcheck", "valgrind": "valgrind",
    "arm-none-eabi-gcc": "gcc-arm-none-eabi", "arm-none-eabi-nm": "binutils-arm-none-eabi",
    "arm-none-eabi-objcopy": "binutils-arm-none-eabi", "arm-none-eabi-objdump": "binutils-arm-none-eabi",
    "arm-none-eabi-readelf": "binutils-arm-none-eabi", "arm-none-eabi-size": "binutils-arm-none-eabi",
    "riscv64-unknown-elf-gcc": "gcc-riscv64-unknown-elf", "riscv64-unknown-elf-nm": "binutils-riscv64-unknown-elf",
    "riscv64-unknown-elf-objcopy": "binutils-riscv64-unknown-elf",
    "riscv64-unknown-elf-objdump": "binutils-riscv64-unknown-elf",
    "riscv64-unknown-elf-readelf": "binutils-riscv64-unknown-elf",
    "riscv64-unknown-elf-size": "binutils-riscv64-unknown-elf",
    "cmake": "cmake", "ninja": "ninja-build",
    "qemu-system-arm": "qemu-system-arm", "qemu-system-riscv32": "qemu-system-misc",
    "qemu-system-x86_64": "qemu-system-x86", "kvm": "qemu-system-x86",
    "busybox": "busybox-static", "ip": "iproute2", "zstd": "zstd", "git": "git", "lscpu": "util-linux",
    "apt-get": "apt", "apt-cache": "apt", "dpkg-deb": "dpkg", "dpkg-query": "dpkg", "dpkg": "dpkg",
    "ldd": "libc-bin", "sh": "dash", "true": "coreutils", "env": "coreutils",
    # pytest-xdist reports each worker's platform, and Python's platform module asks uname
    "uname": "coreutils",
}

# The project's own interpreter and tools (the .venv), and what the tests build.
_LOCAL = (ROOT,)


def apt_packages(makefile: Path = ROOT / "Makefile") -> List[str]:
    """The APT_PACKAGES of the Makefile (continuation lines joined)."""
    text = makefile.read_text().replace("\\\n", " ")
    m = re.search(r"^APT_PACKAGES\s*:?=\s*(.*)$", text, re.M)
    return m.group(1).split() if m else []


def program_name(argv0) -> str:
    return os.path.basename(os.fsdecode(argv0))


def external(argv0) -> Optional[str]:
    """The program's name if it is an external program (not the project's interpreter, a
    venv tool or something the tests built), else None."""
    text = os.fsdecode(argv0)
    path = text if os.sep in text else shutil.which(text)
    if path is None:
        return program_name(text)          # not installed: certainly external
    real = os.path.realpath(path)
    if os.path.realpath(sys.executable) == real or Path(path).resolve() == Path(sys.executable).resolve():
        return None
    for local in _LOCAL:
        if str(Path(path).absolute()).startswith(str(local)) or real.startswith(str(local)):
            return None
    if str(Path(path).absolute()).startswith(("/tmp/", "/var/tmp/")):
        return None                        # a test's own build
    return program_name(text)


def unlisted(programs: Iterable[str]) -> Set[str]:
    return {p for p in programs if p not in PROGRAMS}
