# The simple example augmented by MRAC with projection instead of the paper's NN
# (gains beside the NN's in simple_baseline.yaml).
extends: simple_baseline.yaml
description: "Simple example, true plant, MRAC with projection"
mrac:
  enabled: true
