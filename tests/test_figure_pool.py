"""Re-used figures: a figure drawn on a wiped one has the pixels of one drawn on a new one."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from bench import figure_pool
from bench.compare import load_runs
from bench.compare_plots import OVERLAYS
from bench.experiment import run_scenario
from bench.plots import FIGURES, save_figure


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Short logs that between them have every figure: the simple example with and without
    the NN, and the flying wing with its elevon, one of them departing (marker and note)."""
    root = tmp_path_factory.mktemp("runs")
    flown = {"base": ("simple_baseline", {"duration_s": 4}),
             "aug": ("simple_augmented", {"duration_s": 4}),
             "wing": ("flying_wing_600_augmented", {"duration_s": 3}),
             "departs": ("flying_wing_600_baseline", {"duration_s": 3, "plant.departure.q_max_deg_s": 0.5})}
    for label, (scenario, overrides) in flown.items():
        run_scenario(scenario, overrides, out_dir=root / label, plots=False)
    return {label: run for label, run in zip(flown, load_runs([root / label for label in flown]))}


def _drawings(runs):
    """(name, draw) of every run figure of every log and every overlay of two pairs."""
    out = []
    for label, run in runs.items():
        for name, (needs, draw) in FIGURES.items():
            if all(c in run.frame.columns for c in needs):
                out.append((f"{label}/{name}", lambda draw=draw, run=run: draw(run.frame)))
    for pair in (("base", "aug"), ("departs", "wing")):
        for name, draw in OVERLAYS.items():
            out.append((f"{'-'.join(pair)}/overlay_{name}",
                        lambda draw=draw, pair=pair: draw([runs[p] for p in pair])))
    return out


def _pixels(fig, path) -> np.ndarray:
    save_figure(fig, path)
    return np.asarray(Image.open(path).convert("RGB"))


def test_every_figure_drawn_on_a_reused_figure_has_the_pixels_of_a_new_one(runs, tmp_path):
    drawings = [(name, draw) for name, draw in _drawings(runs)]
    fresh, seen = {}, set()
    for name, draw in drawings:
        figure_pool.empty()                      # nothing to re-use: a new figure
        fig = draw()
        if fig is not None:
            seen.add(id(fig))
            fresh[name] = _pixels(fig, tmp_path / "fresh.png")
    figure_pool.empty()
    reused = 0
    for name, draw in drawings + drawings[::-1]:  # each after figures of other kinds, then again
        fig = draw()
        if fig is None:
            continue
        reused += id(fig) in seen
        seen.add(id(fig))
        np.testing.assert_array_equal(_pixels(fig, tmp_path / "reused.png"), fresh[name], err_msg=name)
    assert reused > len(fresh)                   # most of the second pass drew on used figures


def test_a_taken_figure_comes_back_wiped():
    figure_pool.empty()
    fig, (ax,) = figure_pool.take(1, (4.0, 3.0), 100)
    ax.plot([0, 1], [0, 5], label="trace")
    ax.legend()
    ax.set_ylim(-10, 10)
    ax.set_xlabel("time [s]", fontsize=5)
    ax.set_title("a title")
    figure_pool.give_back(fig)
    again, (ax2,) = figure_pool.take(1, (4.0, 3.0), 100)
    assert again is fig and ax2 is ax
    assert not ax.lines and ax.get_legend() is None and ax.get_title() == "" and ax.get_xlabel() == ""
    assert ax.get_autoscaley_on() and ax.xaxis.label.get_fontsize() != 5


def test_another_layout_or_a_figure_not_taken_is_not_handed_out():
    import matplotlib.pyplot as plt
    figure_pool.empty()
    fig, _ = figure_pool.take(1, (4.0, 3.0), 100)
    figure_pool.give_back(fig)
    other, _ = figure_pool.take(2, (4.0, 3.0), 100)
    assert other is not fig
    foreign = plt.figure()
    figure_pool.give_back(foreign)               # not from take(): left alone
    plt.close(foreign)
    assert figure_pool.take(1, (4.0, 3.0), 100)[0] is fig
