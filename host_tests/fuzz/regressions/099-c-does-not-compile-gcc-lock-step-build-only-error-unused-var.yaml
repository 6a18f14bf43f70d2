# fuzz-class: C does not compile: gcc (lock-step build only): error: unused variable ‘…’ [-Werror=unused-variable]
# fuzz-status: fixed
# what: fixed point, lock-step: a state of tiny range whose only cost term is below resolution was loaded in the scoring loop and never read (campaign seed 7, case 2118)
version: 1
name: cartpole
description: acados getting-started cart-pole, |F| <= 80 N, stabilisation from 0.2 rad
states:
  x1:
    range: [-2.0, 2.0]
  theta:
    range: [-3.2, 3.2]
  v1:
    range: [-1.0e-12, 0.0]
  dtheta:
    range: [-10.0, 10.0]
inputs:
  F: {min: -80.0, max: 80.0}
parameters: {M: 1.0, m: 0.1, g: 9.81, l: 0.8}
dynamics: {x1: v1, theta: dtheta, v1: (-m*l*sin(theta)*dtheta*dtheta + m*g*cos(theta)*sin(theta) + F)/(M + m - m*cos(theta)*cos(theta)), dtheta: (-m*l*cos(theta)*sin(theta)*dtheta*dtheta + F*cos(theta) + (M + m)*g*sin(theta))/(l*(M + m - m*cos(theta)*cos(theta)))}
sample_time: 0.01
horizon: 0.3
cost: {stage: 1e3*(x1 - x1_ref)**2 + 1e3*(theta - theta_ref)**2 + 1e-2*(v1 - v1_ref)**2 + 1e-2*(dtheta - dtheta_ref)**2 + 1e-2*F**2, terminal: 1e3*(x1 - x1_ref)**2 + 1e3*(theta - theta_ref)**2 + 1e-2*(v1 - v1_ref)**2 + 1e-2*(dtheta - dtheta_ref)**2}
candidates: {count: 15, grid: adaptive, order: 3}
constraints: {mode: hard}
codegen: {pruning: false, fast_math: true, scalar: fixed}
simulation:
  x0: [0.0, 0.2, 0.0, 0.0]
  duration: 5.0
  reference:
  - - 0.0
    - [0.0, 0.0, 0.0, 0.0]
  - - 2.5
    - [0.5, 0.0, 0.0, 0.0]
