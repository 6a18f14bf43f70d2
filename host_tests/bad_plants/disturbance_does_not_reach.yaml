# expect: does not move the measured states
name: bilinear
states:
  x1: {range: [-2.0, 2.0]}
inputs:
  u: {min: -1.0, max: 1.0}
dynamics:
  x1: -x1 + u*x1
sample_time: 0.1
horizon: 1.0
cost:
  Q: [1.0]
disturbance:
  enter: input  # <-- error
  range: [-0.5, 0.5]
  gain: auto
simulation:
  x0: [0.0]
  duration: 5.0
  reference: [[0.0, [1.0]]]
