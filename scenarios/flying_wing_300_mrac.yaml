# The 300-ft/s flight example augmented by MRAC with projection instead of the NN
# (gains beside the NN's in flying_wing_300_baseline.yaml).
extends: flying_wing_300_baseline.yaml
description: "Flying wing at 300 ft/s, 5000 ft: MRAC with projection, designed at 300 ft/s"
mrac:
  enabled: true
