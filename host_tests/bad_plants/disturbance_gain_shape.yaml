# expect: allowed: 1 row(s) of 1 numbers
name: heaterd
states:
  T: {range: [0.0, 120.0]}
inputs:
  u: {min: 0.0, max: 12.0}
parameters: {Ta: 20.0, K: 6.0, tau: 30.0}
dynamics:
  T: (-(T - Ta) + K*u)/tau
sample_time: 0.5
horizon: 5.0
cost:
  stage: (T - T_ref)**2
disturbance:
  enter: input
  range: [-1, 1]
  gain: [0.1, 0.2]  # <-- error
