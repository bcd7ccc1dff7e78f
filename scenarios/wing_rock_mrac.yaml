# Wing rock (wing_rock_baseline.yaml) with the mrac law.
extends: wing_rock_baseline.yaml
description: "Wing rock: mrac augmentation"
mrac:
  enabled: true
