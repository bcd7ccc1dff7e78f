# The simple example (paper Eqs. 35-40, Table 1) over the two gains the paper fixes
# without exploring: the first-layer learning rate Gamma1 and the robustifying gain K_z.
# Short runs (10 s: one square-wave transition and back) keep the whole sweep under a minute.
# The baseline does not depend on these NN keys: it is flown at every point anyway, so the
# augmented/baseline ratio is computed case by case.
description: "Simple example: NN learning rate Gamma1 x robustifying gain K_z, baseline vs augmented"
base: {baseline: simple_baseline, augmented: simple_augmented}
set: {duration_s: 10}
grid:
  nn.gamma1: [10, 100, 1000]
  nn.k_z: [1, 10, 100]
map: {x: nn.gamma1, y: nn.k_z, metric: rms_tracking_error}
