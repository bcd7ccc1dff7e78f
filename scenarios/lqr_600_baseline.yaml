# Same LQR gains (designed at 300 ft/s), flown at 600 ft/s.
extends: lqr_300_baseline.yaml
description: "Flying wing at 600 ft/s, 5000 ft: LQR alpha controller designed at 300 ft/s, no NN"
plant:
  speed_fps: 600.0
