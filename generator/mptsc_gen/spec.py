"""Plant file -> Spec: structure checked against the published JSON Schema, semantics here.

Every problem is collected (nothing is lost to the first error) and raised together as
one SpecError; each names file, line, field, what was found and what is allowed. The
semantic checks run even where the structure is wrong elsewhere, so a negative sample
time does not hide a state whose min exceeds its max.

Expressions are built over the positional symbols of symbols.py (x[k], u[k], r[k],
p[k]), never over the user's names.
"""
from __future__ import annotations

import copy
import dataclasses
import difflib
import json
import math
import os
import re
import stat
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path as FsPath
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import jsonschema
import sympy as sp

from . import symbols
from .disturbance import DEFAULT_POLE, Disturbance
from .errors import Problem, SpecError
from .expr import CONSTANTS, FUNCTIONS, MAX_MAGNITUDE, ExpressionError, parse_expression
from .naming import identifier_problem, reserved_ending
from .source import Located, load_yaml, path_str

SCHEMA_RESOURCE = "schema/plant-v1.schema.json"
HORIZON_TOLERANCE = 1e-9

# Documented limits (docs/design.md, Limits): beyond them the generated C would not fit an MCU,
# or generation itself would not finish. The schema carries the limits of single fields
# (candidates.count <= 1024, candidates.order <= 16, codegen.unroll <= 1000).
MAX_FILE_BYTES = 1 << 20          # a plant file is a few kB
MAX_SAMPLES = 100_000             # horizon samples n_p

DEFAULT_CANDIDATES = {"count": 11, "grid": "adaptive", "order": 3, "slope": 0.0, "set": "product", "refine": 0}
MAX_CANDIDATES = 1024             # rollouts per step (the schema limits each grid too)
DEFAULT_CODEGEN = {"scalar": "float", "unroll": "full", "fast_math": False, "layout": "auto", "pruning": False,
                   "target": None}


@lru_cache(maxsize=1)
def schema() -> dict:
    """The published JSON Schema of plant files (shipped with the package)."""
    text = resources.files("mptsc_gen").joinpath(SCHEMA_RESOURCE).read_text(encoding="utf-8")
    return json.loads(text)


# ---------------------------------------------------------------------------- values

@dataclass(frozen=True)
class State:
    name: str
    index: int
    min: Optional[float] = None
    max: Optional[float] = None
    range: Optional[Tuple[float, float]] = None
    soft: Optional[float] = None          # states.<s>.soft: this state's own penalty weight

    @property
    def constrained(self) -> bool:
        return self.min is not None or self.max is not None


@dataclass(frozen=True)
class Candidates:
    count: int
    grid: str
    order: int
    slope: float
    set: str = "product"      # several inputs: "product" | "star"
    refine: int = 0           # refinement rounds after the set (2 m rollouts each)


@dataclass(frozen=True)
class Input:
    name: str
    min: float
    max: float
    initial: float
    safe: float
    candidates: Candidates = Candidates(11, "adaptive", 3, 0.0)   # this input's grid


@dataclass(frozen=True)
class Parameter:
    name: str
    value: sp.Expr            # exact, every other parameter folded in (a run-time one: its default)
    text: str                 # as written in the plant file
    runtime: bool = False     # {value, runtime: true}: read by the controller, not folded
    range: Optional[Tuple[float, float]] = None    # a run-time parameter's accepted values
    runtime_index: int = -1   # its place in set_params' vector (declaration order)


@dataclass(frozen=True)
class Cost:
    Q: Optional[Tuple[Tuple[float, ...], ...]]   # full symmetric matrix, if given
    stage: Optional[sp.Expr]                     # symbolic stage cost, if given
    terminal: Optional[sp.Expr]
    stage_text: str = ""
    terminal_text: str = ""


@dataclass(frozen=True)
class Constraints:
    mode: str
    weight: float


@dataclass(frozen=True)
class Codegen:
    scalar: str
    unroll: Union[str, int]
    fast_math: bool = False
    layout: str = "auto"
    pruning: bool = False
    target: Optional[str] = None          # a target profile (targets.py); None: portable


@dataclass(frozen=True)
class Simulation:
    x0: Tuple[float, ...]
    u0: Optional[Union[float, Tuple[float, ...]]]     # a number for one input, one per input else
    duration: float
    reference: Tuple[Tuple[float, Tuple[float, ...]], ...]
    parameters: Tuple[Tuple[float, Tuple[float, ...]], ...] = ()   # the run-time parameters' schedule
    parameter_defaults: Tuple[float, ...] = ()

    def reference_at(self, t: float) -> Tuple[float, ...]:
        current = self.reference[0][1]
        for start, r in self.reference:
            if t + 1e-12 >= start:
                current = r
        return current

    def parameters_at(self, t: float) -> Tuple[float, ...]:
        """The run-time parameters in force at t: the last entry started by then, the
        defaults before the first (docs/design.md, Run-time parameters)."""
        current = self.parameter_defaults
        for start, p in self.parameters:
            if t + 1e-12 >= start:
                current = p
        return current


@dataclass(frozen=True)
class Spec:
    name: str
    description: str
    states: Tuple[State, ...]
    inputs: Tuple[Input, ...]
    parameters: Tuple[Parameter, ...]
    dynamics: Tuple[sp.Expr, ...]          # in state order, over symbols.py's symbols; parameters symbolic
    sample_time: float
    horizon: float
    n_p: int
    cost: Cost
    candidates: Candidates
    constraints: Constraints
    codegen: Codegen
    simulation: Optional[Simulation]
    file: str = "<plant>"
    dynamics_text: Tuple[str, ...] = ()    # as written, for the header's comment
    integrator: str = "euler"              # discretise.py
    disturbance: Optional[Disturbance] = None   # the estimated constants d (disturbance.py)
    located: Optional[Located] = field(default=None, compare=False, repr=False)

    # Symbols shared by every later stage (symbols.py).
    def state_symbols(self) -> Tuple[sp.Symbol, ...]:
        return tuple(symbols.state(k) for k in range(len(self.states)))

    def input_symbols(self) -> Tuple[sp.Symbol, ...]:
        return tuple(symbols.input_(k) for k in range(len(self.inputs)))

    def reference_symbols(self) -> Tuple[sp.Symbol, ...]:
        return tuple(symbols.reference(k) for k in range(len(self.states)))

    def soft_weight(self, st: State) -> Optional[float]:
        """The penalty weight of a constrained state's violation, None if it is hard
        (docs/design.md, Soft states): its own `soft`, else the soft mode's weight."""
        if not st.constrained:
            return None
        if st.soft is not None:
            return st.soft
        return self.constraints.weight if self.constraints.mode == "soft" else None

    @property
    def hard_states(self) -> Tuple[State, ...]:
        return tuple(st for st in self.states if st.constrained and self.soft_weight(st) is None)

    def parameter_values(self) -> Dict[sp.Symbol, sp.Expr]:
        """The compile-time parameters' values, which the model folds; a run-time
        parameter stays its symbol."""
        return {symbols.parameter(k): p.value for k, p in enumerate(self.parameters) if not p.runtime}

    def default_values(self) -> Dict[sp.Symbol, sp.Expr]:
        """Every parameter's value, a run-time one at its default (advice, messages)."""
        return {symbols.parameter(k): p.value for k, p in enumerate(self.parameters)}

    @property
    def runtime_parameters(self) -> Tuple[Parameter, ...]:
        return tuple(p for p in self.parameters if p.runtime)

    def runtime_symbols(self) -> Tuple[sp.Symbol, ...]:
        return tuple(symbols.parameter(k) for k, p in enumerate(self.parameters) if p.runtime)

    @property
    def input(self) -> Input:
        return self.inputs[0]

    def user_names(self) -> Dict[sp.Symbol, sp.Symbol]:
        """Each model symbol -> a symbol spelled as the user's name (for messages only)."""
        out = {}
        for k, s in enumerate(self.states):
            out[symbols.state(k)] = sp.Symbol(s.name, real=True)
            out[symbols.reference(k)] = sp.Symbol(f"{s.name}_ref", real=True)
        for k, i in enumerate(self.inputs):
            out[symbols.input_(k)] = sp.Symbol(i.name, real=True)
            out[symbols.input_prev(k)] = sp.Symbol(f"{i.name}_prev", real=True)
        for k, p in enumerate(self.parameters):
            out[symbols.parameter(k)] = sp.Symbol(p.name, real=True)
        if self.disturbance is not None:
            for k in range(self.disturbance.nd):
                out[symbols.disturbance(k)] = sp.Symbol(f"d_hat[{k}]", real=True)
        return out

    def display(self, e: sp.Expr) -> str:
        """An expression of the model as text in the user's names, with the decimals they
        wrote (273.15, not 5463/20)."""
        e = sp.sympify(e).xreplace(self.user_names())
        decimals = {r: sp.Float(str(_decimal(r))) for r in e.atoms(sp.Rational)
                    if not r.is_Integer and _decimal(r) is not None}
        return sp.sstr(e.xreplace(decimals), full_prec=False)

    def name_of(self, s: sp.Symbol) -> Optional[str]:
        """The user's name of a model symbol (None for a generator temporary)."""
        named = self.user_names().get(s)
        return None if named is None else named.name


# ---------------------------------------------------------------------------- loading

def load_spec(path: Union[str, FsPath], overrides: Optional[Mapping[str, Any]] = None) -> Spec:
    """Read and validate a plant file. `overrides` maps dotted fields to values
    (e.g. {"candidates.count": 25}) applied before validation."""
    return parse_spec(read_plant_text(path), str(path), overrides)


def read_plant_text(path: Union[str, FsPath]) -> str:
    """The text of a plant file: a regular file of at most MAX_FILE_BYTES (a device, a
    FIFO or a huge file would otherwise be read forever)."""
    def fail(message):
        return SpecError([Problem(str(path), None, None, "", message)])
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise fail("file not found") from None
    except OSError as exc:
        raise fail(f"cannot read the file ({exc.strerror or exc})") from None
    if not stat.S_ISREG(st.st_mode):
        kind = "a folder" if stat.S_ISDIR(st.st_mode) else "not a regular file (a device, FIFO or socket)"
        raise fail(f"found {kind}; allowed: a plant file (YAML)")
    try:
        with open(path, "rb") as fh:
            data = fh.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise fail(f"cannot read the file ({exc.strerror or exc})") from None
    if len(data) > MAX_FILE_BYTES:
        raise fail(f"found a file larger than {MAX_FILE_BYTES // 1024} KiB; allowed: a plant file "
                   "(a few kB of YAML)")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        good = data[:exc.start].decode("utf-8")
        line = good.count("\n") + 1
        col = len(good) - (good.rfind("\n") + 1) + 1
        bad = " ".join(f"0x{b:02x}" for b in data[exc.start:exc.end])
        raise SpecError([Problem(str(path), line, col, "", f"found the bytes {bad}, which are not UTF-8 "
                                 f"(byte offset {exc.start}); allowed: a UTF-8 text file (save it as UTF-8)")]) \
            from None


def located_problem(spec: Spec, path: Sequence[Any], message: str, severity: str = "error") -> Problem:
    """A problem pointing at a field of the plant file."""
    if spec.located is not None:
        p = spec.located.problem(tuple(path), message)
    else:
        p = Problem(spec.file, None, None, path_str(tuple(path)), message)
    return Problem(p.file, p.line, p.column, p.field, p.message, severity)


def parse_spec(text: str, file: str = "<plant>", overrides: Optional[Mapping[str, Any]] = None) -> Spec:
    located = load_yaml(text, file)
    if overrides:
        located.data = apply_overrides(located, overrides)
    structure, bad_paths = structure_problems(located)
    if not isinstance(located.data, dict):
        raise SpecError(structure)
    return _Semantics(located, structure, bad_paths).build()


def apply_overrides(located: Located, overrides: Mapping[str, Any]) -> Any:
    data = copy.deepcopy(located.data)
    if not isinstance(data, dict):
        return data
    problems = []
    for dotted, value in overrides.items():
        parts = dotted.split(".")
        node = data
        for part in parts[:-1]:
            if not isinstance(node, dict):
                break
            node = node.setdefault(part, {})
        if not isinstance(node, dict):
            problems.append(Problem(located.file, None, None, dotted,
                                    "cannot override a field inside a non-mapping value"))
            continue
        node[parts[-1]] = value
    if problems:
        raise SpecError(problems)
    return data


# ---------------------------------------------------------------------------- structure

def _type_name(value: Any) -> str:
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return f"the boolean {str(value).lower()}"
    if isinstance(value, (int, float)):
        text = repr(value)
        return f"the number {text if len(text) <= 40 else text[:20] + '...'}"
    if isinstance(value, str):
        shown = value if len(value) <= 60 else value[:60] + f"... ({len(value)} characters)"
        return f"the text '{shown}'"
    if isinstance(value, list):
        return f"a list of {len(value)} item(s)"
    if isinstance(value, dict):
        return "a mapping"
    return type(value).__name__


def _allowed_text(sch: dict) -> str:
    if "enum" in sch:
        return "one of " + ", ".join(repr(v) for v in sch["enum"])
    if "anyOf" in sch:
        return " or ".join(_allowed_text(s) for s in sch["anyOf"])
    if "$ref" in sch:
        return _allowed_text(schema()["$defs"][sch["$ref"].split("/")[-1]])
    t = sch.get("type")
    bounds = []
    if "minimum" in sch:
        bounds.append(f">= {sch['minimum']}")
    if "exclusiveMinimum" in sch:
        bounds.append(f"> {sch['exclusiveMinimum']}")
    if "maximum" in sch:
        bounds.append(f"<= {sch['maximum']}")
    if "exclusiveMaximum" in sch:
        bounds.append(f"< {sch['exclusiveMaximum']}")
    names = {"number": "a number", "integer": "an integer", "string": "text", "array": "a list",
             "object": "a mapping", "boolean": "true or false"}
    text = names.get(t, "a value as in the schema")
    if t == "string" and sch.get("minLength"):
        text = "non-empty text"
    if bounds:
        text += " " + " and ".join(bounds)
    return text


def _expects_mapping(sch: dict) -> bool:
    if "$ref" in sch:
        sch = schema()["$defs"][sch["$ref"].split("/")[-1]]
    return sch.get("type") == "object"


def _ecma_pattern(validator, pattern, instance, schema):
    """JSON Schema's 'pattern' with ECMA-262's '$': the end of the text. Python's '$' also
    matches before a final line break, which would let the name 'x1\\n' through."""
    if validator.is_type(instance, "string") and not re.search(
            pattern[:-1] + r"\Z" if pattern.endswith("$") else pattern, instance):
        yield jsonschema.ValidationError(f"{instance!r} does not match {pattern!r}")


_Validator = jsonschema.validators.extend(jsonschema.Draft202012Validator, {"pattern": _ecma_pattern})


def _bad_numbers(data: Any, path=()) -> List[Tuple[Tuple[Any, ...], str]]:
    """Every number of the document that no double holds faithfully, with what is wrong:
    NaN and infinity (JSON Schema's 'number' admits them), and magnitudes outside
    [1/MAX_MAGNITUDE, MAX_MAGNITUDE] (a 400-digit integer, 5e-324), which every later
    stage would otherwise have to survive as overflow, underflow or a denormal."""
    if isinstance(data, dict):
        return [b for k, v in data.items() for b in _bad_numbers(v, path + (k,))]
    if isinstance(data, list):
        return [b for i, v in enumerate(data) for b in _bad_numbers(v, path + (i,))]
    if isinstance(data, bool) or not isinstance(data, (int, float)):
        return []
    if isinstance(data, float) and not math.isfinite(data):
        return [(path, f"found the non-finite number {data}; allowed: a finite number")]
    if data != 0 and not (1 / MAX_MAGNITUDE <= abs(data) <= MAX_MAGNITUDE):
        shown = str(data) if isinstance(data, float) else _short_int(data)
        return [(path, f"found the number {shown}; allowed: 0 or a magnitude between "
                       f"{1 / MAX_MAGNITUDE:g} and {MAX_MAGNITUDE:g}")]
    return []


def _short_int(n: int) -> str:
    digits = str(abs(n)) if n.bit_length() < 4000 else None
    if digits is None or len(digits) > 20:
        return f"{'-' if n < 0 else ''}<an integer of {len(digits) if digits else 'over 1,200'} digits>"
    return str(n)


def structure_problems(located: Located) -> Tuple[List[Problem], List[Tuple[Any, ...]]]:
    """Problems of structure (schema, numbers no double holds) and the paths they are at."""
    problems: List[Problem] = []
    paths: List[Tuple[Any, ...]] = []
    seen = set()
    for path, message in _bad_numbers(located.data):
        problems.append(located.problem(path, message))
        paths.append(path)
        seen.add(path)
    validator = _Validator(schema())
    try:
        errors = sorted(validator.iter_errors(located.data), key=lambda e: list(map(str, e.absolute_path)))
    except RecursionError:
        return problems + [located.problem((), "found values nested too deeply; allowed: the plant schema")], [()]
    texts = set()
    for err in errors:
        path = tuple(err.absolute_path)
        if path in seen:
            continue
        for prob in _format_schema_error(located, err, path):
            key = (prob.field, prob.message)
            if key not in texts:
                texts.add(key)
                problems.append(prob)
                paths.append(path)
    return problems, paths


def _declared(located: Located, section: str) -> List[str]:
    d = located.data.get(section) if isinstance(located.data, dict) else None
    return list(d) if isinstance(d, dict) else []


STATE_KEYS = ("min", "max", "range", "soft")
INPUT_KEYS = ("min", "max", "initial", "safe")


def _misplaced_hint(located: Located, path, key: str) -> str:
    """Why a key may be where it is: a state's name outside its section, or a state's
    property where states are listed (both come from an indentation slip)."""
    states = _declared(located, "states")
    if key in states and path == ():
        return (f" ('{key}' is a state: is it indented too little? Entries of dynamics and states are "
                "indented under their section)")
    return ""


def _format_schema_error(located: Located, err, path) -> List[Problem]:
    v = err.validator
    inst = err.instance
    sch = err.schema
    if v == "additionalProperties":
        allowed = sorted(sch.get("properties", {}))
        out = []
        for key in sorted(set(inst) - set(sch.get("properties", {}))):
            close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.5)
            hint = f" (did you mean '{close[0]}'?)" if close else _misplaced_hint(located, path, key)
            out.append(located.problem(path + (key,), f"found the unknown key '{key}'{hint}; allowed: "
                                       + ", ".join(allowed), key=True))
        return out
    if v == "required":
        missing = [k for k in sch["required"] if k not in inst]
        where = path_str(path) or "the top level"
        return [located.problem(path, f"missing the required key '{k}' in {where}; allowed: "
                                + ", ".join(sorted(sch.get("properties", {})))) for k in missing]
    hint = ""
    if len(path) == 2 and path[0] in ("states", "inputs") and path[1] in (STATE_KEYS if path[0] == "states"
                                                                          else INPUT_KEYS):
        names = _declared(located, path[0])
        above = names[names.index(path[1]) - 1] if names.index(path[1]) > 0 else "x1"
        hint = (f" ('{path[1]}' is a property of a {path[0][:-1]}: is it indented too little? Write it under the "
                f"{path[0][:-1]} above, e.g. '{above}: {{{path[1]}: ...}}')")
    elif inst is None and _expects_mapping(sch):
        hint = " (an empty mapping is written {})"
    if v in ("type", "enum", "minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum", "anyOf", "minLength",
             "$ref"):
        return [located.problem(path, f"found {_type_name(inst)}{hint}; allowed: {_allowed_text(sch)}")]
    if v == "maxLength":
        return [located.problem(path, f"found a name of {len(inst)} characters; allowed: at most "
                                      f"{sch['maxLength']} (it prefixes every C symbol and names the files)")]
    if v == "pattern":
        return [located.problem(path, f"found '{inst}'; allowed: a C identifier (a letter, then letters, digits, '_')")]
    if v == "minProperties":
        return [located.problem(path, f"found an empty mapping; allowed: at least {sch['minProperties']} entry")]
    if v in ("minItems", "maxItems"):
        n = len(inst) if isinstance(inst, list) else 0
        lo, hi = sch.get("minItems"), sch.get("maxItems")
        if lo is not None and hi is not None and lo == hi:
            allowed = f"exactly {lo} item(s)"
        elif hi is not None and v == "maxItems":
            allowed = f"at most {hi} item(s)"
        else:
            allowed = f"at least {lo} item(s)"
        return [located.problem(path, f"found a list of {n} item(s); allowed: {allowed}")]
    return [located.problem(path, f"found {_type_name(inst)}{hint}; {err.message[:200]}")]


# ---------------------------------------------------------------------------- semantics

def _num(v) -> Optional[float]:
    """v as a float if the structure check let it through as a number, else None."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return None
    try:
        f = float(v)
    except OverflowError:
        return None
    return f if math.isfinite(f) else None


class _Semantics:
    def __init__(self, located: Located, structure: List[Problem], bad_paths: List[Tuple[Any, ...]]):
        self.loc = located
        self.d: Dict[str, Any] = located.data
        self.problems: List[Problem] = list(structure)
        self.bad_paths = bad_paths

    def err(self, path, message, key=False):
        self.problems.append(self.loc.problem(tuple(path), message, key=key))

    def bad(self, *prefix) -> bool:
        """Whether the structure check found a problem at or below `prefix`."""
        n = len(prefix)
        return any(tuple(p[:n]) == prefix for p in self.bad_paths)

    @contextmanager
    def tolerant(self):
        """Checks of a part whose structure is wrong may trip over it; the structure
        problem is reported already. Without one, an exception is a bug and goes on."""
        try:
            yield
        except (TypeError, KeyError, AttributeError, ValueError, IndexError, OverflowError):
            if not self.bad_paths:
                raise

    def mapping(self, key) -> Dict[str, Any]:
        v = self.d.get(key)
        return v if isinstance(v, dict) else {}

    def build(self) -> Spec:
        d = self.d
        with self.tolerant():
            self._check_name()
        states = self._states()
        cands = self._candidates()
        inputs = self._inputs(cands)
        params = self._parameters()
        self._check_names_unique(states, inputs, params)
        # expressions are only checked against a complete set of names: otherwise every
        # use of a name from a broken section would be reported as undeclared
        names_ok = all(isinstance(d.get(k), dict) for k in ("states", "inputs")) and \
            isinstance(d.get("parameters", {}), (dict, type(None))) and \
            not any(self.bad("parameters", p.name) for p in params)
        dynamics, dyn_text = self._dynamics(states, inputs, params) if names_ok else ((), ())
        dt, horizon, n_p = self._timing()
        cost = self._cost(states, inputs, params, names_ok)
        self._check_set_size(cands, inputs)
        cons = self._constraints(states)
        codegen = self._codegen()
        sim = self._simulation(states, inputs, params)
        self._simulation_plant(states, inputs, params)
        dist = None
        if isinstance(d.get("disturbance"), dict) and not self.bad("disturbance"):
            with self.tolerant():
                dist = self._disturbance(states, inputs, params, dynamics, dt, sim)
        if self.problems:
            raise SpecError(self.problems)
        return Spec(
            name=d["name"], description=str(d.get("description", "")).strip(),
            states=states, inputs=inputs, parameters=params, dynamics=dynamics,
            sample_time=float(dt), horizon=float(horizon), n_p=n_p, cost=cost,
            candidates=cands, constraints=cons, codegen=codegen, simulation=sim,
            file=self.loc.file, dynamics_text=dyn_text, integrator=str(d.get("integrator", "euler")),
            disturbance=dist, located=self.loc)

    # -- the disturbance model and its estimator (disturbance.py)
    def _disturbance(self, states, inputs, params, dynamics, dt, sim) -> Optional[Disturbance]:
        import numpy as np
        from . import disturbance as dm
        raw = self.d["disturbance"]
        path = ("disturbance",)
        nx, names = len(states), [s.name for s in states]
        enter = raw["enter"]
        coefficients: Tuple[Tuple[int, float], ...] = ()
        ok = True
        if isinstance(enter, dict):
            pairs = []
            for key, c in enter.items():
                if key not in names:
                    close = difflib.get_close_matches(key, names, n=1, cutoff=0.5)
                    hint = f" (did you mean '{close[0]}'?)" if close else ""
                    self.err(path + ("enter", key), f"found '{key}', which is not a state{hint}; allowed: input, or a "
                             f"mapping of states ({', '.join(names)}) to coefficients", key=True)
                    ok = False
                elif c == 0:
                    self.err(path + ("enter", key), "found the coefficient 0, which adds nothing; allowed: a "
                             "coefficient other than 0")
                    ok = False
                else:
                    pairs.append((names.index(key), float(c)))
            coefficients = tuple(sorted(pairs))
        kind = "input" if enter == "input" else "states"
        nd = dm.count(kind, len(inputs))
        what = f"one per input ({', '.join(i.name for i in inputs)})" if kind == "input" else "one d"
        rng = raw["range"]
        ranges = [rng] * nd if not isinstance(rng[0], list) else rng
        if len(ranges) != nd:
            self.err(path + ("range",), f"found {len(ranges)} ranges for {nd} disturbance(s); allowed: one "
                     f"[low, high] for all, or {nd} ({what})")
            ok = False
        for k, (lo, hi) in enumerate(ranges[:nd]):
            if not lo <= 0.0 <= hi or not lo < hi:
                self.err(path + ("range",), f"found [{lo}, {hi}]; allowed: [low, high] with low < high that contains 0 "
                         "(the estimate starts at 0)")
                ok = False
        gain = raw["gain"]
        auto = gain == "auto"
        for key in ("pole", "weights"):
            if key in raw and not auto:
                self.err(path + (key,), f"found {key} with a given gain; allowed: {key} only with gain: auto",
                         key=True)
                ok = False
        weights = raw.get("weights", [1.0] * nx)
        if len(weights) != nx:
            self.err(path + ("weights",), f"found {len(weights)} weights; allowed: {nx} (one per state)")
            ok = False
        L = None
        if not auto:
            rows = [gain] if nd == 1 and all(not isinstance(v, list) for v in gain) else gain
            if len(rows) != nd or any(not isinstance(r, list) or len(r) != nx for r in rows):
                shape = "x".join(str(len(r)) if isinstance(r, list) else "1" for r in rows)
                self.err(path + ("gain",), f"found a gain of rows {shape}; allowed: {nd} row(s) of {nx} numbers "
                         f"(one per state, {what})" + (" or a flat list of them" if nd == 1 else ""))
                ok = False
            else:
                L = np.array(rows, dtype=float)
        if not ok or not dynamics:
            return None
        # the design's operating point: the simulation's start, else the middle of the ranges
        if sim is not None and len(sim.x0) == nx:
            x_op = list(sim.x0)
        else:
            x_op = [0.0 if s.range is None else 0.5 * (s.range[0] + s.range[1]) for s in states]
        u0 = None if sim is None else sim.u0
        u_op = [i.initial for i in inputs] if u0 is None else ([u0] if len(inputs) == 1 else list(u0))
        pv = {symbols.parameter(k): p.value for k, p in enumerate(params)}
        x = [symbols.state(k) for k in range(nx)]
        us = [symbols.input_(k) for k in range(len(inputs))]
        draft = Disturbance(kind, coefficients, tuple((float(a), float(b)) for a, b in ranges), ())
        f_d = dm.disturbed([sp.sympify(e).xreplace(pv) for e in dynamics], draft, us)
        G = dm.sensitivity(str(self.d.get("integrator", "euler")), x, us, f_d, sp.Rational(repr(dt)), nd, x_op, u_op)
        if not np.all(np.isfinite(G)):
            self.err(path + ("enter",), "found a disturbance whose effect is not finite at the operating point; "
                     "allowed: a model finite at simulation.x0")
            return None
        pole = float(raw.get("pole", DEFAULT_POLE))
        if auto:
            try:
                L = dm.pole_placement(G, pole, weights)
            except ValueError:
                self.err(path + ("enter",), "found a disturbance that does not move the measured states in one "
                         f"sample at the operating point (dF/dd = {np.array2string(G, precision=4)}); no gain can "
                         "estimate it; allowed: a disturbance that enters the dynamics")
                return None
        poles = dm.error_poles(L, G)
        if not np.all(np.isfinite(poles)) or np.max(np.abs(poles)) >= 1.0:
            self.err(path + ("gain",), "found a gain whose estimate error grows: the eigenvalues of I - L dF/dd at "
                     f"the operating point are {', '.join(f'{complex(p):.4g}' for p in poles)}; allowed: a gain "
                     "that puts them inside the unit circle (or gain: auto)")
            return None
        return Disturbance(kind, coefficients, draft.range, tuple(tuple(float(v) for v in row) for row in L), auto,
                           pole if auto else None, tuple(float(w) for w in weights) if auto else (),
                           (tuple(x_op), tuple(u_op)))

    def _simulation_plant(self, states, inputs, params):
        """simulation.plant: the names it uses must exist (the test bench applies it)."""
        s = self.d.get("simulation")
        plant = s.get("plant") if isinstance(s, dict) else None
        if not isinstance(plant, dict) or self.bad("simulation", "plant"):
            return
        path = ("simulation", "plant")
        state_names, param_names = [s.name for s in states], [p.name for p in params]
        for key in plant.get("parameters", {}) or {}:
            if key not in param_names:
                self.err(path + ("parameters", key), f"found '{key}', which is not a parameter; allowed: "
                         + (", ".join(param_names) or "none (the file has no parameters)"), key=True)
        for section in ("extra", "quantise", "velocity"):
            for key in plant.get(section, {}) or {}:
                if key not in state_names:
                    self.err(path + (section, key), f"found '{key}', which is not a state; allowed: "
                             + ", ".join(state_names), key=True)
        for key, body in (plant.get("velocity", {}) or {}).items():
            if body.get("of") not in state_names:
                self.err(path + ("velocity", key, "of"), f"found '{body.get('of')}', which is not a state; allowed: "
                         + ", ".join(state_names))
        extra = plant.get("extra", {}) or {}
        if extra and all(isinstance(self.d.get(k), dict) for k in ("states", "inputs")):
            names, what = self._names(states, inputs, params)
            for key, text in extra.items():
                if key in state_names:
                    self._expression(path + ("extra", key), text, names, what, params)

    # -- names
    def _check_name(self):
        name = self.d.get("name")
        if isinstance(name, str) and not self.bad("name"):
            why = identifier_problem(name, "prefix")
            if why:
                self.err(("name",), why)

    def _check_local_name(self, path, name, group: str):
        why = identifier_problem(name, "local")
        if why is None and (name in FUNCTIONS or name in CONSTANTS):
            why = f"found '{name}', which is a function or constant of the expression language; allowed: another name"
        if why is None and group in ("states", "inputs"):
            why = reserved_ending(name)
        if why:
            self.err(path, why, key=True)
            return False
        return True

    def _states(self) -> Tuple[State, ...]:
        out = []
        entries = [(n, b) for n, b in self.mapping("states").items()
                   if not (n in STATE_KEYS and not isinstance(b, dict))]     # a misplaced property (reported)
        for i, (name, body) in enumerate(entries):
            path = ("states", name)
            self._check_local_name(path, name, "states")
            body = body if isinstance(body, dict) else {}
            lo, hi, rng = _num(body.get("min")), _num(body.get("max")), body.get("range")
            if not (isinstance(rng, list) and len(rng) == 2 and all(_num(v) is not None for v in rng)):
                rng = None
            if lo is not None and hi is not None and lo > hi:
                self.err(path + ("min",), f"found min {body['min']} > max {body['max']}; allowed: min <= max")
            if rng is not None:
                if not rng[0] < rng[1]:
                    self.err(path + ("range",), f"found range [{rng[0]}, {rng[1]}]; allowed: [low, high] with low < high")
                else:
                    for bound, value in (("min", lo), ("max", hi)):
                        if value is not None and not (rng[0] <= value <= rng[1]):
                            self.err(path + ("range",), f"found range [{rng[0]}, {rng[1]}], which does not cover "
                                     f"{bound} {body[bound]}; allowed: a range that contains min and max")
            soft = _num(body.get("soft"))
            if soft is not None and not self.bad(*path, "soft"):
                if lo is None and hi is None:
                    self.err(path + ("soft",), f"found soft {body['soft']} on a state without min or max; allowed: "
                             "soft only beside min, max or both (it weighs the violation of those bounds)")
                if soft > MAX_MAGNITUDE:
                    self.err(path + ("soft",), f"found soft {soft:g}; allowed: at most {MAX_MAGNITUDE:g}")
            else:
                soft = None
            out.append(State(name, i, lo, hi, None if rng is None else (float(rng[0]), float(rng[1])), soft))
        return tuple(out)

    def _inputs(self, defaults: Candidates) -> Tuple[Input, ...]:
        items = [(n, b) for n, b in self.mapping("inputs").items()
                 if not (n in INPUT_KEYS and not isinstance(b, dict))]       # a misplaced property (reported)
        out = []
        for name, body in items:
            path = ("inputs", name)
            self._check_local_name(path, name, "inputs")
            body = body if isinstance(body, dict) else {}
            lo, hi = _num(body.get("min")), _num(body.get("max"))
            if lo is None or hi is None:
                lo, hi = lo if lo is not None else 0.0, hi if hi is not None else 1.0
            elif not lo < hi:
                self.err(path + ("min",), f"found min {body['min']} >= max {body['max']}; allowed: min < max")
            clamp0 = min(max(0.0, lo), hi)
            vals = {}
            for key in ("initial", "safe"):
                v = _num(body.get(key))
                if v is not None and not (lo <= v <= hi):
                    self.err(path + (key,), f"found {key} {body[key]} outside [{lo}, {hi}]; allowed: a value within "
                             "the input box")
                vals[key] = clamp0 if v is None else v
            out.append(Input(name, lo, hi, vals["initial"], vals["safe"],
                             self._grid(body.get("candidates"), path + ("candidates",), defaults)))
        return tuple(out)

    def _parameters(self) -> Tuple[Parameter, ...]:
        """Parameters are numbers or expressions of numbers and other parameters (any
        order), folded exactly; a cycle or an undeclared name is reported where it is."""
        raw = dict(self.mapping("parameters"))
        names = list(raw)
        syms = {n: symbols.parameter(k) for k, n in enumerate(names)}
        runtime: Dict[str, Optional[Tuple[float, float]]] = {}
        where: Dict[str, Tuple[Any, ...]] = {n: ("parameters", n) for n in names}
        for n, v in list(raw.items()):
            if not isinstance(v, dict) or self.bad("parameters", n):
                continue
            # {value: v, runtime: true, range: [lo, hi]}; {value: v} alone is a compile-time number
            where[n] = ("parameters", n, "value")
            raw[n] = v.get("value", 0)
            rng = v.get("range")
            if v.get("runtime", False):
                why = reserved_ending(n)
                if why:
                    self.err(("parameters", n), why, key=True)
                if not isinstance(raw[n], (int, float)):
                    self.err(where[n], f"found '{_short(raw[n])}' as the default of a run-time parameter; "
                             "allowed: a number (a run-time parameter is read by the controller, not folded)")
                    raw[n] = 0
                if rng is not None:
                    if not rng[0] < rng[1]:
                        self.err(("parameters", n, "range"), f"found range [{rng[0]}, {rng[1]}]; allowed: "
                                 "[low, high] with low < high")
                    elif not rng[0] <= raw[n] <= rng[1]:
                        self.err(where[n], f"found value {raw[n]} outside its range [{rng[0]}, {rng[1]}]; "
                                 "allowed: a default within the range")
                    rng = (float(rng[0]), float(rng[1]))
                runtime[n] = rng
            elif rng is not None:
                self.err(("parameters", n, "range"), "found a range on a compile-time parameter; allowed: range "
                         "only with runtime: true (a compile-time parameter is folded into the code)")
        parsed: Dict[str, Optional[sp.Expr]] = {}
        for n, v in raw.items():
            others = [m for m in names if m != n and m not in runtime]
            what = "numbers, pi" + (" and the parameters " + ", ".join(others) if others else "")
            self._check_local_name(("parameters", n), n, "parameters")
            if self.bad("parameters", n) and n not in runtime:
                parsed[n] = None
                continue
            try:
                parsed[n] = parse_expression(v, syms, what)
            except ExpressionError as exc:
                self.err(where[n], str(exc))
                parsed[n] = None
                continue
            uses = sorted(m for m in runtime if m != n and syms[m] in parsed[n].free_symbols)
            if uses and n not in runtime:
                self.err(where[n], f"found '{_short(v)}', which uses the run-time parameter{'s' if len(uses) > 1 else ''} "
                         f"{', '.join(uses)}; allowed: numbers, pi and compile-time parameters (a parameter "
                         "expression is folded when the code is generated)")
                parsed[n] = None
        values: Dict[str, Optional[sp.Expr]] = {}
        by_symbol = {s: n for n, s in syms.items()}

        def resolve(n, trail):
            if n in values:
                return values[n]
            if n in trail:
                cycle = trail[trail.index(n):] + [n]
                for m in set(cycle):
                    if m not in values:
                        self.err(("parameters", m), f"found a cycle of definitions ({' -> '.join(cycle)}); "
                                 "allowed: each parameter defined from numbers and other parameters, without a cycle")
                        values[m] = None
                return None
            e = parsed.get(n)
            if e is None:
                values[n] = None
                return None
            sub = {}
            for s in e.free_symbols & set(by_symbol):
                dep = resolve(by_symbol[s], trail + [n])
                if n in values:           # reported as part of a cycle meanwhile
                    return values[n]
                if dep is None:
                    values[n] = None
                    return None
                sub[s] = dep
            values[n] = self._constant(where[n], raw[n], e.xreplace(sub))
            return values[n]

        out = []
        self.failed_params = {syms[n] for n in names if resolve(n, []) is None}
        for n in names:
            v = resolve(n, [])
            k = list(runtime).index(n) if n in runtime else -1
            out.append(Parameter(n, v if v is not None else sp.Integer(0), str(raw[n]), n in runtime,
                                 runtime.get(n), k))
        return tuple(out)

    def _constant(self, path, text, value: sp.Expr) -> Optional[sp.Expr]:
        """A folded parameter: a finite real number of a magnitude double holds."""
        if value.has(sp.zoo, sp.nan, sp.oo, -sp.oo):
            self.err(path, f"found '{text}', which divides by zero or is infinite; allowed: a finite value")
            return None
        try:
            num = complex(value.evalf(30))
        except (TypeError, ValueError, OverflowError):
            num = complex("nan")
        if not value.is_number or value.has(sp.I) or abs(num.imag) > 0 or not math.isfinite(num.real):
            self.err(path, f"found '{text}' = {sp.sstr(value)[:60]}, which is not a finite real number; allowed: "
                     "a real value (no square root or logarithm of a negative number)")
            return None
        if num.real != 0 and not (1 / MAX_MAGNITUDE <= abs(num.real) <= MAX_MAGNITUDE):
            self.err(path, f"found '{text}' = {num.real:g}; allowed: 0 or a magnitude between "
                     f"{1 / MAX_MAGNITUDE:g} and {MAX_MAGNITUDE:g}")
            return None
        return value

    def _check_names_unique(self, states, inputs, params):
        seen: Dict[str, str] = {}
        groups = [("states", [s.name for s in states]), ("inputs", [i.name for i in inputs]),
                  ("parameters", [p.name for p in params])]
        for group, names in groups:
            for n in names:
                if n in seen:
                    self.err((group, n), f"found the name '{n}' again (already declared in {seen[n]}); "
                             "allowed: each name once across states, inputs and parameters", key=True)
                else:
                    seen[n] = group
        # index macros are upper case: <NAME>_X_<STATE>, <NAME>_U_<INPUT>, <NAME>_PARAM_<P>
        for group, names in groups[:2] + [("parameters", [p.name for p in params if p.runtime])]:
            upper: Dict[str, str] = {}
            for n in names:
                if n.upper() in upper:
                    self.err((group, n), f"found '{n}', which differs from '{upper[n.upper()]}' only in letter case; "
                             f"the header's index macros are upper case (..._{n.upper()}); allowed: names that "
                             "differ in more than case", key=True)
                else:
                    upper[n.upper()] = n
        state_names = {s.name for s in states}
        input_names = {i.name for i in inputs}
        for group, names in groups:
            for n in names:
                if n.endswith("_ref") and n[:-4] in state_names:
                    self.err((group, n), f"found '{n}', which is the reference symbol of state '{n[:-4]}'; "
                             "allowed: a name not ending in '_ref' of a state", key=True)
                if n.endswith("_prev") and n[:-5] in input_names:
                    self.err((group, n), f"found '{n}', which is the previous-input symbol of input '{n[:-5]}'; "
                             "allowed: a name not ending in '_prev' of an input", key=True)

    def _names(self, states, inputs, params, refs=False, input_ok=True):
        names = {s.name: symbols.state(s.index) for s in states}
        if input_ok:
            names.update({i.name: symbols.input_(k) for k, i in enumerate(inputs)})
        names.update({p.name: symbols.parameter(k) for k, p in enumerate(params)})
        if refs:
            names.update({f"{s.name}_ref": symbols.reference(s.index) for s in states})
        if refs and input_ok:
            names.update({f"{i.name}_prev": symbols.input_prev(k) for k, i in enumerate(inputs)})
        parts = []
        for what, group in (("states", [s.name for s in states]),
                            ("inputs", [i.name for i in inputs] if input_ok else []),
                            ("parameters", [p.name for p in params]),
                            ("references", [f"{s.name}_ref" for s in states] if refs else []),
                            ("previous inputs", [f"{i.name}_prev" for i in inputs] if refs and input_ok else [])):
            if group:
                parts.append(f"{what} " + ", ".join(group))
        return names, "; ".join(parts) + "; and pi"

    def _expression(self, path, text, names, what, params) -> Optional[sp.Expr]:
        try:
            e = parse_expression(text, names, what, {symbols.parameter(k): p.value for k, p in enumerate(params)})
        except ExpressionError as exc:
            self.err(path, str(exc))
            return None
        if e.free_symbols & getattr(self, "failed_params", set()):
            return e            # a parameter with a problem of its own (reported): no value to fold
        folded = e.xreplace({symbols.parameter(k): p.value for k, p in enumerate(params)})
        if folded.has(sp.zoo, sp.nan, sp.oo, -sp.oo):
            self.err(path, f"found '{_short(text)}', which divides by zero or is infinite once parameters are "
                     "folded; allowed: a finite expression")
            return None
        if folded.has(sp.I):
            self.err(path, f"found '{_short(text)}', which is not real once parameters are folded (a square root "
                     "or logarithm of a negative constant); allowed: a real expression")
            return None
        return e

    def _dynamics(self, states, inputs, params):
        dyn = self.mapping("dynamics")
        state_names = [s.name for s in states]
        for key in dyn:
            if key not in state_names:
                close = difflib.get_close_matches(key, state_names, n=1, cutoff=0.5)
                hint = f" (did you mean '{close[0]}'?)" if close else ""
                self.err(("dynamics", key), f"found dynamics for '{key}', which is not a state{hint}; "
                         f"allowed: {', '.join(state_names)}", key=True)
        names, what = self._names(states, inputs, params)
        out, texts = [], []
        for s in states:
            if s.name not in dyn:
                if isinstance(self.d.get("dynamics"), dict):
                    self.err(("dynamics",), f"missing the dynamics of state '{s.name}'; allowed: one expression "
                             f"per state ({', '.join(state_names)})")
                out.append(sp.Integer(0))
                texts.append("0")
                continue
            e = None if self.bad("dynamics", s.name) else \
                self._expression(("dynamics", s.name), dyn[s.name], names, what, params)
            out.append(e if e is not None else sp.Integer(0))
            texts.append(" ".join(str(dyn[s.name]).split()))
        return tuple(out), tuple(texts)

    def _timing(self):
        dt, horizon = _num(self.d.get("sample_time")), _num(self.d.get("horizon"))
        if dt is None or horizon is None or dt <= 0 or horizon <= 0:
            return dt or 1.0, horizon or 1.0, 1
        ratio = horizon / dt
        if ratio > MAX_SAMPLES:
            self.err(("horizon",), f"found horizon {horizon:g} = {ratio:.6g} x sample_time {dt:g}; allowed: at most "
                     f"{MAX_SAMPLES} samples (the rollouts would not fit an MCU, nor finish in a sample)")
            return dt, horizon, 1
        n_p = int(round(ratio))
        if n_p < 1 or abs(ratio - n_p) > HORIZON_TOLERANCE * max(1.0, ratio):
            self.err(("horizon",), f"found horizon {horizon:g} = {ratio:.6g} x sample_time {dt:g}; allowed: a whole "
                     "multiple of sample_time (at least one sample)")
        return dt, horizon, max(n_p, 1)

    def _cost(self, states, inputs, params, names_ok) -> Cost:
        c = self.mapping("cost")
        p = len(states)
        Q = None
        stage = terminal = None
        if "Q" in c and "stage" in c:
            self.err(("cost", "stage"), "found both Q and stage; allowed: either Q or a stage expression", key=True)
        elif "Q" not in c and "stage" not in c and isinstance(self.d.get("cost"), dict):
            self.err(("cost",), "missing the stage cost; allowed: Q (diagonal or matrix) or a stage expression")
        if "Q" in c and not self.bad("cost", "Q"):
            with self.tolerant():
                Q = self._q_matrix(c["Q"], p)
        if names_ok and "stage" in c and not self.bad("cost", "stage"):
            names, what = self._names(states, inputs, params, refs=True)
            stage = self._expression(("cost", "stage"), c["stage"], names, what, params)
        if names_ok and "terminal" in c and not self.bad("cost", "terminal"):
            names, what = self._names(states, inputs, params, refs=True, input_ok=False)
            terminal = self._expression(("cost", "terminal"), c["terminal"], names, what, params)
        return Cost(Q, stage, terminal, " ".join(str(c.get("stage", "")).split()),
                    " ".join(str(c.get("terminal", "")).split()))

    def _q_matrix(self, raw, p):
        path = ("cost", "Q")
        if all(not isinstance(v, list) for v in raw):
            if len(raw) != p:
                self.err(path, f"found a diagonal of {len(raw)} entries; allowed: {p} entries (one per state) "
                         f"or a {p}x{p} matrix")
                return None
            m = [[float(raw[i]) if i == j else 0.0 for j in range(p)] for i in range(p)]
        elif all(isinstance(v, list) for v in raw):
            if len(raw) != p or any(len(row) != p for row in raw):
                shape = f"{len(raw)}x{'/'.join(str(len(r)) for r in raw)}"
                self.err(path, f"found a matrix of shape {shape}; allowed: {p}x{p} (or a diagonal of {p})")
                return None
            m = [[float(v) for v in row] for row in raw]
        else:
            self.err(path, "found a mix of numbers and rows; allowed: a diagonal (numbers) or a matrix (rows)")
            return None
        for i in range(p):
            for j in range(i + 1, p):
                if abs(m[i][j] - m[j][i]) > 1e-12 * max(1.0, abs(m[i][j])):
                    self.err(path, f"found Q[{i}][{j}] = {m[i][j]} but Q[{j}][{i}] = {m[j][i]}; allowed: a "
                             "symmetric matrix")
                    return None
        if any(v != 0 and not (1 / MAX_MAGNITUDE <= abs(v) <= MAX_MAGNITUDE) for row in m for v in row):
            self.err(path, f"found an entry outside 0 or [{1 / MAX_MAGNITUDE:g}, {MAX_MAGNITUDE:g}] in magnitude; "
                     "allowed: ordinary weights")
            return None
        exact = sp.Matrix([[sp.Rational(repr(v)) for v in row] for row in m])
        if not exact.is_positive_semidefinite:
            low = min(sp.re(e) for e in exact.evalf(20).eigenvals(multiple=True))
            self.err(path, f"found a matrix with eigenvalue {float(low):.6g}; allowed: positive semi-definite "
                     "(all eigenvalues >= 0)")
            return None
        return tuple(tuple(row) for row in m)

    def _candidates(self) -> Candidates:
        return self._grid(self.mapping("candidates"), ("candidates",), None)

    def _grid(self, raw, path, defaults: Optional[Candidates]) -> Candidates:
        """A grid's settings: the top-level candidates (over the defaults), or an input's
        override of them."""
        base = DEFAULT_CANDIDATES if defaults is None else dataclasses.asdict(defaults)
        raw = raw if isinstance(raw, dict) else {}
        c = {**base, **{k: v for k, v in raw.items() if not self.bad(*path, k)}}
        count = int(c["count"]) if _num(c["count"]) is not None else base["count"]
        order = int(c["order"]) if _num(c["order"]) is not None else base["order"]
        slope = _num(c["slope"])
        refine = int(c["refine"]) if _num(c.get("refine", 0)) is not None else 0
        return Candidates(count, str(c["grid"]), order, 0.0 if slope is None else slope, str(c.get("set", "product")),
                          refine)

    def _check_set_size(self, cands: Candidates, inputs) -> None:
        from .candidates import set_size
        counts = [i.candidates for i in inputs]
        if not counts:
            return
        n = set_size(cands.set, counts)
        rounds = 2 * len(counts) * cands.refine
        if n + rounds > MAX_CANDIDATES:
            how = " x ".join(str(c.count) for c in counts) if cands.set == "product" else \
                "1 + " + " + ".join(str(c.count) for c in counts)
            if len(counts) == 1:
                how = str(counts[0].count)
            how += f" + {rounds} in {cands.refine} refinement rounds" if rounds else ""
            what = "set" if len(counts) == 1 else f"{cands.set} set"
            self.err(("candidates",), f"found a {what} of {n + rounds} rollouts per step ({how}); allowed: at most "
                     f"{MAX_CANDIDATES} (the lock-step layout keeps every candidate's state on the stack): fewer "
                     "points per input, fewer rounds, or candidates.set star")

    def _constraints(self, states) -> Constraints:
        c = self.mapping("constraints")
        mode = c.get("mode", "hard")
        if mode == "soft" and "weight" not in c:
            self.err(("constraints",), "found mode soft without weight; allowed: mode: soft with weight: <number > 0>")
        if mode == "hard" and "weight" in c:
            self.err(("constraints", "weight"), "found weight with mode hard; allowed: weight only with mode: soft "
                     "(a single state's weight is states.<s>.soft)")
        w = _num(c.get("weight", 0.0))
        if w is not None and w > MAX_MAGNITUDE:
            self.err(("constraints", "weight"), f"found weight {w:g}; allowed: at most {MAX_MAGNITUDE:g}")
        return Constraints(str(mode), 0.0 if w is None else w)

    def _codegen(self) -> Codegen:
        raw = self.mapping("codegen")
        c = {**DEFAULT_CODEGEN, **{k: v for k, v in raw.items() if not self.bad("codegen", k)}}
        unroll = c["unroll"]
        if isinstance(unroll, (int, float)) and not isinstance(unroll, bool):
            unroll = int(unroll)
        return Codegen(str(c["scalar"]), unroll, bool(c["fast_math"]), str(c["layout"]), bool(c["pruning"]),
                       None if c["target"] is None else str(c["target"]))

    def _simulation(self, states, inputs, params=()) -> Optional[Simulation]:
        s = self.d.get("simulation")
        if not isinstance(s, dict) or self.bad("simulation"):
            return None
        p = len(states)
        path = ("simulation",)
        if len(s["x0"]) != p:
            self.err(path + ("x0",), f"found {len(s['x0'])} initial values; allowed: {p} (one per state)")
        refs = []
        last = None
        for k, (t, r) in enumerate(s["reference"]):
            if len(r) != p:
                self.err(path + ("reference", k), f"found a reference of {len(r)} values; allowed: {p} (one per state)")
            if k == 0 and t != 0:
                self.err(path + ("reference", k), f"found a first start time {t}; allowed: 0")
            if last is not None and t <= last:
                self.err(path + ("reference", k), f"found start time {t} after {last}; allowed: increasing times")
            last = t
            refs.append((float(t), tuple(float(v) for v in r)))
        u0 = s.get("u0")
        if u0 is not None:
            u0 = [u0] if not isinstance(u0, list) else u0
            if len(u0) != len(inputs):
                self.err(path + ("u0",), f"found {len(u0)} initial inputs; allowed: {len(inputs)} (one per input)")
            for v, i in zip(u0, inputs):
                if not (i.min <= v <= i.max):
                    self.err(path + ("u0",), f"found u0 {v} outside the box of {i.name}; allowed: [{i.min}, {i.max}]")
            u0 = float(u0[0]) if len(inputs) == 1 else tuple(float(v) for v in u0)
        runtime = [p for p in params if p.runtime]
        schedule = []
        last = None
        for k, (t, values) in enumerate(s.get("parameters") or ()):
            at = path + ("parameters", k)
            if not runtime:
                self.err(at, "found a parameter schedule without run-time parameters; allowed: a schedule only "
                         "with parameters.<p>: {value, runtime: true}")
                break
            if len(values) != len(runtime):
                self.err(at, f"found {len(values)} values; allowed: {len(runtime)} (one per run-time parameter: "
                         f"{', '.join(p.name for p in runtime)})")
            if last is not None and t <= last:
                self.err(at, f"found start time {t} after {last}; allowed: increasing times")
            last = t
            for v, p in zip(values, runtime):
                if p.range is not None and not p.range[0] <= v <= p.range[1]:
                    self.err(at, f"found {p.name} = {v} outside its range [{p.range[0]}, {p.range[1]}]; allowed: "
                             "values within the range")
            schedule.append((float(t), tuple(float(v) for v in values)))
        return Simulation(tuple(float(v) for v in s["x0"]), u0, float(s["duration"]), tuple(refs), tuple(schedule),
                          tuple(float(p.value) for p in runtime))


def _decimal(r: sp.Rational) -> Optional[str]:
    """r as a short terminating decimal (11/10 -> '1.1'), or None."""
    q = int(r.q)
    for f in (2, 5):
        while q % f == 0:
            q //= f
    if q != 1:
        return None
    text = repr(float(r))
    return text if sp.Rational(text) == r and len(text) <= 17 else None


def _short(text, limit: int = 80) -> str:
    text = str(text)
    return text if len(text) <= limit else text[:limit] + "..."
