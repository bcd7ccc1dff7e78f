# Rohrs' counterexample with the paper's NN (Table 1 gains, as in the simple example).
extends: rohrs_baseline.yaml
description: "Rohrs' counterexample: the paper's NN augmentation"
nn:
  enabled: true
