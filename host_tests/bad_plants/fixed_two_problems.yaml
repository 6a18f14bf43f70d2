# expect: the power 1/3 has no fixed-point implementation
# expect: found division by 'x2', which reaches [-1.5, 1.5], 0 included
name: vanderpol
states:
  x1: {range: [-2.5, 2.5]}
  x2: {min: -0.3, max: 0.3, range: [-1.5, 1.5]}
inputs:
  u: {min: -1.0, max: 1.0}
parameters: {mu: 1.0}
dynamics:
  x1: x2 + 0.01*abs(x1)**(1/3)  # <-- error
  x2: -mu*(x1**2 - 1)*x2 - x1 + u/x2  # <-- error
sample_time: 0.01
horizon: 0.5
cost:
  Q: [1.0, 0.2]
candidates: {count: 11, grid: adaptive, order: 3}
constraints: {mode: hard}
codegen: {scalar: fixed}
