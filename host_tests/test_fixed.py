"""codegen.scalar: fixed -- no floating point anywhere, decisions equivalent to the double
reference, closed loops that match it, zero saturations, and clear errors."""
import re
import subprocess

import numpy as np
import pytest

from conftest import EXAMPLES, ROOT, STRICT
from harness import simulate
from harness.equivalence import compare, random_rows
from mptsc_gen import cli, generate, host, load_spec
from mptsc_gen.generate import analyse

# every_function: a made-up plant with every function fixed point supports (sin, cos, tanh,
# atan, exp, sqrt, abs, sign, min, max), so each meets the analysis and the runtime in a step
ALL = {**EXAMPLES, "heater": ROOT / "examples" / "heater.yaml",
       "every_function": ROOT / "host_tests" / "plants" / "every_function.yaml",
       "vdp_mixed": ROOT / "host_tests" / "plants" / "vanderpol_mixed.yaml",
       # division by signals: 1 + 0.1 sin^2(theta) in [1, 1.1]; (1 + y/a)^2, limited to its
       # declared end in the box
       "cartpole": ROOT / "examples" / "cartpole.yaml", "maglev": ROOT / "examples" / "maglev.yaml"}
M3 = ["-mcpu=cortex-m3", "-mthumb", "-mfloat-abi=soft"]
# run-time helpers of floating point in the ARM EABI, and libm
FLOAT_HELPER = re.compile(r"^__aeabi_(f|d|cf|cd|[iu]?l?2[fd]|[fd]2)")
LIBM = {"sin", "cos", "tan", "tanh", "exp", "log", "sqrt", "atan", "atan2", "pow", "fabs", "floor", "ceil",
        "ldexp", "frexp", "fmod", "sinh", "cosh", "asin", "acos", "round", "lround", "fmax", "fmin"}


def fixed_plan(path, overrides=None):
    spec = load_spec(path, {"codegen.scalar": "fixed", **(overrides or {})})
    return analyse(spec)[2].fixed_plan


def write(spec, d):
    for name, text in generate(spec).items():
        (d / name).write_text(text)


@pytest.mark.parametrize("name", sorted(ALL))
@pytest.mark.parametrize("grid", ["adaptive", "linear"])
def test_no_floating_point_and_no_libm_on_cortex_m3(tmp_path, name, grid):
    spec = load_spec(ALL[name], {"codegen.scalar": "fixed", "candidates.grid": grid})
    write(spec, tmp_path)
    obj = tmp_path / "ctl.o"
    subprocess.run(["arm-none-eabi-gcc", *STRICT, *M3, "-O2", "-c", str(tmp_path / f"{spec.name}_mptsc.c"),
                    "-o", str(obj)], check=True)
    nm = subprocess.run(["arm-none-eabi-nm", "-u", str(obj)], capture_output=True, text=True, check=True).stdout
    undefined = [ln.split()[-1] for ln in nm.splitlines() if ln.strip()]
    bad = [s for s in undefined if FLOAT_HELPER.match(s) or s.rstrip("f") in LIBM or s in LIBM]
    assert not bad, f"floating point or libm symbols in fixed code: {bad}"
    # the only helper allowed is integer division (atan of |x| > 1 uses it)
    assert set(undefined) <= {"__aeabi_ldivmod", "__aeabi_uldivmod"}, undefined
    text = (tmp_path / f"{spec.name}_mptsc.c").read_text()
    assert not re.search(r"\b(float|double)\b", re.sub(r"/\*.*?\*/", "", text, flags=re.S))


def _feasibility_tolerance_holds(ref, spec, fp, X, R, c_u, rows):
    """Rows where fixed said feasible but double finds a violation: the double trajectory's
    largest excess must stay within the documented rounding bound of that state."""
    for k in rows:
        traj = ref.trajectory(X[k], R[k], c_u[k])[1:]
        for st, bound in zip(spec.states, fp.state_error):
            col = traj[:, st.index]
            excess = max([0.0] + ([float(np.max(col - st.max))] if st.max is not None else []) +
                         ([float(np.max(st.min - col))] if st.min is not None else []))
            assert excess <= bound, (k, st.name, excess, bound)


FIXED_CASES = ["vanderpol", "ecp220", "heater", "every_function", "vdp_mixed", "cartpole", "maglev"]


@pytest.mark.parametrize("name", FIXED_CASES)
def test_fixed_decisions_against_the_double_reference(reference, name):
    ctl = host.load(ALL[name], scalar="fixed")
    ref = reference(ALL[name])
    spec, fp = ctl.spec, fixed_plan(ALL[name])
    X, R, UP = random_rows(spec, 10_000, seed=3)
    eq = compare(ctl, ref, X, R, UP, soft=not spec.hard_states)
    print(f"\n{name}/fixed: {eq.summary()}")
    assert eq.max_regret <= 1e-3, eq.summary()
    if eq.claimed_feasible_but_not or eq.class_mismatch:
        c = ctl.decide(X, R, UP)
        scored = ref.evaluate_batch(X, R, c["u"])
        rows = [k for k in range(len(X)) if c["status"][k] == 0 and scored["violation"][k] > 0]
        _feasibility_tolerance_holds(ref, spec, fp, X, R, c["u"], rows)
        assert eq.class_mismatch <= len(rows)


@pytest.mark.parametrize("name", ["vanderpol", "ecp220", "cartpole", "maglev"])
def test_fixed_closed_loop_matches_double_with_no_saturation(reference, name):
    ref = reference(ALL[name])
    spec, fp = ref.spec, fixed_plan(ALL[name])
    ctl = host.load(ALL[name], scalar="fixed", cflags=(*host.DEFAULT_CFLAGS, "-DMPTSC_FIXED_COUNT_SATURATION"))
    dbl = simulate.run(ref, spec, ref.plant_step)
    fix = simulate.run(ctl, spec, ref.plant_step)
    e = simulate.nrmse(dbl.x[:, 0], fix.x[:, 0])
    print(f"\n{name}: NRMSE x1 fixed vs double = {e:.3g} %, saturations {ctl.saturations()}, "
          f"state error bounds {fp.state_error}")
    assert e <= 0.1
    assert ctl.saturations() == 0
    constrained = [k for k, st in enumerate(spec.states) if st.constrained]
    assert simulate.max_violation(spec, fix.x) <= max((fp.state_error[k] for k in constrained), default=0.0)
    assert fix.status_counts() == {0: len(fix.u)}


def test_fast_math_tanh_keeps_the_accuracy_contracts(reference):
    # codegen.fast_math in fixed point (mptsc_q_tanh_fast, 2^-15 where the default has
    # 2^-26): the ECP's friction tanh, 10,000 random states and the closed loop
    fast = {"codegen.fast_math": True}
    ref = reference(ALL["ecp220"])
    ctl = host.load(ALL["ecp220"], scalar="fixed", overrides=fast)
    spec = load_spec(ALL["ecp220"], {**fast, "codegen.scalar": "fixed"})
    assert "mptsc_q_tanh_fast(" in generate(spec)["ecp220_mptsc.c"]
    X, R, UP = random_rows(ctl.spec, 10_000, seed=3)
    eq = compare(ctl, ref, X, R, UP)
    print(f"\necp220/fixed/fast_math: {eq.summary()}")
    assert eq.max_regret <= 1e-3, eq.summary()
    assert eq.claimed_feasible_but_not == 0 and eq.class_mismatch == 0
    closed = host.load(ALL["ecp220"], scalar="fixed", overrides=fast,
                       cflags=(*host.DEFAULT_CFLAGS, "-DMPTSC_FIXED_COUNT_SATURATION"))
    dbl = simulate.run(ref, ref.spec, ref.plant_step)
    fix = simulate.run(closed, ref.spec, ref.plant_step)
    e = simulate.nrmse(dbl.x[:, 0], fix.x[:, 0])
    print(f"ecp220/fixed/fast_math: NRMSE x1 vs double = {e:.3g} %, saturations {closed.saturations()}")
    assert e <= 0.1 and closed.saturations() == 0


def test_debug_counters_see_limits_and_no_failed_proof(tmp_path):
    # A measurement beyond the box (x1 box +-4, x2 box +-2 for Van der Pol) is limited, and
    # the debug counter sees it; the proofs still hold, so nothing saturates.
    ctl = host.load(EXAMPLES["vanderpol"], scalar="fixed", cflags=(*host.DEFAULT_CFLAGS, "-DMPTSC_FIXED_COUNT_SATURATION"))
    ctl.step([0.0, 0.0], [0.5, 0.0])
    assert (ctl.saturations(), ctl.limits()) == (0, 0)
    ctl.step([7.9, 3.9], [0.5, 0.0])
    assert ctl.limits() > 0
    assert ctl.saturations() == 0
    plain = host.load(EXAMPLES["vanderpol"], scalar="fixed")
    assert (plain.saturations(), plain.limits()) == (-1, -1)


@pytest.mark.parametrize("name", FIXED_CASES)
def test_range_proofs_hold_on_random_states_beyond_the_ranges(name):
    # The debug build checks every narrowing the analysis proved safe; states drawn from
    # twice the declared ranges (so predictions run into the boxes) must not break one.
    ctl = host.load(ALL[name], scalar="fixed", cflags=(*host.DEFAULT_CFLAGS, "-DMPTSC_FIXED_COUNT_SATURATION"))
    spec = ctl.spec
    rng = np.random.default_rng(11)
    lo = np.array([st.range[0] for st in spec.states])
    hi = np.array([st.range[1] for st in spec.states])
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    X = mid + rng.uniform(-2, 2, (3000, len(lo))) * half
    R = mid + rng.uniform(-1, 1, (3000, len(lo))) * half
    UP = rng.uniform(spec.input.min, spec.input.max, 3000)
    ctl.decide(X, R, UP)
    print(f"\n{name}: limits {ctl.limits()}, saturations {ctl.saturations()}")
    assert ctl.limits() > 0          # the rows did reach the boxes
    assert ctl.saturations() == 0


def _plant(tmp_path, old, new, base="vanderpol"):
    text = EXAMPLES[base].read_text()
    assert old in text
    p = tmp_path / "p.yaml"
    p.write_text(text.replace(old, new))
    return p


@pytest.mark.parametrize("old,new,fragment", [
    ("x1: {range: [-2.5, 2.5]}", "x1: {}", "states.x1: found state 'x1' without range"),
    ("- x1 + u", "- log(1 + x1**2) + u", "dynamics.x2: the function 'log' has no fixed-point implementation"),
    ("- x1 + u", "- x1 + u + atan2(x1, x2)", "the function 'atan2' has no fixed-point implementation"),
    ("- x1 + u", "- x1 + u/x2", "dynamics.x2: found division by 'x2', which reaches [-1.5, 1.5], 0 included, "
                                "over the declared ranges (x2 in [-1.5, 1.5])"),
    ("- x1 + u", "- x1 + u*x1**(1/3)", "dynamics.x2: the power 1/3 has no fixed-point implementation"),
    ("- x1 + u", "- x1 + u + 1e-3*exp(12*x1)", "the subexpression 'exp(12*x1)' reaches"),
])
def test_fixed_point_errors_are_clear(tmp_path, capsys, old, new, fragment):
    p = _plant(tmp_path, old, new)
    assert cli.main([str(p), "--scalar", "fixed", "--check"]) == 2
    err = capsys.readouterr().err
    assert fragment in err and f"{p}:" in err and "Traceback" not in err, err
    if "subexpression" in fragment:
        assert "x1 in [-2.5, 2.5]" in err and "more than 32 bits" in err


def test_range_must_cover_the_constraint(tmp_path, capsys):
    p = _plant(tmp_path, "x2: {min: -0.3, max: 0.3, range: [-1.5, 1.5]}", "x2: {min: -0.3, max: 0.3, range: [-0.2, 1.5]}")
    assert cli.main([str(p), "--scalar", "fixed", "--check"]) == 2
    assert "does not cover min -0.3" in capsys.readouterr().err


def test_header_documents_q_formats_and_report_lists_everything(tmp_path):
    assert cli.main([str(EXAMPLES["ecp220"]), "--scalar", "fixed", "--report", "-o", str(tmp_path), "-q"]) == 0
    h = (tmp_path / "ecp220_mptsc.h").read_text()
    for frag in ["typedef int32_t ecp220_real_t;", "typedef int64_t ecp220_cost_t;", "#define ECP220_X_X1_FRAC 25",
                 "#define ECP220_X_X2_FRAC 26", "#define ECP220_U_U_FRAC 29", "ECP220_X_X2_TO_DOUBLE(raw)",
                 "Q5.26, range [-10, 10]", "Worst-case rounding error"]:
        assert frag in h, frag
    report = (tmp_path / "ecp220_mptsc_report.md").read_text()
    for frag in ["| x_x2 | state | x2 | [-10, 10] | Q5.26 |", "tanh(5.37*x2)", "error bound",
                 "int64, 45 fraction bits"]:
        assert frag in report, frag
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(
        ["ecp220_mptsc.c", "ecp220_mptsc.h", "ecp220_mptsc_report.md", "mptsc_fixed.h", "mptsc_fixed_tables.h",
         "mptsc_runtime.h"])


def test_van_der_pol_step_is_proven_and_the_heater_cost_covers_its_box():
    # Van der Pol: every narrowing in the horizon step is proven (no saturating narrow
    # left in the loop), the states are limited to their boxes, and sums of proven terms
    # are added in 32 bits.
    step = fixed_plan(EXAMPLES["vanderpol"]).step_lines
    text = "\n".join(step)
    assert "mptsc_q_narrow" not in text and "mptsc_q_shift" not in text, text
    assert sum("mptsc_q_limit_box(n_" in ln for ln in step) == 2
    n_x2 = next(ln for ln in step if ln.startswith("const int32_t n_x2 = "))
    assert "mptsc_q_floor(" in n_x2 and "mptsc_q_align64" not in n_x2, n_x2
    # heater: T - T_ref spans [-256, 256] over the boxes, all of Q8.23: a stage-cost value,
    # its format is one bit coarser (Q9.22) so that it is proven, a sum of words, instead
    # of saturating beyond the ranges
    heater = "\n".join(fixed_plan(ALL["heater"]).step_lines)
    assert "const int32_t c0 = ((x_T >> 1) + ((-r_T) >> 1));" in heater and "Q9.22" in heater, heater



def test_every_function_step_is_proven_throughout():
    # the plant keeps each function's argument inside its format over the boxes, so no
    # narrowing of its step needs a saturation test (the proofs are checked at run time
    # by test_range_proofs_hold_on_random_states_beyond_the_ranges)
    text = "\n".join(fixed_plan(ALL["every_function"]).step_lines)
    assert "mptsc_q_narrow(" not in text and "mptsc_q_shift(" not in text, text
    for fn in ("sin", "cos", "tanh", "atan", "exp", "sqrt", "abs", "sign", "min", "max"):
        assert f"mptsc_q_{fn}(" in text, fn
