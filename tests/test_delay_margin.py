"""Delay margin: the bisection, the linear prediction, and the command (one property per test)."""

from __future__ import annotations

import json
import math

import control
import pytest

from bench.cli import main
from bench.errors import ScenarioError
from bench.studies.delay_margin import bisect_steps, delay_margins, fly, linear_delay_margin, linear_prediction
from bench.flight.experiment import run_scenario
from bench.config.scenario import load_scenario

#: The simple example's controller on the *linear* nominal plant (Eq. 35): its linear margin is exact.
LINEAR_SIMPLE = {"plant.type": "simple_nominal", "nn.enabled": False, "duration_s": 40.0}


@pytest.mark.parametrize("threshold, guess", [(37, 5), (37, 100), (1, 8), (64, 64)])
def test_bisection_finds_the_last_passing_step(threshold, guess):
    calls = []

    def passes(n):
        calls.append(n)
        return n <= threshold

    assert bisect_steps(passes, guess, 1000) == (threshold, threshold + 1)
    assert len(calls) <= 2 * math.ceil(math.log2(1000)) + 2       # logarithmic, not a scan


def test_bisection_reports_a_loop_that_fails_without_delay():
    assert bisect_steps(lambda n: False, 10, 100) == (-1, 0)


def test_bisection_stops_at_the_largest_delay_allowed():
    assert bisect_steps(lambda n: True, 10, 100) == (100, None)


def test_linear_delay_margin_of_an_integrator_loop_is_pi_over_2_over_its_gain():
    k = 2.0                                      # L = k/s: crossover at k, phase margin 90 deg
    out = linear_delay_margin(control.tf([k], [1.0, 0.0]))
    assert out["delay_margin_s"] == pytest.approx(math.pi / 2 / k, rel=1e-9)


@pytest.mark.parametrize("name", ["flying_wing_600_baseline", "f16_600_baseline"])
def test_linear_prediction_breaks_the_flight_loop_where_the_design_margins_do(name):
    scenario, _ = load_scenario(name)
    pred = linear_prediction(scenario, scenario.dt_s)
    design = run_scenario(name, {"duration_s": 0.01}, plots=False).summary["design"]
    assert pred["phase_margin_deg"] == pytest.approx(design["margins"]["phase_margin_deg"], rel=1e-9)
    assert pred["crossover_rad_s"] == pytest.approx(design["margins"]["gain_crossover_rad_s"], rel=1e-9)


@pytest.fixture(scope="module")
def linear_simple_margin():
    scenario, _ = load_scenario("simple_baseline", LINEAR_SIMPLE)
    return linear_prediction(scenario, scenario.dt_s)["delay_margin_minus_zoh_s"]


def test_a_linear_loop_flies_well_inside_its_linear_delay_margin(linear_simple_margin):
    n = int(0.8 * linear_simple_margin / 0.001)
    assert fly("simple_baseline", LINEAR_SIMPLE, n, 0.001).passed


def test_a_linear_loop_fails_well_beyond_its_linear_delay_margin(linear_simple_margin):
    # beyond the margin the linear loop is unstable; 20 % beyond, it diverges within the run
    n = int(math.ceil(1.2 * linear_simple_margin / 0.001))
    assert not fly("simple_baseline", LINEAR_SIMPLE, n, 0.001).passed


def test_flight_cases_are_bisected_at_the_tolerance_not_at_their_coarser_step():
    result = delay_margins("flying_wing_600_baseline", {"duration_s": 5.0}, variants=("baseline",),
                           max_delay_s=0.003)
    assert (result["scenario_dt_s"], result["dt_s"]) == (0.0025, 0.001)
    assert result["variants"]["baseline"]["margin_s"] == pytest.approx(0.003)   # 3 whole ms


def test_the_command_prints_both_variants_as_json(capsys):
    code = main(["delay-margin", "simple_augmented", "--set", "duration_s=5", "--max-delay-s", "0.004",
                 "--json", "--quiet"])
    result = json.loads(capsys.readouterr().out)
    assert code == 0
    assert set(result["variants"]) == {"baseline", "augmented"}


def test_the_command_stops_with_exit_2_on_a_bad_value(capsys):
    code = main(["delay-margin", "simple_augmented", "--set", "uncertainty.sensor.bias=[.nan, 0]"])
    assert code == 2
    assert "uncertainty.sensor.bias" in capsys.readouterr().err


@pytest.mark.parametrize("args, expect", [(["--tolerance-s", "0"], "--tolerance-s"),
                                          (["--max-delay-s", "-1"], "--max-delay-s"),
                                          (["--bound-pct", "0"], "--bound-pct")])
def test_a_bisection_setting_that_is_not_positive_exits_2_naming_it(args, expect, capsys):
    assert main(["delay-margin", "simple_augmented", "--quiet", *args]) == 2
    assert f"bench: error: {expect} must be a positive number" in capsys.readouterr().err


def test_a_law_whose_design_check_fails_is_named_beside_its_margin(capsys):
    """K_z 30 puts the simple example's sampled switching term at rho ~ 3 (> 2, the check of
    sharma_calise.sampled_robust_gain): the report names the failing check under the
    augmented variant's margin, so a margin of 0 or 1 step says why."""
    code = main(["delay-margin", "simple_augmented", "--set", "duration_s=2", "--set", "nn.k_z=30",
                 "--max-delay-s", "0.004", "--quiet"])
    out = capsys.readouterr().out
    assert code == 0
    lines = out.splitlines()
    margin = next(k for k, line in enumerate(lines) if line.startswith("  augmented ") and " = " not in line)
    assert lines[margin + 1].split() == ["design", "check", "sampled_robust_gain", "FAILS:",
                                         "value", "3.016,", "limit", "2,", "max_dt_s", "0.0006632"]
    assert out.count("design check") == 1               # the baseline has no law to check


def test_the_margin_adds_to_the_scenario_s_own_delay():
    """With uncertainty.transport_delay_s 10 ms the loop tolerates 10 ms less on top (the same
    flights, shifted), and the linear prediction says so too; a delay off the bisection's
    steps is refused."""
    plain = delay_margins("simple_baseline", LINEAR_SIMPLE, variants=("baseline",), max_delay_s=0.5)
    own = delay_margins("simple_baseline", {**LINEAR_SIMPLE, "uncertainty.transport_delay_s": 0.01},
                        variants=("baseline",), max_delay_s=0.5)
    assert own["variants"]["baseline"]["margin_s"] == pytest.approx(plain["variants"]["baseline"]["margin_s"] - 0.01)
    assert own["linear"]["delay_margin_s"] == pytest.approx(plain["linear"]["delay_margin_s"] - 0.01)
    with pytest.raises(ScenarioError, match="not a whole number of the bisection's steps"):
        delay_margins("flying_wing_600_baseline", {"uncertainty.transport_delay_s": 0.0025})


def test_a_largest_delay_beyond_the_run_is_cut_to_the_run():
    """--max-delay-s 1e308 overflowed the bisection's count of steps (an OverflowError
    traceback); a delay reaching the run's end is one the scenario refuses, so none is tried."""
    r = delay_margins("simple_baseline", {**LINEAR_SIMPLE, "duration_s": 3.0}, variants=("baseline",),
                      max_delay_s=1e308)
    trials = r["variants"]["baseline"]["trials"]
    assert math.isfinite(r["variants"]["baseline"]["margin_s"]) and max(t["delay_s"] for t in trials) < 3.0


def test_a_delay_the_command_never_gets_through_within_the_run_fails():
    """The command starts at 1 s of a 1.2-s run: beyond 0.2 s of delay the plant never moves,
    so its error is exactly 100 % of the peak of y_model, which passed the bound and made the
    margin 'above' the 1-s search limit.  It fails: the margin is at most the 0.2 s the run
    leaves after the command."""
    r = delay_margins("simple_baseline", {"duration_s": 1.2}, variants=("baseline",))
    m = r["variants"]["baseline"]
    assert m["status"] != "above_max" and m["margin_s"] < 0.2


def test_a_command_that_never_moves_is_warned_of_and_its_margin_not_judged(capsys):
    """y_model stays 0: the undelayed run's error in % of it is NaN, no '0 ms (fails without delay)'."""
    assert main(["delay-margin", "simple_augmented", "--set", "duration_s=1", "--native-dt", "--quiet"]) == 0
    out, err = capsys.readouterr()
    assert "bench: warning: command.start_s = 1 s is at or after the run's end" in err
    assert out.count("cannot be judged") == 2 and "fails without any delay" not in out


def test_a_short_run_that_flies_beyond_the_linear_margin_is_said_to_be_too_short():
    """The 600-ft/s baseline over 30 s flies 97.5 ms against its linear 79.7 ms (less the
    ZOH's dt/2): beyond the linear margin the loop diverges too slowly for the run to see it,
    and the report says so, where a margin within one step of the linear one says nothing."""
    from bench.studies.delay_margin import beyond_linear_s, format_report
    r = delay_margins("flying_wing_600_baseline", {"duration_s": 30.0}, tolerance_s=2.5e-3, native_dt=True,
                      variants=("baseline",))
    m, lin = r["variants"]["baseline"], r["linear"]
    assert m["margin_s"] > lin["delay_margin_minus_zoh_s"] + r["dt_s"]
    assert beyond_linear_s(m["margin_s"], m["status"], lin, r["dt_s"]) == pytest.approx(
        m["margin_s"] - lin["delay_margin_minus_zoh_s"])
    assert "longer duration_s measures it closer" in format_report(r)
    at_linear = {**m, "margin_s": lin["delay_margin_minus_zoh_s"] + 0.5 * r["dt_s"]}
    assert "beyond its linear margin" not in format_report({**r, "variants": {"baseline": at_linear}})


@pytest.mark.parametrize("scenario, augmented", [
    ("simple_baseline", "the nn law, switched on for this study (the scenario enables none)"),
    ("simple_mrac", "the scenario's mrac law"),
])
def test_the_report_says_what_each_variant_flies(scenario, augmented):
    """A scenario flying no law gets an 'augmented' variant all the same: the report says it
    is the NN switched on, as bench ablate names the law it flies."""
    from bench.studies.delay_margin import format_report
    r = delay_margins(scenario, {"duration_s": 3.0}, tolerance_s=0.05, max_delay_s=0.1)
    assert r["variant_laws"] == {"baseline": "no adaptive law", "augmented": augmented}
    assert f"augmented  = {augmented}" in format_report(r)
