"""The flying wing follows JSBSim's conventions: stock inputs drive it, stock tools read it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bench.sim.linearize import fg_linearization, linearize_plant
from bench.config.flying_wing import ActuatorConfig
from bench.sim.plants.flying_wing import flying_wing_plant

DT_S = 1.0 / 400.0


@pytest.fixture(scope="module")
def plant300():
    return flying_wing_plant(DT_S, 300.0, 5000.0)


def test_fglinearization_elevator_column_matches_bench_linearize(plant300):
    p = plant300
    model = linearize_plant(p)
    A_fg, B_fg, u_names = fg_linearization(p)
    de = B_fg[:, u_names.index("DeCmd")]
    assert abs(de[2]) > 1.0                                   # M_delta: not the old identically-0 column
    rad_per_norm = math.radians(ActuatorConfig(**p.config.info["actuator"]).position_limit_deg)
    np.testing.assert_allclose(de, model.B_long[:, 0] * rad_per_norm, rtol=1e-6, atol=1e-9)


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
