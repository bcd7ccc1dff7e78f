"""Several commands and controls end to end: a two-input, two-output polynomial plant with a
known nonlinearity (scenarios/two_axis_*.yaml), flown by a state-space controller written
as matrices; and refusals where the sizes do not fit (never broadcast)."""

import numpy as np
import pytest

from bench.cli import main
from bench.flight.experiment import run_scenario

SHORT = {"duration_s": 25.0}


@pytest.fixture(scope="module")
def runs():
    return {v: run_scenario(f"two_axis_{v}", SHORT) for v in ("baseline", "augmented")}


def test_each_output_follows_its_own_command(runs):
    """Two different commands (a doublet train, a square wave) reach their own outputs."""
    f = runs["augmented"].frame
    for i in range(2):
        assert np.corrcoef(f[f"y_{i}"], f[f"y_cmd_{i}"])[0, 1] > 0.95
    assert np.corrcoef(f["y_cmd_0"], f["y_cmd_1"])[0, 1] < 0.5        # they are not one signal


def test_nn_keeps_both_outputs_within_the_papers_bound(runs):
    """The paper's figure of merit (Fig. 9: 2.5 % of the peak response) on each output."""
    m = runs["augmented"].summary["metrics"]
    assert not runs["augmented"].result.departed
    assert m["peak_tracking_error_pct_0"] < 2.5 and m["peak_tracking_error_pct_1"] < 2.5


def test_baseline_misses_the_bound_on_the_mismatched_plant(runs):
    """Without the NN the -30 %/+30 % control effectiveness and the x1 x2, x1^3 terms show:
    the worst output's peak error is several times the 2.5 % bound."""
    assert runs["baseline"].summary["metrics"]["peak_tracking_error_pct"] > 4 * 2.5


def test_the_logged_model_error_is_the_declared_delta(runs):
    """delta_1 = -0.3 u1 + 0.8 x1 x2 (the scenario's channels) at every logged step."""
    f = runs["augmented"].frame
    np.testing.assert_allclose(f["delta_1"], -0.3 * f["u_0"] + 0.8 * f["x1"] * f["x2"], atol=1e-12)


@pytest.mark.parametrize("command, fragment", [
    ("{type: square_wave, amplitude: 1.0}", "gives 1 signal(s) but the plant has 2"),
    ("[{type: square_wave, amplitude: 1.0}, {type: square_wave, amplitude: 1.0},"
     " {type: square_wave, amplitude: 1.0}]", "gives 3 signal(s) but the plant has 2"),
])
def test_a_command_count_that_does_not_fit_is_refused(tmp_path, capsys, command, fragment):
    scenario = tmp_path / "s.yaml"
    scenario.write_text(f"extends: two_axis_augmented\ncommand: {command}\nduration_s: 1.0\n")
    assert main(["run", str(scenario), "--out", str(tmp_path / "out")]) == 2
    assert fragment in capsys.readouterr().err
    assert not (tmp_path / "out").exists()
