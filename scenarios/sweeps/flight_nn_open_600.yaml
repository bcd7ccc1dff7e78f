# Investigation (issue 5), NN choices the paper leaves open, at 600 ft/s with the shipped
# gains: hidden-layer size x doublet amplitude (rad; 1, 2, 4, 6 deg).
description: "Open NN/command choices at 600 ft/s: hidden neurons x doublet amplitude"
base: {baseline: flying_wing_600_baseline, augmented: flying_wing_600_augmented}
grid:
  nn.hidden_neurons: [2, 5, 10, 20]
  command.amplitude: [0.0174533, 0.0349066, 0.0698132, 0.10472]
map: {x: nn.hidden_neurons, y: command.amplitude, metric: rms_tracking_error}
