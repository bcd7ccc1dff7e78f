"""A mapped stock JSBSim aircraft as a bench plant, and its linearisation (one property per test)."""

from __future__ import annotations

import copy
import math
import re

import numpy as np
import pytest
from pydantic import ValidationError

from bench.flight.build import build_plant
from bench.sim.linearize import LONGITUDINAL_STATES, fg_linearization, linearize
from bench.sim.plants.flying_wing import PROJECT_ROOT, flying_wing_plant
from bench.sim.plants.trim_tolerances import TRIM_TOL_QDOT_RAD_S2, TRIM_TOL_UDOT_FT_S2, TRIM_TOL_WDOT_FT_S2
from bench.sim.plants.jsbsim import BenchActuator, JSBSimPlant
from bench.errors import JSBSimMappingError, ScenarioError
from bench.config.jsbsim import (JSBSimPlantConfig, SecondOrderActuatorConfig,
                                        FirstOrderActuatorConfig)
from bench.config.scenario import load_yaml_mapping, validate

DT_S = 1.0 / 400.0
AIRCRAFT = PROJECT_ROOT / "scenarios" / "aircraft"


def mapping(name: str, speed_fps: float = 300.0, **changes) -> dict:
    """The shipped plant mapping ``scenarios/aircraft/<name>.yaml`` as a dict, trim speed set."""
    d = copy.deepcopy(load_yaml_mapping(AIRCRAFT / f"{name}.yaml")["plant"])
    d["trim"]["speed_fps"] = speed_fps
    d.update(changes)
    return d


def plant(name: str, speed_fps: float = 300.0) -> JSBSimPlant:
    return JSBSimPlant(JSBSimPlantConfig.model_validate(mapping(name, speed_fps)), DT_S)


@pytest.fixture(scope="module")
def f16_300():
    return plant("f16", 300.0)


@pytest.fixture(scope="module")
def f16_600():
    return plant("f16", 600.0)


# --------------------------------------------------------------------------- trim
@pytest.mark.parametrize("speed_fps, alpha_range_deg", [(300.0, (5.0, 15.0)), (600.0, (0.3, 4.0))])
def test_f16_trims_level_with_small_residuals(speed_fps, alpha_range_deg):
    info = plant("f16", speed_fps).info()
    r = info["trim_residuals"]
    assert abs(r["udot_ft_s2"]) < TRIM_TOL_UDOT_FT_S2 and abs(r["wdot_ft_s2"]) < TRIM_TOL_WDOT_FT_S2
    assert abs(r["qdot_rad_s2"]) < TRIM_TOL_QDOT_RAD_S2
    assert alpha_range_deg[0] < info["alpha_trim_deg"] < alpha_range_deg[1]
    assert info["theta_trim_deg"] == pytest.approx(info["alpha_trim_deg"], abs=1e-6)  # gamma = 0
    assert 0.05 < info["throttle_trim"] < 0.95
    # JSBSim's trim answer sits in the model's trim input; the bench's command property is untouched.
    assert info["controls_trim"]["elevator"]["property_value"] == 0.0
    assert info["pitch_trim_cmd_norm"] != 0.0


def test_non_rotating_planet_body_rates_equal_inertial_rates(f16_300):
    f = f16_300.fdm
    for axis in "pqr":
        assert f[f"velocities/{axis}-rad_sec"] - f[f"velocities/{axis}i-rad_sec"] == 0.0


# --------------------------------------------------------------------------- flying
@pytest.mark.parametrize("name", ["f16", "a4"])
def test_zero_deviation_holds_the_trimmed_surface_and_alpha_for_2_s(name):
    p = plant(name, 300.0)
    u = np.zeros(1)
    alpha_dev = 0.0
    for _ in range(int(2.0 / DT_S)):
        x = p.step(u)
        alpha_dev = max(alpha_dev, abs(x[0]))
        assert p.position(0) == p.control_trims[0]     # the surface does not move at all
    assert math.degrees(alpha_dev) < 1e-3


def test_reset_is_bitwise_repeatable_after_flying_and_after_linearising():
    p = plant("f16", 300.0)
    trim = lambda: (p.alpha_trim_rad, p.control_trims, p.throttle_trim, p.state_trims)  # noqa: E731
    as_built = trim()
    first = np.array([p.step(np.array([0.01])).copy() for _ in range(200)])
    assert abs(p.output()[0]) > 1e-4  # it moved
    p.reset()
    assert trim() == as_built
    np.testing.assert_array_equal([p.step(np.array([0.01])).copy() for _ in range(200)], first)
    linearize(p)
    assert trim() == as_built


def test_trimmed_flight_stays_in_the_plane_of_symmetry_for_20_s(f16_600):
    p = f16_600
    p.reset()
    u = np.zeros(1)
    beta_max = phi_max = 0.0
    beta, phi = p.node["beta_rad"].get_double_value, p.node["phi_rad"].get_double_value
    for _ in range(int(20.0 / DT_S)):
        p.step(u)
        beta_max = max(beta_max, abs(beta()))
        phi_max = max(phi_max, abs(phi()))
    assert math.degrees(beta_max) < 1e-6 and math.degrees(phi_max) < 1e-6
    assert p.departure() is None


def test_a_directory_model_flies_exactly_like_the_flying_wing_s_mapping():
    limit = math.radians(30.0)
    cfg = JSBSimPlantConfig.model_validate({
        "type": "jsbsim", "model": str(PROJECT_ROOT / "aircraft" / "flying_wing"),
        "trim": {"speed_fps": 300.0, "altitude_ft": 5000.0},
        "set_before_trim": {"fcs/elevon-dev-rad": 0.0, "fcs/elevon-rate-rad_sec": 0.0},
        "controls": {"elevon": {"unit": "rad", "property": "fcs/elevon-cmd-dev-rad", "scale": 1.0,
                                "position": {"property": "fcs/elevon-pos-rad"}, "limits": [-limit, limit]}},
        "states": {"alpha_rad": {"property": "aero/alpha-rad"}, "q_rad_s": {"property": "velocities/q-rad_sec"}},
        "outputs": {"alpha": {"of": {"alpha_rad": 1.0}, "label": "alpha - alpha_trim [rad]"}}})
    mapped, dedicated = build_plant(cfg, DT_S), flying_wing_plant(DT_S, 300.0, 5000.0)
    dedicated.reset()   # its second trim: the one every later reset lands on (JSBSimPlant.reload)
    for k in range(800):
        u = np.array([0.02 * math.sin(0.01 * k)])
        np.testing.assert_array_equal(mapped.step(u), dedicated.step(u))


def test_console_stays_quiet(capfd):
    p = plant("a4", 300.0)
    p.reset()
    out, err = capfd.readouterr()
    assert out == "" and err == ""


# --------------------------------------------------------------------------- errors
def test_unknown_property_stops_naming_the_key_and_the_property():
    d = mapping("f16")
    d["states"]["alpha_rad"] = {"property": "aero/alpha-radians"}
    with pytest.raises(JSBSimMappingError, match=r"plant\.states\.alpha_rad\.property: 'aero/alpha-radians'"):
        JSBSimPlant(JSBSimPlantConfig.model_validate(d), DT_S)


def test_unknown_model_name_stops_listing_the_stock_models():
    with pytest.raises(ValidationError, match=r"model 'F-16'.*it has: .*\bf16\b"):
        JSBSimPlantConfig.model_validate(mapping("f16", model="F-16"))


def test_unknown_model_name_in_a_scenario_is_a_scenario_error_on_plant_model():
    data = {"plant": mapping("f16", model="f17"), "controller": {"type": "alpha_autopilot"},
            "command": {"type": "square_wave", "amplitude": 0.01}, "duration_s": 1.0, "dt_s": DT_S}
    with pytest.raises(ScenarioError, match=r"key 'plant\.model'.*'f17'"):
        validate(data, "s.yaml")


def _scenario_with_model(model: str) -> dict:
    return {"plant": mapping("f16", model=model), "controller": {"type": "alpha_autopilot"},
            "command": {"type": "square_wave", "amplitude": 0.01}, "duration_s": 1.0, "dt_s": DT_S}


def test_a_relative_model_directory_is_taken_beside_the_scenario_file(tmp_path, monkeypatch):
    project = tmp_path / "project"
    project.mkdir()
    (project / "flying_wing").symlink_to(PROJECT_ROOT / "aircraft" / "flying_wing")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)        # no flying_wing/ here: the working directory is not used
    for written in ("./flying_wing", "flying_wing"):
        scenario = validate(_scenario_with_model(written), "s.yaml", scenario_file=project / "s.yaml")
        assert scenario.plant.model == str((project / "flying_wing").resolve())


def test_a_relative_model_directory_missing_beside_the_scenario_names_where_it_looked(tmp_path):
    with pytest.raises(ScenarioError, match=r"plant\.model.*no JSBSim model file .*project/mywing/mywing\.xml"):
        validate(_scenario_with_model("./mywing"), "s.yaml", scenario_file=tmp_path / "project" / "s.yaml")


def _model_dir(tmp_path, name: str, xml: str):
    """A user's model directory ``name/name.xml`` holding ``xml`` (the wing's engines beside it)."""
    import shutil
    d = tmp_path / name
    shutil.copytree(PROJECT_ROOT / "aircraft" / "flying_wing" / "Engines", d / "Engines")
    (d / f"{name}.xml").write_text(xml)
    return d


def test_a_model_jsbsim_refuses_says_jsbsim_s_reason(tmp_path):
    """No <ground_reactions> (JSBSim will not load such a model): the message carries the
    reason JSBSim logged, not only 'could not load'."""
    import re
    from bench.sim.plants.jsbsim import load_fdm
    wing = (PROJECT_ROOT / "aircraft" / "flying_wing" / "flying_wing.xml").read_text()
    d = _model_dir(tmp_path, "nogear", re.sub(r"<ground_reactions>.*?</ground_reactions>", "", wing, flags=re.S))
    with pytest.raises(JSBSimMappingError, match=r"could not load .*nogear: No ground_reactions element"):
        load_fdm(str(d), DT_S)


def test_a_model_file_that_is_not_xml_is_a_mapping_error_naming_the_line(tmp_path):
    from bench.sim.plants.jsbsim import load_fdm
    d = _model_dir(tmp_path, "broken", "<fdm_config name='broken'\n")
    with pytest.raises(JSBSimMappingError, match=r"could not load .*broken\.xml: line \d+ XML parse error"):
        load_fdm(str(d), DT_S)


def test_the_summary_names_a_shipped_model_the_same_on_every_machine():
    info = flying_wing_plant(DT_S, 300.0, 5000.0).info()
    assert info["model"] == "aircraft/flying_wing"
    assert info["mapping"]["model"] == "aircraft/flying_wing"
    assert plant("f16").info()["model"] == "f16"


# --------------------------------------------------------------------------- bench actuator
RATE = 1.0          # rad/s
TRAVEL = (-0.2, 0.1)  # deviation coordinates


def _slew(cfg, command, seconds):
    act = BenchActuator(cfg, DT_S)
    act.set_travel(*TRAVEL)
    return np.array([0.0] + [act.step(command) for _ in range(int(seconds / DT_S))])


@pytest.mark.parametrize("cfg", [
    SecondOrderActuatorConfig(type="second_order", wn_rad_s=50.0, zeta=0.7, rate_limit_per_s=RATE),
    FirstOrderActuatorConfig(type="first_order", time_constant_s=0.02, rate_limit_per_s=RATE)])
def test_bench_actuator_honours_its_rate_and_position_limit(cfg):
    e = _slew(cfg, 5.0, 0.5)                       # command far past the travel
    assert np.max(np.diff(e)) / DT_S == pytest.approx(RATE, rel=1e-9)   # slews at the limit, not faster
    assert np.max(e) <= TRAVEL[1]                  # never beyond the stop ...
    assert e[-1] == pytest.approx(TRAVEL[1], abs=1e-6)   # ... and settles on it
    back = BenchActuator(cfg, DT_S)                # no wind-up: a reversed command leaves the stop at once
    back.set_travel(*TRAVEL)
    for _ in range(200):
        back.step(5.0)
    on_stop = back.e
    back.step(-5.0)
    back.step(-5.0)
    assert back.e < on_stop


def test_bench_actuator_small_step_is_the_linear_second_order_response():
    import scipy.signal as ss
    wn, z = 50.0, 0.7
    cfg = SecondOrderActuatorConfig(type="second_order", wn_rad_s=wn, zeta=z, rate_limit_per_s=RATE)
    step = 1e-3                                    # peak rate ~ 0.46 wn step = 0.02 rad/s << RATE
    e = _slew(cfg, step, 0.3)
    _, y = ss.step(([wn * wn], [1, 2 * z * wn, wn * wn]), T=np.arange(len(e)) * DT_S)
    np.testing.assert_allclose(e / step, y, atol=1e-9)   # exact zero-order-hold discretisation


def test_f16_surface_respects_the_mapped_travel_and_rate(f16_300):
    p = f16_300
    p.reset()
    rate = p.config.controls["elevator"].actuator.rate_limit_per_s
    hi = p.config.controls["elevator"].limits[1]
    pos = [p.position(0)]
    for _ in range(int(1.0 / DT_S)):
        p.step(np.array([1.0]))                    # full nose-down far past the travel
        pos.append(p.position(0))
    pos = np.array(pos)
    assert np.max(np.abs(np.diff(pos))) / DT_S <= rate * (1 + 1e-9)
    assert np.max(pos) <= hi + 1e-12 and pos[-1] == pytest.approx(hi, abs=1e-9)


# --------------------------------------------------------------------------- linearisation
def test_linearisation_matches_jsbsims_fglinearization_on_the_f16(f16_300):
    p = f16_300
    model = linearize(p)
    A_fg, B_fg, u_names = fg_linearization(p)
    assert p.fdm.get_delta_t() == DT_S               # FGLinearization's dt = 0 undone
    assert model.state_names == LONGITUDINAL_STATES
    # Both are finite differences with different steps: agree to 1e-4 of each column's largest
    # entry (the altitude column, density gradients of order 1e-6, is where the steps show).
    scale = np.abs(A_fg).max(axis=0)
    np.testing.assert_allclose(model.A / scale, A_fg / scale, atol=1e-4)
    sp = (slice(1, 3), slice(1, 3))                   # the short-period block [alpha, q] is tighter
    np.testing.assert_allclose(model.A[sp], A_fg[sp], rtol=1e-5)
    # FGLinearization's input is the normalised stick; the surface moves 0.436 rad per norm.
    de = B_fg[:, u_names.index("DeCmd")]
    np.testing.assert_allclose(model.B[:, 0] * 0.436, de, rtol=1e-4, atol=1e-9)


@pytest.mark.parametrize("name", ["f16", "a4"])
def test_m_delta_grows_with_dynamic_pressure_times_a_compressibility_factor(name):
    """Between 300 and 600 ft/s at one altitude only qbar (x4) and Mach (0.27 -> 0.55) change. With
    derivatives per rad of surface, M_delta / qbar may change only by a Mach effect no larger than the
    Prandtl-Glauert factor of linear subsonic theory either way (~15 % here)."""
    sp, info = {}, {}
    for v in (300.0, 600.0):
        p = plant(name, v)
        m = linearize(p)
        sp[v], info[v] = m.short_period_derivatives(), m.trim
    qbar_ratio = info[600.0]["qbar_psf"] / info[300.0]["qbar_psf"]
    pg = math.sqrt(1 - info[300.0]["mach"] ** 2) / math.sqrt(1 - info[600.0]["mach"] ** 2)
    ratio = sp[600.0].m_delta_per_s2 / sp[300.0].m_delta_per_s2
    assert qbar_ratio == pytest.approx(4.0, rel=1e-3)
    assert qbar_ratio / pg <= ratio <= qbar_ratio * pg


def test_short_period_block_is_the_state_space_of_the_mapped_states(f16_300):
    model = linearize(f16_300)
    red = model.reduced()
    sp = model.short_period_derivatives()
    assert red.state_names == ("alpha_rad", "q_rad_s")
    np.testing.assert_array_equal(red.A[:, 0], sp.A[:, 0])
    np.testing.assert_array_equal(red.B, sp.B)
    np.testing.assert_array_equal(red.C, [[1.0, 0.0]])
    sys = red.state_space()
    assert sys.nstates == 2 and sys.ninputs == 1 and sys.noutputs == 1


def test_a_scenario_extends_the_shipped_mapping_and_overrides_reach_its_keys(tmp_path):
    from bench.config.scenario import load_scenario
    path = tmp_path / "f16_600.yaml"
    path.write_text(f"extends: {AIRCRAFT / 'f16.yaml'}\n"
                    "plant: {trim: {speed_fps: 600.0}}\n"
                    "controller: {type: alpha_autopilot}\n"
                    "command: {type: square_wave, amplitude: 0.01}\n"
                    "duration_s: 1.0\ndt_s: 0.0025\n")
    scenario, _ = load_scenario(path, ["plant.controls.elevator.actuator.wn_rad_s=30"])
    assert scenario.plant.trim.speed_fps == 600.0 and scenario.plant.trim.altitude_ft == 5000.0
    assert scenario.plant.controls["elevator"].actuator.wn_rad_s == 30.0
    assert scenario.plant.set_before_trim == {"fcs/fbw-override": 1.0}


def test_a_mapped_control_reports_its_actuator_metrics_from_the_log():
    """The F-16's elevator driven hard over: the summary's time on the stop and on the rate
    limit count the log's rows there, and its peak position is the stop, as the flying wing's
    elevon metrics do (these were missing for every mapped aircraft)."""
    from bench.flight.experiment import run_scenario
    out = run_scenario("f16_600_baseline", {"duration_s": 6.0, "failures": [
        {"type": "surface_hardover", "direction": "negative", "start_s": 3.0}]}, plots=False)
    m, f = out.summary["metrics"], out.frame
    elevator = f.attrs["metadata"]["plant"]["mapping"]["controls"]["elevator"]
    (lo, hi), rate_limit = elevator["limits"], elevator["actuator"]["rate_limit_per_s"]
    dt_s = f["time_s"].iloc[1]
    assert m["peak_elevator_pos_rad"] == pytest.approx(-lo, abs=1e-9)       # on the lower stop
    on_stop = (f["elevator_pos_rad"] <= lo + 0.005 * (hi - lo)).sum() * dt_s
    assert m["time_on_position_limit_s"] == pytest.approx(on_stop) and on_stop > 0.1
    on_rate = (f["elevator_act_rate_rad_s"].abs() >= 0.995 * rate_limit).sum() * dt_s
    assert m["time_on_rate_limit_s"] == pytest.approx(on_rate) and on_rate > 0


def test_a_model_without_an_engine_is_named_as_such_when_its_trim_fails(tmp_path, capsys):
    """The stock SGS glider: JSBSim's trim only says it did not converge on udot."""
    from bench.cli import main
    path = tmp_path / "sgs.yaml"
    path.write_text("plant:\n  type: jsbsim\n  model: SGS\n  trim: {speed_fps: 100.0, altitude_ft: 5000.0}\n"
                    "  controls:\n    elevator: {unit: rad, property: fcs/elevator-cmd-norm, scale: 3.0,\n"
                    "               position: {property: fcs/elevator-pos-rad}, limits: [-0.3, 0.3]}\n"
                    "  states:\n    alpha_rad: {property: aero/alpha-rad}\n"
                    "    q_rad_s: {property: velocities/q-rad_sec}\n"
                    "  outputs:\n    alpha: {of: {alpha_rad: 1.0}, label: 'alpha - alpha_trim [rad]'}\n")
    assert main(["trim", "--scenario", str(path)]) == 2
    assert "the model has no engine" in capsys.readouterr().err



@pytest.mark.parametrize("key, value, blamed", [("scale", -1.0, "scale (-1)"), ("position", None, "scale (1)")])
def test_a_reversed_command_through_a_model_actuator_is_refused(key, value, blamed):
    """The wing's own mapping with its command (or its position read back) reversed.  The
    derivatives are written through the model actuator's ``deviation``, so they looked right
    and the loop, which commands through the actuator, departed within 4 s: the command's gain
    is measured with the actuator made ideal through its ``bypass``."""
    from bench.config.flying_wing import FlyingWingPlantConfig
    from bench.sim.linearize import linearize_at
    from bench.sim.plants.flying_wing import flying_wing_mapping
    d = flying_wing_mapping(FlyingWingPlantConfig(type="flying_wing", speed_fps=300.0,
                                                  altitude_ft=5000.0)).model_dump()
    elevon = d["controls"]["elevon"]
    elevon[key] = value if value is not None else {"property": "fcs/elevon-pos-rad", "scale": -1.0}
    with pytest.raises(JSBSimMappingError, match=rf"plant\.controls\.elevon\.{re.escape(blamed)}: a command moves "
                       r"plant\.controls\.elevon\.position \('fcs/elevon-pos-rad'\) by -1 times itself at trim "
                       r"with the model's actuator made ideal .*the sign is reversed"):
        linearize_at(JSBSimPlantConfig.model_validate(d))
