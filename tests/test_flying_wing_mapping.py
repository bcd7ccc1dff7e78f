"""The flying wing is flown by the generic JSBSim plant through its mapping
(bench.sim.plants.flying_wing.flying_wing_mapping): one JSBSim plant for every aircraft."""

from __future__ import annotations

import csv
import math

import pytest

from bench.flight.build import aircraft_derivatives, build_plant
from bench.sim.plants.flying_wing import flying_wing_mapping
from bench.config.flying_wing import FlyingWingPlantConfig
from bench.sim.plants.jsbsim import JSBSimPlant
from bench.resources import RESOURCE_ROOT

DT_S = 1.0 / 400.0
ENVELOPE_CSV = RESOURCE_ROOT / "data" / "investigation" / "envelope.csv"


def _wing(speed_fps: float, **settings) -> FlyingWingPlantConfig:
    return FlyingWingPlantConfig(type="flying_wing", speed_fps=speed_fps, altitude_ft=5000.0, **settings)


def test_the_wing_s_plant_is_the_generic_one_with_every_mapped_property():
    cfg = _wing(600.0)
    plant = build_plant(cfg, DT_S)
    assert type(plant) is JSBSimPlant and plant.model_name == "flying_wing"
    mapping = flying_wing_mapping(cfg)
    assert set(mapping.set_before_trim) <= set(plant.nodes)           # resolved, or it raised
    assert all(node is not None for node in plant.nodes.values())
    assert plant.channel_names == tuple(mapping.channels)             # the wing's own log columns
    assert plant.sampled_map() is not None and plant.sampled_map().native() is not None
    info = plant.info()
    assert info["actuator"] == cfg.actuator.model_dump() and info["aero_scale"] == cfg.aero_scale.model_dump()
    assert math.isfinite(info["thrust_trim_lbs"]) and info["thrust_trim_lbs"] > 0


def test_the_settings_of_the_plant_section_are_written_before_the_trim():
    plant = build_plant(_wing(300.0, actuator={"wn_rad_s": 30.0}, aero_scale={"cm_alpha": 1.2}), DT_S)
    assert plant.fdm["fcs/elevon-wn-rad_sec"] == 30.0
    assert plant.fdm["aero/uncertainty/cm-alpha-scale"] == 1.2


@pytest.mark.skipif(not ENVELOPE_CSV.is_file(), reason="the investigation data is not shipped")
def test_the_derivatives_at_600_fps_are_the_stored_ones():
    """The short-period derivatives of the wing at 600 ft/s, 5000 ft, as the envelope
    investigation stored them (flown by the wing's own plant before it was retired)."""
    row = next(r for r in csv.DictReader(ENVELOPE_CSV.open())
               if float(r["plant.speed_fps"]) == 600.0 and float(r["plant.altitude_ft"]) == 5000.0)
    d = aircraft_derivatives(_wing(600.0), 600.0, 5000.0)
    for key, value in d.__dict__.items():
        assert value == pytest.approx(float(row[f"design.flight_condition_derivatives.{key}"]),
                                      rel=1e-9), key
