# STUB for the flight-example engineer: the design space of the flight controller.
# The flying-wing controller's keys are still being defined, so this sweep varies only
# NN keys that every scenario has (bench/scenario.py NNConfig): the number of hidden
# neurons and the activation potential `a` that Table 2 leaves as 0.001 (READING.md: with
# inputs in radians every sigmoid then sits near 0.5).  Flown at 600 ft/s, where the NN
# has work to do.  Once the flight controller's keys exist, add e.g.
# controller.omega_n_rad_s: [2, 3, 4, 6] to the grid (and make it a map axis).
description: "STUB: flight design space at 600 ft/s: hidden neurons x activation potential (augmented)"
base: flying_wing_600_augmented
set: {duration_s: 60}
grid:
  nn.hidden_neurons: [5, 10, 20]
  nn.activation_potential: [0.001, 0.01, 0.1, 1.0]
map: {x: nn.activation_potential, y: nn.hidden_neurons, metric: rms_tracking_error}
