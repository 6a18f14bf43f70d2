"""Generated C against the double reference on random states (docs/design.md, Equivalence
by regret): double C picks exactly the reference's candidate; float C's pick, scored in
double, has regret <= 1e-4 relative and is feasible in double whenever float says feasible."""
import numpy as np
import pytest

from harness.equivalence import compare, random_rows
from mptsc_gen import host

N = 10_000
# vdp_mixed: a hard state beside a soft one with its own weight; all_soft: both soft with
# different weights (two penalty groups, the total V reported); cstr_mpc (double only): the
# do-mpc CSTR with two inputs, a move cost and soft T_R beside three hard states
CASES = [("vanderpol", "adaptive"), ("vanderpol", "linear"), ("ecp220", "adaptive"), ("ecp220", "linear"),
         ("heater", "adaptive"), ("vdp_mixed", "adaptive"), ("vdp_mixed", "linear"), ("all_soft", "adaptive")]
DOUBLE_ONLY = [("cstr_mpc", "adaptive")]
PLANTS = {"vdp_mixed": "host_tests/plants/vanderpol_mixed.yaml", "all_soft": "host_tests/plants/vanderpol_mixed.yaml",
          "cstr_mpc": "host_tests/plants/cstr_dompc_mpc.yaml"}
OVERRIDES = {"all_soft": {"states.x2.soft": 50.0}}


def plant(examples, name):
    from conftest import ROOT
    return ROOT / PLANTS[name] if name in PLANTS else examples.get(name, ROOT / "examples" / f"{name}.yaml")


@pytest.mark.parametrize("name,grid", CASES + DOUBLE_ONLY, ids=[f"{a}-{b}" for a, b in CASES + DOUBLE_ONLY])
def test_double_c_picks_exactly_the_reference_candidate(examples, reference, name, grid):
    ov = {"candidates.grid": grid, **OVERRIDES.get(name, {})}
    path = plant(examples, name)
    ctl = host.load(path, scalar="double", overrides=ov)
    ref = reference(path, ov)
    X, R, UP = random_rows(ctl.spec, N, seed=1)
    eq = compare(ctl, ref, X, R, UP, soft=not ctl.spec.hard_states)
    print(f"\n{name}/{grid}/double: {eq.summary()}")
    assert eq.same_index == N, eq.summary()
    assert eq.status_equal == N
    if ctl.spec.hard_states and any(ctl.spec.soft_weight(st) for st in ctl.spec.states):
        # mixed: the reported cost has the soft penalty, the reported violation is V_hard
        c, r = ctl.decide(X, R, UP), ref.decide(X, R, UP)
        ok = r["status"] < 2
        assert np.allclose(c["cost"][ok], r["cost"][ok], rtol=1e-9, atol=1e-12)
        assert np.allclose(c["violation"][ok], r["violation"][ok], rtol=1e-9, atol=1e-12)
        assert 0.05 * N < int(np.sum(r["status"] == 1)) < 0.95 * N


@pytest.mark.parametrize("name,grid", CASES, ids=[f"{a}-{b}" for a, b in CASES])
def test_float_c_regret_and_feasibility(examples, reference, name, grid):
    ov = {"candidates.grid": grid, **OVERRIDES.get(name, {})}
    path = plant(examples, name)
    ctl = host.load(path, scalar="float", overrides=ov)
    ref = reference(path, ov)
    X, R, UP = random_rows(ctl.spec, N, seed=2)
    eq = compare(ctl, ref, X, R, UP, soft=not ctl.spec.hard_states)
    print(f"\n{name}/{grid}/float: {eq.summary()}")
    assert eq.claimed_feasible_but_not == 0, eq.summary()
    assert eq.class_mismatch == 0, eq.summary()
    assert eq.max_regret <= 1e-4, eq.summary()
    # the rows exercise both feasible and infeasible decisions
    infeasible = int(sum(ref.decide(X, R, UP)["status"] == 1))
    if ctl.spec.hard_states:
        assert 0.05 * N < infeasible < 0.95 * N, infeasible


@pytest.mark.parametrize("scalar,limit", [("double", 1e-12), ("float", 1e-4), ("fixed", 1e-3)])
def test_decisions_under_run_time_parameters(reference, scalar, limit):
    """The heater with its ambient temperature at run time: random rows, each with its
    own parameter inside the range (the reference's batch takes them alike); double C
    picks exactly the reference's candidate."""
    from conftest import ROOT
    path = ROOT / "host_tests" / "plants" / "heater_runtime.yaml"
    ctl = host.load(path, scalar=scalar)
    ref = reference(path)
    X, R, UP = random_rows(ctl.spec, N, seed=5)
    P = np.random.default_rng(5).uniform(0.0, 40.0, (N, 1))
    c, r = ctl.decide(X, R, UP, P), ref.decide(X, R, UP, P)
    assert np.all(r["status"] == 0) and np.all(c["status"] == 0)
    if scalar == "double":
        assert np.array_equal(c["index"], r["index"])
    same = int(np.sum(c["index"] == r["index"]))
    # the pick scored in double under the row's parameter, against the reference's optimum
    from harness.reference import Reference
    scorer = Reference(path)         # its own handle: scoring sets its parameters
    regret = []
    for k in range(0, N, 10):
        assert scorer.set_params(P[k]) == 0
        jc = scorer.evaluate(X[k], R[k], c["u"][k], UP[k])[0]
        regret.append((jc - r["cost"][k]) / max(abs(r["cost"][k]), 1e-9))
    print(f"\nheater_rt/{scalar} under P: same candidate {same} of {N}, max regret {max(regret):.3g}")
    assert max(regret) <= limit
    # the parameter changes decisions: the same rows at the default pick otherwise
    assert np.sum(ctl.decide(X, R, UP, np.full((N, 1), 20.0))["index"] != c["index"]) > 0.05 * N
