# The paper's cases, figures and claims, as `bench reproduce` runs and checks them.
#
# This file is the one place that lists the paper cases: add a case here and
# `bench reproduce` runs it (a case whose scenario file is not in scenarios/ is
# reported as "not available in this tree").  The paper's published numbers are
# under `paper:`; the thresholds under `criteria:` are OURS (the paper gives
# qualitative statements for most claims) and each says why.  The verdict logic
# for each `kind` is in bench/report.py; nothing here states a verdict.

cases:
  - {name: simple_baseline, scenario: simple_baseline, group: simple}
  - {name: simple_augmented, scenario: simple_augmented, group: simple}
  - {name: flying_wing_300_baseline, scenario: flying_wing_300_baseline, group: flight}
  - {name: flying_wing_300_augmented, scenario: flying_wing_300_augmented, group: flight}
  - {name: flying_wing_600_baseline, scenario: flying_wing_600_baseline, group: flight}
  - {name: flying_wing_600_augmented, scenario: flying_wing_600_augmented, group: flight}

# Shown under the claims table: where the shipped cases depart from the paper's stated
# choices, and where the evidence behind them is.
notes:
  - "The flight cases use the paper's Table 2 except gamma1 = gamma2 = 10 (paper 100) and K_z = 0
    (paper 1): Table 2 taken literally departs within 5 s at 300 ft/s and 2 s at 600 ft/s on our
    aircraft (scenarios `flying_wing_*_augmented_table2`)."
  - "The aircraft, actuator (50 rad/s, 80 deg/s), alpha-loop design (omega_n = 3 rad/s,
    zeta = 0.7) and doublets are ours; the paper does not publish them."
  - "Where each half of the flight claim holds, and why: `data/flight_investigation.md`
    (sweeps of the NN gains, the design choices and the flight envelope)."

# Each baseline/augmented pair is compared (table + overlay figures in compare_<name>/).
# paper_figures: overlay name -> the paper figure it stands for (put in its title).
comparisons:
  - {name: simple, runs: [simple_baseline, simple_augmented], paper_figures: {}}
  - {name: flight_300, runs: [flying_wing_300_baseline, flying_wing_300_augmented],
     paper_figures: {response: 14, nn: 15}}
  - {name: flight_600, runs: [flying_wing_600_baseline, flying_wing_600_augmented],
     paper_figures: {nn: 19}}

# Every figure of the paper's results, with the file (relative to the reproduce
# directory) that stands for it.  Per-run figures are drawn by bench/plots.py
# (titled from the scenario's paper_figures); overlays by bench/compare_plots.py.
figures:
  - {number: 5, caption: "Command and response with nominal control", case: simple_baseline, file: simple_baseline/response.png}
  - {number: 6, caption: "States with nominal control", case: simple_baseline, file: simple_baseline/phase.png}
  - {number: 7, caption: "Command and response with augmented control", case: simple_augmented, file: simple_augmented/response.png}
  - {number: 8, caption: "States with augmented control", case: simple_augmented, file: simple_augmented/phase.png}
  - {number: 9, caption: "Tracking errors", case: simple_augmented, file: simple_augmented/errors.png}
  - {number: 10, caption: "Plant uncertainty", case: simple_augmented, file: simple_augmented/uncertainty.png}
  - {number: 11, caption: "Control signals", case: simple_augmented, file: simple_augmented/controls.png}
  - {number: 12, caption: "Select neural-network weights", case: simple_augmented, file: simple_augmented/weights.png}
  - {number: 14, caption: "Example 2: command tracking (V = 300 ft/s), baseline and augmented", comparison: flight_300, file: compare_flight_300/overlay_response.png}
  - {number: 15, caption: "Example 2: NN output (V = 300 ft/s)", comparison: flight_300, file: compare_flight_300/overlay_nn.png}
  - {number: 16, caption: "Example 2: command tracking without NN (V = 600 ft/s)", case: flying_wing_600_baseline, file: flying_wing_600_baseline/response.png}
  - {number: 17, caption: "Example 2: command tracking with NN (V = 600 ft/s)", case: flying_wing_600_augmented, file: flying_wing_600_augmented/response.png}
  - {number: 18, caption: "Example 2: elevator deflection (V = 600 ft/s)", case: flying_wing_600_augmented, file: flying_wing_600_augmented/elevon.png}
  - {number: 19, caption: "Example 2: NN output (V = 600 ft/s)", comparison: flight_600, file: compare_flight_600/overlay_nn.png}

claims:
  - id: simple_nn_tracks
    kind: tracks_within
    case: simple_augmented
    statement: "With the NN, the position error is kept within 2.5 % of the peak value of y_m (Fig. 9)."
    paper: {peak_tracking_error_pct: 2.5}
    criteria:
      limit_pct: 2.5      # the paper's number
      partial_pct: 5.0    # ours: within twice the paper's bound is "partially"

  - id: simple_baseline_fails
    kind: bounded_no_tracking
    case: simple_baseline
    statement: "Without the NN, the nominal controller does not stabilise the true plant (Eq. 38): the states stay bounded (limit cycle) but y does not track (Figs. 5-6)."
    paper: {}
    criteria:
      # ours: over the last quarter of the run (after transients) a tracking error above
      # 25 % of peak y_m is "does not track"; a departure (state bound hit) is "not bounded".
      tail_fraction: 0.25
      no_tracking_pct: 25.0

  - id: flight_300_baseline_tracks
    kind: tracks_within
    case: flying_wing_300_baseline
    statement: "At the design condition (300 ft/s, 5000 ft) the baseline autopilot tracks the alpha command reasonably (Fig. 14)."
    paper: {}
    criteria:
      limit_pct: 10.0     # ours: peak alpha error within 10 % of the peak model response
      partial_pct: 25.0   # ours

  - id: flight_300_augmented_identical
    kind: nearly_identical
    baseline: flying_wing_300_baseline
    case: flying_wing_300_augmented
    statement: "At 300 ft/s the augmented response is nearly identical to the baseline's and the NN is barely active (Figs. 14-15)."
    paper: {}
    criteria:
      max_difference_pct: 5.0     # ours: peak |y_aug - y_base| within 5 % of peak y_m
      max_nn_to_nominal: 0.2      # ours: peak NN output at most 20 % of the peak nominal control

  - id: flight_600_baseline_fails
    kind: fails_or_departs
    case: flying_wing_600_baseline
    statement: "At 600 ft/s with the same gains the baseline autopilot does not track and the vehicle departs around t = 57 s (Fig. 16)."
    paper: {departure_time_s: 57.0}
    criteria:
      no_tracking_pct: 25.0   # ours: a peak tracking error above 25 % of peak y_m is "does not track"

  - id: flight_600_augmented_tracks
    kind: stable_tracks_reasonable
    baseline: flying_wing_600_baseline
    case: flying_wing_600_augmented
    statement: "At 600 ft/s the augmented autopilot stays stable and tracks, with elevator deflection and NN output reasonable in size and well behaved (Figs. 17-19)."
    paper: {}
    criteria:
      limit_pct: 25.0                      # ours: peak alpha error within 25 % of peak y_m tracks
      max_time_on_position_limit_s: 1.0    # ours: elevon saturated for at most 1 s in total
      max_nn_to_nominal: 2.0               # ours: peak NN output at most twice the peak nominal control
