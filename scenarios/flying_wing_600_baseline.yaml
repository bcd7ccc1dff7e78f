# Same autopilot, same gains (designed at 300 ft/s), flown at 600 ft/s.
extends: flying_wing_300_baseline.yaml
description: "Flying wing at 600 ft/s, 5000 ft: baseline designed at 300 ft/s (paper Fig. 16)"
plant:
  speed_fps: 600.0
paper_figures: {response: 16}   # Fig. 16: tracking without NN at 600 ft/s
