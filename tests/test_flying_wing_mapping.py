"""The flying wing flown as a mapped JSBSim aircraft (bench.plants.jsbsim) gives the log of its
own plant (bench.plants.flying_wing), bit for bit: the check that the wing's own load and trim
can be retired in favour of the generic plant and a mapping (what is left to do: the channels,
departure messages, info and linearisation the flying-wing plant adds; see the mapping below)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bench.build import assemble
from bench.plants.jsbsim import JSBSimPlant
from bench.plants.jsbsim_config import JSBSimPlantConfig
from bench.resources import AIRCRAFT_DIR
from bench.runner import run_closed_loop
from bench.scenario import load_scenario

DEG = math.degrees(1.0)

#: The wing as the generic plant sees it: its elevon actuator is the model's own FCS (its four
#: settings written before every trim, as FlyingWingPlant writes them), the bench writes the
#: command deviation fcs/elevon-cmd-dev-rad directly (scale 1, no bench actuator).
WING_MAPPING = {
    "type": "jsbsim", "model": str(AIRCRAFT_DIR / "flying_wing"),
    "trim": {"speed_fps": 300.0, "altitude_ft": 5000.0},
    "set_before_trim": {"fcs/elevon-wn-rad_sec": 50.0, "fcs/elevon-zeta": 0.7,
                        "fcs/elevon-rate-limit-deg_sec": 80.0, "fcs/elevon-position-limit-deg": 30.0},
    "controls": {"elevon": {"unit": "rad", "property": "fcs/elevon-cmd-dev-rad", "scale": 1.0,
                            "position": {"property": "fcs/elevon-pos-rad"},
                            "limits": [-math.radians(30.0), math.radians(30.0)]}},
    "states": {"alpha_rad": {"property": "aero/alpha-rad"},
               "q_rad_s": {"property": "velocities/q-rad_sec"}},
    "outputs": {"alpha": {"of": {"alpha_rad": 1.0}, "label": "alpha - alpha_trim [rad]"}},
    "channels": {"alpha_deg": {"property": "aero/alpha-rad", "scale": DEG},
                 "q_deg_s": {"property": "velocities/q-rad_sec", "scale": DEG},
                 "theta_deg": {"property": "attitude/theta-rad", "scale": DEG},
                 "V_fps": {"property": "velocities/vt-fps"},
                 "altitude_ft": {"property": "position/h-sl-ft"},
                 "elevon_pos_deg": {"property": "fcs/elevon-pos-rad", "scale": DEG}},
    # the wing's default envelope (bench/plants/flying_wing_config.py)
    "departure": {"alpha": {"property": "aero/alpha-deg", "min": -10.0, "max": 25.0},
                  "q": {"property": "velocities/q-rad_sec", "min": -math.radians(60.0),
                        "max": math.radians(60.0)},
                  "altitude_loss": {"property": "position/h-sl-ft", "min": -2000.0,
                                    "relative_to_trim": True}},
}


@pytest.mark.parametrize("overrides, departs", [(["duration_s=20"], False),
                                                 (["duration_s=20", "command.amplitude=0.2"], True)])
def test_the_wing_as_a_mapped_aircraft_flies_its_own_plant_s_log(overrides, departs):
    """The LQR design (a fixed .mat, so both fly the same controller) on both plants; a 0.2-rad
    doublet departs on the alpha bound, at the same step (the messages are worded differently)."""
    scenario, _ = load_scenario("lqr_300_baseline", overrides)
    own = assemble(scenario)
    mapped_plant = JSBSimPlant(JSBSimPlantConfig.model_validate(WING_MAPPING), scenario.dt_s)
    fresh = assemble(scenario)                       # a controller of the same design, unflown
    ref = run_closed_loop(own.plant, own.controller, own.command, scenario.duration_s)
    got = run_closed_loop(mapped_plant, fresh.controller, fresh.command, scenario.duration_s)
    assert ref.departed == got.departed == departs and np.nanmax(np.abs(ref.column("u"))) > 1e-3
    assert got.departure_time_s == ref.departure_time_s and len(got.data) == len(ref.data)
    # (the run re-trims both: a freshly loaded model's first trim differs in the last bit)
    assert mapped_plant.alpha_trim_rad == own.plant.alpha_trim_rad
    for column in ("y", "y_model", "u", "alpha_deg", "q_deg_s", "theta_deg", "V_fps", "altitude_ft",
                   "elevon_pos_deg"):
        np.testing.assert_array_equal(got.column(column), ref.column(column), err_msg=column)
