# Flight envelope of the 300-ft/s design (paper Figs. 14-19 show two points of it):
# the gains, the inversion derivatives and the NN are those designed at 300 ft/s, 5000 ft;
# only the flight condition the plant is trimmed at changes.  Baseline vs augmented.
# 10 speeds x 5 altitudes x 2 variants = 100 runs of 60 s (the paper's 600-ft/s baseline
# departs at about 57 s).
description: "Flight envelope of the 300-ft/s design: speed x altitude, baseline vs augmented"
base: {baseline: flying_wing_300_baseline, augmented: flying_wing_300_augmented}
set: {duration_s: 60}
grid:
  plant.speed_fps: [250, 300, 350, 400, 450, 500, 550, 600, 650, 700]
  plant.altitude_ft: [0, 5000, 10000, 15000, 20000]
map: {x: plant.speed_fps, y: plant.altitude_ft, metric: rms_tracking_error}
