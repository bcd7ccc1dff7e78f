"""Stock JSBSim flies the shipped doublet script, and the flight is the bench plant's."""

from __future__ import annotations

import math

import jsbsim
import numpy as np
import pytest

from bench.config.flying_wing import ActuatorConfig
from bench.sim.plants.flying_wing import PROJECT_ROOT, flying_wing_plant
from bench.sim.plants.jsbsim_console import quiet_jsbsim

SCRIPT = "scripts/flying_wing_doublet.xml"
DT_S = 1.0 / 400.0   # the script's <run dt>


@pytest.fixture(scope="module")
def script_flight(tmp_path_factory):
    """Fly the script with JSBSim's Python FGFDMExec; per frame: the stick used, alpha, elevon."""
    with quiet_jsbsim():
        fdm = jsbsim.FGFDMExec(str(PROJECT_ROOT))
        fdm.set_output_path(str(tmp_path_factory.mktemp("jsbsim_out")))
        assert fdm.load_script(SCRIPT)
        fdm.run_ic()
        stick, alpha, elevon, t = [], [], [], []
        while fdm.run():
            stick.append(fdm["fcs/elevator-cmd-norm"])
            alpha.append(fdm["aero/alpha-rad"])
            elevon.append(fdm["fcs/elevon-pos-rad"])
            t.append(fdm["simulation/sim-time-sec"])
    out = fdm.get_output_filename(0)
    return {k: np.array(v) for k, v in (("stick", stick), ("alpha", alpha), ("elevon", elevon),
                                         ("t", t))} | {"csv": out, "dt": fdm.get_delta_t()}


def test_stock_jsbsim_flies_the_script_to_its_end_and_writes_its_output(script_flight):
    f = script_flight
    assert f["dt"] == DT_S and f["t"][-1] == pytest.approx(20.0, abs=DT_S)
    lines = open(f["csv"]).read().splitlines()
    assert "aero/alpha-deg" in lines[0] and len(lines) > 20.0 * 40 * 0.9   # 40 Hz for 20 s


def test_the_doublet_moves_the_elevon_through_the_actuator_and_the_nose_follows(script_flight):
    f = script_flight
    trim = f["elevon"][f["t"] < 5.0][-1]
    travel_rad = math.radians(30.0)
    first = (f["t"] > 5.0) & (f["t"] < 6.0)
    # settled on the commanded 0.03 x travel after 1 s of a 50-rad/s actuator
    assert f["elevon"][first][-1] - trim == pytest.approx(0.03 * travel_rad, rel=1e-6)
    # ... but not instantly: the first frame after the step has moved less than a tenth of it
    assert f["elevon"][first][0] - trim < 0.1 * 0.03 * travel_rad
    alpha_trim = f["alpha"][f["t"] < 5.0][-1]
    assert f["alpha"][first].min() < alpha_trim - math.radians(0.5)          # + elevon: nose down


def test_the_script_flies_exactly_the_bench_plants_flight(script_flight):
    """Same model, same trim condition, same stick: the bench plant, fed the script's stick as its own
    position command (stick x travel), reproduces the script's alpha. Tolerance: the two trims agree
    to JSBSim's trim convergence (wdot ~ 2e-4 ft/s^2), which over 20 s moves alpha by < 0.01 deg."""
    f = script_flight
    plant = flying_wing_plant(DT_S, 300.0, 5000.0)
    travel_rad = math.radians(ActuatorConfig(**plant.config.info["actuator"]).position_limit_deg)
    assert f["alpha"][f["t"] < 5.0][-1] == pytest.approx(plant.alpha_trim_rad, abs=math.radians(0.01))
    u = np.zeros(1)
    alpha_bench = np.empty(len(f["stick"]))
    for k, s in enumerate(f["stick"]):
        u[0] = s * travel_rad
        alpha_bench[k] = plant.step(u)[0]
    alpha_script = f["alpha"] - f["alpha"][f["t"] < 5.0][-1]
    assert np.max(np.abs(alpha_bench)) > math.radians(0.5)
    np.testing.assert_allclose(alpha_script, alpha_bench, rtol=0, atol=math.radians(0.01))
