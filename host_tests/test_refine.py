"""Refinement rounds (docs/design.md, Refinement rounds): the generated C against the
double reference on 10,000 random states per case, in every scalar and both layouts, and
the closed loops that make them worth it: at the paper's rollouts per step, a smaller set
plus rounds tracks the Ipopt MPC several times more closely than the paper's grid.

- equivalence: double C picks exactly the reference's candidate (index and status); float
  and fixed by the regret criterion (1e-4, 1e-3), never feasible in C and infeasible in
  double (harness.equivalence);
- closed loops (float C, x1, eq. 10) against the converged Ipopt MPC, at the rollouts of
  the paper's configurations: Van der Pol 9 + 1 round (11 rollouts) <= 0.09 %, ECP 220
  9 + 3 rounds (15 rollouts) <= 0.013 %; the paper's grids of 11 and 15 give 0.20 % and
  0.023 %.
"""
import pytest

from harness import simulate
from harness.equivalence import compare, random_rows
from harness.scenario import Controller, cached_run
from harness.validated import replaced_note
from mptsc_gen import host

N = 10_000
# (plant, candidates, rounds): the set and the rounds the closed loops below ship
CASES = [("vanderpol", 9, 1), ("ecp220", 9, 3), ("heater", 7, 2)]
IDS = [f"{p}-{n}+{r}" for p, n, r in CASES]
REGRET = {"float": 1e-4, "fixed": 1e-3}

# at the rollouts per step of the paper's configurations (Van der Pol 11, ECP 220 15)
TARGETS = {"vanderpol": (9, 1, 11, 0.09), "ecp220": (9, 3, 15, 0.013)}


def _path(examples, name):
    from conftest import ROOT
    return examples.get(name, ROOT / "examples" / f"{name}.yaml")


def _overrides(count, rounds, **more):
    return {"candidates.count": count, "candidates.refine": rounds, **more}


@pytest.mark.parametrize("name,count,rounds", CASES, ids=IDS)
def test_double_c_with_rounds_picks_exactly_the_reference_candidate(examples, reference, name, count, rounds):
    ov = _overrides(count, rounds)
    path = _path(examples, name)
    ctl = host.load(path, scalar="double", overrides=ov)
    ref = reference(path, ov)
    assert (ctl.nrollouts, ctl.refine) == (ref.ncand_total, ref.refine) == (count + 2 * rounds, rounds)
    X, R, UP = random_rows(ctl.spec, N, seed=11)
    eq = compare(ctl, ref, X, R, UP, soft=not ctl.spec.hard_states)
    print(f"\n{name} {count}+{rounds} double: {eq.summary()}")
    assert eq.same_index == N and eq.status_equal == N, eq.summary()
    # the rounds decide rows (random states often pick the box's edge, which no round moves)
    picks = ctl.decide(X, R, UP)["index"]
    assert (picks >= count).mean() > 0.03, (picks >= count).mean()


@pytest.mark.parametrize("layout", ["sequential", "lockstep"])
def test_both_layouts_with_rounds_pick_the_reference_candidate(examples, reference, layout):
    """Each layout on its own (the auto build above is lock-step on a host): the
    sequential loop runs past the set into the rounds, the lock-step build runs the
    rounds one at a time in its lane forms."""
    ov = _overrides(9, 2, **{"codegen.layout": layout})
    path = _path(examples, "ecp220")
    ctl = host.load(path, scalar="double", overrides=ov)
    ref = reference(path, ov)
    X, R, UP = random_rows(ctl.spec, 3000, seed=12)
    eq = compare(ctl, ref, X, R, UP)
    assert eq.same_index == 3000 and eq.status_equal == 3000, eq.summary()


@pytest.mark.parametrize("scalar", ["float", "fixed"])
@pytest.mark.parametrize("name,count,rounds", CASES, ids=IDS)
def test_float_and_fixed_with_rounds_by_regret(examples, reference, name, count, rounds, scalar):
    ov = _overrides(count, rounds)
    path = _path(examples, name)
    ctl = host.load(path, scalar=scalar, overrides=ov)
    ref = reference(path, ov)
    X, R, UP = random_rows(ctl.spec, N, seed=13)
    eq = compare(ctl, ref, X, R, UP, soft=not ctl.spec.hard_states)
    print(f"\n{name} {count}+{rounds} {scalar}: {eq.summary()}")
    assert eq.claimed_feasible_but_not == 0, eq.summary()
    assert eq.class_mismatch == 0, eq.summary()
    assert eq.max_regret <= REGRET[scalar], eq.summary()


def test_pruned_sequential_loop_with_rounds_is_exact(examples, reference):
    ov = _overrides(9, 2, **{"codegen.layout": "sequential", "codegen.pruning": True})
    path = _path(examples, "vanderpol")
    ctl = host.load(path, scalar="double", overrides=ov)
    ref = reference(path, _overrides(9, 2))
    X, R, UP = random_rows(ctl.spec, 3000, seed=14)
    eq = compare(ctl, ref, X, R, UP)
    assert eq.same_index == 3000 and eq.status_equal == 3000, eq.summary()


def _nrmse(examples, name, count, rounds):
    path = _path(examples, name)
    mpc = cached_run(path, Controller("ipopt"))
    run = cached_run(path, Controller("mptsc-c", count=count, grid="adaptive", scalar="float", refine=rounds))
    return simulate.nrmse(mpc.x[:, 0], run.x[:, 0]), run, replaced_note(mpc)


@pytest.mark.parametrize("name", sorted(TARGETS))
def test_rounds_beat_the_paper_grid_at_the_same_rollouts(examples, name):
    count, rounds, paper, limit = TARGETS[name]
    refined, run, mpc_note = _nrmse(examples, name, count, rounds)
    grid, _, _ = _nrmse(examples, name, paper, 0)
    print(f"\n{name}: {count} + {rounds} rounds ({paper} rollouts) {refined:.4f} % vs the paper's grid of "
          f"{paper} {grid:.4f} % (limit {limit} %; {mpc_note})")
    assert refined <= limit
    assert refined < 0.7 * grid
    assert run.status_counts() == {0: len(run.u)}
