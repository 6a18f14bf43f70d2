# expect: found division by '(a + y)**2', which reaches [0, 0.04], 0 included, over the declared ranges (y in [-0.1, 0.15])
name: maglev
states:
  y: {min: 0.0, range: [-0.1, 0.15]}
  y_dot: {range: [-1.5, 1.5]}
inputs:
  i: {min: 0.0, max: 10.0, initial: 6.26}
parameters: {m: 0.1, g: 9.81, a: 0.05, L0: 0.01}
dynamics:
  y: y_dot
  y_dot: g - L0*a*i**2/(2*m*(a + y)*(a + y))  # <-- error
sample_time: 0.002
horizon: 0.05
cost:
  Q: [1e4, 1e-2]
candidates: {count: 15, grid: adaptive, order: 3}
constraints: {mode: hard}
codegen: {scalar: fixed}
