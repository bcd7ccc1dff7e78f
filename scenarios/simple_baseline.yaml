# The paper's simple example (Eqs. 35-40): the true plant of Eq. (38) flown by the
# nominal PI + state-feedback controller designed on Eq. (35). Paper Figs. 5-6.
description: "Simple example, true plant, nominal controller only (paper Figs. 5-6)"
plant:
  type: simple_true
  x0: [0.0, 0.0]
  state_bound: 100.0
controller:
  type: simple_pi_state_feedback
  k_p: 7.3            # Eq. (37)
  k_i: 2.2            # Eq. (37)
  k_state: [8.0, 4.0] # u_xi = -(8 x1 + 4 x2): Eq. (36) printed in the other order (READING.md)
nn:
  enabled: false
  # Table 1 of the paper.
  hidden_neurons: 10  # ours: the paper does not say
  gamma1: 100.0
  gamma2: 1000.0
  lambda1: 0.01
  lambda2: 0.01
  k_z: 10.0
  k_v: 1.0
  z_bar: 100.0
  activation_potential: 1.0
  q_diag: [1.0, 1.0, 1.0]  # Q = I, "commonly used" (the paper gives no Q for this example)
  seed: 0
  w1_init_scale: 0.1
mrac:
  enabled: false
  # MRAC with projection (controllers/adaptive/mrac.py), set beside Table 1's NN so the
  # two laws are compared on one footing, not tuned to a result:
  gamma: 1000.0               # = Table 1's output-layer rate gamma2: one adaptation rate
  q_diag: [1.0, 1.0, 1.0]     # = the NN's Q
  regressor: {type: states}   # Phi = [z; 1]
  projection:
    bound: 100.0              # = Table 1's Zbar: the same bound on the ideal parameters
    tolerance: 0.1
l1:
  enabled: false
  # L1 adaptive augmentation (controllers/adaptive/l1.py):
  filter:
    order: 1
    bandwidth_rad_s: 30.0     # a decade above the reference model's fastest mode (|lambda|
                              # 2.9 rad/s), so C(s) passes the uncertainty the loop must cancel
  adaptation: {type: piecewise_constant}   # adapts at the 1-kHz sample rate: no gain
  q_diag: [1.0, 1.0, 1.0]     # = the NN's Q (used by the gradient form only)
# The paper does not give the command of Figs. 5-12. Ours: a square wave of
# amplitude 1 and period 20 s, each transition a 2-s cosine ramp (C^1), from t = 1 s.
command:
  type: square_wave
  amplitude: 1.0
  start_s: 1.0
  period_s: 20.0
  rise_time_s: 2.0
duration_s: 100.0
# The robustifying term's gain K_z (||Z|| + Zbar) >= 1000 on ||e|| makes the
# sampled loop stiff: 1 ms keeps it well inside its stability limit.
dt_s: 0.001
paper_figures: {response: 5, phase: 6}
