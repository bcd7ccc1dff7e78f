"""``bench ablate``: the variants remove what they say, and the conclusion follows the stated rule."""

from __future__ import annotations

import json
import re

import pytest

from bench.studies.ablation import VARIANTS, ablate, conclude, materiality_pct
from bench.cli import main
from bench.errors import ScenarioError

SHORT = ["duration_s=12"]      # the first two command transitions of the simple example


@pytest.fixture(scope="module")
def simple():
    return ablate("simple_augmented", SHORT)


def _row(name, pct, departed=False, t=None):
    return {"variant": name, "peak_error_pct": pct, "departed": departed, "departure_time_s": t}


def test_materiality_is_the_papers_error_bound():
    assert materiality_pct() == 2.5


def test_the_removal_that_costs_most_carries_the_tracking():
    rows = [_row("shipped", 0.4), _row("learning_off", 0.5), _row("robust_off", 7.5),
            _row("e_mod_off", 0.4), _row("nn_off", 130.0)]
    carrier, text = conclude(rows, 2.5, 100.0)
    assert carrier == "robust_off" and "robustifying" in text and "not material: learning" in text


def test_a_rise_below_the_threshold_is_not_material():
    rows = [_row("shipped", 20.0), _row("learning_off", 22.4), _row("robust_off", 21.0),
            _row("nn_off", 45.0)]
    carrier, text = conclude(rows, 2.5, 100.0)
    assert carrier == "nn_off" and text.startswith("no single element")


def test_a_departure_outranks_any_finite_rise():
    rows = [_row("shipped", 3.0), _row("learning_off", 90.0), _row("robust_off", 5.0, True, 31.0),
            _row("nn_off", 40.0)]
    assert conclude(rows, 2.5, 100.0)[0] == "robust_off"


def test_an_nn_that_does_not_help_carries_nothing():
    rows = [_row("shipped", 7.0), _row("learning_off", 7.1), _row("nn_off", 7.7)]
    carrier, text = conclude(rows, 2.5, 100.0)
    assert carrier is None and text.startswith("the NN does not carry")


def test_a_peak_error_that_is_no_number_cannot_be_judged():
    """NaN rows (y_m never moves) gave 'the NN does not carry the tracking ... nan % -> nan %'."""
    nan = float("nan")
    rows = [_row("shipped", nan), _row("learning_off", nan), _row("robust_off", 5.0, True, 0.1),
            _row("nn_off", nan)]
    carrier, text = conclude(rows, 2.5, 100.0)
    assert carrier is None and text.startswith("cannot be judged") and "nan" not in text


def test_cli_warns_of_a_command_that_never_moves_and_judges_nothing(capsys):
    assert main(["ablate", "simple_augmented", "--set", "duration_s=0.2"]) == 0
    out, err = capsys.readouterr()
    assert "bench: warning: command.start_s = 1 s is at or after the run's end" in err
    assert "**Which element carries the tracking:** cannot be judged" in out


def test_every_variant_is_flown_in_table_order(simple):
    assert [r["variant"] for r in simple.rows] == [v.name for v in VARIANTS]


def test_learning_off_is_the_shipped_run_with_frozen_weights(simple):
    """The ablation's learning_off variant flies the shipped scenario with nn.learning off:
    W2 starts at 0 (controllers.adaptive.sharma_calise.initial_weights), so its u_ad stays 0,
    and only the robustifying term acts (that frozen weights stay frozen from any start is
    tests/test_nn_law.py's)."""
    assert simple.row("learning_off")["peak_u_adaptive"] == 0.0
    assert simple.row("learning_off")["peak_u_robust"] > 0.0
    assert simple.row("shipped")["peak_u_adaptive"] > 0.0


def test_robust_off_and_nn_off_remove_nu_r(simple):
    assert simple.row("robust_off")["peak_u_robust"] == 0.0
    assert simple.row("nn_off")["peak_u_robust"] == 0.0 and simple.row("nn_off")["peak_u_adaptive"] == 0.0


def test_smoothing_the_sign_term_removes_the_chatter(simple):
    """The exact zeta/||zeta|| sampled at 1 kHz reverses u hundreds of times a second; inside
    the boundary layer the law is continuous, and u reverses at the closed loop's pace
    (max |eig A_hat| = 2.9 rad/s -> ~1 reversal/s; a decade allowed)."""
    assert simple.row("shipped")["chatter_u_per_s"] > 100.0
    assert simple.row("sign_smoothed")["chatter_u_per_s"] < 10.0


def test_the_simple_examples_tracking_is_carried_by_the_robustifying_term(simple):
    """Issue 11's finding: without nu_r the paper's 2.5 % bound is lost; without learning it is not."""
    assert simple.carrier == "robust_off"
    assert simple.row("robust_off")["peak_error_pct"] > 2.5 > simple.row("learning_off")["peak_error_pct"]


def test_a_baseline_scenario_is_refused_with_the_key():
    with pytest.raises(ScenarioError, match="nn.enabled"):
        ablate("simple_baseline", ["duration_s=1"])


def test_cli_json_has_every_row_and_the_conclusion(capsys, tmp_path):
    assert main(["ablate", "simple_augmented", "--json", "--set", "duration_s=2",
                 "--out", str(tmp_path)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["rows"]) == len(VARIANTS) and out["conclusion"]
    assert (tmp_path / "ablation.csv").is_file() and (tmp_path / "robust_off" / "log.parquet").is_file()


@pytest.mark.parametrize("scenario, flies", [("simple_baseline", "the baseline (no adaptive law)"),
                                             ("simple_mrac", "the mrac law (mrac.enabled: true)")])
def test_a_scenario_without_the_nn_is_refused_saying_what_it_flies(scenario, flies):
    with pytest.raises(ScenarioError, match=rf"takes apart the paper's NN law .*this one flies {re.escape(flies)}"):
        ablate(scenario, ["duration_s=1"])


def test_cli_baseline_is_status_2(capsys):
    assert main(["ablate", "simple_baseline"]) == 2
    assert "nn.enabled" in capsys.readouterr().err


def test_a_scenario_with_one_command_per_output_is_ablated_too():
    """Vector commands (two outputs, two controls): every variant flies, and taking the whole NN
    away costs more than the materiality bound (the baseline misses the paper's 2.5 % there)."""
    from bench.studies.ablation import ablate
    abl = ablate("two_axis_augmented", {"duration_s": 5.0})
    assert {row["variant"] for row in abl.rows} >= {"shipped", "learning_off", "robust_off", "nn_off"}
    assert abl.row("nn_off")["peak_error_pct"] > abl.row("shipped")["peak_error_pct"] + abl.materiality_pct
