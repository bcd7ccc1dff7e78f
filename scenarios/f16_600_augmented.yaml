extends: f16_600_baseline.yaml
description: "Stock F-16 at 600 ft/s, 5000 ft: alpha autopilot designed at 300 ft/s, NN-augmented"
nn:
  enabled: true
