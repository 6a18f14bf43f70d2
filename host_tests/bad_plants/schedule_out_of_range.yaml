# expect: found Ta = 45.0 outside its range
name: heater
states:
  T: {max: 80.0, range: [0.0, 120.0]}
inputs:
  u: {min: 0.0, max: 12.0}
parameters:
  Ta: {value: 20.0, runtime: true, range: [0.0, 40.0]}
  K: 6.0
  tau: 30.0
dynamics:
  T: (-(T - Ta) + K*u)/tau
sample_time: 0.5
horizon: 5.0
cost:
  stage: (T - T_ref)**2
constraints: {mode: soft, weight: 100.0}
simulation:
  x0: [20.0]
  duration: 10.0
  reference: [[0.0, [60.0]]]
  parameters: [[0.0, [20.0]], [5.0, [45.0]]]  # <-- error
