"""mptsc-gen command line: reads the plant file, writes the generated files. All the
work is in generate(); this module only does I/O and reporting.

Exit status: 0 done, 1 --check found files out of date, 2 a problem in the input
(plant file, options, output folder), reported without a traceback.
"""
from __future__ import annotations

import argparse
import contextlib
import os
import sys
from pathlib import Path
from typing import Dict, List, Optional

import yaml

from . import __version__, advice
from .errors import MptscError, shown
from .files import read_or_none, write_atomically
from .generate import GenerateOptions, analyse, emit
from .resources import cmake_dir
from .scalar import SCALARS
from .source import scalar
from .spec import load_spec


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="mptsc-gen",
        description="Generate allocation-free C for Model Predictive Trajectory Set Control from a plant file.",
        epilog="Example: mptsc-gen examples/vanderpol.yaml -o build/vanderpol --scalar float")
    p.add_argument("plant", nargs="?", help="plant file (YAML, schema v1)")
    p.add_argument("-o", "--output", metavar="DIR", help="output folder (default: current folder)")
    p.add_argument("--scalar", choices=sorted(SCALARS), help="override codegen.scalar")
    p.add_argument("--set", dest="sets", action="append", default=[], metavar="FIELD=VALUE",
                   help="override a plant field, e.g. --set candidates.count=25 (repeatable)")
    p.add_argument("--check", action="store_true",
                   help="validate and generate in memory, write nothing; with -o, exit 1 if the files "
                        "there differ from what would be generated")
    p.add_argument("--model-hpp", action="store_true",
                   help="also emit <name>_model.hpp (C++17 double model with Jacobians, for references)")
    p.add_argument("--report", action="store_true",
                   help="also write <name>_mptsc_report.md: operation counts and, for fixed point, every "
                        "signal's range, Q format and rounding-error bound")
    p.add_argument("--strict", action="store_true",
                   help="treat warnings (e.g. an explicit Euler step that is unstable for the model) as errors")
    p.add_argument("-q", "--quiet", action="store_true", help="print only errors, warnings and notes (no list of written files)")
    p.add_argument("--cmake-dir", action="store_true",
                   help="print the folder of the CMake package (find_package(mptsc): -Dmptsc_DIR=...) and exit")
    p.add_argument("--version", action="version", version=f"mptsc-gen {__version__}")
    return p


class UsageError(MptscError):
    """A command-line problem: said on one line, the user's text escaped."""

    def __init__(self, message: str):
        super().__init__(shown(message))


def _overrides(args) -> Dict[str, object]:
    out: Dict[str, object] = {}
    for item in args.sets:
        if "=" not in item:
            raise UsageError(f"--set {item}: expected FIELD=VALUE, e.g. candidates.count=25")
        key, text = item.split("=", 1)
        try:
            out[key.strip()] = scalar(text)
        except yaml.YAMLError:
            raise UsageError(f"--set {item}: the value '{text}' is not a YAML scalar") from None
    if args.scalar:
        out["codegen.scalar"] = args.scalar
    return out


def run(argv: Optional[List[str]] = None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    if args.cmake_dir:
        print(cmake_dir())
        return 0
    if args.plant is None:
        parser.error("the plant file is required")
    spec = load_spec(args.plant, _overrides(args))
    said = advice.notes(spec) + advice.warnings(spec)
    for p in said:                     # before generation, which may fail on something else
        print(p.format(), file=sys.stderr)
    analysed = analyse(spec)
    plan = analysed[1]
    for p in advice.work_note(spec, plan.ops_per_step, plan.nrollouts):
        print(p.format(), file=sys.stderr)
    if args.strict and any(p.severity == "warning" for p in said):
        print(f"{args.plant}: error: --strict: warnings above are errors", file=sys.stderr)
        return 2
    files = emit(analysed, GenerateOptions(reference_model=args.model_hpp, report=args.report))
    out = Path(args.output) if args.output else Path(".")
    say = (lambda *a: None) if args.quiet else (lambda *a: print(*a))
    if args.check:
        stale = [n for n, t in files.items() if args.output and read_or_none(out / n) != t]
        say(f"{args.plant}: valid; {spec.candidates.count} {spec.candidates.grid} candidates, "
            f"horizon {spec.n_p} samples, {spec.codegen.scalar}")
        if stale:
            for n in stale:
                print(f"{out / n}: out of date (regenerate with mptsc-gen {args.plant} -o {out})")
            return 1
        return 0
    if out.exists() and not out.is_dir():
        raise UsageError(f"{out}: error: -o: found a file that is not a folder; allowed: a folder for the "
                         "generated files (created if missing)")
    try:
        out.mkdir(parents=True, exist_ok=True)
        for name, text in files.items():
            write_atomically(out / name, text)
    except OSError as exc:
        raise UsageError(f"{out}: error: -o: cannot write the generated files ({exc.strerror or exc}); "
                         "allowed: a folder you may write to") from None
    for name, text in files.items():
        say(f"  {shown(out / name)}  ({len(text.splitlines())} lines)")
    rounds = f" + {plan.refine} refinement round(s) = {plan.nrollouts} rollouts" if plan.refine else ""
    say(f"{spec.name}: {plan.ncand} {spec.candidates.grid} candidates{rounds} x {spec.n_p} steps, "
        f"{spec.codegen.scalar}")
    return 0


def main(argv: Optional[List[str]] = None) -> int:
    # messages echo the user's text: never fail to print it on a terminal that is not UTF-8
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(AttributeError, ValueError):
            stream.reconfigure(errors="backslashreplace")
    try:
        status = run(argv)
    except MptscError as exc:
        print(str(exc), file=sys.stderr)
        status = exc.exit_status
    except KeyboardInterrupt:
        print("mptsc-gen: interrupted", file=sys.stderr)
        status = 130
    except Exception:  # a bug in mptsc-gen, not in the user's input
        if os.environ.get("MPTSC_DEBUG"):
            raise
        print("mptsc-gen: internal error; rerun with MPTSC_DEBUG=1 for details and please report it",
              file=sys.stderr)
        status = 3
    if argv is None:
        sys.exit(status)
    return status


if __name__ == "__main__":  # pragma: no cover
    main()
