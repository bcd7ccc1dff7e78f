# Rohrs' counterexample (Rohrs, Valavani, Athans & Stein, IEEE TAC 30(9), 1985; Ioannou &
# Sun, Robust Adaptive Control, 1996): a design plant 2/(s+1), a true plant with unmodelled
# dynamics 229/(s^2 + 30 s + 229) in front of it, the reference model 3/(s+3) and the
# command r = 0.3 + 1.85 sin(16.1 t), near the frequency where the true plant's phase
# reaches -180 deg.  Here the reference model is the baseline's closed loop (Eq. 11):
#   u0 = 0.5 y + 1.5 (r - y)  on  y_dot = -y + 2 u  gives  A_hat = -3, B_hat = 3.
# True plant, states [x, v, w] (y = x) with v = the unmodelled filter's output, w = v_dot:
#   x_dot = -x + 2 v,   v_dot = w,   w_dot = 229 u - 30 w - 229 v
# The controller measures x = y alone (plant.measured): v and w are what its design never saw.
description: "Rohrs' counterexample: 2/(s+1) with unmodelled 229/(s^2+30s+229), baseline"
plant:
  type: polynomial
  states: [x, v, w]
  inputs: 1
  #           x  v  w  u
  exponents: [[1, 0, 0, 0],
              [0, 1, 0, 0],
              [0, 0, 1, 0],
              [0, 0, 0, 1]]
  F: [[-1.0, 2.0, 0.0, 0.0],
      [0.0, 0.0, 1.0, 0.0],
      [0.0, -229.0, -30.0, 229.0]]
  C: [[1.0, 0.0, 0.0]]
  measured: [x]
  output_labels: [y]
  state_bound: 10000.0        # a burst: w = v_dot rings at 16 rad/s x |v| in a healthy loop, so
                              # the bound sits far above any bounded response
controller:
  type: state_space
  matrices:
    A: [[-1.0]]
    B: [[2.0]]
    C1: [[1.0]]
    C2: [[1.0]]
    D_xi: [[0.5]]             # u_xi = 0.5 y
    D_phi: [[1.5]]            # u_phi = 1.5 (r - y)
# Each law as textbooks fly it against this plant: no tuning to the result.
nn:
  enabled: false
  hidden_neurons: 10
  gamma1: 100.0               # Table 1 of the paper, the simple example's gains
  gamma2: 1000.0
  lambda1: 0.01
  lambda2: 0.01
  k_z: 10.0
  k_v: 1.0
  z_bar: 100.0
  activation_potential: 1.0
mrac:
  enabled: false
  gamma: 3.0                  # gamma P B_Delta = 1 (P = 1/6, B_Delta = 2): the textbook's
                              # unit adaptation rate on the output error
  regressor: {type: states_and_command}   # Phi = [y, r, 1]: Rohrs' feedback and feedforward gains
l1:
  enabled: false
  filter: {order: 1, bandwidth_rad_s: 10.0}   # between the model's 3 rad/s and the 15-rad/s
                                              # unmodelled poles
command:
  type: sine
  offset: 0.3
  amplitude: 1.85
  frequency_rad_s: 16.1
duration_s: 200.0
dt_s: 0.001                   # the unmodelled poles at 15 rad/s: omega dt = 0.015
