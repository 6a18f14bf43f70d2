"""Model -> view of <name>_model.hpp: the plant in C++17 double precision with exact
Jacobians, for the references (Eigen MPTSC, Ipopt MPC). It is printed straight from the
continuous model, without the C path's restructuring or hoisting, but by the same front
end and printer as the controller, so the references share them (docs/design.md, The
double reference)."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Tuple

import sympy as sp

from . import __version__
from .cprint import CExprPrinter, literal
from . import symbols
from .plan import Plan, c_names
from .naming import Naming
from .view import RUNTIME_HEADER, plant_file_name


@dataclass(frozen=True)
class ReferenceView:
    filename: str
    guard: str
    namespace: str
    generator: str
    plant_file: str
    runtime_header: str
    nx: int
    dt: str
    n_p: int
    u_min: str
    u_max: str
    u_initial: str
    u_safe: str
    has_min: str
    has_max: str
    x_min: str
    x_max: str
    state_names: str
    ncand: int
    adaptive: str
    order: str
    slope: str
    soft: str
    soft_weight: str
    has_terminal: str
    x_locals: Tuple[str, ...]
    r_locals: Tuple[str, ...]
    u_local: str
    nu: int
    u_param: str                 # how the functions take the input(s)
    u_locals: Tuple[str, ...]    # several inputs: each as a double local
    prev_param: str              # ", <type> u_prev" when the stage cost reads previous inputs
    prev_locals: Tuple[str, ...]
    f: Tuple[str, ...]
    dfdx: Tuple[Tuple[str, ...], ...]
    dfdu: Tuple[str, ...]
    stage: str
    dstage_dx: Tuple[str, ...]
    dstage_du: object            # one input: the expression; several: one per input
    terminal: str
    dterminal_dx: Tuple[str, ...]



def build_reference_view(plan: Plan) -> ReferenceView:
    model = plan.model
    spec = model.spec
    naming = Naming(spec.name)
    if spec.disturbance is not None:
        from .errors import GenerationError
        raise GenerationError.at(spec, ("disturbance",), "found a disturbance model with --model-hpp; the C++ model "
                                 "header has no argument for the estimates yet; allowed: --model-hpp without "
                                 "disturbance (the controller's C has the estimator)")
    names = c_names(model, naming)
    pr = CExprPrinter(names=names, cxx=True)
    p = lambda e: pr.doprint(sp.sympify(e))  # noqa: E731
    lit = lambda v: literal(float(v))  # noqa: E731
    b = lambda v: "true" if v else "false"  # noqa: E731
    fx, fu, lx, lu, tx = model.jacobians()
    filename = f"{spec.name}_model.hpp"
    m = len(spec.inputs)
    prevs = [symbols.input_prev(k) for k in range(m)]
    uses_prev = bool(sp.sympify(model.stage).free_symbols & set(prevs))
    ins = spec.inputs
    arr = lambda vals: vals[0] if m == 1 else "{ " + ", ".join(vals) + " }"  # noqa: E731
    if m == 1:
        u_param, u_locals = f"double {names[model.us[0]]}", ()
        prev_param, prev_locals = (f", [[maybe_unused]] double {names[prevs[0]]}", ()) if uses_prev else ("", ())
        dfdu = tuple(p(row[0]) for row in fu)
        dstage_du = p(lu[0])
    else:
        u_param = "const Input &u"
        u_locals = tuple(f"[[maybe_unused]] const double {names[s]} = u({k});" for k, s in enumerate(model.us))
        prev_param = ", const Input &u_prev" if uses_prev else ""
        prev_locals = tuple(f"[[maybe_unused]] const double {names[s]} = u_prev({k});" for k, s in enumerate(prevs)) \
            if uses_prev else ()
        dfdu = tuple(p(e) for row in fu for e in row)
        dstage_du = tuple(p(e) for e in lu)
    cols = plan.candidates.grids
    return ReferenceView(
        filename=filename, guard=naming.guard(filename), namespace=spec.name,
        generator=f"mptsc-gen {__version__}", plant_file=plant_file_name(spec),
        runtime_header=RUNTIME_HEADER, nx=len(spec.states), dt=lit(spec.sample_time), n_p=spec.n_p,
        u_min=arr([lit(i.min) for i in ins]), u_max=arr([lit(i.max) for i in ins]),
        u_initial=arr([lit(i.initial) for i in ins]), u_safe=arr([lit(i.safe) for i in ins]),
        has_min=", ".join(b(s.min is not None) for s in spec.states),
        has_max=", ".join(b(s.max is not None) for s in spec.states),
        x_min=", ".join(lit(s.min if s.min is not None else 0.0) for s in spec.states),
        x_max=", ".join(lit(s.max if s.max is not None else 0.0) for s in spec.states),
        state_names=", ".join(f'"{s.name}"' for s in spec.states),
        ncand=plan.ncand, adaptive=arr([b(g.affine) for g in cols]),
        order=arr([str(g.order) for g in cols]), slope=arr([lit(g.slope) for g in cols]),
        soft=b(spec.constraints.mode == "soft"), soft_weight=lit(spec.constraints.weight),
        has_terminal=b(model.terminal is not None),
        x_locals=tuple(names[s] for s in model.x), r_locals=tuple(names[s] for s in model.r),
        u_local=names[model.us[0]], nu=m, u_param=u_param, u_locals=u_locals, prev_param=prev_param,
        prev_locals=prev_locals,
        f=tuple(p(e) for e in model.f),
        dfdx=tuple(tuple(p(e) for e in row) for row in fx),
        dfdu=dfdu,
        stage=p(model.stage), dstage_dx=tuple(p(e) for e in lx), dstage_du=dstage_du,
        terminal=p(model.terminal if model.terminal is not None else 0),
        dterminal_dx=tuple(p(e) for e in (tx if tx is not None else [0] * len(spec.states))))
