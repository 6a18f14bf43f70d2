# A first-order thermal plant: a heater (0..12 V, an asymmetric box) warms a block
# towards T_ref; a soft upper temperature limit, a symbolic stage cost that also
# penalises the input, and a terminal cost. Small enough to read the generated code.
version: 1
name: heater
description: First-order thermal plant, 0..12 V heater, soft limit T <= 80 degC
states:
  T: {max: 80.0, range: [0.0, 120.0]}      # block temperature [degC]
inputs:
  u: {min: 0.0, max: 12.0, initial: 0.0, safe: 0.0}   # heater voltage [V]
parameters:
  Ta: 20.0     # ambient [degC]
  K: 6.0       # static gain [degC / V]
  tau: 30.0    # time constant [s]
dynamics:
  T: (-(T - Ta) + K*u)/tau
sample_time: 0.5
horizon: 5.0
cost:
  stage: (T - T_ref)**2 + 0.5*u**2
  terminal: 10*(T - T_ref)**2
candidates: {count: 9, grid: adaptive, order: 3}
constraints: {mode: soft, weight: 100.0}
simulation:
  x0: [20.0]
  duration: 600.0
  reference: [[0.0, [60.0]], [300.0, [85.0]]]
