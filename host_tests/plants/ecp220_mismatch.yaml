# ECP 220 (examples/ecp220.yaml) with an input-disturbance estimator, simulated against a
# plant the model does not describe: 20 % more inertia, Coulomb friction beside the
# model's tanh friction, a 16384 counts/rev encoder and the velocity by finite
# differences of the encoder, one sample late. Without the estimator MPTSC settles off
# the reference; with it, within an encoder count (host_tests/test_disturbance.py).
version: 1
name: ecp220m
description: ECP 220 with a disturbance estimator, simulated with friction and inertia mismatch
states:
  x1: {range: [-20.0, 20.0]}
  x2: {min: -5.0, max: 5.0, range: [-10.0, 10.0]}
inputs:
  u: {min: -1.0, max: 1.0}
parameters:
  J2: 3.39e-2
  k1: 9.5e-2
  tau_c: 9.39e-2
  d: 1.93e-2
  beta: 5.37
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
disturbance:
  enter: input
  range: [-0.5, 0.5]
  gain: auto
  pole: 0.8
simulation:
  x0: [0.0, 0.0]
  duration: 12.0
  reference: [[0.0, [2.0, 0.0]], [4.0, [-1.0, 0.0]], [8.0, [1.0, 0.0]]]
  plant:
    parameters: {J2: 4.068e-2}
    extra: {x2: -0.02*sign(x2)/J2}
    quantise: {x1: 0.00038349519697141029}
    velocity: {x2: {of: x1, delay: 1}}
