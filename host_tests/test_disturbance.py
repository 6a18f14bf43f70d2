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
