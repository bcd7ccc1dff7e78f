# The LQR alpha controller designed at 300 ft/s, flown at 600 ft/s with the NN.
extends: lqr_600_baseline.yaml
description: "Flying wing at 600 ft/s, 5000 ft: LQR alpha controller designed at 300 ft/s + NN on the elevon"
nn:
  enabled: true
