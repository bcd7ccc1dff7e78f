# Table 2 of the paper taken literally (gamma = 100, K_z = 1), for the record.
extends: flying_wing_300_augmented.yaml
description: "Flying wing at 300 ft/s: NN with the paper's Table 2 gains literally"
nn:
  gamma1: 100.0
  gamma2: 100.0
  k_z: 1.0
