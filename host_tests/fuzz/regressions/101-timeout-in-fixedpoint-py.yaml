# fuzz-class: timeout in fixedpoint.py
# fuzz-status: fixed
# what: fixed point, 6,001-step horizon with a denominator reaching 0: the same problem met at every step, each searched for the user's text (65 s) (campaign seed 7, case 1210)
name: maglev
states:
  y:
    min: 0.0
    range: [-0.1, 0.15]
  y_dot:
    range: [-1.5, 1.5]
inputs:
  i: {min: 0.0, max: 10.0, initial: 6.26}
parameters: {m: 0.1, g: 9.81, a: 0.05, L0: 0.01}
dynamics: {y: y_dot, y_dot: g - L0*a*i**2/(2*m*(a + y)*(a + y))}
sample_time: 0.002
horizon: 12.002
cost:
  Q: [1e4, 1e-2]
candidates: {count: 15, grid: adaptive, order: 3}
constraints: {mode: hard}
codegen: {scalar: fixed, layout: auto, pruning: false, fast_math: false, unroll: none}
