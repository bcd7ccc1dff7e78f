# The LQR alpha controller with the NN of Eqs. (29)-(34) on its elevon command.
# NN settings: the flight example's (flying_wing_300_baseline.yaml), unchanged:
# z = [phi, alpha, q] has the same meaning here (phi = integral of alpha error),
# so Q = diag(10, 1, 0.1) weighs the same states. The NN's output is elevon (rad)
# here, q_c (rad/s) in the alpha autopilot.
extends: lqr_300_baseline.yaml
description: "Flying wing at 300 ft/s, 5000 ft: LQR alpha controller + NN on the elevon"
nn:
  enabled: true
