"""Rohrs' counterexample (scenarios/rohrs_*.yaml): plain gradient MRAC bursts against the
unmodelled dynamics at r = 0.3 + 1.85 sin(16.1 t); the projection operator and the
sigma-modification keep it bounded.  Whatever each law does here is reported in
data/flight_investigation.md; these tests pin the textbook's three facts."""

import json

import pytest

from bench import load_log, run_scenario


def _fly(tmp_path, name):
    run_scenario(name, out_dir=tmp_path / name, plots=False)
    return json.loads((tmp_path / name / "summary.json").read_text()), load_log(tmp_path / name)


def test_plain_gradient_mrac_bursts(tmp_path):
    summary, log = _fly(tmp_path, "rohrs_mrac")
    assert summary["run"]["departed"]
    assert log["mrac_theta_norm"].max() > 5.0            # the parameters drifted first


@pytest.mark.parametrize("name", ["rohrs_mrac_projection", "rohrs_mrac_sigma"])
def test_a_robust_modification_keeps_it_bounded(tmp_path, name):
    summary, log = _fly(tmp_path, name)
    assert not summary["run"]["departed"], summary["run"]
    assert log["time_s"].iloc[-1] == pytest.approx(200.0)
    if name.endswith("projection"):
        assert log["mrac_theta_norm"].max() <= 5.0 * (1 + 1e-12)


def test_the_unmodelled_dynamics_are_not_measured(tmp_path):
    """The controller sees y alone: the law's closed-loop state z has one entry."""
    summary, log = _fly(tmp_path, "rohrs_baseline")
    assert summary["design"]["dimensions"]["n"] == 1
    assert {"x", "v", "w"} <= set(log.columns) and "e_1" not in log.columns


@pytest.mark.parametrize("override, key", [
    ("plant.measured=[q]", "measured: ['q']"),
    ("plant.measured=[x, x]", "measured: ['x', 'x']"),
    ("plant.states=[y, v, w]", "states/channels ['y']"),           # takes the output's column
    ("plant.absolute=[[0, 0, 0, -1], [0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]]", "absolute:"),
    ("plant.absolute=[[0, 0, 0]]", "absolute:"),
])
def test_a_bad_plant_key_exits_2_naming_it(override, key, tmp_path, capsys):
    from bench.cli import main
    code = main(["run", "rohrs_baseline", "--set", override, "--set", "duration_s=1", "--no-plots",
                 "--out", str(tmp_path / "run")])
    err = capsys.readouterr().err
    assert code == 2, err
    assert key in err, err
