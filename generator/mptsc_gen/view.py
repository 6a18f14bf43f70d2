"""Plan -> View: every name, C type, literal and line of code the templates place.

Templates only iterate over what is here; they make no decisions, and the view makes
none either: it names what the plan decided (naming.py) and prints it, through the step
code of the plan's scalar (code_ieee.py for float and double, code_fixed.py for fixed
point). Every scalar fills the same fields, so one template serves all three.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import List, Optional, Sequence, Tuple

from . import __version__, code_fixed, code_ieee
from .code import BodyCode, ControllerCode, FormatMacro, HostConversion, flag, param_doc
from .lockstep import LockstepPass, LockstepSelection, lockstep_passes, lockstep_selection
from .discretise import NAMES
from .model import chain_length
from .naming import Naming, comment_lines, comment_text
from .plan import LayoutPlan, Plan, PRUNE_EVERY
from .rounds import RoundsCode, rounds_code

RUNTIME_VERSION = 4
RUNTIME_HEADER = "mptsc_runtime.h"

__all__ = ["build_view", "ControllerView", "BodyView", "FormatMacro", "HostConversion", "RUNTIME_HEADER"]


@dataclass(frozen=True)
class TableView:
    name: str
    doc: str
    rows: Tuple[str, ...]        # literal lines, a few values each
    size: str = ""               # the array length (a macro)


@dataclass(frozen=True)
class StateView:
    name: str
    index: int
    macro: str
    ref_local: str
    ref_load: str = ""           # C expression the reference local is read from


@dataclass(frozen=True)
class InputView:
    name: str
    index: int
    macro: str
    local: str
    best: str                    # the best candidate's value so far
    initial: str
    safe: str
    safe_double: str             # the safe input as a double expression (host shim)
    slope: str
    alpha: str                   # where its slope lives in ctl
    host: HostConversion


@dataclass(frozen=True)
class StepCopy:
    comment: str
    prune: bool                  # the pruning check follows this copy


@dataclass(frozen=True)
class HorizonView:
    full: bool
    iterations: int
    loop_copies: Tuple[StepCopy, ...]      # the body of the horizon loop
    straight_copies: Tuple[StepCopy, ...]  # after the loop (all of them when fully unrolled)
    doc: str


@dataclass(frozen=True)
class Lane:
    """A per-candidate variable of the step: in the lock-step layout it lives in an
    array of NPAD lanes between the loops."""

    ctype: str
    name: str
    kind: str                    # "input" (fixed per candidate) | "state" (advances every step)

    @property
    def load(self) -> str:
        """Declaration of the local that a loop iteration reads from the lane."""
        return f"{'const ' if self.kind == 'input' else ''}{self.ctype} {self.name}"


@dataclass(frozen=True)
class BodyView:
    """The candidate loops of one layout, as lines; the template only places them."""

    layout: str                  # "sequential" | "lockstep"
    ref_hoists: Tuple[str, ...]
    cand_input_lines: Tuple[str, ...]   # the candidate's inputs as locals
    cand_inputs: Tuple[Tuple[str, str], ...]   # (local, value) of each (lock-step: the lane loop of its own)
    cand_hoists: Tuple[str, ...]
    cand_init_lines: Tuple[str, ...]
    first_step_lines: Tuple[str, ...]   # l = 1 when specialised (then the horizon covers l = 2..n_p)
    step_lines: Tuple[str, ...]
    prune_lines: Tuple[str, ...]        # sequential with pruning: checked every PRUNE_EVERY steps
    finalize_lines: Tuple[str, ...]
    finite_check: str
    feasible_expr: str
    horizon: HorizonView
    lanes: Tuple[Lane, ...]
    lockstep_passes: Tuple[LockstepPass, ...]
    lockstep_loop: bool
    step_loads: Tuple[Lane, ...]
    step_stores: Tuple[Lane, ...]
    select_loads: Tuple[Lane, ...]
    j_decl: str
    pp_line: str                        # "#if ..." / "#else" before this body, or ""
    order_table: str                    # candidates in this order (pruning), or "" for index order
    better_j: str                       # j beats best_j (index tie-break when the order is not by index)
    better_v: str
    selection: Optional[LockstepSelection] = None   # lock-step: the choice among the lanes
    state_decls: Tuple[str, ...] = ()   # the candidate's state locals (from x unless the first step sets them)
    notes: Tuple[str, ...] = ()         # comment lines before the lanes
    first_loads: Tuple[str, ...] = ()   # lock-step: the inputs the first loop reads from their lanes


@dataclass(frozen=True)
class ParamView:
    name: str
    index: int
    macro: str                   # <NAME>_PARAM_<P>
    default: str
    accept: str                  # C condition on p[index]
    host: HostConversion
    host_accept: str             # C condition on the double v
    doc: str


@dataclass(frozen=True)
class ParamsView:
    m_nparam: str
    nparam: int
    fn_set_params: str
    fn_derive: str               # static: ctl->kp from ctl->param ("" when nothing is derived)
    derive_lines: Tuple[str, ...]
    nkp: int
    entries: Tuple[ParamView, ...]


@dataclass(frozen=True)
class ControllerView:
    prefix: str
    upper: str
    header: str
    source: str
    guard: str
    generator: str
    plant_file: str
    description: Tuple[str, ...]         # comment lines
    runtime_header: str
    extra_includes: Tuple[str, ...]
    runtime_version: int
    runtime_macro: str
    scalar: str
    real_t: str
    cost_t: str
    viol_t: str
    c_type: str
    cost_c_type: str
    viol_c_type: str
    ctl_t: str
    fn_init: str
    fn_step: str
    fn_candidates: str
    fn_saturations: str
    fn_limits: str
    m_nx: str
    m_nu: str
    m_ncand: str
    m_np: str
    m_dt: str
    nx: int
    ncand: int
    n_p: int
    dt: str
    zero: str
    cost_zero: str
    viol_zero: str
    states: Tuple[StateView, ...]
    measured_lines: Tuple[str, ...]      # fixed: the measurement limited to the ranges, once per step
    refs_used: Tuple[StateView, ...]
    limited_lines: Tuple[str, ...]       # fixed: how many of x and r the step limited (ctl->limited)
    constrained: bool
    inputs: Tuple[InputView, ...]
    nu: int
    prev_lines: Tuple[str, ...]          # the previous inputs a move cost reads, once per step
    up_lines: Tuple[str, ...]            # the grids' centres and slopes, once per step
    candidates_lines: Tuple[str, ...]
    affine_grid: bool
    tables: Tuple[TableView, ...]
    doc_lines: Tuple[str, ...]
    scalar_doc: Tuple[str, ...]
    formats: Tuple[FormatMacro, ...]
    fixed: bool
    includes: Tuple[str, ...]
    input_finite_check: str
    viol_out: str                # the chosen candidate's violation V from best_v
    host_x: Tuple[HostConversion, ...]
    host_cost: str               # C expression of `raw` (cost_t) as double J
    host_violation: str          # C expression of `raw` (viol_t) as double V
    runtime: Tuple[str, ...]     # the runtime headers to copy beside the generated files
    bodies: Tuple[BodyView, ...] = ()
    pp_end: str = ""
    order_tables: Tuple[TableView, ...] = ()
    m_npad: str = ""
    npad: int = 0
    layout_macro: str = ""
    layout_doc: Tuple[str, ...] = ()
    fixed_plan: object = None        # FixedPlan (fixed only), for the generation report
    chain: Tuple[Tuple[str, int, int], ...] = ()   # (layout, chain before, after), for the report
    rounds: Optional[RoundsCode] = None          # refinement rounds
    rounds_body: Optional[BodyView] = None       # the sequential body the lock-step layout's rounds run
    nrollouts: int = 0
    params: Optional[ParamsView] = None         # run-time parameters
    host_to_q: str = ""              # the host shim's double -> Q conversion (fixed only)
    estimator: object = None                     # code.EstimatorCode, with a disturbance model


# ---------------------------------------------------------------------------- helpers

def _rows(values: Sequence[str], per_row: int = 4) -> Tuple[str, ...]:
    items = list(values)
    return tuple(", ".join(items[k:k + per_row]) + ("," if k + per_row < len(items) else "")
                 for k in range(0, len(items), per_row))


def _padded(values: Sequence[str], n: int) -> List[str]:
    """A table's values for n entries: the padding repeats the last value."""
    return list(values) + [values[-1]] * (n - len(values))


def _parameter_doc(p) -> str:
    value = f"{float(p.value):g}"
    text = " ".join(p.text.split())
    return f"{p.name} = {value}" if text in (value, repr(float(p.value))) or _is_number_text(text) \
        else f"{p.name} = {text} = {value}"


def _is_number_text(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def _doc_lines(plan: Plan) -> List[str]:
    spec = plan.spec
    out = [f"Plant (continuous time), integrated by {NAMES[spec.integrator]} with dt = {spec.sample_time:g} s:"]
    for st, text in zip(spec.states, spec.dynamics_text):
        out.append(f"  {st.name}' = {text}")
    folded = [p for p in spec.parameters if not p.runtime]
    if folded:
        out.append("Parameters (folded): " + ", ".join(_parameter_doc(p) for p in folded))
    if spec.runtime_parameters:
        out.append("Run-time parameters (set_params, in this order): " +
                   "; ".join(param_doc(p) for p in spec.runtime_parameters))
    out.append("States (index: name, constraint, range):")
    for st in spec.states:
        lo = "-inf" if st.min is None else f"{st.min:g}"
        hi = "+inf" if st.max is None else f"{st.max:g}"
        cons = f"[{lo}, {hi}]" if st.constrained else "unconstrained"
        rng = f"[{st.range[0]:g}, {st.range[1]:g}]" if st.range else "-"
        out.append(f"  {st.index}: {st.name}, {cons}, range {rng}")
    for i in spec.inputs:
        out.append(f"Input {i.name} in [{i.min:g}, {i.max:g}], initial {i.initial:g}, safe {i.safe:g}.")
    out.append(f"Horizon: t_p = {spec.horizon:g} s = {spec.n_p} samples; the input is held over the horizon.")
    if spec.cost.Q is not None:
        out.append("Cost: J = dt * sum_{l=1..n_p} (x_l - r)^T Q (x_l - r)" +
                   (" + terminal(x_np, r)" if spec.cost.terminal is not None else ""))
        out.append("  Q = " + "; ".join(" ".join(f"{v:g}" for v in row) for row in spec.cost.Q))
    else:
        out.append(f"Cost: J = dt * sum_{{l=1..n_p}} stage, stage = {spec.cost.stage_text}")
    if spec.cost.terminal is not None:
        out.append(f"  terminal = {spec.cost.terminal_text}")
    out += _candidate_doc(plan)
    own = [st for st in spec.states if st.constrained and st.soft is not None]
    if spec.constraints.mode == "hard" and not own:
        out.append("Constraints: hard (the cheapest feasible candidate wins; if none is feasible, the "
                   "least violation).")
    elif spec.constraints.mode == "soft" and not own:
        out.append(f"Constraints: soft (J += {spec.constraints.weight:g} * V; every candidate counts as feasible).")
    else:
        soft = ", ".join(f"{st.name} (J += {spec.soft_weight(st):g} * V_{st.name})"
                         for st in spec.states if spec.soft_weight(st) is not None)
        hard = ", ".join(st.name for st in spec.hard_states)
        out.append(f"Constraints: soft {soft}; " + (
            f"hard {hard} (feasible: the hard states within their bounds; the cheapest feasible candidate wins, "
            "if none is feasible the least violation of the hard states)." if hard else
            "every candidate counts as feasible."))
    out.append("Ties go to the lower candidate index. Execution time is the same every step.")
    return out


def _grid_doc(t) -> str:
    if t.grid == "adaptive":
        return f"adaptive polynomial grid (order {t.order}, slope {t.slope:g}), dense around u_prev"
    return "linear grid over the input box"


def _candidate_doc(plan: Plan) -> List[str]:
    cs = plan.candidates
    if plan.nu == 1:
        return [f"Candidates: {cs.count}, {_grid_doc(cs.grids[0])}."]
    how = ("every combination of the inputs' grids (row-major, the first input slowest)" if cs.kind == "product"
           else "a star: u_prev, then each input's grid with the others at u_prev")
    return [f"Candidates: {cs.count}, {how}:"] + [f"  {i.name}: {g.count} points, {_grid_doc(g)}."
                                                   for i, g in zip(plan.spec.inputs, cs.grids)]


def _horizon(plan: Plan, lp: LayoutPlan) -> HorizonView:
    """The generic horizon steps (all, or l = 2..n_p after a specialised first step) as a
    loop and straight copies; with pruning, a check after every PRUNE_EVERY-th step."""
    h, first, prune = lp.horizon, lp.first is not None, lp.prune
    if lp.lockstep:
        per = lp.steps_per_pass
        doc = f"{h.n_p} step(s) in passes over every lane, {per} step(s) per pass"
    elif h.full:
        doc = f"fully unrolled ({plan.spec.n_p} steps)"
    else:
        doc = f"a loop of {h.iterations} x {h.factor} step(s)" + (f" + {h.remainder}" if h.remainder else "")
        if h.fell_back:
            doc += (" (full unrolling would exceed the size limit; see codegen.unroll)")
    if first:
        doc += "; the first step is specialised"
    loop = tuple(StepCopy(f"step {k + 1} of {h.factor}", prune and (k + 1) % PRUNE_EVERY == 0 or
                          (prune and k + 1 == h.factor)) for k in range(h.factor)) if not h.full else ()
    start = (1 if first else 0) + (0 if h.full else h.iterations * h.factor)
    straight = tuple(StepCopy(f"l = {start + k + 1}" if h.full else f"remainder {k + 1}",
                              prune and ((start + k + 1) % PRUNE_EVERY == 0) and k + 1 < h.remainder)
                     for k in range(h.remainder))
    return HorizonView(h.full, h.iterations, loop, straight, doc)


def _prev_lines(plan: Plan, naming: Naming, cc: ControllerCode) -> Tuple[str, ...]:
    """The previous inputs a move cost reads: as held (float, double), or limited to the
    input's box (fixed point, whose analysis assumes it there)."""
    real_t = naming.sym("real_t")
    out = []
    for j in plan.prevs_used:
        inp = plan.spec.inputs[j]
        value = f"ctl->u_prev[{j}]"
        if plan.scalar.fixed_point:
            fi = plan.fixed.inputs[j]
            value = f"mptsc_q_clamp({value}, {fi.lo}, {fi.hi})"
        out.append(f"const {real_t} {naming.prev_local(inp.name)} = {value};")
    return tuple(out)


def _limited_lines(naming: Naming, spec, refs_used) -> Tuple[str, ...]:
    """ctl->limited: the measured states and the references in use that the box changed."""
    terms = [flag(f"{naming.measured_local(st.name)} != x[{st.index}]") for st in spec.states]
    terms += [flag(f"{sv.ref_local} != r[{sv.index}]") for sv in refs_used]
    unread = () if refs_used else ("(void)r;   /* no cost term at this precision reads the reference */",)
    return (f"ctl->limited = {' + '.join(terms)};",) + unread


def _code_module(plan: Plan):
    return code_fixed if plan.scalar.fixed_point else code_ieee


def _body(plan: Plan, lp: LayoutPlan, cc: ControllerCode, bc: BodyCode, naming: Naming, pp_line: str,
          rounds: Optional[RoundsCode] = None) -> BodyView:
    spec = plan.spec
    real_t = naming.sym("real_t")
    lanes = []
    keys = []
    for key, ctype, name in bc.lane_names:
        kind = "input" if key in lp.model.us or key in {s for s, _ in lp.model.cand_hoists} else "state"
        lanes.append(Lane(ctype, name, kind))
        keys.append(key)
    first = lp.first is not None
    inputs = cc.inputs
    passes = lockstep_passes(lp.generic_steps, lp.steps_per_pass) if lp.lockstep else ()
    state_decls = tuple(f"{real_t} {naming.state_local(spec.states[k].name)};" if first else
                        f"{real_t} {naming.state_local(spec.states[k].name)} = {cc.x_loads[k]};"
                        for k in lp.live_states)
    model = lp.model
    scaled = [(naming.state_local(st.name), st.name, model.state_scale(k)) for k, st in enumerate(spec.states)
              if model.state_scale(k) != 1]
    notes = ()
    if scaled:
        notes = ("/* State scaling: " + ", ".join(f"{loc} holds {name} / {float(d):.9g}" for loc, name, d in scaled) +
                 " (a shorter chain per step; see the generation report). */",)
    pairs = list(zip(keys, lanes))
    selection = lockstep_selection(plan, naming, bc.finite_check, bc.feasible_expr) if lp.lockstep else None
    # the scoring reads a lane only where its lines name it: fixed point drops a cost term
    # below its resolution (a state whose range is tiny), and a load of a value nothing
    # reads does not compile under -Werror
    scoring = "\n".join(bc.finalize_lines + ((selection.prelude_lines + selection.lane_lines) if selection else ()))
    scored = {ln.name for ln in lanes if re.search(rf"\b{re.escape(ln.name)}\b", scoring)}
    return BodyView(
        layout=lp.layout, ref_hoists=bc.ref_hoists,
        cand_input_lines=tuple(f"const {real_t} {i.local} = {i.expr};" for i in inputs) if rounds is None or
        lp.lockstep else tuple(f"const {real_t} {i.local} = {rounds.input_expr(j, i.expr, naming.macro('NCAND'))};"
                               for j, i in enumerate(inputs)) + rounds.store_lines,
        cand_inputs=tuple((i.local, i.expr) for i in inputs), cand_hoists=bc.cand_hoists, cand_init_lines=bc.cand_init_lines,
        first_step_lines=bc.first_step_lines, step_lines=bc.step_lines, prune_lines=bc.prune_lines,
        finalize_lines=bc.finalize_lines, finite_check=bc.finite_check, feasible_expr=bc.feasible_expr,
        horizon=_horizon(plan, lp), lanes=tuple(lanes), lockstep_passes=passes,
        lockstep_loop=any(p.iterations > 1 for p in passes),
        step_loads=tuple(ln for k, ln in pairs if k in lp.step_reads),
        step_stores=tuple(ln for k, ln in pairs if ln.kind == "state" and k in lp.step_reads),
        select_loads=tuple(ln for k, ln in pairs if k in lp.select_reads and ln.name in scored),
        j_decl=bc.j_decl, pp_line=pp_line, order_table=naming.sym("cand_order") if lp.prune else "",
        better_j="((j < best_j) || ((j == best_j) && (i < best)))" if lp.prune else "j < best_j",
        better_v="((v < best_v) || ((v == best_v) && (i < best)))" if lp.prune else "v < best_v",
        selection=selection,
        state_decls=state_decls, notes=notes,
        first_loads=tuple(i.local for i, used in zip(inputs, lp.input_first) if used))


def _lane_bytes(plan: Plan, naming: Naming, body: BodyView) -> int:
    """Bytes of the lock-step body's per-lane arrays (the bulk of its stack)."""
    s = plan.scalar
    size = {naming.sym("real_t"): s.real_bytes, naming.sym("cost_t"): s.cost_bytes,
            naming.sym("viol_t"): s.cost_bytes, "int32_t": 4}
    types = [ln.ctype for ln in body.lanes] + [t for t, _ in body.selection.arrays]
    return plan.npad * sum(size[t] for t in types)


def plant_file_name(spec) -> str:
    """The plant file's name as the generated comments quote it."""
    return comment_text(spec.file.replace("\\", "/").rsplit("/", 1)[-1])


# ---------------------------------------------------------------------------- the view

def build_view(plan: Plan) -> ControllerView:
    spec = plan.spec
    naming = Naming(spec.name)
    code = _code_module(plan)
    cc = code.controller_code(plan, naming)
    layout = spec.codegen.layout
    macro = naming.macro("LOCKSTEP")
    both = len(plan.layouts) > 1
    pp = {"lockstep": f"#if {macro}", "sequential": "#else /* one candidate at a time */"}
    rounds = rounds_code(plan, naming, cc.inputs, cc.midpoints)
    bodies = tuple(_body(plan, lp, cc, code.body_code(plan, lp, naming), naming, pp[lp.layout] if both else "",
                         rounds) for lp in plan.layouts)
    rounds_body = None
    if plan.rounds is not None:
        rounds_body = _body(plan, plan.rounds, cc, code.body_code(plan, plan.rounds, naming), naming, "", rounds)
    states = tuple(StateView(st.name, st.index, naming.macro(f"X_{st.name}"),
                             naming.ref_local(st.name), cc.ref_loads[st.index]) for st in spec.states)
    refs_used = tuple(states[k] for k in plan.refs_used)
    lockstep = plan.layout("lockstep") is not None
    size = naming.macro("NPAD") if lockstep else naming.macro("NCAND")
    entries = plan.npad if lockstep else plan.ncand
    tables = tuple(TableView(t.name, t.doc, _rows(_padded(t.values, entries)), size) for t in cc.tables)
    order_tables = tuple(TableView(b.order_table, "evaluation order (pruning: middle-out)",
                                   _rows([str(k) for k in plan.order]),
                                   rounds.m_nrollouts if rounds else naming.macro("NCAND"))
                         for b in bodies if b.order_table)
    if both:
        layout_doc = (f"Loop layout: {macro} 1 = all candidates advance together in arrays of {plan.npad} lanes",
                      "(vectorises on hosts), 0 = one candidate at a time with its state in registers (MCUs).",
                      "Default: 0 on ARM, 1 elsewhere; define it before including this header to choose.")
    elif plan.target is not None:
        layout_doc = (f"Target: {plan.target.name}, {plan.target.description} (codegen.target);",
                      f"loop layout {plan.layouts[0].layout}.")
    else:
        layout_doc = (f"Loop layout: {layout} (codegen.layout).",)
    for b in bodies:
        if b.layout == "lockstep":
            layout_doc += (f"Stack of the lock-step step: {_lane_bytes(plan, naming, b):,} bytes of lane arrays "
                           f"({plan.npad} lanes) besides a few locals.",)
    chain = tuple((lp.layout, chain_length(lp.model.naive_block), chain_length(lp.model.update_block))
                  for lp in plan.layouts)
    header = f"{spec.name}_mptsc.h"
    fixed = plan.scalar.fixed_point
    estimator = None
    if spec.disturbance is not None:
        estimator = code.estimator_code(plan, naming, [i.best for i in cc.inputs])
    return ControllerView(
        prefix=spec.name, upper=naming.upper, header=header, source=f"{spec.name}_mptsc.c",
        guard=naming.guard(header), generator=f"mptsc-gen {__version__}",
        plant_file=plant_file_name(spec), description=comment_lines(spec.description),
        runtime_header=RUNTIME_HEADER, extra_includes=cc.extra_includes, runtime_version=RUNTIME_VERSION,
        runtime_macro=naming.macro("MPTSC_RUNTIME_VERSION"), scalar=plan.scalar.name,
        real_t=naming.sym("real_t"), cost_t=naming.sym("cost_t"), viol_t=naming.sym("viol_t"),
        c_type=cc.c_type, cost_c_type=cc.cost_c_type, viol_c_type=cc.viol_c_type,
        ctl_t=naming.sym("ctl_t"), fn_init=naming.sym("init"), fn_step=naming.sym("step"),
        fn_candidates=naming.sym("candidates"), fn_saturations=naming.sym("saturations"),
        fn_limits=naming.sym("limits"),
        m_nx=naming.macro("NX"), m_nu=naming.macro("NU"), m_ncand=naming.macro("NCAND"),
        m_np=naming.macro("NP"), m_dt=naming.macro("DT"), nx=len(states), ncand=plan.ncand, n_p=spec.n_p,
        dt=cc.dt, zero=cc.zero, cost_zero=cc.cost_zero, viol_zero=cc.viol_zero,
        states=states, measured_lines=cc.measured_lines, refs_used=refs_used,
        limited_lines=_limited_lines(naming, spec, refs_used) if fixed else (),
        constrained=any(st.constrained for st in spec.states),
        inputs=tuple(InputView(i.name, j, naming.macro(f"U_{i.name}"), i.local, i.best, i.initial, i.safe,
                               i.safe_double, i.slope, i.alpha, i.host) for j, i in enumerate(cc.inputs)),
        nu=plan.nu, prev_lines=_prev_lines(plan, naming, cc), up_lines=cc.up_lines,
        candidates_lines=cc.candidates_lines, affine_grid=any(c.affine for c in plan.candidates.columns),
        tables=tables,
        doc_lines=tuple(comment_text(ln) for ln in _doc_lines(plan) + list(estimator.doc if estimator else ())),
        scalar_doc=cc.scalar_doc,
        formats=cc.formats, fixed=fixed, includes=cc.includes, input_finite_check=cc.input_finite_check,
        viol_out=cc.viol_out, host_x=cc.host_x, host_cost=cc.host_cost,
        host_violation=cc.host_violation, runtime=(RUNTIME_HEADER,) + cc.runtime, bodies=bodies,
        pp_end="#endif" if both else "", order_tables=order_tables, m_npad=naming.macro("NPAD"), npad=plan.npad,
        layout_macro=macro if both else "", layout_doc=layout_doc, fixed_plan=plan.fixed, chain=chain,
        rounds=rounds, rounds_body=rounds_body, nrollouts=plan.nrollouts, params=_params_view(cc, naming),
        host_to_q=naming.host_to_q, estimator=estimator)


def _params_view(cc: ControllerCode, naming: Naming) -> Optional[ParamsView]:
    pc = cc.params
    if pc is None:
        return None
    entries = tuple(ParamView(n, k, naming.macro(f"PARAM_{n}"), d, a, h, ha, doc)
                    for k, (n, d, a, h, ha, doc) in enumerate(zip(pc.names, pc.defaults, pc.accepts, pc.host,
                                                                   pc.host_accepts, pc.docs)))
    return ParamsView(naming.macro("NPARAM"), len(entries), naming.sym("set_params"),
                      naming.sym("derive") if pc.nkp else "", pc.derive_lines, pc.nkp, entries)


def runtime_names(view: ControllerView) -> Tuple[str, ...]:
    """The runtime headers the generated files need."""
    return view.runtime
