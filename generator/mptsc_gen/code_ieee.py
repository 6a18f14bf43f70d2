"""The step code for float and double: the plan's expressions printed with fused
multiply-adds (cprint.py), one accumulator per weighted stage monomial, the first
prediction step specialised, the violation without a branch, one finite test per
candidate."""
from __future__ import annotations

from typing import Dict, List, Sequence, Tuple

import sympy as sp

from .code import (BodyCode, ControllerCode, HostConversion, ParamCode, candidate_code, feasible_expr, group_doc,
                   host_param_accepts, input_code, lane_names, param_doc, param_loads, prune_lines)
from .code_flags import flag
from .cprint import MATH_FUNCTIONS, CExprPrinter, literal
from .model import Block
from . import symbols
from .naming import Naming
from .plan import LayoutPlan, Plan, c_names, printed_expressions, violation_groups

# What the printer takes from the runtime rather than libm (cprint.py).
RUNTIME_FUNCTIONS = {"max", "min", "sign", "fma", "fast_tanh", "fast_exp"}
FAST_FUNCTIONS = {"tanh", "exp"}
FASTMATH_HEADER = "mptsc_fastmath.h"


def _fast(plan: Plan) -> bool:
    """fast_math applies where the runtime has the approximations: float."""
    return plan.spec.codegen.fast_math and plan.scalar.real_bytes == 4


def _libm(plan: Plan) -> bool:
    """Whether the code calls libm (decides <math.h>)."""
    calls = set(plan.functions) & (set(MATH_FUNCTIONS) | {"Abs", "sqrt", "pow"})
    if _fast(plan):
        calls -= FAST_FUNCTIONS
    return bool(calls)


def _fastmath(plan: Plan) -> bool:
    return _fast(plan) and bool(set(plan.functions) & FAST_FUNCTIONS)


class Emitter:
    """Prints the plan's expressions for one layout; `names` maps every symbol."""

    def __init__(self, plan: Plan, names: Dict[sp.Symbol, str], real_t: str, latency_order: bool):
        self.scalar = plan.scalar
        self.real_t = real_t
        self.printer = CExprPrinter(plan.scalar.real_bytes == 4, dict(names), fma=True, fast=_fast(plan),
                                    latency_order=latency_order)

    def lit(self, v) -> str:
        return self.scalar.lit(v)

    def expr(self, e: sp.Expr) -> str:
        return self.printer.doprint(e)

    def decl(self, sym: sp.Symbol, e: sp.Expr) -> str:
        return f"const {self.real_t} {self.printer.names.get(sym, sym.name)} = {self.expr(e)};"

    def block(self, block: Block) -> List[str]:
        return [self.decl(s, e) for s, e in block.assignments]


def controller_code(plan: Plan, naming: Naming) -> ControllerCode:
    spec, s = plan.spec, plan.scalar
    lit = s.lit
    real_t = naming.sym("real_t")
    clamp = lambda v, a, b: f"mptsc_clamp_{s.suffix}({v}, {a}, {b})"  # noqa: E731

    def values(j):
        col = plan.candidates.columns[j]
        if col.affine:
            return [("a_i", [lit(v) for v in col.a]), ("b_i", [lit(v) for v in col.b]),
                    ("c_i", [lit(v) for v in col.c])]
        return [("u_i", [lit(v) for v in col.a])]
    boxes = [(lit(i.min), lit(i.max)) for i in spec.inputs]
    up_lines, exprs, cand_fn, tables = candidate_code(
        plan, naming, clamp, boxes, values, lambda a, b, c, up, alpha: f"{a} + ({b} * {up}) + ({c} * {alpha})", False)
    nx = len(spec.states)
    constrained = any(st.constrained for st in spec.states)
    cast = f"({real_t})"
    zero = lit(0)
    inputs = input_code(plan, naming, exprs, lambda j: (
        lit(spec.inputs[j].initial), lit(spec.inputs[j].safe), literal(spec.inputs[j].safe),
        lit(plan.candidates.columns[j].slope), HostConversion(cast + "v", "(double)raw")))
    return ControllerCode(
        c_type=s.c_type, cost_c_type=s.cost_c_type, viol_c_type=s.cost_c_type, zero=zero, cost_zero=zero,
        viol_zero=zero, dt=lit(spec.sample_time), inputs=inputs, up_lines=up_lines,
        candidates_lines=cand_fn, tables=tables,
        includes=("<math.h>",) if _libm(plan) else (),
        extra_includes=(f'"{FASTMATH_HEADER}"',) if _fastmath(plan) else (),
        runtime=(FASTMATH_HEADER,) if _fastmath(plan) else (), formats=(),
        scalar_doc=(f"Scalar type: {s.name}.",),
        host_x=tuple(HostConversion(cast + "v", "(double)raw") for _ in spec.states),
        host_cost="(double)raw", host_violation="(double)raw",
        viol_out=f"{lit(0.5)} * best_v" if constrained else "best_v",
        input_finite_check=" && ".join([f"MPTSC_ISFINITE(x[{k}])" for k in range(nx)] +
                                       [f"MPTSC_ISFINITE(r[{k}])" for k in range(nx)]),
        measured_lines=(), x_loads=tuple(f"x[{k}]" for k in range(nx)), ref_loads=tuple(f"r[{k}]" for k in range(nx)),
        midpoints=tuple(clamp(f"{lit(0.5)} * ({{b}} + {{v}})", lo, hi) for lo, hi in boxes),
        params=_param_code(plan, naming))


def _param_code(plan: Plan, naming: Naming):
    """set_params: finite (and in range, if given), else refused as a whole; then the
    parameter-only hoists, once, into ctl->kp."""
    spec = plan.spec
    params = spec.runtime_parameters
    if not params:
        return None
    lit = plan.scalar.lit
    real_t = naming.sym("real_t")
    accepts = []
    for p in params:
        k = p.runtime_index
        cond = [f"MPTSC_ISFINITE(p[{k}])"]
        if p.range is not None:
            cond += [f"(p[{k}] >= {lit(p.range[0])})", f"(p[{k}] <= {lit(p.range[1])})"]
        accepts.append(" && ".join(cond))
    names = c_names(plan.model, naming)
    em = Emitter(plan, names, real_t, latency_order=False)
    read = set().union(*(sp.sympify(e).free_symbols for _, e in plan.param_hoists))
    lines = list(param_loads(plan, naming, lambda sym, name: sym in read and not sym.name.startswith("kp")))
    lines += [f"ctl->kp[{k}] = {em.expr(e)};" for k, (_, e) in enumerate(plan.param_hoists)]
    cast = f"({real_t})"
    return ParamCode(tuple(p.name for p in params), tuple(lit(p.value) for p in params), tuple(accepts),
                     tuple(lines), len(plan.param_hoists), tuple(HostConversion(cast + "v", "(double)raw") for _ in params),
                     tuple(host_param_accepts(p) for p in params), tuple(param_doc(p) for p in params))


def _violation_terms(plan: Plan, naming: Naming, em: Emitter,
                     lockstep: bool) -> Tuple[List[Tuple[str, List[str]]], List[str]]:
    """The per-step violation terms of each accumulator (plan.violation_groups), as
    (accumulator, terms), and the lines that define the bounds they use. Sequential
    layout: an accumulator sums twice the violation with mptsc_pos2 (d + |d|, no branch,
    two instructions on any FPU). Lock-step layout: the violation itself, max(x, max) - max
    and min - min(x, min), exact as max(0, x - max) and one MAXPS each on a host; the
    bounds are opaque values (MPTSC_OPAQUE), against a literal compilers emit a compare and
    a blend instead. The selection doubles the accumulators once per candidate. Either way
    a symmetric box |x| <= max needs one excess instead of two."""
    groups, bounds = [], []
    for g in violation_groups(plan.spec):
        terms: List[str] = []
        for k in g.states:
            terms += _state_terms(plan.spec.states[k], naming, em, lockstep, bounds)
        groups.append((g.name, terms))
    sfx = plan.scalar.suffix
    lines = []
    for name, value in bounds:
        lines += [f"{em.real_t} {name} = {em.lit(value)};", f"MPTSC_OPAQUE_{sfx.upper()}({name});"]
    return groups, lines


def _state_terms(st, naming: Naming, em: Emitter, lockstep: bool, bounds: list) -> List[str]:
    """One constrained state's excess terms; the lock-step bounds go to `bounds`."""
    sfx = em.scalar.suffix
    fabs = "MPTSC_FABSF" if em.scalar.real_bytes == 4 else "MPTSC_FABS"
    xl = naming.state_local(st.name)
    symmetric = st.max is not None and st.min is not None and st.min == -st.max
    terms = []
    if not lockstep:
        if symmetric:
            return [f"mptsc_pos2_{sfx}({fabs}({xl}) - {em.lit(st.max)})"]
        if st.max is not None:
            terms.append(f"mptsc_pos2_{sfx}({xl} - {em.lit(st.max)})")
        if st.min is not None:
            terms.append(f"mptsc_pos2_{sfx}({em.lit(st.min)} - {xl})")
        return terms
    if symmetric:
        lim = naming.bound_local(st.name)
        bounds.append((lim, st.max))
        return [f"mptsc_lane_max_{sfx}({fabs}({xl}), {lim}) - {lim}"]
    if st.max is not None:
        up = naming.bound_local(st.name, "max")
        bounds.append((up, st.max))
        terms.append(f"mptsc_lane_max_{sfx}({xl}, {up}) - {up}")
    if st.min is not None:
        low = naming.bound_local(st.name, "min")
        bounds.append((low, st.min))
        terms.append(f"{low} - mptsc_lane_min_{sfx}({xl}, {low})")
    return terms


def body_code(plan: Plan, lp: LayoutPlan, naming: Naming) -> BodyCode:
    spec, model = plan.spec, lp.model
    real_t = naming.sym("real_t")
    names = c_names(model, naming)
    for k, (sym, _) in enumerate(lp.accumulators.terms):
        names[sym] = f"acc{k}"
    for k, x0 in enumerate(lp.first.x0):
        names[x0] = f"x[{k}]"
    em = Emitter(plan, names, real_t, latency_order=lp.lane_forms)
    accs = lp.accumulators.terms

    step: List[str] = ([] if lp.lockstep else ["MPTSC_STEP_BARRIER();"]) + em.block(model.update_block)
    # A state whose update accumulates into its own old value (x1 + dt*x2) goes last, after
    # every update that still reads that old value: its fused multiply-add can then
    # overwrite it in place instead of working on a copy.
    order = sorted(range(len(spec.states)),
                   key=lambda k: model.x[k] in sp.Add.make_args(model.update_block.outputs[k]))
    step += [f"const {real_t} {naming.next_local(spec.states[k].name)} = {em.expr(model.update_block.outputs[k])};"
             for k in order]
    step += [f"{naming.state_local(st.name)} = {naming.next_local(st.name)};" for st in spec.states]
    step += em.block(model.stage_block)
    # one accumulator per weighted monomial of the stage cost; the weights and the terms
    # that only depend on the input are applied once per candidate, not at every step
    for sym, monomial in accs:
        step.append(f"{names[sym]} = {em.expr(sym + monomial)};")
    viol, bound_lines = _violation_terms(plan, naming, em, lp.lane_forms)
    step += [f"{name} += " + " + ".join(terms) + ";" for name, terms in viol]

    # the first step, specialised: its input-free part once per control step
    fs = lp.first
    first_hoists = [em.decl(sym, e) for sym, e in fs.hoists]
    first = em.block(fs.block)
    nx = len(spec.states)
    first += [f"{naming.state_local(spec.states[k].name)} = {em.expr(fs.block.outputs[k])};" for k in lp.live_states]
    first += [f"{names[sym]} = {em.expr(m)};" for (sym, _), m in zip(accs, fs.block.outputs[nx:])]
    first += [f"{name} = " + " + ".join(terms) + ";" for name, terms in viol]

    dt = sp.Rational(repr(spec.sample_time))
    # lane forms outside the lanes (the lock-step build's refinement rounds): doubled here,
    # as the lock-step selection does
    groups = violation_groups(spec)
    finalize = [f"{g.name} += {g.name};" + ("   /* twice the violation, as the selection compares it */"
                                             if k == 0 else "") for k, g in enumerate(groups)] \
        if lp.lane_forms and not lp.lockstep else []
    finalize.append(f"j = {em.expr(dt * lp.accumulators.final)};")
    if model.terminal_block is not None:
        finalize.append("{")
        finalize += ["    " + ln for ln in em.block(model.terminal_block)]
        finalize.append(f"    j += {em.expr(model.terminal_block.outputs[0])};")
        finalize.append("}")
    soft = [g for g in groups if g.weight is not None]
    for g in soft:
        finalize.append(f"j += {em.lit(g.weight / 2)} * {g.name};   /* {g.name} is twice the violation */")
    if not spec.hard_states and len(groups) > 1:
        # every state soft: the reported violation is the total V
        finalize.append("v += " + " + ".join(g.name for g in groups[1:]) + ";")
    # x - x is 0 for finite x and NaN for NaN or +-inf: one comparison tests them all. A
    # state that enters a weighted cost term or a constraint outside any function passes
    # its NaN/Inf on to j or v, so only the others are tested themselves.
    locs = [naming.state_local(spec.states[k].name) for k in lp.finite_states]
    diffs = [f"({x} - {x})" for x in ["j"] + [g.name for g in groups] + locs]
    finite = (diffs[0] if len(diffs) == 1 else f"({' + '.join(diffs)})") + f" == {em.lit(0)}"
    cand_init = [f"{real_t} {names[sym]} = {em.lit(0)};" for sym, _ in accs]
    what = "the constraint violation (doubled for the selection)" if lp.lane_forms else "twice the constraint violation"
    cand_init += [f"{naming.sym('viol_t')} {g.name} = {em.lit(0)};   /* {what}{group_doc(g, groups)} */"
                  for g in groups]
    used = set().union(*(sp.sympify(e).free_symbols for e in printed_expressions(lp)))
    loads = param_loads(plan, naming, lambda sym, name: sym in used)
    ref_hoists = loads + tuple(em.decl(sym, e) for sym, e in model.ref_hoists) + tuple(first_hoists) + \
        tuple(bound_lines)
    cand_hoists = tuple(em.decl(sym, e) for sym, e in model.cand_hoists)
    penalty = " + ".join(f"{em.lit(g.weight / 2)} * {g.name}" for g in soft)
    prune = prune_lines(spec, em.expr(dt * lp.accumulators.partial), f"v > {em.lit(0)}", penalty or None) \
        if lp.prune else ()
    _check_libm(plan, em)
    return BodyCode(
        ref_hoists=ref_hoists, cand_hoists=cand_hoists, cand_init_lines=tuple(cand_init),
        first_step_lines=tuple(first), step_lines=tuple(step), finalize_lines=tuple(finalize),
        finite_check=finite, feasible_expr=feasible_expr(spec, em.lit(0)), prune_lines=prune,
        j_decl=f"{naming.sym('cost_t')} j;",
        lane_names=lane_names(lp, plan, naming, lambda s: names.get(s, s.name), naming.sym("cost_t")))


def _check_libm(plan: Plan, em: Emitter) -> None:
    """The plan decided the includes from every layout's expressions; what this layout's
    printer called must be among them (a layout may call fewer: the lock-step forms fold
    constants such as sin(1) into numbers)."""
    used = em.printer.used_functions
    if (used - RUNTIME_FUNCTIONS and not _libm(plan)) or \
            (used & {"fast_tanh", "fast_exp"} and not _fastmath(plan)):
        raise AssertionError(f"the plan's function use {sorted(plan.functions)} disagrees with the printer's "
                             f"{sorted(used)}")


def estimator_code(plan: Plan, naming: Naming, best: Sequence[str]) -> "EstimatorCode":
    """The disturbance estimator's lines (docs/design.md, Disturbance estimator): the
    update of d_hat from the measurement and the last prediction, the step's copies of
    the estimates, and the prediction of the next measurement from the applied input."""
    from .code import EstimatorCode
    spec, s = plan.spec, plan.scalar
    dist = spec.disturbance
    real_t = naming.sym("real_t")
    nx = len(spec.states)
    names = {xk: f"x[{k}]" for k, xk in enumerate(plan.model.x)}
    names.update({u: b for u, b in zip(plan.model.us, best)})
    names.update({symbols.disturbance(k): naming.disturbance_local(k) for k in range(dist.nd)})
    innov = [sp.Symbol(f"innov{k}", real=True) for k in range(nx)]
    held = [sp.Symbol(f"ctl->d_hat[{j}]", real=True) for j in range(dist.nd)]
    printer = CExprPrinter(s.real_bytes == 4, {**names, **{v: v.name for v in innov + held}}, fma=True,
                           fast=_fast(plan))
    update = ["if (ctl->predicted != 0) {   /* innovation: the measurement minus the model's prediction of it */"]
    update += [f"    const {real_t} innov{k} = x[{k}] - ctl->x_pred[{k}];" for k in range(nx)
               if any(row[k] != 0 for row in dist.gain)]
    for j, (row, (lo, hi)) in enumerate(zip(dist.gain, dist.range)):
        e = held[j] + sp.Add(*[sp.Rational(repr(g)) * innov[k] for k, g in enumerate(row) if g != 0])
        update.append(f"    ctl->d_hat[{j}] = mptsc_clamp_{s.suffix}({printer.doprint(e)}, {s.lit(lo)}, {s.lit(hi)});")
    update.append("}")
    loads = [f"const {real_t} {naming.disturbance_local(j)} = ctl->d_hat[{j}];" for j in range(dist.nd)]
    block = plan.predictor
    predict = ["{   /* the next measurement as the model predicts it from the applied input */"]
    predict += ["    " + f"const {real_t} {printer.names.get(sym, sym.name)} = {printer.doprint(e)};"
                for sym, e in block.assignments]
    predict += [f"    ctl->x_pred[{k}] = {printer.doprint(e)};" for k, e in enumerate(block.outputs)]
    # a non-finite prediction (an overflow the horizon's own forms escaped) would make
    # d_hat NaN for good through the clamp: no prediction instead, and no update from it
    finite = " && ".join(f"MPTSC_ISFINITE(ctl->x_pred[{k}])" for k in range(nx))
    predict += [f"    ctl->predicted = {flag(finite)};", "}"]
    init = [f"ctl->d_hat[{j}] = {s.lit(0)};" for j in range(dist.nd)] + \
        [f"ctl->x_pred[{k}] = {s.lit(0)};" for k in range(nx)] + ["ctl->predicted = 0;"]
    cast = f"({real_t})"
    return EstimatorCode(
        m_nd=naming.macro("ND"), nd=dist.nd, init_lines=tuple(init), update_lines=tuple(update),
        load_lines=tuple(loads), predict_lines=tuple(predict),
        host_d=tuple(HostConversion(cast + "v", "(double)raw") for _ in range(dist.nd)),
        doc=tuple(_estimator_doc(spec)))


def _estimator_doc(spec) -> List[str]:
    dist = spec.disturbance
    out = [f"Disturbance estimator: {dist.describe(spec)}.",
           "  Each step: d_hat = clamp(d_hat + L (x - x_pred)) if a prediction exists; MPTSC with d_hat;",
           "  x_pred = the model's next state from x, the applied input and d_hat."]
    for j, (row, (lo, hi)) in enumerate(zip(dist.gain, dist.range)):
        out.append(f"  L[{j}] = [" + ", ".join(f"{g:.9g}" for g in row) + f"], d_hat[{j}] in [{lo:g}, {hi:g}]")
    return out
