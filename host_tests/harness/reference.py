"""The double-precision MPTSC (host_tests/reference, C++17 + Eigen), a second
implementation of the algorithm, loaded through ctypes. Built per plant from the model
header of harness/independent.py, the references' own front end: the plant file is the
only thing it shares with the generator (docs/design.md, The double reference).

Inputs: with one input every input-shaped value is a float (u, u_prev, alpha) and a batch
of them has shape (n,), as before several inputs existed; with m > 1 they are NumPy
vectors of m and batches have shape (n, m).
"""
from __future__ import annotations

import ctypes
from pathlib import Path
from typing import Optional, Sequence, Tuple, Union

import numpy as np

from mptsc_gen.errors import SpecError
from mptsc_gen.host import resolve_spec
from mptsc_gen.spec import Spec

from . import independent
from .build import cached_build, eigen_cflags
from .paths import HOST_TESTS

REFERENCE_DIR = HOST_TESTS / "reference"
REFERENCE_HEADERS = [REFERENCE_DIR / "mptsc_reference.hpp", REFERENCE_DIR / "integrators.hpp"]
MODEL_DEFINES = [f'-DMPTSC_MODEL_HEADER="{independent.HEADER}"', f"-DMPTSC_MODEL={independent.MODEL_CLASS}"]
OK, BAD_INPUT = 0, 2       # what set_params returns: accepted, refused (nothing changed)
_dbl_p = ctypes.POINTER(ctypes.c_double)
_i32_p = ctypes.POINTER(ctypes.c_int32)
_h = ctypes.c_void_p


def generator_spec(plant, overrides=None) -> Spec:
    """The generator's Spec of a plant file, for what the harness takes from it besides
    the model (random rows, state ranges, the simulation scenario)."""
    return resolve_spec(plant, None, overrides)


def independent_plant(plant, overrides=None) -> independent.Plant:
    if isinstance(plant, Spec):
        raise TypeError("the references read the plant file themselves: pass its path, not a Spec")
    return independent.read_plant(Path(plant), overrides)


def harness_spec(plant, overrides, model: independent.Plant) -> Union[Spec, independent.Plant]:
    """What the harness reads the scenario, ranges and boxes from: the generator's Spec,
    or, for a file that uses what the generator does not read yet (several inputs,
    run-time parameters, ...), the front end's Plant, which has the fields the harness
    reads (states, inputs, sample_time, n_p, simulation)."""
    try:
        return generator_spec(plant, overrides)
    except SpecError:
        return model


def build_reference(plant: independent.Plant, flags: Sequence[str] = ("-O2",), kind: str = "reference") -> Path:
    return cached_build(
        kind, independent.model_files(plant), [REFERENCE_DIR / "reference_capi.cpp"],
        ["-std=c++17", *flags, "-fPIC", "-shared", "-Wall", "-Wextra", "-I", str(REFERENCE_DIR), *eigen_cflags(),
         *MODEL_DEFINES],
        "g++", f"libref_{plant.name}.so", extra_inputs=REFERENCE_HEADERS)


def as_rows(a, n: int, width: int, what: str) -> np.ndarray:
    """A contiguous (n, width) float64 array from rows of shape (n,) (width 1) or (n, width)."""
    a = np.ascontiguousarray(a, np.float64)
    if a.shape == (n,) and width == 1:
        return a.reshape(n, 1)
    if a.shape != (n, width):
        raise ValueError(f"{what}: expected shape ({n}, {width})" + (f" or ({n},)" if width == 1 else "")
                         + f", found {a.shape}")
    return a


class Reference:
    """Double-precision reference controller plus the simulation plant (one sample of the
    plant file's integrator). `plant` is the model it runs (harness.independent); `spec`
    is the generator's reading of the same file, for the harness only (or the Plant when
    the generator refuses the file, see harness_spec)."""

    def __init__(self, plant, scalar: Optional[str] = None, overrides=None):
        self.plant = independent_plant(plant, overrides)
        self.spec = harness_spec(plant, overrides, self.plant)
        self.library = build_reference(self.plant)
        lib = ctypes.CDLL(str(self.library))
        self._lib = lib
        d, i32, v = ctypes.c_double, ctypes.c_int32, None
        sigs = {
            "ref_dims": (i32, [i32]),
            "ref_new": (_h, []),
            "ref_free": (v, [_h]),
            "ref_reset": (v, [_h]),
            "ref_set_u_prev": (v, [_h, _dbl_p]),
            "ref_u_prev": (v, [_h, _dbl_p]),
            "ref_set_alpha": (v, [_h, _dbl_p]),
            "ref_alpha": (v, [_h, _dbl_p]),
            "ref_index": (i32, [_h]),
            "ref_cost": (d, [_h]),
            "ref_violation": (d, [_h]),
            "ref_set_params": (i32, [_h, _dbl_p]),
            "ref_params": (v, [_h, _dbl_p]),
            "ref_step": (i32, [_h, _dbl_p, _dbl_p, _dbl_p]),
            "ref_step_timed": (i32, [_h, _dbl_p, _dbl_p, _dbl_p, _dbl_p]),
            "ref_grid": (v, [i32, d, d, i32, i32, _dbl_p]),
            "ref_candidates": (v, [_dbl_p, _dbl_p, _dbl_p]),
            "ref_evaluate": (v, [_h, _dbl_p, _dbl_p, _dbl_p, _dbl_p, _dbl_p, _dbl_p, _i32_p]),
            "ref_trajectory": (v, [_h, _dbl_p, _dbl_p, _dbl_p, _dbl_p]),
            "ref_plant_step": (v, [_h, _dbl_p, _dbl_p, _dbl_p]),
            "ref_f": (v, [_h, _dbl_p, _dbl_p, _dbl_p]),
            "ref_jacobians": (v, [_h, _dbl_p, _dbl_p, _dbl_p, _dbl_p]),
            "ref_batch": (v, [_h, i32, _dbl_p, _dbl_p, _dbl_p, _dbl_p, _dbl_p, _i32_p, _i32_p, _dbl_p, _dbl_p]),
            "ref_evaluate_batch": (v, [_h, i32, _dbl_p, _dbl_p, _dbl_p, _dbl_p, _dbl_p, _dbl_p, _i32_p]),
        }
        sigs.update({"ref_set_estimator": (v, [_h, i32, _dbl_p, _dbl_p, _dbl_p]),
                     "ref_x_pred": (i32, [_h, _dbl_p]), "ref_set_x_pred": (v, [_h, _dbl_p])})
        for name, (res, args) in sigs.items():
            fn = getattr(lib, name)
            fn.restype, fn.argtypes = res, args
        (self.nx, self.nu, self.ncand, self.n_p, self.npar, self.refine,
         self.ncand_total) = (lib.ref_dims(k) for k in range(7))
        self.nd = 0 if self.plant.disturbance is None else self.plant.disturbance.nd
        self._h = _h(lib.ref_new())
        if self.nd:
            dm = self.plant.disturbance
            arr = lambda v: np.ascontiguousarray(v, np.float64)  # noqa: E731
            self._est = (arr(dm.gain).ravel(), arr(dm.low), arr(dm.high))
            lib.ref_set_estimator(self._h, self.nd, *(a.ctypes.data_as(_dbl_p) for a in self._est))
        self._x = (ctypes.c_double * self.nx)()
        self._r = (ctypes.c_double * self.nx)()
        self._o = (ctypes.c_double * self.nx)()
        self._u = (ctypes.c_double * self.nu)()
        self._up = (ctypes.c_double * self.nu)()

    def __del__(self):
        try:
            self._lib.ref_free(self._h)
        except Exception:
            pass

    def _set(self, buf, v):
        for k in range(self.nx):
            buf[k] = float(v[k])

    def _vec(self, v, what: str = "u") -> np.ndarray:
        """An input-shaped value as nu doubles (a float for one input)."""
        a = np.atleast_1d(np.asarray(v, np.float64)).ravel()
        if a.shape != (self.nu,):
            raise ValueError(f"{what}: expected {self.nu} value(s), found {np.shape(v)}")
        return np.ascontiguousarray(a)

    def _out(self, a: np.ndarray):
        """An input-shaped result: a float for one input, a vector for several."""
        return float(a[0]) if self.nu == 1 else np.array(a, dtype=np.float64)

    def _load_u(self, buf, v, what="u"):
        for j, value in enumerate(self._vec(v, what)):
            buf[j] = value

    # -- the disturbance estimator (the last nd run-time parameters)
    @property
    def d_hat(self) -> list:
        return list(self.params[self.npar - self.nd:]) if self.nd else []

    @d_hat.setter
    def d_hat(self, d) -> None:
        p = self.params
        p[self.npar - self.nd:] = d
        if self.set_params(p) != OK:
            raise ValueError(f"d_hat {list(d)} outside its range")

    @property
    def x_pred(self):
        out = (ctypes.c_double * self.nx)()
        flag = self._lib.ref_x_pred(self._h, out)
        return list(out), bool(flag)

    @x_pred.setter
    def x_pred(self, x) -> None:
        buf = (ctypes.c_double * self.nx)(*[float(v) for v in x])
        self._lib.ref_set_x_pred(self._h, buf)

    # -- controller
    def reset(self):
        """u_prev = initial, alpha = slope, run-time parameters = their values."""
        self._lib.ref_reset(self._h)

    def step(self, x, r) -> Tuple[Union[float, np.ndarray], int]:
        self._set(self._x, x)
        self._set(self._r, r)
        st = self._lib.ref_step(self._h, self._x, self._r, self._u)
        return self._out(np.array(self._u)), int(st)

    def step_timed(self, x, r) -> Tuple[Union[float, np.ndarray], int, float]:
        """As step(), plus the duration of the C++ step alone in nanoseconds."""
        self._set(self._x, x)
        self._set(self._r, r)
        ns = ctypes.c_double()
        st = self._lib.ref_step_timed(self._h, self._x, self._r, self._u, ctypes.byref(ns))
        return self._out(np.array(self._u)), int(st), ns.value

    @property
    def u_prev(self):
        self._lib.ref_u_prev(self._h, self._up)
        return self._out(np.array(self._up))

    @u_prev.setter
    def u_prev(self, v):
        self._load_u(self._up, v, "u_prev")
        self._lib.ref_set_u_prev(self._h, self._up)

    @property
    def alpha(self):
        out = (ctypes.c_double * self.nu)()
        self._lib.ref_alpha(self._h, out)
        return self._out(np.array(out))

    def set_alpha(self, a):
        buf = (ctypes.c_double * self.nu)()
        self._load_u(buf, a, "alpha")
        self._lib.ref_set_alpha(self._h, buf)

    @property
    def params(self) -> np.ndarray:
        """The run-time parameters now in force (declaration order)."""
        out = np.zeros(self.npar)
        self._lib.ref_params(self._h, out.ctypes.data_as(_dbl_p))
        return out

    def set_params(self, p) -> int:
        """OK (0), or BAD_INPUT (2) when a value is non-finite or outside its range: then
        the whole call is refused and the old values stay."""
        a = np.ascontiguousarray(np.atleast_1d(np.asarray(p, np.float64)).ravel())
        if a.shape != (self.npar,):
            raise ValueError(f"set_params: expected {self.npar} value(s), found {np.shape(p)}")
        return int(self._lib.ref_set_params(self._h, a.ctypes.data_as(_dbl_p)))

    @property
    def index(self) -> int:
        return self._lib.ref_index(self._h)

    @property
    def cost(self) -> float:
        return self._lib.ref_cost(self._h)

    @property
    def violation(self) -> float:
        return self._lib.ref_violation(self._h)

    def grid(self, j: int, u_prev: float, alpha: Optional[float] = None, n: Optional[int] = None,
             adaptive: Optional[bool] = None) -> list:
        """Input j's 1-D grid (its own count and kind unless n, adaptive say otherwise)."""
        box = self.plant.inputs[j]
        alpha = box.slope if alpha is None else alpha
        n = box.count if n is None else n
        adaptive = box.adaptive if adaptive is None else adaptive
        out = (ctypes.c_double * n)()
        self._lib.ref_grid(j, float(u_prev), float(alpha), n, int(adaptive), out)
        return list(out)

    def candidates(self, u_prev, alpha=None, n: Optional[int] = None, adaptive: Optional[bool] = None):
        """The set before refinement for (u_prev, alpha): with one input a list of N floats
        (n and adaptive may replace the plant's grid, as before several inputs existed),
        otherwise an (N, m) array. alpha defaults to the plant's slopes."""
        if self.nu == 1:
            return self.grid(0, float(np.asarray(u_prev).ravel()[0]),
                             None if alpha is None else float(np.asarray(alpha).ravel()[0]), n, adaptive)
        if n is not None or adaptive is not None:
            raise ValueError("n and adaptive replace the grid of a one-input plant; set inputs.<u>.candidates instead")
        up = self._vec(u_prev, "u_prev")
        al = self._vec([i.slope for i in self.plant.inputs] if alpha is None else alpha, "alpha")
        out = np.zeros((self.ncand, self.nu))
        self._lib.ref_candidates(up.ctypes.data_as(_dbl_p), al.ctypes.data_as(_dbl_p), out.ctypes.data_as(_dbl_p))
        return out

    # -- scoring and plant
    def evaluate(self, x, r, u, u_prev=None) -> Tuple[float, float, bool]:
        """J, the reported V and finiteness of one input; u_prev (the move cost's)
        defaults to the controller's; the controller's run-time parameters."""
        self._set(self._x, x)
        self._set(self._r, r)
        uu = self._vec(u)
        up = self._vec(self.u_prev if u_prev is None else u_prev, "u_prev")
        j, v, f = ctypes.c_double(), ctypes.c_double(), ctypes.c_int32()
        self._lib.ref_evaluate(self._h, self._x, self._r, uu.ctypes.data_as(_dbl_p), up.ctypes.data_as(_dbl_p),
                               ctypes.byref(j), ctypes.byref(v), ctypes.byref(f))
        return j.value, v.value, bool(f.value)

    def feasible(self, violation: float) -> bool:
        """Whether a reported violation belongs to a feasible candidate (V_hard = 0)."""
        return self.plant.all_soft or violation == 0.0

    def trajectory(self, x, r, u) -> np.ndarray:
        self._set(self._x, x)
        self._set(self._r, r)
        uu = self._vec(u)
        out = np.zeros((self.n_p + 1, self.nx))
        self._lib.ref_trajectory(self._h, self._x, self._r, uu.ctypes.data_as(_dbl_p), out.ctypes.data_as(_dbl_p))
        return out

    def plant_step(self, x, u) -> list:
        """One sample of the plant under this object's run-time parameters."""
        self._set(self._x, x)
        uu = self._vec(u)
        self._lib.ref_plant_step(self._h, self._x, uu.ctypes.data_as(_dbl_p), self._o)
        return list(self._o)

    def f(self, x, u) -> list:
        self._set(self._x, x)
        uu = self._vec(u)
        self._lib.ref_f(self._h, self._x, uu.ctypes.data_as(_dbl_p), self._o)
        return list(self._o)

    def jacobians(self, x, u):
        """(df/dx, df/du) of the model at (x, u): df/du has shape (nx,) for one input,
        (nx, m) otherwise."""
        self._set(self._x, x)
        uu = self._vec(u)
        a = np.zeros(self.nx * self.nx)
        b = np.zeros(self.nx * self.nu)
        self._lib.ref_jacobians(self._h, self._x, uu.ctypes.data_as(_dbl_p), a.ctypes.data_as(_dbl_p),
                                b.ctypes.data_as(_dbl_p))
        return a.reshape(self.nx, self.nx), (b if self.nu == 1 else b.reshape(self.nx, self.nu))

    def _u_shaped(self, a: np.ndarray) -> np.ndarray:
        return a.reshape(-1) if self.nu == 1 else a

    def decide(self, X, R, UP, P=None) -> dict:
        """Open-loop decisions, each row from a fresh controller with u_prev UP[k] and the
        run-time parameters P[k] (default: this controller's): u, index, status, cost,
        violation; u has UP's shape."""
        X = np.ascontiguousarray(X, np.float64)
        R = np.ascontiguousarray(R, np.float64)
        n = X.shape[0]
        UP = as_rows(UP, n, self.nu, "UP")
        Pp = None if P is None else as_rows(P, n, self.npar, "P").ctypes.data_as(_dbl_p)
        U = np.zeros((n, self.nu))
        out = {"index": np.zeros(n, np.int32), "status": np.zeros(n, np.int32), "cost": np.zeros(n),
               "violation": np.zeros(n)}
        c = lambda a, t: a.ctypes.data_as(t)  # noqa: E731
        self._lib.ref_batch(self._h, n, c(X, _dbl_p), c(R, _dbl_p), c(UP, _dbl_p), Pp, c(U, _dbl_p),
                            c(out["index"], _i32_p), c(out["status"], _i32_p), c(out["cost"], _dbl_p),
                            c(out["violation"], _dbl_p))
        out["u"] = self._u_shaped(U)
        return out

    def evaluate_batch(self, X, R, U, UP=None) -> dict:
        """J, V, finite of many (x, r, u) rows under this controller's run-time
        parameters; UP, the move cost's u_prev per row, defaults to the controller's."""
        X = np.ascontiguousarray(X, np.float64)
        R = np.ascontiguousarray(R, np.float64)
        n = X.shape[0]
        U = as_rows(U, n, self.nu, "U")
        if UP is None:
            UP = np.repeat(self._vec(self.u_prev, "u_prev")[None, :], n, 0)
        UP = as_rows(UP, n, self.nu, "UP")
        out = {"cost": np.zeros(n), "violation": np.zeros(n), "finite": np.zeros(n, np.int32)}
        p = lambda a, t: a.ctypes.data_as(t)  # noqa: E731
        self._lib.ref_evaluate_batch(self._h, n, p(X, _dbl_p), p(R, _dbl_p), p(U, _dbl_p), p(UP, _dbl_p),
                                     p(out["cost"], _dbl_p), p(out["violation"], _dbl_p), p(out["finite"], _i32_p))
        return out
