"""Build the generated C for this machine and drive it from Python (ctypes).

    ctl = mptsc_gen.host.load("examples/vanderpol.yaml", scalar="float")
    u, status = ctl.step(x, r)

The generated controller and a small double-precision shim are compiled into a shared
library, cached by the hash of the generated text and the compiler command, so a
second load is instant. Beside the pipeline: the pipeline never imports this module.
"""
from __future__ import annotations

import ctypes
import hashlib
import os
import shlex
import subprocess
import tempfile
from pathlib import Path
from typing import Any, Dict, Mapping, Optional, Sequence, Tuple, Union

from .errors import MptscError
from .files import write_atomically
from .generate import GenerateOptions, generate
from .spec import Spec, load_spec

DEFAULT_CFLAGS = ("-std=c99", "-O2", "-fPIC", "-Wall", "-Wextra")

_dbl_p = ctypes.POINTER(ctypes.c_double)
_i32_p = ctypes.POINTER(ctypes.c_int32)


class BuildError(MptscError):
    pass


def cache_dir() -> Path:
    env = os.environ.get("MPTSC_HOST_CACHE")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "mptsc-gen" / "host"


def resolve_spec(plant: Union[str, os.PathLike, Spec], scalar: Optional[str] = None,
                 overrides: Optional[Mapping[str, Any]] = None) -> Spec:
    over = dict(overrides or {})
    if scalar:
        over["codegen.scalar"] = scalar
    if isinstance(plant, Spec):
        if over:
            raise ValueError("overrides need a plant file path (they are validated with the file)")
        return plant
    return load_spec(plant, over)


def build(spec: Spec, cflags: Sequence[str] = DEFAULT_CFLAGS, compiler: str = None,
          extra_sources: Mapping[str, str] = None, directory: Path = None) -> Tuple[Path, Dict[str, str]]:
    """Generate and compile; returns (shared library path, generated files)."""
    compiler = compiler or os.environ.get("CC", "cc")
    files = generate(spec, GenerateOptions(host_shim=True))
    files.update(extra_sources or {})
    h = hashlib.sha256()
    for name, text in sorted(files.items()):
        h.update(name.encode() + b"\0" + text.encode() + b"\0")
    h.update(" ".join([compiler, *cflags]).encode())
    key = h.hexdigest()[:16]
    out = Path(directory) if directory else cache_dir() / f"{spec.name}-{spec.codegen.scalar}-{key}"
    lib = out / f"lib{spec.name}_host.so"
    if lib.exists():
        return lib, files
    out.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        write_atomically(out / name, text)
    sources = [str(out / n) for n in files if n.endswith(".c")]
    # compile to a private name, then rename: parallel test workers share the cache
    fd, tmp = tempfile.mkstemp(dir=out, suffix=".so")
    os.close(fd)
    cmd = [compiler, *cflags, "-shared", "-o", tmp, *sources, "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        os.unlink(tmp)
        raise BuildError(f"compiling the generated code failed:\n  {shlex.join(cmd)}\n{proc.stderr}")
    os.replace(tmp, lib)
    return lib, files


def decide_batch(fn, X, R, UP, nu: int = 1) -> dict:
    """Call a C batch entry point `fn(n, X, R, UP, U, index, status, cost, violation)` (the
    layout of <name>_host_batch, the reference's ref_batch and the bench baselines) on
    numpy rows; returns the outputs as arrays. With nu inputs UP and u are (n, nu); one
    input keeps them (n,)."""
    import numpy as np
    X = np.ascontiguousarray(X, dtype=np.float64)
    R = np.ascontiguousarray(R, dtype=np.float64)
    UP = np.ascontiguousarray(UP, dtype=np.float64)
    n = X.shape[0]
    if UP.size != n * nu:
        raise ValueError(f"UP needs {nu} value(s) per row")
    out = {"u": np.zeros((n, nu) if nu > 1 else n), "index": np.zeros(n, np.int32), "status": np.zeros(n, np.int32),
           "cost": np.zeros(n), "violation": np.zeros(n)}
    c = lambda a, t: a.ctypes.data_as(t)  # noqa: E731
    fn(n, c(X, _dbl_p), c(R, _dbl_p), c(UP, _dbl_p), c(out["u"], _dbl_p), c(out["index"], _i32_p),
       c(out["status"], _i32_p), c(out["cost"], _dbl_p), c(out["violation"], _dbl_p))
    return out


class HostController:
    """One generated controller instance, loaded into this process."""

    def __init__(self, spec: Spec, library: Path, files: Dict[str, str]):
        self.spec = spec
        self.library = library
        self.files = files
        self.directory = library.parent
        self._lib = ctypes.CDLL(str(library))
        p = spec.name
        self._fn = {}
        sig = {
            "ctl_size": (ctypes.c_size_t, []),
            "dims": (ctypes.c_int32, [ctypes.c_int32]),
            "init": (None, [ctypes.c_void_p]),
            "set_u_prev": (None, [ctypes.c_void_p, _dbl_p]),
            "u_prev": (None, [ctypes.c_void_p, _dbl_p]),
            "set_alpha": (None, [ctypes.c_void_p, _dbl_p]),
            "index": (ctypes.c_int32, [ctypes.c_void_p]),
            "cost": (ctypes.c_double, [ctypes.c_void_p]),
            "violation": (ctypes.c_double, [ctypes.c_void_p]),
            "step": (ctypes.c_int32, [ctypes.c_void_p, _dbl_p, _dbl_p, _dbl_p]),
            "step_timed": (ctypes.c_int32, [ctypes.c_void_p, _dbl_p, _dbl_p, _dbl_p, _dbl_p]),
            "batch": (None, [ctypes.c_int32, _dbl_p, _dbl_p, _dbl_p, _dbl_p, _i32_p, _i32_p, _dbl_p, _dbl_p]),
            "candidates": (None, [ctypes.c_void_p, _dbl_p]),
            "saturations": (ctypes.c_int64, []),
            "limits": (ctypes.c_int64, []),
            "limited": (ctypes.c_int32, [ctypes.c_void_p]),
        }
        for name, (res, args) in sig.items():
            f = getattr(self._lib, f"{p}_host_{name}")
            f.restype, f.argtypes = res, args
            self._fn[name] = f
        self.nx, self.nu, self.ncand, self.n_p, self.nrollouts, self.npar = (self._fn["dims"](k) for k in range(6))
        for name, (res, args) in {"set_params": (ctypes.c_int32, [ctypes.c_void_p, _dbl_p]),
                                  "params": (None, [ctypes.c_void_p, _dbl_p]),
                                  "batch_params": (None, [ctypes.c_int32, _dbl_p, _dbl_p, _dbl_p, _dbl_p, _dbl_p,
                                                          _i32_p, _i32_p, _dbl_p, _dbl_p])}.items():
            if self.npar:
                f = getattr(self._lib, f"{p}_host_{name}")
                f.restype, f.argtypes = res, args
                self._fn[name] = f
        nd_fn = getattr(self._lib, f"{p}_host_nd")
        nd_fn.restype, nd_fn.argtypes = ctypes.c_int32, []
        self.nd = int(nd_fn())
        if self.nd:
            for name, (res, args) in {
                    "d_hat": (None, [ctypes.c_void_p, _dbl_p]),
                    "set_d_hat": (None, [ctypes.c_void_p, _dbl_p]),
                    "x_pred": (None, [ctypes.c_void_p, _dbl_p, _i32_p]),
                    "set_x_pred": (None, [ctypes.c_void_p, _dbl_p]),
                    "batch_d": (None, [ctypes.c_int32, _dbl_p, _dbl_p, _dbl_p, _dbl_p, _dbl_p, _i32_p, _i32_p,
                                       _dbl_p, _dbl_p])}.items():
                f = getattr(self._lib, f"{p}_host_{name}")
                f.restype, f.argtypes = res, args
                self._fn[name] = f
        self.refine = (self.nrollouts - self.ncand) // (2 * self.nu)
        self._ctl = ctypes.create_string_buffer(self._fn["ctl_size"]())
        self._x = (ctypes.c_double * self.nx)()
        self._r = (ctypes.c_double * self.nx)()
        self._u = (ctypes.c_double * self.nu)()
        self._ns = ctypes.c_double()
        self.reset()

    @property
    def scalar(self) -> str:
        return self.spec.codegen.scalar

    def reset(self) -> None:
        self._fn["init"](self._ctl)

    def _load(self, x, r):
        if len(x) != self.nx or len(r) != self.nx:
            raise ValueError(f"x and r need {self.nx} values each")
        for k in range(self.nx):
            self._x[k] = float(x[k])
            self._r[k] = float(r[k])

    def _inputs(self, buf):
        """A float for one input, a vector for several (what step() and u_prev return)."""
        if self.nu == 1:
            return buf[0]
        import numpy as np
        return np.array(buf[:self.nu])

    def _vector(self, value) -> "ctypes.Array":
        values = [value] if self.nu == 1 and not hasattr(value, "__len__") else list(value)
        if len(values) != self.nu:
            raise ValueError(f"{self.spec.name} has {self.nu} input(s)")
        return (ctypes.c_double * self.nu)(*map(float, values))

    def step(self, x: Sequence[float], r: Sequence[float]):
        """One control step; returns (u, status), u a float for one input and a vector
        for several. u_prev advances as in the C code."""
        self._load(x, r)
        status = self._fn["step"](self._ctl, self._x, self._r, self._u)
        return self._inputs(self._u), int(status)

    def step_timed(self, x, r):
        """As step(), plus the duration of the C step alone in nanoseconds."""
        self._load(x, r)
        status = self._fn["step_timed"](self._ctl, self._x, self._r, self._u, ctypes.byref(self._ns))
        return self._inputs(self._u), int(status), self._ns.value

    @property
    def u_prev(self):
        out = (ctypes.c_double * self.nu)()
        self._fn["u_prev"](self._ctl, out)
        return self._inputs(out)

    @u_prev.setter
    def u_prev(self, value) -> None:
        self._fn["set_u_prev"](self._ctl, self._vector(value))

    def set_alpha(self, value) -> None:
        """The adaptive grids' slope: a number (one input) or one per input."""
        self._fn["set_alpha"](self._ctl, self._vector(value))

    def set_params(self, p: Sequence[float]) -> int:
        """Replace the run-time parameters (declaration order): 0 (MPTSC_OK), or 2
        (MPTSC_BAD_INPUT: a value not finite or outside its range; nothing changed)."""
        values = list(p)
        if len(values) != self.npar:
            raise ValueError(f"{self.spec.name} has {self.npar} run-time parameter(s)")
        if not self.npar:
            return 0
        return int(self._fn["set_params"](self._ctl, (ctypes.c_double * self.npar)(*map(float, values))))

    @property
    def params(self) -> Tuple[float, ...]:
        """The run-time parameters in force (their defaults after reset)."""
        if not self.npar:
            return ()
        out = (ctypes.c_double * self.npar)()
        self._fn["params"](self._ctl, out)
        return tuple(out)

    @property
    def index(self) -> int:
        return self._fn["index"](self._ctl)

    @property
    def cost(self) -> float:
        return self._fn["cost"](self._ctl)

    @property
    def violation(self) -> float:
        return self._fn["violation"](self._ctl)

    @property
    def limited(self) -> int:
        """Fixed point: how many of the last step's measurements and references lay outside
        their boxes and were limited (0 for float and double)."""
        return int(self._fn["limited"](self._ctl))

    def saturations(self) -> int:
        """Fixed point built with -DMPTSC_FIXED_COUNT_SATURATION: clamps so far; else -1."""
        return int(self._fn["saturations"]())

    def limits(self) -> int:
        """Fixed point built with -DMPTSC_FIXED_COUNT_SATURATION: states limited to their
        boxes so far; else -1."""
        return int(self._fn["limits"]())

    def candidates(self):
        """The candidates the next step tries: numbers (one input) or tuples (several)."""
        out = (ctypes.c_double * (self.ncand * self.nu))()
        self._fn["candidates"](self._ctl, out)
        if self.nu == 1:
            return list(out)
        return [tuple(out[k * self.nu:(k + 1) * self.nu]) for k in range(self.ncand)]

    @property
    def d_hat(self):
        """The disturbance estimates (a list of nd floats; empty without a disturbance model)."""
        if not self.nd:
            return []
        out = (ctypes.c_double * self.nd)()
        self._fn["d_hat"](self._ctl, out)
        return list(out)

    @d_hat.setter
    def d_hat(self, value) -> None:
        """Set the estimates; the next step predicts with them and does not update them."""
        self._fn["set_d_hat"](self._ctl, (ctypes.c_double * self.nd)(*[float(v) for v in value]))

    @property
    def x_pred(self):
        """(the model's prediction of the next measurement, whether there is one)."""
        out, flag = (ctypes.c_double * self.nx)(), ctypes.c_int32()
        self._fn["x_pred"](self._ctl, out, ctypes.byref(flag))
        return list(out), bool(flag.value)

    @x_pred.setter
    def x_pred(self, value) -> None:
        self._fn["set_x_pred"](self._ctl, (ctypes.c_double * self.nx)(*[float(v) for v in value]))

    def decide_d(self, X, R, UP, D):
        """decide() with each row's disturbance estimates D (n, nd)."""
        import numpy as np
        D = np.ascontiguousarray(D, dtype=np.float64)
        fn = self._fn["batch_d"]
        return decide_batch(lambda n, x, r, up, *rest: fn(n, x, r, up, D.ctypes.data_as(_dbl_p), *rest),
                            X, R, UP, self.nu)

    def decide(self, X, R, UP, P=None):
        """Open-loop decisions for many rows at once (numpy arrays): each row starts from
        a fresh controller with u_prev = UP[k] (UP and u of shape (n,) for one input,
        (n, nu) for several) and, with run-time parameters, P[k] (default: this
        controller's). Returns dict of u, index, status, cost, violation."""
        if not self.npar:
            if P is not None:
                raise ValueError(f"{self.spec.name} has no run-time parameters")
            return decide_batch(self._fn["batch"], X, R, UP, self.nu)
        import numpy as np
        n = np.asarray(X).shape[0]
        P = np.tile(self.params, (n, 1)) if P is None else np.asarray(P, dtype=np.float64).reshape(n, self.npar)
        P = np.ascontiguousarray(P, dtype=np.float64)
        fn = self._fn["batch_params"]
        return decide_batch(lambda n_, X_, R_, UP_, *rest: fn(n_, X_, R_, UP_, P.ctypes.data_as(_dbl_p), *rest),
                            X, R, UP, self.nu)


def load(plant: Union[str, os.PathLike, Spec], scalar: Optional[str] = None,
         overrides: Optional[Mapping[str, Any]] = None, cflags: Sequence[str] = DEFAULT_CFLAGS,
         compiler: Optional[str] = None) -> HostController:
    """Generate, compile (cached) and load the controller of `plant`.

    overrides: plant fields to change first, e.g. {"candidates.count": 25, "codegen.unroll": "none"}.
    """
    spec = resolve_spec(plant, scalar, overrides)
    lib, files = build(spec, cflags, compiler)
    return HostController(spec, lib, files)
