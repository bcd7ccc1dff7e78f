"""Every log column has a declared unit, and the declared units are the logged ones."""

from __future__ import annotations


import numpy as np
import pytest

from bench.flight.experiment import run_scenario
from bench.io.log import load_log


@pytest.fixture(scope="module")
def wing(tmp_path_factory):
    out = tmp_path_factory.mktemp("wing")
    run_scenario("flying_wing_300_augmented", {"duration_s": 4.0}, out_dir=out, plots=False)
    return load_log(out)


def test_every_column_of_a_log_declares_its_unit(wing, tmp_path):
    run_scenario("simple_augmented", {"duration_s": 1.0}, out_dir=tmp_path, plots=False)
    for frame in (wing, load_log(tmp_path)):
        units = frame.attrs["metadata"]["units"]
        assert list(units) == list(frame.columns) and all(units.values())


def test_flying_wing_units_are_controller_units_for_y_u_e_and_named_for_channels(wing):
    units = wing.attrs["metadata"]["units"]
    assert (units["y"], units["u"], units["e_1"], units["e_2"]) == ("rad", "rad/s", "rad", "rad/s")
    assert (units["time_s"], units["alpha_deg"], units["q_deg_s"], units["V_fps"]) == ("s", "deg", "deg/s", "ft/s")


def test_declared_units_match_the_numbers(wing):
    """y (rad) and alpha_deg (deg) are the same angle about trim: the units say how to convert."""
    alpha_dev_deg = wing["alpha_deg"] - wing["alpha_deg"].iloc[0]
    np.testing.assert_allclose(np.degrees(wing["y"]), alpha_dev_deg, atol=1e-9)
