# fuzz-class: exit 3: ValueError in disturbance.py (in sympy)
# fuzz-status: fixed
# what: a disturbance model whose derivative is min(..., beta/x1) at x1 = 0: SymPy's ValueError (zoo not comparable) from the sensitivity (campaign seed 7, case 2085)
version: 1
name: ecp220m
description: ECP 220 with a disturbance estimator, simulated with friction and inertia mismatch
states:
  x1:
    range: [-20.0, 20.0]
  x2:
    min: -5.0
    max: 5.0
    range: [-10.0, 10.0]
inputs:
  u: {min: -1.0, max: 1.0}
parameters: {J2: 0.0339, k1: 0.095, tau_c: 0.0939, d: 0.0193, beta: 5.37}
dynamics: {x1: x2, x2: '(-(tau_c*tanh(beta*x2) + d*x2)/J2 + 4*k1*u/J2) + pow(tan(min(min(0.5, pi, -1), -u, (beta / x1))), tau_c)'}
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
  reference:
  - - 0.0
    - [2.0, 0.0]
  - - 4.0
    - [-1.0, 0.0]
  - - 8.0
    - [1.0, 0.0]
  plant:
    parameters: {J2: 0.04068}
    extra: {x2: -0.02*sign(x2)/J2}
    quantise: {x1: 0.0003834951969714103}
    velocity:
      x2: {of: x1, delay: 1}
