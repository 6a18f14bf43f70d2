"""The step code for 32-bit fixed point: the lines fixedpoint.py compiled (once, in the
plan), the candidate table in Q formats, the format macros of every signal and the host
conversions. Both layouts run the same arithmetic, so a host build and an MCU build give
the same bits."""
from __future__ import annotations

from fractions import Fraction
from typing import List, Sequence

from .code import (BodyCode, ControllerCode, FormatMacro, HostConversion, ParamCode, candidate_code, feasible_expr,
                   group_doc, host_param_accepts, input_code, lane_names, param_doc, param_loads, prune_lines)
from .cprint import literal
from .fixedpoint import BOX_RAW, DOMAIN_FLAG, LIMIT_FLAG, FixedPlan, i32_lit, limit_text, product_text, qname, to_raw
from .naming import Naming
from .plan import SEQUENTIAL, LayoutPlan, Plan, violation_groups

FIXED_HEADER = "mptsc_fixed.h"
FIXED_RUNTIME = ("mptsc_fixed.h", "mptsc_fixed_tables.h")


def controller_code(plan: Plan, naming: Naming) -> ControllerCode:
    spec = plan.spec
    fp: FixedPlan = plan.fixed
    real_t = naming.sym("real_t")
    clamp = lambda v, a, b: f"mptsc_q_clamp({v}, {a}, {b})"  # noqa: E731

    def values(j):
        fi = fp.inputs[j]
        if plan.candidates.columns[j].affine:
            return [(f"a_i, {qname(fi.frac)}", [i32_lit(v) for v in fi.a]),
                    ("b_i, Q1.30", [i32_lit(v) for v in fi.b]), ("c_i, Q1.30", [i32_lit(v) for v in fi.c])]
        return [(f"u_i, {qname(fi.frac)}", [i32_lit(v) for v in fi.a])]

    def affine(a, b, c, up, alpha):
        return (f"mptsc_q_narrow(mptsc_q_lsl64({a}, 30) + {product_text(b, up, fp.mul64)} + "
                f"{product_text(c, alpha, fp.mul64)}, 30)")
    boxes = [(i32_lit(fi.lo), i32_lit(fi.hi)) for fi in fp.inputs]
    up_lines, exprs, cand_fn, tables = candidate_code(plan, naming, clamp, boxes, values, affine, True)

    formats: List[FormatMacro] = []

    def fmt(doc, macro, frac, scale=None, ctype="int32_t"):
        m = naming.macro(macro)
        one = f"{float(2 ** frac)!r}"
        to = f"((double)(raw) / {one}" + (f" * {scale})" if scale else ")")
        # saturating, NaN to 0: a double outside the format would make the cast undefined
        top = "9223372036854775807.0" if ctype == "int64_t" else "2147483647.0"
        low, high = ("INT64_MIN", "INT64_MAX") if ctype == "int64_t" else ("INT32_MIN", "INT32_MAX")
        formats.append(FormatMacro(doc, (
            f"#define {m}_FRAC {frac}",
            f"#define {m}_FROM_DOUBLE(v) (!((v) == (v)) ? ({ctype})0 : (v) * {one} >= {top} ? {high} : "
            f"(v) * {one} <= -{top} - 1.0 ? {low} : ({ctype})((v) * {one} + ((v) >= 0 ? 0.5 : -0.5)))",
            f"#define {m}_TO_DOUBLE(raw) {to}")))

    for st, f in zip(spec.states, fp.state_frac):
        fmt(f"state {st.name} (and its reference), {qname(f)}, range [{st.range[0]:g}, {st.range[1]:g}]",
            f"X_{st.name}", f)
    for inp, fi in zip(spec.inputs, fp.inputs):
        fmt(f"input {inp.name} (and u_prev, alpha), {qname(fi.frac)}, box [{inp.min:g}, {inp.max:g}]",
            f"U_{inp.name}", fi.frac)
    for p, f in zip(spec.runtime_parameters, fp.param_frac):
        fmt(f"run-time parameter {p.name}, {qname(f)}, range [{p.range[0]:g}, {p.range[1]:g}]", f"PARAM_{p.name}", f)
    est = fp.estimator
    if est is not None:
        for j, (f, (lo, hi)) in enumerate(zip(est.frac, spec.disturbance.range)):
            fmt(f"disturbance estimate d_hat[{j}], {qname(f)}, range [{lo:g}, {hi:g}]", f"D{j}", f)
    fmt(f"cost J (int64): J = raw * dt / 2^{fp.cost_frac}", "COST", fp.cost_frac, literal(spec.sample_time),
        "int64_t")
    fmt(f"violation V (int64): V = raw / 2^{fp.viol_frac}, in the units of the states", "VIOLATION", fp.viol_frac,
        ctype="int64_t")
    sd = ["Scalar type: 32-bit fixed point (int32_t), no floating point; rounding to nearest.",
          "States are limited to half the range of their formats, where no intermediate can",
          "overflow; saturation instead of wrap-around elsewhere (see mptsc_fixed.h). Formats of",
          "states, input, cost and violation below; every intermediate is listed in the",
          "generation report (--report).",
          "Worst-case rounding error of the predicted states over the horizon (inside the ranges):"]
    sd += [f"  {st.name}: {e:.3g}" for st, e in zip(spec.states, fp.state_error)]
    if est is not None:
        sd += ["Estimator, one step from exact values: x_pred " +
               ", ".join(f"{st.name} {e:.3g}" for st, e in zip(spec.states, est.x_pred_error)) +
               "; d_hat " + ", ".join(f"{e:.3g}" for e in est.d_error) + "."]
    return ControllerCode(
        c_type="int32_t", cost_c_type="int64_t", viol_c_type="int64_t", zero="0", cost_zero="0", viol_zero="0",
        dt=literal(spec.sample_time), inputs=input_code(plan, naming, exprs, lambda j: (
            i32_lit(fp.inputs[j].initial), i32_lit(fp.inputs[j].safe),
            f"ldexp((double){i32_lit(fp.inputs[j].safe)}, -{fp.inputs[j].frac})", i32_lit(fp.inputs[j].alpha),
            HostConversion(f"{naming.host_to_q}(v, {fp.inputs[j].frac})", f"ldexp((double)raw, -{fp.inputs[j].frac})"))),
        up_lines=up_lines, candidates_lines=cand_fn, tables=tables, includes=(),
        extra_includes=(f'"{FIXED_HEADER}"',), runtime=FIXED_RUNTIME, formats=tuple(formats), scalar_doc=tuple(sd),
        host_x=tuple(HostConversion(f"{naming.host_to_q}(v, {f})", f"ldexp((double)raw, -{f})") for f in fp.state_frac),
        host_cost=f"ldexp((double)raw, -{fp.cost_frac}) * {literal(spec.sample_time)}",
        host_violation=f"ldexp((double)raw, -{fp.viol_frac})", viol_out="best_v", input_finite_check="",
        measured_lines=(("/* Measurement and reference limited to the half-range of their formats, as every",
                         " * prediction is: there no intermediate can overflow (see mptsc_fixed.h). */") +
                        tuple(f"const {real_t} {naming.measured_local(st.name)} = {limit_text(f'x[{st.index}]')};"
                              for st in spec.states)),
        x_loads=tuple(naming.measured_local(st.name) for st in spec.states),
        ref_loads=tuple(limit_text(f"r[{st.index}]") for st in spec.states),
        # both in the input's box, whose raw values stay within +-2^30: the difference fits
        midpoints=tuple(clamp("{b} + (({v} - {b}) / 2)", lo, hi) for lo, hi in boxes),
        params=_param_code(plan, naming))


def _param_code(plan: Plan, naming: Naming):
    """set_params in raw words: every word is a number, so only the range is checked (in
    the parameter's format, the bounds rounded inwards); the hoists are the lines the
    fixed-point analysis compiled from the ranges."""
    spec, fp = plan.spec, plan.fixed
    params = spec.runtime_parameters
    if not params:
        return None
    accepts = tuple(f"(p[{p.runtime_index}] >= {i32_lit(lo)}) && (p[{p.runtime_index}] <= {i32_lit(hi)})"
                    for p, (lo, hi) in zip(params, fp.param_raw))
    defaults = tuple(i32_lit(to_raw(Fraction(repr(float(p.value))), f)) for p, f in zip(params, fp.param_frac))
    lines = list(param_loads(plan, naming, lambda sym, name: name in fp.derive_reads and not name.startswith("kp")))
    lines += list(fp.param_lines) + [f"ctl->kp[{k}] = {name};" for k, name in fp.param_kept]
    return ParamCode(tuple(p.name for p in params), defaults, accepts, tuple(lines), len(plan.param_hoists),
                     tuple(HostConversion(f"{naming.host_to_q}(v, {f})", f"ldexp((double)raw, -{f})")
                           for f in fp.param_frac),
                     tuple(host_param_accepts(p) for p in params), tuple(param_doc(p) for p in params))


def body_code(plan: Plan, lp: LayoutPlan, naming: Naming) -> BodyCode:
    spec = plan.spec
    fp: FixedPlan = plan.fixed
    groups = violation_groups(spec)
    loads = param_loads(plan, naming, lambda sym, name: name in fp.step_reads)
    cand_hoists, step_lines, finalize = tuple(fp.cand_hoist_lines), tuple(fp.step_lines), ()
    if fp.limit_marks:
        marks = " | ".join(f"({n} ^ {x})" for n, x in fp.limit_marks)
        if lp.layout == SEQUENTIAL:
            # one candidate at a time: where the box limit sets the saturation flag, the
            # flag is the mark (mptsc_fixed.h, mptsc_q_limit_start)
            cand_hoists += ("mptsc_q_limit_start();",)
            step_lines += (f"{LIMIT_FLAG} |= mptsc_q_limit_mark({marks});",)
            finalize = (f"{LIMIT_FLAG} |= mptsc_q_limit_seen();",)
        else:
            step_lines += (f"{LIMIT_FLAG} |= {marks};",)
    return BodyCode(
        ref_hoists=loads + tuple(fp.ref_hoist_lines), cand_hoists=cand_hoists,
        cand_init_lines=(f"{naming.sym('cost_t')} j = 0;   /* sum of stage costs over the horizon */",) + tuple(
            f"{naming.sym('viol_t')} {g.name} = 0;   /* constraint violation{group_doc(g, groups)} */" for g in groups),
        first_step_lines=(), step_lines=step_lines,
        finalize_lines=finalize + fp.terminal_lines + fp.soft_lines + fp.limit_lines,
        finite_check=f"{DOMAIN_FLAG} == 0" if fp.domain else "", feasible_expr=feasible_expr(spec, "0"),
        prune_lines=prune_lines(spec, "j", "v > 0", None) if lp.prune else (), j_decl="",
        lane_names=lane_names(lp, plan, naming, lambda s: s.name, naming.sym("cost_t")))


def estimator_code(plan: Plan, naming: Naming, best: Sequence[str]):
    """The estimator's lines fixedpoint.py compiled (its inputs are the limited
    measurement, the applied input and x_pred, which the prediction stores limited)."""
    from .code import EstimatorCode
    from .code_ieee import _estimator_doc
    spec, est = plan.spec, plan.fixed.estimator
    assert list(best) == (["best_u"] if len(spec.inputs) == 1 else [naming.best_input_local(i.name)
                                                                   for i in spec.inputs])
    nd, nx = spec.disturbance.nd, len(spec.states)
    init = [f"ctl->d_hat[{j}] = 0;" for j in range(nd)] + [f"ctl->x_pred[{k}] = 0;" for k in range(nx)] + \
        ["ctl->predicted = 0;"]
    loads = [f"const {naming.sym('real_t')} {naming.disturbance_local(j)} = ctl->d_hat[{j}];" for j in range(nd)]
    return EstimatorCode(
        m_nd=naming.macro("ND"), nd=nd, init_lines=tuple(init), update_lines=est.update_lines,
        load_lines=tuple(loads), predict_lines=est.predict_lines,
        # set_d_hat clamps, as the update does: the horizon's proofs assume d_hat in its range
        host_d=tuple(HostConversion(f"{naming.host_to_q}(v < {lo / 2.0 ** f!r} ? {lo / 2.0 ** f!r} : v > {hi / 2.0 ** f!r}"
                                    f" ? {hi / 2.0 ** f!r} : v, {f})", f"ldexp((double)raw, -{f})")
                     for f, lo, hi in zip(est.frac, est.lo, est.hi)),
        doc=tuple(_estimator_doc(spec)),
        host_x_pred=tuple(HostConversion(
            f"{naming.host_to_q}(v < {-BOX_RAW / 2.0 ** f!r} ? {-BOX_RAW / 2.0 ** f!r} : v > {(BOX_RAW - 1) / 2.0 ** f!r}"
            f" ? {(BOX_RAW - 1) / 2.0 ** f!r} : v, {f})", f"ldexp((double)raw, -{f})") for f in plan.fixed.state_frac))
