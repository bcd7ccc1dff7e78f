# Wing rock (wing_rock_baseline.yaml) with the paper's NN, the simple example's gains.
extends: wing_rock_baseline.yaml
description: "Wing rock: the paper's NN augmentation (Table 1 gains)"
nn:
  enabled: true
