# Magnetic suspension of a steel ball below an electromagnet, the coil current as the input
# (a current-controlled amplifier makes the electrical dynamics negligible), in fixed point:
# the magnet's force divides by (1 + y/a)^2, which the interval analysis proves to stay in
# [0.49, 36] over the declared range of y (predictions beyond it, in the box of y's format,
# meet the denominator limited to that end and are not called feasible; docs/design.md,
# Division).
#
# Source: H. K. Khalil, Nonlinear Systems, 3rd ed., Prentice Hall, 2002, Exercise 1.18
#   (the same ball and magnet as maglev_khalil.yaml): m y'' = -k y' + m g + F(y, i),
#   F(y, i) = -L0 i^2 / (2 a (1 + y/a)^2); here with i as the input, as in the book's
#   simplified version of the exercise. Numbers as in maglev_khalil.yaml (Khalil's data:
#   m = 0.1 kg, k = 0.001 N/(m/s), g = 9.81 m/s^2, a = 0.05 m, L0 = 0.01 H).
# Names: y position below the magnet [m] (positive down), y_dot its velocity [m/s],
#   i coil current [A].
version: 1
name: maglev
description: Khalil Ex. 1.18 magnetic suspension, current input, fixed point
states:
# The ranges are what the predictions reach, not only where the ball is: a ball at the
# magnet's face may measure slightly negative, one falling at 2 m/s from 0.15 m passes
# 0.25 m within the horizon, and full current accelerates it beyond 2 m/s. A prediction
# that leaves a state's box (twice the range here) or meets the limited denominator is
# never called feasible, so ranges drawn too tight lose the best candidates.
  y: {min: 0.0, range: [-0.015, 0.25]}
  y_dot: {range: [-2.0, 2.0]}
inputs:
  i: {min: 0.0, max: 10.0, initial: 6.26}   # not in the source: a 10 A amplifier assumed
parameters:
  m: 0.1       # ball mass [kg]
  k: 0.001     # viscous friction [N/(m/s)]
  g: 9.81      # gravity [m/s^2]
  a: 0.05      # [m]
  L0: 0.01     # [H]
dynamics:
  y: y_dot
  y_dot: g - k/m*y_dot - L0*i**2/(2*m*a*(1 + y/a)**2)
# dt = 2 ms (500 Hz), horizon 0.05 s: the unstable pole is ~14 rad/s; with one current
# held over the horizon the prediction must stay short of the ball running away.
sample_time: 0.002
horizon: 0.05
cost:
  Q: [10000.0, 0.01]
candidates: {count: 15, grid: adaptive, order: 3}
constraints: {mode: hard}
# Fixed point is what this example is for (the tests build every scalar).
codegen: {scalar: fixed}
simulation:
  x0: [0.045, 0.0]
  duration: 2.0
  reference: [[0.0, [0.05, 0.0]], [1.0, [0.06, 0.0]]]
