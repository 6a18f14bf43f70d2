"""The pipeline: Spec -> Model -> Plan -> View -> {filename: text}. Pure: no file I/O
beyond reading the package's own templates and runtime."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict

from .emit import render
from .errors import GenerationError
from .model import build_model
from .plan import build_plan
from .resources import runtime_files
from .spec import Spec
from .view import build_view


@dataclass(frozen=True)
class GenerateOptions:
    reference_model: bool = False   # also emit <name>_model.hpp (C++ double, with Jacobians)
    host_shim: bool = False         # also emit <name>_host.c (double-precision ABI for mptsc_gen.host)


def generate(spec: Spec, options: GenerateOptions = GenerateOptions()) -> Dict[str, str]:
    if spec.codegen.scalar not in ("float", "double"):
        raise GenerationError(f"{spec.file}: codegen.scalar '{spec.codegen.scalar}' is not available in this "
                              "version; allowed: float, double")
    model = build_model(spec)
    plan = build_plan(model)
    view = build_view(plan)
    files = {
        view.header: render("c/mptsc.h.j2", v=view),
        view.source: render("c/mptsc.c.j2", v=view),
    }
    files.update(runtime_files())
    if options.reference_model:
        from .view_cxx import build_reference_view
        rv = build_reference_view(model)
        files[rv.filename] = render("cxx/model.hpp.j2", v=rv)
    if options.host_shim:
        files[f"{spec.name}_host.c"] = render("host/host_shim.c.j2", v=view)
    return dict(sorted(files.items()))
