# Investigation (issue 5), choices the paper leaves open, second set: the alpha-loop
# damping ratio zeta of Eq. (48) x the elevon rate limit (UCAV-class 40-120 deg/s),
# at 600 ft/s with the shipped NN gains.
description: "Open design choices at 600 ft/s: alpha-loop zeta x elevon rate limit"
base: {baseline: flying_wing_600_baseline, augmented: flying_wing_600_augmented}
grid:
  controller.zeta: [0.5, 0.7, 0.9]
  plant.actuator.rate_limit_deg_s: [40.0, 60.0, 80.0, 120.0]
map: {x: controller.zeta, y: plant.actuator.rate_limit_deg_s, metric: rms_tracking_error}
