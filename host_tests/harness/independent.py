"""The references' own front end: a plant file read, folded and printed without any of the
generator's code (docs/design.md, The double reference).

The double reference (reference/mptsc_reference.hpp), the Ipopt MPC and the SQP MPC take
f, the cost, the constraints, the bounds, the candidate set, the run-time parameters and
the integrator from here. If they took them from the generator (its YAML loader,
expression parser, parameter folding, naming and C printer), a bug there would reach the
controller and its judges alike, and no equivalence test could see it. Here the plant
file is read with PyYAML's safe_load, every expression with SymPy's `parse_expr` over an
explicit dictionary of symbols, and the model is printed with SymPy's own C++17 printer
under names that depend only on positions (s0, s1, ... for states, r0, ... for
references, u or u0, u1, ... for the inputs, up or up0, ... for their previous values, p0,
... for run-time parameters), never on the user's names.

It reads the plant language ahead of the generator (several inputs, product and star
candidate sets, refinement rounds, move costs, per-state soft constraints, run-time
parameters and their simulation schedule; docs/design.md, Algorithm), so its errors are
also the test bench's check of such files: each names the field and what is allowed.

For the project's own, trusted plant files only: `parse_expr` runs Python's eval on the
text. The generator parses untrusted text without eval; this module must not be given
such text.

    plant = read_plant("examples/vanderpol.yaml", {"candidates.grid": "linear"})
    files = model_files(plant)      # {HEADER: C++ text}; the class is MODEL_CLASS
"""
from __future__ import annotations

import copy
import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import sympy as sp
import yaml
from sympy.parsing.sympy_parser import auto_number, auto_symbol, parse_expr, rationalize
from sympy.printing.cxx import CXX17CodePrinter

HEADER = "independent_model.hpp"
NAMESPACE = "independent"
MODEL_CLASS = f"{NAMESPACE}::Model"

INTEGRATORS = ("euler", "rk4")
DEFAULT_INTEGRATOR = "euler"
GRIDS = ("adaptive", "linear")
SETS = ("product", "star")

# The plant language's functions (README, Expressions), as SymPy builds them.
FUNCTIONS: Dict[str, Callable] = {
    "sin": sp.sin, "cos": sp.cos, "tan": sp.tan, "asin": sp.asin, "acos": sp.acos, "atan": sp.atan,
    "atan2": sp.atan2, "sinh": sp.sinh, "cosh": sp.cosh, "tanh": sp.tanh, "exp": sp.exp, "log": sp.log,
    "sqrt": sp.sqrt, "abs": sp.Abs, "Abs": sp.Abs, "sign": sp.sign, "min": sp.Min, "max": sp.Max,
    "pow": sp.Pow,
}
# Function classes a parsed expression may hold (sqrt and pow build Pow), and those its
# derivatives add (of abs, min, max and sign).
_EXPRESSION_FUNCTIONS = (sp.sin, sp.cos, sp.tan, sp.asin, sp.acos, sp.atan, sp.atan2, sp.sinh, sp.cosh, sp.tanh,
                         sp.exp, sp.log, sp.Abs, sp.sign, sp.Min, sp.Max)
_DERIVATIVE_FUNCTIONS = (sp.Heaviside, sp.DiracDelta)
# What auto_symbol, auto_number and rationalize write into the parsed code: a plant name
# spelled like one of these would be looked up instead of them.
_PARSER_NAMES = ("Integer", "Float", "Rational", "Symbol", "Function")

DEFAULT_CANDIDATES = {"count": 11, "grid": "adaptive", "order": 3, "slope": 0.0}
DEFAULT_SET = "product"
HORIZON_TOLERANCE = 1e-9
# Sizes the reference allocates per step; far beyond anything a microcontroller runs, low
# enough that a typo (count: 1e6) is an error rather than an hour of rollouts.
MAX_CANDIDATES = 100_000
MAX_REFINE = 1_000
MAX_ORDER = 64

# The keys this front end reads; anything else in these places is a typo to report.
_TOP_KEYS = ("version", "name", "description", "states", "inputs", "parameters", "dynamics", "integrator",
             "sample_time", "horizon", "cost", "candidates", "constraints", "codegen", "simulation", "disturbance")
_STATE_KEYS = ("min", "max", "range", "soft")
_INPUT_KEYS = ("min", "max", "initial", "safe", "candidates")
_GRID_KEYS = ("count", "grid", "order", "slope")
_CANDIDATE_KEYS = _GRID_KEYS + ("set", "refine")
_PARAMETER_KEYS = ("value", "runtime", "range")
_CONSTRAINT_KEYS = ("mode", "weight")
_COST_KEYS = ("Q", "stage", "terminal")
_SIMULATION_KEYS = ("x0", "u0", "duration", "reference", "parameters", "plant")
_DISTURBANCE_KEYS = ("enter", "range", "gain", "pole", "weights")
DEFAULT_POLE = 0.9


class PlantError(ValueError):
    """The plant file cannot be read by this front end."""


# ---------------------------------------------------------------------------- the plant

@dataclass(frozen=True)
class StateBox:
    index: int
    name: str
    min: Optional[float]
    max: Optional[float]
    range: Optional[Tuple[float, float]] = None
    soft: Optional[float] = None       # states.<s>.soft: this state's own penalty weight

    @property
    def constrained(self) -> bool:
        return self.min is not None or self.max is not None


@dataclass(frozen=True)
class InputBox:
    """One input: its box, first u_prev, safe value and its own 1-D grid (docs/design.md,
    Candidate set)."""
    name: str
    min: float
    max: float
    initial: float
    safe: float
    count: int = DEFAULT_CANDIDATES["count"]
    adaptive: bool = True
    order: int = DEFAULT_CANDIDATES["order"]
    slope: float = DEFAULT_CANDIDATES["slope"]


@dataclass(frozen=True)
class RuntimeParameter:
    """A parameter the controller reads at run time (set_params), not folded."""
    index: int                                  # position in the parameter vector p
    name: str
    value: float                                # default, at reset
    range: Optional[Tuple[float, float]]        # accepted values, inclusive (None: any finite)


@dataclass(frozen=True)
class Simulation:
    """The plant file's scenario, read here for files the generator refuses (until it
    reads them too); the same fields and meaning as the generator's."""
    x0: Tuple[float, ...]
    u0: Union[None, float, Tuple[float, ...]]   # a float for one input, a tuple for several
    duration: float
    reference: Tuple[Tuple[float, Tuple[float, ...]], ...]
    # run-time parameter schedule [[t_start, [p...]], ...]; () without one
    parameters: Tuple[Tuple[float, Tuple[float, ...]], ...] = ()
    parameter_defaults: Tuple[float, ...] = ()
    plant: Optional[Mapping[str, Any]] = None   # simulation.plant: the mismatch (harness.mismatch)

    def reference_at(self, t: float) -> Tuple[float, ...]:
        current = self.reference[0][1]
        for start, r in self.reference:
            if t + 1e-12 >= start:
                current = r
        return current

    def parameters_at(self, t: float) -> Tuple[float, ...]:
        """The run-time parameters in force at t: the last entry started by then, the
        defaults before the first."""
        current = self.parameter_defaults
        for start, p in self.parameters:
            if t + 1e-12 >= start:
                current = p
        return current


@dataclass(frozen=True)
class DisturbanceModel:
    """The estimated constants: the last nd run-time parameters of the model, and the
    estimator's gain (nd x nx) and box."""
    nd: int
    gain: Tuple[Tuple[float, ...], ...]
    low: Tuple[float, ...]
    high: Tuple[float, ...]


@dataclass(frozen=True)
class Plant:
    """Everything the references need, compile-time parameters folded exactly."""
    name: str
    states: Tuple[StateBox, ...]
    inputs: Tuple[InputBox, ...]
    x: Tuple[sp.Symbol, ...]          # state symbols, s0, s1, ...
    r: Tuple[sp.Symbol, ...]          # reference symbols, r0, r1, ...
    us: Tuple[sp.Symbol, ...]         # input symbols: u for one input, else u0, u1, ...
    ups: Tuple[sp.Symbol, ...]        # previous inputs (<input>_prev): up, or up0, up1, ...
    ps: Tuple[sp.Symbol, ...]         # run-time parameters p0, p1, ...
    runtime: Tuple[RuntimeParameter, ...]
    f: Tuple[sp.Expr, ...]            # continuous right-hand side x' = f(x, u, p)
    stage: sp.Expr                    # of x, u, u_prev, r, p; not scaled by dt
    terminal: Optional[sp.Expr]       # of x, r, p
    soft: bool                        # constraints.mode is soft
    soft_weight: float                # constraints.weight (0 in hard mode)
    candidate_set: str                # product or star
    refine: int                       # refinement rounds R
    dt: float
    n_p: int
    integrator: str
    simulation: Optional[Simulation] = None
    disturbance: Optional["DisturbanceModel"] = None

    # -- sizes
    @property
    def nx(self) -> int:
        return len(self.states)

    @property
    def nu(self) -> int:
        return len(self.inputs)

    @property
    def npar(self) -> int:
        return len(self.runtime)

    @property
    def sample_time(self) -> float:
        return self.dt

    # -- one input, as before several: these name the single input's fields
    def _single(self, what: str):
        if self.nu != 1:
            raise PlantError(f"{self.name}: '{what}' names the input of a one-input plant; this one has {self.nu} "
                             f"(use inputs[j] or us)")
        return self.inputs[0]

    @property
    def input(self) -> InputBox:
        return self._single("input")

    @property
    def u(self) -> sp.Symbol:
        self._single("u")
        return self.us[0]

    @property
    def count(self) -> int:
        return self._single("count").count

    @property
    def adaptive(self) -> bool:
        return self._single("adaptive").adaptive

    @property
    def order(self) -> int:
        return self._single("order").order

    @property
    def slope(self) -> float:
        return self._single("slope").slope

    # -- candidates
    @property
    def ncand(self) -> int:
        """N, the candidates of the set before any refinement round."""
        return candidate_count(self.candidate_set, [(i.count, i.adaptive) for i in self.inputs])

    @property
    def ncand_total(self) -> int:
        """N + 2 m R: every candidate a step evaluates."""
        return self.ncand + 2 * self.nu * self.refine

    # -- constraints
    @property
    def constrained(self) -> Tuple[StateBox, ...]:
        return tuple(s for s in self.states if s.constrained)

    def weight_of(self, state: StateBox) -> Optional[float]:
        """The penalty weight of a constrained state's violation, or None if it is hard:
        its own `soft`, else the soft mode's weight."""
        if not state.constrained:
            return None
        if state.soft is not None:
            return state.soft
        return self.soft_weight if self.soft else None

    @property
    def hard_states(self) -> Tuple[StateBox, ...]:
        return tuple(s for s in self.constrained if self.weight_of(s) is None)

    @property
    def all_soft(self) -> bool:
        """Every constrained state is soft (also when none is constrained): then every
        candidate is feasible and the reported violation is the total V."""
        return not self.hard_states

    def penalty_groups(self) -> List[Tuple[float, Tuple[int, ...]]]:
        """(weight, state indices) per distinct soft weight, in order of first appearance:
        the reference sums each group's V before weighting it, so one weight for every
        state gives exactly weight * V (docs/design.md, Feasibility and violation)."""
        groups: Dict[float, List[int]] = {}
        for s in self.constrained:
            w = self.weight_of(s)
            if w is not None:
                groups.setdefault(w, []).append(s.index)
        return [(w, tuple(ix)) for w, ix in groups.items()]

    # -- run-time parameters
    @property
    def parameter_defaults(self) -> Tuple[float, ...]:
        return tuple(p.value for p in self.runtime)

    def numeric_f(self) -> Callable:
        """f(x, u[, p]) -> list of floats, by SymPy's lambdify (for tests); u a number for one
        input, a sequence otherwise; p defaults to the run-time parameters' values."""
        fn = sp.lambdify((*self.x, *self.us, *self.ps), list(self.f), modules="math")
        defaults = self.parameter_defaults

        def f(x, u, p=None):
            uu = [u] if self.nu == 1 and not hasattr(u, "__len__") else list(u)
            pp = defaults if p is None else p
            return [float(v) for v in fn(*(float(v) for v in x), *(float(v) for v in uu), *(float(v) for v in pp))]
        return f


def candidate_count(kind: str, grids: Sequence[Tuple[int, bool]]) -> int:
    """N of a product or star set of 1-D grids (count, adaptive) (docs/design.md,
    Candidate set): with one input both are its grid."""
    if len(grids) == 1:
        return grids[0][0]
    if kind == "product":
        return math.prod(n for n, _ in grids)
    return 1 + sum(n - (1 if adaptive and n % 2 == 1 else 0) for n, adaptive in grids)


# ---------------------------------------------------------------------------- reading

def read_plant(path: Union[str, Path], overrides: Optional[Mapping[str, Any]] = None) -> Plant:
    """The plant file at `path`; `overrides` maps dotted fields to values, applied to the
    raw YAML first (the generator's --set, e.g. {"candidates.count": 25})."""
    raw = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    if not isinstance(raw, dict):
        raise PlantError(f"{path}: not a mapping at the top level")
    return plant_from_data(_overridden(raw, overrides or {}), str(path))


def _overridden(raw: dict, overrides: Mapping[str, Any]) -> dict:
    data = copy.deepcopy(raw)
    for dotted, value in overrides.items():
        *parents, last = dotted.split(".")
        node = data
        for part in parents:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise PlantError(f"override {dotted}: {part} is not a mapping")
        node[last] = value
    return data


def _number(value: Any, where: str) -> float:
    # PyYAML reads YAML 1.1, where 1e-2 and 1.0e5 are text, not numbers
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise PlantError(f"{where}: expected a number, found {value!r}")
    try:
        out = float(value)
    except ValueError:
        raise PlantError(f"{where}: expected a number, found {value!r}") from None
    if not math.isfinite(out):
        raise PlantError(f"{where}: expected a finite number, found {value!r}")
    return out


def _integer(value: Any, where: str, low: int, high: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise PlantError(f"{where}: expected a whole number in [{low}, {high}], found {value!r}")
    return value


def _exact_number(value: Any, where: str) -> sp.Expr:
    """A number as written: 0.01 is exactly 1/100 (the shortest decimal of the double)."""
    if isinstance(value, int) and not isinstance(value, bool):
        return sp.Integer(value)
    return sp.Rational(repr(_number(value, where)))


def _mapping(value: Any, where: str, allowed: Sequence[str], empty_ok: bool = True) -> dict:
    """A mapping (None as {}) whose keys are all in `allowed`."""
    if value is None and empty_ok:
        return {}
    if not isinstance(value, dict):
        raise PlantError(f"{where}: expected a mapping, found {value!r}")
    unknown = [k for k in value if k not in allowed]
    if unknown:
        raise PlantError(f"{where}: unknown key(s) {unknown}; allowed: {', '.join(allowed)}")
    return value


def _pair(value: Any, where: str) -> Tuple[float, float]:
    if not isinstance(value, list) or len(value) != 2:
        raise PlantError(f"{where}: expected [low, high], found {value!r}")
    lo, hi = (_number(v, where) for v in value)
    if not lo <= hi:
        raise PlantError(f"{where}: low {lo} > high {hi}")
    return lo, hi


class _Parser:
    """parse_expr over an explicit dictionary: each name maps to a symbol or a value."""

    def __init__(self, file: str):
        self.file = file
        # an unknown function becomes an undefined SymPy Function, refused below by name
        self.globals = {"__builtins__": {}, "Integer": sp.Integer, "Float": sp.Float, "Rational": sp.Rational,
                        "Symbol": sp.Symbol, "Function": sp.Function, "pi": sp.pi, **FUNCTIONS}

    def parse(self, text: Any, names: Mapping[str, sp.Expr], where: str,
              refused: Optional[Mapping[str, str]] = None) -> sp.Expr:
        """`refused` maps names that are declared but not allowed in this field to the reason."""
        if isinstance(text, (int, float)) and not isinstance(text, bool):
            return _exact_number(text, f"{self.file}: {where}")
        if not isinstance(text, str):
            raise PlantError(f"{self.file}: {where}: expected an expression, found {text!r}")
        allowed = set()
        for value in names.values():
            allowed |= sp.sympify(value).free_symbols
        try:
            # auto_symbol turns an unknown name into a fresh Symbol; the check below finds it
            e = parse_expr(text, local_dict=dict(names), global_dict=dict(self.globals),
                           transformations=(auto_symbol, auto_number, rationalize))
        except Exception as exc:
            raise PlantError(f"{self.file}: {where}: cannot parse {text!r}: {exc}") from None
        if not isinstance(e, sp.Expr):
            raise PlantError(f"{self.file}: {where}: {text!r} is not an arithmetic expression")
        unknown = e.free_symbols - allowed
        if unknown:
            names_found = sorted(map(str, unknown))
            reasons = [f"{n!r} {refused[n]}" for n in names_found if refused and n in refused]
            if reasons:
                raise PlantError(f"{self.file}: {where}: {'; '.join(reasons)} (in {text!r})")
            raise PlantError(f"{self.file}: {where}: undeclared name(s) {names_found} in {text!r}")
        calls = {type(a) for a in e.atoms(sp.Function)}
        bad = [c.__name__ for c in calls if not issubclass(c, _EXPRESSION_FUNCTIONS)]
        if bad:
            raise PlantError(f"{self.file}: {where}: function(s) {bad} outside the plant language in {text!r}")
        if e.has(sp.zoo, sp.oo, -sp.oo, sp.nan, sp.I):
            raise PlantError(f"{self.file}: {where}: {text!r} is not finite and real")
        return e


def _check_names(file: str, groups: Sequence[Tuple[str, Sequence[str]]]) -> None:
    seen: Dict[str, str] = {}
    for group, names in groups:
        for n in names:
            if not (isinstance(n, str) and n.isidentifier() and n.isascii()):
                raise PlantError(f"{file}: {group}: {n!r} is not an identifier")
            if n in FUNCTIONS or n == "pi" or n in _PARSER_NAMES:
                raise PlantError(f"{file}: {group}: the name {n!r} is taken by the expression language")
            if n in seen:
                raise PlantError(f"{file}: {group}: {n!r} is declared in {seen[n]} too")
            seen[n] = group
    states = [n for g, names in groups if g == "states" for n in names]
    inputs = [n for g, names in groups if g == "inputs" for n in names]
    for group, names in groups:
        for n in names:
            if n.endswith("_ref") and n[:-4] in states:
                raise PlantError(f"{file}: {group}: {n!r} is the reference of state {n[:-4]!r}")
            if n.endswith("_prev") and n[:-5] in inputs:
                raise PlantError(f"{file}: {group}: {n!r} is the previous value of input {n[:-5]!r}")


def _runtime_parameters(file: str, raw: Mapping[str, Any]) -> Tuple[Dict[str, Any], List[RuntimeParameter]]:
    """Split `parameters:` into the compile-time ones (number or expression text) and the
    run-time ones ({value, runtime: true, range})."""
    compile_time: Dict[str, Any] = {}
    runtime: List[RuntimeParameter] = []
    for n, v in raw.items():
        where = f"{file}: parameters.{n}"
        if not isinstance(v, dict):
            compile_time[n] = v
            continue
        body = _mapping(v, where, _PARAMETER_KEYS, empty_ok=False)
        if "value" not in body:
            raise PlantError(f"{where}: a parameter given as a mapping needs value")
        value = _number(body["value"], f"{where}.value")
        is_runtime = body.get("runtime", False)
        if not isinstance(is_runtime, bool):
            raise PlantError(f"{where}.runtime: expected true or false, found {is_runtime!r}")
        rng = _pair(body["range"], f"{where}.range") if body.get("range") is not None else None
        if not is_runtime:
            if rng is not None:
                raise PlantError(f"{where}.range: a range belongs to a run-time parameter (runtime: true)")
            compile_time[n] = body["value"]
            continue
        if rng is not None and not rng[0] <= value <= rng[1]:
            raise PlantError(f"{where}.value: {value} is outside its range [{rng[0]}, {rng[1]}]")
        runtime.append(RuntimeParameter(len(runtime), n, value, rng))
    return compile_time, runtime


def _parameters(file: str, raw: Mapping[str, Any], parser: _Parser, runtime: Sequence[str]) -> Dict[str, sp.Expr]:
    """Numbers or expressions of numbers and other compile-time parameters, in any order,
    folded exactly. A run-time parameter has no value to fold: using one is an error."""
    place = {n: sp.Symbol(f"param{k}", real=True) for k, n in enumerate(raw)}
    refused = {n: "is a run-time parameter; an expression parameter may use only compile-time parameters"
               for n in runtime}
    parsed = {n: parser.parse(v, place, f"parameters.{n}", refused) for n, v in raw.items()}
    by_symbol = {s: n for n, s in place.items()}
    values: Dict[str, sp.Expr] = {}

    def resolve(n: str, trail: Tuple[str, ...]) -> sp.Expr:
        if n in values:
            return values[n]
        if n in trail:
            raise PlantError(f"{file}: parameters: a cycle of definitions {' -> '.join(trail + (n,))}")
        e = parsed[n]
        sub = {s: resolve(by_symbol[s], trail + (n,)) for s in e.free_symbols}
        v = e.xreplace(sub)
        if not v.is_number or v.has(sp.zoo, sp.oo, -sp.oo, sp.nan, sp.I) or not math.isfinite(float(v)):
            raise PlantError(f"{file}: parameters.{n}: {raw[n]!r} is not a finite real number")
        values[n] = v
        return v

    return {n: resolve(n, ()) for n in raw}


def _grid(file: str, raw: Mapping[str, Any], where: str, defaults: Mapping[str, Any]) -> dict:
    """count, grid, order and slope of one input's 1-D grid, checked."""
    g = {**defaults, **raw}
    if g["grid"] not in GRIDS:
        raise PlantError(f"{file}: {where}.grid: {g['grid']!r}; one of {', '.join(GRIDS)}")
    return {"count": _integer(g["count"], f"{file}: {where}.count", 2, MAX_CANDIDATES),
            "adaptive": g["grid"] == "adaptive",
            "order": _integer(g["order"], f"{file}: {where}.order", 1, MAX_ORDER),
            "slope": _number(g["slope"], f"{file}: {where}.slope")}


def plant_from_data(d: Mapping[str, Any], file: str = "<plant>") -> Plant:
    for key in ("name", "states", "inputs", "dynamics", "sample_time", "horizon", "cost"):
        if key not in d:
            raise PlantError(f"{file}: missing {key}")
    _mapping(d, file, _TOP_KEYS, empty_ok=False)
    states_raw = d["states"] or {}
    inputs_raw = d["inputs"] or {}
    params_raw = d.get("parameters") or {}
    if not isinstance(params_raw, dict):
        raise PlantError(f"{file}: parameters: expected a mapping, found {params_raw!r}")
    if not isinstance(states_raw, dict) or not states_raw:
        raise PlantError(f"{file}: states: expected a mapping of at least one state")
    if not isinstance(inputs_raw, dict) or not inputs_raw:
        raise PlantError(f"{file}: inputs: expected a mapping of at least one input")

    def num(value, where):
        return _number(value, f"{file}: {where}")

    name = d["name"]
    if not (isinstance(name, str) and name.isidentifier() and name.isascii()):
        raise PlantError(f"{file}: name: {name!r} is not an identifier")
    state_names, input_names = list(states_raw), list(inputs_raw)
    _check_names(file, [("states", state_names), ("inputs", input_names), ("parameters", list(params_raw))])
    compile_raw, runtime = _runtime_parameters(file, params_raw)

    boxes = []
    for k, n in enumerate(state_names):
        body = _mapping(states_raw[n], f"{file}: states.{n}", _STATE_KEYS)
        lo = num(body["min"], f"states.{n}.min") if body.get("min") is not None else None
        hi = num(body["max"], f"states.{n}.max") if body.get("max") is not None else None
        if lo is not None and hi is not None and lo > hi:
            raise PlantError(f"{file}: states.{n}: min > max")
        rng = _pair(body["range"], f"{file}: states.{n}.range") if body.get("range") is not None else None
        soft = None
        if body.get("soft") is not None:
            soft = num(body["soft"], f"states.{n}.soft")
            if not soft > 0:
                raise PlantError(f"{file}: states.{n}.soft: the weight must be > 0, found {soft}")
            if lo is None and hi is None:
                raise PlantError(f"{file}: states.{n}.soft: a soft state needs min or max")
        boxes.append(StateBox(k, n, lo, hi, rng, soft))

    cand_raw = _mapping(d.get("candidates"), f"{file}: candidates", _CANDIDATE_KEYS)
    top_grid = {k: cand_raw[k] for k in _GRID_KEYS if k in cand_raw}
    grid_defaults = {**DEFAULT_CANDIDATES, **top_grid}
    candidate_set = cand_raw.get("set", DEFAULT_SET)
    if candidate_set not in SETS:
        raise PlantError(f"{file}: candidates.set: {candidate_set!r}; one of {', '.join(SETS)}")
    refine = _integer(cand_raw.get("refine", 0), f"{file}: candidates.refine", 0, MAX_REFINE)

    ins = []
    for n in input_names:
        body = _mapping(inputs_raw[n], f"{file}: inputs.{n}", _INPUT_KEYS)
        u_lo = num(body.get("min"), f"inputs.{n}.min")
        u_hi = num(body.get("max"), f"inputs.{n}.max")
        if not u_lo < u_hi:
            raise PlantError(f"{file}: inputs.{n}: min >= max")
        clamp0 = min(max(0.0, u_lo), u_hi)
        values = {}
        for key in ("initial", "safe"):
            v = num(body[key], f"inputs.{n}.{key}") if body.get(key) is not None else clamp0
            if not u_lo <= v <= u_hi:
                raise PlantError(f"{file}: inputs.{n}.{key}: {v} is outside the box [{u_lo}, {u_hi}]")
            values[key] = v
        own = _mapping(body.get("candidates"), f"{file}: inputs.{n}.candidates", _GRID_KEYS)
        grid = _grid(file, own, f"inputs.{n}.candidates", grid_defaults)
        ins.append(InputBox(n, u_lo, u_hi, values["initial"], values["safe"], **grid))
    total = candidate_count(candidate_set, [(i.count, i.adaptive) for i in ins]) + 2 * len(ins) * refine
    if total > MAX_CANDIDATES:
        raise PlantError(f"{file}: candidates: {total} candidates per step (set {candidate_set}, refine {refine}); "
                         f"allowed: at most {MAX_CANDIDATES}")

    parser = _Parser(file)
    params = _parameters(file, compile_raw, parser, [p.name for p in runtime])
    m = len(input_names)
    x = tuple(sp.Symbol(f"s{k}", real=True) for k in range(len(state_names)))
    r = tuple(sp.Symbol(f"r{k}", real=True) for k in range(len(state_names)))
    # one input keeps the name u: SymPy orders terms by symbol names, and the printed
    # arithmetic of every one-input plant stays what it was
    us = (sp.Symbol("u", real=True),) if m == 1 else tuple(sp.Symbol(f"u{j}", real=True) for j in range(m))
    ups = (sp.Symbol("up", real=True),) if m == 1 else tuple(sp.Symbol(f"up{j}", real=True) for j in range(m))
    ps = tuple(sp.Symbol(f"p{k}", real=True) for k in range(len(runtime)))
    names: Dict[str, sp.Expr] = {**params, **{p.name: s for p, s in zip(runtime, ps)},
                                 **dict(zip(state_names, x)), **dict(zip(input_names, us))}
    refs = {f"{n}_ref": rk for n, rk in zip(state_names, r)}
    prevs = {f"{n}_prev": uk for n, uk in zip(input_names, ups)}
    in_stage = {**names, **refs, **prevs}
    in_terminal = {k: v for k, v in {**names, **refs}.items() if k not in input_names}
    prev_only = {n: "is an input's previous value, allowed in cost.stage only" for n in prevs}
    ref_only = {n: "is a reference, allowed in the cost only" for n in refs}
    input_not = {n: "is an input, not allowed in cost.terminal" for n in input_names}

    dyn = d["dynamics"] or {}
    if not isinstance(dyn, dict) or set(dyn) != set(state_names):
        raise PlantError(f"{file}: dynamics: expected one expression per state {state_names}, found {list(dyn)}")
    f = tuple(parser.parse(dyn[n], names, f"dynamics.{n}", {**prev_only, **ref_only}) for n in state_names)

    cost = _mapping(d["cost"], f"{file}: cost", _COST_KEYS, empty_ok=False)
    if ("Q" in cost) == ("stage" in cost):
        raise PlantError(f"{file}: cost: expected either Q or stage")
    if "Q" in cost:
        stage = _quadratic(file, cost["Q"], x, r)
    else:
        stage = parser.parse(cost["stage"], in_stage, "cost.stage")
    terminal = parser.parse(cost["terminal"], in_terminal, "cost.terminal", {**prev_only, **input_not}) \
        if "terminal" in cost else None

    cons = _mapping(d.get("constraints"), f"{file}: constraints", _CONSTRAINT_KEYS)
    mode = cons.get("mode", "hard")
    if mode not in ("hard", "soft"):
        raise PlantError(f"{file}: constraints.mode: {mode!r}; one of hard, soft")
    if mode == "soft":
        weight = num(cons.get("weight"), "constraints.weight")
        if not weight > 0:
            raise PlantError(f"{file}: constraints.weight: must be > 0, found {weight}")
    else:
        if cons.get("weight") is not None:
            raise PlantError(f"{file}: constraints.weight: a weight belongs to mode soft (per state: states.<s>.soft)")
        weight = 0.0
    dt = num(d["sample_time"], "sample_time")
    horizon = num(d["horizon"], "horizon")
    if dt <= 0 or horizon <= 0:
        raise PlantError(f"{file}: sample_time and horizon must be positive")
    ratio = horizon / dt
    n_p = int(round(ratio))
    if n_p < 1 or abs(ratio - n_p) > HORIZON_TOLERANCE * max(1.0, ratio):
        raise PlantError(f"{file}: horizon {horizon} is not a whole multiple of sample_time {dt}")
    integrator = d.get("integrator", DEFAULT_INTEGRATOR)
    if integrator not in INTEGRATORS:
        raise PlantError(f"{file}: integrator: {integrator!r}; one of {INTEGRATORS}")
    simulation = _simulation(file, d.get("simulation"), boxes, ins, runtime) if d.get("simulation") is not None \
        else None
    dist = None
    if d.get("disturbance") is not None:
        if simulation is not None and simulation.parameters:
            raise PlantError(f"{file}: simulation.parameters: a schedule would overwrite the disturbance estimates")
        f, ps, runtime, dist = _disturbance(file, d["disturbance"], f, x, us, ps, list(runtime), boxes, ins,
                                            simulation, dt, integrator)
        if simulation is not None:
            simulation = dataclasses.replace(simulation, parameter_defaults=tuple(p.value for p in runtime))
    return Plant(name=name, states=tuple(boxes), inputs=tuple(ins), x=x, r=r, us=us, ups=ups, ps=ps,
                 runtime=tuple(runtime), f=f, stage=stage, terminal=terminal, soft=mode == "soft",
                 soft_weight=weight, candidate_set=candidate_set, refine=refine, dt=dt, n_p=n_p,
                 integrator=integrator, simulation=simulation, disturbance=dist)


def _one_step(integrator: str, x, f, dt):
    """The prediction's one-step map, composed here again (not the generator's)."""
    def at(z):
        return [fi.xreplace(dict(zip(x, z))) for fi in f]
    if integrator == "euler":
        return [xi + dt * fi for xi, fi in zip(x, f)]
    k1 = at(x)
    k2 = at([xi + dt / 2 * k for xi, k in zip(x, k1)])
    k3 = at([xi + dt / 2 * k for xi, k in zip(x, k2)])
    k4 = at([xi + dt * k for xi, k in zip(x, k3)])
    return [xi + dt / 6 * (a + 2 * b + 2 * c + e) for xi, a, b, c, e in zip(x, k1, k2, k3, k4)]


def _disturbance(file, raw, f, x, us, ps, runtime, boxes, ins, simulation, dt, integrator):
    """d as run-time parameters appended to p (the references' set_params moves them), the
    model with them in it, and the estimator's gain: given, or placed (docs/design.md,
    Disturbance estimator)."""
    raw = _mapping(raw, f"{file}: disturbance", _DISTURBANCE_KEYS, empty_ok=False)
    enter = raw.get("enter")
    nx = len(x)
    if enter == "input":
        nd = len(us)
    elif isinstance(enter, dict) and enter:
        nd = 1
        names = [b.name for b in boxes]
        for key in enter:
            if key not in names:
                raise PlantError(f"{file}: disturbance.enter.{key}: not a state")
    else:
        raise PlantError(f"{file}: disturbance.enter: input or a mapping of states to coefficients")
    rng = raw.get("range")
    pairs = [rng] * nd if isinstance(rng, list) and rng and not isinstance(rng[0], list) else rng
    if not isinstance(pairs, list) or len(pairs) != nd:
        raise PlantError(f"{file}: disturbance.range: one [low, high] or {nd}")
    pairs = [_pair(pq, f"{file}: disturbance.range") for pq in pairs]
    for lo, hi in pairs:
        if not lo <= 0.0 <= hi or not lo < hi:
            raise PlantError(f"{file}: disturbance.range: [{lo}, {hi}] must contain 0")
    start = len(runtime)
    extra = [RuntimeParameter(start + j, f"d_hat{j}", 0.0, pq) for j, pq in enumerate(pairs)]
    runtime = runtime + extra
    pd = tuple(sp.Symbol(f"p{start + j}", real=True) for j in range(nd))
    ps = tuple(ps) + pd
    if enter == "input":
        f = tuple(fi.xreplace({u: u + dj for u, dj in zip(us, pd)}) for fi in f)
    else:
        coef = {[b.name for b in boxes].index(k): _exact_number(c, f"{file}: disturbance.enter.{k}")
                for k, c in enter.items()}
        f = tuple(fi + coef[k] * pd[0] if k in coef else fi for k, fi in enumerate(f))
    gain = raw.get("gain")
    if gain == "auto":
        if simulation is not None:
            x_op = list(simulation.x0)
            u_op = [simulation.u0] if isinstance(simulation.u0, float) else list(simulation.u0 or [])
        else:
            x_op = [0.0 if b.range is None else 0.5 * (b.range[0] + b.range[1]) for b in boxes]
            u_op = []
        if not u_op:
            u_op = [i.initial for i in ins]
        others = {p: 0.0 for p in ps}       # run-time parameters at their defaults, d = 0
        for rp, p in zip(runtime, ps):
            others[p] = rp.value if rp not in extra else 0.0
        F = _one_step(integrator, x, f, sp.Rational(repr(dt)))
        at = {**dict(zip(x, x_op)), **dict(zip(us, u_op)), **others}
        G = np.array([[float(sp.diff(Fi, dj).xreplace(at)) for dj in pd] for Fi in F])
        W = np.diag(np.asarray(raw.get("weights", [1.0] * nx), float))
        pole = float(raw.get("pole", DEFAULT_POLE))
        L = (1.0 - pole) * np.linalg.solve(G.T @ W @ G, G.T @ W)
    else:
        rows = [gain] if nd == 1 and all(not isinstance(v, list) for v in gain) else gain
        L = np.array(rows, dtype=float)
        if L.shape != (nd, nx):
            raise PlantError(f"{file}: disturbance.gain: {nd} row(s) of {nx}")
    dist = DisturbanceModel(nd, tuple(tuple(float(v) for v in row) for row in L),
                            tuple(lo for lo, _ in pairs), tuple(hi for _, hi in pairs))
    return f, ps, runtime, dist


def _vector(value: Any, n: int, where: str) -> Tuple[float, ...]:
    if not isinstance(value, list) or len(value) != n:
        raise PlantError(f"{where}: expected a list of {n} numbers, found {value!r}")
    return tuple(_number(v, where) for v in value)


def _schedule(value: Any, n: int, where: str) -> Tuple[Tuple[float, Tuple[float, ...]], ...]:
    """[[t_start, [v...]], ...], starting times non-negative and increasing."""
    if not isinstance(value, list) or not value:
        raise PlantError(f"{where}: expected [[t_start, [...]], ...], found {value!r}")
    out = []
    for k, entry in enumerate(value):
        if not isinstance(entry, list) or len(entry) != 2:
            raise PlantError(f"{where}[{k}]: expected [t_start, [...]], found {entry!r}")
        t = _number(entry[0], f"{where}[{k}]")
        if t < 0 or (out and t <= out[-1][0]):
            raise PlantError(f"{where}[{k}]: t_start {t} must be >= 0 and after the previous entry's")
        out.append((t, _vector(entry[1], n, f"{where}[{k}]")))
    return tuple(out)


def _simulation(file: str, raw: Any, states: Sequence[StateBox], inputs: Sequence[InputBox],
                runtime: Sequence[RuntimeParameter]) -> Simulation:
    s = _mapping(raw, f"{file}: simulation", _SIMULATION_KEYS, empty_ok=False)
    for key in ("x0", "duration", "reference"):
        if key not in s:
            raise PlantError(f"{file}: simulation: missing {key}")
    x0 = _vector(s["x0"], len(states), f"{file}: simulation.x0")
    duration = _number(s["duration"], f"{file}: simulation.duration")
    if not duration > 0:
        raise PlantError(f"{file}: simulation.duration: must be > 0")
    reference = _schedule(s["reference"], len(states), f"{file}: simulation.reference")
    if reference[0][0] != 0:
        raise PlantError(f"{file}: simulation.reference: the first t_start must be 0")
    u0: Union[None, float, Tuple[float, ...]] = None
    if s.get("u0") is not None:
        where = f"{file}: simulation.u0"
        if len(inputs) == 1 and not isinstance(s["u0"], list):
            vals: Tuple[float, ...] = (_number(s["u0"], where),)
        else:
            vals = _vector(s["u0"], len(inputs), where)
        for v, box in zip(vals, inputs):
            if not box.min <= v <= box.max:
                raise PlantError(f"{where}: {v} is outside the box of {box.name} [{box.min}, {box.max}]")
        u0 = vals[0] if len(inputs) == 1 else vals
    params: Tuple[Tuple[float, Tuple[float, ...]], ...] = ()
    if s.get("parameters") is not None:
        where = f"{file}: simulation.parameters"
        if not runtime:
            raise PlantError(f"{where}: a schedule needs run-time parameters (parameters.<p>: {{runtime: true}})")
        params = _schedule(s["parameters"], len(runtime), where)
        for t, values in params:
            for v, p in zip(values, runtime):
                if p.range is not None and not p.range[0] <= v <= p.range[1]:
                    raise PlantError(f"{where}: at t = {t}, {p.name} = {v} is outside its range {list(p.range)}")
    return Simulation(x0, u0, duration, reference, params, tuple(p.value for p in runtime),
                      s.get("plant") if isinstance(s.get("plant"), dict) else None)


def _quadratic(file: str, raw: Any, x, r) -> sp.Expr:
    """(x - r)^T Q (x - r), from a diagonal or a full matrix."""
    n = len(x)
    if not isinstance(raw, list) or len(raw) != n:
        raise PlantError(f"{file}: cost.Q: expected {n} entries or {n} rows")
    if all(isinstance(row, list) for row in raw):
        if any(len(row) != n for row in raw):
            raise PlantError(f"{file}: cost.Q: expected a {n}x{n} matrix")
        q = [[_exact_number(v, f"{file}: cost.Q") for v in row] for row in raw]
    else:
        q = [[_exact_number(raw[i], f"{file}: cost.Q") if i == j else sp.Integer(0) for j in range(n)]
             for i in range(n)]
    e = [xi - ri for xi, ri in zip(x, r)]
    # e_i e_j first: a number times a bare sum would be distributed over it
    return sp.Add(*[q[i][j] * (e[i] * e[j]) for i in range(n) for j in range(n)])


# ---------------------------------------------------------------------------- epigraph form

_NONSMOOTH = (sp.Abs, sp.Min, sp.Max, sp.sign)


def is_smooth(e: sp.Expr) -> bool:
    """No Abs, Min, Max or sign anywhere in e."""
    return not sp.sympify(e).has(*_NONSMOOTH)


@dataclass(frozen=True)
class Epigraph:
    """A cost term c(.) rewritten for a smooth NLP (docs/design.md, MPC baselines):

        c = rest + sum_k weight_k t_k   at   t_k = min { t_k : rows hold },
        row q:  sum_k slack[q][k] t_k - piece_q >= 0,

    with rest and every piece free of Abs, Min and Max when those were all reformulated.
    A slack of weight 0 is nested: it bounds a piece of another slack's rows."""
    rest: sp.Expr
    weight: Tuple[float, ...]                   # per slack: its coefficient in the cost
    scale: Tuple[float, ...]                    # per slack: its weight through its parents (> 0)
    owner: Tuple[int, ...]                      # per row: the slack it bounds from below
    slack: Tuple[Tuple[float, ...], ...]        # per row: coefficients of the slacks
    piece: Tuple[sp.Expr, ...]                  # per row: the smooth function bounded
    kept: Tuple[sp.Expr, ...]                   # non-smooth terms left in rest, as c * term

    @property
    def slacks(self) -> int:
        return len(self.weight)

    @property
    def rows(self) -> int:
        return len(self.piece)


def _terms(e: sp.Expr, c: sp.Expr = sp.Integer(1)):
    """e as (number, term) pairs, through sums and products with a number only."""
    if e.is_Add:
        for a in e.args:
            yield from _terms(a, c)
        return
    if e.is_Mul:
        k, rest = e.as_coeff_Mul()
        if k != 1:
            yield from _terms(rest, c * k)
            return
    yield c, e


def _pieces(c: sp.Expr, t: sp.Expr):
    """(coefficient > 0, pieces) with c t = coefficient * max(pieces), when c t is convex
    piecewise in that way: c |e| and c max(a, ...) with c > 0, c min(a, ...) with c < 0;
    else None."""
    if not c.is_number or c == 0:
        return None
    if c > 0 and isinstance(t, sp.Abs):
        return c, [t.args[0], -t.args[0]]
    if c > 0 and isinstance(t, sp.Max):
        return c, list(t.args)
    if c < 0 and isinstance(t, sp.Min):
        return -c, [-a for a in t.args]
    return None


class _EpigraphBuilder:
    def __init__(self):
        self.weight: List[float] = []
        self.owner: List[int] = []
        self.rows: List[Dict[int, float]] = []
        self.piece: List[sp.Expr] = []

    def split(self, e: sp.Expr):
        """(smooth rest, [(c, slack)], kept) of e, or None for a piece that is not
        representable: there the rows would bound a non-smooth function."""
        rest, slacks, kept = [], [], []
        for c, t in _terms(e):
            if is_smooth(t):
                rest.append(c * t)
                continue
            k = self.term(c, t)
            if k is None:
                kept.append(c * t)
                rest.append(c * t)
            else:
                slacks.append((float(abs(c)), k))
        return sp.Add(*rest), slacks, kept

    def term(self, c: sp.Expr, t: sp.Expr) -> Optional[int]:
        """The slack of c t, its rows added, or None (nothing added) when c t is not a
        positive multiple of a max of representable pieces."""
        form = _pieces(c, t)
        if form is None:
            return None
        mark = (len(self.weight), len(self.rows))
        coef, pieces = form
        bodies = []
        for p in pieces:
            rest, inner, kept = self.split(p)
            if kept:
                # a max over something non-smooth: leave the whole term as written
                del self.weight[mark[0]:], self.owner[mark[1]:]
                del self.rows[mark[1]:], self.piece[mark[1]:]
                return None
            bodies.append((rest, inner))
        k = len(self.weight)
        self.weight.append(float(coef))
        for rest, inner in bodies:
            row = {k: 1.0}
            for cj, j in inner:
                row[j] = row.get(j, 0.0) - cj
            self.owner.append(k)
            self.rows.append(row)
            self.piece.append(rest)
        return k

    def finish(self, rest: sp.Expr, top: List[Tuple[float, int]], kept) -> Epigraph:
        # nested slacks cost nothing themselves: their weight is what their parent pays
        scale = [0.0] * len(self.weight)
        for c, k in top:
            scale[k] = c
        weight = list(scale)
        for q in reversed(range(len(self.rows))):
            parent = self.owner[q]
            for j, a in self.rows[q].items():
                if j != parent:
                    scale[j] = max(scale[j], scale[parent] * -a)
        n = len(self.weight)
        return Epigraph(rest=rest, weight=tuple(weight), scale=tuple(scale), owner=tuple(self.owner),
                        slack=tuple(tuple(r.get(k, 0.0) for k in range(n)) for r in self.rows),
                        piece=tuple(self.piece), kept=tuple(kept))


def epigraph(e: Optional[sp.Expr]) -> Epigraph:
    """The epigraph form of a stage or terminal cost (docs/design.md, MPC baselines). A
    term is reformulated when it enters the cost as a positive number times |e| or
    max(a, ...), or a negative number times min(a, ...), through sums and products with
    numbers only, and every argument is smooth or itself such a sum; every other
    non-smooth term stays in rest as written (kept). Slacks are numbered children first,
    so each slack's rows refer to lower-numbered ones only."""
    b = _EpigraphBuilder()
    if e is None:
        return b.finish(sp.Integer(0), [], [])
    rest, top, kept = b.split(sp.sympify(e))
    return b.finish(rest, top, kept)


# ---------------------------------------------------------------------------- printing

class _RealSign(sp.Function):
    """sign(a) of a real a. SymPy leaves d sign(a) unevaluated unless it can prove a real
    (sqrt(u) it cannot); every value of the plant language is real (or NaN)."""

    def fdiff(self, argindex=1):
        return 2 * sp.DiracDelta(self.args[0])


class _RealAbs(sp.Function):
    """|a| of a real a: d|a| = sign(a) da (SymPy's own rule goes through re and im)."""

    def fdiff(self, argindex=1):
        return _RealSign(self.args[0])


def real_diff(e: sp.Expr, s: sp.Symbol) -> sp.Expr:
    """de/ds with every subexpression taken as real."""
    real = e.replace(sp.Abs, _RealAbs).replace(sp.sign, _RealSign)
    return sp.diff(real, s).replace(_RealAbs, sp.Abs).replace(_RealSign, sp.sign)


class _Printer(CXX17CodePrinter):
    """SymPy's C++17 printer, with the non-smooth functions through the header's helpers:
    std::fmax, std::fmin and SymPy's sign print would turn a NaN into a number, and a
    diverged prediction must never look finite (docs/design.md, Non-finite predictions)."""

    def __init__(self):
        super().__init__({"strict": True})
        # constants as arithmetic, not as M_SQRT2, M_LN2, ... (POSIX names, not C++)
        self.math_macros = {}

    def _nested(self, helper: str, args) -> str:
        out = self._print(args[-1])
        for a in reversed(args[:-1]):
            out = f"{helper}({self._print(a)}, {out})"
        return out

    def _print_Max(self, e):
        return self._nested("nan_max", e.args)

    def _print_Min(self, e):
        return self._nested("nan_min", e.args)

    def _print_sign(self, e):
        return f"nan_sign({self._print(e.args[0])})"

    def _print_Heaviside(self, e):
        h0 = e.args[1] if len(e.args) > 1 else sp.S.Half
        return f"nan_step({self._print(e.args[0])}, {self._print(h0)})"

    def _print_DiracDelta(self, e):
        return f"nan_dirac({self._print(e.args[0])})"

    # the literals of the doubles closest to pi and e
    def _print_Pi(self, e):
        return repr(math.pi)

    def _print_Exp1(self, e):
        return repr(math.e)


def _expr(printer: _Printer, e: sp.Expr) -> str:
    e = sp.sympify(e)
    calls = {type(a) for a in e.atoms(sp.Function)}
    bad = [c.__name__ for c in calls if not issubclass(c, _EXPRESSION_FUNCTIONS + _DERIVATIVE_FUNCTIONS)]
    if bad or e.has(sp.Derivative, sp.Subs, sp.Piecewise):
        raise PlantError(f"cannot print {e}: {bad or 'an unevaluated derivative'}")
    return printer.doprint(e)


def _lit(v: float) -> str:
    if not math.isfinite(v):
        raise PlantError(f"non-finite constant {v}")
    return repr(float(v))


def _bool(b: bool) -> str:
    return "true" if b else "false"


_HELPERS = """\
// NaN-transparent helpers: a NaN in any argument comes out as NaN, where std::fmax(NaN, 1)
// is 1 and a diverged prediction would look finite.
inline double nan_max(double a, double b) { return std::isnan(a) ? a : (std::isnan(b) ? b : (a > b ? a : b)); }
inline double nan_min(double a, double b) { return std::isnan(a) ? a : (std::isnan(b) ? b : (a < b ? a : b)); }
inline double nan_sign(double a) { return std::isnan(a) ? a : (a > 0.0 ? 1.0 : (a < 0.0 ? -1.0 : 0.0)); }
// Derivatives of max/min/abs and of sign: SymPy's Heaviside(a, h0) and DiracDelta(a), the
// latter taken as zero (its value almost everywhere), as a gradient can use it.
inline double nan_step(double a, double h0) { return std::isnan(a) ? a : (a > 0.0 ? 1.0 : (a < 0.0 ? 0.0 : h0)); }
inline double nan_dirac(double a) { return std::isnan(a) ? a : 0.0; }
"""


def _ints(values) -> str:
    return ", ".join(str(int(v)) for v in values)


def _lits(values) -> str:
    return ", ".join(_lit(v) for v in values)


def _bools(values) -> str:
    return ", ".join(_bool(v) for v in values)


def cxx_header(plant: Plant) -> str:
    """The plant as a C++17 header with the Model interface of mptsc_reference.hpp and
    ipopt_mpc.hpp: continuous f and costs with exact derivatives (real_diff), the inputs'
    boxes and grids, the constraints and their penalties, the run-time parameters."""
    pr = _Printer()
    p = lambda e: _expr(pr, e)  # noqa: E731
    nx, nu, npar = plant.nx, plant.nu, plant.npar
    xs, rs, us, ups, ps = plant.x, plant.r, plant.us, plant.ups, plant.ps
    x_locals = [f"        [[maybe_unused]] const double {s} = x({k});" for k, s in enumerate(xs)]
    r_locals = [f"        [[maybe_unused]] const double {s} = r({k});" for k, s in enumerate(rs)]
    u_locals = [f"        [[maybe_unused]] const double {s} = uv({k});" for k, s in enumerate(us)]
    up_locals = [f"        [[maybe_unused]] const double {s} = upv({k});" for k, s in enumerate(ups)]
    p_locals = [f"        [[maybe_unused]] const double {s} = pv[{k}];" for k, s in enumerate(ps)]
    terminal = plant.terminal if plant.terminal is not None else sp.Integer(0)

    a_x = "[[maybe_unused]] const State &x"
    a_u = "[[maybe_unused]] const Input &uv"
    a_up = "[[maybe_unused]] const Input &upv"
    a_r = "[[maybe_unused]] const State &r"
    a_p = "[[maybe_unused]] const Params &pv"
    xu = f"{a_x}, {a_u}, {a_p}"
    xur = f"{a_x}, {a_u}, {a_up}, {a_r}, {a_p}"
    xr = f"{a_x}, {a_r}, {a_p}"
    loc_xu = [*x_locals, *u_locals, *p_locals]
    loc_xur = [*x_locals, *u_locals, *up_locals, *r_locals, *p_locals]
    loc_xr = [*x_locals, *r_locals, *p_locals]

    def function(kind: str, name: str, args: str, local: list, body: list) -> list:
        return [f"    static {kind} {name}({args})", "    {", *local, *body, "    }", ""]

    def vector(kind: str, name: str, args: str, local: list, exprs) -> list:
        body = [f"        {kind} out;", *(f"        out({k}) = {p(e)};" for k, e in enumerate(exprs)),
                "        return out;"]
        return function(kind, name, args, local, body)

    def matrix(kind: str, name: str, args: str, local: list, cols) -> list:
        body = [f"        {kind} out;"]
        for i, fi in enumerate(plant.f):
            for j, c in enumerate(cols):
                body.append(f"        out({i}, {j}) = {p(real_diff(fi, c))};")
        return function(kind, name, args, local, body + ["        return out;"])

    def scalar(name: str, args: str, local: list, expr) -> list:
        return function("double", name, args, local, [f"        return {p(expr)};"])

    def jacobian(kind: str, name: str, args: str, local: list, rows, cols) -> list:
        body = [f"        {kind} out;"]
        for i, e in enumerate(rows):
            for j, c in enumerate(cols):
                body.append(f"        out({i}, {j}) = {p(real_diff(e, c))};")
        return function(kind, name, args, local, body + ["        return out;"])

    def epigraph_part(what: str, form: Epigraph, args: str, local: list, wrt) -> list:
        """The epigraph form of the stage or terminal cost: sizes, slack weights and
        scales, rows (owner, slack coefficients row-major) and the rest and pieces with
        their exact derivatives; wrt: (suffix, type, symbols) per derivative."""
        k, q = form.slacks, form.rows
        cap = what.capitalize()
        out = [f"    static constexpr int {what}_slacks = {k};",
               f"    static constexpr int {what}_rows = {q};",
               f"    static constexpr std::array<double, {what}_slacks> {what}_slack_weight = {{{_lits(form.weight)}}};",
               f"    static constexpr std::array<double, {what}_slacks> {what}_slack_scale = {{{_lits(form.scale)}}};",
               f"    static constexpr std::array<int, {what}_rows> {what}_row_owner = {{{_ints(form.owner)}}};",
               f"    static constexpr std::array<double, {what}_rows * {what}_slacks> {what}_row_slack = "
               f"{{{_lits(a for row in form.slack for a in row)}}};",
               f"    using {cap}Rows = Eigen::Matrix<double, {what}_rows, 1>;",
               *(f"    using {cap}Rows{s.upper()} = Eigen::Matrix<double, {what}_rows, {n}>;" for s, n, _ in wrt),
               "",
               *scalar(f"{what}_rest", args, local, form.rest)]
        for s, n, syms in wrt:
            kind = "State" if n == "nx" else "Input"
            out += vector(kind, f"d{what}_rest_d{s}", args, local, [real_diff(form.rest, v) for v in syms])
        out += vector(f"{cap}Rows", f"{what}_pieces", args, local, form.piece)
        for s, n, syms in wrt:
            out += jacobian(f"{cap}Rows{s.upper()}", f"d{what}_pieces_d{s}", args, local, form.piece, syms)
        return out

    method = {"euler": "kEuler", "rk4": "kRk4"}[plant.integrator]
    states, inputs = plant.states, plant.inputs
    groups = plant.penalty_groups()
    group_of = {i: g for g, (_, ix) in enumerate(groups) for i in ix}
    weights = [plant.weight_of(s) for s in states]
    rt = plant.runtime
    lines = [
        f"// {HEADER}: the plant '{plant.name}' for the references, printed by",
        "// host_tests/harness/independent.py with SymPy's C++17 printer; it shares nothing with",
        "// the generator but the plant file (docs/design.md, The double reference).",
        "#ifndef MPTSC_INDEPENDENT_MODEL_HPP_",
        "#define MPTSC_INDEPENDENT_MODEL_HPP_",
        "",
        "#include <array>",
        "#include <cmath>",
        "",
        "#include <Eigen/Core>",
        "",
        '#include "integrators.hpp"',
        "",
        f"namespace {NAMESPACE} {{",
        "// Internal linkage: every reference and MPC library of every plant defines this Model,",
        "// and one process loads several; with external linkage the dynamic linker would give",
        "// them all the first library's inline static members (GNU unique symbols).",
        "namespace {",
        "",
        _HELPERS,
        "struct Model {",
        f"    static constexpr int nx = {nx};",
        f"    static constexpr int nu = {nu};",
        f"    static constexpr int npar = {npar};   // run-time parameters",
        "    using State = Eigen::Matrix<double, nx, 1>;",
        "    using Input = Eigen::Matrix<double, nu, 1>;",
        "    using Params = std::array<double, npar>;",
        "    using Jacobian = Eigen::Matrix<double, nx, nx>;",
        "    using InputJacobian = Eigen::Matrix<double, nx, nu>;",
        "",
        f"    static constexpr double dt = {_lit(plant.dt)};",
        f"    static constexpr int np = {plant.n_p};",
        f"    static constexpr mptsc_int::Method integrator = mptsc_int::Method::{method};",
        "",
        "    // inputs in plant-file order: box, first u_prev, safe value, 1-D grid",
        f"    static constexpr std::array<double, nu> u_min = {{{_lits(i.min for i in inputs)}}};",
        f"    static constexpr std::array<double, nu> u_max = {{{_lits(i.max for i in inputs)}}};",
        f"    static constexpr std::array<double, nu> u_initial = {{{_lits(i.initial for i in inputs)}}};",
        f"    static constexpr std::array<double, nu> u_safe = {{{_lits(i.safe for i in inputs)}}};",
        f"    static constexpr std::array<int, nu> count = {{{_ints(i.count for i in inputs)}}};",
        f"    static constexpr std::array<bool, nu> adaptive = {{{_bools(i.adaptive for i in inputs)}}};",
        f"    static constexpr std::array<int, nu> order = {{{_ints(i.order for i in inputs)}}};",
        f"    static constexpr std::array<double, nu> slope = {{{_lits(i.slope for i in inputs)}}};",
        f"    static constexpr bool star = {_bool(plant.candidate_set == 'star')};",
        f"    static constexpr int refine = {plant.refine};",
        f"    static constexpr int ncand = {plant.ncand};   // the set before refinement",
        "",
        "    static constexpr std::array<bool, nx> has_min = {" + _bools(s.min is not None for s in states) + "};",
        "    static constexpr std::array<bool, nx> has_max = {" + _bools(s.max is not None for s in states) + "};",
        "    static constexpr std::array<double, nx> x_min = {"
        + _lits(s.min if s.min is not None else 0.0 for s in states) + "};",
        "    static constexpr std::array<double, nx> x_max = {"
        + _lits(s.max if s.max is not None else 0.0 for s in states) + "};",
        "    // soft states: their weight, and their penalty group (one per distinct weight, -1",
        "    // for a hard or unconstrained state); hard: constrained and not soft",
        "    static constexpr std::array<bool, nx> hard = {"
        + _bools(s.constrained and w is None for s, w in zip(states, weights)) + "};",
        "    static constexpr std::array<double, nx> soft_weight = {"
        + _lits(w if w is not None else 0.0 for w in weights) + "};",
        "    static constexpr std::array<int, nx> penalty_group = {"
        + _ints(group_of.get(s.index, -1) for s in states) + "};",
        f"    static constexpr int ngroups = {len(groups)};",
        f"    static constexpr std::array<double, ngroups> group_weight = {{{_lits(w for w, _ in groups)}}};",
        f"    static constexpr bool all_soft = {_bool(plant.all_soft)};",
        f"    static constexpr bool has_terminal = {_bool(plant.terminal is not None)};",
        "",
        "    // run-time parameters in declaration order: value at reset, accepted range",
        f"    static constexpr Params param_default = {{{_lits(q.value for q in rt)}}};",
        f"    static constexpr std::array<bool, npar> param_has_range = {{{_bools(q.range is not None for q in rt)}}};",
        f"    static constexpr std::array<double, npar> param_min = "
        f"{{{_lits(q.range[0] if q.range else 0.0 for q in rt)}}};",
        f"    static constexpr std::array<double, npar> param_max = "
        f"{{{_lits(q.range[1] if q.range else 0.0 for q in rt)}}};",
        "",
        *vector("State", "f", xu, loc_xu, plant.f),
        *matrix("Jacobian", "dfdx", xu, loc_xu, xs),
        *matrix("InputJacobian", "dfdu", xu, loc_xu, us),
        *scalar("stage", xur, loc_xur, plant.stage),
        *vector("State", "dstage_dx", xur, loc_xur, [real_diff(plant.stage, s) for s in xs]),
        *vector("Input", "dstage_du", xur, loc_xur, [real_diff(plant.stage, u) for u in us]),
        *scalar("terminal", xr, loc_xr, terminal),
        *vector("State", "dterminal_dx", xr, loc_xr, [real_diff(terminal, s) for s in xs]),
        "    // Epigraph form of the costs, for the Ipopt MPC (docs/design.md, MPC baselines):",
        "    // cost = rest + sum_k weight_k t_k at the least t meeting every row,",
        "    // row q: sum_k row_slack(q, k) t_k - piece_q >= 0 (once per horizon step for the stage).",
        *epigraph_part("stage", epigraph(plant.stage), xur, loc_xur, [("x", "nx", xs), ("u", "nu", us)]),
        *epigraph_part("terminal", epigraph(plant.terminal), xr, loc_xr, [("x", "nx", xs)]),
        "};",
        "",
        "}  // namespace",
        f"}}  // namespace {NAMESPACE}",
        "",
        "#endif  // MPTSC_INDEPENDENT_MODEL_HPP_",
        "",
    ]
    return "\n".join(lines)


def model_files(plant: Plant) -> Dict[str, str]:
    """The files a reference build needs besides host_tests/reference/."""
    return {HEADER: cxx_header(plant)}
