# The simple example with the NN augmentation of Eqs. (29)-(34), Table 1 gains.
# Paper Figs. 7-12: the position error stays within 2.5 % of the peak of y_m.
extends: simple_baseline.yaml
description: "Simple example, true plant, NN-augmented controller (paper Figs. 7-12)"
nn:
  enabled: true
paper_figures: {response: 7, phase: 8, errors: 9, uncertainty: 10, controls: 11, weights: 12}
