"""Plant file -> Spec: structure checked against the published JSON Schema, semantics here.

Every problem is collected (nothing is lost to the first error) and raised together as
one SpecError; each names file, line, field, what was found and what is allowed.
"""
from __future__ import annotations

import copy
import dataclasses
import difflib
import json
import math
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources
from pathlib import Path as FsPath
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

import jsonschema
import sympy as sp

from .errors import Problem, SpecError
from .expr import CONSTANTS, FUNCTIONS, ExpressionError, parse_expression
from .naming import identifier_problem
from .source import Located, load_yaml, path_str

SCHEMA_RESOURCE = "schema/plant-v1.schema.json"
HORIZON_TOLERANCE = 1e-9

DEFAULT_CANDIDATES = {"count": 11, "grid": "adaptive", "order": 3, "slope": 0.0}
DEFAULT_CODEGEN = {"scalar": "float", "unroll": "full", "fast_math": False, "layout": "auto", "pruning": False}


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

    @property
    def constrained(self) -> bool:
        return self.min is not None or self.max is not None


@dataclass(frozen=True)
class Input:
    name: str
    min: float
    max: float
    initial: float
    safe: float


@dataclass(frozen=True)
class Cost:
    Q: Optional[Tuple[Tuple[float, ...], ...]]   # full symmetric matrix, if given
    stage: Optional[sp.Expr]                     # symbolic stage cost, if given
    terminal: Optional[sp.Expr]


@dataclass(frozen=True)
class Candidates:
    count: int
    grid: str
    order: int
    slope: float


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


@dataclass(frozen=True)
class Simulation:
    x0: Tuple[float, ...]
    u0: Optional[float]
    duration: float
    reference: Tuple[Tuple[float, Tuple[float, ...]], ...]

    def reference_at(self, t: float) -> Tuple[float, ...]:
        current = self.reference[0][1]
        for start, r in self.reference:
            if t + 1e-12 >= start:
                current = r
        return current


@dataclass(frozen=True)
class Spec:
    name: str
    description: str
    states: Tuple[State, ...]
    inputs: Tuple[Input, ...]
    parameters: Tuple[Tuple[str, float], ...]
    dynamics: Tuple[sp.Expr, ...]          # in state order, parameters still symbolic
    sample_time: float
    horizon: float
    n_p: int
    cost: Cost
    candidates: Candidates
    constraints: Constraints
    codegen: Codegen
    simulation: Optional[Simulation]
    file: str = "<plant>"
    located: Optional[Located] = field(default=None, compare=False, repr=False)

    # Symbols shared by every later stage.
    def state_symbols(self) -> Tuple[sp.Symbol, ...]:
        return tuple(sp.Symbol(s.name, real=True) for s in self.states)

    def input_symbols(self) -> Tuple[sp.Symbol, ...]:
        return tuple(sp.Symbol(i.name, real=True) for i in self.inputs)

    def reference_symbols(self) -> Tuple[sp.Symbol, ...]:
        return tuple(sp.Symbol(f"{s.name}_ref", real=True) for s in self.states)

    def parameter_values(self) -> Dict[sp.Symbol, sp.Expr]:
        return {sp.Symbol(n, real=True): sp.Rational(repr(float(v))) for n, v in self.parameters}

    @property
    def input(self) -> Input:
        return self.inputs[0]

    def replace(self, **changes) -> "Spec":
        return dataclasses.replace(self, **changes)


# ---------------------------------------------------------------------------- loading

def load_spec(path: Union[str, FsPath], overrides: Optional[Mapping[str, Any]] = None) -> Spec:
    """Read and validate a plant file. `overrides` maps dotted fields to values
    (e.g. {"candidates.count": 25}) applied before validation."""
    p = FsPath(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SpecError([Problem(str(path), None, None, "", "file not found")]) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError([Problem(str(path), None, None, "", f"cannot read the file ({exc})")]) from None
    return parse_spec(text, str(path), overrides)


def advice(spec: Spec) -> Tuple[Problem, ...]:
    """Settings that are valid but do nothing as combined (severity "note")."""
    notes = []

    def note(path, message):
        if spec.located is not None:
            notes.append(dataclasses.replace(spec.located.problem(path, message), severity="note"))
        else:
            notes.append(Problem(spec.file, None, None, ".".join(path), message, "note"))
    if spec.codegen.fast_math and spec.codegen.scalar == "fixed":
        note(("codegen", "fast_math"), "has no effect with codegen.scalar fixed: fixed point always uses the "
             "integer approximations of mptsc_fixed.h; fast_math is for float and double")
    return tuple(notes)


def parse_spec(text: str, file: str = "<plant>", overrides: Optional[Mapping[str, Any]] = None) -> Spec:
    located = load_yaml(text, file)
    if overrides:
        located.data = apply_overrides(located, overrides)
    check_structure(located)
    return _Semantics(located).build()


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
        return f"the number {value!r}"
    if isinstance(value, str):
        return f"the text '{value}'"
    if isinstance(value, list):
        return f"a list of {len(value)} item(s)"
    if isinstance(value, dict):
        return "a mapping"
    return type(value).__name__


def _schema_at(path: Tuple[Any, ...]) -> dict:
    """The schema node that describes the mapping at `path` (for 'did you mean')."""
    node = schema()
    defs = node.get("$defs", {})
    for part in path:
        if "$ref" in node:
            node = defs[node["$ref"].split("/")[-1]]
        props = node.get("properties", {})
        if isinstance(part, str) and part in props:
            node = props[part]
        elif isinstance(node.get("additionalProperties"), dict):
            node = node["additionalProperties"]
        else:
            return {}
    if "$ref" in node:
        node = defs[node["$ref"].split("/")[-1]]
    return node


def _allowed_text(sch: dict) -> str:
    if "enum" in sch:
        return "one of " + ", ".join(repr(v) for v in sch["enum"])
    if "anyOf" in sch:
        return " or ".join(_allowed_text(s) for s in sch["anyOf"])
    t = sch.get("type")
    bounds = []
    if "minimum" in sch:
        bounds.append(f">= {sch['minimum']}")
    if "exclusiveMinimum" in sch:
        bounds.append(f"> {sch['exclusiveMinimum']}")
    names = {"number": "a number", "integer": "an integer", "string": "text", "array": "a list",
             "object": "a mapping", "boolean": "true or false"}
    text = names.get(t, "a value as in the schema")
    if t == "string" and sch.get("minLength"):
        text = "non-empty text"
    if bounds:
        text += " " + " and ".join(bounds)
    return text


def check_structure(located: Located) -> None:
    validator = jsonschema.Draft202012Validator(schema())
    problems: List[Problem] = []
    seen = set()
    for err in sorted(validator.iter_errors(located.data), key=lambda e: list(map(str, e.absolute_path))):
        path = tuple(err.absolute_path)
        for prob in _format_schema_error(located, err, path):
            key = (prob.field, prob.message)
            if key not in seen:
                seen.add(key)
                problems.append(prob)
    if problems:
        raise SpecError(problems)


def _format_schema_error(located: Located, err, path) -> List[Problem]:
    v = err.validator
    inst = err.instance
    sch = err.schema
    if v == "additionalProperties":
        allowed = sorted(sch.get("properties", {}))
        out = []
        for key in sorted(set(inst) - set(sch.get("properties", {}))):
            close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.5)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            out.append(located.problem(path + (key,), f"found the unknown key '{key}'{hint}; allowed: "
                                       + ", ".join(allowed), key=True))
        return out
    if v == "required":
        missing = [k for k in sch["required"] if k not in inst]
        where = path_str(path) or "the top level"
        return [located.problem(path, f"missing the required key '{k}' in {where}; allowed: "
                                + ", ".join(sorted(sch.get("properties", {})))) for k in missing]
    if v in ("type", "enum", "minimum", "exclusiveMinimum", "anyOf", "minLength"):
        return [located.problem(path, f"found {_type_name(inst)}; allowed: {_allowed_text(sch)}")]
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
    return [located.problem(path, f"found {_type_name(inst)}; {err.message}")]


# ---------------------------------------------------------------------------- semantics

class _Semantics:
    def __init__(self, located: Located):
        self.loc = located
        self.d: Dict[str, Any] = located.data
        self.problems: List[Problem] = []

    def err(self, path, message, key=False):
        self.problems.append(self.loc.problem(tuple(path), message, key=key))

    def build(self) -> Spec:
        d = self.d
        self._check_name()
        states = self._states()
        inputs = self._inputs()
        params = self._parameters()
        self._check_names_unique(states, inputs, params)
        dynamics = self._dynamics(states, inputs, params)
        dt, horizon, n_p = self._timing()
        cost = self._cost(states, inputs, params)
        cands = self._candidates()
        cons = self._constraints(states)
        codegen = Codegen(**{**DEFAULT_CODEGEN, **d.get("codegen", {})})
        sim = self._simulation(states, inputs)
        if self.problems:
            raise SpecError(self.problems)
        return Spec(
            name=d["name"], description=str(d.get("description", "")).strip(),
            states=states, inputs=inputs, parameters=params, dynamics=dynamics,
            sample_time=float(dt), horizon=float(horizon), n_p=n_p, cost=cost,
            candidates=cands, constraints=cons, codegen=codegen, simulation=sim,
            file=self.loc.file, located=self.loc)

    # -- names
    def _check_name(self):
        why = identifier_problem(self.d["name"], "prefix")
        if why:
            self.err(("name",), why)

    def _check_local_name(self, path, name):
        why = identifier_problem(name, "local")
        if why is None and (name in FUNCTIONS or name in CONSTANTS):
            why = f"found '{name}', which is a function or constant of the expression language; allowed: another name"
        if why:
            self.err(path, why, key=True)
            return False
        return True

    def _states(self) -> Tuple[State, ...]:
        out = []
        for i, (name, body) in enumerate(self.d["states"].items()):
            path = ("states", name)
            self._check_local_name(path, name)
            body = body or {}
            lo, hi, rng = body.get("min"), body.get("max"), body.get("range")
            if lo is not None and hi is not None and lo > hi:
                self.err(path + ("min",), f"found min {lo} > max {hi}; allowed: min <= max")
            if rng is not None:
                if not rng[0] < rng[1]:
                    self.err(path + ("range",), f"found range [{rng[0]}, {rng[1]}]; allowed: [low, high] with low < high")
                else:
                    for bound, value in (("min", lo), ("max", hi)):
                        if value is not None and not (rng[0] <= value <= rng[1]):
                            self.err(path + ("range",), f"found range [{rng[0]}, {rng[1]}], which does not cover "
                                     f"{bound} {value}; allowed: a range that contains min and max")
            out.append(State(name, i, None if lo is None else float(lo), None if hi is None else float(hi),
                             None if rng is None else (float(rng[0]), float(rng[1]))))
        return tuple(out)

    def _inputs(self) -> Tuple[Input, ...]:
        items = list(self.d["inputs"].items())
        if len(items) > 1:
            self.err(("inputs", items[1][0]), f"found {len(items)} inputs ({', '.join(k for k, _ in items)}); "
                     "allowed: exactly one input (several inputs are not supported yet)", key=True)
        out = []
        for name, body in items[:1]:
            path = ("inputs", name)
            self._check_local_name(path, name)
            lo, hi = float(body["min"]), float(body["max"])
            if not lo < hi:
                self.err(path + ("min",), f"found min {body['min']} >= max {body['max']}; allowed: min < max")
            clamp0 = min(max(0.0, lo), hi)
            vals = {}
            for key in ("initial", "safe"):
                v = float(body.get(key, clamp0))
                if key in body and not (lo <= v <= hi):
                    self.err(path + (key,), f"found {key} {body[key]} outside [{lo}, {hi}]; allowed: a value within "
                             "the input box")
                vals[key] = v
            out.append(Input(name, lo, hi, vals["initial"], vals["safe"]))
        return tuple(out)

    def _parameters(self) -> Tuple[Tuple[str, float], ...]:
        out = []
        for name, value in (self.d.get("parameters") or {}).items():
            self._check_local_name(("parameters", name), name)
            if not math.isfinite(float(value)):
                self.err(("parameters", name), f"found {value}; allowed: a finite number")
            out.append((name, float(value)))
        return tuple(out)

    def _check_names_unique(self, states, inputs, params):
        seen: Dict[str, str] = {}
        groups = [("states", [s.name for s in states]), ("inputs", [i.name for i in inputs]),
                  ("parameters", [p for p, _ in params])]
        for group, names in groups:
            for n in names:
                if n in seen:
                    self.err((group, n), f"found the name '{n}' again (already declared in {seen[n]}); "
                             "allowed: each name once across states, inputs and parameters", key=True)
                else:
                    seen[n] = group
        state_names = {s.name for s in states}
        for group, names in groups:
            for n in names:
                if n.endswith("_ref") and n[:-4] in state_names:
                    self.err((group, n), f"found '{n}', which is the reference symbol of state '{n[:-4]}'; "
                             "allowed: a name not ending in '_ref' of a state", key=True)

    def _names(self, states, inputs, params, refs=False, input_ok=True):
        names = {s.name: sp.Symbol(s.name, real=True) for s in states}
        if input_ok:
            names.update({i.name: sp.Symbol(i.name, real=True) for i in inputs})
        names.update({p: sp.Symbol(p, real=True) for p, _ in params})
        if refs:
            names.update({f"{s.name}_ref": sp.Symbol(f"{s.name}_ref", real=True) for s in states})
        parts = []
        for what, group in (("states", [s.name for s in states]),
                            ("inputs", [i.name for i in inputs] if input_ok else []),
                            ("parameters", [p for p, _ in params]),
                            ("references", [f"{s.name}_ref" for s in states] if refs else [])):
            if group:
                parts.append(f"{what} " + ", ".join(group))
        return names, "; ".join(parts) + "; and pi"

    def _expression(self, path, text, names, what, params) -> Optional[sp.Expr]:
        try:
            e = parse_expression(text, names, what)
        except ExpressionError as exc:
            self.err(path, str(exc))
            return None
        folded = e.subs({sp.Symbol(n, real=True): sp.Rational(repr(float(v))) for n, v in params})
        if folded.has(sp.zoo, sp.nan, sp.oo, -sp.oo):
            self.err(path, f"found '{text}', which divides by zero or is infinite once parameters are folded; "
                     "allowed: a finite expression")
            return None
        return e

    def _dynamics(self, states, inputs, params) -> Tuple[sp.Expr, ...]:
        dyn = self.d["dynamics"]
        state_names = [s.name for s in states]
        for key in dyn:
            if key not in state_names:
                close = difflib.get_close_matches(key, state_names, n=1, cutoff=0.5)
                hint = f" (did you mean '{close[0]}'?)" if close else ""
                self.err(("dynamics", key), f"found dynamics for '{key}', which is not a state{hint}; "
                         f"allowed: {', '.join(state_names)}", key=True)
        names, what = self._names(states, inputs, params)
        out = []
        for s in states:
            if s.name not in dyn:
                self.err(("dynamics",), f"missing the dynamics of state '{s.name}'; allowed: one expression "
                         f"per state ({', '.join(state_names)})")
                out.append(sp.Integer(0))
                continue
            e = self._expression(("dynamics", s.name), dyn[s.name], names, what, params)
            out.append(e if e is not None else sp.Integer(0))
        return tuple(out)

    def _timing(self):
        dt, horizon = self.d["sample_time"], self.d["horizon"]
        ratio = horizon / dt
        n_p = int(round(ratio))
        if n_p < 1 or abs(ratio - n_p) > HORIZON_TOLERANCE * max(1.0, ratio):
            self.err(("horizon",), f"found horizon {horizon} = {ratio:.6g} x sample_time {dt}; allowed: a whole "
                     "multiple of sample_time (at least one sample)")
        return dt, horizon, max(n_p, 1)

    def _cost(self, states, inputs, params) -> Cost:
        c = self.d["cost"]
        p = len(states)
        Q = None
        stage = terminal = None
        if "Q" in c and "stage" in c:
            self.err(("cost", "stage"), "found both Q and stage; allowed: either Q or a stage expression", key=True)
        elif "Q" not in c and "stage" not in c:
            self.err(("cost",), "missing the stage cost; allowed: Q (diagonal or matrix) or a stage expression")
        if "Q" in c:
            Q = self._q_matrix(c["Q"], p)
        if "stage" in c:
            names, what = self._names(states, inputs, params, refs=True)
            stage = self._expression(("cost", "stage"), c["stage"], names, what, params)
        if "terminal" in c:
            names, what = self._names(states, inputs, params, refs=True, input_ok=False)
            terminal = self._expression(("cost", "terminal"), c["terminal"], names, what, params)
        return Cost(Q, stage, terminal)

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
        exact = sp.Matrix([[sp.Rational(repr(v)) for v in row] for row in m])
        if not exact.is_positive_semidefinite:
            low = min(sp.re(e) for e in exact.evalf(20).eigenvals(multiple=True))
            self.err(path, f"found a matrix with eigenvalue {float(low):.6g}; allowed: positive semi-definite "
                     "(all eigenvalues >= 0)")
            return None
        return tuple(tuple(row) for row in m)

    def _candidates(self) -> Candidates:
        c = {**DEFAULT_CANDIDATES, **(self.d.get("candidates") or {})}
        return Candidates(int(c["count"]), c["grid"], int(c["order"]), float(c["slope"]))

    def _constraints(self, states) -> Constraints:
        c = self.d.get("constraints") or {}
        mode = c.get("mode", "hard")
        if mode == "soft" and "weight" not in c:
            self.err(("constraints",), "found mode soft without weight; allowed: mode: soft with weight: <number > 0>")
        if mode == "hard" and "weight" in c:
            self.err(("constraints", "weight"), "found weight with mode hard; allowed: weight only with mode: soft")
        return Constraints(mode, float(c.get("weight", 0.0)))

    def _simulation(self, states, inputs) -> Optional[Simulation]:
        s = self.d.get("simulation")
        if s is None:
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
        if u0 is not None and inputs and not (inputs[0].min <= u0 <= inputs[0].max):
            self.err(path + ("u0",), f"found u0 {u0} outside the input box; allowed: [{inputs[0].min}, {inputs[0].max}]")
        return Simulation(tuple(float(v) for v in s["x0"]), None if u0 is None else float(u0),
                          float(s["duration"]), tuple(refs))
