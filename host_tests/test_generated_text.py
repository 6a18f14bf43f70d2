"""The generated text itself: deterministic bytes, golden files, prefixing, docs."""
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import REFUSED, ROOT
from mptsc_gen import GenerateOptions, generate, load_spec

GOLDEN = Path(__file__).parent / "golden"
HEATER = ROOT / "examples" / "heater.yaml"
# the examples, and test plants with a disturbance estimator (its own lines in the step)
ALL_EXAMPLES = sorted((ROOT / "examples").glob("*.yaml")) + \
    [Path(__file__).parent / "plants" / f"{p}.yaml" for p in ("ecp220_mismatch", "heater_mismatch")]
# the C++ model header takes no estimates (the generator refuses --model-hpp there)
NO_MODEL_HPP = {"ecp220m", "heaterm"}


def _cli(plant, out, seed, *extra):
    env = dict(os.environ, PYTHONHASHSEED=str(seed))
    hpp = [] if load_spec(plant).name in NO_MODEL_HPP else ["--model-hpp"]
    subprocess.run([sys.executable, "-m", "mptsc_gen", str(plant), "-o", str(out), "-q", *hpp, *extra],
                   check=True, env=env)
    return {p.name: p.read_bytes() for p in sorted(out.iterdir())}


@pytest.mark.parametrize("plant", ALL_EXAMPLES, ids=[p.stem for p in ALL_EXAMPLES])
@pytest.mark.parametrize("scalar", ["float", "double", "fixed"])
def test_generating_twice_gives_identical_bytes(plant, scalar, tmp_path):
    if (plant.stem, scalar) in REFUSED:
        # a refusal is output too: the same located message on every run
        runs = [subprocess.run([sys.executable, "-m", "mptsc_gen", str(plant), "-o", str(tmp_path / k), "-q",
                                "--scalar", scalar], capture_output=True, text=True,
                               env=dict(os.environ, PYTHONHASHSEED=str(seed)))
                for k, seed in (("a", 1), ("b", 4242))]
        assert [r.returncode for r in runs] == [2, 2] and runs[0].stderr == runs[1].stderr
        assert REFUSED[(plant.stem, scalar)] in runs[0].stderr and f"{plant}:" in runs[0].stderr
        return
    a = _cli(plant, tmp_path / "a", 1, "--scalar", scalar, "--report")
    b = _cli(plant, tmp_path / "b", 4242, "--scalar", scalar, "--report")
    assert a.keys() == b.keys() and len(a) >= 4
    for name in a:
        assert a[name] == b[name], f"{name} differs between two runs"


@pytest.mark.parametrize("scalar", ["float", "double", "fixed"])
def test_golden_heater(scalar):
    """Golden text for the small example; regenerate with MPTSC_UPDATE_GOLDEN=1 after a
    deliberate change, and review the diff."""
    # the runtime headers are copied verbatim: only what the generator writes is golden
    files = {n: t for n, t in generate(load_spec(HEATER, {"codegen.scalar": scalar})).items()
             if n.startswith("heater_")}
    d = GOLDEN / f"heater_{scalar}"
    if os.environ.get("MPTSC_UPDATE_GOLDEN"):
        d.mkdir(parents=True, exist_ok=True)
        for name, text in files.items():
            (d / name).write_text(text)
    assert sorted(p.name for p in d.iterdir()) == sorted(files)
    for name, text in files.items():
        want = (d / name).read_text()
        assert text == want, f"{name} differs from {d / name} (MPTSC_UPDATE_GOLDEN=1 to accept a deliberate change)"


def _global_symbols(c_text):
    # file-scope definitions: functions and objects that start at column 0
    names = set()
    for m in re.finditer(r"^(?:static\s+)?(?:const\s+)?[A-Za-z_][A-Za-z0-9_]*\s+\**([A-Za-z_][A-Za-z0-9_]*)\s*[\[(=]",
                         c_text, re.M):
        names.add(m.group(1))
    return names


@pytest.mark.parametrize("plant", ALL_EXAMPLES, ids=[p.stem for p in ALL_EXAMPLES])
def test_every_emitted_symbol_and_macro_carries_the_prefix(plant):
    spec = load_spec(plant)
    files = generate(spec, GenerateOptions(reference_model=spec.name not in NO_MODEL_HPP, host_shim=True))
    p, P = spec.name, spec.name.upper()
    for name, text in files.items():
        if name.startswith("mptsc_"):
            continue      # the runtime headers: the runtime's own prefix, checked below
        if name.endswith((".c", ".h")):
            for sym in _global_symbols(text):
                assert sym.startswith(p + "_"), f"{name}: '{sym}' lacks the prefix"
            for m in re.finditer(r"^#define\s+([A-Za-z_][A-Za-z0-9_]*)", text, re.M):
                assert m.group(1).startswith(P + "_") or m.group(1) == "_POSIX_C_SOURCE", (name, m.group(1))
            for m in re.finditer(r"typedef\s+[^;]*?\s([A-Za-z_][A-Za-z0-9_]*)\s*;", text):
                assert m.group(1).startswith(p + "_"), (name, m.group(1))
    assert f"#ifndef {P}_MPTSC_H_" in files[f"{p}_mptsc.h"]


def test_runtime_symbols_carry_the_runtime_prefix():
    text = generate(load_spec(HEATER))["mptsc_runtime.h"]
    for m in re.finditer(r"^#define\s+([A-Za-z_][A-Za-z0-9_]*)", text, re.M):
        assert m.group(1).startswith("MPTSC_"), m.group(1)
    for m in re.finditer(r"static inline \w+ (\w+)\(", text):
        assert m.group(1).startswith("mptsc_"), m.group(1)


def test_float_literals_are_suffixed_and_no_double_math_in_float_code():
    for plant in ALL_EXAMPLES:
        text = generate(load_spec(plant, {"codegen.scalar": "float"}))[f"{load_spec(plant).name}_mptsc.c"]
        code = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
        for lit in re.findall(r"(?<![\w.])(\d+\.\d*(?:e-?\d+)?)(?![\w.])", code):
            pytest.fail(f"{plant.name}: unsuffixed literal {lit} in float code")
        assert not re.search(r"\b(tanh|exp|sin|cos|sqrt|fabs|pow|log)\(", code), "double libm call in float code"


def test_header_documents_the_plant():
    h = generate(load_spec(ROOT / "examples" / "ecp220.yaml"))["ecp220_mptsc.h"]
    for fragment in ["x2' =", "tanh(beta*x2)", "[-5, 5]", "Input u in [-1, 1]", "Q = 1 0; 0 0.006",
                     "15, adaptive polynomial grid", "MPTSC_BAD_INPUT", "ECP220_NCAND 15", "ECP220_NP 10"]:
        assert fragment in h, fragment


HEATER_RT = ROOT / "host_tests" / "plants" / "heater_runtime.yaml"


def _function(text: str, name: str) -> str:
    start = text.index(f"\n{name}(") if f"\n{name}(" in text else text.index(f" {name}(")
    return text[start:text.index("\n}\n", start)]


@pytest.mark.parametrize("scalar", ["float", "fixed"])
@pytest.mark.parametrize("both", [False, True], ids=["Ta", "Ta-and-tau"])
def test_parameter_only_arithmetic_is_hoisted_into_set_params(tmp_path, scalar, both):
    """docs/design.md, Run-time parameters: what depends on the run-time parameters alone
    is derived once per set_params (ctl->kp); the step only loads it."""
    text = HEATER_RT.read_text()
    if both:
        text = text.replace("  tau: 30.0    # time constant [s]", "  tau: {value: 30.0, runtime: true, range: [10.0, 60.0]}")
        text = text.replace("[[0.0, [20.0]], [120.0, [35.0]], [420.0, [5.0]]]",
                            "[[0.0, [20.0, 30.0]], [120.0, [35.0, 45.0]], [420.0, [5.0, 20.0]]]")
    p = tmp_path / "heater_rt.yaml"
    p.write_text(text)
    files = generate(load_spec(p, {"codegen.scalar": scalar}))
    c, h = files["heater_rt_mptsc.c"], files["heater_rt_mptsc.h"]
    step = _function(c, "heater_rt_step")
    derive = _function(c, "heater_rt_derive")
    assert "prm_" not in step and "ctl->param" not in step, "the step reads a parameter itself"
    assert "ctl->kp[0]" in step and "/" not in re.sub(r"/\*.*?\*/", "", step, flags=re.S)
    assert "ctl->kp[0] =" in derive and "prm_Ta" in derive
    assert "heater_rt_derive(ctl);" in _function(c, "heater_rt_set_params")
    assert "heater_rt_derive(ctl);" in _function(c, "heater_rt_init")
    assert "#define HEATER_RT_NPARAM " + ("2" if both else "1") in h
    assert "#define HEATER_RT_PARAM_TA 0" in h and (not both or "#define HEATER_RT_PARAM_TAU 1" in h)
    assert "int heater_rt_set_params(heater_rt_ctl_t *ctl, const heater_rt_real_t p[HEATER_RT_NPARAM]);" in h
