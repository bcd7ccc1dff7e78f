# The stock F-16 at 600 ft/s (the 300-ft/s design off its design point) augmented by
# MRAC with projection instead of the NN (gains from flying_wing_300_baseline.yaml).
extends: f16_600_baseline.yaml
description: "Stock F-16 at 600 ft/s, 5000 ft: alpha autopilot designed at 300 ft/s, MRAC with projection"
mrac:
  enabled: true
