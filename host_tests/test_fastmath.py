"""codegen.fast_math: the runtime's float approximations (runtime/mptsc_fastmath.h)
against double over their documented domain, and what the generator does with them."""
import re
import subprocess
import sys

import numpy as np
import pytest

from conftest import EXAMPLES, ROOT, STRICT
from harness.build import cached_build
from harness.equivalence import compare, random_rows
from mptsc_gen import generate, host, load_spec

RUNTIME = ROOT / "runtime"


@pytest.fixture(scope="module", params=[[], ["-mfma"]], ids=["plain", "fused"])
def probe(request):
    flags = [*STRICT, "-O2", "-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-I", str(RUNTIME),
             *request.param]
    exe = cached_build("fastmath_probe", {}, [ROOT / "host_tests/c/fastmath_probe.c"], flags, "gcc", "probe",
                       extra_inputs=[RUNTIME / "mptsc_fastmath.h", RUNTIME / "mptsc_runtime.h"])

    def run(op, x):
        x = np.ascontiguousarray(x, dtype=np.float32)
        proc = subprocess.run([str(exe), op, str(len(x))], input=x.tobytes(), capture_output=True)
        assert proc.returncode == 0, proc.stderr.decode()[-2000:]
        return np.frombuffer(proc.stdout, dtype=np.float32).astype(np.float64)
    return run


def test_tanh_error_bound_and_shape(probe):
    rng = np.random.default_rng(1)
    x = np.concatenate([np.linspace(-20, 20, 400_001), rng.uniform(-1e9, 1e9, 100_000),
                        np.geomspace(1e-30, 1e9, 20_000), -np.geomspace(1e-30, 1e9, 20_000), [0.0]]).astype(np.float32)
    y = probe("tanh", x)
    exact = np.tanh(x.astype(np.float64))
    err = np.max(np.abs(y - exact))
    print(f"\nfast tanh: max abs error {err:.3g}")
    assert err <= 7e-4
    assert np.all(np.abs(y) <= 1.0 + 7e-4)             # the error bound, not more
    assert np.array_equal(probe("tanh", -x), -y)          # odd


def test_exp_error_bound_and_clamps(probe):
    x = np.concatenate([np.linspace(-86.6, 88.0, 500_001), np.random.default_rng(2).uniform(-10, 10, 100_000)])
    x = x.astype(np.float32)
    y = probe("exp", x)
    exact = np.exp(x.astype(np.float64))
    rel = np.abs(y - exact) / exact
    small = np.abs(x) <= 10
    print(f"\nfast exp: max relative error {np.max(rel):.3g}, for |x| <= 10 {np.max(rel[small]):.3g}")
    assert np.max(rel) <= 4.5e-6
    assert np.max(rel[small]) <= 7e-7
    out = probe("exp", np.array([-1e30, -200, 200, 1e30], np.float32))
    assert np.all(np.isfinite(out)) and out[0] < 3e-38 and out[-1] > 1e38


def _float_literals(text):
    return re.sub(r"\b\d+\.\d+(?:e[-+]?\d+)?f\b", "<float>", text)


def test_header_is_what_the_script_writes():
    """Everything but the fitted coefficients: the tanh fit's iterated least squares does
    not give the same digits on every machine (on one fresh machine with numpy 2.4 the
    second digit of p1 differed), so the coefficients the header commits are held to the
    errors it states by the tests below instead, and the text around them to the script."""
    proc = subprocess.run([sys.executable, str(RUNTIME / "tools" / "make_fastmath.py")], capture_output=True,
                          text=True, check=True)
    assert _float_literals(proc.stdout) == _float_literals((RUNTIME / "mptsc_fastmath.h").read_text()), \
        "runtime/mptsc_fastmath.h is stale: rerun runtime/tools/make_fastmath.py"


def test_fast_math_replaces_libm_in_the_generated_code():
    files = generate(load_spec(EXAMPLES["ecp220"], {"codegen.fast_math": True}))
    c = files["ecp220_mptsc.c"]
    assert "mptsc_fast_tanh_scaled_f(x_x2, 5.37f, -0.027699115f)" in c and "tanhf(" not in c
    assert "#include <math.h>" not in c and '#include "mptsc_fastmath.h"' in c
    assert "mptsc_fastmath.h" in files
    plain = generate(load_spec(EXAMPLES["ecp220"]))
    assert "mptsc_fastmath.h" not in plain and "tanhf(" in plain["ecp220_mptsc.c"]


@pytest.mark.parametrize("name", ["vanderpol", "ecp220"])
def test_no_division_left_in_the_rollout(name):
    c = generate(load_spec(EXAMPLES[name], {"codegen.fast_math": True}))[f"{name}_mptsc.c"]
    body = c[c.index(f"int {name}_step("):]
    code = re.sub(r"/\*.*?\*/", "", body, flags=re.S)
    assert "/" not in code, "a division is left in the step function"


def test_fast_math_decisions_against_the_double_reference(reference):
    ctl = host.load(EXAMPLES["ecp220"], scalar="float", overrides={"codegen.fast_math": True})
    ref = reference("ecp220")
    X, R, UP = random_rows(ctl.spec, 10_000, seed=4)
    eq = compare(ctl, ref, X, R, UP)
    print(f"\necp220/float/fast_math: {eq.summary()}")
    assert eq.claimed_feasible_but_not == 0 and eq.class_mismatch == 0
    assert eq.max_regret <= 1e-4, eq.summary()
