# Wing rock: the roll dynamics of a slender delta wing at high angle of attack, the MRAC
# literature's example (Elzebda, Nayfeh & Mook, J. Aircraft 26(8), 1989; as used by
# Lavretsky & Wise 2013 and MathWorks' "MRAC of aircraft undergoing wing rock"):
#   phi_dot = p,   p_dot = L_delta delta + W' [phi, p, |phi| p, |p| p, phi^3]
# Coefficients: W = [0.2314, 0.6918, -0.6245, 0.0095, 0.0214], L_delta = 3, the set found in
# several open MRAC codes (shared/leads/adaptive-laws.md; not checked against the 1989
# paper).  With exactly this W the open loop is a saddle, eigenvalues +0.94 and -0.25 1/s:
# it diverges statically instead of showing wing rock's limit cycle.  What the case tests is
# whether a law learns, or cancels, a known nonlinear structure.
# The baseline is designed on the nominal plant (W = 0): u0 = (4/3)(r - phi) - (2.8/3) p
# gives A_hat = [[0, 1], [-4, -2.8]] (omega_n 2 rad/s, zeta 0.7).
description: "Wing rock (Elzebda et al. coefficients), baseline designed for W = 0"
plant:
  type: polynomial
  states: [phi_rad, p_rad_s]
  inputs: 1
  #           phi p  delta
  exponents: [[1, 0, 0],     # phi
              [0, 1, 0],     # p
              [0, 1, 0],     # |phi| p
              [0, 1, 0],     # |p| p
              [3, 0, 0],     # phi^3
              [0, 0, 1]]     # delta
  absolute:  [[0, 0, 0],
              [0, 0, 0],
              [1, 0, 0],
              [0, 1, 0],
              [0, 0, 0],
              [0, 0, 0]]
  F: [[0.0, 1.0, 0.0, 0.0, 0.0, 0.0],
      [0.2314, 0.6918, -0.6245, 0.0095, 0.0214, 3.0]]
  C: [[1.0, 0.0]]
  channels:
    delta_wing_rock: [0.2314, 0.6918, -0.6245, 0.0095, 0.0214, 0.0]   # W' Phi, rad/s^2
  output_labels: ["phi [rad]"]
  state_bound: 10.0           # |phi| > 10 rad: rolled over
controller:
  type: state_space
  matrices:
    A: [[0.0, 1.0], [0.0, 0.0]]
    B: [[0.0], [3.0]]
    C1: [[1.0, 0.0]]
    C2: [[1.0, 0.0], [0.0, 1.0]]
    D_xi: [[0.0, -0.9333333333333333]]   # -(2.8/3) p
    D_phi: [[1.3333333333333333]]        # (4/3)(r - phi)
mrac:
  enabled: false
  # The true regressor: MRAC learns u_ad = Theta' Phi -> W' Phi / L_delta.
  regressor:
    type: monomials
    exponents: [[1, 0], [0, 1], [0, 1], [0, 1], [3, 0]]
    absolute:  [[0, 0], [0, 0], [1, 0], [0, 1], [0, 0]]
  gamma: 10.0                 # converges within the run: 3 Theta matches W to 0.01 (gamma 30
                              # is no faster here and rings: 0.07)
nn:
  enabled: false
  hidden_neurons: 10          # Table 1 of the paper, the simple example's gains
  gamma1: 100.0
  gamma2: 1000.0
  lambda1: 0.01
  lambda2: 0.01
  k_z: 10.0
  k_v: 1.0
  z_bar: 100.0
  activation_potential: 1.0
l1:
  enabled: false
  filter: {order: 1, bandwidth_rad_s: 20.0}   # a decade above the 2-rad/s reference model
# Persistent excitation: a roll-angle sine with an offset (so that odd and even terms
# differ) and an amplitude where phi^3 matters.  (A 0.3-rad square wave leaves p, |phi| p and
# |p| p confounded: p is non-zero only in its ramps, while |phi| sits at 0.3.)
command:
  type: sine
  offset: 0.2                 # rad
  amplitude: 1.0              # rad (57 deg)
  frequency_rad_s: 1.7        # inside the 2-rad/s reference model's band
duration_s: 600.0
dt_s: 0.001                   # the sampled loop's ideal Theta moves from W / L_delta by O(dt):
                              # at 1 ms the recovered W is within 0.01 (at 5 ms within 0.035)
