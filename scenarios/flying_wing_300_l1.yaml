# The 300-ft/s flight example (the alpha autopilot designed at 300 ft/s) augmented by L1
# adaptive control instead of the NN (filter and adaptation in flying_wing_300_baseline.yaml).
extends: flying_wing_300_baseline.yaml
description: "Flying wing at 300 ft/s, 5000 ft: L1 adaptive augmentation, designed at 300 ft/s"
l1:
  enabled: true
