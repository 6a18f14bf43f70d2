# Cart-pole (pendulum on a cart), the model of the acados getting-started examples, in
# fixed point: the dynamics divide by M + m - m*cos(theta)^2 = 1 + 0.1 sin^2(theta), which
# the interval analysis proves to stay in [1, 1.1].
#
# Source: acados, examples/acados_python/getting_started/common/pendulum_model.py,
#   export_pendulum_ode_model() (M = 1 kg, m = 0.1 kg, g = 9.81 m/s^2, l = 0.8 m, f_expl)
#   and minimal_example_closed_loop.py (Fmax = 80 N); R. Verschueren, G. Frison,
#   D. Kouzoupis, J. Frey, N. van Duijkeren, A. Zanelli, B. Novoselnik, T. Albin,
#   R. Quirynen, M. Diehl, "acados - a modular open-source framework for fast embedded
#   optimal control", Mathematical Programming Computation 14:147-183, 2022.
# States as named there: x1 cart position [m], theta pole angle from upright [rad], v1 cart
#   velocity [m/s], dtheta pole angular velocity [rad/s]; input F force on the cart [N].
# acados swings the pole up from theta = pi; one force held over the horizon cannot do that,
# so this scenario stabilises the pole from 0.2 rad. The weights are not acados' (with its
# weights and one held input the pole falls, host_tests/plants/cartpole_acados.yaml): only
# the angle, its rate and the force are weighted. Observed in closed loop (double): the
# pole is upright to within 0.002 rad after 4 s while the cart coasts at about 1.7 m/s;
# any weight on the cart's position or velocity tips the pole over within 5 s, since
# bringing the cart back needs the pole first leaned the other way, which a force held
# over the horizon cannot plan (a limit of one held input, not of the generated code).
version: 1
name: cartpole
description: acados getting-started cart-pole, |F| <= 80 N, stabilisation from 0.2 rad, fixed point
states:
  # The ranges are the fixed-point scaling (no state bounds in the acados example); none is
  # a power of two, so that a square of a state in its box (twice the range) still fits.
  x1: {range: [-3.0, 3.0]}
  theta: {range: [-1.5, 1.5]}
  v1: {range: [-5.0, 5.0]}
  dtheta: {range: [-6.0, 6.0]}
inputs:
  F: {min: -80.0, max: 80.0}     # Fmax = 80 N, minimal_example_closed_loop.py
parameters:
  M: 1.0     # mass of the cart [kg]
  m: 0.1     # mass of the ball [kg]
  g: 9.81    # gravity constant [m/s^2]
  l: 0.8     # length of the rod [m]
dynamics:    # f_expl of pendulum_model.py
  x1: v1
  theta: dtheta
  v1: (-m*l*sin(theta)*dtheta*dtheta + m*g*cos(theta)*sin(theta) + F)/(M + m - m*cos(theta)*cos(theta))
  dtheta: (-m*l*cos(theta)*sin(theta)*dtheta*dtheta + F*cos(theta) + (M + m)*g*sin(theta))/(l*(M + m - m*cos(theta)*cos(theta)))
# dt = 10 ms: the pole's unstable mode is sqrt((M + m) g / (M l)) ~ 3.7 rad/s. A 0.1 s
# horizon: a constant force held much longer tips the pole over for every candidate.
sample_time: 0.01
horizon: 0.1
cost:
  stage: 100.0*(theta - theta_ref)**2 + 1.0*(dtheta - dtheta_ref)**2 + 1e-4*F**2
  terminal: 1000.0*(theta - theta_ref)**2 + 30.0*(dtheta - dtheta_ref)**2
candidates: {count: 15, grid: adaptive, order: 3}
constraints: {mode: hard}
# Fixed point is what this example is for (the tests build every scalar).
codegen: {scalar: fixed}
simulation:
  x0: [0.0, 0.2, 0.0, 0.0]
  duration: 5.0
  reference: [[0.0, [0.0, 0.0, 0.0, 0.0]]]
