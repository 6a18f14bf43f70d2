"""BENCHMARKS.md as marker-delimited sections: replace one, keep everything else."""
from __future__ import annotations

import re

HEADER = """# Benchmarks

Each section below is written by one module of `host_tests/bench/` and says the command
that reproduces it; `make bench` reruns them all, `make bench BENCH=<name>` one. A section's
numbers come from a single run on the machine it names. Timings are medians and ratios
measured in the same run; the machine may be shared and noisy.
"""


def begin(name: str) -> str:
    return f"<!-- bench:{name}:begin -->"


def end(name: str) -> str:
    return f"<!-- bench:{name}:end -->"


def _check_name(name: str) -> None:
    if not re.fullmatch(r"[a-z0-9][a-z0-9_-]*", name):
        raise ValueError(f"section name {name!r}: lower-case letters, digits, '_' and '-'")


def sections(text: str) -> list:
    """Names of the sections in document order."""
    return re.findall(r"<!-- bench:([a-z0-9_-]+):begin -->", text)


def replace_section(text: str, name: str, body: str) -> str:
    """`text` with section `name` set to `body` (appended at the end if it is new)."""
    _check_name(name)
    block = f"{begin(name)}\n{body.strip()}\n{end(name)}"
    b, e = begin(name), end(name)
    if text.count(b) > 1 or text.count(e) > 1:
        raise ValueError(f"section {name} appears more than once")
    if b in text:
        i = text.index(b)
        if e not in text or text.index(e) < i:
            raise ValueError(f"section {name}: begin marker without an end marker after it")
        j = text.index(e) + len(e)
        return text[:i] + block + text[j:]
    if e in text:
        raise ValueError(f"section {name}: end marker without a begin marker")
    if not text.strip():
        text = HEADER
    return text.rstrip("\n") + "\n\n" + block + "\n"
