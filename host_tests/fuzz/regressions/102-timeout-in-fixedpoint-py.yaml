# fuzz-class: timeout in fixedpoint.py
# fuzz-status: fixed
# what: fixed point, CSTR with a heat of reaction of 1e19: SymPy's cancel took minutes per subexpression while the error message looked for the user's text (campaign seed 7, case 3510)
version: 1
name: cstr_q
description: do-mpc CSTR (Klatt & Engell 1998 van de Vusse), input Q_dot, F held at 10 1/h
states:
  C_a:
    min: 0.1
    max: 2.0
    range: [0.0, 4.0]
  C_b:
    min: 0.1
    max: 2.0
    range: [0.0, 2.5]
  T_R:
    min: 50.0
    max: 140.0
    range: [40.0, 160.0]
  T_K:
    min: 50.0
    max: 140.0
    range: [40.0, 160.0]
inputs:
  Q_dot: {min: -8500.0, max: 0.0, initial: -6000.0}
parameters: {K0_ab: 1.287e12, K0_bc: 1.287e12, K0_ad: 9.043e9, R_gas: 0.0083144621, E_A_ab: 9758.3, E_A_bc: 9758.3, E_A_ad: 8560.0, H_R_ab: 1.0e+19, H_R_bc: -11.0, H_R_ad: -41.85, Rou: 0.9342, Cp: 3.01, Cp_k: 2.0, A_R: 0.215, V_R: 10.01, m_k: 5.0, T_in: 130.0, K_w: 4032.0, C_A0: (5.7 + 4.5)/2.0*1.0, alpha: 1.0, beta: 1.0, F: 10.0}
dynamics: {C_a: F*(C_A0 - C_a) - beta*K0_ab*exp((-E_A_ab)/((T_R+273.15)))*C_a - K0_ad*exp((-alpha*E_A_ad)/((T_R+273.15)))*(C_a**2), C_b: -F*C_b + beta*K0_ab*exp((-E_A_ab)/((T_R+273.15)))*C_a - K0_bc*exp((-E_A_bc)/((T_R+273.15)))*C_b, T_R: ((beta*K0_ab*exp((-E_A_ab)/((T_R+273.15)))*C_a*H_R_ab + K0_bc*exp((-E_A_bc)/((T_R+273.15)))*C_b*H_R_bc + K0_ad*exp((-alpha*E_A_ad)/((T_R+273.15)))*(C_a**2)*H_R_ad)/(-Rou*Cp)) + F*(T_in-T_R) + (((K_w*A_R)*(-(T_R - T_K)))/(Rou*Cp*V_R)), T_K: (Q_dot + K_w*A_R*(T_R - T_K))/(m_k*Cp_k)}
sample_time: 0.005
horizon: 0.1
cost: {stage: (C_b - C_b_ref)**2, terminal: (C_b - C_b_ref)**2}
candidates: {count: 25, grid: linear, refine: 1}
constraints: {mode: hard}
codegen: {scalar: fixed, layout: auto, pruning: true, fast_math: true, unroll: none}
simulation:
  x0: [0.8, 0.5, 134.14, 130.0]
  duration: 0.5
  reference:
  - - 0.0
    - [0.8, 0.6, 134.14, 130.0]
  - - 0.25
    - [0.8, 0.8, 134.14, 130.0]
