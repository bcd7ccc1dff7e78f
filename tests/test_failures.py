"""Failure injection: the keys are checked, both loops fly a failure alike, and each
failure does what it says (one physical fact per failure)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from bench.flight.build import assemble
from bench.cli import main
from bench.errors import ScenarioError
from bench.flight.experiment import run_scenario
from bench.config.failure_sets import load_failure_set
from bench.config.flying_wing import AERO_TABLE_ALPHA_DEG
from bench.sim.plants import jsbsim_native
from bench.sim.plants.trim_tolerances import TERRAIN_CLEARANCE_FT, TERRAIN_ELEVATION_FT
from bench.sim.runner import run_closed_loop
from bench.config.scenario import load_scenario

from test_uncertain_compiled import _assert_same, _both

ROOT = Path(__file__).resolve().parents[1]
FAILURE_SET = ROOT / "scenarios" / "failures" / "failures_600.yaml"
START_S = 2.5               # the doublet starts at 2 s: the surface is moving
#: Departure bounds wide enough that a failed surface can run to its stop (alpha: the aero
#: tables' whole span, the widest a scenario may set).
WIDE = {"plant.departure.q_max_deg_s": 1e4, "plant.departure.alpha_min_deg": AERO_TABLE_ALPHA_DEG[0],
        "plant.departure.alpha_max_deg": AERO_TABLE_ALPHA_DEG[1], "plant.departure.altitude_loss_max_ft": 1e6}

ONE_OF_EACH = {
    "effectiveness_loss": {"type": "effectiveness_loss", "fraction": 0.5, "start_s": START_S},
    "surface_stuck": {"type": "surface_stuck", "start_s": START_S},
    "surface_hardover": {"type": "surface_hardover", "direction": "negative", "start_s": START_S},
    "cg_shift": {"type": "cg_shift", "aft_in": 2.0, "start_s": START_S},
    "sensor_bias": {"type": "sensor_bias", "entry": 0, "value": 0.003, "start_s": START_S},
    "sensor_stuck": {"type": "sensor_stuck", "entry": 1, "start_s": START_S},
}
needs_native = pytest.mark.skipif(not jsbsim_native.available(),
                                  reason="JSBSim's C++ entry points are not usable here")


def _fly(name, failures, **overrides):
    scenario, _ = load_scenario(name, {"duration_s": 4.0, "failures": failures, **overrides})
    parts = assemble(scenario)
    return run_closed_loop(parts.plant, parts.controller, parts.command, scenario.duration_s), scenario


def _after(result, dt_s, column):
    k = int(round(START_S / dt_s))
    return result.column(column)[:k], result.column(column)[k:]


# ------------------------------------------------------------------ the keys
@pytest.mark.parametrize("failure, words", [
    ({"type": "engine_fire", "start_s": 1.0}, "failures"),
    ({"type": "surface_stuck", "start_s": 1.0, "stuck_at": 0.1}, "stuck_at"),
    ({"type": "effectiveness_loss", "fraction": 1.0, "start_s": 1.0}, "fraction"),
    ({"type": "effectiveness_loss", "fraction": -0.1, "start_s": 1.0}, "fraction"),
    ({"type": "sensor_stuck", "entry": 0, "start_s": 3.0}, "start_s"),
])
def test_a_bad_failure_is_refused_at_load_naming_its_key(failure, words):
    with pytest.raises(ScenarioError, match=words):
        load_scenario("flying_wing_600_baseline", {"duration_s": 3.0, "failures": [failure]})


def test_bench_run_exits_2_for_a_start_after_the_run(capsys):
    code = main(["run", "simple_augmented", "--set", "duration_s=1", "--no-plots", "--set",
                 "failures=[{type: sensor_bias, entry: 0, value: 0.1, start_s: 5}]"])
    assert code == 2
    assert "failures[0].start_s" in capsys.readouterr().err


@pytest.mark.parametrize("failure", ["surface_stuck", "cg_shift"])
def test_a_failure_the_plant_cannot_express_is_refused_naming_it(failure):
    """At validation (before any plant is built), and by the plant's own failure hooks for a
    plant built outside a scenario."""
    with pytest.raises(ScenarioError, match=rf"failures\[0\] \({failure}\): plant 'simple_true' has no"):
        load_scenario("simple_augmented", {"failures": [ONE_OF_EACH[failure]]})
    from bench.config.failures import FailuresSection
    from bench.sim.failure_effects import failure_effects
    from pydantic import TypeAdapter
    plant = assemble(load_scenario("simple_augmented")[0]).plant
    failures = TypeAdapter(FailuresSection).validate_python([ONE_OF_EACH[failure]])
    with pytest.raises(ScenarioError, match=rf"failures\[0\] \({failure}\): plant 'simple_true' has no"):
        failure_effects(plant, failures, hooks=None)


def test_a_sensor_entry_outside_the_measurement_is_refused():
    scenario, _ = load_scenario("flying_wing_600_baseline",
                                {"failures": [{"type": "sensor_stuck", "entry": 2, "start_s": 1.0}]})
    with pytest.raises(ScenarioError, match=r"failures\[0\] \(sensor_stuck\).entry"):
        assemble(scenario)


# ------------------------------------------------------------------ both loops alike
@needs_native
@pytest.mark.parametrize("failure", list(ONE_OF_EACH))
def test_the_compiled_loop_flies_each_failure_as_the_general_loop(failure):
    ref, got = _both("flying_wing_600_augmented", {"duration_s": 3.0, "failures": [ONE_OF_EACH[failure]]})
    _assert_same(ref, got)


@needs_native
def test_the_f16_flies_every_failure_at_once_alike_on_both_loops():
    failures = [{**f, "start_s": 0.5 + 0.3 * i} for i, f in enumerate(ONE_OF_EACH.values())
                if f["type"] != "surface_hardover"]
    ref, got = _both("f16_600_augmented", {"duration_s": 4.0, "failures": failures,
                                           "uncertainty.transport_delay_s": 0.005})
    _assert_same(ref, got)


@needs_native
def test_a_hardover_departs_on_the_same_row_on_both_loops():
    ref, got = _both("flying_wing_600_baseline", {"duration_s": 4.0,
                                                  "failures": [ONE_OF_EACH["surface_hardover"]]})
    assert ref.departed
    _assert_same(ref, got)


def test_the_polynomial_loop_flies_the_input_and_sensor_failures_alike():
    failures = [ONE_OF_EACH[k] for k in ("effectiveness_loss", "sensor_bias", "sensor_stuck")]
    ref, got = _both("simple_augmented", {"duration_s": 3.0, "failures": failures})
    _assert_same(ref, got)


# ------------------------------------------------------------------ what each does
@pytest.mark.parametrize("name, column", [("flying_wing_600_augmented", "elevon_pos_deg"),
                                          ("f16_600_augmented", "elevator_act_rad")])
def test_a_stuck_surface_holds_its_position_after_the_start(name, column):
    """... and u_applied, what the plant receives, is that held deviation (docs/log_format.md),
    not the command that goes on moving."""
    result, scenario = _fly(name, [ONE_OF_EACH["surface_stuck"]])
    before, after = _after(result, scenario.dt_s, column)
    assert np.ptp(before) > 1e-3                            # it was moving
    np.testing.assert_allclose(after, after[0], rtol=0, atol=1e-12)
    assert after[0] == pytest.approx(before[-1], abs=abs(np.diff(before)).max() * 1.01)
    _, applied = _after(result, scenario.dt_s, "u_applied")
    _, command = _after(result, scenario.dt_s, "u")
    np.testing.assert_allclose(applied[1:], applied[1], rtol=0, atol=1e-15)
    assert np.ptp(command) > 1e-3
    if "elevon_rate_deg_s" in result.columns:              # the rate the log shows is the surface's
        np.testing.assert_array_equal(_after(result, scenario.dt_s, "elevon_rate_deg_s")[1][1:], 0.0)


def test_a_hardover_reaches_its_stop_at_the_actuator_rate_limit():
    result, scenario = _fly("flying_wing_600_augmented", [ONE_OF_EACH["surface_hardover"]], **WIDE)
    limit_deg = scenario.plant.actuator.position_limit_deg
    rate_deg_s = scenario.plant.actuator.rate_limit_deg_s
    _, pos = _after(result, scenario.dt_s, "elevon_pos_deg")
    _, rate = _after(result, scenario.dt_s, "elevon_rate_deg_s")
    assert pos[-1] == pytest.approx(-limit_deg, abs=1e-9)     # on the lower stop
    assert rate.min() == pytest.approx(-rate_deg_s, rel=1e-9)  # never faster than the limit
    travel_s = (pos[0] + limit_deg) / rate_deg_s
    reached = np.argmax(pos <= -limit_deg + 1e-9) * scenario.dt_s
    assert travel_s <= reached <= travel_s + 0.1                # at the rate limit, less its rise


def test_an_effectiveness_loss_scales_what_the_plant_receives():
    result, scenario = _fly("flying_wing_600_augmented", [ONE_OF_EACH["effectiveness_loss"]])
    u_before, u_after = _after(result, scenario.dt_s, "elevon_cmd_dev_rad")   # the plant input u_p
    a_before, a_after = _after(result, scenario.dt_s, "u_applied")
    np.testing.assert_array_equal(a_before, u_before)
    np.testing.assert_allclose(a_after, 0.5 * u_after, rtol=1e-15, atol=0)


def test_an_effectiveness_loss_halves_the_moment_a_deflection_makes():
    """Pitching moment from a held elevon deviation, with and without the loss, at trim."""
    from bench.config.failures import EffectivenessLoss
    from bench.sim.uncertainty import UncertainPlant
    from bench.config.uncertainty import UncertaintyConfig
    scenario, _ = load_scenario("flying_wing_600_baseline", {"duration_s": 3.0})
    plant = assemble(scenario).plant
    moments = []
    for fraction in (0.0, 0.5):
        wrapped = UncertainPlant(plant, UncertaintyConfig(),
                                 (EffectivenessLoss(type="effectiveness_loss", fraction=fraction, start_s=0),))
        wrapped.reset()
        for event in wrapped.events(10):
            event.action()
        m0 = plant.fdm["moments/m-aero-lbsft"]
        for _ in range(40):                       # 0.1 s: the actuator settles, the airframe barely moves
            wrapped.step(np.array([math.radians(-1.0)]))
        moments.append(plant.fdm["moments/m-aero-lbsft"] - m0)
    assert moments[1] == pytest.approx(0.5 * moments[0], rel=0.03)


def test_a_cg_shift_changes_the_trim_pitching_moment_by_weight_times_distance():
    from bench.config.failures import CgShift
    from bench.sim.uncertainty import UncertainPlant
    from bench.config.uncertainty import UncertaintyConfig
    scenario, _ = load_scenario("flying_wing_600_baseline", {"duration_s": 3.0})
    plant = assemble(scenario).plant
    aft_in = 2.0
    wrapped = UncertainPlant(plant, UncertaintyConfig(),
                             (CgShift(type="cg_shift", aft_in=aft_in, start_s=0.0),))
    moments, cgs = [], []
    for shifted in (False, True):
        wrapped.reset()
        if shifted:
            for event in wrapped.events(10):
                event.action()
        wrapped.step(np.zeros(1))                 # one step: JSBSim recomputes the mass properties
        moments.append(plant.fdm["moments/m-total-lbsft"])
        cgs.append(plant.fdm["inertia/cg-x-in"])
    weight = plant.fdm["inertia/weight-lbs"]
    assert cgs[1] - cgs[0] == pytest.approx(aft_in, rel=1e-9)
    # aft CG: the lift (about the weight) acts further ahead of it, nose up
    assert moments[1] - moments[0] == pytest.approx(weight * aft_in / 12.0, rel=0.03)


def test_a_reset_undoes_the_failures():
    failures = [ONE_OF_EACH[k] for k in ("cg_shift", "surface_stuck")]
    scenario, _ = load_scenario("flying_wing_600_augmented", {"duration_s": 3.0, "failures": failures})
    parts = assemble(scenario)
    runs = [run_closed_loop(parts.plant, parts.controller, parts.command, 3.0).data for _ in range(2)]
    np.testing.assert_array_equal(runs[0], runs[1])


def test_a_sensor_bias_step_moves_the_measurement_not_the_logged_output():
    result, scenario = _fly("flying_wing_600_augmented", [ONE_OF_EACH["sensor_bias"]])
    y_before, y_after = _after(result, scenario.dt_s, "y")
    m_before, m_after = _after(result, scenario.dt_s, "x_meas_0")
    np.testing.assert_array_equal(m_before, y_before)
    np.testing.assert_allclose(m_after - y_after, 0.003, rtol=1e-9)


def test_a_stuck_sensor_holds_its_measurement():
    result, scenario = _fly("flying_wing_600_augmented", [ONE_OF_EACH["sensor_stuck"]])
    _, seen = _after(result, scenario.dt_s, "x_meas_1")
    _, q = _after(result, scenario.dt_s, "q_deg_s")
    np.testing.assert_array_equal(seen, seen[0])
    assert np.ptp(q) > 0.1                                 # while the true q moves


def test_the_summary_lists_the_failures_and_the_log_shows_when_they_start():
    failures = [ONE_OF_EACH["sensor_bias"], {**ONE_OF_EACH["cg_shift"], "start_s": 2.0}]
    outcome = run_scenario("flying_wing_600_augmented", {"duration_s": 3.0, "failures": failures},
                           plots=False)
    listed = outcome.summary["failures"]
    assert [(f["type"], f["start_s"]) for f in listed] == [("sensor_bias", START_S), ("cg_shift", 2.0)]
    active = outcome.frame["failures_active"].to_numpy()
    t = outcome.frame["time_s"].to_numpy()
    np.testing.assert_array_equal(active, (t >= START_S - 1e-9).astype(float) + (t >= 2.0 - 1e-9))


# ------------------------------------------------------------------ the shipped set
def test_the_shipped_failure_set_loads_and_every_case_validates():
    cases = load_failure_set(FAILURE_SET)
    assert len(cases) >= 6 and len({name for name, _ in cases}) == len(cases)
    for name, overrides in cases:
        for scenario_name in ("flying_wing_600_baseline", "f16_600_baseline"):
            scenario, _ = load_scenario(scenario_name, overrides)
            assert scenario.failures, name


def test_a_shipped_failure_set_is_found_by_its_name():
    assert load_failure_set("failures_600") == load_failure_set(FAILURE_SET)


def test_a_bad_failure_set_is_refused_naming_the_file_and_key(tmp_path):
    path = tmp_path / "set.yaml"
    path.write_text("cases:\n  stuck:\n    - {type: surface_stuck, start_s: 1, when: 2}\n")
    with pytest.raises(ScenarioError, match=r"set.yaml.*when"):
        load_failure_set(path)



def test_a_failure_case_without_a_failure_is_refused_naming_the_file_and_case(tmp_path):
    """An empty case would fly the scenario as it is and be judged with no failure start."""
    path = tmp_path / "set.yaml"
    path.write_text("cases: {a: []}\n")
    with pytest.raises(ScenarioError, match=r"set.yaml: key 'cases.a': no failure in the case"):
        load_failure_set(path)


# ------------------------------------------------------------------ the outcome
def _log(error_rad, departed=False):
    import pandas as pd
    t = np.arange(len(error_rad)) * 1.0
    frame = pd.DataFrame({"time_s": t, "y": np.asarray(error_rad, float), "y_model": np.zeros(len(t))})
    if departed:
        frame.loc[len(t) - 1, "y_model"] = np.nan      # the departure row: no controller signals
    summary = {"run": {"departed": departed, "departure_time_s": t[-1] if departed else None,
                       "departure_reason": "alpha" if departed else None}}
    return frame, summary


def test_the_outcome_recovers_within_a_quarter_of_the_amplitude_of_the_reference():
    from bench.studies.failure_outcome import failure_outcome
    frame, summary = _log([0.0, 0.0, 0.9, 0.3, 0.2, 0.1])
    kept = failure_outcome(frame, summary, start_s=2.0, window_start_s=4.0, amplitude=1.0,
                           reference_final_peak=0.0)
    assert (kept.peak_error, kept.final_window_peak_error, kept.recovered) == (0.9, 0.2, True)
    worse = failure_outcome(*_log([0.0, 0.0, 0.9, 0.3, 0.26, 0.1]), start_s=2.0, window_start_s=4.0,
                            amplitude=1.0)
    assert not worse.recovered
    assert failure_outcome(*_log([0.0, 0.0, 0.9, 0.3, 0.26, 0.1]), start_s=2.0, window_start_s=4.0,
                           amplitude=1.0, reference_final_peak=0.1).recovered


def test_a_departed_run_never_recovers_and_its_last_row_is_left_out():
    from bench.studies.failure_outcome import failure_outcome
    o = failure_outcome(*_log([0.0, 0.1, 0.2, 5.0], departed=True), start_s=0.0, window_start_s=0.0,
                        amplitude=10.0)
    assert o.departed and not o.recovered and o.peak_error == 0.2


@needs_native
def test_the_wing_flies_failures_and_every_uncertainty_at_once_alike_on_both_loops():
    from test_uncertain_compiled import ALL
    failures = [{**f, "start_s": 0.5 + 0.3 * i} for i, f in enumerate(ONE_OF_EACH.values())
                if f["type"] not in ("surface_hardover", "surface_stuck")]
    ref, got = _both("flying_wing_600_augmented", {"duration_s": 3.0, **ALL, "failures": failures})
    _assert_same(ref, got)


@pytest.mark.parametrize("name", ["flying_wing_600_baseline", "f16_600_baseline"])
def test_a_run_that_sinks_into_the_terrain_departs_as_such(name):
    """Trimmed 500 ft above the terrain the bench sets, the alpha vane reading 1 deg high sinks
    the aircraft: the run ends 100 ft above the ground, named for it (before, it flew on into
    the gear's ground reactions and was reported as the q spike they made), though the
    scenario's own altitude-loss bound is far away."""
    trim = "plant.altitude_ft" if name.startswith("flying_wing") else "plant.trim.altitude_ft"
    wide = ({"plant.departure.altitude_loss_max_ft": 1e6} if name.startswith("flying_wing")
            else {"plant.departure.altitude_loss.min": -1e6})
    result, _ = _fly(name, [{"type": "sensor_bias", "entry": 0, "value": math.radians(1.0), "start_s": 0.5}],
                     **{trim: TERRAIN_ELEVATION_FT + 500.0, "duration_s": 30.0, "command.start_s": 40.0,
                        **wide})
    assert result.departed
    assert result.departure_reason.startswith("flew into the terrain")
    altitude_ft = result.column("altitude_ft")
    assert altitude_ft[-1] <= TERRAIN_ELEVATION_FT + TERRAIN_CLEARANCE_FT < altitude_ft[-2]


def test_a_trim_within_the_terrain_clearance_is_refused(capsys):
    assert main(["trim", "--speed-fps", "600", "--altitude-ft",
                 f"{TERRAIN_ELEVATION_FT + 0.5 * TERRAIN_CLEARANCE_FT:g}"]) == 2
    assert "clearance: fly above" in capsys.readouterr().err
