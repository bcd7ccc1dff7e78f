extends: flying_wing_600_baseline.yaml
description: "Flying wing at 600 ft/s, 5000 ft: NN-augmented, designed at 300 ft/s (paper Figs. 17-19)"
nn:
  enabled: true
paper_figures: {response: 17, elevon: 18, controls: 19}
