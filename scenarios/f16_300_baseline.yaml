# The paper's alpha autopilot (Fig. 13: inverting q loop + PI of Eq. 48) on the stock
# JSBSim F-16 (mapping: aircraft/f16.yaml, its own pitch SAS bypassed), designed by
# linearising the F-16 at 300 ft/s, 5000 ft, with the flying wing's design choices
# (omega_n 3 rad/s, zeta 0.7), NN settings and doublets. No NN here.
extends: [flying_wing_300_baseline.yaml, aircraft/f16.yaml]
description: "Stock F-16 at 300 ft/s, 5000 ft: alpha autopilot designed at 300 ft/s, no NN"
paper_figures: {}
