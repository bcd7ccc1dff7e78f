extends: flying_wing_300_baseline.yaml
description: "Flying wing at 300 ft/s, 5000 ft: NN-augmented alpha autopilot (paper Figs. 14-15)"
nn:
  enabled: true
