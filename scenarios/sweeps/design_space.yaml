# Design space of the flight example at 600 ft/s, where the 300-ft/s design is off its
# design point and the NN has work to do: the desired alpha-loop natural frequency that
# Eq. (48) turns into K_p, K_i, tau_q (the paper leaves it open) x the NN's activation
# potential `a` (Table 2 prints 0.001; READING.md: with inputs in radians every sigmoid then
# sits near 0.5).  4 x 4 points x 2 variants = 32 runs of 60 s.
# FOR THE FLIGHT-EXAMPLE ENGINEER: these keys were checked against the flying-wing scenarios
# while they were being written (tests/test_sweep_files.py load-checks them); widen or
# replace them (nn.hidden_neurons, controller.zeta, ...) as the controller settles.
description: "Flight design space at 600 ft/s: alpha-loop omega_n x NN activation potential"
base: {baseline: flying_wing_600_baseline, augmented: flying_wing_600_augmented}
set: {duration_s: 60}
grid:
  controller.omega_n_rad_s: [2.0, 3.0, 4.0, 6.0]
  nn.activation_potential: [0.001, 0.01, 0.1, 1.0]
map: {x: controller.omega_n_rad_s, y: nn.activation_potential, metric: rms_tracking_error}
