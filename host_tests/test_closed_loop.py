"""Closed loop over each example's scenario: generated float C against the double
reference (paper eq. 10), and the state constraint held throughout."""
import numpy as np
import pytest

from harness import simulate
from mptsc_gen import host

LIMIT_PERCENT = 0.01
# float predictions resolve a bound to about 1e-7 of the state's scale; the double
# plant may cross it by that much without any candidate being misjudged
FLOAT_BOUND_RESOLUTION = 1e-6


@pytest.mark.parametrize("name", ["vanderpol", "ecp220"])
def test_float_closed_loop_matches_double_reference(examples, reference, name):
    ref = reference(name)
    spec = ref.spec
    ctl = host.load(examples[name], scalar="float")
    dbl = simulate.run(ref, spec, ref.plant_step)
    gen = simulate.run(ctl, spec, ref.plant_step)
    e = simulate.nrmse(dbl.x[:, 0], gen.x[:, 0])
    print(f"\n{name}: NRMSE x1 float vs double = {e:.3g} %, statuses {gen.status_counts()}")
    assert e <= LIMIT_PERCENT
    assert simulate.max_violation(spec, dbl.x) == 0.0
    assert simulate.max_violation(spec, gen.x) <= FLOAT_BOUND_RESOLUTION
    assert gen.status_counts() == {0: len(gen.u)}
    # the scenario is not trivial: the constraint is active and the references are reached
    x2 = spec.states[1]
    assert np.max(np.abs(dbl.x[:, 1])) > 0.98 * x2.max
    for (t0, r), t1 in zip(spec.simulation.reference, [t for t, _ in spec.simulation.reference[1:]] + [spec.simulation.duration]):
        k = int(round(t1 / spec.sample_time))
        assert abs(dbl.x[k, 0] - r[0]) < 0.05 * (abs(r[0]) + 1), (t1, dbl.x[k, 0], r[0])


def test_double_closed_loop_is_the_reference(examples, reference):
    ref = reference("vanderpol")
    ctl = host.load(examples["vanderpol"], scalar="double")
    a = simulate.run(ref, ref.spec, ref.plant_step)
    b = simulate.run(ctl, ref.spec, ref.plant_step)
    assert np.array_equal(a.u, b.u) or np.max(np.abs(a.u - b.u)) < 1e-12


HEATER_RT = "host_tests/plants/heater_runtime.yaml"


class _Deaf:
    """A controller that is never told the new parameters (the plant is)."""

    def __init__(self, ctl):
        self.ctl = ctl

    def reset(self):
        self.ctl.reset()

    def step(self, x, r):
        return self.ctl.step(x, r)

    def set_params(self, p):
        return 0


@pytest.mark.parametrize("scalar,limit", [("float", LIMIT_PERCENT), ("fixed", 0.1)])
def test_runtime_parameter_changed_mid_scenario(scalar, limit):
    """The heater's ambient temperature is a run-time parameter; the scenario changes it
    twice (simulation.parameters), for the controller (set_params) and the plant alike."""
    from conftest import ROOT
    from harness.reference import Reference
    path = ROOT / HEATER_RT
    ref, plant = Reference(path), Reference(path)
    ctl = host.load(path, scalar=scalar)
    spec = ctl.spec
    assert len(spec.simulation.parameters) == 3 and ctl.params == (20.0,)
    dbl = simulate.run(ref, ref.spec, plant.plant_step, plant_params=plant.set_params)
    gen = simulate.run(ctl, spec, plant.plant_step, plant_params=plant.set_params)
    e = simulate.nrmse(dbl.x[:, 0], gen.x[:, 0])
    # the controller that keeps the default: the parameter matters to the decisions
    deaf = simulate.run(_Deaf(ctl), spec, plant.plant_step, plant_params=plant.set_params)
    e_deaf = simulate.nrmse(dbl.x[:, 0], deaf.x[:, 0])
    print(f"\nheater_rt/{scalar}: NRMSE T vs double = {e:.3g} %, not told the parameters {e_deaf:.3g} %, "
          f"statuses {gen.status_counts()}")
    assert sorted(set(gen.params[:, 0])) == [5.0, 20.0, 35.0]
    assert np.array_equal(gen.params, dbl.params)
    assert e <= limit
    assert e_deaf > 1.0
    assert gen.status_counts() == {0: len(gen.u)}


@pytest.mark.parametrize("scalar,limit", [("double", 1e-6), ("float", 0.05), ("fixed", 0.05)])
def test_mixed_hard_and_soft_states_closed_loop(scalar, limit):
    """Van der Pol with |x2| <= 0.3 hard and |x1| <= 0.6 soft (weight 20): the hard bound
    holds throughout, the soft one is where the loop settles while the reference asks for
    0.8, and C follows the reference. Float is held to 0.05 %, not 0.01 %: the loop rides
    the soft bound, where J has a kink and neighbouring candidates nearly tie (measured
    0.020 %; double C 1e-10 %)."""
    from conftest import ROOT
    from harness.reference import Reference
    path = ROOT / "host_tests" / "plants" / "vanderpol_mixed.yaml"
    ref = Reference(path)
    ctl = host.load(path, scalar=scalar)
    dbl = simulate.run(ref, ref.spec, ref.plant_step)
    gen = simulate.run(ctl, ref.spec, ref.plant_step)
    e = simulate.nrmse(dbl.x[:, 0], gen.x[:, 0])
    print(f"\nvdp_mixed/{scalar}: NRMSE x1 vs double = {e:.3g} %, max |x1| {np.max(np.abs(gen.x[:, 0])):.4f}, "
          f"max |x2| {np.max(np.abs(gen.x[:, 1])):.6f}")
    assert e <= limit
    assert np.max(np.abs(gen.x[1:, 1])) <= 0.3 + FLOAT_BOUND_RESOLUTION
    assert 0.59 < np.max(np.abs(dbl.x[:, 0])) < 0.61          # the soft bound is active, not exceeded far
    assert gen.status_counts() == {0: len(gen.u)}
