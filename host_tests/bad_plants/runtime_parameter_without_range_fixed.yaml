# expect: without range; allowed for codegen.scalar fixed
name: heater
states:
  T: {max: 80.0, range: [0.0, 120.0]}
inputs:
  u: {min: 0.0, max: 12.0}
parameters:
  Ta: {value: 20.0, runtime: true}  # <-- error
  K: 6.0
  tau: 30.0
dynamics:
  T: (-(T - Ta) + K*u)/tau
sample_time: 0.5
horizon: 5.0
cost:
  stage: (T - T_ref)**2
constraints: {mode: soft, weight: 100.0}
codegen: {scalar: fixed}
