# An existing linear controller that is not the paper's: LQR state feedback on
# [alpha, q] plus the integral of the alpha error, designed with python-control on
# the 300-ft/s, 5000-ft short-period linearisation of our flying wing by
# data/lqr/design_lqr_alpha.py, written as the Eq. (6)-(9) matrices in a .mat file.
# Plant, NN settings (disabled here), doublets and step are those of
# flying_wing_300_baseline.yaml; the controller section (a new type) replaces its whole.
extends: flying_wing_300_baseline.yaml
description: "Flying wing at 300 ft/s, 5000 ft: LQR alpha controller with integral action (python-control), no NN"
controller:
  type: state_space
  matrices: ../data/lqr/lqr_alpha_300.mat   # relative to this file
paper_figures: {}
