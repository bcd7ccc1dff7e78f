extends: two_axis_baseline.yaml
description: "Two-axis polynomial plant, PI + state feedback written as matrices, NN-augmented"
nn:
  enabled: true
