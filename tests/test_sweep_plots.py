"""The sweep map: units from key names, departures and failures marked, the ratio panel."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from bench.figures.sweep_plots import axis_label, collapse, map_figure, ratio_frame


def _table() -> pd.DataFrame:
    rows = []
    for i, (v, x, y, status, err) in enumerate([
            ("baseline", 300, 0, "ok", 0.1), ("augmented", 300, 0, "ok", 0.01),
            ("baseline", 600, 0, "departed", 1.0), ("augmented", 600, 0, "ok", 0.02),
            ("baseline", 300, 5000, "ok", 0.2), ("augmented", 300, 5000, "error", None),
            ("baseline", 600, 5000, "ok", 0.1), ("augmented", 600, 5000, "ok", 0.2)]):
        rows.append({"case": i, "variant": v, "plant.speed_fps": x, "plant.altitude_ft": y, "status": status,
                     "departed": status == "departed", "departure_time_s": 57.0 if status == "departed" else None,
                     "rms_tracking_error": err})
    return pd.DataFrame(rows)


def test_axis_labels_carry_the_unit_of_the_key_name():
    assert axis_label("plant.speed_fps") == "speed, ft/s  (plant.speed_fps)"
    assert axis_label("controller.omega_n_rad_s").startswith("omega n, rad/s")
    assert axis_label("nn.gamma1") == "nn.gamma1"


def test_ratio_marks_who_departed_and_skips_failed_pairs():
    cells = collapse(_table(), "plant.speed_fps", "plant.altitude_ft", "rms_tracking_error")
    r = ratio_frame(cells, "plant.speed_fps", "plant.altitude_ft").set_index(
        ["plant.speed_fps", "plant.altitude_ft"])
    assert abs(r.loc[(300, 0), "ratio"] - 0.1) < 1e-12
    assert abs(r.loc[(600, 5000), "ratio"] - 2.0) < 1e-12
    assert r.loc[(600, 0), "departed_b"] and not r.loc[(600, 0), "departed_a"]
    assert pd.isna(r.loc[(600, 0), "ratio"]) and pd.isna(r.loc[(300, 5000), "ratio"])


def test_map_has_variant_panels_ratio_and_marked_cells(tmp_path):
    fig = map_figure(_table(), "plant.speed_fps", "plant.altitude_ft", "rms_tracking_error", "test", [])
    titles = [ax.get_title() for ax in fig.axes]
    assert titles[:3] == ["baseline", "augmented", "augmented / baseline"]
    texts = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert "dep.\n57 s" in texts and "error" in texts and "NN\nsaves" in texts
    assert fig.axes[0].get_xlabel().startswith("speed, ft/s")
    width, height = fig.canvas.get_width_height()
    fig.savefig(tmp_path / "map.png")
    plt.close(fig)
    import matplotlib.image
    png = matplotlib.image.imread(tmp_path / "map.png")
    assert png.shape[:2] == (height, width)                   # the whole figure was written
    drawn = np.any(png[..., :3] < 0.9, axis=-1)               # not near-white: something drawn
    assert 0.05 < drawn.mean() < 0.95, drawn.mean()           # panels drawn, not a blank page


def test_an_exact_zero_is_drawn_at_the_bottom_of_the_scale_not_as_a_failed_case():
    """A log colour scale has no place for 0 (a run that tracked exactly): the cell takes the
    scale's lowest colour, where before it showed the background grey that marks a failed case."""
    table = _table()
    table.loc[0, "rms_tracking_error"] = 0.0                  # baseline at (300 ft/s, 0 ft)
    fig = map_figure(table, "plant.speed_fps", "plant.altitude_ft", "rms_tracking_error", "test", [])
    image = fig.axes[0].images[0]
    cell = image.get_array()[0, 0]                             # row: 0 ft, column: 300 ft/s
    plt.close(fig)
    assert not np.ma.is_masked(cell) and cell == image.norm.vmin


def test_a_map_of_a_metric_the_table_lacks_is_named_and_not_drawn(tmp_path):
    from types import SimpleNamespace
    from bench.figures.sweep_plots import map_problem, write_sweep_figures
    spec = SimpleNamespace(x="plant.speed_fps", y="plant.altitude_ft", metric="rms_trackng_error")
    sweep = SimpleNamespace(sweep=SimpleNamespace(map=spec, varied_keys=[spec.x, spec.y], description="t"),
                            path=tmp_path / "s.yaml", name="s")
    problem = map_problem(_table(), sweep)
    assert "key 'map.metric': 'rms_trackng_error' is not a column" in problem and "rms_tracking_error" in problem
    assert write_sweep_figures(_table(), sweep, tmp_path) == [] and not (tmp_path / "map.png").exists()
