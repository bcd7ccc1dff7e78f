# Wing rock (wing_rock_baseline.yaml) with the l1 law.
extends: wing_rock_baseline.yaml
description: "Wing rock: l1 augmentation"
l1:
  enabled: true
