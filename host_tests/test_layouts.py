"""codegen.layout (lockstep | sequential | auto) and codegen.pruning: the same decisions as
the double reference whatever the loop shape, and clear errors where they cannot apply."""
import subprocess

import numpy as np
import pytest

from conftest import EXAMPLES, REFUSED, ROOT
from harness import simulate
from harness.equivalence import compare, random_rows
from mptsc_gen import cli, generate, host, load_spec
from mptsc_gen.model import build_model, chain_length

N = 10_000
ALL = {**EXAMPLES, "heater": ROOT / "examples" / "heater.yaml"}
VARIANTS = [("lockstep", False), ("sequential", False), ("sequential", True)]


@pytest.mark.parametrize("name", sorted(ALL))
@pytest.mark.parametrize("layout,pruning", VARIANTS, ids=["lockstep", "sequential", "sequential-pruned"])
@pytest.mark.parametrize("scalar", ["float", "double"])
def test_layouts_and_pruning_keep_the_decisions(reference, name, layout, pruning, scalar):
    ov = {"codegen.layout": layout, "codegen.pruning": pruning}
    ctl = host.load(ALL[name], scalar=scalar, overrides=ov)
    ref = reference(ALL[name])
    X, R, UP = random_rows(ctl.spec, N, seed=11)
    eq = compare(ctl, ref, X, R, UP, soft=not ctl.spec.hard_states)
    print(f"\n{name}/{scalar}/{layout}{'/pruned' if pruning else ''}: {eq.summary()}")
    if scalar == "double":
        assert eq.same_index == N and eq.status_equal == N, eq.summary()
    else:
        assert eq.claimed_feasible_but_not == 0 and eq.class_mismatch == 0, eq.summary()
        assert eq.max_regret <= 1e-4, eq.summary()


BOXES = """name: boxes
states:
  p: {min: -0.2, max: 0.5, range: [-1.0, 1.0]}
  w: {min: -0.3, range: [-1.0, 1.0]}
  q: {max: 0.4, range: [-1.0, 1.0]}
inputs:
  u: {min: -1.0, max: 1.0}
dynamics:
  p: w
  w: -p**3 + u
  q: 0.5*(w - q)
sample_time: 0.05
horizon: 0.6
cost:
  Q: [1.0, 0.1, 0.5]
candidates: {count: 13, grid: adaptive, order: 2, slope: 0.1}
"""


@pytest.mark.parametrize("layout", ["lockstep", "sequential"])
@pytest.mark.parametrize("scalar", ["float", "double"])
def test_every_box_shape_keeps_the_decisions(tmp_path, reference, layout, scalar):
    """An asymmetric box, a lower and an upper bound alone: the lock-step layout writes
    each violation with lane minima and maxima, the sequential one with mptsc_pos2."""
    p = tmp_path / "boxes.yaml"
    p.write_text(BOXES)
    ctl = host.load(p, scalar=scalar, overrides={"codegen.layout": layout})
    text = generate(ctl.spec)["boxes_mptsc.c"]
    assert ("mptsc_lane_min_" in text and "mptsc_lane_max_" in text) == (layout == "lockstep")
    X, R, UP = random_rows(ctl.spec, N, seed=5)
    ref = reference(p)
    status = ref.decide(X, R, UP)["status"]
    assert np.sum(status == 0) > N // 10 and np.sum(status == 1) > N // 10   # both kinds of rows occur
    eq = compare(ctl, ref, X, R, UP)
    print(f"\nboxes/{scalar}/{layout}: {eq.summary()}")
    if scalar == "double":
        assert eq.same_index == N and eq.status_equal == N, eq.summary()
    else:
        assert eq.claimed_feasible_but_not == 0 and eq.class_mismatch == 0, eq.summary()
        assert eq.max_regret <= 1e-4, eq.summary()


@pytest.mark.parametrize("name", ["vanderpol", "ecp220"])
def test_pruning_changes_no_decision_in_closed_loop(reference, name):
    ref = reference(name)
    plain = host.load(EXAMPLES[name], overrides={"codegen.layout": "sequential"})
    pruned = host.load(EXAMPLES[name], overrides={"codegen.layout": "sequential", "codegen.pruning": True})
    a = simulate.run(plain, ref.spec, ref.plant_step)
    b = simulate.run(pruned, ref.spec, ref.plant_step)
    assert np.array_equal(a.u, b.u) and np.array_equal(a.status, b.status)


FIXED_EXAMPLES = sorted(p for p in (ROOT / "examples").glob("*.yaml") if (p.stem, "fixed") not in REFUSED)


@pytest.mark.parametrize("plant", FIXED_EXAMPLES, ids=[p.stem for p in FIXED_EXAMPLES])
def test_fixed_point_rounds_the_same_in_both_layouts(plant):
    """Bit for bit, the violation included: the limit flag's LSB (cart-pole, maglev) and the
    rounds (quadruple tank) too. The host runs the lock-step layout and the Cortex-M the
    sequential one, so a difference here is a difference between host and firmware."""
    X, R, UP = random_rows(load_spec(plant), 2000, seed=5)
    a = host.load(plant, scalar="fixed", overrides={"codegen.layout": "lockstep"}).decide(X, R, UP)
    b = host.load(plant, scalar="fixed", overrides={"codegen.layout": "sequential"}).decide(X, R, UP)
    print(f"\n{plant.stem}: {int(np.sum(a['status'] == 1))} of {len(X)} rows infeasible")
    for key in ("u", "index", "status", "cost", "violation"):
        ka, kb = (np.asarray(d[key]).reshape(len(X), -1) for d in (a, b))
        differ = np.flatnonzero(np.any(ka != kb, axis=1))
        assert differ.size == 0, f"{key} differs on {differ.size} rows, first {differ[:5]}"


def _layout_macro_value(compiler, flags, tmp_path):
    files = generate(load_spec(EXAMPLES["vanderpol"]))
    for n, t in files.items():
        (tmp_path / n).write_text(t)
    src = tmp_path / "probe.c"
    src.write_text('#include "vanderpol_mptsc.h"\nint layout = VANDERPOL_LOCKSTEP;\n')
    out = subprocess.run([compiler, *flags, "-E", "-I", str(tmp_path), str(src)], capture_output=True, text=True,
                         check=True).stdout
    return out.strip().splitlines()[-1]


def test_auto_layout_is_lockstep_on_the_host_and_sequential_on_arm(tmp_path):
    assert _layout_macro_value("gcc", [], tmp_path) == "int layout = 1;"
    assert _layout_macro_value("arm-none-eabi-gcc", ["-mcpu=cortex-m4", "-mthumb"], tmp_path) == "int layout = 0;"
    assert _layout_macro_value("gcc", ["-DVANDERPOL_LOCKSTEP=0"], tmp_path) == "int layout = 0;"


def test_explicit_layouts_emit_one_body():
    for layout, present, absent in [("lockstep", "ls_x_x1", "MPTSC_STEP_BARRIER();"),
                                    ("sequential", "MPTSC_STEP_BARRIER();", "ls_x_x1")]:
        c = generate(load_spec(EXAMPLES["vanderpol"], {"codegen.layout": layout}))["vanderpol_mptsc.c"]
        assert present in c and absent not in c and "#if VANDERPOL_LOCKSTEP" not in c


def test_pruning_is_refused_where_it_cannot_work(tmp_path, capsys):
    assert cli.main([str(EXAMPLES["vanderpol"]), "--check", "--set", "codegen.pruning=true",
                     "--set", "codegen.layout=lockstep"]) == 2
    assert "pruning with layout lockstep" in capsys.readouterr().err
    text = EXAMPLES["vanderpol"].read_text().replace("  Q: [1.0, 0.2]", "  stage: x1 - x1_ref")
    p = tmp_path / "neg.yaml"
    p.write_text(text)
    assert cli.main([str(p), "--check", "--set", "codegen.pruning=true"]) == 2
    err = capsys.readouterr().err
    assert "cannot prove non-negative" in err and "cost.stage" in err and f"{p}:" in err


def test_report_shows_the_dependency_chains(tmp_path):
    assert cli.main([str(EXAMPLES["ecp220"]), "--report", "-o", str(tmp_path), "-q"]) == 0
    report = (tmp_path / "ecp220_mptsc_report.md").read_text()
    assert "dependency chain of one step (lockstep)" in report
    assert "dependency chain of one step (sequential)" in report
    assert "the update as written, x + dt*f: 11" in report


def test_lockstep_states_are_scaled_where_it_shortens_the_chain(tmp_path):
    """Van der Pol's -0.01 x1^2 x2: with x1 = 10 z1 the term is -z1^2 x2 and 1.01 - z1^2 one
    fused multiply-add, so the lock-step step is 2 operations deep instead of 3; the
    sequential layout (MCUs, fewest instructions) and constrained states stay unscaled."""
    spec = load_spec(EXAMPLES["vanderpol"])
    lm = build_model(spec, "latency")
    assert lm.scale == (10, 1)
    assert chain_length(lm.update_block) == 2 < chain_length(build_model(spec, "instructions").update_block)
    assert build_model(spec, "instructions").scale == ()
    text = generate(load_spec(EXAMPLES["vanderpol"], {"codegen.layout": "lockstep"}))["vanderpol_mptsc.c"]
    assert "MPTSC_FMA_F(-x_x1, x_x1, 1.01f)" in text and "x_x1 holds x1 / 10" in text
    assert cli.main([str(EXAMPLES["vanderpol"]), "--report", "-o", str(tmp_path), "-q"]) == 0
    assert "x1 = 10 * x1'" in (tmp_path / "vanderpol_mptsc_report.md").read_text()
    boxed = EXAMPLES["vanderpol"].read_text().replace("x1: {range: [-2.5, 2.5]}", "x1: {min: -2.0, max: 2.0, range: [-2.5, 2.5]}")
    p = tmp_path / "boxed.yaml"
    p.write_text(boxed)
    assert build_model(load_spec(p), "latency").scale == ()


@pytest.mark.parametrize("scalar", ["float", "double"])
def test_an_irrational_scale_keeps_the_decisions(tmp_path, reference, scalar):
    """mu = 2: the term -0.02 x1^2 x2 asks for x1 = 5 sqrt(2) z1; the generator carries the
    scale as a 30-digit constant and the decisions stay the reference's."""
    p = tmp_path / "vdp2.yaml"
    p.write_text(EXAMPLES["vanderpol"].read_text().replace("parameters: {mu: 1.0}", "parameters: {mu: 2.0}"))
    lm = build_model(load_spec(p), "latency")
    assert float(lm.scale[0]) == pytest.approx(50 ** 0.5, rel=1e-15) and lm.scale[1] == 1
    text = generate(load_spec(p, {"codegen.layout": "lockstep", "codegen.scalar": scalar}))["vanderpol_mptsc.c"]
    assert "MPTSC_FMA_" in text and "(-x_x1, x_x1, 1.02" in text
    assert "1.0f*" not in text and "1.0*" not in text      # d z / d cancelled exactly, no float 1.0 left
    ctl = host.load(p, scalar=scalar, overrides={"codegen.layout": "lockstep"})
    X, R, UP = random_rows(ctl.spec, N, seed=3)
    eq = compare(ctl, reference(p), X, R, UP)
    print(f"\nvdp mu=2/{scalar}/lockstep: {eq.summary()}")
    if scalar == "double":
        assert eq.same_index == N and eq.status_equal == N, eq.summary()
    else:
        assert eq.claimed_feasible_but_not == 0 and eq.class_mismatch == 0, eq.summary()
        assert eq.max_regret <= 1e-4, eq.summary()
