# expect: which is not a parameter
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
simulation:
  x0: [20.0]
  duration: 10.0
  reference: [[0.0, [50.0]]]
  plant:
    parameters: {KK: 5.4}  # <-- error
