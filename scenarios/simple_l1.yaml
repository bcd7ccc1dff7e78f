# The simple example augmented by L1 adaptive control instead of the paper's NN
# (filter in simple_baseline.yaml).
extends: simple_baseline.yaml
description: "Simple example, true plant, L1 adaptive augmentation"
l1:
  enabled: true
