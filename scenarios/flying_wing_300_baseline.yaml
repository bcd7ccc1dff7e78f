# The paper's flight example (Figs. 13-19) on our JSBSim flying wing: the alpha
# autopilot designed at 300 ft/s, 5000 ft, flown at its design point, no NN.
description: "Flying wing at 300 ft/s, 5000 ft: baseline alpha autopilot (paper Fig. 14)"
plant:
  type: flying_wing
  speed_fps: 300.0
  altitude_ft: 5000.0
  actuator:               # UCAV-class elevon (reasons: bench/config/flying_wing.py)
    wn_rad_s: 50.0
    zeta: 0.7
    rate_limit_deg_s: 80.0
    position_limit_deg: 30.0
  departure:
    alpha_min_deg: -10.0
    alpha_max_deg: 25.0
    q_max_deg_s: 60.0
    altitude_loss_max_ft: 2000.0
controller:
  type: alpha_autopilot
  design_speed_fps: 300.0     # the only flight condition whose derivatives are "known"
  design_altitude_ft: 5000.0
  omega_n_rad_s: 3.0          # ours: a moderate alpha loop for a UCAV-class wing
  zeta: 0.7
nn:
  enabled: false
  # Table 2 of the paper, except where marked "ours". Table 2 literally
  # (flying_wing_*_table2.yaml) diverges within seconds at both speeds: with
  # a = 0.001 every sigmoid sits at 0.5, so W2 acts as an integrator of zeta with
  # gain ~ gamma2 (1 + N_h/4) = 350, and the sign term of Eq. (31) chatters the
  # elevon onto its rate limit. See data/flight_investigation.md.
  gamma1: 10.0   # ours (paper 100): the largest decade that stays stable at both speeds
  gamma2: 10.0   # ours (paper 100)
  lambda1: 0.001
  lambda2: 0.001
  k_z: 0.0       # ours (paper 1): the switching term rate-limits the elevon
  k_v: 2.0
  z_bar: 10.0
  activation_potential: 0.001
  # z = [phi (integral of alpha error), alpha, q]: the alpha-error integral weighted most.
  q_diag: [10.0, 1.0, 0.1]
  hidden_neurons: 10          # ours
  seed: 0
  w1_init_scale: 0.1
mrac:
  enabled: false
  # MRAC with projection (controllers/adaptive/mrac.py), set beside the NN above so the
  # two laws are compared on one footing, not tuned to a result:
  gamma: 10.0                 # = the NN's output-layer rate gamma2: one adaptation rate
  q_diag: [10.0, 1.0, 0.1]    # = the NN's Q: the same P, the same zeta = e' P B_Delta
  regressor: {type: states}   # Phi = [z; 1]: a derivative error (M_alpha, M_q, M_delta off
                              # design) is linear in z, so the ideal Theta exists
  projection:
    bound: 10.0               # = the NN's z_bar: the same bound on the ideal parameters
    tolerance: 0.1            # the operator acts in the outer 5 % of the ball
l1:
  enabled: false
  # L1 adaptive augmentation (controllers/adaptive/l1.py). The filter, not an adaptation
  # gain, sets what the law cancels:
  filter:
    order: 1
    bandwidth_rad_s: 3.0      # with an input gain w off design, C(s) acts as w k/(s + w k)
                              # (H&C 2.2): the 600-ft/s elevon is 4x as effective as designed
                              # (m_delta_ratio), so 4 k is held at 12 rad/s, the geometric mean
                              # of the alpha loop's omega_n (3) and the elevon's bandwidth (50):
                              # above the loop it must rescue, below the actuator it must not
                              # excite (12 rad/s itself departs at 600 ft/s)
  adaptation: {type: piecewise_constant}   # adapts at the 400-Hz sample rate: no gain
  q_diag: [10.0, 1.0, 0.1]    # = the NN's Q (used by the gradient form only)
# Alpha doublets about trim (rad): +-2 deg, 5 s each way, every 16 s, six of them,
# each transition a 1-s cosine ramp so that y_c and its derivative exist.
command:
  type: doublet_train
  amplitude: 0.0349066        # 2 deg
  start_s: 2.0
  hold_s: 5.0
  period_s: 16.0
  count: 6
  rise_time_s: 1.0
duration_s: 100.0
dt_s: 0.0025                  # 400 Hz: resolves the 50 rad/s actuator (wn dt = 0.125)
paper_figures: {response: 14}   # Fig. 14: baseline and augmented tracking at 300 ft/s
