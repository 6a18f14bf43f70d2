# examples/ecp220.yaml (ECP 220 industrial plant emulator, drive 2; Makarow et al., eqs. 13-14)
# with an input-disturbance estimator and nothing else changed: what the estimator adds to a
# step on Cortex-M (host_tests/test_cortexm_replay.py, budgets in harness/budgets.py).
version: 1
name: ecp220e
description: ECP 220 plant emulator, drive 2, with an input-disturbance estimator
states:
  x1: {range: [-20.0, 20.0]}
  x2: {min: -5.0, max: 5.0, range: [-10.0, 10.0]}
inputs:
  u: {min: -1.0, max: 1.0}
parameters:
  J2: 3.39e-2      # load inertia [N m s^2 / rad]
  k1: 9.5e-2       # motor constant [N m / A]
  tau_c: 9.39e-2   # static friction torque [N m]
  d: 1.93e-2       # damping [N m s / rad]
  beta: 5.37       # friction smoothing [s / rad]
dynamics:
  x1: x2
  x2: -(tau_c*tanh(beta*x2) + d*x2)/J2 + 4*k1*u/J2
sample_time: 0.01
horizon: 0.1
cost:
  Q: [1.0, 0.006]
candidates: {count: 15, grid: adaptive, order: 3, slope: 0.0}
constraints: {mode: hard}
codegen: {scalar: float}
disturbance: {enter: input, range: [-0.5, 0.5], gain: auto, pole: 0.8}
simulation:
  x0: [0.0, 0.0]
  duration: 12.0
  reference: [[0.0, [8.0, 0.0]], [4.0, [-4.0, 0.0]], [8.0, [2.0, 0.0]]]
