"""``bench view``: the HTML page of real short runs, its data encoding, and the page in headless Chromium.

The browser tests open the page through chromedriver (Debian's ``chromium`` and
``chromium-driver``, installed by ``.ci/run``) and skip, saying why, only when those
cannot be found.
"""

from __future__ import annotations

import json
import re
import shutil
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

pytest.importorskip("bokeh", reason="bench view needs bokeh (pip install -e '.[view]')")

from bench.cli import main  # noqa: E402
from bench.analysis.compare import RunLog, load_runs  # noqa: E402
from bench.flight.experiment import run_scenario  # noqa: E402
from bench.figures.html_view import (ENVELOPE_BUCKETS, RAW_POINTS, build_view_html,  # noqa: E402
                             decode_column, encode_column, write_view)

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")
CHROMEDRIVER = shutil.which("chromedriver")
#: every browser test's skip reason starts so; tests/conftest.py counts them at the end of the run
BROWSER_SKIP = "browser test:"


@pytest.fixture(scope="module")
def runs_dir(tmp_path_factory):
    """Two-second simple-example runs, baseline and augmented (comparable)."""
    root = tmp_path_factory.mktemp("view_runs")
    for name in ("simple_baseline", "simple_augmented"):
        run_scenario(name, {"duration_s": 2}, out_dir=root / name, plots=False)
    return root


def _synthetic(n: int = 40_001, dt: float = 0.0025, departed_at: float | None = None) -> RunLog:
    """A 100-s, 400-Hz log: y with one one-sample spike and a 200-Hz chatter burst at 50-52 s."""
    t = np.arange(n) * dt
    y = 0.1 * np.sin(0.5 * t)
    spike_k = 12_345
    y[spike_k] = 7.0
    chatter = (t >= 50.0) & (t < 52.0)
    y[chatter] += 0.5 * (-1.0) ** np.arange(chatter.sum())
    frame = pd.DataFrame({"time_s": t, "y_cmd": np.zeros(n), "y_model": np.zeros(n), "y": y,
                          "u": -y})
    frame.attrs["metadata"] = {"scenario_name": "synthetic", "dt_s": dt, "output_label": "y",
                               "scenario": {"duration_s": (n - 1) * dt}}
    frame.attrs["summary"] = {"run": {"departed": departed_at is not None, "departure_time_s": departed_at,
                                      "departure_reason": "test" if departed_at is not None else None}}
    return RunLog("synthetic", frame)


# ----------------------------------------------------------------------------- the page, no browser
def test_view_of_real_run_names_its_traces(runs_dir):
    page = build_view_html(load_runs([runs_dir / "simple_augmented"]))
    for name in ("y_cmd", "y_model", "e = y_model - y", "u_adaptive", "nn_weight_norm", "x1", "delta"):
        assert f'"name":"{name}"' in page, name      # a renderer of that name in the page's document


def test_view_loads_no_script_from_the_network(runs_dir):
    page = build_view_html(load_runs([runs_dir / "simple_baseline", runs_dir / "simple_augmented"]))
    assert not re.search(r"<script[^>]*\bsrc\s*=", page, re.I)
    assert not re.search(r"<link[^>]*\bhref\s*=\s*[\"']?https?:", page, re.I)


def test_a_label_cannot_close_the_script_that_carries_the_data():
    run = _synthetic()
    run.label = "evil </script><script>alert(1)</script>"
    page = build_view_html([run])
    data = re.search(r'<script type="application/json" id="bench-view-data">(.*?)</script>', page, re.S)
    assert json.loads(data.group(1))["layout"]["run_labels"] == [f"run 1: {run.label}"]


def test_encoding_keeps_a_one_sample_spike_exactly():
    y = np.zeros(40_001)
    y[777] = 7.0
    y[778] = -3.0
    back = decode_column(encode_column(y), y.size)
    assert back[777] == 7.0 and back[778] == -3.0


def test_encoding_error_is_within_half_a_quantisation_step():
    y = np.random.default_rng(0).normal(size=10_000)
    enc = encode_column(y)
    assert np.max(np.abs(decode_column(enc, y.size) - y)) <= 0.5 * enc["step"] * (1 + 1e-9)


def test_encoding_keeps_non_finite_samples_as_gaps():
    y = np.array([0.0, 1.0, np.nan, np.inf, 2.0])
    back = decode_column(encode_column(y), y.size)
    assert np.isnan(back[2]) and np.isnan(back[3]) and back[4] == 2.0


def test_view_cli_refuses_a_directory_without_a_log(tmp_path, capsys):
    assert main(["view", str(tmp_path)]) == 2
    assert "no log.parquet" in capsys.readouterr().err


def test_view_cli_writes_the_page_next_to_the_run(runs_dir):
    run = runs_dir / "simple_augmented"
    assert main(["view", str(run)]) == 0
    assert (run / "view.html").read_text().lstrip().lower().startswith("<!doctype html")


@pytest.mark.parametrize("name", ["summary.json", "log.parquet", ""])
def test_view_cli_refuses_an_out_over_a_file_of_a_run_it_shows(runs_dir, name, capsys):
    run = runs_dir / "simple_baseline"
    before = {p.name: p.read_bytes() for p in run.iterdir() if p.is_file()}
    out = run / name if name else run
    assert main(["view", str(runs_dir / "simple_augmented"), str(run), "--out", str(out)]) == 2
    assert f"--out {out}: would overwrite the run" in capsys.readouterr().err
    assert {p.name: p.read_bytes() for p in run.iterdir() if p.is_file()} == before


def test_view_cli_refuses_an_out_named_for_another_format(runs_dir, tmp_path, capsys):
    assert main(["view", str(runs_dir / "simple_baseline"), "--out", str(tmp_path / "s.json")]) == 2
    assert "a .json name for an HTML page (expected a .html name)" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("pct", ["-5", "nan", "inf", "0"])
def test_view_cli_refuses_a_tolerance_that_is_not_a_positive_finite_number(runs_dir, tmp_path, pct, capsys):
    out = tmp_path / "v.html"
    runs = [str(runs_dir / "simple_baseline"), str(runs_dir / "simple_augmented")]
    assert main(["view", *runs, "--tolerance-pct", pct, "--out", str(out)]) == 2
    assert f"--tolerance-pct {float(pct):g}: expected a positive, finite" in capsys.readouterr().err
    assert not out.exists()


def test_view_cli_warns_as_compare_does_of_runs_that_cannot_be_compared(runs_dir, tmp_path, capsys):
    short = tmp_path / "short"
    run_scenario("simple_baseline", {"duration_s": 1}, out_dir=short, plots=False)
    out = tmp_path / "v.html"
    assert main(["view", str(runs_dir / "simple_baseline"), str(short), "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert "bench view: warning: these runs cannot be compared, so the page draws no difference" in err
    assert "'simple_baseline' and 'short': durations differ (2 s vs 1 s)" in err
    assert main(["view", str(runs_dir / "simple_baseline"), str(runs_dir / "simple_augmented"),
                 "--out", str(out)]) == 0
    assert "warning" not in capsys.readouterr().err


def _page(runs, **kw) -> dict:
    from bench.figures.html_view import page_data
    return page_data(runs, **kw)


def _decoded(data: dict, run: int, column: str) -> np.ndarray:
    r = data["runs"][run]
    return decode_column(r["columns"][column], r["n"])


def test_the_views_tracking_error_has_the_sign_of_the_figures(runs_dir):
    """One convention: the view's error is y_model - y, as the overlay figure's e = y_m - y
    (and the per-run figure's e = z_m - z)."""
    from bench.figures.compare_plots import fig_overlay_errors
    runs = load_runs([runs_dir / "simple_baseline"])
    f = runs[0].frame
    expected = f["y_model"].to_numpy() - f["y"].to_numpy()
    assert np.ptp(expected) > 0
    enc_step = encode_column(expected)["step"]
    np.testing.assert_allclose(_decoded(_page(runs), 0, "tracking_error"), expected, atol=enc_step)
    fig = fig_overlay_errors(runs)
    line = fig.axes[0].lines[0]
    x, y = np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)
    np.testing.assert_allclose(y, np.interp(x, f["time_s"].to_numpy(), expected), atol=1e-12)


def test_a_comparison_draws_a_shared_command_once_and_no_all_zero_control(runs_dir):
    data = _page(load_runs([runs_dir / "simple_baseline", runs_dir / "simple_augmented"]))
    names = [t["name"] for t in data["traces"]]
    for col in ("y_cmd", "y_model"):
        drawn = [t for t in data["traces"] if t["column"] == col]
        assert len(drawn) == 1 and drawn[0]["runs"] == [0, 1], (col, names)
    # the baseline's adaptive control is zero throughout: not drawn, and the header says so
    assert not [t for t in data["traces"] if t["run"] == 0 and t["column"] == "u_adaptive"]
    assert [t for t in data["traces"] if t["run"] == 1 and t["column"] == "u_adaptive"]
    assert "Not drawn, zero throughout" in data["layout"]["header_html"]
    controls = [t for t in data["traces"] if t["column"].startswith("u")]
    assert len({t["color"] for t in controls}) == len(controls)      # each control its own shade


def test_a_log_without_a_column_draws_the_others(runs_dir):
    """A law without the NN's columns (another adaptive law, or none): the page is built
    from the columns the log has."""
    run = load_runs([runs_dir / "simple_augmented"])[0]
    nn_cols = [c for c in run.frame.columns if c.startswith("nn_")]
    assert nn_cols
    frame = run.frame.drop(columns=nn_cols)
    frame.attrs = run.frame.attrs
    data = _page([RunLog("no_nn", frame)])
    assert not [t for t in data["traces"] if t["column"].startswith("nn_")]
    assert [t for t in data["traces"] if t["column"] == "y"]


def test_the_band_is_drawn_only_on_the_comparison_its_claim_judges(tmp_path):
    """The nearly_identical claim judges the 300-ft/s pair: its band, named, there only; the
    600-ft/s comparison, where no claim says identical, has none."""
    from bench.report import load_paper
    claim = next(c for c in load_paper()["claims"] if c["kind"] == "nearly_identical")
    pct = claim["criteria"]["max_difference_pct"]["value"]

    def pair(speed: int) -> list[RunLog]:
        out = []
        for variant, y_m_peak in (("baseline", 0.1), ("augmented", 0.2)):
            frame = _synthetic().frame
            frame = frame.assign(y_model=y_m_peak * np.sin(frame["time_s"].to_numpy()))
            frame.attrs["metadata"] = {"scenario_name": f"flying_wing_{speed}_{variant}", "dt_s": 0.0025,
                                       "output_label": "y", "scenario": {"duration_s": 100.0}}
            frame.attrs["summary"] = {"run": {"departed": False}}
            out.append(RunLog(variant, frame))
        return out

    judged = _page(pair(300))
    band = [p["band"] for p in judged["layout"]["panels"] if p["band"] is not None]
    assert band == [pytest.approx(pct / 100 * 0.2, rel=1e-3)]     # of the case's peak |y_model|
    assert claim["id"] in judged["layout"]["header_html"]
    other = _page(pair(600))
    assert all(p["band"] is None for p in other["layout"]["panels"])
    assert "shaded band" not in other["layout"]["header_html"]


def test_the_page_title_names_the_scenario_and_the_run(runs_dir, tmp_path):
    import shutil
    run_dir = tmp_path / "a"
    shutil.copytree(runs_dir / "simple_augmented", run_dir)
    page = build_view_html(load_runs([run_dir]))
    assert "<title>simple_augmented (run a)</title>" in page


# ----------------------------------------------------------------------------- in headless Chromium
@pytest.fixture(scope="module")
def browser():
    webdriver = pytest.importorskip("selenium.webdriver",
                                    reason=f"{BROWSER_SKIP} selenium not installed (pip install -e '.[test]')")
    if not CHROMIUM or not CHROMEDRIVER:
        pytest.skip(f"{BROWSER_SKIP} headless Chromium not found "
                    "(apt-get install chromium chromium-driver; .ci/run does)")
    from selenium.webdriver.chrome.service import Service
    opts = webdriver.ChromeOptions()
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                "--window-size=1500,1300"):
        opts.add_argument(arg)
    opts.binary_location = CHROMIUM
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})     # the page's console
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=opts)
    yield driver
    driver.quit()


_RENDERED = """
const views = Bokeh.index.all_views ? [...Bokeh.index.all_views()] : [];
return views.filter(v => v.constructor.__name__ === 'GlyphRendererView' && v.model.visible)
            .map(v => [v.model.name, v.model.data_source.data.x.length]);
"""


def _open(driver, path: Path, timeout_s: float = 30.0):
    """Load the page and wait until its script has drawn every visible trace."""
    driver.get(path.resolve().as_uri())
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if driver.execute_script("return document.body.dataset.benchTraces || null"):
            return driver.execute_script(_RENDERED)
        time.sleep(0.1)
    raise AssertionError(f"{path}: the page did not draw its traces within {timeout_s} s")


def _trace_data(driver, name: str) -> tuple[np.ndarray, np.ndarray]:
    xy = driver.execute_script("""
        const r = [...Bokeh.documents[0].all_models].find(m => m.constructor.__name__ === 'GlyphRenderer'
                                                             && m.name === arguments[0]);
        return [Array.from(r.data_source.data.x), Array.from(r.data_source.data.y)];""", name)
    return np.asarray(xy[0], dtype=float), np.asarray(xy[1], dtype=float)


def _zoom(driver, start: float, end: float) -> None:
    driver.execute_script("""
        const xr = Bokeh.documents[0].get_model_by_name('time');
        document.body.dataset.benchTraces = '';
        xr.setv({start: arguments[0], end: arguments[1]});""", start, end)
    deadline = time.monotonic() + 10
    while not driver.execute_script("return document.body.dataset.benchTraces || null"):
        assert time.monotonic() < deadline, "the page did not redraw after the zoom"
        time.sleep(0.05)


def test_browser_draws_the_default_traces_of_a_real_run(browser, runs_dir, tmp_path):
    page = write_view(load_runs([runs_dir / "simple_augmented"]), tmp_path / "single.html")
    drawn = dict(_open(browser, page))
    browser.save_screenshot(str(tmp_path / "single.png"))
    assert {"y_cmd", "y_model", "y", "e = y_model - y", "u", "u_nominal", "u_adaptive"} <= set(drawn)
    assert all(n > 0 for n in drawn.values())


def test_browser_draws_the_difference_of_two_runs(browser, runs_dir, tmp_path):
    page = write_view(load_runs([runs_dir / "simple_baseline", runs_dir / "simple_augmented"]),
                      tmp_path / "compare.html")
    drawn = dict(_open(browser, page))
    browser.save_screenshot(str(tmp_path / "compare.png"))
    assert drawn.get("run 2 - run 1: y", 0) > 0


def test_browser_envelope_keeps_a_one_sample_spike(browser, tmp_path):
    page = write_view([_synthetic()], tmp_path / "spike.html")
    _open(browser, page)
    x, y = _trace_data(browser, "y")
    assert x.size <= 2 * ENVELOPE_BUCKETS + 2      # decimated: 40,001 samples in view
    assert np.nanmax(y) == pytest.approx(7.0, abs=1e-12)


def test_browser_zoom_shows_every_sample_of_the_chatter(browser, tmp_path):
    run = _synthetic()
    page = write_view([run], tmp_path / "chatter.html")
    _open(browser, page)
    _zoom(browser, 50.5, 51.0)
    x, y = _trace_data(browser, "y")
    t = run.frame["time_s"].to_numpy()
    inside = (t >= 50.5) & (t <= 51.0)
    assert x.size <= RAW_POINTS
    drawn_inside = (x >= 50.5) & (x <= 51.0)
    # every sample of the window is drawn, each within a quantisation step of the log
    np.testing.assert_allclose(x[drawn_inside], t[inside], atol=1e-9)
    half_step = 0.5 * encode_column(run.frame["y"].to_numpy())["step"] * (1 + 1e-9)
    np.testing.assert_allclose(y[drawn_inside], run.frame["y"].to_numpy()[inside], rtol=0, atol=half_step)


def test_browser_marks_the_departure(browser, tmp_path):
    page = write_view([_synthetic(departed_at=61.25)], tmp_path / "departed.html")
    _open(browser, page)
    spans = browser.execute_script("""
        return [...Bokeh.documents[0].all_models]
            .filter(m => m.constructor.__name__ === 'Span' && m.dimension === 'height' && m.location !== null)
            .map(m => m.location);""")
    assert 61.25 in spans


def test_a_run_without_chromium_says_so_at_its_end(tmp_path):
    """``pytest -q`` hides skip reasons: the run's last lines say the browser tests skipped."""
    import os
    import subprocess
    import sys
    env = dict(os.environ, PATH=str(tmp_path))      # no chromium, no chromedriver on PATH
    out = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                          f"{Path(__file__)}::test_browser_marks_the_departure"],
                         cwd=Path(__file__).parents[1], env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
    tail = out.stdout.strip().splitlines()[-2:]
    assert any("1 browser tests of the interactive view" in line and "headless Chromium not found" in line
               and "apt-get install chromium chromium-driver" in line for line in tail), out.stdout


def test_browser_loads_a_comparison_without_a_console_warning(browser, runs_dir, tmp_path):
    """Hidden panels used to log Bokeh's "could not set initial ranges" once each per load."""
    page = write_view(load_runs([runs_dir / "simple_baseline", runs_dir / "simple_augmented"]),
                      tmp_path / "compare.html")
    browser.get_log("browser")                      # drop what earlier pages logged
    _open(browser, page)
    messages = [e["message"] for e in browser.get_log("browser") if e["level"] in ("WARNING", "SEVERE")]
    assert messages == []


def _plot_centre(driver) -> tuple[int, int]:
    """Viewport coordinates of the middle of the first visible plot's frame."""
    return tuple(driver.execute_script("""
        const v = [...Bokeh.index.all_views()].find(v => v.model.constructor.__name__ === 'Figure' && v.model.visible);
        const r = v.el.getBoundingClientRect(), f = v.frame.bbox;
        return [Math.round(r.left + (f.x0 + f.x1) / 2), Math.round(r.top + (f.y0 + f.y1) / 2)];"""))


def test_browser_double_click_after_a_wheel_zoom_goes_back_to_the_whole_run(browser, tmp_path):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.actions.action_builder import ActionBuilder
    from selenium.webdriver.common.actions.wheel_input import ScrollOrigin
    page = write_view([_synthetic()], tmp_path / "zoom.html")
    _open(browser, page)
    x, y = _plot_centre(browser)
    span = "const xr = Bokeh.documents[0].get_model_by_name('time'); return [xr.start, xr.end];"
    whole = browser.execute_script(span)
    ActionChains(browser).scroll_from_origin(ScrollOrigin.from_viewport(x, y), 0, -400).perform()
    deadline = time.monotonic() + 10
    while browser.execute_script(span) == whole:
        assert time.monotonic() < deadline, "the wheel did not zoom"
        time.sleep(0.05)
    zoomed = browser.execute_script(span)
    assert zoomed[1] - zoomed[0] < whole[1] - whole[0]
    actions = ActionBuilder(browser)
    actions.pointer_action.move_to_location(x, y).double_click()
    actions.perform()
    deadline = time.monotonic() + 10
    while browser.execute_script(span) != whole:
        assert time.monotonic() < deadline, f"double-click left the range at {browser.execute_script(span)}"
        time.sleep(0.05)


def test_browser_draws_a_page_that_loads_the_shared_bokehjs(browser, runs_dir, tmp_path):
    """bench reproduce's pages load one BokehJS file beside them, by a relative path."""
    from bench.figures.html_view import write_shared_scripts
    shared = write_shared_scripts(tmp_path)
    page = write_view(load_runs([runs_dir / "simple_augmented"]), tmp_path / "case" / "view.html",
                      shared_scripts=shared)
    assert "<script src=\"../view_scripts/" in page.read_text()
    drawn = dict(_open(browser, page))
    assert drawn.get("y", 0) > 0
