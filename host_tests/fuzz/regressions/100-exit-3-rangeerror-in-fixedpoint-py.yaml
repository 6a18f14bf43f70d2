# fuzz-class: exit 3: RangeError in fixedpoint.py
# fuzz-status: fixed
# what: fixed point: a soft state with a huge range, whose violation over the horizon needs more than 32 bits: RangeError from the soft weighting (campaign seed 7, case 3334)
version: 1
name: vdp_mixed
description: '%s %n %%'
states:
  x1:
    min: -0.6
    max: 0.6
    range: [-2.5, 1000000000.0]
    soft: 20.0
  x2:
    min: -0.3
    max: 0.3
    range: [-1.5, 1.5]
inputs:
  u: {min: -1.0, max: 1.0}
parameters: {mu: 1.0}
dynamics: {x1: x2, x2: -mu*(x1**2 - 1)*x2 - x1 + u}
sample_time: 0.01
horizon: 0.5
cost:
  Q: [1.0, 0.2]
candidates: {count: 15, grid: adaptive, order: 2, slope: 0.0}
constraints: {mode: hard}
codegen: {scalar: fixed, layout: lockstep, pruning: false}
simulation:
  x0: [0.0, 0.0]
  duration: 24.0
  reference:
  - - 0.0
    - [0.8, 0.0]
  - - 8.0
    - [-0.8, 0.0]
  - - 16.0
    - [0.3, 0.0]
