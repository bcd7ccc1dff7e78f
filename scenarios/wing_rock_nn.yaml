# Wing rock (wing_rock_baseline.yaml) with the nn law.
extends: wing_rock_baseline.yaml
description: "Wing rock: nn augmentation"
nn:
  enabled: true
