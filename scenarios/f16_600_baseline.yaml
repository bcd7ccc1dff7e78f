# Same autopilot and gains (designed at 300 ft/s), flown at 600 ft/s: M_delta is about
# 4 times its design value (docs/jsbsim_aircraft.md).
extends: f16_300_baseline.yaml
description: "Stock F-16 at 600 ft/s, 5000 ft: alpha autopilot designed at 300 ft/s, no NN"
plant:
  trim:
    speed_fps: 600.0
