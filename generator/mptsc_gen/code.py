"""What the step code of a scalar hands the view: typed pieces, the same for every scalar.

code_ieee.py (float, double) and code_fixed.py (fixed point) each fill a ControllerCode
(what one controller needs whatever its layout: types, literals, the candidate function,
formats, host conversions) and a BodyCode per layout (the lines of its loops). The
candidate function, the lanes and the feasibility test are the same for every scalar
and live here once.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional, Sequence, Tuple

import sympy as sp

from . import symbols
from .cprint import literal
from .naming import Naming
from .code_flags import flag
from .plan import COST, DOMAIN, LIMITED, LayoutPlan, Plan, violation_groups


@dataclass(frozen=True)
class Table:
    """A constant table of the candidates: its name, a comment and its values (as literals)."""

    name: str
    doc: str
    values: Tuple[str, ...]


@dataclass(frozen=True)
class HostConversion:
    """How the host shim converts one signal between double and real_t."""

    to_real: str                 # C expression of the value `v` (double) as real_t
    to_double: str               # C expression of the raw value `raw` as double


@dataclass(frozen=True)
class FormatMacro:
    """Q format of one signal (fixed only): a comment and its macro definitions."""

    doc: str
    lines: Tuple[str, ...]


@dataclass(frozen=True)
class EstimatorCode:
    """The disturbance estimator's lines for the step and init, and its host conversions."""

    m_nd: str                    # the number of disturbance estimates
    nd: int
    init_lines: Tuple[str, ...]
    update_lines: Tuple[str, ...]    # d_hat from the measurement and the last prediction
    load_lines: Tuple[str, ...]      # the step's copies of d_hat (what the model reads)
    predict_lines: Tuple[str, ...]   # x_pred from the applied input
    host_d: Tuple["HostConversion", ...]
    doc: Tuple[str, ...]
    # x_pred from the host; fixed point limits it to the box, as the step stores it (the
    # update's proofs read it there); empty: the states' own conversions
    host_x_pred: Tuple["HostConversion", ...] = ()


@dataclass(frozen=True)
class InputCode:
    """One input as the step code names and writes it."""

    name: str
    local: str                   # the candidate's value, u_<name>
    best: str                    # the best candidate's so far
    expr: str                    # candidate i's value (a table row, or the affine map of u_prev)
    initial: str
    safe: str
    safe_double: str             # the safe input as a double expression (host shim)
    slope: str
    alpha: str                   # where the slope lives in ctl
    host: "HostConversion"


@dataclass(frozen=True)
class ParamCode:
    """The run-time parameters (docs/design.md, Run-time parameters): set_params' checks
    and the lines that derive the parameter-only hoists, once per accepted call."""

    names: Tuple[str, ...]               # the user's names, in set_params' order
    defaults: Tuple[str, ...]            # each default as a literal of real_t (raw in fixed point)
    accepts: Tuple[str, ...]             # per parameter: C condition on p[k] to accept it
    derive_lines: Tuple[str, ...]        # ctl->kp[] from ctl->param[]
    nkp: int                             # parameter-only hoists kept in ctl->kp
    host: Tuple[HostConversion, ...]     # double <-> real_t per parameter (host shim)
    host_accepts: Tuple[str, ...]        # per parameter: C condition on the double `v` (host shim)
    docs: Tuple[str, ...]                # per parameter: its default and range, for the header


@dataclass(frozen=True)
class ControllerCode:
    c_type: str
    cost_c_type: str
    viol_c_type: str
    zero: str
    cost_zero: str
    viol_zero: str
    dt: str
    inputs: Tuple[InputCode, ...]
    up_lines: Tuple[str, ...]    # the grids' centres and slopes, once per step
    candidates_lines: Tuple[str, ...]
    tables: Tuple[Table, ...]
    includes: Tuple[str, ...]
    extra_includes: Tuple[str, ...]
    runtime: Tuple[str, ...]     # runtime headers beside mptsc_runtime.h
    formats: Tuple[FormatMacro, ...]
    scalar_doc: Tuple[str, ...]
    host_x: Tuple[HostConversion, ...]
    host_cost: str
    host_violation: str
    viol_out: str                # the chosen candidate's violation V from best_v
    input_finite_check: str
    measured_lines: Tuple[str, ...]
    x_loads: Tuple[str, ...]     # where a candidate's state starts (x[k], or the limited measurement)
    ref_loads: Tuple[str, ...]
    midpoints: Tuple[str, ...]   # per input: a refinement midpoint of {b} and {v}, clamped (a format)
    params: Optional[ParamCode] = None


@dataclass(frozen=True)
class BodyCode:
    ref_hoists: Tuple[str, ...]
    cand_hoists: Tuple[str, ...]
    cand_init_lines: Tuple[str, ...]
    first_step_lines: Tuple[str, ...]   # l = 1 when specialised
    step_lines: Tuple[str, ...]
    finalize_lines: Tuple[str, ...]
    finite_check: str
    feasible_expr: str
    prune_lines: Tuple[str, ...]
    j_decl: str
    lane_names: Tuple[Tuple[object, str, str], ...]   # (key, C type, C name) of every lane


def candidate_code(plan: Plan, naming: Naming, clamp: Callable[[str, str, str], str],
                   boxes: Sequence[Tuple[str, str]], table_values: Callable[[int], Sequence[Tuple[str, Sequence[str]]]],
                   affine: Callable[[str, str, str, str, str], str], alpha_local: bool):
    """(up and alpha lines of the step, each input's candidate value, the candidates
    function, the tables). `boxes[j]` are input j's clamp bounds, `table_values(j)` its
    column's [(doc, literals)] of a_i (or u_i), b_i, c_i, `affine(a, b, c, up, alpha)` the
    text of a_i + b_i up + c_i alpha before the clamp. One input keeps its historic names
    (up, alpha, <prefix>_cand_a); several get theirs suffixed with the input's name."""
    spec = plan.spec
    real_t = naming.sym("real_t")
    several = plan.nu > 1
    exprs, tables, step_lines, fn_head, fn_body = [], [], [], [], []
    for j, (inp, col) in enumerate(zip(spec.inputs, plan.candidates.columns)):
        lo, hi = boxes[j]
        tail = f"_{inp.name}" if several else ""
        names = tuple(naming.sym(f"cand_{c}{tail}") for c in "abc")
        tables += [Table(n, doc, tuple(vals)) for n, (doc, vals) in zip(names, table_values(j))]
        row = f"i * {naming.macro('NU')}"
        target = (f"u[({row}) + {j}]" if j else f"u[{row}]") if several else "u[i]"
        if col.affine:
            up = naming.up_local(inp.name) if several else "up"
            alpha = naming.alpha_local(inp.name) if several else "alpha"
            alpha_ref = f"ctl->alpha[{j}]" if several else "ctl->alpha"
            ta, tb, tc = (f"{n}[i]" for n in names)
            up_line = f"const {real_t} {up} = {clamp(f'ctl->u_prev[{j}]', lo, hi)};"
            step_lines += [up_line, f"const {real_t} {alpha} = {alpha_ref};"]
            exprs.append(clamp(affine(ta, tb, tc, up, alpha), lo, hi))
            fn_head += [up_line] + ([f"const {real_t} {alpha} = {alpha_ref};"] if alpha_local else [])
            fn_body.append(f"    {target} = {clamp(affine(ta, tb, tc, up, alpha if alpha_local else alpha_ref), lo, hi)};")
        else:
            exprs.append(f"{names[0]}[i]")
            fn_body.append(f"    {target} = {names[0]}[i];")
    if any(col.affine for col in plan.candidates.columns):
        lines = fn_head + ["int32_t i;"]
    else:
        lines = ["int32_t i;", "(void)ctl;"]
    lines += [f"for (i = 0; i < {naming.macro('NCAND')}; ++i) {{"] + fn_body + ["}"]
    return tuple(step_lines), tuple(exprs), tuple(lines), tuple(tables)


def param_loads(plan: Plan, naming: Naming, read: Callable[[sp.Symbol, str], bool]) -> Tuple[str, ...]:
    """The step's copies of the run-time parameters and of their hoists that `read(symbol,
    C name)` says a layout reads (locals: no reload through ctl in the loops)."""
    real_t = naming.sym("real_t")
    out = []
    for k, p in enumerate(plan.spec.parameters):
        if p.runtime:
            name = naming.param_local(p.name)
            if read(symbols.parameter(k), name):
                out.append(f"const {real_t} {name} = ctl->param[{p.runtime_index}];")
    for k, (sym, _) in enumerate(plan.param_hoists):
        if read(sym, sym.name):
            out.append(f"const {real_t} {sym.name} = ctl->kp[{k}];")
    return tuple(out)


def host_param_accepts(p) -> str:
    """The host shim's own check of a double before it converts it (fixed point cannot
    hold a NaN, and rounding must not let a value just outside the range in)."""
    cond = ["isfinite(v)"]
    if p.range is not None:
        cond += [f"(v >= {literal(p.range[0])})", f"(v <= {literal(p.range[1])})"]
    return " && ".join(cond)


def param_doc(p) -> str:
    rng = f", range [{p.range[0]:g}, {p.range[1]:g}]" if p.range is not None else ", any finite value"
    return f"{p.name}: default {float(p.value):g}{rng}"


def feasible_expr(spec, zero: str) -> str:
    """Feasible iff V_hard = 0, which group 0 holds when any state is hard."""
    return flag(f"v == {zero}") if spec.hard_states else "1"


def group_doc(g, groups) -> str:
    """Whose violation an accumulator sums, for its comment (nothing when it is the only one)."""
    if len(groups) == 1:
        return ""
    return " of the hard states" if g.weight is None else f" of the states of soft weight {g.weight:g}"


def input_code(plan: Plan, naming: Naming, exprs: Sequence[str], values) -> Tuple[InputCode, ...]:
    """Every input's names and values; `values(j)` gives (initial, safe, safe as a double,
    slope, host conversion) of input j."""
    several = plan.nu > 1
    out = []
    for j, (inp, expr) in enumerate(zip(plan.spec.inputs, exprs)):
        initial, safe, safe_double, slope, host = values(j)
        out.append(InputCode(inp.name, naming.input_local(inp.name),
                             naming.best_input_local(inp.name) if several else "best_u", expr, initial, safe,
                             safe_double, slope, f"ctl->alpha[{j}]" if several else "ctl->alpha", host))
    return tuple(out)


def lane_names(lp: LayoutPlan, plan: Plan, naming: Naming, c_name: Callable[[sp.Symbol], str],
               accumulator_type: str) -> Tuple[Tuple[object, str, str], ...]:
    """Every variable a candidate carries between the lock-step loops: its input, its
    per-candidate hoists, its states, its cost accumulators (or j) and its violation."""
    spec, model = plan.spec, lp.model
    real_t = naming.sym("real_t")
    out = [(u, real_t, naming.input_local(i.name)) for u, i in zip(model.us, spec.inputs)]
    out += [(sym, real_t, c_name(sym)) for sym, _ in model.cand_hoists]
    out += [(s, real_t, naming.state_local(st.name)) for s, st in zip(model.x, spec.states)]
    if lp.accumulators is not None:
        out += [(sym, real_t, c_name(sym)) for sym, _ in lp.accumulators.terms]
    else:
        out.append((COST, accumulator_type, "j"))
    out += [(g.key, naming.sym("viol_t"), g.name) for g in violation_groups(spec)]
    if plan.fixed is not None and plan.fixed.domain:
        out.append((DOMAIN, "int32_t", "dom"))
    if plan.fixed is not None and plan.fixed.limited:
        out.append((LIMITED, "int32_t", "lim"))
    # a lane nothing reads after the first loop would be set but never used
    return tuple(lane for lane in out if lane[0] in model.us or lane[0] in lp.step_reads | lp.select_reads)


def prune_lines(spec, bound: str, infeasible: str, soft_term: Optional[str]) -> Tuple[str, ...]:
    """The pruning check: a lower bound of the final cost (the stage costs so far, all
    non-negative) cannot beat the best complete candidate, or the candidate is already
    infeasible while a feasible one exists (or violates more than the best infeasible).
    Candidates run middle-out (plan._candidate_order), so an equal bound only prunes a
    candidate that would lose the tie on its index. `soft_term`, the soft states' penalty
    so far (it only grows), may tighten the bound."""

    def loses(a, b):
        return f"(({a} > {b}) || (({a} == {b}) && (i > best)))"
    lb = f"({bound}) + ({soft_term})" if soft_term else bound
    if spec.hard_states:
        cond = (f"(best >= 0) && ((best_feasible != 0) ? (({infeasible}) || {loses(lb, 'best_j')}) : "
                f"{loses('v', 'best_v')})")
    else:
        cond = f"(best >= 0) && {loses(lb, 'best_j')}"
    return (f"if ({cond}) {{", "    pruned = 1;", "    break;", "}")
