# fuzz-class: exit 2 message without 'allowed': found the number N; N is greater than or equal to the maximum of N
# fuzz-status: fixed
# what: disturbance.pole above its exclusive maximum: the message had no 'allowed:' (the schema's exclusiveMaximum was not described) (campaign seed 7, case 559)
version: 1
name: heaterm
description: "\e[31mred\e[0m"
states:
  T:
    range: [0.0, 120.0]
inputs:
  u: {min: 0.0, max: 12.0, initial: 0.0, safe: 0.0}
parameters: {Ta: 20.0, K: 6.0, tau: 30.0}
dynamics: {T: (-(T - Ta) + K*u)/tau}
sample_time: 0.5
horizon: &a1 5.0
cost: {stage: (T - T_ref)**2}
candidates: {count: 9, grid: adaptive, order: 3}
disturbance:
  enter: input
  range: [-4.0, 4.0]
  gain: auto
  pole: *a1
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
