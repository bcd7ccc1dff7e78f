# Wing rock (wing_rock_baseline.yaml) with L1 adaptive augmentation.
extends: wing_rock_baseline.yaml
description: "Wing rock: L1 adaptive augmentation"
l1:
  enabled: true
