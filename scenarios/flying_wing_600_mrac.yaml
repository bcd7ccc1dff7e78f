# The 600-ft/s flight example (the design of 300 ft/s flown off its design point)
# augmented by MRAC with projection instead of the NN.
extends: flying_wing_600_baseline.yaml
description: "Flying wing at 600 ft/s, 5000 ft: MRAC with projection, designed at 300 ft/s"
mrac:
  enabled: true
