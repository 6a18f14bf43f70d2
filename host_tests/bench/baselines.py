"""The hand-written baselines of host_tests/bench/c (plain loops, hand-vectorised lock-step
kernel) as Python objects with the generated controllers' `decide` interface, so
harness.equivalence.compare scores their decisions against the double reference.

    b = Baseline("plain_vanderpol", ncand=11)            # built with bench.speedrun.BENCH_FLAGS
    out = b.decide(X, R, UP)                              # u, index, status, cost, violation
"""
from __future__ import annotations

import ctypes
from typing import Sequence

import numpy as np

from mptsc_gen.host import decide_batch

from harness.build import cached_build
from harness.paths import EXAMPLES

from .speedrun import BASELINE_SOURCE, BENCH_FLAGS, C_DIR, STRICT

PLANT_OF = {"plain_vanderpol": "vanderpol", "plain_ecp220": "ecp220", "lockstep_vanderpol": "vanderpol"}

_dbl_p = ctypes.POINTER(ctypes.c_double)
_i32_p = ctypes.POINTER(ctypes.c_int32)


def build_baseline(prefix: str, ncand: int, flags: Sequence[str] = BENCH_FLAGS):
    """Shared library of one baseline + the batch shim, strict warnings as errors."""
    if prefix not in BASELINE_SOURCE:
        raise ValueError(f"unknown baseline {prefix!r}; known: {', '.join(BASELINE_SOURCE)}")
    return cached_build(
        "baselines", {}, [C_DIR / BASELINE_SOURCE[prefix], C_DIR / "baseline_batch.c"],
        [*STRICT, *flags, "-fPIC", "-shared", f"-DBASELINE={prefix}", f"-DBASELINE_NCAND={ncand}", "-lm"],
        "gcc", f"lib{prefix}_{ncand}.so", extra_inputs=[C_DIR / "baselines.h", C_DIR / "plain_mptsc.h"])


class Baseline:
    def __init__(self, prefix: str, ncand: int, flags: Sequence[str] = BENCH_FLAGS):
        from mptsc_gen.host import resolve_spec
        self.prefix = prefix
        self.library = build_baseline(prefix, ncand, flags)
        self._lib = ctypes.CDLL(str(self.library))
        self._batch = getattr(self._lib, f"{prefix}_batch")
        self._batch.restype = None
        self._batch.argtypes = [ctypes.c_int32, _dbl_p, _dbl_p, _dbl_p, _dbl_p, _i32_p, _i32_p, _dbl_p, _dbl_p]
        nc = getattr(self._lib, f"{prefix}_batch_ncand")
        nc.restype = ctypes.c_int32
        self.ncand = int(nc())
        if self.ncand != ncand:
            raise RuntimeError(f"{self.library} was built for {self.ncand} candidates, not {ncand}")
        self.spec = resolve_spec(EXAMPLES / f"{PLANT_OF[prefix]}.yaml", None, {"candidates.count": ncand})

    def lanes(self) -> int:
        """SIMD lanes per register of the lock-step kernel (1 = portable build)."""
        f = getattr(self._lib, f"{self.prefix}_lanes")
        f.restype = ctypes.c_int32
        return int(f())

    def sequence(self, X, R, u_prev0: float = 0.0) -> dict:
        """Steps of one controller in order; u, status and u_prev after each."""
        f = getattr(self._lib, f"{self.prefix}_sequence")
        f.restype = None
        f.argtypes = [ctypes.c_int32, _dbl_p, _dbl_p, ctypes.c_double, _dbl_p, _i32_p, _dbl_p]
        X = np.ascontiguousarray(X, np.float64)
        R = np.ascontiguousarray(R, np.float64)
        n = X.shape[0]
        out = {"u": np.zeros(n), "status": np.zeros(n, np.int32), "u_prev": np.zeros(n)}
        p = lambda a, t: a.ctypes.data_as(t)  # noqa: E731
        f(n, p(X, _dbl_p), p(R, _dbl_p), float(u_prev0), p(out["u"], _dbl_p), p(out["status"], _i32_p),
          p(out["u_prev"], _dbl_p))
        return out

    def decide(self, X, R, UP) -> dict:
        return decide_batch(self._batch, X, R, UP)
