"""controller.design_plant: the design plant of a state-space controller taken from linearising
the scenario's own aircraft, instead of typed matrices."""

import numpy as np
import pytest
import scipy.io
import yaml

from bench.cli import main
from bench.flight.experiment import run_scenario
from bench.resources import DATA_DIR
from bench.errors import ScenarioError
from bench.config.scenario import load_scenario

COMPENSATORS = ("D_xi", "A_phi", "B_phi", "C_phi", "D_phi")
SHORT = {"duration_s": 6.0}


def _scenario(tmp_path, matrices: dict, design_plant=(300.0, 5000.0)):
    path = tmp_path / "lqr_linearized.yaml"
    controller = {"type": "state_space",
                  "matrices": {k: np.atleast_2d(v).tolist() for k, v in matrices.items()}}
    if design_plant is not None:
        controller["design_plant"] = {"speed_fps": design_plant[0], "altitude_ft": design_plant[1]}
    path.write_text(yaml.safe_dump({"extends": "lqr_300_baseline", "controller": controller}))
    return path


def _lqr_matrices():
    mat = scipy.io.loadmat(DATA_DIR / "lqr" / "lqr_alpha_300.mat")
    return {k: mat[k] for k in COMPENSATORS}


def test_the_linearised_design_plant_flies_the_log_of_the_typed_one(tmp_path):
    """The shipped LQR's .mat carries the flying wing's 300-ft/s linearisation as A, B, C1, C2;
    asking for that linearisation instead gives the same design, so the same log, bit for bit."""
    got = run_scenario(_scenario(tmp_path, _lqr_matrices()), SHORT, plots=False).frame
    ref = run_scenario("lqr_300_baseline", SHORT, plots=False).frame
    np.testing.assert_array_equal(got.to_numpy(), ref.to_numpy())


def test_a_design_point_elsewhere_changes_the_response_model(tmp_path):
    """Linearised at 600 ft/s the design plant (and so y_model) is another one."""
    got = run_scenario(_scenario(tmp_path, _lqr_matrices(), (600.0, 5000.0)), SHORT, plots=False).frame
    ref = run_scenario("lqr_300_baseline", SHORT, plots=False).frame
    assert np.max(np.abs(got["y_model"] - ref["y_model"])) > 1e-4


def test_typed_and_linearised_design_plant_together_is_refused(tmp_path):
    matrices = {**_lqr_matrices(), "A": [[0.0, 1.0], [-1.0, -1.0]]}
    with pytest.raises(ScenarioError, match=r"A given although design_plant asks for the linearisation"):
        load_scenario(_scenario(tmp_path, matrices))


def test_a_plant_that_is_not_an_aircraft_cannot_be_linearised(tmp_path, capsys):
    path = tmp_path / "simple_linearized.yaml"
    path.write_text(yaml.safe_dump({
        "extends": "simple_baseline",
        "controller": {"type": "state_space", "design_plant": {"speed_fps": 300.0, "altitude_ft": 0.0},
                       "matrices": {"D_xi": [[-8.0, -4.0]], "A_phi": [[0.0]], "B_phi": [[2.2]],
                                    "C_phi": [[7.3]], "D_phi": [[7.3]]}}}))
    assert main(["run", str(path), "--set", "duration_s=1", "--out", str(tmp_path / "out")]) == 2
    assert "not an aircraft to linearise" in capsys.readouterr().err


def test_a_design_point_that_does_not_trim_names_the_key(tmp_path, capsys):
    """As the alpha autopilot's design point does: the message said only 'trim failed at
    flying_wing: V = 40 ft/s', which reads as the flown aircraft's trim (300 ft/s, which trims)."""
    path = _scenario(tmp_path, _lqr_matrices(), (40.0, 5000.0))
    assert main(["run", str(path), "--set", "duration_s=1", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "controller.design_plant: the design point cannot be trimmed: trim failed at flying_wing: V = 40 ft/s" in err
    assert "Traceback" not in err and not (tmp_path / "out").exists()
