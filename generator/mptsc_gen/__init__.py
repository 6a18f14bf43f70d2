"""mptsc-gen: Model Predictive Trajectory Set Control code generator.

    from mptsc_gen import load_spec, generate
    files = generate(load_spec("plant.yaml"))      # {filename: text}, pure
"""
__version__ = "0.1.0"

from .errors import GenerationError, MptscError, SpecError  # noqa: E402
from .spec import Spec, load_spec, parse_spec  # noqa: E402
from .generate import GenerateOptions, generate  # noqa: E402

__all__ = ["__version__", "generate", "GenerateOptions", "load_spec", "parse_spec", "Spec",
           "MptscError", "SpecError", "GenerationError"]
