"""Static figures: paper numbers only where the figure corresponds, legends clear of the data,
coincident traces distinguishable, the y_aug - y_base difference drawn with Fig. 9's error sign."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from bench.analysis.compare import load_runs
from bench.figures.decimate import envelope
from bench.figures.compare_plots import OVERLAYS, fig_overlay_difference, fig_overlay_errors
from bench.flight.experiment import run_scenario
from bench.io.log import load_log
from bench.figures.plots import FIGURES, overlap_styles
from bench.config.scenario import load_scenario

#: The paper's captions (Figs. 5-19): figure -> (plant, speed ft/s or None, NN on?, bench figure).
#: Fig. 14 shows baseline and augmented together, so both runs may carry it.
PAPER_CAPTIONS = {
    5: ("simple", None, False, "response"), 6: ("simple", None, False, "phase"),
    7: ("simple", None, True, "response"), 8: ("simple", None, True, "phase"),
    9: ("simple", None, True, "errors"), 10: ("simple", None, True, "uncertainty"),
    11: ("simple", None, True, "controls"), 12: ("simple", None, True, "weights"),
    14: ("flying_wing", 300.0, None, "response"), 15: ("flying_wing", 300.0, True, "controls"),
    16: ("flying_wing", 600.0, False, "response"), 17: ("flying_wing", 600.0, True, "response"),
    18: ("flying_wing", 600.0, True, "elevon"), 19: ("flying_wing", 600.0, True, "controls"),
}
SHIPPED = ["simple_baseline", "simple_augmented", "flying_wing_300_baseline", "flying_wing_300_augmented",
           "flying_wing_600_baseline", "flying_wing_600_augmented"]


@pytest.mark.parametrize("name", SHIPPED)
def test_paper_figure_numbers_only_on_the_figures_that_correspond(name):
    scenario, _ = load_scenario(name)
    plant = "simple" if scenario.plant.type.startswith("simple") else scenario.plant.type
    speed = getattr(scenario.plant, "speed_fps", None)
    for figure, number in scenario.paper_figures.items():
        c_plant, c_speed, c_nn, c_figure = PAPER_CAPTIONS[number]
        assert (plant, speed, figure) == (c_plant, c_speed, c_figure), (name, figure, number)
        assert c_nn is None or c_nn == scenario.nn.enabled, (name, figure, number)


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    root = tmp_path_factory.mktemp("runs")
    for label, scenario in (("base", "simple_baseline"), ("aug", "simple_augmented")):
        run_scenario(scenario, {"duration_s": 5}, out_dir=root / label, plots=False)
    return root, load_runs([root / "base", root / "aug"])


def _legends_clear_of_axes(fig):
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes:
        legend = ax.get_legend()
        if legend is not None:
            lb, ab = legend.get_window_extent(renderer), ax.get_window_extent(renderer)
            assert lb.x0 >= ab.x1, f"legend over the data of '{ax.get_ylabel()}'"


def test_run_figure_legends_sit_outside_the_axes(pair):
    root, _ = pair
    frame = load_log(root / "aug")
    for name, (needs, draw) in FIGURES.items():
        if all(c in frame.columns for c in needs):
            _legends_clear_of_axes(draw(frame))


def test_overlay_legends_sit_outside_the_axes(pair):
    _, runs = pair
    for draw in OVERLAYS.values():
        fig = draw(runs)
        if fig is not None:
            _legends_clear_of_axes(fig)


def test_coincident_traces_get_different_widths_and_dashes():
    styles = overlap_styles(4)
    assert len({s["lw"] for s in styles}) == 4 and len({str(s["ls"]) for s in styles}) == 4
    assert [s["zorder"] for s in styles] == sorted(s["zorder"] for s in styles)   # narrower on top
    assert all(a["lw"] > b["lw"] for a, b in zip(styles, styles[1:]))


def test_difference_overlay_draws_y_aug_minus_y_base(pair):
    _, (base, aug) = pair
    fig = fig_overlay_difference([base, aug])
    (line,) = [ln for ln in fig.axes[0].get_lines() if ln.get_label().startswith("aug")]
    expected = aug.frame["y"].to_numpy() - base.frame["y"].to_numpy()
    scale = float(base.metadata.get("output_display", {}).get("scale", 1.0) or 1.0)
    # drawn as its display envelope (bench.figures.decimate): the same samples, thinned
    np.testing.assert_allclose(line.get_ydata(), envelope(aug.frame["time_s"], scale * expected)[1])


def test_error_overlay_has_fig9_sign_e_equals_model_minus_plant(pair):
    _, (base, aug) = pair
    fig = fig_overlay_errors([base, aug])
    line = [ln for ln in fig.axes[0].get_lines() if ln.get_label() == "aug"][0]
    expected = aug.frame["y_model"].to_numpy() - aug.frame["y"].to_numpy()
    np.testing.assert_allclose(line.get_ydata(), envelope(aug.frame["time_s"], expected)[1])


def test_compare_writes_the_interactive_view_beside_its_table(pair, tmp_path):
    from bench.cli import main

    root, _ = pair
    out = tmp_path / "cmp"
    assert main(["compare", str(root / "base"), str(root / "aug"), "--out", str(out)]) == 0
    html = (out / "view.html").read_text()
    assert (out / "metrics.csv").exists() and "base" in html and "aug" in html


def _axes_width_px(fig) -> float:
    fig.canvas.draw()
    return fig.axes[0].get_window_extent(fig.canvas.get_renderer()).width


def test_the_difference_overlay_is_as_wide_as_the_other_overlays(pair):
    """A legend label naming both runs squeezed the plot to about two thirds of the width."""
    from bench.figures.compare_plots import fig_overlay_response
    root, _ = pair
    long_names = []
    for src, name in ((root / "base", "flying_wing_600_baseline"), (root / "aug", "flying_wing_600_augmented")):
        run = load_runs([src])[0]
        run.label = name
        long_names.append(run)
    diff, response = fig_overlay_difference(long_names), fig_overlay_response(long_names)
    assert _axes_width_px(diff) >= _axes_width_px(response)
    assert "flying_wing_600_augmented minus flying_wing_600_baseline" in diff.axes[0].get_title()


def test_the_elevon_figure_draws_the_command_over_the_position_and_says_how_far_apart():
    from bench.figures.plots import fig_elevon
    t = np.arange(0, 10, 0.01)
    pos = np.sin(t)
    frame = pd.DataFrame({"time_s": t, "elevon_cmd_deg": pos + 0.02, "elevon_pos_deg": pos,
                          "elevon_rate_deg_s": np.cos(t)})
    fig = fig_elevon(frame)
    lines = {ln.get_label(): ln for ln in fig.axes[0].get_lines()}
    assert lines["command"].get_zorder() > lines["position"].get_zorder()
    assert lines["command"].get_linewidth() < lines["position"].get_linewidth()
    assert any("peak 0.02 deg" in t.get_text() for t in fig.axes[0].texts)


def test_weights_that_lie_on_one_another_are_named_on_the_figure():
    from bench.figures.plots import coincident_columns, fig_weights
    t = np.arange(0, 10, 0.01)
    w = np.sin(t)
    frame = pd.DataFrame({"time_s": t, "nn_w2_0": 2 * w, "nn_w2_1": w, "nn_w2_2": w + 0.005,
                          "nn_w2_3": w - 0.004, "nn_weight_norm": np.abs(w)})
    assert coincident_columns(frame, ["nn_w2_0", "nn_w2_1", "nn_w2_2", "nn_w2_3"]) == [
        ["nn_w2_1", "nn_w2_2", "nn_w2_3"]]
    notes = " ".join(t.get_text() for t in fig_weights(frame).axes[0].texts)
    assert "$W_2$[1], $W_2$[2], $W_2$[3]" in notes and "0.009" in notes
    apart = frame.assign(nn_w2_2=w + 0.5)
    assert coincident_columns(apart, ["nn_w2_1", "nn_w2_2"]) == []


def test_a_run_stopped_by_the_user_says_so_in_its_figures_and_view(pair):
    from bench.figures.html_view import page_data
    from bench.figures.plots import fig_response
    root, _ = pair
    frame = load_log(root / "aug")
    frame.attrs["summary"] = {**frame.attrs["summary"],
                              "run": {**frame.attrs["summary"]["run"], "interrupted": True,
                                      "duration_flown_s": 5.0}}
    assert "stopped by the user at t = 5.0 s" in fig_response(frame).axes[0].get_title()
    from bench.analysis.compare import RunLog
    assert "stopped by the user" in page_data([RunLog("aug", frame)])["layout"]["header_html"]
