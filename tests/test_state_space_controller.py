"""controller.type state_space: a user's controller as the Eq. (2)-(9) matrices (one property per test)."""

from __future__ import annotations

import importlib.util
import json
import re
from pathlib import Path

import control
import numpy as np
import pytest
import scipy.io
import yaml

from bench.flight.build import assemble, design_derivatives
from bench.config.controller_matrices import read_matrix_file, write_matrix_file
from bench.flight.experiment import run_scenario
from bench.sim.plants.simple import A_NOMINAL, B_NOMINAL, C1_NOMINAL
from bench.errors import ScenarioError
from bench.config.scenario import (SCENARIO_DIR, SimpleControllerConfig, load_scenario,
                            read_mapping)
from controllers.alpha_autopilot import AlphaLoopDesign, PitchRateInversion
from controllers.linear import pi_compensator, state_feedback_compensator
from controllers.state_space import design_from_matrices, design_from_python_control

ROOT = Path(__file__).resolve().parent.parent
LQR_MAT = ROOT / "data" / "lqr" / "lqr_alpha_300.mat"
SHORT = {"duration_s": 10.0}          # seconds flown by the log comparisons


def simple_matrices() -> dict[str, np.ndarray]:
    """The simple example (Table 1, READING.md) as the eleven matrices, from the project's own code."""
    f = SimpleControllerConfig.model_fields
    k_p, k_i, k_state = f["k_p"].default, f["k_i"].default, f["k_state"].default
    outer = pi_compensator(k_p, k_i, integrator_gain=k_i)   # the realisation build_simple_controller uses
    inner = state_feedback_compensator([k_state])
    return {"A": A_NOMINAL, "B": B_NOMINAL, "C1": C1_NOMINAL, "C2": np.eye(2), "D_xi": inner.D,
            "A_phi": outer.A, "B_phi": outer.B, "C_phi": outer.C, "D_phi": outer.D}


def write_scenario(tmp: Path, parent: str, matrices) -> Path:
    """A shipped scenario copied into ``tmp`` with its controller replaced by ``matrices``
    (a copy, so that a relative matrix path is resolved against ``tmp``)."""
    path = tmp / "scenario.yaml"
    data = read_mapping(SCENARIO_DIR / f"{parent}.yaml")
    data["controller"] = {"type": "state_space", "matrices": matrices}
    path.write_text(yaml.safe_dump(data))
    return path


def assert_same_columns(got, ref, pairs):
    for mine, theirs in pairs:
        np.testing.assert_allclose(got[mine].to_numpy(), ref[theirs].to_numpy(), rtol=1e-9, atol=1e-12,
                                   err_msg=f"{mine} vs {theirs}")


# ------------------------------------------------------------------ (a) the simple example
def test_simple_example_from_a_mat_file_flies_the_same_log_as_simple_augmented(tmp_path):
    scipy.io.savemat(tmp_path / "simple.mat", simple_matrices())
    scen = write_scenario(tmp_path, "simple_augmented", "simple.mat")     # relative to scen
    got = run_scenario(scen, overrides=SHORT, plots=False).frame
    ref = run_scenario("simple_augmented", overrides=SHORT, plots=False).frame
    assert list(got.columns) == list(ref.columns)
    assert_same_columns(got, ref, [(c, c) for c in ref.columns])


# ------------------------------------------------------- (b) the alpha autopilot as matrices
def autopilot_matrices(design_plant: str) -> dict[str, np.ndarray]:
    """The whole alpha autopilot (inversion + PI of Eq. 50) from [alpha, q] to the elevon.

    Inner loop: the inversion's alpha and q gains, a static ``D_xi``; outer loop: the PI on
    the alpha error times the inversion's q_c gain.  Design plant ``"eq41"``: the
    short-period model; ``"eq49"``: the same with the fast zero of Eq. (42) neglected
    (alpha row ``-a_q alpha + k_a a_a / k_q q``, no elevon in it), which through the
    inversion is exactly the Eq. (49) plant the autopilot's own response model uses.
    """
    cfg = load_scenario("flying_wing_600_baseline")[0].controller
    d = design_derivatives(cfg.design_speed_fps, cfg.design_altitude_ft)
    design = AlphaLoopDesign(d, cfg.omega_n_rad_s, cfg.zeta)
    g_a, g_q, g_c = PitchRateInversion(d, design.tau_q_s).gains
    pi = pi_compensator(design.k_p, design.k_i_per_s, integrator_gain=1.0)
    if design_plant == "eq41":
        A, B = d.A, d.B
    else:
        A = np.array([[-d.a_q, d.k_alpha_a_alpha / d.k_q], [d.m_alpha_per_s2, d.m_q_per_s]])
        B = np.array([[0.0], [d.m_delta_per_s2]])
    return {"A": A, "B": B, "C1": np.array([[1.0, 0.0]]), "C2": np.eye(2),
            "D_xi": np.array([[g_a, g_q]]),
            "A_phi": pi.A, "B_phi": pi.B, "C_phi": g_c * pi.C, "D_phi": g_c * pi.D}


@pytest.fixture(scope="module")
def autopilot_600_log():
    return run_scenario("flying_wing_600_baseline", overrides=SHORT, plots=False).frame


def fly_autopilot_matrices(tmp: Path, design_plant: str):
    np.savez(tmp / "autopilot.npz", **autopilot_matrices(design_plant))
    scen = write_scenario(tmp, "flying_wing_600_baseline", "autopilot.npz")
    return run_scenario(scen, overrides=SHORT, plots=False).frame


PLANT_CHANNELS = ("y", "alpha_deg", "q_deg_s", "theta_deg", "V_fps", "altitude_ft", "elevon_cmd_deg",
                  "elevon_pos_deg")


@pytest.mark.parametrize("design_plant", ["eq41", "eq49"])
def test_alpha_autopilot_as_matrices_flies_the_same_elevon_and_aircraft_at_600(tmp_path, design_plant,
                                                                             autopilot_600_log):
    got = fly_autopilot_matrices(tmp_path, design_plant)
    assert_same_columns(got, autopilot_600_log,
                        [("u", "elevon_cmd_dev_rad")] + [(c, c) for c in PLANT_CHANNELS])


def test_alpha_autopilot_response_model_is_reproduced_with_the_fast_zero_neglected(tmp_path,
                                                                                  autopilot_600_log):
    got = fly_autopilot_matrices(tmp_path, "eq49")
    assert_same_columns(got, autopilot_600_log,
                        [(c, c) for c in ("y_model", "e_0", "e_1", "e_2", "z_model_0", "z_model_1",
                                          "z_model_2")])


# ---------------------------------------------------------------- (c) bad matrix files
def _bad(kind: str, tmp: Path) -> tuple[str, str]:
    """Write one bad matrix file; return (file name, the matrix the message must name)."""
    m = simple_matrices()
    if kind == "wrong shape":
        m["C_phi"] = np.array([[7.3], [1.0]])
        name, matrix = "bad.mat", "C_phi"
    elif kind == "missing variable":
        del m["C1"]
        name, matrix = "bad.mat", "C1"
    elif kind == "nan":
        m["D_phi"] = np.array([[np.nan]])
        name, matrix = "bad.npz", "D_phi"
    elif kind == "not hurwitz":
        m["D_xi"] = -m["D_xi"]                    # positive feedback of position and velocity
        name, matrix = "bad.mat", "A_hat"
    elif kind == "non-numeric":
        m = {k: v.tolist() for k, v in m.items()}
        m["B"] = [["zero"], [1.0]]
        (tmp / "bad.json").write_text(json.dumps(m))
        return "bad.json", "B"
    elif kind == "unreadable":
        (tmp / "bad.mat").write_bytes(b"not a MATLAB file at all")
        return "bad.mat", "MATLAB"
    else:  # unknown format
        (tmp / "bad.txt").write_text("A = [0 1; -1 -2]")
        return "bad.txt", "format"
    if name.endswith(".mat"):
        scipy.io.savemat(tmp / name, m)
    else:
        np.savez(tmp / name, **m)
    return name, matrix


BAD_KINDS = ["wrong shape", "missing variable", "nan", "not hurwitz", "non-numeric", "unreadable",
             "unknown format"]


@pytest.mark.parametrize("kind", BAD_KINDS)
def test_bad_matrix_file_stops_with_one_error_naming_scenario_file_and_matrix(tmp_path, kind):
    name, matrix = _bad(kind, tmp_path)
    scen = write_scenario(tmp_path, "simple_baseline", name)
    with pytest.raises(ScenarioError) as err:
        load_scenario(scen)
    msg = str(err.value)
    assert len(msg.splitlines()) == 1
    assert str(scen) in msg and str(tmp_path / name) in msg and matrix in msg


def test_wrong_shape_message_says_the_expected_shape_in_the_inferred_dimensions(tmp_path):
    name, _ = _bad("wrong shape", tmp_path)
    with pytest.raises(ScenarioError, match=r"C_phi: expected shape \(1, 1\) \(m x q\), got \(2, 1\)"):
        load_scenario(write_scenario(tmp_path, "simple_baseline", name))


def test_bad_matrix_file_exits_with_status_2_from_the_cli(tmp_path, capsys):
    from bench.cli import main
    name, _ = _bad("missing variable", tmp_path)
    scen = write_scenario(tmp_path, "simple_baseline", name)
    assert main(["run", str(scen), "--out", str(tmp_path / "run")]) == 2
    assert "C1" in capsys.readouterr().err
    assert not (tmp_path / "run").exists()                   # nothing half-written


def test_matrices_written_in_the_scenario_are_checked_per_matrix(tmp_path):
    m = {k: v.tolist() for k, v in simple_matrices().items()}
    m["D_xi"] = [[-8.0, -4.0, 0.0]]
    scen = write_scenario(tmp_path, "simple_baseline", m)
    with pytest.raises(ScenarioError, match=r"key 'controller\.matrices\.D_xi': expected shape "
                                            r"\(1, 2\) \(m x l\), got \(1, 3\)"):
        load_scenario(scen)


def test_design_plant_that_does_not_fit_the_plant_is_refused_at_build(tmp_path):
    # A 3-state design plant (stable, with the integrator closed on x1) for the 2-state simple plant.
    m = {"A": -np.diag([1.0, 2.0, 3.0]), "B": np.array([[1.0], [0.0], [0.0]]),
         "C1": np.array([[1.0, 0.0, 0.0]]), "C2": np.eye(3), "D_xi": np.zeros((1, 3)),
         "A_phi": np.zeros((1, 1)), "B_phi": np.ones((1, 1)), "C_phi": np.ones((1, 1)),
         "D_phi": np.zeros((1, 1))}
    scipy.io.savemat(tmp_path / "three.mat", m)
    scenario, _ = load_scenario(write_scenario(tmp_path, "simple_baseline", "three.mat"))
    with pytest.raises(ScenarioError, match=r"three\.mat.*n = 3 but plant 'simple_true' has 2"):
        assemble(scenario)


# ------------------------------------------------------------ (d) python-control objects
def test_python_control_objects_build_the_same_controller_as_the_matrices():
    m = read_matrix_file(LQR_MAT)
    from_mats = design_from_matrices(m)
    plant = control.ss(m["A"], m["B"], m["C2"], np.zeros((2, 1)))
    inner = control.ss([], [], [], m["D_xi"])                   # a static gain: no states
    outer = control.ss(m["A_phi"], m["B_phi"], m["C_phi"], m["D_phi"])
    from_pc = design_from_python_control(plant, inner, outer, m["C1"])
    a, b = from_mats.nominal(), from_pc.nominal()
    for attr in ("C1", "C2", "Cc", "Dc", "A_c", "B_c"):
        np.testing.assert_array_equal(getattr(a, attr), getattr(b, attr), err_msg=attr)
    np.testing.assert_array_equal(from_mats.closed_loop().A_hat, from_pc.closed_loop().A_hat)


@pytest.mark.parametrize("suffix", [".mat", ".npz", ".json"])
def test_a_design_written_to_a_matrix_file_reads_back_unchanged(tmp_path, suffix):
    design = design_from_matrices(simple_matrices())
    back = design_from_matrices(read_matrix_file(write_matrix_file(design, tmp_path / f"m{suffix}")))
    assert back.as_dict() == design.as_dict()


@pytest.mark.parametrize("write, words", [
    (lambda p: p.write_bytes(b"garbage"), "not a NumPy .npz archive"),
    (lambda p: np.savez(p, A=np.array([object()], dtype=object)), "holds object arrays (pickled data)"),
])
def test_an_npz_that_is_not_plain_arrays_is_named_for_what_it_is(tmp_path, write, words):
    """numpy calls both a pickle and suggests allow_pickle, which the bench never sets."""
    from bench.config.controller_matrices import MatrixFileError
    path = tmp_path / "m.npz"
    write(path)
    with pytest.raises(MatrixFileError, match=re.escape(words)) as info:
        read_matrix_file(path)
    assert "allow_pickle" not in str(info.value)


# ------------------------------------------------------------------------ the LQR design
def test_committed_lqr_mat_is_what_the_design_script_computes():
    spec = importlib.util.spec_from_file_location("design_lqr_alpha", ROOT / "data/lqr/design_lqr_alpha.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    fresh = script.design()
    stored = read_matrix_file(LQR_MAT)
    assert set(stored) == {"A", "B", "C1", "C2", "D_xi", "A_phi", "B_phi", "C_phi", "D_phi"}
    for name, value in stored.items():
        np.testing.assert_allclose(value, fresh[name], rtol=1e-9, atol=1e-12, err_msg=name)




def test_matrices_written_over_an_extended_scenario_replace_its_whole_design(tmp_path):
    """A static outer loop (D_phi alone) over two_axis_baseline's PI: merged key by key, the
    parent's A_phi, B_phi, C_phi stayed and the scenario flew the parent's PI (q = 2)."""
    from bench.config.scenario import load_scenario
    parent, _ = load_scenario("two_axis_baseline")
    mats = {k: parent.controller.design.as_dict()[k] for k in ("A", "B", "C1", "C2", "D_xi")}
    path = tmp_path / "static.yaml"
    path.write_text(yaml.safe_dump({"extends": str(ROOT / "scenarios/two_axis_baseline.yaml"),
                                    "controller": {"type": "state_space",
                                                   "matrices": {**mats, "D_phi": [[3.0, 0.0], [0.0, 3.0]]}}}))
    scenario, _ = load_scenario(path)
    design = scenario.controller.design
    assert design.dims["q"] == 0 and "A_phi" not in design.as_dict()
    assert parent.controller.design.dims["q"] == 2


def test_the_readme_python_control_example_runs_as_written_and_flies(tmp_path, monkeypatch):
    """The README's block, copied as it is: it needed numpy and a plant and gains of its own.
    Its design is the simple example's, so the matrix file flies the simple baseline's loop
    (the PI realised otherwise, which changes the NN's view of its state, not the loop)."""
    text = (ROOT / "README.md").read_text()
    start = text.index("```python\nimport control\n")
    block = text[start + len("```python\n"):text.index("```", start + 10)]
    monkeypatch.chdir(tmp_path)
    exec(compile(block, "README.md", "exec"), {})
    (tmp_path / "mine.yaml").write_text("extends: " + str(ROOT / "scenarios/simple_baseline.yaml") + "\n"
                                        "controller: {type: state_space, matrices: my_autopilot.mat}\n"
                                        "duration_s: 10\n")
    mine = run_scenario(tmp_path / "mine.yaml", plots=False).summary["metrics"]
    theirs = run_scenario("simple_baseline", {"duration_s": 10}, plots=False).summary["metrics"]
    for key in ("rms_tracking_error", "peak_u"):
        assert mine[key] == pytest.approx(theirs[key], rel=1e-9), key
