# Requirements of the flight cases (issue 23, item 3): the flying-wing alpha autopilot at
# 300 and 600 ft/s, baseline or adaptive. (A JSBSim mapping such as the F-16 logs y, y_model
# and q_deg_s too, but names its surface columns after its mapping and has no
# plant.actuator.position_limit_deg: its file would differ in elevon_off_stop.)
# Each formula is rtamt's discrete-time STL (bench/analysis/requirements.py); its robustness is the
# margin by which a run satisfies it (> 0) or violates it (< 0), in the units of the
# compared signals. Use it from a scenario with `requirements: flight`.
#
# y is alpha (rad) and y_model the reference model's alpha (rad): the log's tracking channel.
description: "Flight cases: alpha tracks its model, bounded pitch rate, elevon off its stop, recovery"
requirements:
  alpha_band:
    description: "alpha stays within 1 deg of its reference model for the whole run"
    formula: "always(abs(y - y_model) <= band_rad)"
    signals: [y, y_model]
    # 1 deg (0.01745 rad): half the 2.15-deg peak of the reference model's doublet response.
    # An error that large means the response no longer has the model's shape; the nominal
    # 600-ft/s cases stay within 0.5 deg, so the band is a margin, not a tight spec.
    constants: {band_rad: &band_rad 0.01745}
  q_limit:
    description: "|q| stays below 20 deg/s for the whole run"
    formula: "always(abs(q_deg_s) <= q_limit_deg_s)"
    signals: [q_deg_s]
    # 20 deg/s: a third of the bench's departure limit (plant.departure.q_max_deg_s); the
    # nominal 2-deg alpha doublets peak at about 5 deg/s, so 20 deg/s is a pitch oscillation
    # a pilot would see long before the bench calls it a departure.
    constants: {q_limit_deg_s: 20.0}
  elevon_off_stop:
    description: "the elevon stays at least 3 deg off its position stop"
    formula: "always(abs(elevon_pos_deg) <= elevon_limit_deg - stop_margin_deg)"
    signals: [elevon_pos_deg]
    # The stop is the plant's own (its actuator's position limit, read from the run, not
    # copied). 3 deg is 10 % of the flying wing's travel kept for gust rejection and for the
    # roll channel that shares a tailless wing's elevons.
    constants: {elevon_limit_deg: plant.actuator.position_limit_deg, stop_margin_deg: 3.0}
  recovery:
    description: "within 5 s of the first failure alpha is back within the band and stays there"
    # "eventually within 5 s of the failure, from then on always within the band": STL's
    # eventually[0s:5s](always(...)) read at the failure (the scenario's earliest
    # failures[].start_s), which has the same robustness as always(...) read 5 s after it
    # (bench/analysis/requirements.py says why) and is monitored far faster.
    formula: "always(abs(y - y_model) <= band_rad)"
    signals: [y, y_model]
    # 5 s: the alpha loop is designed for omega_n = 3 rad/s, zeta = 0.7 (2 % settling in
    # 4/(zeta omega_n) = 1.9 s); 5 s allows that settling plus a few seconds of adaptation,
    # and is the doublet train's hold time, so a recovery is over before the next command.
    # The band is alpha_band's (the same YAML anchor).
    constants: {band_rad: *band_rad}
    at: failure
    after_s: 5.0
