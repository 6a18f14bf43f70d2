# examples/vanderpol.yaml with a hard and a soft state side by side (docs/design.md, Soft
# states): |x2| <= 0.3 stays hard (it decides feasibility), |x1| <= 0.6 is soft with its own
# weight (its violation is a penalty 20 * V_x1 in J). The references sweep past 0.6 in x1,
# so the loop trades the soft bound against tracking while keeping x2 within its hard one.
version: 1
name: vdp_mixed
description: Van der Pol oscillator, hard |x2| <= 0.3 beside a soft |x1| <= 0.6
states:
  x1: {min: -0.6, max: 0.6, range: [-2.5, 2.5], soft: 20.0}
  x2: {min: -0.3, max: 0.3, range: [-1.5, 1.5]}
inputs:
  u: {min: -1.0, max: 1.0}
parameters: {mu: 1.0}
dynamics:
  x1: x2
  x2: -mu*(x1**2 - 1)*x2 - x1 + u
sample_time: 0.01
horizon: 0.5
cost:
  Q: [1.0, 0.2]
candidates: {count: 11, grid: adaptive, order: 3, slope: 0.0}
constraints: {mode: hard}
codegen: {scalar: float}
simulation:
  x0: [0.0, 0.0]
  duration: 24.0
  reference: [[0.0, [0.8, 0.0]], [8.0, [-0.8, 0.0]], [16.0, [0.3, 0.0]]]
