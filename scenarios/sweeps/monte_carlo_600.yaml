# Monte Carlo at 600 ft/s (issue 13): the shipped 300-ft/s design, baseline and NN-augmented,
# flown over draws of the aircraft, actuator, delay, sensor and atmosphere uncertainties.
# Every case is the full 100-s doublet train. `bench sweep monte_carlo_600` writes the
# statistics and figure (monte_carlo: true) beside the table: monte_carlo.json, .csv, .png.
#
# Distributions: uniform on each range (the sweep's `random`). Uniform is the least
# informative choice for a quantity known only to lie within bounds; the bounds are
# the usual engineering tolerances, from memory of the open literature, not from one source:
# - Cm_alpha +-30 %: the static margin of a tailless wing is its least certain number
#   (a few % MAC, and Cm_alpha is proportional to it); +-30 % keeps the wing stable.
# - Cm_q +-50 %: damping derivatives are the worst-predicted (DATCOM on tailless configurations).
# - Cm_delta +-25 %: elevon effectiveness (flap effectiveness, aeroelastic loss at 600 ft/s).
# - CL_alpha +-15 %: lift slope is predicted better than the moments.
# - CD0 0.8 .. 1.5: zero-lift drag is usually under-predicted (excrescences, leakage).
# - actuator bandwidth 30 .. 75 rad/s and damping 0.5 .. 0.9: the UCAV-class range of
#   bench/config/flying_wing.py (the 30-rad/s end is where the NN departs, issue 13).
# - transport delay 0 .. 20 ms in whole 2.5-ms steps: sensor filtering + computation +
#   a frame of latency in a digital flight-control system.
# - sensor noise fixed (set below) with a random seed per draw; turbulence severity 0..3
#   (off .. MIL-F-8785C light) with a random seed per draw.
description: "Monte Carlo at 600 ft/s: aero, actuator, delay, sensor noise and turbulence"
monte_carlo: true
base: {baseline: flying_wing_600_baseline, augmented: flying_wing_600_augmented}
set:
  # 1-sigma white noise per 400-Hz sample: 0.05 deg on alpha, 0.1 deg/s on q (an air-data
  # vane and a MEMS rate gyro after their filters).
  uncertainty.sensor.noise_std: [0.000873, 0.001745]
random:
  samples: 300
  seed: 13
  ranges:
    plant.aero_scale.cm_alpha: [0.7, 1.3]
    plant.aero_scale.cm_q: [0.5, 1.5]
    plant.aero_scale.cm_delta: [0.75, 1.25]
    plant.aero_scale.cl_alpha: [0.85, 1.15]
    plant.aero_scale.cd0: [0.8, 1.5]
    plant.actuator.wn_rad_s: [30.0, 75.0]
    plant.actuator.zeta: [0.5, 0.9]
    uncertainty.transport_delay_s: [0.0, 0.02]
    uncertainty.sensor.seed: [0, 1000000]
    uncertainty.turbulence.severity: [-0.499, 3.499]     # rounded: 0, 1, 2, 3 equally likely
    uncertainty.turbulence.seed: [0, 1000000]
  integer: [uncertainty.sensor.seed, uncertainty.turbulence.severity, uncertainty.turbulence.seed]
  step: {uncertainty.transport_delay_s: 0.0025}          # whole steps of dt_s (0 .. 8 steps)
