"""Non-finite inputs, infeasible states and diverging predictions (docs/design.md, Bad input
and Non-finite predictions)."""
import math

import numpy as np
import pytest

from mptsc_gen import host

NAN, INF = float("nan"), float("inf")


@pytest.mark.parametrize("scalar", ["float", "double"])
@pytest.mark.parametrize("name", ["vanderpol", "ecp220"])
def test_non_finite_state_or_reference_gives_safe_input(examples, reference, name, scalar):
    ctl = host.load(examples[name], scalar=scalar)
    ref = reference(name)
    safe = ctl.spec.input.safe
    u, st = ctl.step([0.1, 0.05], [0.5, 0.0])
    assert st == 0
    before = ctl.u_prev
    for x, r in [([NAN, 0.0], [0.0, 0.0]), ([0.0, INF], [0.0, 0.0]), ([0.0, 0.0], [-INF, 0.0]),
                 ([0.0, 0.0], [0.0, NAN]), ([NAN, NAN], [NAN, NAN])]:
        u, st = ctl.step(x, r)
        assert (u, st) == (safe, 2)
        assert ctl.u_prev == before and ctl.index == -1
        ref.u_prev = before
        assert ref.step(x, r) == (safe, 2)


@pytest.mark.parametrize("scalar", ["float", "double"])
def test_no_feasible_candidate_gives_least_violation(examples, reference, scalar):
    ctl = host.load(examples["vanderpol"], scalar=scalar)
    ref = reference("vanderpol")
    x, r = [0.0, 0.9], [0.0, 0.0]          # far above |x2| <= 0.3: nothing can fix it in time
    u, st = ctl.step(x, r)
    assert st == 1
    cands = ref.candidates(0.0)
    v = [ref.evaluate(x, r, c)[1] for c in cands]
    assert min(v) > 0
    assert ctl.index == int(np.argmin(v))
    assert u == pytest.approx(-1.0)        # the strongest braking input violates least
    ref.reset()
    assert ref.step(x, r) == (pytest.approx(u), 1)
    assert ctl.violation == pytest.approx(min(v), rel=1e-5)


def _plant(tmp_path, name, dynamics, cost, states=None):
    states = states or "  x1: {}\n  x2: {}\n"
    text = f"""name: {name}
states:
{states}inputs:
  u: {{min: -1.0, max: 1.0, safe: 0.25}}
dynamics:
{dynamics}sample_time: 0.1
horizon: 0.5
cost:
{cost}candidates: {{count: 5, grid: linear}}
"""
    p = tmp_path / f"{name}.yaml"
    p.write_text(text)
    return p


@pytest.mark.parametrize("scalar", ["float", "double"])
def test_nan_cannot_hide_behind_a_zero_weight(tmp_path, scalar, reference):
    # x2 = sqrt(u) is NaN for u < 0 but has weight 0; the cost alone would prefer u = -1
    p = _plant(tmp_path, "zeroweight", "  x1: u\n  x2: sqrt(u)\n", "  Q: [1.0, 0.0]\n")
    ctl = host.load(p, scalar=scalar)
    u, st = ctl.step([0.0, 0.0], [-1.0, 0.0])
    assert (u, st) == (0.0, 0)
    assert ctl.index == 2
    ref = reference(p)
    assert ref.step([0.0, 0.0], [-1.0, 0.0]) == (0.0, 0)


@pytest.mark.parametrize("scalar", ["float", "double"])
def test_nan_cannot_hide_behind_max(tmp_path, scalar):
    # C's fmax(NaN, y) would return y; the stage must stay NaN for u < 0
    p = _plant(tmp_path, "maxhide", "  x1: u\n  x2: 0\n", "  stage: max((x1 - x1_ref)**2, sqrt(u) - 100)\n")
    ctl = host.load(p, scalar=scalar)
    u, st = ctl.step([0.0, 0.0], [-1.0, 0.0])
    assert (u, st) == (0.0, 0)


@pytest.mark.parametrize("scalar", ["float", "double"])
def test_every_prediction_diverging_gives_the_safe_input_and_its_own_status(tmp_path, scalar, reference):
    p = _plant(tmp_path, "diverge", "  x1: x1**3\n  x2: u\n", "  Q: [1.0, 1.0]\n")
    ctl = host.load(p, scalar=scalar)
    u, st = ctl.step([0.1, 0.0], [0.0, 0.0])
    assert st == 0
    before = ctl.u_prev
    u, st = ctl.step([1e12, 0.0], [0.0, 0.0])   # x1 overflows in every candidate
    assert (u, st) == (0.25, 3)          # MPTSC_DIVERGED
    assert ctl.u_prev == before and ctl.index == -1
    ref = reference(p)
    assert ref.step([1e12, 0.0], [0.0, 0.0]) == (0.25, 3)


@pytest.mark.parametrize("scalar", ["float", "double"])
def test_ties_go_to_the_lower_index(tmp_path, scalar):
    # the cost does not depend on the input at all: every candidate ties
    p = _plant(tmp_path, "ties", "  x1: -x1\n  x2: -x2\n", "  Q: [1.0, 1.0]\n")
    ctl = host.load(p, scalar=scalar)
    u, st = ctl.step([0.3, -0.2], [0.0, 0.0])
    assert ctl.index == 0 and u == -1.0 and st == 0


@pytest.mark.parametrize("scalar", ["float", "double"])
def test_soft_mode_trades_violation_against_cost(tmp_path, scalar, reference):
    hard_plant = _plant(tmp_path, "softc", "  x1: u\n  x2: 0\n", "  Q: [1.0, 0.0]\n",
                        states="  x1: {max: 0.1}\n  x2: {}\n")
    base = hard_plant.read_text()
    hard = host.load(hard_plant, scalar=scalar)
    u_hard, st = hard.step([0.0, 0.0], [1.0, 0.0])
    assert st == 0 and u_hard == 0.0           # the largest input that keeps x1 <= 0.1
    for w, expect in [(0.01, 1.0), (1000.0, 0.0)]:
        p = tmp_path / f"soft{int(w * 100)}.yaml"
        p.write_text(base.replace("name: softc", f"name: soft{int(w * 100)}") +
                     f"constraints: {{mode: soft, weight: {w}}}\n")
        ctl = host.load(p, scalar=scalar)
        u, st = ctl.step([0.0, 0.0], [1.0, 0.0])
        assert st == 0 and u == expect
        assert reference(p).step([0.0, 0.0], [1.0, 0.0]) == (expect, 0)


@pytest.mark.parametrize("scalar", ["float", "double", "fixed"])
def test_set_params_refuses_non_finite_or_out_of_range_and_keeps_the_old_values(scalar):
    """docs/design.md, Run-time parameters: refused as a whole (MPTSC_BAD_INPUT), the old
    values stay and so do the decisions; the range is inclusive."""
    import ctypes

    from conftest import ROOT
    ctl = host.load(ROOT / "host_tests" / "plants" / "heater_runtime.yaml", scalar=scalar)
    x, r = [50.0], [60.0]
    assert ctl.params == (20.0,)
    assert ctl.set_params([35.0]) == 0 and ctl.params == (35.0,)
    ctl.u_prev = 3.0
    before = ctl.step(x, r)
    for bad in (NAN, INF, -INF, -0.5, 40.5):
        assert ctl.set_params([bad]) == 2, bad
        assert ctl.params == (35.0,)
        ctl.u_prev = 3.0
        assert ctl.step(x, r) == before
    for edge in (0.0, 40.0):
        assert ctl.set_params([edge]) == 0 and ctl.params == (edge,)
    if scalar == "fixed":
        # firmware passes raw words: the C function checks the range itself
        lib = ctypes.CDLL(str(ctl.library))
        fn = lib.heater_rt_set_params
        fn.restype, fn.argtypes = ctypes.c_int, [ctypes.c_void_p, ctypes.POINTER(ctypes.c_int32)]
        frac = int(next(ln.split()[2] for ln in ctl.files["heater_rt_mptsc.h"].splitlines()
                        if ln.startswith("#define HEATER_RT_PARAM_TA_FRAC")))
        for raw, want in ((40 << frac, 0), ((40 << frac) + 1, 2), (-1, 2), (0, 0)):
            assert fn(ctl._ctl, (ctypes.c_int32 * 1)(raw)) == want, raw
        assert ctl.params == (0.0,)
