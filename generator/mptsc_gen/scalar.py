"""The scalar seam: what differs between float, double and 32-bit fixed point.

Every stage asks the plan's Scalar, never compares scalar names: the C types and their
sizes, literals, the candidate clamp, the selection's +inf stand-in, whether values can be
NaN (float and double, whose steps then test for it). The step code itself is in code_ieee.py (float, double)
and code_fixed.py (fixed point); adding a scalar is one class here and one code module.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict

from .cprint import literal


@dataclass(frozen=True)
class Scalar:
    name: str                 # as the plant file writes it (codegen.scalar)
    c_type: str               # real_t: states, references, inputs
    cost_c_type: str          # cost_t
    real_bytes: int
    cost_bytes: int           # cost_t and viol_t
    has_nan: bool             # values can be NaN or infinite: the step tests for them
    suffix: str               # of the runtime's helpers: mptsc_clamp_f, mptsc_lane_max_d
    inf: str                  # the selection's key of a candidate out of the running
    below_all: str            # a real_t below and above every clamped input: "none yet"
                              # (INT32_MIN is an int expression: cast, MISRA C:2012 10.3)
    above_all: str
    # why codegen.fast_math does nothing here ("" where it applies: float and fixed)
    fast_math_note: str = ""

    @property
    def fixed_point(self) -> bool:
        """Integer arithmetic on Q formats (code_fixed.py) rather than IEEE (code_ieee.py)."""
        return not self.has_nan

    def lit(self, value) -> str:
        """A C literal of a real value (float and double; fixed point has per-signal formats)."""
        return literal(value, self.real_bytes == 4)

    def lanes_per_vector(self, vector_bytes: int) -> int:
        return vector_bytes // self.real_bytes


SCALARS: Dict[str, Scalar] = {
    "float": Scalar("float", "float", "float", 4, 4, True, "f", "MPTSC_INF_F", "-MPTSC_INF_F", "MPTSC_INF_F"),
    "double": Scalar("double", "double", "double", 8, 8, True, "d", "MPTSC_INF_D", "-MPTSC_INF_D", "MPTSC_INF_D",
                     "the approximations of mptsc_fastmath.h are float's, and double keeps libm's accuracy"),
    "fixed": Scalar("fixed", "int32_t", "int64_t", 4, 8, False, "q", "INT64_MAX", "(int32_t)INT32_MIN", "INT32_MAX"),
}


def scalar_for(name: str) -> Scalar:
    return SCALARS[name]
