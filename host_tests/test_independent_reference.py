"""The references' own front end (harness/independent.py) and integrators
(reference/integrators.hpp, casadi_model.integrator_step): independent of the generator,
agreeing with it on every plant, catching a generator naming bug, and RK4 exact.

A state named h1 once collided with a generator temporary and the controller was silently
wrong while every equivalence test passed.
test_renamed_plants_decide_as_the_independent_reference is a test that would have caught
it: run against the generator of that time it fails (docs/design.md, The double
reference), and its reference cannot share such a bug."""
import ast
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
import yaml

from conftest import ROOT
from harness import independent, rename
from harness.equivalence import compare, random_rows
from harness.reference import REFERENCE_DIR, Reference
from mptsc_gen.disturbance import disturbed
from mptsc_gen import host, symbols
from mptsc_gen.spec import load_spec

HARNESS = ROOT / "host_tests" / "harness"
N = 10_000
EXAMPLES = {n: ROOT / "examples" / f"{n}.yaml" for n in ("vanderpol", "ecp220", "heater")}
PLANTS = {**EXAMPLES, **{p.stem: p for p in sorted((ROOT / "host_tests" / "plants").glob("*.yaml"))}}


def _generator_accepts(path):
    """The generator takes it (a plant file it refuses has nothing to compare)."""
    try:
        load_spec(path)
        return True
    except Exception:
        return False


ACCEPTED = [n for n, p in PLANTS.items() if _generator_accepts(p)]


# ---------------------------------------------------------------------------- independence

def _imports(path: Path):
    """(absolute module names, relative module names) a Python file imports."""
    absolute, relative = set(), set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            absolute |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            (relative if node.level else absolute).add(node.module or "")
    return absolute, relative


@pytest.mark.parametrize("module", ["independent.py", "casadi_model.py"])
def test_the_front_end_imports_nothing_of_the_generator(module):
    absolute, relative = _imports(HARNESS / module)
    assert not [m for m in absolute if m.split(".")[0] == "mptsc_gen"], absolute
    # within the harness only the front end itself, which imports nothing relative
    assert relative <= {"independent"}, relative
    assert _imports(HARNESS / "independent.py")[1] == set()


def test_loading_the_front_end_loads_no_generator_module():
    code = ("import sys, harness.independent, harness.casadi_model; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] == 'mptsc_gen'))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         cwd=ROOT / "host_tests").stdout
    assert out.strip() == "[]"


def test_the_reference_builds_include_no_generator_output():
    """The C++ side: the reference, its C ABIs and the Ipopt MPC include only their own
    headers, the front end's model, Eigen, Ipopt and the standard library."""
    files = independent.model_files(independent.read_plant(EXAMPLES["vanderpol"]))
    assert list(files) == [independent.HEADER]
    own = {p.name for p in REFERENCE_DIR.iterdir()} | {independent.HEADER}
    system = {"array", "chrono", "cmath", "cstdint", "limits", "string", "utility", "vector", "algorithm", "Eigen/Core",
              "IpIpoptApplication.hpp", "IpSolveStatistics.hpp", "IpTNLP.hpp"}
    texts = [*files.values(), *(p.read_text() for p in REFERENCE_DIR.iterdir())]
    includes = [line.split(None, 1)[1].strip() for text in texts for line in text.splitlines()
                if line.startswith("#include")]
    assert includes
    for inc in includes:
        if inc.startswith('"'):
            assert inc.strip('"') in own, inc
        elif inc.startswith("<"):
            assert inc.strip("<>") in system, inc
        else:
            assert inc == "MPTSC_MODEL_HEADER", inc     # the front end's header, by the harness's -D


# pendulum_abs_cost: the epigraph form of a non-smooth stage cost (slacks, rows and pieces)
WARNING_CASES = [("every_function", "euler"), ("every_function", "rk4"), ("heater", "rk4"), ("cartpole_acados", "euler"),
                 ("pendulum_abs_cost", "euler")]


@pytest.mark.parametrize("plant,integrator", WARNING_CASES, ids=[f"{p}-{i}" for p, i in WARNING_CASES])
def test_the_model_and_its_users_compile_warning_free(tmp_path, plant, integrator):
    """The printed header (every function of the language and its derivatives in
    every_function) with the reference's and the Ipopt MPC's C ABIs, both integrators."""
    from harness.build import eigen_cflags, pkg_config
    from harness.reference import MODEL_DEFINES
    files = independent.model_files(independent.read_plant(PLANTS[plant], {"integrator": integrator}))
    for name, text in files.items():
        (tmp_path / name).write_text(text)
    # Ipopt's own headers are not warning-free under -Wextra: included as system headers
    ipopt = [f"-isystem{f[2:]}" if f.startswith("-I") else f for f in pkg_config("--cflags", "ipopt")]
    for source, extra in (("reference_capi.cpp", []), ("ipopt_capi.cpp", ipopt)):
        cmd = ["g++", "-std=c++17", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Wshadow", "-Werror", "-fsyntax-only",
               "-I", str(tmp_path), "-I", str(REFERENCE_DIR), *eigen_cflags(), *MODEL_DEFINES, *extra,
               str(REFERENCE_DIR / source)]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr[-3000:]


def test_user_names_never_reach_the_cxx(tmp_path):
    """The header depends on positions only: renamed plants print the same bytes."""
    for name in ("vanderpol", "ecp220", "heater"):
        path = EXAMPLES[name]
        n = len(rename.names_of(yaml.safe_load(path.read_text())))
        p = tmp_path / f"{name}.yaml"
        p.write_text(rename.rename_plant(path, rename.GENERATOR_LIKE[:n]))
        want = independent.model_files(independent.read_plant(path))
        assert independent.model_files(independent.read_plant(p)) == want


# ---------------------------------------------------------------------------- the collision

def _renamed(tmp_path, path, kind):
    n = len(rename.names_of(yaml.safe_load(path.read_text())))
    like = rename.GENERATOR_LIKE
    names = like[:n] if kind == "generator-like" else like[7:7 + n]
    p = tmp_path / f"{path.stem}_{kind}.yaml"
    p.write_text(rename.rename_plant(path, names))
    return p


COLLISION = [(p, k) for p in ("vanderpol", "ecp220") for k in ("generator-like", "generator-like-shifted")]


@pytest.mark.parametrize("plant,kind", COLLISION, ids=[f"{p}-{k}" for p, k in COLLISION])
def test_renamed_plants_decide_as_the_independent_reference(tmp_path, plant, kind):
    """States, input and parameters named like the generator's temporaries (h0, h1, t0,
    c0, fq0, ...): the double C still picks exactly the independent reference's candidate."""
    path = _renamed(tmp_path, EXAMPLES[plant], kind)
    ctl = host.load(path, scalar="double")
    ref = Reference(path)
    X, R, UP = random_rows(ctl.spec, N, seed=12)
    eq = compare(ctl, ref, X, R, UP)
    print(f"\n{plant}/{kind}/double: {eq.summary()}")
    assert eq.same_index == N, eq.summary()
    assert eq.status_equal == N, eq.summary()


# ---------------------------------------------------------------------------- agreement

def _points(spec, rng, n):
    for _ in range(n):
        x = [rng.uniform(*(s.range or (-1.0, 1.0))) for s in spec.states]
        r = [rng.uniform(*(s.range or (-1.0, 1.0))) for s in spec.states]
        u = [rng.uniform(i.min, i.max) for i in spec.inputs]
        up = [rng.uniform(i.min, i.max) for i in spec.inputs]
        yield x, r, u, up


@pytest.mark.parametrize("name", ACCEPTED)
def test_both_front_ends_read_every_plant_alike(name):
    """Two readings of the same file: f, stage and terminal agree numerically, the boxes,
    timing and candidates exactly. A disagreement is a bug in one of the front ends."""
    spec = load_spec(PLANTS[name])
    plant = independent.read_plant(PLANTS[name])
    assert [(s.min, s.max) for s in plant.states] == [(s.min, s.max) for s in spec.states]
    assert [i.name for i in plant.inputs] == [i.name for i in spec.inputs]
    for i, pi in zip(spec.inputs, plant.inputs):
        assert (pi.min, pi.max, pi.initial, pi.safe) == (i.min, i.max, i.initial, i.safe)
        c = i.candidates
        assert (pi.count, pi.adaptive, pi.order, pi.slope) == (c.count, c.grid == "adaptive", c.order, c.slope)
    assert (plant.candidate_set, plant.refine) == (spec.candidates.set, spec.candidates.refine)
    assert (plant.dt, plant.n_p) == (spec.sample_time, spec.n_p)
    assert (plant.soft, plant.soft_weight) == (spec.constraints.mode == "soft", spec.constraints.weight)
    assert [plant.weight_of(s) for s in plant.states] == [spec.soft_weight(st) for st in spec.states]
    assert (plant.terminal is None) == (spec.cost.terminal is None)

    gx, gus, gr = spec.state_symbols(), spec.input_symbols(), spec.reference_symbols()
    gup = tuple(symbols.input_prev(k) for k in range(len(spec.inputs)))
    params = spec.parameter_values()
    # the run-time parameters alike: names, order, defaults and ranges; f and the costs then
    # with the parameters as arguments at random values in their ranges
    # (the front end appends one run-time parameter per disturbance estimate)
    nd = 0 if spec.disturbance is None else spec.disturbance.nd
    user_runtime = plant.runtime[:len(plant.runtime) - nd]
    assert [(p.name, float(p.value), p.range) for p in spec.runtime_parameters] == \
        [(p.name, p.value, p.range) for p in user_runtime]
    gp = spec.runtime_symbols()
    if spec.cost.Q is not None:
        e = sp.Matrix(gx) - sp.Matrix(gr)
        g_stage = (e.T * sp.Matrix(spec.cost.Q) * e)[0]
    else:
        g_stage = spec.cost.stage.subs(params)
    g_terminal = spec.cost.terminal.subs(params) if spec.cost.terminal is not None else sp.Integer(0)
    # a disturbance model: the generator's d symbols, the front end's last run-time parameters
    gd = tuple(symbols.disturbance(k) for k in range(nd))
    f_gen = disturbed([e.subs(params) for e in spec.dynamics], spec.disturbance, gus)
    gen = sp.lambdify((*gx, *gus, *gup, *gr, *gp, *gd), [*f_gen, g_stage, g_terminal], "math")
    ind = sp.lambdify((*plant.x, *plant.us, *plant.ups, *plant.r, *plant.ps),
                      [*plant.f, plant.stage, plant.terminal or sp.Integer(0)], "math")
    if nd:
        assert np.allclose(plant.disturbance.gain, spec.disturbance.gain, rtol=1e-12, atol=1e-15)
    rng = np.random.default_rng(61)
    checked = 0
    for x, r, u, up in _points(spec, rng, 200):
        p = [rng.uniform(*(q.range or (q.value - 1.0, q.value + 1.0))) for q in user_runtime]
        d = [rng.uniform(lo, hi) for lo, hi in spec.disturbance.range] if nd else []
        try:
            want = gen(*x, *u, *up, *r, *p, *d)
        except (ValueError, ZeroDivisionError, OverflowError):
            continue        # outside the model's domain (a logarithm, a division): skip the point
        assert ind(*x, *u, *up, *r, *p, *d) == pytest.approx(want, rel=1e-12, abs=1e-12)
        checked += 1
    assert checked >= 100


def _write(tmp_path, text, name="plant"):
    p = tmp_path / f"{name}.yaml"
    p.write_text(text)
    return p


BASE = """name: {name}
states:
  x1: {{}}
  x2: {{}}
inputs:
  u: {{min: -1.0, max: 1.0}}
{params}dynamics:
{dynamics}sample_time: 0.1
horizon: 0.5
cost:
{cost}candidates: {{count: 5, grid: linear}}
"""


def test_parameters_fold_exactly_in_any_order_and_yaml_1_1_numbers_are_read(tmp_path):
    # PyYAML reads 1e-2 as text; tau is defined before the parameters it uses
    p = _write(tmp_path, BASE.format(name="fold", params="parameters:\n  tau: L/R\n  L: 1e-2\n  R: 3\n  g: 2*tau\n",
                                     dynamics="  x1: x2/tau\n  x2: -g*x1 + u\n", cost="  Q: [1.0, 2.5e-1]\n"))
    plant = independent.read_plant(p)
    s0, s1 = plant.x
    assert plant.f == (300 * s1, -sp.Rational(2, 300) * s0 + plant.u)
    r0, r1 = plant.r
    assert sp.expand(plant.stage - ((s0 - r0) ** 2 + sp.Rational(1, 4) * (s1 - r1) ** 2)) == 0


@pytest.mark.parametrize("params,dynamics,what", [
    ("parameters:\n  a: b\n  b: a\n", "  x1: a*x2\n  x2: u\n", "cycle"),
    ("", "  x1: x3\n  x2: u\n", "undeclared"),
    ("", "  x1: gamma(x2)\n  x2: u\n", "outside the plant language"),
    ("", "  x1: x2 ^ 2\n  x2: u\n", "cannot parse"),
])
def test_the_front_end_refuses_what_it_cannot_read(tmp_path, params, dynamics, what):
    p = _write(tmp_path, BASE.format(name="bad", params=params, dynamics=dynamics, cost="  Q: [1.0, 1.0]\n"))
    with pytest.raises(independent.PlantError, match=what):
        independent.read_plant(p)


NAN_STAGES = {"max": "max((x1 - x1_ref)**2, sqrt(u) - 100)", "min": "min((x1 - x1_ref)**2, 100 - sqrt(u))",
              "sign": "(x1 - x1_ref)**2 + 10*sign(sqrt(u))"}


@pytest.mark.parametrize("function", sorted(NAN_STAGES))
def test_nan_does_not_hide_behind_min_max_or_sign(tmp_path, function):
    """For u < 0 the stage is NaN; std::fmax, std::fmin or a sign of 0 would make it a
    number, and u = -1 would then be the cheapest; u = 0 is the cheapest finite one."""
    name, stage = f"nan_{function}", NAN_STAGES[function]
    p = _write(tmp_path, BASE.format(name=name, params="", dynamics="  x1: u\n  x2: 0\n", cost=f"  stage: {stage}\n"),
               name)
    ref = Reference(p)
    assert ref.step([0.0, 0.0], [-1.0, 0.0]) == (0.0, 0)
    j, _, finite = ref.evaluate([0.0, 0.0], [-1.0, 0.0], -1.0)
    assert not finite and math.isnan(j)


# ---------------------------------------------------------------------------- RK4

def _rk4(f, x, u, h):
    x = np.asarray(x, float)
    k1 = np.array(f(x, u))
    k2 = np.array(f(x + h / 2 * k1, u))
    k3 = np.array(f(x + h / 2 * k2, u))
    k4 = np.array(f(x + h * k3, u))
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


RK4 = {"integrator": "rk4"}
RK4_PLANTS = ["vanderpol", "ecp220", "heater", "every_function"]


@pytest.mark.parametrize("name", RK4_PLANTS)
def test_rk4_reference_steps_and_rolls_out_as_a_python_rk4(name):
    ref = Reference(PLANTS[name], overrides=RK4)
    euler = Reference(PLANTS[name])
    assert (ref.plant.integrator, euler.plant.integrator) == ("rk4", "euler")
    f = ref.plant.numeric_f()
    h = ref.plant.dt
    X, R, UP = random_rows(ref.spec, 200, seed=72)
    differs = 0
    for x, r, u in zip(X, R, UP):
        want = _rk4(f, x, u, h)
        assert ref.plant_step(x, u) == pytest.approx(want, rel=1e-12, abs=1e-12)
        differs += not np.allclose(euler.plant_step(x, u), want, rtol=1e-9, atol=1e-12)
        traj = [np.asarray(x, float)]
        for _ in range(ref.n_p):
            traj.append(_rk4(f, traj[-1], u, h))
        assert np.allclose(ref.trajectory(x, r, u), traj, rtol=1e-12, atol=1e-12)
    # the comparison can tell the integrators apart
    assert differs > 150


@pytest.mark.parametrize("name", ["vanderpol", "ecp220"])
def test_rk4_sensitivities_and_gradient_are_central_differences(examples, name):
    from harness.ipopt_mpc import IpoptMpc
    mpc = IpoptMpc(examples[name], overrides=RK4)
    ref = Reference(examples[name], overrides=RK4)
    X, R, UP = random_rows(ref.spec, 30, seed=73)
    h = 1e-6
    for x, r, u in zip(X, R, UP):
        u = float(np.clip(u, ref.plant.input.min + h, ref.plant.input.max - h))
        roll = mpc.rollout(x, r, u)
        j, v, _ = ref.evaluate(x, r, u)
        assert roll["cost"] == pytest.approx(j, rel=1e-12, abs=1e-14)
        assert np.allclose(roll["x"], ref.trajectory(x, r, u), rtol=1e-12, atol=1e-12)
        plus, minus = mpc.rollout(x, r, u + h), mpc.rollout(x, r, u - h)
        assert np.allclose(roll["s"], (plus["x"] - minus["x"]) / (2 * h), rtol=1e-5, atol=1e-7)
        assert roll["dcost"] == pytest.approx((plus["cost"] - minus["cost"]) / (2 * h), rel=1e-5, abs=1e-7)


@pytest.mark.parametrize("name", ["vanderpol", "heater"])
def test_rk4_sqp_scores_as_the_reference(name):
    from harness.sqp_mpc import SqpMpc
    ref = Reference(PLANTS[name], overrides=RK4)
    sqp = SqpMpc(PLANTS[name], overrides=RK4)
    euler = Reference(PLANTS[name])
    X, R, UP = random_rows(ref.spec, 100, seed=74)
    for x, r, u in zip(X, R, UP):
        j, v, _ = ref.evaluate(x, r, u)
        assert sqp.evaluate(x, r, u) == pytest.approx((j, v), rel=1e-12, abs=1e-12)
    assert not all(euler.evaluate(x, r, u)[0] == pytest.approx(ref.evaluate(x, r, u)[0], rel=1e-9)
                   for x, r, u in zip(X, R, UP))


def test_the_integrator_key_of_a_plant_file_is_read(tmp_path):
    """`integrator: rk4` in the file; the generator does not read the key (yet), the
    references do."""
    text = EXAMPLES["vanderpol"].read_text().replace("sample_time: 0.01", "integrator: rk4\nsample_time: 0.01")
    p = _write(tmp_path, text, "vanderpol_rk4")
    ref = Reference(p)
    assert ref.plant.integrator == "rk4"
    assert ref.spec.n_p == ref.n_p
    x, u = [0.7, -0.2], 0.4
    assert ref.plant_step(x, u) == pytest.approx(_rk4(ref.plant.numeric_f(), x, u, ref.plant.dt), rel=1e-12)
