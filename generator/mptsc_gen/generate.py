"""The pipeline: Spec -> Model -> Plan -> View -> {filename: text}. Pure: no file I/O
beyond reading the package's own templates and runtime."""
from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass
from typing import Dict

from .cprint import ConstantRangeError
from .emit import render
from .errors import GenerationError
from .model import build_model
from .plan import LOCKSTEP, build_plan, resolved_layouts
from .resources import runtime_files
from .scalar import scalar_for
from .spec import Spec
from .view import build_view, runtime_names


@dataclass(frozen=True)
class GenerateOptions:
    reference_model: bool = False   # also emit <name>_model.hpp (C++ double, with Jacobians)
    host_shim: bool = False         # also emit <name>_host.c (double-precision ABI for mptsc_gen.host)
    report: bool = False            # also emit <name>_mptsc_report.md (decisions, formats, error bounds)


def analyse(spec: Spec):
    """The pipeline's intermediate values (model, plan, view), for reports and tests."""
    with _constants_in_range(spec):
        return _analyse(spec)


def _analyse(spec: Spec):
    model = build_model(spec, "instructions")
    lockstep = None
    if any(layout == LOCKSTEP for layout, _ in resolved_layouts(spec)):
        # fixed point keeps one set of forms, so both layouts round identically (bit-exact
        # between a host build and an MCU build); its int64 arithmetic gains nothing from
        # shorter chains anyway
        lockstep = model if scalar_for(spec.codegen.scalar).fixed_point else build_model(spec, "latency")
    plan = build_plan(model, lockstep)
    return model, plan, build_view(plan)


def generate(spec: Spec, options: GenerateOptions = GenerateOptions()) -> Dict[str, str]:
    return emit(analyse(spec), options)


@contextmanager
def _constants_in_range(spec: Spec):
    """A folded constant the scalar type cannot hold is the user's to fix: say which."""
    try:
        yield
    except ConstantRangeError as exc:
        limits = ("normal float magnitudes 1.2e-38 .. 3.4e38" if exc.single
                  else "finite double values")
        raise GenerationError.at(spec, ("codegen", "scalar") if "codegen" in (spec.located.data if spec.located
                                                                             else {}) else ("name",),
                                 f"a constant of the model, {exc.value:.6g} (parameters and sample time folded), "
                                 f"is outside {limits}; allowed: constants {limits}"
                                 + (", or codegen.scalar double" if exc.single else "")) from None


def emit(analysed, options: GenerateOptions = GenerateOptions()) -> Dict[str, str]:
    """The files of an analysed plant (the value of analyse())."""
    with _constants_in_range(analysed[0].spec):
        return _emit(analysed, options)


def _emit(analysed, options: GenerateOptions) -> Dict[str, str]:
    model, plan, view = analysed
    spec = model.spec
    files = {
        view.header: render("c/mptsc.h.j2", v=view),
        view.source: render("c/mptsc.c.j2", v=view),
    }
    runtime = runtime_files()
    files.update({name: runtime[name] for name in runtime_names(view)})
    if options.reference_model:
        from .view_cxx import build_reference_view
        if spec.runtime_parameters:
            p = spec.runtime_parameters[0]
            raise GenerationError.at(spec, ("parameters", p.name), f"found run-time parameter '{p.name}', which the "
                                     "C++ model header (--model-hpp) cannot take yet; allowed: --model-hpp with "
                                     "compile-time parameters only (the test bench's references take run-time ones)")
        rv = build_reference_view(plan)
        files[rv.filename] = render("cxx/model.hpp.j2", v=rv)
    if options.report:
        from .report import build_report
        files[f"{spec.name}_mptsc_report.md"] = render("report/report.md.j2", r=build_report(plan, view))
    if options.host_shim:
        files[f"{spec.name}_host.c"] = render("host/host_shim.c.j2", v=view)
    return dict(sorted(files.items()))
