"""What a user writing the paper's matrices is told when they do not fly (issue 25):
one message naming the file once, the eigenvalues of an unstable design, outputs that differ."""

from __future__ import annotations

import json

import pytest

from bench.cli import main

#: The two-axis scenario's controller (scenarios/two_axis_baseline.yaml), inline.
MATRICES = {"A": [[-1.0, 0.5], [0.0, -2.0]], "B": [[1.0, 0.0], [0.0, 1.0]],
            "C1": [[1.0, 0.0], [0.0, 1.0]], "C2": [[1.0, 0.0], [0.0, 1.0]],
            "D_xi": [[-0.5, 0.0], [0.0, -0.5]], "A_phi": [[0.0, 0.0], [0.0, 0.0]],
            "B_phi": [[1.0, 0.0], [0.0, 1.0]], "C_phi": [[4.0, 0.0], [0.0, 6.0]],
            "D_phi": [[3.0, 0.0], [0.0, 3.0]]}


def _scenario(tmp_path, matrices, name="mine.yaml", extra=""):
    path = tmp_path / name
    path.write_text("extends: two_axis_baseline\nduration_s: 1.0\n"
                    f"controller: {{type: state_space, matrices: {json.dumps(matrices)}}}\n{extra}")
    return path


def _run(path, tmp_path, capsys, *more):
    code = main(["run", str(path), "--out", str(tmp_path / "out"), "--no-plots", *more])
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return code, err


# An outer loop whose integrators diverge on their own (A_phi = 0.5 I) and do not reach the
# control (C_phi = 0): A_hat is block triangular, its unstable eigenvalues exactly 0.5, 0.5.
UNSTABLE = {**MATRICES, "A_phi": [[0.5, 0.0], [0.0, 0.5]], "C_phi": [[0.0, 0.0], [0.0, 0.0]]}
EIGENVALUES = "eigenvalues with real part >= 0: 0.5+0j, 0.5+0j"


def test_an_inline_design_that_is_not_hurwitz_is_refused_with_its_eigenvalues(tmp_path, capsys):
    path = _scenario(tmp_path, UNSTABLE)
    code, err = _run(path, tmp_path, capsys)
    assert code == 2
    assert err.startswith(f"bench: error: {path}: key 'controller.matrices': the design closed loop "
                          "A_hat of Eq. (11)")
    assert err.rstrip().endswith(f"is not Hurwitz; {EIGENVALUES}")


def test_the_same_design_in_a_matrix_file_lists_the_same_eigenvalues(tmp_path, capsys):
    (tmp_path / "unstable.json").write_text(json.dumps(UNSTABLE))
    path = tmp_path / "from_file.yaml"
    path.write_text("extends: two_axis_baseline\nduration_s: 1.0\n"
                    "controller: {type: state_space, matrices: unstable.json}\n")
    code, err = _run(path, tmp_path, capsys)
    assert code == 2 and "unstable.json: the design closed loop" in err
    assert f"is not Hurwitz; {EIGENVALUES} (got 'unstable.json')" in err


ONE_AXIS = {"A": [[-1.0]], "B": [[1.0]], "C1": [[1.0]], "C2": [[1.0]], "D_xi": [[-0.5]],
            "A_phi": [[0.0]], "B_phi": [[1.0]], "C_phi": [[4.0]], "D_phi": [[3.0]]}


def test_a_controller_of_the_wrong_size_is_one_message_naming_the_file_once(tmp_path, capsys):
    path = _scenario(tmp_path, ONE_AXIS)
    code, err = _run(path, tmp_path, capsys)
    assert code == 2
    assert err == (f"bench: error: {path}: controller.matrices: controller does not fit the plant: "
                   "states (rows of A; the measurement x): the matrices have n = 1 but plant "
                   "'polynomial' has 2; controls (columns of B): the matrices have m = 1 but plant "
                   "'polynomial' has 2; controlled outputs (rows of C1): the matrices have k = 1 but "
                   "plant 'polynomial' has 2\n")


def test_a_setting_the_plant_cannot_take_is_named_with_the_file_once(tmp_path, capsys):
    """The uncertainty wrapper does not know the file: it is put in front, once."""
    path = _scenario(tmp_path, MATRICES, extra="uncertainty: {turbulence: {severity: 3}}\n")
    code, err = _run(path, tmp_path, capsys)
    assert code == 2
    assert err.startswith(f"bench: error: {path}: uncertainty.turbulence") and err.count(str(path)) == 1
    assert "Error:" not in err.removeprefix("bench: error:") and "cannot be flown" not in err


def test_a_c1_that_is_not_the_plant_s_output_matrix_is_refused_naming_both(tmp_path, capsys):
    """y in degrees for the controller, radians for the plant: the metrics would compare the wrong y."""
    path = _scenario(tmp_path, {**MATRICES, "C1": [[57.2958, 0.0], [0.0, 1.0]]})
    code, err = _run(path, tmp_path, capsys)
    assert code == 2
    assert err.startswith(f"bench: error: {path}: controller.matrices: the controller's outputs are not "
                          "the plant's: C1 = [[57.2958, 0], [0, 1]] but plant 'polynomial' has y = C x "
                          "with C = [[1, 0], [0, 1]]")
    assert not (tmp_path / "out").exists()


def test_a_c1_equal_to_the_plant_s_flies(tmp_path, capsys):
    code, _ = _run(_scenario(tmp_path, MATRICES), tmp_path, capsys)
    assert code == 0


@pytest.mark.parametrize("scenario", ["two_axis_baseline", "lqr_300_baseline", "f16_300_baseline"])
def test_a_plant_s_output_matrix_is_what_its_output_computes(scenario):
    """The C the check compares C1 with is the plant's y = C x, on every plant family."""
    import numpy as np
    from bench.flight.build import build_plant
    from bench.config.scenario import load_scenario
    sc, _ = load_scenario(scenario, ["duration_s=1"])
    plant = build_plant(sc.plant, sc.dt_s)
    plant.reset()
    u = np.full(plant.n_controls, 0.01)
    for _ in range(40):
        x = plant.step(u).copy()
    assert np.any(x != 0)
    np.testing.assert_allclose(plant.output(), plant.output_matrix @ x, rtol=1e-12, atol=1e-15)
