"""The SymPy symbols of the model, in namespaces that cannot meet.

A user's names never become SymPy symbols: the spec maps state k to `x[k]`, its reference
to `x[k]_ref`, input j to `u[j]` (its previous value to `u[j]_prev`) and parameter k to
`p[k]`. The generator's own temporaries (CSE results, hoisted terms, scaled states) are
named by a letter prefix and a number (`h0`, `t3`, `fq1`). A name with brackets is no identifier, and a temporary has none, so a
user who names a state `h1` can no longer be confused with the generator's `h1` (SymPy
treats symbols of the same name and assumptions as one). Because the symbols are
positional, the symbolic work is the same whatever the user's names: two plants that
differ only in names give the same C apart from the names.

User names come back only where text is made: the view maps these symbols to C locals
(naming.py), and messages print expressions through Spec.display().
"""
from __future__ import annotations

import re
from typing import Iterator

import sympy as sp

_TEMP_PREFIX = re.compile(r"^[a-z]+$")


def state(k: int) -> sp.Symbol:
    return sp.Symbol(f"x[{k}]", real=True)


def reference(k: int) -> sp.Symbol:
    # spelled after its state, so SymPy's canonical order puts x - r as users write it
    return sp.Symbol(f"x[{k}]_ref", real=True)


def input_(k: int) -> sp.Symbol:
    return sp.Symbol(f"u[{k}]", real=True)


def input_prev(k: int) -> sp.Symbol:
    """The u_prev of input k (a move cost's), fixed over a control step."""
    return sp.Symbol(f"u[{k}]_prev", real=True)


def parameter(k: int) -> sp.Symbol:
    return sp.Symbol(f"p[{k}]", real=True)


def disturbance(k: int) -> sp.Symbol:
    """The estimate d_hat of disturbance k: fixed over a control step, like a reference."""
    return sp.Symbol(f"d[{k}]", real=True)


def is_model_symbol(s: sp.Basic) -> bool:
    """A symbol that stands for a user's name (it must be mapped before printing)."""
    return isinstance(s, sp.Symbol) and not isinstance(s, sp.Dummy) and "[" in s.name


def temporary(prefix: str, k: int) -> sp.Symbol:
    """The generator's k-th temporary of a family (`prefix` is lower-case letters)."""
    if not _TEMP_PREFIX.match(prefix):
        raise ValueError(f"temporary prefix {prefix!r} must be lower-case letters")
    return sp.Symbol(f"{prefix}{k}", real=True)


def temporaries(prefix: str) -> Iterator[sp.Symbol]:
    k = 0
    while True:
        yield temporary(prefix, k)
        k += 1
