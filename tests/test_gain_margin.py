"""Loop-gain margin: the linear margins, the nonlinear bisection and its limit-cycle test, the
command (one property per test)."""

from __future__ import annotations

import json
import math

import control
import pytest

from bench.cli import main
from bench.analysis.flight_analysis import linear_gain_margins
from bench.studies.gain_margin import LIMIT_CYCLE_FACTOR, fly_gain, gain_margins, linear_gain_prediction
from bench.config.scenario import load_scenario
from bench.flight.experiment import run_scenario

#: The simple example's controller on the linear nominal plant: infinite linear gain margin.
LINEAR_SIMPLE = {"plant.type": "simple_nominal", "duration_s": 20.0}


def test_linear_gain_margin_of_a_triple_lag_is_eight_over_its_gain():
    # L = k / (s + 1)^3 crosses -180 deg at w = sqrt(3), where |L| = k / 8.
    k = 2.0
    L = control.tf([k], [1, 3, 3, 1])
    m = linear_gain_margins(L)
    assert m["upper_db"] == pytest.approx(20 * math.log10(8 / k), abs=1e-6)
    assert m["upper_crossover_rad_s"] == pytest.approx(math.sqrt(3), rel=1e-6)
    assert m["lower_db"] is None and m["linear_closed_loop_stable"]


def test_an_open_loop_unstable_plant_has_a_lower_gain_margin():
    # L = k / (s - 1): stable for k > 1 only; at k = 4 the gain may fall by 4x (-12 dB).
    m = linear_gain_margins(control.tf([4.0], [1.0, -1.0]))
    assert m["lower_db"] == pytest.approx(20 * math.log10(0.25), abs=1e-6)
    assert m["upper_db"] is None


def test_the_600_fps_wing_linear_gain_margin_is_the_bench_margins_one():
    from bench.cli.margins import scenario_loop
    scenario, _ = load_scenario("flying_wing_600_baseline")
    _, margins = scenario_loop(scenario)
    assert linear_gain_prediction(scenario)["upper_db"] == pytest.approx(margins["gain_margin_db"], abs=1e-6)


def test_the_nonlinear_upward_margin_of_the_wing_lies_just_below_the_linear_one():
    """The zero-order hold and the rate limit cost margin; within a few dB of the linear 14 dB."""
    r = gain_margins("flying_wing_600_baseline", {"duration_s": 30.0}, tolerance_db=1.0,
                     variants=("baseline",), directions=("up",))
    linear = r["linear"]["upper_db"]
    m = r["variants"]["baseline"]["up"]
    assert m["status"] == "found"
    assert linear - 4.0 <= m["margin_db"] < linear


def test_a_rate_limited_limit_cycle_fails_the_gain_though_nothing_departs():
    unity = fly_gain("flying_wing_600_baseline", {"duration_s": 30.0}, 0.0)
    high = fly_gain("flying_wing_600_baseline", {"duration_s": 30.0}, 18.0,
                    unity_chatter_per_s=unity.chatter_u_per_s)
    assert not high.departed and high.peak_tracking_error_pct < 100.0
    assert high.chatter_u_per_s > LIMIT_CYCLE_FACTOR * unity.chatter_u_per_s
    assert high.limit_cycle and not high.passed


def test_a_loop_with_infinite_linear_gain_margin_flies_at_the_largest_gain_tried():
    r = gain_margins("simple_baseline", LINEAR_SIMPLE, tolerance_db=2.0, max_gain_db=20.0,
                     variants=("baseline",), directions=("up",))
    assert r["linear"]["upper_db"] is None
    m = r["variants"]["baseline"]["up"]
    assert m["status"] == "above_max" and m["margin_db"] == 20.0
    assert all(t["gain"] == pytest.approx(10 ** (t["gain_db"] / 20)) for t in m["trials"])


def test_the_downward_bisection_reports_negative_decibels():
    r = gain_margins("simple_baseline", LINEAR_SIMPLE, tolerance_db=3.0, variants=("baseline",),
                     directions=("down",))
    m = r["variants"]["baseline"]["down"]
    assert m["status"] == "found" and m["first_failing_db"] == m["margin_db"] - 3.0 < 0


def test_the_command_writes_its_json(tmp_path, capsys):
    code = main(["gain-margin", "simple_baseline", "--set", "plant.type=simple_nominal",
                 "--set", "duration_s=5", "--tolerance-db", "6", "--max-gain-db", "12",
                 "--direction", "up", "--out", str(tmp_path), "--quiet"])
    assert code == 0
    result = json.loads((tmp_path / "gain_margin.json").read_text())
    assert set(result["variants"]) == {"baseline", "augmented"}
    assert "loop-gain margin" in capsys.readouterr().out


@pytest.mark.parametrize("args, expect", [(["--tolerance-db", "0"], "--tolerance-db"),
                                          (["--max-gain-db", "-3"], "--max-gain-db"),
                                          (["--bound-pct", "-1"], "--bound-pct"),
                                          (["--bound-pct", "inf"], "--bound-pct"),
                                          (["--set", "uncertainty.input_gain=0"], "input_gain")])
def test_bad_gain_margin_input_exits_2_naming_it(args, expect, capsys):
    assert main(["gain-margin", "simple_baseline", "--quiet", *args]) == 2
    assert expect in capsys.readouterr().err


def test_a_law_whose_design_check_fails_is_named_beside_its_margins(capsys):
    """As the delay margin's report: the failing check of the augmented variant (K_z 30 puts
    the simple example's sampled switching term at rho ~ 3 > 2) is named under its margins."""
    code = main(["gain-margin", "simple_augmented", "--set", "duration_s=2", "--set", "nn.k_z=30",
                 "--max-gain-db", "0.25", "--quiet"])
    lines = capsys.readouterr().out.splitlines()
    assert code == 0
    at = next(i for i, line in enumerate(lines) if line.startswith("  augmented ") and " = " not in line)
    assert lines[at + 1].split()[:4] == ["design", "check", "sampled_robust_gain", "FAILS:"]
    assert sum("design check" in line for line in lines) == 1


def test_a_scenario_s_own_input_gain_stays_under_the_trial_gain():
    """The margin is the scenario's as written: with uncertainty.input_gain 2 its unity trial
    flies gain 2 (the same flight as the scenario), and the linear margin upward is 20 log10 2
    smaller (the input gain was replaced by each trial's)."""
    over = {"duration_s": 3.0, "uncertainty.input_gain": 2.0}
    r = gain_margins("flying_wing_600_baseline", over, tolerance_db=1.0, max_gain_db=1.0,
                     variants=("baseline",), directions=("up",))
    unity = r["variants"]["baseline"]["up"]["trials"][0]
    flown = run_scenario("flying_wing_600_baseline", over, plots=False).summary["metrics"]
    assert (unity["gain"], unity["peak_tracking_error_pct"]) == (1.0, flown["peak_tracking_error_pct"])
    nominal = gain_margins("flying_wing_600_baseline", {"duration_s": 3.0}, tolerance_db=1.0,
                           max_gain_db=1.0, variants=("baseline",), directions=("up",))
    assert r["linear"]["upper_db"] == pytest.approx(nominal["linear"]["upper_db"] - 20 * math.log10(2), abs=1e-9)


def test_a_scenario_s_own_transport_delay_is_in_the_linear_gain_margin():
    """With 30 ms of its own delay the 600-ft/s wing's loop loses its phase sooner: the linear
    margin is the delayed loop's (the bench margins one, 5.7 dB against 14.1 dB without), and
    the nonlinear bisection, which flies the delay, lies just below it as without delay."""
    from bench.cli.margins import scenario_loop
    over = {"duration_s": 30.0, "uncertainty.transport_delay_s": 0.03}
    scenario, _ = load_scenario("flying_wing_600_baseline", over)
    _, margins = scenario_loop(scenario)
    r = gain_margins("flying_wing_600_baseline", over, tolerance_db=1.0, variants=("baseline",),
                     directions=("up",))
    linear = r["linear"]["upper_db"]
    assert linear == pytest.approx(margins["gain_margin_db"], abs=1e-6)
    free, _ = load_scenario("flying_wing_600_baseline")
    assert linear < linear_gain_prediction(free)["upper_db"] - 6.0
    m = r["variants"]["baseline"]["up"]
    assert m["status"] == "found" and linear - 4.0 <= m["margin_db"] < linear


def test_a_command_that_never_moves_is_warned_of_and_its_margin_not_judged(capsys):
    """y_model stays 0: the unity-gain run's error in % of it is NaN, no '0 dB (fails as designed)'."""
    assert main(["gain-margin", "simple_augmented", "--set", "duration_s=1", "--direction", "up",
                 "--tolerance-db", "6", "--quiet"]) == 0
    out, err = capsys.readouterr()
    assert "bench: warning: command.start_s = 1 s is at or after the run's end" in err
    assert out.count("cannot be judged") == 2 and "fails as designed" not in out
