# Rohrs' counterexample with MRAC and the projection operator.
extends: rohrs_baseline.yaml
description: "Rohrs' counterexample: MRAC with projection"
mrac:
  enabled: true
  projection:
    bound: 5.0                # ||[k_y, k_r, bias]|| <= 5: twice the baseline's own gains'
                              # norm (||[-1, 1.5]|| = 1.8), room to adapt, none to burst
    tolerance: 0.1
