# expect: which is not a state (did you mean 'T'?)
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
  enter: {Tt: 1.0}  # <-- error
  range: [-5, 5]
  gain: auto
