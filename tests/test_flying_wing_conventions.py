"""The flying wing follows JSBSim's conventions: stock inputs drive it, stock tools read it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bench.config.flying_wing import ActuatorConfig, FlyingWingPlantConfig
from bench.config.jsbsim import JSBSimPlantConfig
from bench.errors import JSBSimMappingError
from bench.sim.linearize import fg_linearization, linearize, linearize_at, linearize_short_period
from bench.sim.plants.flying_wing import ELEVON_CMD_DEV, flying_wing_mapping, flying_wing_plant

DT_S = 1.0 / 400.0


@pytest.fixture(scope="module")
def plant300():
    return flying_wing_plant(DT_S, 300.0, 5000.0)


def test_fglinearization_elevator_column_matches_bench_linearize(plant300):
    p = plant300
    model = linearize(p)
    A_fg, B_fg, u_names = fg_linearization(p)
    de = B_fg[:, u_names.index("DeCmd")]
    assert abs(de[2]) > 1.0                                   # M_delta: not the old identically-0 column
    rad_per_norm = math.radians(ActuatorConfig(**p.config.info["actuator"]).position_limit_deg)
    np.testing.assert_allclose(de, model.B[:, 0] * rad_per_norm, rtol=1e-6, atol=1e-9)


def test_the_one_linearizer_gives_the_wing_s_derivatives_without_its_actuator(plant300):
    """The elevon is a model actuator of the wing's mapping: the generic linearizer writes its
    position state, so Z_delta/U0 and M_delta are per rad of elevon position. They equal the
    elevon column of FGLinearization with the actuator made ideal (per rad of surface), and a
    ten times slower actuator leaves every derivative where it was."""
    sp = linearize_short_period(300.0, 5000.0).derivatives
    _, B_fg, u_names = fg_linearization(plant300)
    rad_per_norm = math.radians(ActuatorConfig(**plant300.config.info["actuator"]).position_limit_deg)
    ideal = B_fg[1:3, u_names.index("DeCmd")] / rad_per_norm        # [alpha_dot, q_dot] per rad
    np.testing.assert_allclose([sp.z_delta_over_u0_per_s, sp.m_delta_per_s2], ideal, rtol=1e-6)
    slow = linearize(flying_wing_plant(DT_S, 300.0, 5000.0, actuator={"wn_rad_s": 5.0})).short_period_derivatives()
    for key, value in sp.__dict__.items():
        assert getattr(slow, key) == pytest.approx(value, rel=1e-12), key


def test_fglinearization_leaves_the_plant_flying_as_before(plant300):
    """dt restored, actuator back in the loop, and re-trimmed on the same point (to the trim's
    own convergence, ~1e-9 rad: FGLinearization moves JSBSim's initial condition)."""
    p = plant300
    p.reset()
    u = np.array([0.01])
    before = [p.step(u).copy() for _ in range(50)]
    fg_linearization(p)
    assert p.fdm.get_delta_t() == DT_S and p.fdm["fcs/elevon-actuator-bypass"] == 0.0
    after = [p.step(u).copy() for _ in range(50)]
    np.testing.assert_allclose(before, after, rtol=0, atol=1e-9)


def test_stock_elevator_input_moves_the_elevon_like_the_bench_input(plant300):
    """fcs/elevator-cmd-norm (stick) and fcs/elevon-cmd-dev-rad (bench) drive one actuator."""
    p = plant300
    limit_rad = math.radians(ActuatorConfig(**p.config.info["actuator"]).position_limit_deg)
    traces = []
    for stick, bench in ((0.05, 0.0), (0.0, 0.05 * limit_rad)):
        p.reset()
        p.fdm["fcs/elevator-cmd-norm"] = stick
        traces.append([p.step(np.array([bench])).copy() for _ in range(400)])
    p.fdm["fcs/elevator-cmd-norm"] = 0.0
    assert abs(traces[0][-1][0]) > math.radians(0.1)           # the stick moved the aircraft
    np.testing.assert_allclose(traces[0], traces[1], rtol=0, atol=1e-12)


def test_console_stays_quiet_through_load_and_trim(capfd):
    flying_wing_plant(DT_S, 300.0, 5000.0)
    out, err = capfd.readouterr()
    assert out == "" and err == ""


@pytest.mark.parametrize("deviation, key", [
    (ELEVON_CMD_DEV, r"plant\.controls\.elevon\.model_actuator\.deviation \('fcs/elevon-cmd-dev-rad'\)"),
    (None, r"plant\.controls\.elevon\.property .*"
           r"describe that actuator under plant\.controls\.elevon\.model_actuator")])
def test_a_linearisation_whose_write_moves_no_surface_names_the_mapping_key(deviation, key):
    """The realised elevon is read back from the surface position: a model actuator mapped with a
    deviation that is not the actuator's state (here the command), or no model actuator at all
    (the command alone, which run_ic does not pass through the actuator), is refused."""
    mapping = flying_wing_mapping(FlyingWingPlantConfig(type="flying_wing", speed_fps=300.0,
                                                        altitude_ft=5000.0)).model_dump()
    elevon = mapping["controls"]["elevon"]
    if deviation is None:
        elevon["model_actuator"] = None
    else:
        elevon["model_actuator"]["deviation"] = deviation
    with pytest.raises(JSBSimMappingError, match=key):
        linearize_at(JSBSimPlantConfig.model_validate(mapping))
