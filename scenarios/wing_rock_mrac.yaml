# Wing rock (wing_rock_baseline.yaml) with MRAC and the true regressor [phi, p, |phi| p, |p| p, phi^3].
extends: wing_rock_baseline.yaml
description: "Wing rock: MRAC with the true regressor"
mrac:
  enabled: true
