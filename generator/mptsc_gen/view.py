"""Plan -> View: every name, C type, literal and line of code the templates place.

Templates only iterate over what is here; they make no decisions.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence, Tuple

import sympy as sp

from . import __version__
from .cprint import CExprPrinter, literal
from .model import Block, Model
from .naming import Naming
from .plan import Plan

RUNTIME_VERSION = 1
RUNTIME_HEADER = "mptsc_runtime.h"

C_TYPES = {"float": "float", "double": "double"}


@dataclass(frozen=True)
class TableView:
    name: str
    doc: str
    rows: Tuple[str, ...]        # literal lines, a few values each


@dataclass(frozen=True)
class StateView:
    name: str
    index: int
    macro: str
    local: str
    ref_local: str
    doc: str


@dataclass(frozen=True)
class HorizonView:
    full: bool
    copies: int                  # copies of the step inside the loop (or in total if full)
    iterations: int
    remainder: int
    doc: str


@dataclass(frozen=True)
class ControllerView:
    prefix: str
    upper: str
    header: str
    source: str
    guard: str
    generator: str
    plant_file: str
    description: str
    runtime_header: str
    runtime_version: int
    runtime_macro: str
    real_t: str
    cost_t: str
    c_type: str
    ctl_t: str
    fn_init: str
    fn_step: str
    fn_candidates: str
    m_nx: str
    m_nu: str
    m_ncand: str
    m_np: str
    m_dt: str
    nx: int
    ncand: int
    n_p: int
    dt_doc: str
    dt: str
    zero: str
    one: str
    states: Tuple[StateView, ...]
    refs_used: Tuple[StateView, ...]
    constrained: bool
    input_name: str
    input_macro: str
    input_local: str
    u_min: str
    u_max: str
    u_initial: str
    u_safe: str
    slope: str
    clamp: str
    affine_grid: bool
    tables: Tuple[TableView, ...]
    table_a: str
    table_b: str
    table_c: str
    doc_lines: Tuple[str, ...]
    includes: Tuple[str, ...]
    ref_hoists: Tuple[str, ...]
    cand_hoists: Tuple[str, ...]
    step_lines: Tuple[str, ...]
    terminal_lines: Tuple[str, ...]
    has_terminal: bool
    soft: bool
    soft_weight: str
    finite_check: str
    input_finite_check: str
    horizon: HorizonView


class _Emitter:
    def __init__(self, plan: Plan, naming: Naming):
        self.plan = plan
        self.model = plan.model
        self.scalar = plan.scalar
        self.naming = naming
        self.real_t = naming.sym("real_t")
        m = self.model
        names: Dict[sp.Symbol, str] = {}
        for s, st in zip(m.x, m.spec.states):
            names[s] = naming.state_local(st.name)
        for s, st in zip(m.r, m.spec.states):
            names[s] = naming.ref_local(st.name)
        names[m.u] = naming.input_local(m.spec.input.name)
        self.names = names
        self.printer = CExprPrinter(self.scalar, names)

    def lit(self, v) -> str:
        return literal(float(v), self.scalar)

    def expr(self, e: sp.Expr) -> str:
        return self.printer.doprint(e)

    def decl(self, sym: sp.Symbol, e: sp.Expr) -> str:
        return f"const {self.real_t} {sym.name} = {self.expr(e)};"

    def block(self, block: Block) -> List[str]:
        return [self.decl(s, e) for s, e in block.assignments]


def _table(name: str, doc: str, values: Sequence, lit, per_row: int = 4) -> TableView:
    items = [lit(v) for v in values]
    rows = tuple(", ".join(items[k:k + per_row]) + ("," if k + per_row < len(items) else "")
                 for k in range(0, len(items), per_row))
    return TableView(name, doc, rows)


def _doc_lines(model: Model, plan: Plan) -> List[str]:
    spec = model.spec
    out = []
    out.append(f"Plant (continuous time), integrated by explicit Euler with dt = {spec.sample_time:g} s:")
    for st, e in zip(spec.states, spec.dynamics):
        out.append(f"  {st.name}' = {sp.sstr(e)}")
    if spec.parameters:
        out.append("Parameters (folded): " + ", ".join(f"{n} = {v:g}" for n, v in spec.parameters))
    out.append("States (index: name, constraint, range):")
    for st in spec.states:
        lo = "-inf" if st.min is None else f"{st.min:g}"
        hi = "+inf" if st.max is None else f"{st.max:g}"
        cons = f"[{lo}, {hi}]" if st.constrained else "unconstrained"
        rng = f"[{st.range[0]:g}, {st.range[1]:g}]" if st.range else "-"
        out.append(f"  {st.index}: {st.name}, {cons}, range {rng}")
    i = spec.input
    out.append(f"Input {i.name} in [{i.min:g}, {i.max:g}], initial {i.initial:g}, safe {i.safe:g}.")
    out.append(f"Horizon: t_p = {spec.horizon:g} s = {spec.n_p} samples; the input is held over the horizon.")
    if spec.cost.Q is not None:
        out.append("Cost: J = dt * sum_{l=1..n_p} (x_l - r)^T Q (x_l - r)" +
                   (" + terminal(x_np, r)" if spec.cost.terminal is not None else ""))
        out.append("  Q = " + "; ".join(" ".join(f"{v:g}" for v in row) for row in spec.cost.Q))
    else:
        out.append(f"Cost: J = dt * sum_{{l=1..n_p}} stage, stage = {sp.sstr(spec.cost.stage)}")
    if spec.cost.terminal is not None:
        out.append(f"  terminal = {sp.sstr(spec.cost.terminal)}")
    c = spec.candidates
    if c.grid == "adaptive":
        out.append(f"Candidates: {c.count}, adaptive polynomial grid (order {c.order}, slope {c.slope:g}), "
                   "dense around u_prev.")
    else:
        out.append(f"Candidates: {c.count}, linear grid over the input box.")
    if spec.constraints.mode == "hard":
        out.append("Constraints: hard (the cheapest feasible candidate wins; if none is feasible, the "
                   "least violation).")
    else:
        out.append(f"Constraints: soft (J += {spec.constraints.weight:g} * V; every candidate counts as feasible).")
    out.append("Ties go to the lower candidate index. Execution time is the same every step.")
    return out


def _horizon_doc(plan: Plan) -> str:
    h = plan.horizon
    if h.full:
        return f"fully unrolled ({h.n_p} steps)"
    text = f"a loop of {h.iterations} x {h.factor} step(s)" + (f" + {h.remainder}" if h.remainder else "")
    if h.fell_back:
        text += (f" (full unrolling would exceed {plan.horizon.n_p * plan.ops_per_step} > limit "
                 "operations, see codegen.unroll)")
    return text


def build_view(plan: Plan) -> ControllerView:
    model = plan.model
    spec = model.spec
    naming = Naming(spec.name)
    em = _Emitter(plan, naming)
    s = plan.scalar
    real_t = em.real_t
    zero, one = em.lit(0), em.lit(1)

    states = tuple(StateView(st.name, st.index, naming.macro(f"X_{st.name}"), naming.state_local(st.name),
                             naming.ref_local(st.name), f"state {st.name}") for st in spec.states)
    used = set()
    for blk in (model.update_block, model.stage_block, model.terminal_block):
        if blk is not None:
            for _, e in blk.assignments:
                used |= e.free_symbols
            for e in blk.outputs:
                used |= e.free_symbols
    for _, e in model.ref_hoists + model.cand_hoists:
        used |= e.free_symbols
    refs_used = tuple(sv for sv, sym in zip(states, model.r) if sym in used)
    u_local = naming.input_local(spec.input.name)
    table = plan.table
    tables = []
    if table.affine:
        tables.append(_table(naming.sym("cand_a"), "a_i", table.a, em.lit))
        tables.append(_table(naming.sym("cand_b"), "b_i", table.b, em.lit))
        tables.append(_table(naming.sym("cand_c"), "c_i", table.c, em.lit))
    else:
        tables.append(_table(naming.sym("cand_a"), "u_i", table.a, em.lit))

    # one horizon step: update, then cost and violation of the new state
    step: List[str] = []
    step += em.block(model.update_block)
    nxt = []
    for st, e in zip(spec.states, model.update_block.outputs):
        nxt.append(f"const {real_t} n_{st.name} = {em.expr(e)};")
    step += nxt
    step += [f"{naming.state_local(st.name)} = n_{st.name};" for st in spec.states]
    step += em.block(model.stage_block)
    step.append(f"j += {em.expr(model.stage_block.outputs[0])};")
    viol = []
    for st in spec.states:
        xl = naming.state_local(st.name)
        if st.max is not None:
            viol.append(f"mptsc_pos_{s[0]}({xl} - {em.lit(st.max)})")
        if st.min is not None:
            viol.append(f"mptsc_pos_{s[0]}({em.lit(st.min)} - {xl})")
    if viol:
        step.append("v += " + " + ".join(viol) + ";")

    terminal_lines: List[str] = []
    if model.terminal_block is not None:
        terminal_lines += em.block(model.terminal_block)
        terminal_lines.append(f"j += {em.expr(model.terminal_block.outputs[0])};")

    ref_hoists = tuple(em.decl(sym, e) for sym, e in model.ref_hoists)
    cand_hoists = tuple(em.decl(sym, e) for sym, e in model.cand_hoists)

    constrained = any(st.constrained for st in spec.states)
    finite = " && ".join([f"MPTSC_ISFINITE({x})" for x in ["j"] + (["v"] if constrained else [])
                          + [st.local for st in states]])
    in_finite = " && ".join([f"MPTSC_ISFINITE(x[{k}])" for k in range(len(states))] +
                            [f"MPTSC_ISFINITE(r[{k}])" for k in range(len(states))])

    includes = []
    if em.printer.used_functions - {"max", "min", "sign"}:
        includes.append("<math.h>")

    h = plan.horizon
    horizon = HorizonView(h.full, h.factor, h.iterations, h.remainder, _horizon_doc(plan))
    header = f"{spec.name}_mptsc.h"
    source = f"{spec.name}_mptsc.c"
    return ControllerView(
        prefix=spec.name, upper=naming.upper, header=header, source=source, guard=naming.guard(header),
        generator=f"mptsc-gen {__version__}", plant_file=_basename(spec.file),
        description=spec.description, runtime_header=RUNTIME_HEADER, runtime_version=RUNTIME_VERSION,
        runtime_macro=naming.macro("MPTSC_RUNTIME_VERSION"),
        real_t=real_t, cost_t=naming.sym("cost_t"), c_type=C_TYPES[s], ctl_t=naming.sym("ctl_t"),
        fn_init=naming.sym("init"), fn_step=naming.sym("step"), fn_candidates=naming.sym("candidates"),
        m_nx=naming.macro("NX"), m_nu=naming.macro("NU"), m_ncand=naming.macro("NCAND"),
        m_np=naming.macro("NP"), m_dt=naming.macro("DT"),
        nx=len(states), ncand=table.count, n_p=spec.n_p, dt_doc=f"{spec.sample_time:g}", dt=em.lit(spec.sample_time),
        zero=zero, one=one, states=states, refs_used=refs_used, constrained=constrained,
        input_name=spec.input.name, input_macro=naming.macro(f"U_{spec.input.name}"), input_local=u_local,
        u_min=em.lit(spec.input.min), u_max=em.lit(spec.input.max), u_initial=em.lit(spec.input.initial),
        u_safe=em.lit(spec.input.safe), slope=em.lit(table.slope), clamp=f"mptsc_clamp_{s[0]}",
        affine_grid=table.affine, tables=tuple(tables), table_a=naming.sym("cand_a"),
        table_b=naming.sym("cand_b"), table_c=naming.sym("cand_c"),
        doc_lines=tuple(_doc_lines(model, plan)), includes=tuple(includes),
        ref_hoists=ref_hoists, cand_hoists=cand_hoists, step_lines=tuple(step),
        terminal_lines=tuple(terminal_lines), has_terminal=bool(terminal_lines),
        soft=spec.constraints.mode == "soft", soft_weight=em.lit(spec.constraints.weight),
        finite_check=finite, input_finite_check=in_finite, horizon=horizon)


def _basename(path: str) -> str:
    return path.replace("\\", "/").rsplit("/", 1)[-1]
