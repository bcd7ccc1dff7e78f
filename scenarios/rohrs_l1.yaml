# Rohrs' counterexample with L1 adaptive augmentation.
extends: rohrs_baseline.yaml
description: "Rohrs' counterexample: L1 adaptive augmentation"
l1:
  enabled: true
