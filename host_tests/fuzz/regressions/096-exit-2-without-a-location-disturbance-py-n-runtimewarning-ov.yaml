# fuzz-class: exit 2 without a location: disturbance.py:N: RuntimeWarning: overflow encountered in matmul
# fuzz-status: fixed
# what: a disturbance whose sensitivity overflows: numpy's RuntimeWarning (overflow in matmul) printed without a location (campaign seed 7, case 3948)
version: 1
name: heaterm
description: First-order heater with an input-disturbance estimator, simulated with a 10 % gain error
states:
  T:
    range: [0.0, 120.0]
inputs:
  u: {min: 0.0, max: 12.0, initial: 0.0, safe: 0.0}
parameters: {Ta: 20.0, K: 6.0, tau: 30.0}
dynamics: {T: (-(T - Ta) + K*u)/tau}
sample_time: 1.0e+300
horizon: 5.0
cost: {stage: (T - T_ref)**2}
candidates: {count: 9, grid: adaptive, order: 3}
disturbance:
  enter: input
  range: [-4.0, 4.0]
  gain: auto
  pole: 0.8
simulation:
  x0: [20.0]
  duration: 600.0
  reference:
  - - 0.0
    - [50.0]
  - - 300.0
    - [40.0]
  plant:
    parameters: {K: 5.4}
