# Rohrs' counterexample with MRAC and Ioannou's sigma-modification.
extends: rohrs_baseline.yaml
description: "Rohrs' counterexample: MRAC with sigma-modification"
mrac:
  enabled: true
  sigma: 0.1                  # a leak ten times slower than the adaptation rate (gamma P B = 1)
