# Rohrs' counterexample (rohrs_baseline.yaml) with plain gradient MRAC: no projection, no
# modification, the law that drifts and bursts in the literature.
extends: rohrs_baseline.yaml
description: "Rohrs' counterexample: plain gradient MRAC (no modification)"
mrac:
  enabled: true
