# Failure cases for the 600-ft/s flying wing (flying_wing_600_baseline / _augmented), loaded by
# bench.config.failure_sets.load_failure_set: each case is a list of failures (keys: bench/config/failures.py).
# Every failure starts at 30 s: the doublet of 18 s has ended (28 s) and the next starts at 34 s,
# so the failure hits a settled aircraft and four doublets (34, 50, 66, 82 s) follow it.
# The measurement is x = [alpha - alpha_trim (rad), q (rad/s)]; the elevon travel is +-30 deg,
# its rate limit 80 deg/s; the wing weighs about 20,000 lb, mean chord 13.5 ft (162 in).
description: "Failure cases for the 600-ft/s flying wing, each with the reason for its magnitude"
cases:
  # Half the elevon's effect: the classic adaptive-control test case (the plant input
  # Lambda = 0.5 of x' = A x + B Lambda u, Lavretsky & Wise 2013's examples); -6 dB of loop
  # gain, inside the baseline's margins, so it flies and shows the sluggish tracking
  # adaptation exists to remove.
  effectiveness_loss_50:
    - {type: effectiveness_loss, fraction: 0.5, start_s: 30.0}
  # Four fifths lost (-14 dB, as large as the baseline's 14.1-dB gain margin on the other
  # side): battle-damage class, where a fixed-gain loop is expected to degrade markedly.
  effectiveness_loss_80:
    - {type: effectiveness_loss, fraction: 0.8, start_s: 30.0}
  # The elevon frozen where it is (near trim between doublets): the only pitch surface of the
  # pitch-plane model, so no law can track; the bound case the scorecard must not score as flown.
  elevon_stuck:
    - {type: surface_stuck, start_s: 30.0}
  # Trailing edge up to the stop (-30 deg) at 80 deg/s: the worst single failure of this
  # aircraft, a nose-up pitch no remaining control can hold; expected to depart within seconds.
  elevon_hardover_up:
    - {type: surface_hardover, direction: negative, start_s: 30.0}
  # CG 8.1 in aft = 5 % of the mean chord: the size of a fuel-sequencing or payload-release
  # error on a tailless aircraft; it cuts the static margin by 0.05 and needs a new elevon trim
  # (a pitching moment of W dx = 20,000 lb x 0.68 ft, about 13,500 lbf ft).
  cg_aft_5pct_mac:
    - {type: cg_shift, aft_in: 8.1, start_s: 30.0}
  # The alpha vane reads 0.5 deg high (0.00873 rad): a usual vane installation / calibration
  # tolerance, a quarter of the 2-deg doublet. No law can see a measurement bias: the true alpha
  # settles 0.5 deg low, and at 600 ft/s the trim alpha is only 1.15 deg, so the wing loses
  # over 40 % of its lift and sinks (1 deg loses the 2000-ft altitude bound in 15 s).
  alpha_bias_half_deg:
    - {type: sensor_bias, entry: 0, value: 0.008726646259971648, start_s: 30.0}
  # The pitch-rate gyro frozen (a gyro or data-bus failure): the loop loses its pitch damping
  # feedback while the measurement still looks plausible.
  q_sensor_stuck:
    - {type: sensor_stuck, entry: 1, start_s: 30.0}
  # The alpha vane frozen: the loop's tracked output no longer moves; an outer loop without
  # alpha feedback is what remains.
  alpha_sensor_stuck:
    - {type: sensor_stuck, entry: 0, start_s: 30.0}
