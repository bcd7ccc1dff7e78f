# Investigation (issue 5), paper-given gains: the NN learning rate gamma (Table 2: 100,
# gamma1 = gamma2) x the sign-term gain K_z (Table 2: 1), at the design point and at
# 600 ft/s, baseline vs augmented.  Everything else as shipped (omega_n = 3, actuator
# 50 rad/s / 80 deg/s).
description: "NN gains (paper-given): gamma x K_z at 300 and 600 ft/s"
base: {baseline: flying_wing_300_baseline, augmented: flying_wing_300_augmented}
cases:
  - {nn.gamma1: 1, nn.gamma2: 1, nn.k_z: 0.0, plant.speed_fps: 300}
  - {nn.gamma1: 3, nn.gamma2: 3, nn.k_z: 0.0, plant.speed_fps: 300}
  - {nn.gamma1: 10, nn.gamma2: 10, nn.k_z: 0.0, plant.speed_fps: 300}
  - {nn.gamma1: 30, nn.gamma2: 30, nn.k_z: 0.0, plant.speed_fps: 300}
  - {nn.gamma1: 100, nn.gamma2: 100, nn.k_z: 0.0, plant.speed_fps: 300}
  - {nn.gamma1: 1, nn.gamma2: 1, nn.k_z: 0.1, plant.speed_fps: 300}
  - {nn.gamma1: 3, nn.gamma2: 3, nn.k_z: 0.1, plant.speed_fps: 300}
  - {nn.gamma1: 10, nn.gamma2: 10, nn.k_z: 0.1, plant.speed_fps: 300}
  - {nn.gamma1: 30, nn.gamma2: 30, nn.k_z: 0.1, plant.speed_fps: 300}
  - {nn.gamma1: 100, nn.gamma2: 100, nn.k_z: 0.1, plant.speed_fps: 300}
  - {nn.gamma1: 1, nn.gamma2: 1, nn.k_z: 1.0, plant.speed_fps: 300}
  - {nn.gamma1: 3, nn.gamma2: 3, nn.k_z: 1.0, plant.speed_fps: 300}
  - {nn.gamma1: 10, nn.gamma2: 10, nn.k_z: 1.0, plant.speed_fps: 300}
  - {nn.gamma1: 30, nn.gamma2: 30, nn.k_z: 1.0, plant.speed_fps: 300}
  - {nn.gamma1: 100, nn.gamma2: 100, nn.k_z: 1.0, plant.speed_fps: 300}
  - {nn.gamma1: 1, nn.gamma2: 1, nn.k_z: 0.0, plant.speed_fps: 600}
  - {nn.gamma1: 3, nn.gamma2: 3, nn.k_z: 0.0, plant.speed_fps: 600}
  - {nn.gamma1: 10, nn.gamma2: 10, nn.k_z: 0.0, plant.speed_fps: 600}
  - {nn.gamma1: 30, nn.gamma2: 30, nn.k_z: 0.0, plant.speed_fps: 600}
  - {nn.gamma1: 100, nn.gamma2: 100, nn.k_z: 0.0, plant.speed_fps: 600}
  - {nn.gamma1: 1, nn.gamma2: 1, nn.k_z: 0.1, plant.speed_fps: 600}
  - {nn.gamma1: 3, nn.gamma2: 3, nn.k_z: 0.1, plant.speed_fps: 600}
  - {nn.gamma1: 10, nn.gamma2: 10, nn.k_z: 0.1, plant.speed_fps: 600}
  - {nn.gamma1: 30, nn.gamma2: 30, nn.k_z: 0.1, plant.speed_fps: 600}
  - {nn.gamma1: 100, nn.gamma2: 100, nn.k_z: 0.1, plant.speed_fps: 600}
  - {nn.gamma1: 1, nn.gamma2: 1, nn.k_z: 1.0, plant.speed_fps: 600}
  - {nn.gamma1: 3, nn.gamma2: 3, nn.k_z: 1.0, plant.speed_fps: 600}
  - {nn.gamma1: 10, nn.gamma2: 10, nn.k_z: 1.0, plant.speed_fps: 600}
  - {nn.gamma1: 30, nn.gamma2: 30, nn.k_z: 1.0, plant.speed_fps: 600}
  - {nn.gamma1: 100, nn.gamma2: 100, nn.k_z: 1.0, plant.speed_fps: 600}
