# Bring your own plant and controller, with no code: a two-input, two-output plant
# written as polynomials (plant.type: polynomial) flown by a linear controller written
# as the paper's matrices inline (controller.type: state_space), one command per output.
#
# Design model (Eq. 2): x1_dot = -x1 + 0.5 x2 + u1,  x2_dot = -2 x2 + u2,  y = x.
# True plant: the control effectiveness is off by -30 % and +30 % and two nonlinear
# terms appear, x1_dot += -0.3 u1 + 0.8 x1 x2,  x2_dot += 1.5 x2 + 0.3 u2 - x1^3:
#     x1_dot = -x1 + 0.5 x2 + 0.7 u1 + 0.8 x1 x2
#     x2_dot = -0.5 x2 + 1.3 u2 - x1^3
# so Delta(x, u) = [-0.3 u1 + 0.8 x1 x2, 1.5 x2 + 0.3 u2 - x1^3] is logged as delta_1, delta_2,
# and the Eq. (25) measure is ||(B'B)^-1 B'(f_u - B)|| = 0.3 < 1: the paper's condition holds.
description: "Two-axis polynomial plant, PI + state feedback written as matrices, no NN"
plant:
  type: polynomial
  states: [x1, x2]
  inputs: 2
  #          x1 x2 u1 u2
  exponents: [[1, 0, 0, 0],    # x1
              [0, 1, 0, 0],    # x2
              [0, 0, 1, 0],    # u1
              [0, 0, 0, 1],    # u2
              [1, 1, 0, 0],    # x1 x2
              [3, 0, 0, 0]]    # x1^3
  F: [[-1.0, 0.5, 0.7, 0.0, 0.8, 0.0],
      [0.0, -0.5, 0.0, 1.3, 0.0, -1.0]]
  C: [[1.0, 0.0], [0.0, 1.0]]
  channels:
    delta_1: [0.0, 0.0, -0.3, 0.0, 0.8, 0.0]
    delta_2: [0.0, 1.5, 0.0, 0.3, 0.0, -1.0]
  output_labels: [y1, y2]
  state_bound: 100.0
controller:
  type: state_space
  matrices:
    # design plant, Eqs. (2), (4)-(5)
    A: [[-1.0, 0.5], [0.0, -2.0]]
    B: [[1.0, 0.0], [0.0, 1.0]]
    C1: [[1.0, 0.0], [0.0, 1.0]]
    C2: [[1.0, 0.0], [0.0, 1.0]]
    # inner loop, Eqs. (6)-(7): a static gain u_xi = -0.5 x (no A_xi, B_xi, C_xi)
    D_xi: [[-0.5, 0.0], [0.0, -0.5]]
    # outer loop, Eqs. (8)-(9): a PI on each error, u_phi = C_phi phi + D_phi (y_c - y)
    A_phi: [[0.0, 0.0], [0.0, 0.0]]
    B_phi: [[1.0, 0.0], [0.0, 1.0]]
    C_phi: [[4.0, 0.0], [0.0, 6.0]]
    D_phi: [[3.0, 0.0], [0.0, 3.0]]
nn:
  enabled: false
  # Table 1 of the paper (the simple example's gains).
  hidden_neurons: 10
  gamma1: 100.0
  gamma2: 1000.0
  lambda1: 0.01
  lambda2: 0.01
  k_z: 10.0
  k_v: 1.0
  z_bar: 100.0
  activation_potential: 1.0
  seed: 0
  w1_init_scale: 0.1
command:                  # one per output, in the order of C's rows
  - {type: doublet_train, amplitude: 1.0, start_s: 1.0, hold_s: 4.0, period_s: 12.0, count: 3, rise_time_s: 1.0}
  - {type: square_wave, amplitude: 0.5, start_s: 3.0, period_s: 10.0, rise_time_s: 1.0}
duration_s: 40.0
dt_s: 0.001
