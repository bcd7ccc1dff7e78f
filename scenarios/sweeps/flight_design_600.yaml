# Investigation (issue 5), choices the paper leaves open: the alpha-loop natural frequency
# omega_n that Eq. (48) turns into K_p, K_i, tau_q x the elevon actuator bandwidth
# (UCAV-class 30-75 rad/s), at 600 ft/s where the 300-ft/s design is off its design point.
description: "Open design choices at 600 ft/s: omega_n x actuator bandwidth"
base: {baseline: flying_wing_600_baseline, augmented: flying_wing_600_augmented}
grid:
  controller.omega_n_rad_s: [2.0, 3.0, 4.5, 6.0, 7.5]
  plant.actuator.wn_rad_s: [30.0, 50.0, 75.0]
map: {x: controller.omega_n_rad_s, y: plant.actuator.wn_rad_s, metric: rms_tracking_error}
