"""Model -> Plan: every decision about how the controller is computed, and nothing printed.

The plan fixes the scalar, the candidate table, the loop layouts with their update forms,
the specialised first prediction step and the stage-cost accumulators (float and double),
the fixed-point analysis (once), whether pruning is valid and where, the horizon's loop
shape, and what the code will use: which references, which runtime headers and libm
functions. The use-sets come from the SymPy expressions the code will compute, never
from emitted text. The view only names things and prints them.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Dict, FrozenSet, Iterable, List, Optional, Sequence, Tuple

import sympy as sp

from .candidates import CandidateSet, candidate_set
from .errors import GenerationError
from .model import Block, FirstStep, Model, first_step
from . import symbols
from .naming import Naming
from .scalar import Scalar, scalar_for
from .targets import PORTABLE_LOCKSTEP, PORTABLE_SEQUENTIAL, Target, target

# The facts of each target (SIMD width, steps per lock-step pass, the unrolling limit, the
# weight of a fixed-point operation) are in its profile, targets/<folder>/target.toml.

# Pruning checks every this many steps whether a rollout can still win.
PRUNE_EVERY = 5
# More accumulators than this and the rest of the stage cost shares the last one.
MAX_ACCUMULATORS = 4

SEQUENTIAL, LOCKSTEP = "sequential", "lockstep"

# The selection's variables that are no SymPy symbols: the cost and violation of a
# candidate (lane keys beside the symbols of states, inputs and hoists).
COST = sp.Dummy("j")
VIOLATION = sp.Dummy("v")
DOMAIN = sp.Dummy("dom")           # fixed point: a sqrt of a negative value (the candidate is not finite)
LIMITED = sp.Dummy("lim")          # fixed point: a prediction met a limit (the candidate is not feasible)
_SOFT_KEYS: Dict[int, sp.Dummy] = {}


@dataclass(frozen=True)
class ViolationGroup:
    """One violation accumulator of a candidate: the hard states' V_hard (weight None), or
    the V of the soft states that share one weight (docs/design.md, Soft states)."""

    key: object                          # its lane key: VIOLATION for the first
    name: str                            # its C local
    weight: Optional[float]              # None: hard (decides feasibility)
    states: Tuple[int, ...]              # indices of its states


def violation_groups(spec) -> Tuple[ViolationGroup, ...]:
    """The hard group first (when any state is hard), then one group per distinct soft
    weight in order of first appearance, as the reference sums them: each group's V summed
    before it is weighted, so one weight for every state is exactly w * V. Group 0 is
    `v`, which after the candidate's scoring holds the reported violation."""
    hard = tuple(st.index for st in spec.hard_states)
    soft: Dict[float, List[int]] = {}
    for st in spec.states:
        w = spec.soft_weight(st)
        if w is not None:
            soft.setdefault(w, []).append(st.index)
    parts = ([(None, hard)] if hard else []) + [(w, tuple(ix)) for w, ix in soft.items()]
    out = []
    for k, (w, ix) in enumerate(parts):
        key = VIOLATION if k == 0 else _SOFT_KEYS.setdefault(k, sp.Dummy(f"vs{k}"))
        out.append(ViolationGroup(key, Naming.violation_local(k), w, ix))
    return tuple(out)


@dataclass(frozen=True)
class Horizon:
    """Horizon steps as `iterations` passes of a loop over `factor` copies, then
    `remainder` straight copies. Full unrolling is iterations = 0."""

    n_p: int
    factor: int
    iterations: int
    remainder: int
    fell_back: bool

    @property
    def full(self) -> bool:
        return self.iterations == 0


def horizon_shape(n_p: int, unroll, ops_per_step: int, scalar: Scalar, tgt: Target) -> Horizon:
    """Full unrolling emits n_p copies of the horizon step. Above the target's limit of
    operations (n_p x operations per step, a fixed-point one weighing the target's
    fixed_op_weight) the code would mostly grow the instruction-cache footprint: the
    horizon falls back to a loop unrolled by the largest factor under the limit, and
    fixed point to a plain loop (README, codegen.unroll)."""
    ops = max(ops_per_step, 1) * (tgt.fixed_op_weight if scalar.fixed_point else 1)
    if unroll == "full":
        if n_p * ops <= tgt.unroll_ops_limit:
            return Horizon(n_p, n_p, 0, n_p, False)
        factor = 1 if scalar.fixed_point else max(1, min(n_p, tgt.unroll_ops_limit // ops))
        return Horizon(n_p, factor, n_p // factor, n_p % factor, True)
    factor = 1 if unroll == "none" else min(int(unroll), n_p)
    if factor >= n_p:
        return Horizon(n_p, n_p, 0, n_p, False)
    return Horizon(n_p, factor, n_p // factor, n_p % factor, False)


@dataclass(frozen=True)
class Accumulators:
    """The stage cost split for accumulation (float and double): one accumulator per
    weighted monomial, the weights and the input-only terms applied once per candidate."""

    terms: Tuple[Tuple[sp.Symbol, sp.Expr], ...]   # (accumulator, monomial added every step)
    final: sp.Expr        # the horizon's stage sum from the accumulators (+ n_p * input-only terms)
    partial: sp.Expr      # the accumulators' part of it (a lower bound while pruning)


@dataclass(frozen=True)
class LayoutPlan:
    layout: str                          # SEQUENTIAL | LOCKSTEP
    target: Target                       # the profile whose facts shaped it
    model: Model                         # its update forms
    accumulators: Optional[Accumulators]   # float and double
    first: Optional[FirstStep]           # the first prediction step, specialised (float and double)
    horizon: Horizon                     # the generic steps (after a specialised first one)
    steps_per_pass: int                  # lock-step: steps per pass over the lanes (0: none)
    prune: bool
    finite_states: Tuple[int, ...]       # float and double: states the finite test checks itself
    step_reads: FrozenSet[object]        # lane keys (symbols, COST, VIOLATION) a horizon step reads
    select_reads: FrozenSet[object]      # ... and the scoring of a finished candidate
    live_states: Tuple[int, ...]         # states whose locals a candidate needs (all, unless n_p = 1)
    input_first: Tuple[bool, ...]        # per input: the candidate's first loop reads it (hoists, first step)
    # float and double: the lock-step layout's arithmetic (chains in latency order for lanes
    # in flight at once, the violation as max/min excesses doubled once per candidate)
    # rather than the sequential one (fewest live registers, twice the excess per step)
    lane_forms: bool = False

    @property
    def generic_steps(self) -> int:
        return self.horizon.n_p

    @property
    def lockstep(self) -> bool:
        return self.layout == LOCKSTEP


@dataclass(frozen=True)
class Plan:
    model: Model                         # forms for the fewest instructions (sequential layout)
    scalar: Scalar
    candidates: CandidateSet
    layouts: Tuple[LayoutPlan, ...]      # in the order the C file places them
    ops_per_step: int
    npad: int                            # candidates padded to whole SIMD vectors (lock-step)
    order: Tuple[int, ...]               # the order candidates are evaluated in (pruning: middle-out)
    refs_used: Tuple[int, ...]           # states whose reference the code reads
    prevs_used: Tuple[int, ...]          # inputs whose u_prev a move cost reads
    functions: FrozenSet[str]            # SymPy functions the code computes
    fixed: Optional[object] = None       # fixedpoint.FixedPlan (fixed point)
    lockstep_model: Optional[Model] = None   # forms for the shortest chain (lock-step layout)
    target: Optional[Target] = None      # codegen.target; None: portable C, both layouts
    # once per set_params: every layout's parameter-only hoists, kp<k> in both models
    param_hoists: Tuple[Tuple[sp.Symbol, sp.Expr], ...] = ()
    # refinement rounds run one candidate at a time in either layout (2m rollouts each, too
    # few for lanes); in the lock-step layout's build by this plan (its forms, sequentially)
    rounds: Optional[LayoutPlan] = None
    # the disturbance estimator's one-step prediction F(x_k, u_k, d_hat) of the next
    # measurement, over the measured state, the applied input and the estimates
    predictor: Optional[Block] = None

    @property
    def spec(self):
        return self.model.spec

    @property
    def ncand(self) -> int:
        """Candidates of the set (before refinement)."""
        return self.candidates.count

    @property
    def refine(self) -> int:
        return self.spec.candidates.refine

    @property
    def per_round(self) -> int:
        return 2 * self.nu

    @property
    def nrollouts(self) -> int:
        """Rollouts per step: the set and every refinement round's."""
        return self.ncand + self.per_round * self.refine

    @property
    def nu(self) -> int:
        return len(self.candidates.columns)

    def layout(self, name: str) -> Optional[LayoutPlan]:
        return next((lp for lp in self.layouts if lp.layout == name), None)


# ---------------------------------------------------------------------------- decisions

def _candidate_order(n: int) -> Tuple[int, ...]:
    """Middle-out: the adaptive grid's centre is u_prev, usually the best candidate, so
    its cost is known early and prunes the others sooner."""
    mid = (n - 1) // 2
    order = [mid]
    for d in range(1, n):
        for k in (mid + d, mid - d):
            if 0 <= k < n and k not in order:
                order.append(k)
    return tuple(order)


def resolved_layouts(spec) -> List[Tuple[str, Target]]:
    """The layouts the C file holds, in order, each with the profile it is shaped for: the
    target's layout (codegen.layout auto) or the one asked for; without a target, both
    (lock-step for hosts, sequential for MCUs), chosen when compiled."""
    layout = spec.codegen.layout
    if spec.codegen.target is not None:
        t = target(spec.codegen.target)
        return [(t.layout if layout == "auto" else layout, t)]
    portable = [(LOCKSTEP, target(PORTABLE_LOCKSTEP)), (SEQUENTIAL, target(PORTABLE_SEQUENTIAL))]
    return [lt for lt in portable if layout in ("auto", lt[0])]


def check_pruning(spec, model: Model) -> None:
    if not spec.codegen.pruning:
        return
    if spec.codegen.target is not None and resolved_layouts(spec)[0][0] == LOCKSTEP:
        raise GenerationError.at(spec, ("codegen", "pruning"),
                                 f"found pruning with target {spec.codegen.target}, whose layout is lockstep; pruning "
                                 "stops one candidate's rollout early, which the lock-step layout cannot do; "
                                 "allowed: layout sequential, or pruning off")
    if spec.codegen.layout == LOCKSTEP:
        raise GenerationError.at(spec, ("codegen", "pruning"),
                                 "found pruning with layout lockstep; pruning stops one candidate's rollout early, "
                                 "which the lock-step layout (all candidates advance together) cannot do; allowed: "
                                 "layout sequential, or auto (pruning then applies to the sequential build)")
    if spec.cost.Q is None and sp.sympify(model.stage).is_nonnegative is not True:
        raise GenerationError.at(spec, ("cost", "stage"),
                                 f"found pruning with a stage cost SymPy cannot prove non-negative "
                                 f"('{spec.cost.stage_text}'); a partial cost is only a lower bound of the "
                                 "final one if every stage is >= 0; allowed: a stage cost written as a sum of "
                                 "squares or absolute values, or pruning off")
    if model.terminal is not None and sp.sympify(model.terminal).is_nonnegative is not True:
        raise GenerationError.at(spec, ("cost", "terminal"),
                                 f"found pruning with a terminal cost SymPy cannot prove non-negative "
                                 f"('{spec.cost.terminal_text}'); allowed: a non-negative terminal cost, or "
                                 "pruning off")


def stage_accumulators(model: Model) -> Accumulators:
    """Split the stage cost into accumulated monomials and what is applied per candidate.
    Terms free of the state (input-only, e.g. 0.5 u^2) are counted n_p times at the end
    instead of being added at every step."""
    stage = model.stage_block.outputs[0]
    varying = set(model.x) | {s for s, _ in model.stage_block.assignments}
    groups: Dict[sp.Expr, sp.Expr] = {}
    constant = sp.Integer(0)
    for t in sp.Add.make_args(stage):
        if not (t.free_symbols & varying):
            constant += t
            continue
        c, m = t.as_coeff_Mul()
        groups[m] = groups.get(m, sp.Integer(0)) + c
    items = list(groups.items())
    if len(items) > MAX_ACCUMULATORS:
        rest = sp.Add(*[c * m for m, c in items[MAX_ACCUMULATORS - 1:]])
        items = items[:MAX_ACCUMULATORS - 1] + [(rest, sp.Integer(1))]
    terms, partial = [], sp.Integer(0)
    for k, (m, c) in enumerate(items):
        sym = sp.Dummy(f"acc{k}")
        terms.append((sym, m))
        partial += c * sym
    return Accumulators(tuple(terms), partial + model.spec.n_p * constant, partial)


def nan_carriers(model: Model, monomials: Iterable[sp.Expr]) -> set:
    """States that reach one of `monomials` through arithmetic only (no function call in
    between, which might map NaN or Inf to a number): a NaN or Inf in them reaches the
    accumulated sum, which is tested anyway."""
    temps = dict(model.stage_block.assignments)
    out: set = set()

    def walk(e):
        if e.is_Symbol:
            if e in temps:
                walk(temps[e])
            else:
                out.add(e)
            return
        if e.is_Add or e.is_Mul or (e.is_Pow and e.exp.is_Integer and e.exp > 0):
            for a in e.args:
                walk(a)

    for m in monomials:
        walk(m)
    return out


def _lockstep_steps_per_pass(n: int, unroll, tgt: Target) -> int:
    k = max(1, tgt.steps_per_pass) if unroll == "full" else (1 if unroll == "none" else max(1, int(unroll)))
    return min(k, n) if n else 0


def _layout_plan(layout: str, tgt: Target, model: Model, scalar: Scalar, ops: int, fixed,
                 prune: Optional[bool] = None, lane_forms: Optional[bool] = None) -> LayoutPlan:
    spec = model.spec
    accs = first = None
    finite: Tuple[int, ...] = ()
    if not scalar.fixed_point:
        accs = stage_accumulators(model)
        first = first_step(model, [m for _, m in accs.terms], model.stage_block.assignments)
        covered = nan_carriers(model, [m for _, m in accs.terms])
        finite = tuple(k for k, st in enumerate(spec.states) if not (model.x[k] in covered or st.constrained))
    generic = spec.n_p - (1 if first is not None else 0)
    step, select = _reads(layout, model, accs, finite)
    if fixed is not None and fixed.domain:
        step, select = step | {DOMAIN}, select | {DOMAIN}
    if fixed is not None and fixed.limited:
        step, select = step | {LIMITED}, select | {LIMITED}
    hoists = [e for s, e in model.cand_hoists if fixed is None or s.name not in fixed.dropped]
    first_exprs = hoists + ([] if first is None else [e for _, e in first.block.assignments] + list(first.block.outputs))
    if fixed is not None:
        # fixed point drops what only terms below one LSB read: its compiler knows what is read
        names = c_names(model, Naming(spec.name))
        read = lambda k: not isinstance(k, sp.Symbol) or isinstance(k, sp.Dummy) or \
            names.get(k, k.name) in fixed.reads  # noqa: E731
        step, select = frozenset(filter(read, step)), frozenset(filter(read, select))
    if generic == 0:
        step = frozenset()             # no step after the (specialised) first one
    live = tuple(k for k, (x, st) in enumerate(zip(model.x, spec.states))
                 if generic > 0 or x in select or st.constrained)
    if first is not None and generic == 0:
        first = first.restricted(live)
    return LayoutPlan(layout, tgt, model, accs, first, horizon_shape(generic, spec.codegen.unroll, ops, scalar, tgt),
                      _lockstep_steps_per_pass(generic, spec.codegen.unroll, tgt) if layout == LOCKSTEP else 0,
                      (spec.codegen.pruning and layout == SEQUENTIAL) if prune is None else prune, finite, step,
                      select, live,
                      tuple(u in _free(first_exprs) for u in model.us),
                      layout == LOCKSTEP if lane_forms is None else lane_forms)


def _free(exprs: Iterable[sp.Expr]) -> set:
    return set().union(set(), *(sp.sympify(e).free_symbols for e in exprs))


def _reads(layout: str, model: Model, accs: Optional[Accumulators], finite: Sequence[int]):
    """The lane keys a horizon step reads, and those the scoring of a finished candidate
    reads. Every state is rewritten each step; the violation (if any) accumulates; float
    and double accumulate monomials of the stage, fixed point the whole stage into j."""
    terminal = [] if model.terminal_block is None else \
        [e for _, e in model.terminal_block.assignments] + list(model.terminal_block.outputs)
    update = [e for _, e in model.update_block.assignments] + list(model.update_block.outputs)
    stage = [e for _, e in model.stage_block.assignments]
    if accs is not None:
        step = _free(update + stage + [m for _, m in accs.terms]) | {s for s, _ in accs.terms}
        select = _free([accs.final] + terminal) | {model.x[k] for k in finite}
    else:
        step = _free(update + stage + list(model.stage_block.outputs)) | {COST}
        select = _free(terminal)
    groups = {g.key for g in violation_groups(model.spec)}
    step |= set(model.x) | {VIOLATION} | groups
    select |= {COST, VIOLATION} | groups | (set(model.us) if layout == SEQUENTIAL else set())
    return frozenset(step), frozenset(select)


def printed_expressions(lp: LayoutPlan) -> List[sp.Expr]:
    """Every expression the step of a layout computes (the sources of the use-sets)."""
    m = lp.model
    blocks: List[Optional[Block]] = [m.update_block, m.stage_block, m.terminal_block]
    out = [e for _, e in m.ref_hoists] + [e for _, e in m.cand_hoists]
    if lp.first is not None:
        out += [e for _, e in lp.first.hoists]
        blocks.append(lp.first.block)
    if lp.accumulators is not None:
        out += [mono for _, mono in lp.accumulators.terms] + [lp.accumulators.final]
    for b in blocks:
        if b is not None:
            out += [e for _, e in b.assignments] + list(b.outputs)
    return out


def _unify_param_hoists(model: Model, lockstep_model: Optional[Model]):
    """Both layouts' models share one controller state: their parameter-only hoists are
    renamed kp<k> over the union (by expression), which set_params computes once."""
    union: List[sp.Expr] = []
    for m in (model, lockstep_model):
        for _, e in (m.param_hoists if m is not None else ()):
            if e not in union:
                union.append(e)
    if not union:
        return model, lockstep_model, ()
    canon = [symbols.temporary("kp", k) for k in range(len(union))]

    def renamed(m: Optional[Model]) -> Optional[Model]:
        if m is None:
            return None
        sub = {sym: canon[union.index(e)] for sym, e in m.param_hoists}
        fix = lambda e: sp.sympify(e).xreplace(sub)  # noqa: E731
        blk = lambda b: None if b is None else Block(tuple((a, fix(e)) for a, e in b.assignments),  # noqa: E731
                                                      tuple(fix(e) for e in b.outputs))
        return dataclasses.replace(
            m, ref_hoists=tuple((a, fix(e)) for a, e in m.ref_hoists),
            cand_hoists=tuple((a, fix(e)) for a, e in m.cand_hoists), update_block=blk(m.update_block),
            stage_block=blk(m.stage_block), terminal_block=blk(m.terminal_block),
            param_hoists=tuple((sub[a], e) for a, e in m.param_hoists))
    same = lockstep_model is model
    model = renamed(model)
    return model, (model if same else renamed(lockstep_model)), tuple(zip(canon, union))


def build_plan(model: Model, lockstep_model: Optional[Model] = None) -> Plan:
    spec = model.spec
    model, lockstep_model, param_hoists = _unify_param_hoists(model, lockstep_model)
    scalar = scalar_for(spec.codegen.scalar)
    check_pruning(spec, model)
    ops = model.update_block.op_count() + model.stage_block.op_count() + 2 * sum(
        (s.min is not None) + (s.max is not None) for s in spec.states)
    table = candidate_set(spec)
    fixed = None
    if scalar.fixed_point:
        from .fixedpoint import plan_fixed
        fixed = plan_fixed(model, table, c_names(model, Naming(spec.name)))
    layouts = [_layout_plan(layout, tgt, lockstep_model if layout == LOCKSTEP else model, scalar, ops, fixed)
               for layout, tgt in resolved_layouts(spec)]
    # set_params computes the parameter-only hoists: their functions count too
    exprs = [e for lp in layouts for e in printed_expressions(lp)] + [e for _, e in param_hoists]
    free = _free(exprs)
    names = c_names(model, Naming(spec.name))
    refs = tuple(k for k, r in enumerate(model.r) if r in free and (fixed is None or names[r] in fixed.reads))
    prevs = tuple(k for k in range(len(model.us)) if symbols.input_prev(k) in free and
                  (fixed is None or names[symbols.input_prev(k)] in fixed.reads))
    functions = frozenset(type(f).__name__ for e in exprs for f in sp.sympify(e).atoms(sp.Function)) | \
        frozenset(("sqrt" if abs(p.exp) == sp.S.Half else "pow") for e in exprs
                  for p in sp.sympify(e).atoms(sp.Pow) if not p.exp.is_Integer)
    # NPAD is in every header: for the lock-step layout's target, or the portable one's
    vector = next((lp.target for lp in layouts if lp.lockstep),
                  target(spec.codegen.target or PORTABLE_LOCKSTEP)).vector_bytes
    width = max(1, scalar.lanes_per_vector(vector))
    rounds = None
    ls = next((lp for lp in layouts if lp.lockstep), None)
    if spec.candidates.refine and ls is not None:
        # one candidate at a time, in the lock-step forms: the arithmetic of the set's lanes,
        # so a round's candidate and one of the set that tie in exact arithmetic tie in C
        rounds = _layout_plan(SEQUENTIAL, ls.target, ls.model, scalar, ops, fixed, prune=False, lane_forms=True)
    total = table.count + 2 * len(table.columns) * spec.candidates.refine
    # the rounds come after the set, in index order, whatever the set's order
    order = _candidate_order(table.count) if spec.codegen.pruning else tuple(range(table.count))
    return Plan(model, scalar, table, tuple(layouts), ops, -(-table.count // width) * width,
                order + tuple(range(table.count, total)), refs, prevs, functions, fixed, lockstep_model,
                target(spec.codegen.target) if spec.codegen.target else None, param_hoists, rounds,
                predictor_block(model))



def predictor_block(model: Model) -> Optional[Block]:
    """F(x, u, d) of the plant file's integrator, as written (the update forms are chosen
    for the horizon loop; this runs once a step), its stages renamed so that none meets a
    name of the step's outer scope."""
    if model.spec.disturbance is None:
        return None
    from .discretise import discretise
    from .model import _cse_block
    dis = discretise(model.spec.integrator, model.x, model.f, model.dt)
    rename = {s: symbols.temporary("dk", k) for k, (s, _) in enumerate(dis.stages)}
    stages = [(rename[s], e.xreplace(rename)) for s, e in dis.stages]
    return _cse_block([e.xreplace(rename) for e in dis.outputs], "dp", stages)


def c_names(model: Model, naming: Naming) -> Dict[sp.Symbol, str]:
    """The C locals of the model's own symbols: states, references, the input."""
    names: Dict[sp.Symbol, str] = {}
    for s, st in zip(model.x, model.spec.states):
        names[s] = naming.state_local(st.name)
    for s, st in zip(model.r, model.spec.states):
        names[s] = naming.ref_local(st.name)
    for s, i in zip(model.us, model.spec.inputs):
        names[s] = naming.input_local(i.name)
    for k, i in enumerate(model.spec.inputs):
        names[symbols.input_prev(k)] = naming.prev_local(i.name)
    for k, p in enumerate(model.spec.parameters):
        if p.runtime:
            names[symbols.parameter(k)] = naming.param_local(p.name)
    if model.spec.disturbance is not None:
        for k in range(model.spec.disturbance.nd):
            names[symbols.disturbance(k)] = naming.disturbance_local(k)
    return names
