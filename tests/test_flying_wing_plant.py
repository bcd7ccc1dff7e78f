"""Physical properties of the JSBSim flying wing and its bench plant (one property per test)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.signal as ss

from bench.errors import TrimError
from bench.sim.plants.flying_wing import flying_wing_plant
from bench.flight.build import build_plant
from bench.config.flying_wing import FlyingWingPlantConfig
from bench.config.flying_wing import ActuatorConfig

DT_S = 1.0 / 400.0
ALT_FT = 5000.0


@pytest.fixture(scope="module")
def plant300():
    return flying_wing_plant(DT_S, 300.0, ALT_FT)


@pytest.fixture(scope="module")
def plant600():
    return flying_wing_plant(DT_S, 600.0, ALT_FT)


@pytest.mark.parametrize("speed_fps, alpha_range_deg", [(300.0, (3.0, 10.0)), (600.0, (0.3, 3.0))])
def test_trim_converges_with_small_residuals_and_plausible_controls(speed_fps, alpha_range_deg):
    p = flying_wing_plant(DT_S, speed_fps, ALT_FT)
    info = p.info()
    assert alpha_range_deg[0] < info["alpha_trim_deg"] < alpha_range_deg[1]
    assert abs(math.degrees(info["controls_trim"]["elevon"]["value"])) < 5.0          # a few degrees of a 30-deg travel
    assert 0.1 < info["throttle_trim"] < 0.9           # neither idle nor full thrust
    assert info["theta_trim_deg"] == pytest.approx(info["alpha_trim_deg"], abs=1e-6)  # level


@pytest.mark.parametrize("speed_fps", [300.0, 600.0])
def test_the_trim_is_an_equilibrium_in_flight(speed_fps):
    """Independently of the trim routine's own residual check: flown for 1 s with the elevon
    held at trim, the wing stays put. A qdot residual below JSBSim's 1e-4 rad/s^2 tolerance
    can build at most 1e-4 rad/s of q in 1 s and ~5e-5 rad of alpha; a non-trim (say 0.1 deg
    of elevon off, M_delta ~ -7 /s^2) would build ~1e-2 rad/s."""
    p = flying_wing_plant(DT_S, speed_fps, ALT_FT)
    p.reset()
    for _ in range(int(1.0 / DT_S)):
        p.step(np.zeros(1))
    alpha_dev = float(p.output()[0])
    q = float(p.fdm["velocities/q-rad_sec"])
    assert abs(q) < 2e-4 and abs(alpha_dev) < 1e-4


def test_trim_outside_envelope_raises_clear_error():
    with pytest.raises(TrimError, match=r"V = 100 ft/s, h = 5000 ft.*wdot"):
        flying_wing_plant(DT_S, 100.0, ALT_FT)


def _generator():
    import importlib.util
    from pathlib import Path
    path = Path(__file__).resolve().parents[1] / "data/aero/make_flying_wing.py"
    spec = importlib.util.spec_from_file_location("make_fw", path)
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    return gen


_GEN = _generator()
#: The wing's largest lift coefficient at low Mach, from the generator of its CL table
CL_MAX = max(_GEN.cl(math.radians(a), 0.3) for a in _GEN.ALPHA_DEG)


def _cl_needed(plant) -> float:
    """The lift coefficient level flight needs, from the weight, wing area and dynamic pressure."""
    fdm = plant.fdm
    return fdm["inertia/weight-lbs"] / (fdm["aero/qbar-psf"] * fdm["metrics/Sw-sqft"])


@pytest.mark.parametrize("speed_fps, altitude_ft", [(300.0, 20000.0), (300.0, 25000.0), (230.0, 5000.0),
                                                   (250.0, 15000.0)])
def test_a_level_flight_below_cl_max_trims(speed_fps, altitude_ft):
    """Where level flight needs less lift than the wing's CL max, JSBSim's trim finds it: the
    alpha it searches ends at CL max, not past stall where lift has fallen again."""
    plant = flying_wing_plant(DT_S, speed_fps, altitude_ft)
    assert 0.5 < _cl_needed(plant) < CL_MAX
    assert plant.info()["alpha_trim_deg"] < _GEN.ALPHA_TRIM_MAX_DEG


def test_a_level_flight_above_cl_max_does_not_trim():
    with pytest.raises(TrimError, match="250 ft/s, h = 20000 ft"):      # needs CL 0.84
        flying_wing_plant(DT_S, 250.0, 20000.0)


@pytest.mark.parametrize("speed_fps, altitude_ft, why", [
    (250.0, 30000.0, r"not trimmable: wdot \(no alpha .* makes the lift that balances the weight"),
    (900.0, 0.0, r"not trimmable: udot \(the throttle's range cannot balance thrust against drag\)"),
])
def test_a_failed_trim_says_what_its_axis_could_not_balance(speed_fps, altitude_ft, why):
    """Too slow and high for the wing's CL max, or faster than its thrust flies: the message says
    which balance failed, not only JSBSim's axis name (before: "not trimmable: wdot")."""
    with pytest.raises(TrimError, match=why):
        flying_wing_plant(DT_S, speed_fps, altitude_ft)


def test_reset_returns_exactly_to_the_trimmed_state(plant300):
    p = plant300
    x0 = p.reset().copy()
    alpha0 = p.alpha_trim_rad
    for _ in range(400):
        p.step(np.array([0.05]))
    assert abs(p.output()) > 1e-3  # it moved
    x1 = p.reset().copy()
    assert p.alpha_trim_rad == alpha0
    np.testing.assert_array_equal(x0, x1)
    out = np.zeros(len(p.channel_names))
    p.write_channels(out, np.zeros(1))
    assert out[p.channel_names.index("elevon_rate_deg_s")] == 0.0


def test_level_flight_stays_trimmed_and_in_plane_for_100_s(plant300):
    p = plant300
    p.reset()
    u = np.zeros(1)
    fdm = p.fdm
    beta_max = phi_max = alpha_dev_max = 0.0
    for _ in range(int(100.0 / DT_S)):
        x = p.step(u)
        beta_max = max(beta_max, abs(fdm["aero/beta-rad"]))
        phi_max = max(phi_max, abs(fdm["attitude/phi-rad"]))
        alpha_dev_max = max(alpha_dev_max, abs(x[0]))
    assert math.degrees(beta_max) < 1e-6 and math.degrees(phi_max) < 1e-6
    # drift bound from the trim residuals (wdot ~1e-4 ft/s^2 excites the lightly damped phugoid)
    assert math.degrees(alpha_dev_max) < 0.01
    assert abs(fdm["velocities/vt-fps"] - 300.0) < 0.5
    assert abs(fdm["position/h-sl-ft"] - ALT_FT) < 20.0
    assert p.departure() is None


def _run_elevon(p, u_rad, seconds):
    p.reset()
    n = int(seconds / DT_S)
    pos, rate = np.zeros(n + 1), np.zeros(n + 1)
    pos[0] = p.fdm["fcs/elevon-pos-rad"]
    u = np.array([u_rad])
    for k in range(n):
        p.step(u)
        pos[k + 1] = p.fdm["fcs/elevon-pos-rad"]
        rate[k + 1] = p.fdm["fcs/elevon-rate-rad_sec"]
    return pos, rate


def test_large_elevon_step_respects_rate_and_position_limits(plant300):
    p = plant300
    act = ActuatorConfig(**p.config.info["actuator"])
    rl, pl = math.radians(act.rate_limit_deg_s), math.radians(act.position_limit_deg)
    pos, rate = _run_elevon(p, math.radians(60.0), 0.8)   # command far past the travel
    assert np.max(np.abs(rate)) <= rl * (1 + 1e-12)
    assert np.max(np.abs(np.diff(pos))) / DT_S <= rl * (1 + 1e-9)
    assert np.max(pos) <= pl * (1 + 1e-12)
    assert pos[-1] == pytest.approx(pl, rel=1e-12)          # reaches the stop and holds it
    # rate-limited: the slew from trim to the stop takes (pl - trim)/rl
    t_reach = np.argmax(pos >= pl * (1 - 1e-12)) * DT_S
    assert t_reach == pytest.approx((pl - pos[0]) / rl, abs=0.02)


def test_no_windup_at_the_stop(plant300):
    """After sitting on the stop, a reversed command moves the elevon off it on the next step."""
    p = plant300
    _run_elevon(p, math.radians(60.0), 0.6)    # sits on the upper stop
    # continue (no reset): reverse the command
    p.step(np.array([0.0]))
    before = p.fdm["fcs/elevon-pos-rad"]
    p.step(np.array([0.0]))
    assert p.fdm["fcs/elevon-pos-rad"] < before


def test_small_elevon_step_matches_second_order_response(plant300):
    p = plant300
    act = ActuatorConfig(**p.config.info["actuator"])
    step_rad = math.radians(0.5)     # peak rate ~ 0.5 * 0.46 * wn deg/s = 12 deg/s << rate limit
    pos, _ = _run_elevon(p, step_rad, 0.3)
    t = np.arange(len(pos)) * DT_S
    wn, z = act.wn_rad_s, act.zeta
    _, y = ss.step(([wn * wn], [1, 2 * z * wn, wn * wn]), T=t)
    err = (pos - pos[0]) / step_rad - y
    # Heun (RK2) integration at wn dt = 0.125: 0.16 % of the step measured offline
    assert np.max(np.abs(err)) < 0.005


def test_actuator_settings_are_applied_per_scenario():
    p = flying_wing_plant(DT_S, 300.0, ALT_FT, actuator=ActuatorConfig(rate_limit_deg_s=20.0))
    pos, rate = _run_elevon(p, math.radians(10.0), 0.2)
    assert np.max(np.abs(np.diff(pos))) / DT_S == pytest.approx(math.radians(20.0), rel=1e-9)


def test_departure_reports_alpha_excursion(plant300):
    p = plant300
    p.reset()
    reason = None
    for _ in range(int(3.0 / DT_S)):
        p.step(np.array([math.radians(-25.0)]))   # full nose-up
        reason = p.departure()
        if reason:
            break
    assert reason is not None and ("alpha" in reason or "q" in reason)


def test_a_dive_past_the_aero_tables_last_mach_departs_there():
    """Trimmed at Mach 0.82 with the alpha vane reading 1.7 deg high, the wing dives and speeds up:
    the run departs where the tables end (Mach 0.9), not after 20 s more of flight on
    coefficients held flat (before: flown to Mach 0.94 and ended by the altitude bound)."""
    from bench.config.flying_wing import AERO_TABLE_MACH_MAX
    from bench.config.scenario import load_scenario
    from bench.flight.build import assemble
    from bench.sim.runner import run_closed_loop
    scenario, _ = load_scenario("flying_wing_600_baseline", {
        "plant.speed_fps": 800.0, "plant.altitude_ft": 35000.0, "duration_s": 40.0, "command.start_s": 50.0,
        "plant.departure.altitude_loss_max_ft": 20000.0,
        "failures": [{"type": "sensor_bias", "entry": 0, "value": 0.03, "start_s": 1.0}]})
    parts = assemble(scenario)
    result = run_closed_loop(parts.plant, parts.controller, parts.command, scenario.duration_s)
    assert result.departed and result.departure_reason.startswith("Mach 0.900 beyond the aero tables")
    mach = result.column("mach")
    assert mach[-2] <= AERO_TABLE_MACH_MAX < mach[-1]
    assert result.column("altitude_ft")[0] - result.column("altitude_ft")[-1] < 20000.0


def test_config_builds_plant_and_forbids_unknown_keys():
    cfg = FlyingWingPlantConfig(type="flying_wing", speed_fps=300.0, altitude_ft=ALT_FT)
    p = build_plant(cfg, DT_S)
    assert p.dt_s == DT_S and p.info()["actuator"] == ActuatorConfig().model_dump()
    with pytest.raises(ValueError):
        FlyingWingPlantConfig(type="flying_wing", speed_fps=300.0, altitude_ft=ALT_FT, speed=1)
    with pytest.raises(ValueError):
        FlyingWingPlantConfig(type="flying_wing", speed_fps=-1.0, altitude_ft=ALT_FT)


def test_trims_at_sea_level_altitude_without_touching_the_ground():
    """h = 0 ft means sea-level air, not an aircraft resting on its gear."""
    from bench.sim.plants.flying_wing import flying_wing_plant
    p = flying_wing_plant(1.0 / 400.0, 400.0, 0.0)
    assert abs(p.trim_residuals["wdot_ft_s2"]) < 0.01
    for _ in range(400):
        p.step(np.zeros(1))
    assert p.departure() is None and abs(p.info()["alpha_trim_deg"]) < 10.0


@pytest.mark.parametrize("factor, grows", [(0.97, False), (1.03, True)])
def test_the_validated_step_limit_is_where_the_xml_actuator_diverges(factor, grows):
    """The scenario's largest step (bench.config.flying_wing.heun_max_step_s) against the
    aircraft itself: JSBSim stepping the XML actuator, released from a small deviation with
    the command held at trim and no rate limit, damps it just below the limit and amplifies
    it just above."""
    from bench.config.flying_wing import heun_max_step_s
    dt_s = factor * heun_max_step_s(50.0, 0.7)
    fdm = flying_wing_plant(dt_s, 600.0, ALT_FT).fdm
    fdm["fcs/elevon-rate-limit-deg_sec"] = 1e9
    fdm["fcs/elevon-dev-rad"] = 1e-4
    for _ in range(300):
        fdm.run()
    size = abs(fdm["fcs/elevon-dev-rad"]) + abs(fdm["fcs/elevon-rate-rad_sec"]) * dt_s
    assert (size > 1e-4) == grows, size


def test_the_logged_elevon_honours_its_stated_limits_to_the_bit():
    """3 deg and 6 deg/s do not survive deg -> rad -> deg: the elevon on its stop logged
    3.0000000000000004 deg and on its rate limit 6.000000000000001 deg/s.  Saturated by a
    5.7-deg alpha doublet, the log now stays at or below the limits the scenario states, and
    reaches them (the surface does sit on its stops)."""
    from bench.flight.experiment import run_scenario
    log = run_scenario("flying_wing_600_baseline", {
        "plant.actuator.position_limit_deg": 3.0, "plant.actuator.rate_limit_deg_s": 6.0,
        "command.amplitude": 0.1, "duration_s": 20.0}, plots=False).frame
    position_deg, rate_deg_s = log["elevon_pos_deg"].abs().max(), log["elevon_rate_deg_s"].abs().max()
    assert position_deg <= 3.0 and position_deg > 3.0 - 1e-12
    assert rate_deg_s <= 6.0 and rate_deg_s > 6.0 - 1e-12


def test_turbulence_that_rolls_the_wing_out_of_the_pitch_plane_is_a_bank_departure():
    """The wing has no roll control: severe turbulence (severity 7) rolled it to 59 deg before it
    departed on the altitude it then lost, which the run gave as the reason.  It departs when its
    bank passes plant.departure.bank_max_deg (45), and says so."""
    from bench.flight.experiment import run_scenario
    result = run_scenario("flying_wing_600_baseline", {"uncertainty.turbulence.severity": 7},
                          plots=False).result
    assert result.departed and result.departure_reason.startswith("|bank| 45.")
    assert "rolled out of the pitch plane" in result.departure_reason
