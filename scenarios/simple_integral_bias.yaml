# The smallest adaptive law (controllers/adaptive/integral_bias.py, the worked example of
# docs/architecture.md) on the simple example: it learns a bias, so it can only cancel the
# constant part of the true plant's error.
extends: simple_baseline.yaml
description: "Simple example, true plant, integral-of-zeta bias (the smallest adaptive law)"
integral_bias:
  enabled: true
  gamma: 1000.0             # = Table 1's output-layer rate gamma2
  q_diag: [1.0, 1.0, 1.0]   # = the NN's Q
