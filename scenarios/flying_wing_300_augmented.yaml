extends: flying_wing_300_baseline.yaml
description: "Flying wing at 300 ft/s, 5000 ft: NN-augmented alpha autopilot (paper Figs. 14-15)"
nn:
  enabled: true
paper_figures: {response: 14, controls: 15}   # Fig. 15: NN output at 300 ft/s
