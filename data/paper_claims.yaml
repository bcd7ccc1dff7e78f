# The paper's cases, figures and claims, as `bench reproduce` runs and checks them.
#
# This file is the one place that lists the paper cases: add a case here and
# `bench reproduce` runs it (a case whose scenario file is not in scenarios/ is
# reported as "not available in this tree").  The paper's published numbers are
# under `paper:`; every threshold under `criteria:` is a mapping {value, reason}
# whose reason says where it comes from (the paper's figure, physics, or an
# engineering reason of ours).  Shared definitions are written once under
# `definitions:` and referred to by YAML anchors.  The verdict logic for each
# `kind` is in bench/report/verdicts.py; nothing here states a verdict.

cases:
  - {name: simple_baseline, scenario: simple_baseline, group: simple}
  - {name: simple_augmented, scenario: simple_augmented, group: simple}
  - {name: flying_wing_300_baseline, scenario: flying_wing_300_baseline, group: flight}
  - {name: flying_wing_300_augmented, scenario: flying_wing_300_augmented, group: flight}
  - {name: flying_wing_600_baseline, scenario: flying_wing_600_baseline, group: flight}
  - {name: flying_wing_600_augmented, scenario: flying_wing_600_augmented, group: flight}
  # Beyond the paper (section `own`): the paper's question asked of other controllers and
  # aircraft. No paper claim judges them; the report shows them under their own heading.
  - {name: f16_300_baseline, scenario: f16_300_baseline, group: own}
  - {name: f16_300_augmented, scenario: f16_300_augmented, group: own}
  - {name: f16_600_baseline, scenario: f16_600_baseline, group: own}
  - {name: f16_600_augmented, scenario: f16_600_augmented, group: own}
  - {name: lqr_300_baseline, scenario: lqr_300_baseline, group: own}
  - {name: lqr_300_augmented, scenario: lqr_300_augmented, group: own}
  - {name: lqr_600_baseline, scenario: lqr_600_baseline, group: own}
  - {name: lqr_600_augmented, scenario: lqr_600_augmented, group: own}
  - {name: two_axis_baseline, scenario: two_axis_baseline, group: own}
  - {name: two_axis_augmented, scenario: two_axis_augmented, group: own}
  # Other adaptive laws beside the paper's NN (section `laws`): the same cases, the same seam.
  - {name: simple_mrac, scenario: simple_mrac, group: laws}
  - {name: simple_l1, scenario: simple_l1, group: laws}
  - {name: flying_wing_300_mrac, scenario: flying_wing_300_mrac, group: laws}
  - {name: flying_wing_300_l1, scenario: flying_wing_300_l1, group: laws}
  - {name: flying_wing_600_mrac, scenario: flying_wing_600_mrac, group: laws}
  - {name: flying_wing_600_l1, scenario: flying_wing_600_l1, group: laws}
  - {name: f16_600_mrac, scenario: f16_600_mrac, group: laws}
  - {name: f16_600_l1, scenario: f16_600_l1, group: laws}

# Groups that are not the paper's: their cases are run and compared but not ablated, and
# the report shows them under the heading given here.
sections:
  own:
    heading: "Beyond the paper: other controllers and aircraft"
    text: "The paper's question asked of a controller that is not the paper's (an LQR alpha
      controller with integral action, designed with python-control on the flying wing:
      `data/lqr/`), of an aircraft that is not ours (the stock JSBSim F-16 flown through
      its mapping, `scenarios/aircraft/f16.yaml`, with the paper's autopilot designed by
      linearising it at 300 ft/s), and of a two-input, two-output polynomial plant with a
      controller written as matrices (`scenarios/two_axis_*.yaml`)."

  laws:
    heading: "Beyond the paper: MRAC with projection and L1 beside the NN"
    text: "Which adaptive element should an engineer fly? The same cases flown by MRAC with
      the projection operator (Lavretsky & Wise 2013; `controllers/adaptive/mrac.py`) and by
      L1 adaptive augmentation (Hovakimyan & Cao 2010; `controllers/adaptive/l1.py`) behind the
      same seam as the paper's NN: the same Eq. (11) reference model, error, P and point of
      entry, gains set beside the NN's with their reasons in the scenario files. What each law
      trades for its tracking (delay margin against adaptation rate), and Rohrs' and the wing
      rock cases, are in `data/flight_investigation.md`."
    # The law x case table (bench/report/laws.py): each row names the case run by each law.
    table:
      columns: {baseline: "baseline", sharma_calise_nn: "paper's NN", mrac: "MRAC + projection", l1: "L1"}
      rows:
        - {name: "simple example", runs: {baseline: simple_baseline, sharma_calise_nn: simple_augmented,
                                          mrac: simple_mrac, l1: simple_l1}}
        - {name: "flying wing 300 ft/s", speed_fps: 300,
           runs: {baseline: flying_wing_300_baseline, sharma_calise_nn: flying_wing_300_augmented,
                  mrac: flying_wing_300_mrac, l1: flying_wing_300_l1}}
        - {name: "flying wing 600 ft/s", speed_fps: 600,
           runs: {baseline: flying_wing_600_baseline, sharma_calise_nn: flying_wing_600_augmented,
                  mrac: flying_wing_600_mrac, l1: flying_wing_600_l1}}
        - {name: "F-16 600 ft/s", runs: {baseline: f16_600_baseline, sharma_calise_nn: f16_600_augmented,
                                         mrac: f16_600_mrac, l1: f16_600_l1}}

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
  - {name: f16_300, runs: [f16_300_baseline, f16_300_augmented], paper_figures: {}, section: own}
  - {name: f16_600, runs: [f16_600_baseline, f16_600_augmented], paper_figures: {}, section: own}
  - {name: lqr_300, runs: [lqr_300_baseline, lqr_300_augmented], paper_figures: {}, section: own}
  - {name: lqr_600, runs: [lqr_600_baseline, lqr_600_augmented], paper_figures: {}, section: own}
  - {name: two_axis, runs: [two_axis_baseline, two_axis_augmented], paper_figures: {}, section: own}

# Every figure of the paper's results, with the file (relative to the reproduce
# directory) that stands for it.  Per-run figures are drawn by bench/figures/plots.py
# (titled from the scenario's paper_figures); overlays by bench/figures/compare_plots.py.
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

# One definition of each qualitative word, used by every claim that needs it.
definitions:
  # "tracks": the paper's flight claims are qualitative ("reasonably", "tracks"); they
  # share this one definition.  The simple example's claim is the paper's quantitative
  # statement (Fig. 9, 2.5 %) and is judged at the paper's own number instead.
  tracks: &tracks
    limit_pct: {value: 10.0, reason: "ours (engineering): the response stays within a 10 % band of its model, the band of the usual 10 % rise-time and overshoot conventions; for the +-2 deg alpha doublets it is 0.2 deg, the order of an air-data alpha measurement's accuracy"}
    partial_pct: &not_tracking {value: 25.0, reason: "ours (engineering): an error beyond a quarter of the model's peak is a visibly different time history; above it the response does not track (the same number is 'does not track' in every claim)"}
  # "same order" / "reasonable in size" (Fig. 11, Figs. 17-19): within one order of magnitude.
  same_order: &same_order {value: 10.0, reason: "the paper's 'on the same order' (Fig. 11): a peak within a factor of 10, one order of magnitude, of the nominal control's"}
  # "smooth" / "well behaved" (Fig. 11, Figs. 17-19): no chatter.
  smooth: &smooth {value: 10.0, reason: "physics: a smooth signal of bandwidth w reverses direction at most ~w/pi times a second; allowed: a decade above the fastest mode of the design closed loop (max |eig A_hat|), the usual separation between control action and noise. A sampled switching term reverses up to 1/(2 dt) times a second"}

claims:
  - id: simple_nn_tracks
    kind: tracks_within
    case: simple_augmented
    statement: "With the NN, the position error is kept within 2.5 % of the peak value of y_m (Fig. 9)."
    paper: {peak_tracking_error_pct: 2.5}
    criteria:
      limit_pct: {value: 2.5, reason: "the paper's number (Fig. 9)"}
      partial_pct: {value: 5.0, reason: "ours: within twice the paper's bound is 'partially'"}

  - id: simple_control_smooth
    kind: smooth_control
    case: simple_augmented
    statement: "The NN output is smooth and the augmented control is on the same order as the nominal control (Fig. 11)."
    paper: {}
    criteria:
      max_reversals_per_bandwidth: *smooth
      max_control_to_nominal: *same_order

  - id: simple_baseline_fails
    kind: bounded_no_tracking
    case: simple_baseline
    statement: "Without the NN, the nominal controller does not stabilise the true plant (Eq. 38): the states stay bounded (limit cycle) but y does not track (Figs. 5-6)."
    paper: {}
    criteria:
      tail_fraction: {value: 0.25, reason: "ours: the last quarter of the run (25 s of 100) holds several periods of the limit cycle and none of the start-up transient"}
      no_tracking_pct: *not_tracking

  - id: flight_300_baseline_tracks
    kind: tracks_within
    case: flying_wing_300_baseline
    statement: "At the design condition (300 ft/s, 5000 ft) the baseline autopilot tracks the alpha command reasonably (Fig. 14)."
    paper: {}
    criteria: *tracks

  - id: flight_300_augmented_identical
    kind: nearly_identical
    baseline: flying_wing_300_baseline
    case: flying_wing_300_augmented
    statement: "At 300 ft/s the augmented response is nearly identical to the baseline's and the NN is barely active (Figs. 14-15)."
    paper: {}
    criteria:
      max_difference_pct: {value: 5.0, reason: "ours: half the 10 % band of 'tracks': two responses closer than that are indistinguishable by the measure both are judged with"}
      max_nn_to_nominal: {value: 0.2, reason: "physics: an adaptive signal below 20 % of the control it augments changes the loop gain by under 1.6 dB (20 log10 1.2), small against the baseline's 26 dB gain margin at 300 ft/s: 'barely active'"}

  - id: flight_600_baseline_fails
    kind: fails_or_departs
    case: flying_wing_600_baseline
    statement: "At 600 ft/s with the same gains the baseline autopilot does not track and the vehicle departs around t = 57 s (Fig. 16)."
    paper: {departure_time_s: 57.0}
    criteria:
      no_tracking_pct: *not_tracking

  - id: flight_600_augmented_tracks
    kind: stable_tracks_reasonable
    baseline: flying_wing_600_baseline
    case: flying_wing_600_augmented
    statement: "At 600 ft/s the augmented autopilot stays stable and tracks, with elevator deflection and NN output reasonable in size and well behaved (Figs. 17-19)."
    paper: {}
    criteria:
      <<: *tracks
      max_time_on_position_limit_s: {value: 1.0, reason: "ours (engineering): about two time constants of the alpha loop (1/(zeta omega_n) = 0.48 s); an elevon on its stop longer runs a whole response open loop"}
      max_nn_to_nominal: *same_order
      max_reversals_per_bandwidth: *smooth
