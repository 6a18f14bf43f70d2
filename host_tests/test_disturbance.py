"""Offset-free tracking: the disturbance model, its estimator and mismatch scenarios
(docs/design.md, Disturbance estimator)."""
from __future__ import annotations

import textwrap

import numpy as np
import pytest
import sympy as sp

from mptsc_gen import disturbance as dm, symbols
from mptsc_gen.errors import SpecError
from mptsc_gen.generate import analyse
from mptsc_gen.spec import parse_spec

HEATER = textwrap.dedent("""\
    name: heaterd
    states:
      T: {range: [0.0, 120.0]}
    inputs:
      u: {min: 0.0, max: 12.0}
    parameters: {Ta: 20.0, K: 6.0, tau: 30.0}
    dynamics:
      T: (-(T - Ta) + K*u)/tau
    sample_time: 0.5
    horizon: 5.0
    cost:
      stage: (T - T_ref)**2
    """)


def spec_of(extra: str, base: str = HEATER):
    return parse_spec(base + textwrap.dedent(extra), "<test>")


def test_auto_gain_places_the_stated_pole():
    s = spec_of("disturbance: {enter: input, range: [-3, 3], gain: auto, pole: 0.8}\n")
    d = s.disturbance
    assert d.nd == 1 and d.auto and d.pole == 0.8
    # explicit Euler: dF/dd = dt K / tau
    G = np.array([[0.5 * 6.0 / 30.0]])
    assert np.allclose(dm.error_poles(np.array(d.gain), G), [0.8])


def test_given_gain_is_kept_and_d_enters_the_model():
    s = spec_of("disturbance: {enter: {T: 0.5}, range: [-2, 2], gain: [0.3]}\n")
    assert s.disturbance.gain == ((0.3,),) and not s.disturbance.auto
    model, _, _ = analyse(s)
    f = model.f[0]
    assert sp.diff(f, symbols.disturbance(0)) == sp.Rational(1, 2)


def test_one_estimate_per_input_and_rk4_sensitivity():
    two = textwrap.dedent("""\
        name: two
        states:
          a: {range: [-5, 5]}
          b: {range: [-5, 5]}
        inputs:
          p: {min: -1, max: 1}
          q: {min: -1, max: 1}
        dynamics:
          a: -a + p
          b: -2*b + 3*q + 0.5*p
        integrator: rk4
        sample_time: 0.1
        horizon: 0.5
        cost: {Q: [1, 1]}
        disturbance: {enter: input, range: [[-1, 1], [-2, 2]], gain: auto, pole: 0.5, weights: [1, 4]}
        """)
    s = parse_spec(two, "<two>")
    d = s.disturbance
    assert d.nd == 2 and d.range == ((-1.0, 1.0), (-2.0, 2.0))
    x = [symbols.state(k) for k in range(2)]
    us = [symbols.input_(k) for k in range(2)]
    f_d = dm.disturbed([sp.sympify(e) for e in s.dynamics], d, us)
    G = dm.sensitivity("rk4", x, us, f_d, sp.Rational(1, 10), 2, [0, 0], [0, 0])
    assert np.allclose(dm.error_poles(np.array(d.gain), G), [0.5, 0.5])


def test_every_disturbance_problem_at_once():
    with pytest.raises(SpecError) as exc:
        spec_of("disturbance: {enter: {T: 0, X: 1}, range: [1, 2], gain: auto, weights: [1, 2]}\n")
    text = str(exc.value)
    for fragment in ("coefficient 0", "'X', which is not a state", "that contains 0", "found 2 weights"):
        assert fragment in text, text


# ---------------------------------------------------------------------------- closed loops

import sys  # noqa: E402
from pathlib import Path  # noqa: E402

sys.path.insert(0, str(Path(__file__).parent))
from harness import mismatch, simulate  # noqa: E402
from harness.reference import Reference  # noqa: E402
from harness.scenario import Controller  # noqa: E402
from mptsc_gen import host  # noqa: E402

PLANTS = Path(__file__).parent / "plants"
ECP = PLANTS / "ecp220_mismatch.yaml"
HEATER_M = PLANTS / "heater_mismatch.yaml"
COUNT = 2 * np.pi / 16384        # the encoder's resolution [rad]


def test_ecp_with_friction_and_inertia_settles_within_an_encoder_count():
    with_est = mismatch.closed_loop(ECP, Controller("mptsc-c"))
    without = mismatch.closed_loop(mismatch.without_disturbance(ECP), Controller("mptsc-c"), ECP)
    spec = host.resolve_spec(ECP)
    e_with = mismatch.settled_errors(with_est, spec) / COUNT
    e_without = mismatch.settled_errors(without, spec) / COUNT
    print(f"ECP settled |x1 - r| [counts], with the estimator {np.round(e_with, 2)}, without {np.round(e_without, 2)}")
    assert np.all(e_with <= 1.0), e_with
    assert np.all(e_without > 3.0), e_without


def test_heater_with_gain_error_settles_within_005_degc():
    spec = host.resolve_spec(HEATER_M)
    with_est = mismatch.settled_errors(mismatch.closed_loop(HEATER_M, Controller("mptsc-c")), spec, window=20.0)
    without = mismatch.settled_errors(mismatch.closed_loop(mismatch.without_disturbance(HEATER_M),
                                                           Controller("mptsc-c"), HEATER_M), spec, window=20.0)
    print(f"heater settled |T - r| [degC], with the estimator {np.round(with_est, 4)}, without {np.round(without, 4)}")
    assert np.all(with_est <= 0.05), with_est
    assert np.all(without > 0.2), without


@pytest.mark.parametrize("plant", [ECP, HEATER_M], ids=lambda p: p.stem)
def test_estimator_costs_nothing_on_the_nominal_model(plant):
    nominal = mismatch.nominal(plant)
    a = mismatch.closed_loop(nominal, Controller("mptsc-c"))
    b = mismatch.closed_loop(mismatch.without_disturbance(nominal), Controller("mptsc-c"), nominal)
    worst = max(simulate.nrmse(b.x[:, k], a.x[:, k]) for k in range(a.x.shape[1]))
    print(f"{plant.stem}: nominal NRMSE with vs without the estimator {worst:.2e} %")
    assert worst <= 0.01


def _rows(spec, n, seed):
    rng = np.random.default_rng(seed)
    lo = np.array([s.range[0] for s in spec.states]) * 0.5
    hi = np.array([s.range[1] for s in spec.states]) * 0.5
    X = rng.uniform(lo, hi, (n, len(lo)))
    R = rng.uniform(lo, hi, (n, len(lo)))
    inp = spec.inputs[0]
    UP = rng.uniform(inp.min, inp.max, n)
    D = np.column_stack([rng.uniform(a, b, n) for a, b in spec.disturbance.range])
    return X, R, UP, D


@pytest.mark.parametrize("plant", [ECP, HEATER_M], ids=lambda p: p.stem)
def test_decisions_with_estimates_match_the_reference(plant):
    spec = host.resolve_spec(plant)
    ref = Reference(plant)
    X, R, UP, D = _rows(spec, 10_000, 7)
    P = np.tile(ref.params, (len(X), 1))
    P[:, ref.npar - ref.nd:] = D
    want = ref.decide(X, R, UP, P)
    double = host.load(plant, scalar="double").decide_d(X, R, UP, D)
    assert np.array_equal(double["index"], want["index"])
    flt = host.load(plant, scalar="float").decide_d(X, R, UP, D)
    # where float picks another candidate, its cost in double is within 1e-4 of the best
    worst = 0.0
    for k in np.flatnonzero(flt["index"] != want["index"]):
        ref.d_hat = D[k]
        J, V, finite = ref.evaluate(X[k], R[k], flt["u"][k], UP[k])
        assert finite and (V == 0 or want["violation"][k] > 0)
        worst = max(worst, (J - want["cost"][k]) / max(abs(want["cost"][k]), 1e-9) if V == 0 else 0.0)
    print(f"{plant.stem}: float picks the reference's candidate on {np.mean(flt['index'] == want['index']):.2%} "
          f"of 10,000 rows, worst regret {worst:.1e}")
    assert worst <= 1e-4


@pytest.mark.parametrize("plant", [ECP, HEATER_M], ids=lambda p: p.stem)
def test_estimator_update_matches_the_reference(plant):
    spec = host.resolve_spec(plant)
    ref = Reference(plant)
    ctl = {s: host.load(plant, scalar=s) for s in ("double", "float")}
    X, R, UP, D = _rows(spec, 300, 11)
    Xp = X + np.random.default_rng(3).normal(0, 0.01, X.shape)
    lo, hi = spec.disturbance.range[0]
    for k in range(len(X)):
        ref.reset()
        ref.u_prev = UP[k]
        ref.d_hat = D[k]
        ref.x_pred = Xp[k]
        ref.step(X[k], R[k])
        for name, c in ctl.items():
            c.reset()
            c.u_prev = UP[k]
            c.d_hat = D[k]
            c.x_pred = Xp[k]
            c.step(X[k], R[k])
            tol = 1e-12 if name == "double" else 1e-6 * max(1.0, hi - lo)
            assert c.d_hat == pytest.approx(ref.d_hat, abs=tol), (name, k)
            if name == "double":
                assert c.x_pred[0] == pytest.approx(ref.x_pred[0], rel=1e-12, abs=1e-12)


def test_bad_input_leaves_the_estimate_and_forgets_the_prediction():
    c = host.load(ECP, scalar="float")
    c.step([0.0, 0.0], [1.0, 0.0])
    c.step([0.001, 0.05], [1.0, 0.0])
    d = c.d_hat
    u, status = c.step([float("nan"), 0.0], [1.0, 0.0])
    assert status == 2 and c.d_hat == d and not c.x_pred[1]
    c.step([0.002, 0.1], [1.0, 0.0])
    assert c.d_hat == d            # no prediction to compare with: not updated
    c.reset()
    assert c.d_hat == [0.0] and not c.x_pred[1]


def _fixed_plan(plant):
    from mptsc_gen import load_spec
    return analyse(load_spec(plant, {"codegen.scalar": "fixed"}))[2].fixed_plan


@pytest.mark.parametrize("plant", [ECP, HEATER_M], ids=lambda p: p.stem)
def test_fixed_decisions_with_estimates_against_the_double_reference(plant):
    # docs/design.md, Equivalence by regret: the fixed pick, scored in double with the
    # row's estimates, costs at most 1e-3 more than the best; where fixed says feasible
    # and double does not, the excess is within the documented rounding bound
    spec = host.resolve_spec(plant)
    ref = Reference(plant)
    fp = _fixed_plan(plant)
    X, R, UP, D = _rows(spec, 10_000, 13)
    P = np.tile(ref.params, (len(X), 1))
    P[:, ref.npar - ref.nd:] = D
    want = ref.decide(X, R, UP, P)
    fix = host.load(plant, scalar="fixed").decide_d(X, R, UP, D)
    worst, tolerated = 0.0, 0
    for k in np.flatnonzero(fix["index"] != want["index"]):
        ref.d_hat = D[k]
        J, V, finite = ref.evaluate(X[k], R[k], fix["u"][k], UP[k])
        assert finite
        if want["violation"][k] > 0:
            worst = max(worst, (V - want["violation"][k]) / max(want["violation"][k], 1e-12))
        elif V > 0:
            traj = ref.trajectory(X[k], R[k], fix["u"][k])[1:]
            for st, bound in zip(spec.states, fp.state_error):
                col = traj[:, st.index]
                excess = max([0.0] + ([float(np.max(col - st.max))] if st.max is not None else []) +
                             ([float(np.max(st.min - col))] if st.min is not None else []))
                assert excess <= bound, (k, st.name, excess, bound)
            tolerated += 1
        else:
            worst = max(worst, (J - want["cost"][k]) / max(abs(want["cost"][k]), 1e-9))
    print(f"{plant.stem}/fixed: the reference's candidate on {np.mean(fix['index'] == want['index']):.2%} of "
          f"10,000 rows with estimates, worst regret {worst:.1e}, {tolerated} within the rounding bound")
    assert worst <= 1e-3


@pytest.mark.parametrize("plant", [ECP, HEATER_M], ids=lambda p: p.stem)
def test_fixed_estimator_update_matches_the_reference(plant):
    # one update from the same d_hat and x_pred: within the update's error bound, plus
    # what the host's conversions round away (half an LSB of each x and x_pred, times
    # the gain, and of d_hat in and out)
    spec = host.resolve_spec(plant)
    ref = Reference(plant)
    fp = _fixed_plan(plant)
    est = fp.estimator
    c = host.load(plant, scalar="fixed")
    X, R, UP, D = _rows(spec, 300, 17)
    Xp = X + np.random.default_rng(5).normal(0, 0.01, X.shape)
    tol = est.d_error[0] + 2.0 ** -est.frac[0] + sum(
        abs(g) * 2.0 ** -f for g, f in zip(spec.disturbance.gain[0], fp.state_frac))
    for k in range(len(X)):
        for m in (ref, c):
            m.reset()
            m.u_prev = UP[k]
            m.d_hat = D[k]
            m.x_pred = Xp[k]
            m.step(X[k], R[k])
        assert c.d_hat[0] == pytest.approx(ref.d_hat[0], abs=tol), k
        assert c.x_pred[1]


def test_fixed_heater_with_gain_error_settles_like_double_and_never_saturates():
    spec = host.resolve_spec(HEATER_M)
    fix = host.load(HEATER_M, scalar="fixed", cflags=(*host.DEFAULT_CFLAGS, "-DMPTSC_FIXED_COUNT_SATURATION"))
    loop = mismatch.closed_loop(HEATER_M, fix)
    e_fix = mismatch.settled_errors(loop, spec, window=20.0)
    e_dbl = mismatch.settled_errors(mismatch.closed_loop(HEATER_M, Controller("mptsc-c", scalar="double")), spec,
                                    window=20.0)
    print(f"heater, fixed point: settled |T - r| [degC] {np.round(e_fix, 4)} (double {np.round(e_dbl, 4)}), "
          f"d_hat {fix.d_hat[0]:.4f}, saturations {fix.saturations()}")
    assert np.all(e_fix <= 0.05), e_fix
    assert fix.saturations() == 0
    assert loop.status_counts() == {0: len(loop.u)}


def test_ipopt_mpc_with_the_same_estimator_and_the_paper_figure(tmp_path):
    # make paper's offset section: the converged Ipopt MPC takes d_hat through its
    # run-time parameters and runs the C's update (harness/estimated.py); with it, it
    # settles like MPTSC with the estimator, without it, off like MPTSC without
    from paper import offset
    res = offset.run(tmp_path, lambda what: None)
    s = res.settled
    print("settled [counts]: " + "; ".join(f"{k} {np.round(v, 2)}" for k, v in s.items()))
    assert np.all(s["MPC (IPOPT) + estimator"] <= 1.0) and np.all(s["MPTSC + estimator"] <= 1.0), s
    assert np.all(s["MPC (IPOPT)"] > 3.0) and np.all(s["MPTSC"] > 3.0), s
    loop = res.loops["MPC (IPOPT) + estimator"]
    assert loop.status_counts() == {0: len(loop.u)}
    # its estimate is the generated C's, step for step, up to the decisions' differences
    d_ipopt, d_c = (res.loops[k].extra["d_hat"][:, 0] for k in ("MPC (IPOPT) + estimator", "MPTSC + estimator"))
    assert np.corrcoef(d_ipopt, d_c)[0, 1] > 0.9
    assert res.figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = "\n".join(offset.section(res, tmp_path))
    assert f"]({res.figure.name})" in text and "| MPC (IPOPT) + estimator |" in text


def test_fixed_ecp_with_friction_and_inertia_settles_and_never_saturates():
    spec = host.resolve_spec(ECP)
    fix = host.load(ECP, scalar="fixed", cflags=(*host.DEFAULT_CFLAGS, "-DMPTSC_FIXED_COUNT_SATURATION"))
    loop = mismatch.closed_loop(ECP, fix)
    e = mismatch.settled_errors(loop, spec) / COUNT
    print(f"ECP, fixed point: settled |x1 - r| [counts] {np.round(e, 2)}, saturations {fix.saturations()}")
    # float settles within 0.92 counts; the Q formats' rounding leaves it within two
    assert np.all(e <= 2.0), e
    assert fix.saturations() == 0
    assert loop.status_counts() == {0: len(loop.u)}
