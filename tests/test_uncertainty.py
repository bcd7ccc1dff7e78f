"""Uncertainty keys: neutral values change nothing; each effect does what it says (one per test)."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from bench.flight.build import assemble
from bench.cli import main
from bench.flight.experiment import run_scenario
from bench.sim.linearize import LINEARIZE_DT_S, linearize
from bench.sim.plants.flying_wing import flying_wing_plant
from bench.config.flying_wing import AERO_SCALE_PROPERTIES, AeroScaleConfig
from bench.sim.runner import run_closed_loop
from bench.errors import ScenarioError
from bench.config.scenario import load_scenario
from bench.sim.uncertainty import UncertainPlant
from bench.config.uncertainty import UncertaintyConfig

ROOT = Path(__file__).resolve().parents[1]
SIMPLE = {"duration_s": 10.0}
FLIGHT = {"duration_s": 20.0}

#: Every uncertainty key written out at its neutral value.
NEUTRAL_UNCERTAINTY = {
    "uncertainty.transport_delay_s": 0.0, "uncertainty.input_gain": 1.0,
    "uncertainty.sensor.noise_std": [0.0, 0.0], "uncertainty.sensor.bias": [0.0, 0.0],
    "uncertainty.sensor.seed": 7,
    "uncertainty.turbulence.severity": 0, "uncertainty.turbulence.windspeed_at_20ft_fps": 0.0,
    "uncertainty.turbulence.seed": 7,
    "uncertainty.gust.magnitude_fps": 0.0, "uncertainty.gust.start_s": 3.0,
}
NEUTRAL_AERO = {f"plant.aero_scale.{k}": 1.0 for k in AERO_SCALE_PROPERTIES}


def _frame(name, overrides):
    return run_scenario(name, overrides, plots=False).frame


def _generator():
    spec = importlib.util.spec_from_file_location("make_fw", ROOT / "data/aero/make_flying_wing.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    return gen


# ------------------------------------------------------------------- neutral = today
def test_neutral_uncertainty_keys_leave_the_simple_example_log_unchanged():
    base = _frame("simple_augmented", SIMPLE)
    neutral = {**SIMPLE, **{k: v for k, v in NEUTRAL_UNCERTAINTY.items()
                            if not k.startswith(("uncertainty.turbulence", "uncertainty.gust"))}}
    pd.testing.assert_frame_equal(_frame("simple_augmented", neutral), base, check_exact=True)


def test_neutral_uncertainty_and_aero_keys_leave_a_flight_log_unchanged():
    base = _frame("flying_wing_600_augmented", FLIGHT)
    neutral = {**FLIGHT, **NEUTRAL_UNCERTAINTY, **NEUTRAL_AERO}
    pd.testing.assert_frame_equal(_frame("flying_wing_600_augmented", neutral), base, check_exact=True)


@pytest.mark.parametrize("name, overrides", [("simple_augmented", SIMPLE),
                                             ("flying_wing_300_augmented", FLIGHT)])
def test_a_neutral_wrapper_passes_every_value_through(name, overrides):
    scenario, _ = load_scenario(name, overrides)
    plain = assemble(scenario)
    ref = run_closed_loop(plain.plant, plain.controller, plain.command, scenario.duration_s)
    parts = assemble(scenario)
    wrapped = UncertainPlant(parts.plant, UncertaintyConfig())
    got = run_closed_loop(wrapped, parts.controller, parts.command, scenario.duration_s)
    assert got.columns == ref.columns
    np.testing.assert_array_equal(got.data, ref.data)


# ------------------------------------------------------------------------ the delay
def test_transport_delay_holds_the_command_of_n_steps_before():
    n = 7
    frame = _frame("simple_augmented", {**SIMPLE, "uncertainty.transport_delay_s": n * 0.001})
    u, held = frame["u"].to_numpy(), frame["u_applied"].to_numpy()
    np.testing.assert_array_equal(held[:n], 0.0)          # the trim input before the first command
    np.testing.assert_array_equal(held[n:], u[:-n])


def test_the_input_gain_multiplies_what_the_plant_receives_after_the_delay():
    n, gain = 3, 1.7
    frame = _frame("simple_augmented", {**SIMPLE, "uncertainty.transport_delay_s": n * 0.001,
                                        "uncertainty.input_gain": gain})
    u, held = frame["u"].to_numpy(), frame["u_applied"].to_numpy()
    np.testing.assert_array_equal(held[:n], 0.0)
    np.testing.assert_allclose(held[n:], gain * u[:-n], rtol=1e-15)


def test_a_mapped_aircraft_flies_with_uncertainty():
    """The wrapper passes the true plant's ``config`` through (the F-16 mapping's builder reads
    it), and the gain multiplies the plant input: row 1's input is computed from the same state
    in both runs (row 0 holds the trim input 0), so only the gain tells them apart."""
    short = {"duration_s": 0.1}
    plain = _frame("f16_600_baseline", short)
    gained = _frame("f16_600_baseline", {**short, "uncertainty.input_gain": 1.5})
    assert plain["elevon_cmd_dev_rad"].iloc[1] != 0.0
    assert gained["u_applied"].iloc[1] == pytest.approx(1.5 * plain["elevon_cmd_dev_rad"].iloc[1], rel=1e-12)


def test_a_delay_that_is_a_float_multiple_of_dt_is_accepted():
    scenario, _ = load_scenario("flying_wing_600_baseline", {"uncertainty.transport_delay_s": 0.0075})
    assert scenario.uncertainty.delay_steps(scenario.dt_s) == 3   # 3 x 0.0025 is not 0.0075 exactly


# ----------------------------------------------------------------------- the sensor
def _sensor(seed, bias=(0.0, 0.0)):
    return _frame("simple_augmented", {**SIMPLE, "uncertainty.sensor.noise_std": [0.01, 0.02],
                                       "uncertainty.sensor.bias": list(bias),
                                       "uncertainty.sensor.seed": seed})


def test_sensor_noise_is_the_same_for_the_same_seed():
    pd.testing.assert_frame_equal(_sensor(3), _sensor(3), check_exact=True)


def test_sensor_noise_differs_between_seeds():
    assert not np.array_equal(_sensor(3)["x_meas_0"], _sensor(4)["x_meas_0"])


def test_sensor_noise_has_the_stated_standard_deviation():
    f = _sensor(5)
    for i, std in enumerate((0.01, 0.02)):
        noise = (f[f"x_meas_{i}"] - f[f"x{i + 1}"]).to_numpy()
        # sample std of N Gaussian draws: relative standard error 1/sqrt(2N); allow 5 of them
        assert abs(noise.std() / std - 1) < 5 / math.sqrt(2 * noise.size)


def test_sensor_bias_offsets_the_measurement_not_the_logged_output():
    f = _frame("simple_augmented", {**SIMPLE, "uncertainty.sensor.bias": [0.1, 0.0]})
    np.testing.assert_allclose(f["x_meas_0"] - f["x1"], 0.1, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(f["y"], f["x1"])        # y is the true position


# ------------------------------------------------------------------ winds (JSBSim)
def _turbulent(seed):
    return _frame("flying_wing_600_baseline", {"duration_s": 10.0, "uncertainty.turbulence.severity": 3,
                                               "uncertainty.turbulence.seed": seed})


def test_turbulence_is_the_same_for_the_same_seed():
    pd.testing.assert_frame_equal(_turbulent(1), _turbulent(1), check_exact=True)


def test_turbulence_differs_between_seeds_and_moves_the_aircraft():
    a, b = _turbulent(1), _turbulent(2)
    assert not np.array_equal(a["wind_down_fps"], b["wind_down_fps"])
    assert a["wind_down_fps"].abs().max() > 1.0            # light turbulence at 5000 ft: ~7 ft/s rms


def test_a_second_run_on_the_same_plant_repeats_turbulence_gust_and_noise():
    scenario, _ = load_scenario("flying_wing_600_augmented", {
        "duration_s": 4.0, "uncertainty.turbulence.severity": 3, "uncertainty.gust.magnitude_fps": 10.0,
        "uncertainty.gust.start_s": 1.0, "uncertainty.sensor.noise_std": [0.001, 0.001],
        "uncertainty.transport_delay_s": 0.005})
    p = assemble(scenario)
    first = run_closed_loop(p.plant, p.controller, p.command, scenario.duration_s)
    again = run_closed_loop(p.plant, p.controller, p.command, scenario.duration_s)
    np.testing.assert_array_equal(again.data, first.data)   # JSBSim's winds re-initialised at reset


def test_the_gust_is_an_updraft_of_its_magnitude_after_its_start():
    f = _frame("flying_wing_600_baseline", {"duration_s": 6.0, "uncertainty.gust.magnitude_fps": 20.0,
                                            "uncertainty.gust.start_s": 2.0})
    w, t = f["wind_down_fps"].to_numpy(), f["time_s"].to_numpy()
    assert np.all(np.abs(w[t < 2.0]) < 1e-9)                # calm (to rounding) before it
    assert w.min() == pytest.approx(-20.0, rel=1e-9)        # local frame, direction (0, 0, -1): up


# --------------------------------------------------------------- aero scale factors
@pytest.fixture(scope="module")
def nominal600():
    return linearize(flying_wing_plant(LINEARIZE_DT_S, 600.0, 5000.0)).short_period_derivatives()


def _linearised(**scale):
    return linearize(flying_wing_plant(LINEARIZE_DT_S, 600.0, 5000.0,
                                       aero_scale=AeroScaleConfig(**scale))).short_period_derivatives()


@pytest.mark.parametrize("key, derivative", [("cm_q", "m_q_per_s"), ("cm_delta", "m_delta_per_s2"),
                                             ("cm_alpha", "m_alpha_per_s2"),
                                             ("cl_alpha", "z_alpha_over_u0_per_s")])
def test_an_aero_scale_factor_scales_its_derivative(nominal600, key, derivative):
    scaled = _linearised(**{key: 0.6})
    # 1 %: the derivative is taken at the re-trimmed point, and Z_alpha also holds the drag term
    assert getattr(scaled, derivative) / getattr(nominal600, derivative) == pytest.approx(0.6, rel=0.01)


def test_the_cd0_scale_adds_its_drag_to_the_trim_thrust():
    nominal = flying_wing_plant(LINEARIZE_DT_S, 600.0, 5000.0)
    draggy = flying_wing_plant(LINEARIZE_DT_S, 600.0, 5000.0, aero_scale=AeroScaleConfig(cd0=1.5))
    extra_drag_lbs = 0.5 * _generator().CD0 * nominal.trim_qbar_psf * _generator().S_FT2
    assert draggy.trim_thrust_lbs - nominal.trim_thrust_lbs == pytest.approx(extra_drag_lbs, rel=0.02)


# ---------------------------------------------------------------------- bad values
@pytest.mark.parametrize("key, value, expect", [
    ("uncertainty.transport_delay_s", -0.01, "uncertainty.transport_delay_s"),
    ("uncertainty.transport_delay_s", float("nan"), "uncertainty.transport_delay_s"),
    ("uncertainty.transport_delay_s", 0.001, "not a whole number of steps"),
    ("plant.aero_scale.cm_alpha", 0.0, "plant.aero_scale.cm_alpha"),
    ("plant.aero_scale.cd0", -1.0, "plant.aero_scale.cd0"),
    ("plant.aero_scale.cm_q", float("nan"), "plant.aero_scale.cm_q"),
    ("uncertainty.sensor.noise_std", [0.1, -0.1], "uncertainty.sensor.noise_std"),
    ("uncertainty.input_gain", 0.0, "uncertainty.input_gain"),
    ("uncertainty.input_gain", float("inf"), "uncertainty.input_gain"),
    ("uncertainty.turbulence.severity", 8, "uncertainty.turbulence.severity"),
])
def test_bad_uncertainty_values_stop_with_a_message_naming_the_key(key, value, expect):
    with pytest.raises(ScenarioError, match=expect.replace(".", r"\.")):
        load_scenario("flying_wing_600_augmented", {key: value})


def test_turbulence_on_the_simple_plant_is_refused_at_validation():
    with pytest.raises(ScenarioError, match=r"uncertainty\.turbulence: needs a JSBSim plant"):
        load_scenario("simple_augmented", {"uncertainty.turbulence.severity": 3})


def test_a_noise_of_the_wrong_length_stops_the_run_with_exit_2(tmp_path, capsys):
    code = main(["run", "simple_augmented", "--no-plots", "--out", str(tmp_path),
                 "--set", "uncertainty.sensor.noise_std=[0.1, 0.1, 0.1]"])
    assert code == 2
    assert "uncertainty.sensor.noise_std" in capsys.readouterr().err
