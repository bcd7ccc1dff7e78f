# The stock F-16 at 600 ft/s (the 300-ft/s design off its design point) augmented by L1
# adaptive control instead of the NN (filter from flying_wing_300_baseline.yaml).
extends: f16_600_baseline.yaml
description: "Stock F-16 at 600 ft/s, 5000 ft: alpha autopilot designed at 300 ft/s, L1 adaptive augmentation"
l1:
  enabled: true
