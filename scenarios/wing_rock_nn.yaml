# Wing rock (wing_rock_baseline.yaml) with the paper's NN, the simple example's gains.
extends: wing_rock_baseline.yaml
description: "Wing rock: the paper's NN augmentation (Table 1 gains)"
nn:
  enabled: true
# Eq. (31)'s switching term K_z (||Z|| + Zbar) ||e|| = 1000 ||e|| acts through L_delta = 3:
# sampled at 1 ms it moves e by 3 ||e|| a step and the loop diverges in 30 ms (the law's
# design check sampled_robust_gain, limit 2, reached at 0.66 ms).  At 0.5 ms it is 1.5.
dt_s: 0.0005
duration_s: 300.0             # 600,000 steps (the baseline's 600 s at 1 ms would be 1.2 million)
