# Wing rock (wing_rock_baseline.yaml) with the paper's NN, the simple example's gains but K_z.
extends: wing_rock_baseline.yaml
description: "Wing rock: the paper's NN augmentation (Table 1 gains, K_z 5 for the 1-ms step)"
nn:
  enabled: true
  # ours (Table 1: 10): Eq. (31)'s switching term K_z (||Z|| + Zbar) ||e|| acts through
  # L_delta = 3, and sampled at the family's 1 ms with K_z 10 it moves e by 3 ||e|| a step: the
  # loop diverges in 30 ms (the law's design check sampled_robust_gain, limit 2). K_z 5 puts
  # it at 1.5 and keeps the step, duration and command of the other wing-rock laws, so that
  # bench evaluate can score them side by side.
  k_z: 5.0
