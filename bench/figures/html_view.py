"""Interactive HTML view of one or more run logs: a self-contained signal browser (Bokeh).

Built from loaded logs only (:func:`bench.io.log.load_log` / :class:`bench.analysis.compare.RunLog`),
never from the simulation::

    from bench.analysis.compare import load_runs
    from bench.figures.html_view import write_view
    write_view(load_runs(["runs/simple_baseline", "runs/simple_augmented"]), "view.html")

The page has a signal picker (check boxes grouped as tracking, errors, controls, NN,
plant channels, difference), stacked panels sharing one time axis (zoom or pan one and
all follow, a shared vertical cursor), hover values, legends to the right of the plots
(never over data), and dotted vertical lines at each run's departure time
(``summary.json`` ``run.departure_time_s``).  With two or more runs a *difference*
panel draws ``y`` of run k minus ``y`` of run 1, with a shaded band only where a claim
judges those runs identical (:func:`claim_band`: that claim's criterion, named) or the
caller gives a tolerance.  The tracking error is ``e = y_model - y``, the sign of the
figures' ``e = z_m - z``.  A column zero throughout is not drawn, and one identical in
several runs is drawn once (:func:`not_drawn`); the header says which.

Data and decimation
-------------------
Every column (in display units, see :func:`column_unit`) is embedded once at full
resolution, quantised to 16 bits over its own range (step ``(max - min) / 65534``:
about 5 significant digits of the range, below a pixel), delta-coded, byte-shuffled and
zlib-compressed (:func:`encode_column`); the browser inflates it with its built-in
``DecompressionStream``.  On every zoom or pan the page redraws each visible trace from
that data for the *visible* time range: at most :data:`RAW_POINTS` samples are drawn as
they are, a longer range as a min/max envelope of :data:`ENVELOPE_BUCKETS` buckets
(each bucket's minimum and maximum at their own times), so spikes and chatter are never
hidden and zooming in shows every sample.  No script is loaded from the network: BokehJS
is inlined, or, for the pages of one output (``bench reproduce``), written once beside them
(:func:`write_shared_scripts`) and loaded by a relative path.

How the page is built
---------------------
Every page is one fixed template (:data:`_PAGE`): the BokehJS bundles (read once per
process), the page's data as JSON (:func:`page_data`: encoded columns, traces, panels,
pickers, header) and one script (:data:`_PAGE_JS`) that builds the Bokeh document from
that data in the browser.  No Bokeh model is built or serialised in Python, which would
cost about a millisecond per model and a page has hundreds (a figure, its axes, tools,
and several models per trace): a page costs about the encoding of its data.
"""

from __future__ import annotations

import base64
import functools
import html
import json
import math
import re
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from bench.analysis.compare import RunLog, check_comparable
from bench.io.atomic_files import atomic_write_text
from bench.io.log import part_of_run
from bench.resources import DATA_DIR
from bench.config.yaml_text import YAMLError, parse_yaml

#: The interactive view's file name beside a run's (or a comparison's) figures.
VIEW_FILE = "view.html"
#: suffixes of the bench's other files: a page named so would pass for one of them
OTHER_SUFFIXES = (".parquet", ".json", ".csv", ".mat", ".png", ".md")
#: a visible range of at most this many samples is drawn sample by sample
RAW_POINTS = 4000
#: a longer visible range is drawn as a min/max envelope of this many buckets (2 points each)
ENVELOPE_BUCKETS = 2000
#: quantisation code of a non-finite sample (finite samples use 0 .. NAN_CODE - 1)
NAN_CODE = 65535
#: zlib level of the encoded columns: 1 encodes a page's data faster than 6, for a larger
#: payload (the inlined BokehJS is most of a page either way)
PAYLOAD_ZLIB_LEVEL = 1
#: the claims file whose ``nearly_identical`` claims give their pair of runs a band
CLAIMS_FILE = DATA_DIR / "paper_claims.yaml"

#: picker groups, in page order
GROUPS = ("tracking", "errors", "controls", "NN", "plant", "difference")
#: columns shown when the page opens (the rest are one click away in the picker)
DEFAULT_ON = {"y_cmd", "y_model", "y", "tracking_error", "u", "u_nominal", "u_adaptive", "diff_y"}

_SUFFIX_UNITS = (("_deg_s", "deg/s"), ("_rad_s", "rad/s"), ("_deg", "deg"), ("_rad", "rad"),
                 ("_fps", "ft/s"), ("_ft", "ft"), ("_psf", "lbf/ft^2"), ("_norm", "normalised"),
                 ("_s", "s"))
_PALETTE = ("#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2",
            "#17becf", "#7f7f7f", "#bcbd22")
_RUN_DASH = ("solid", "dashed", "dotted", "dashdot")
#: height of one legend row (9 pt labels, no spacing): a panel is at least as tall as its legend
_LEGEND_ROW_PX = 20
#: the colours of bench.figures.plots for the tracking traces (command grey, model blue, plant red)
#: run k's colour in a comparison (as bench.figures.compare_plots: first run red, second green, ...)
RUN_COLORS = ("#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf")
#: these columns draw first in their panel: solid in a comparison, where dashes tell signals apart
_SLOT_FIRST = ("y", "tracking_error", "u", "diff_y", "u_nominal", "u_adaptive")
_FIXED_COLORS = {"y_cmd": "#595959", "y_model": "#7fb2dc", "y": "#d62728"}


class ViewUnavailable(RuntimeError):
    """Bokeh, which draws the view, is not installed."""


def _bokeh():
    try:
        import bokeh  # noqa: F401
    except ImportError as exc:
        raise ViewUnavailable("the HTML view needs bokeh: pip install 'nn-augmentation-bench[view]'") from exc


# ----------------------------------------------------------------------------- units, groups
def _indexed(col: str, stem: str) -> int | None:
    """``i`` when ``col`` is ``stem`` + ``_i``; -1 when it is ``stem`` itself; else None."""
    if col == stem:
        return -1
    m = re.fullmatch(re.escape(stem) + r"_(\d+)", col)
    return int(m.group(1)) if m else None


def _output_display(meta: dict) -> tuple[str, float]:
    disp = meta.get("output_display") or {}
    return str(disp.get("label", meta.get("output_label", ""))), float(disp.get("scale", 1.0) or 1.0)


def _bracket_unit(label: str) -> str:
    m = re.search(r"\[([^\]]*)\]\s*$", label)
    return m.group(1) if m else ""


def column_unit(col: str, meta: dict) -> tuple[str, float]:
    """Unit shown for log column ``col`` and the factor from logged to shown values.

    ``y``, ``y_cmd``, ``y_model`` (and ``_i``) take ``metadata["output_display"]`` (e.g.
    deg, factor 57.3 for alpha logged in rad); ``u*`` the ``control_label`` unit; ``e_i``
    and ``z_model_i`` the unit in ``z_labels[i]``; plant channels their name's suffix
    (``_deg_s`` -> deg/s, ``_fps`` -> ft/s, ...); anything else ``""`` (dimensionless,
    or NN units).
    """
    for stem in ("y_cmd", "y_model", "y", "tracking_error", "diff_y"):
        if _indexed(col, stem) is not None:
            label, scale = _output_display(meta)
            return _bracket_unit(label), scale
    for stem in ("u_nominal", "u_adaptive", "u_robust", "u"):
        if _indexed(col, stem) is not None:
            return _bracket_unit(str(meta.get("control_label", ""))), 1.0
    for stem in ("e", "z_model"):
        i = _indexed(col, stem)
        if i is not None and i >= 0:
            labels = meta.get("z_labels") or []
            return (_bracket_unit(str(labels[i])) if i < len(labels) else ""), 1.0
    if col.startswith("nn_") or col == "zeta":     # NN weights and training signal: no unit
        return "", 1.0
    for suffix, unit in _SUFFIX_UNITS:
        if col.endswith(suffix):
            return unit, 1.0
    return "", 1.0


def column_group(col: str) -> str | None:
    """The picker group of a log column (None for ``time_s``)."""
    if col == "time_s":
        return None
    if any(_indexed(col, s) is not None for s in ("y_cmd", "y_model", "y")):
        return "tracking"
    if col == "tracking_error" or any(_indexed(col, s) is not None for s in ("e", "z_model")):
        return "errors"
    if any(_indexed(col, s) is not None for s in ("u_nominal", "u_adaptive", "u_robust", "u")):
        return "controls"
    if col.startswith("nn_") or col == "zeta":
        return "NN"
    if col.startswith("diff_"):
        return "difference"
    return "plant"


def _describe(col: str, meta: dict) -> str:
    """Column name with its unit, as in legends: ``y [deg]``, ``q_deg_s [deg/s]``."""
    unit, _ = column_unit(col, meta)
    if col == "tracking_error":
        col = "e = y_model - y"
    elif col.startswith("diff_"):
        col = f"{col[5:]} - {col[5:]} of run 1"
    return f"{col} [{unit}]" if unit and not col.endswith(f"[{unit}]") else col


@dataclass
class Band:
    """The difference panel's shaded band: ``±pct`` % of the peak ``|y_model|`` of run ``of_run``.

    ``claim`` is the id of the claim whose criterion it is (None: given by the user)."""

    pct: float
    of_run: int
    claim: str | None = None


def claim_band(runs: Sequence[RunLog], path: str | Path = CLAIMS_FILE) -> Band | None:
    """The band of the ``nearly_identical`` claim that judges exactly these runs, if one does.

    A claim of that kind (``flight_300_augmented_identical``) judges one pair of cases, its
    ``baseline`` and its ``case``: the view of those two runs (by their scenarios, in
    either order) draws its ``max_difference_pct`` as the verdict reads it, % of the peak
    ``|y_model|`` of the case's run.  Any other set of runs gets no band (no claim says
    they are identical); None too when the claims file cannot be read.
    """
    if len(runs) != 2:
        return None
    try:
        data = parse_yaml(Path(path).read_text()) or {}
    except (OSError, YAMLError):
        return None
    scenario_of = {c.get("name"): c.get("scenario", c.get("name")) for c in data.get("cases") or []}
    names = [r.scenario_name for r in runs]
    for claim in data.get("claims") or []:
        if claim.get("kind") != "nearly_identical":
            continue
        base, case = scenario_of.get(claim.get("baseline")), scenario_of.get(claim.get("case"))
        pct = (claim.get("criteria") or {}).get("max_difference_pct")
        if pct is None or sorted(names) != sorted([base, case]):
            continue
        return Band(float(pct["value"] if isinstance(pct, dict) else pct), names.index(case), claim.get("id"))
    return None


def page_title(runs: Sequence[RunLog], title: str | None = None) -> str:
    """The page's title: each run's scenario, and its run (directory) name where that differs,
    after ``title`` (a comparison's name) when given."""
    def one(run: RunLog) -> str:
        scenario = run.scenario_name or run.label
        return scenario if run.label in (scenario, "") else f"{scenario} (run {run.label})"
    text = " vs ".join(one(r) for r in runs)
    return f"{title}: {text}" if title else text


# ----------------------------------------------------------------------------- encoding
def encode_column(values: np.ndarray) -> dict:
    """Quantise, delta-code, byte-shuffle and zlib-compress one column for the page.

    Returns ``{"lo", "step", "b64"}``: sample ``k`` is ``lo + q[k] * step`` where ``q``
    (uint16) is the running sum (mod 2**16) of the decoded deltas, and ``q == NAN_CODE``
    marks a non-finite sample.  The column's minimum and maximum are represented exactly
    (``q = 0`` and ``q = NAN_CODE - 1``), so extreme values survive; any other sample is
    within ``step / 2`` of its logged value.
    """
    v = np.asarray(values, dtype=float)
    finite = np.isfinite(v)
    all_finite = bool(finite.all())                  # the usual column: no masked copies
    good = v if all_finite else v[finite]
    lo = float(good.min()) if good.size else 0.0
    hi = float(good.max()) if good.size else 0.0
    step = (hi - lo) / (NAN_CODE - 1) if hi > lo else 1.0
    if all_finite:
        q = np.round((v - lo) / step).astype(np.uint16)
    else:
        q = np.full(v.shape, NAN_CODE, dtype=np.uint16)
        q[finite] = np.round((good - lo) / step).astype(np.uint16)
    delta = np.empty_like(q)
    delta[:1] = q[:1]
    np.subtract(q[1:], q[:-1], out=delta[1:])        # wraps mod 2**16
    octets = delta.astype("<u2", copy=False).view(np.uint8)
    shuffled = octets[0::2].tobytes() + octets[1::2].tobytes()   # low bytes, then high
    return {"lo": lo, "step": step,
            "b64": base64.b64encode(zlib.compress(shuffled, PAYLOAD_ZLIB_LEVEL)).decode("ascii")}


def decode_column(enc: dict, n: int) -> np.ndarray:
    """Inverse of :func:`encode_column` (what the page's script does), for tests and tools."""
    raw = np.frombuffer(zlib.decompress(base64.b64decode(enc["b64"])), dtype=np.uint8)
    delta = (raw[:n].astype(np.uint16) | (raw[n:].astype(np.uint16) << 8))
    q = np.cumsum(delta, dtype=np.uint16)
    out = enc["lo"] + q.astype(float) * enc["step"]
    out[q == NAN_CODE] = np.nan
    return out


def _time_grid(t: np.ndarray) -> tuple[float, float]:
    """``(t0, dt)`` of a uniform time column; ValueError when it is not uniform."""
    if t.size < 2:
        return (float(t[0]) if t.size else 0.0), 1.0
    t0, dt = float(t[0]), float(t[1] - t[0])
    k = np.arange(t.size)
    if not (dt > 0 and np.max(np.abs(t - (t0 + k * dt))) <= 1e-6 * dt):
        raise ValueError("time_s is not a uniform grid; the view needs one step dt_s")
    return t0, dt


# ----------------------------------------------------------------------------- the model of the page
@dataclass
class Trace:
    """One drawn line: a column of one run, in one panel."""

    run: int
    column: str
    group: str
    panel: str
    name: str
    color: str
    dash: str
    width: float
    runs: tuple[int, ...] = ()       # every run this line stands for (a column equal in several)


def _run_columns(runs: Sequence[RunLog]) -> list[dict[str, np.ndarray]]:
    """Per run: column -> values in display units, with the derived columns added."""
    out = []
    ref = runs[0].frame
    for i, run in enumerate(runs):
        f, meta = run.frame, run.metadata
        cols = {}
        for c in f.columns:
            if c == "time_s" or column_group(c) is None:
                continue
            _, k = column_unit(c, meta)
            cols[c] = k * f[c].to_numpy(dtype=float)
        if "y" in f and "y_model" in f:   # the sign of the figures' e = z_m - z (bench/figures/plots.py)
            _, k = column_unit("y", meta)
            cols["tracking_error"] = k * (f["y_model"].to_numpy(dtype=float) - f["y"].to_numpy(dtype=float))
        if i > 0 and "y" in f and "y" in ref:
            n = min(len(f), len(ref))
            _, k = column_unit("y", meta)
            d = np.full(len(f), np.nan)
            d[:n] = k * (f["y"].to_numpy(dtype=float)[:n] - ref["y"].to_numpy(dtype=float)[:n])
            cols["diff_y"] = d
        out.append(cols)
    return out


def _shade(color: str, k: int) -> str:
    """``color`` (``#rrggbb``) for the k-th signal of a panel: full, then lighter by steps."""
    f = (0.0, 0.4, 0.62, 0.78)[k % 4]
    rgb = [int(color[i:i + 2], 16) for i in (1, 3, 5)]
    return "#" + "".join(f"{round(c + (255 - c) * f):02x}" for c in rgb)


def not_drawn(columns: list[dict]) -> tuple[dict[tuple[int, str], int], list[tuple[int, str]]]:
    """The columns no trace of their own is drawn for, by a rule on their values (not names).

    Returns ``(same, zero)``: ``same`` maps ``(run, column)`` to the earlier run whose
    column holds exactly the same samples (drawn once, for both runs); ``zero`` lists the
    ``(run, column)`` that are zero (or non-finite) throughout, such as the adaptive
    control of a baseline (not drawn at all; the header names them), except the
    difference between runs, which is drawn even when zero.  A column a log does not
    have is simply absent.
    """
    same: dict[tuple[int, str], int] = {}
    zero: list[tuple[int, str]] = []
    for i, cols in enumerate(columns):
        for c, v in cols.items():
            if not c.startswith("diff_") and not np.any(np.isfinite(v) & (v != 0)):
                zero.append((i, c))     # (a zero difference between runs is a result: drawn)
                continue
            for j in range(i):
                w = columns[j].get(c)
                if w is not None and w.shape == v.shape and np.array_equal(w, v, equal_nan=True):
                    same[(i, c)] = same.get((j, c), j)
                    break
    return same, zero


def _traces(runs: Sequence[RunLog], columns: list[dict]) -> list[Trace]:
    """The lines of the page.  One run: a colour per signal of a panel, solid.  Several:
    a colour per run (:data:`RUN_COLORS`), lighter and with another dash pattern for each
    further signal of a panel, so a run keeps its hue in every panel; command and model
    keep their own colours (grey, light blue).  A column identical in several runs is
    one trace named for all of them, and a column zero throughout is not drawn
    (:func:`not_drawn`)."""
    multi = len(runs) > 1
    same, zero = not_drawn(columns)
    zero = set(zero)
    shared: dict[tuple[int, str], list[int]] = {}
    for (i, c), j in same.items():
        shared.setdefault((j, c), [j]).append(i)
    traces = []
    slot: dict[tuple[str, str], int] = {}
    for i, (run, cols) in enumerate(zip(runs, columns)):
        # the signals that matter most take the first slots (solid lines in a comparison)
        ordered = sorted(cols, key=lambda c: _SLOT_FIRST.index(c) if c in _SLOT_FIRST else len(_SLOT_FIRST))
        for c in ordered:
            if (i, c) in zero or (i, c) in same:
                continue
            group = column_group(c)
            unit, _ = column_unit(c, run.metadata)
            panel = f"{group} [{unit}]" if unit else group
            if (panel, c) not in slot:
                slot[(panel, c)] = sum(1 for p, q in slot if p == panel and q not in _FIXED_COLORS)
            k = slot[(panel, c)]
            name = _describe(c, run.metadata)
            owners = shared.get((i, c), [i])
            if c == "diff_y":
                name = f"run {i + 1} - run 1: y" + (f" [{unit}]" if unit else "")
            elif multi:   # the header maps run numbers to names
                name = (f"runs {', '.join(str(r + 1) for r in owners)}: " if len(owners) > 1
                        else f"run {i + 1}: ") + name
            if c in _FIXED_COLORS and not (multi and c == "y"):
                color = _FIXED_COLORS[c]
                dash = "solid" if len(owners) > 1 else _RUN_DASH[i % len(_RUN_DASH)]
            elif multi:
                color = _shade(RUN_COLORS[i % len(RUN_COLORS)], k)
                dash = _RUN_DASH[k % len(_RUN_DASH)]
            else:
                color, dash = _PALETTE[k % len(_PALETTE)], "solid"
            width = 3.0 if c == "y_model" else 1.2
            traces.append(Trace(i, c, group, panel, name, color, dash, width, tuple(owners)))
    order = [{c: k for k, c in enumerate(cols)} for cols in columns]
    return sorted(traces, key=lambda t: (t.run, order[t.run][t.column]))   # legends in log order


def _header_html(runs: Sequence[RunLog], band: Band | None, tol_abs: float | None,
                 diff_note: str, hidden: Sequence[tuple[int, str]] = ()) -> str:
    lines = []
    for i, run in enumerate(runs):
        t = run.frame["time_s"].to_numpy()
        dep = (f"<b>departed</b> at t = {run.departure_time_s:.2f} s "
               f"({html.escape(str((run.summary.get('run') or {}).get('departure_reason') or ''))}); "
               f"dotted vertical line" if run.departure_time_s is not None else "stayed in the envelope")
        if (run.summary.get("run") or {}).get("interrupted"):
            dep = f"<b>stopped by the user</b> at t = {t[-1] if t.size else 0:g} s; " + dep
        style = f"<span style='color:{RUN_COLORS[i % len(RUN_COLORS)]}'>&#9632;</span>" if len(runs) > 1 else ""
        lines.append(f"<li>{style} run {i + 1} <b>{html.escape(run.label)}</b> ({html.escape(run.scenario_name)}; "
                     f"{len(t)} rows, dt = {run.dt_s:g} s, {t[-1] if t.size else 0:g} s flown): {dep}</li>")
    notes = [f"Display: at most {RAW_POINTS} samples per trace are drawn as they are; a longer visible range "
             f"is drawn as a min/max envelope of {ENVELOPE_BUCKETS} buckets (peaks and chatter kept). "
             "Zoom in (drag on a plot, or wheel) to see every sample; double-click or the reset tool to go back. "
             "Hover values are the logged values quantised to 1/65534 of each column's range."]
    if len(runs) > 1:
        if tol_abs is not None:
            of = f"run {band.of_run + 1}'s peak |y_model|"
            what = (f"the criterion of claim <code>{html.escape(band.claim)}</code>, max_difference_pct = "
                    f"{band.pct:g} (% of {of}), as the report judges it" if band.claim
                    else f"the tolerance given, &plusmn;{band.pct:g} % of {of}")
            unit = column_unit("y", runs[band.of_run].metadata)[0]
            notes.append(f"Difference panel: y of run k minus y of run 1; shaded band = {what}: "
                         f"&plusmn;{tol_abs:.4g}{(' ' + html.escape(unit)) if unit else ''}.")
        if diff_note:
            notes.append(html.escape(diff_note))
    if hidden:
        who = {}
        for i, c in hidden:
            who.setdefault(c, []).append(i + 1)
        notes.append("Not drawn, zero throughout: " + "; ".join(
            html.escape(_describe(c, runs[0].metadata)) + (f" (run {', '.join(map(str, r))})" if len(runs) > 1 else "")
            for c, r in who.items()) + ".")
    return ("<div style='font:13px sans-serif'><ul style='margin:2px 0'>" + "".join(lines) + "</ul>"
            + "".join(f"<p style='margin:2px 0'>{n}</p>" for n in notes) + "</div>")



#: BokehJS bundles the page inlines: the core, its widgets (the pickers) and the API the
#: page's script builds its models with (no tables, no WebGL, no MathJax: the page uses none)
BOKEH_COMPONENTS = ("bokeh", "bokeh-widgets", "bokeh-api")

#: The page's script: builds the Bokeh document from the page's data (``layout``: panels,
#: pickers, header; ``traces``; ``runs``: the encoded columns), then redraws the visible
#: traces for the visible time range on every zoom, pan or pick.
_PAGE_JS = r"""
(function () {
const D = JSON.parse(document.getElementById('bench-view-data').textContent);
const L = D.layout;
const V = window.benchView = {data: D, cache: {}, gen: 0};
const W = Bokeh.Widgets;
const status = new W.Div({text: 'decoding the log ...', name: 'status',
                              styles: {'font-size': '12px', color: '#333'}});
const xr = new Bokeh.Range1d({name: 'time', start: L.t_start, end: L.t_end, bounds: [L.t_start, L.t_end]});
const cursor = new Bokeh.Span({dimension: 'height', line_color: '#555555', line_width: 1});
const figs = L.panels.map(p => {
  const fig = Bokeh.Plotting.figure({
    x_range: xr, y_range: new Bokeh.DataRange1d({only_visible: true, range_padding: 0.08}),
    frame_width: 900, frame_height: p.height, min_border_left: 90,
    tools: 'xpan,xwheel_zoom,xbox_zoom,reset,save', active_drag: 'xbox_zoom',
    active_scroll: 'xwheel_zoom', output_backend: 'canvas',
    x_axis_label: 'time [s]', y_axis_label: p.label, visible: true});   // hidden once shown, below
  fig.add_tools(new Bokeh.CrosshairTool({overlay: cursor}));
  return fig;
});
const sources = [], renderers = [];
const items = L.panels.map(() => []);
for (const tr of D.traces) {
  // Until the log is decoded, each line holds its column's extremes at t_start (one vertical
  // segment on the axis), and every line and panel is visible: each panel's y range then
  // starts from data (Bokeh warns "could not set initial ranges" for an empty or hidden
  // one). The picker sets what is visible once the page is shown.
  const enc = D.runs[tr.run].columns[tr.column];
  const src = new Bokeh.ColumnDataSource({data: {x: Float64Array.from([L.t_start, L.t_start]),
    y: Float64Array.from([enc.lo, enc.lo + enc.step * (D.nan_code - 1)])}});
  const r = figs[tr.panel].line({field: 'x'}, {field: 'y'}, {
    source: src, line_color: tr.color, line_dash: tr.dash, line_width: tr.width,
    name: tr.name, visible: true});
  sources.push(src);
  renderers.push(r);
  items[tr.panel].push(new Bokeh.LegendItem({label: {value: tr.name}, renderers: [r]}));
}
figs.forEach((fig, i) => {
  fig.add_layout(new Bokeh.Legend({items: items[i], location: 'top_left', click_policy: 'hide',
                                   label_text_font_size: '9pt', spacing: 0, margin: 4}), 'right');
  fig.add_tools(new Bokeh.HoverTool({
    tooltips: [['', '$name'], ['t [s]', '@x{0.0000}'], ['value', '@y{%.6g}']],
    formatters: {'@y': 'printf'}, mode: 'mouse', line_policy: 'nearest'}));
  for (const d of L.departures) {
    fig.add_layout(new Bokeh.Span({location: d.t, dimension: 'height', line_color: d.color,
                                   line_dash: 'dotted', line_width: 2}));
  }
  // double-click goes back to the whole run, whatever zoomed in (wheel, box, pan)
  fig.on_event('doubletap', () => xr.setv({start: L.t_start, end: L.t_end}));
  const band = L.panels[i].band;
  if (band !== null) {
    fig.add_layout(new Bokeh.BoxAnnotation({bottom: -band, top: band, fill_color: '#2ca02c',
                                            fill_alpha: 0.12, line_color: '#2ca02c', line_alpha: 0.5}));
  }
});
const runbox = new W.CheckboxGroup({labels: L.run_labels, active: L.run_labels.map((_, i) => i),
                                        name: 'picker-runs'});
const pickers = L.pickers.map(p => new W.CheckboxGroup({labels: p.labels, active: p.active,
                                                             name: 'picker-' + p.group}));
const pickerCol = [new W.Div({text: '<b>runs</b>'}), runbox];
L.pickers.forEach((p, k) => pickerCol.push(new W.Div({text: '<b>' + p.group_html + '</b>'}), pickers[k]));
const head = new W.Div({text: L.header_html, width: 1400});
const root = new Bokeh.Column({children: [head, status, new Bokeh.Row({children: [
  new Bokeh.Column({children: pickerCol, width: 230}), new Bokeh.Column({children: figs})]})]});

V.column = async function (run, col) {
  const key = run + '/' + col;
  if (!(key in V.cache)) {
    V.cache[key] = (async () => {
      const r = D.runs[run], enc = r.columns[col], n = r.n;
      const bin = Uint8Array.from(atob(enc.b64), c => c.charCodeAt(0));
      const stream = new Blob([bin]).stream().pipeThrough(new DecompressionStream('deflate'));
      const raw = new Uint8Array(await new Response(stream).arrayBuffer());
      const out = new Float64Array(n);
      let q = 0;
      for (let k = 0; k < n; k++) {
        q = (q + (raw[k] | (raw[n + k] << 8))) & 0xffff;
        out[k] = (q === D.nan_code) ? NaN : enc.lo + q * enc.step;
      }
      return out;
    })();
  }
  return V.cache[key];
};
V.envelope = function (r, y, x0, x1) {
  const n = r.n, span = Math.max(x1 - x0, r.dt);
  let i0 = Math.floor((x0 - 0.05 * span - r.t0) / r.dt), i1 = Math.ceil((x1 + 0.05 * span - r.t0) / r.dt);
  i0 = Math.max(0, Math.min(n - 1, i0)); i1 = Math.max(0, Math.min(n - 1, i1));
  const m = i1 - i0 + 1;
  if (m <= D.raw_points) {
    const xs = new Float64Array(m), ys = new Float64Array(m);
    for (let k = 0; k < m; k++) { xs[k] = r.t0 + (i0 + k) * r.dt; ys[k] = y[i0 + k]; }
    return {x: xs, y: ys, per: 1};
  }
  const b = Math.ceil(m / D.buckets), nb = Math.ceil(m / b);
  const xs = new Float64Array(2 * nb), ys = new Float64Array(2 * nb);
  for (let j = 0; j < nb; j++) {
    const s = i0 + j * b, e = Math.min(s + b, i1 + 1);
    let kmin = -1, kmax = -1;
    for (let k = s; k < e; k++) {
      const v = y[k];
      if (v !== v) continue;
      if (kmin < 0 || v < y[kmin]) kmin = k;
      if (kmax < 0 || v > y[kmax]) kmax = k;
    }
    if (kmin < 0) { xs[2*j] = xs[2*j+1] = r.t0 + s * r.dt; ys[2*j] = ys[2*j+1] = NaN; continue; }
    const a = Math.min(kmin, kmax), c = Math.max(kmin, kmax);
    xs[2*j] = r.t0 + a * r.dt; ys[2*j] = y[a]; xs[2*j+1] = r.t0 + c * r.dt; ys[2*j+1] = y[c];
  }
  return {x: xs, y: ys, per: b};
};
V.picked = D.traces.map(() => false);
V.applyPicker = function () {
  const runsOn = new Set(runbox.active);
  V.picked = D.traces.map(tr => pickers[tr.picker].active.includes(tr.item) && tr.runs.some(r => runsOn.has(r)));
  figs.forEach((f, p) => {
    f.visible = D.traces.some((tr, i) => tr.panel === p && V.picked[i]);
    // a hidden panel keeps its lines visible (and their data): its y range stays defined
    D.traces.forEach((tr, i) => { if (tr.panel === p) renderers[i].visible = V.picked[i] || !f.visible; });
  });
};
V.update = async function () {
  const gen = ++V.gen;
  const x0 = xr.start, x1 = xr.end;
  let per = 1;
  const fresh = [];
  for (let i = 0; i < D.traces.length; i++) {
    if (!V.picked[i]) continue;
    const tr = D.traces[i], r = D.runs[tr.run];
    const y = await V.column(tr.run, tr.column);
    if (gen !== V.gen) return;
    const env = V.envelope(r, y, x0, x1);
    per = Math.max(per, env.per);
    fresh.push([i, env]);
  }
  for (const [i, env] of fresh) sources[i].data = {x: env.x, y: env.y};
  status.text = (per === 1 ? 'showing every sample' :
                 'showing a min/max envelope: up to ' + per + ' samples per bucket, zoom in for every sample')
                + ' &mdash; t = ' + x0.toFixed(3) + ' .. ' + x1.toFixed(3) + ' s';
  V.rendered = fresh.length;
  document.body.dataset.benchTraces = String(fresh.length);
};
V.schedule = function () {
  if (V.pending) return;
  V.pending = true;
  setTimeout(() => { V.pending = false; V.update(); }, 30);
};
xr.properties.start.change.connect(V.schedule);
xr.properties.end.change.connect(V.schedule);
for (const box of [runbox, ...pickers]) {
  box.properties.active.change.connect(() => { V.applyPicker(); V.update(); });
}
Bokeh.Plotting.show(root, '#bench-view').then(() => {
  if (typeof DecompressionStream === 'undefined') {
    status.text = '<b style="color:#b00">This browser lacks DecompressionStream: open the view in a current Chromium, Firefox or Safari.</b>';
  } else { V.applyPicker(); V.update(); }   // hides the panels and lines not picked
});
})();
"""

_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>@TITLE@</title>
<style>
  html, body { box-sizing: border-box; display: flow-root; height: 100%; margin: 0; padding: 0; }
</style>
@BOKEH@
</head>
<body>
<div id="bench-view"></div>
<script type="application/json" id="bench-view-data">@DATA@</script>
<script>@SCRIPT@</script>
</body>
</html>
"""
#: the slots of :data:`_PAGE`
_SLOT = re.compile(r"@(TITLE|BOKEH|DATA|SCRIPT)@")


@functools.lru_cache(maxsize=1)
def _bokeh_scripts() -> str:
    """The ``<script>`` tags of :data:`BOKEH_COMPONENTS`, inlined (read once per process)."""
    from bokeh.resources import INLINE
    return INLINE.clone(components=list(BOKEH_COMPONENTS)).render_js()


#: the directory, beside the pages of one output, that holds their shared BokehJS
SHARED_SCRIPTS_DIR = "view_scripts"


def shared_scripts_path(root: str | Path) -> Path:
    """Where :func:`write_shared_scripts` puts the BokehJS the pages under ``root`` share."""
    import bokeh
    return Path(root) / SHARED_SCRIPTS_DIR / f"bokeh-{bokeh.__version__}.js"


def write_shared_scripts(root: str | Path) -> Path:
    """Write the BokehJS bundles of :data:`BOKEH_COMPONENTS` once, as one file under ``root``
    (:func:`shared_scripts_path`), for pages written with ``shared_scripts`` to load instead
    of inlining them: each page is then its data (~0.1-0.7 MB), not 1.7 MB of BokehJS more.

    Raises
    ------
    ViewUnavailable
        When bokeh is not installed.
    """
    _bokeh()
    from bokeh.resources import INLINE
    path = shared_scripts_path(root)
    path.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, "\n;\n".join(INLINE.clone(components=list(BOKEH_COMPONENTS)).js_raw) + "\n")
    return path


def check_tolerance_pct(pct: float) -> None:
    """Refuse a band half-width (``--tolerance-pct``) that is not a positive finite number.

    Raises
    ------
    ValueError
        Naming the option and the value given.
    """
    if not (math.isfinite(pct) and pct > 0):
        raise ValueError(f"--tolerance-pct {pct:g}: expected a positive, finite half-width "
                         f"(% of run 1's peak |y_model|)")


def _script_safe_json(obj) -> str:
    """``obj`` as compact JSON that cannot close the ``<script>`` element holding it."""
    return json.dumps(obj, separators=(",", ":")).replace("</", "<\\/")


def page_data(runs: Sequence[RunLog], title: str | None = None,
              tolerance_pct: float | None = None) -> dict:
    """What the page shows, as the data its script builds the Bokeh document from.

    Returns ``{"nan_code", "raw_points", "buckets", "runs", "traces", "layout"}``: per run
    its time grid and the encoded columns a trace draws (:func:`encode_column`); per trace
    its run, the runs it stands for, column, panel, picker entry, legend name, colour, dash,
    width and initial visibility; the layout's panels (label, height, initial visibility,
    band half-width or None), departure lines, pickers, run labels, title and header.
    Parameters and errors as :func:`build_view_html`.
    """
    if not runs:
        raise ValueError("no runs to view")
    if tolerance_pct is not None:
        check_tolerance_pct(tolerance_pct)
    grids = []
    for run in runs:
        try:
            grids.append(_time_grid(run.frame["time_s"].to_numpy(dtype=float)))
        except ValueError as exc:
            raise ValueError(f"{run.path or run.label}: {exc}") from None
    problems = check_comparable(runs) if len(runs) > 1 else []
    columns = _run_columns(runs)
    diff_note = ""
    if problems:
        for cols in columns[1:]:
            cols.pop("diff_y", None)
        diff_note = "No difference trace: " + "; ".join(problems)
    traces = _traces(runs, columns)
    # the band is a claim's, on the comparison that claim judges; or the user's (--tolerance-pct)
    band = (Band(float(tolerance_pct), 0) if tolerance_pct is not None else claim_band(runs)) \
        if len(runs) > 1 and not problems else None
    tol_abs = None
    if band is not None and "y_model" in columns[band.of_run]:
        y_m = columns[band.of_run]["y_model"]
        peak = float(np.nanmax(np.abs(y_m))) if y_m.size else 0.0
        tol_abs = band.pct / 100.0 * peak
    hidden = not_drawn(columns)[1]

    # picker: per group, the distinct columns in first-seen order
    group_items: dict[str, list[str]] = {}
    group_labels: dict[str, list[str]] = {}
    for tr in traces:
        items = group_items.setdefault(tr.group, [])
        if tr.column not in items:
            items.append(tr.column)
            group_labels.setdefault(tr.group, []).append(
                _describe(tr.column, runs[tr.run].metadata) if tr.column != "diff_y" else "y - y of run 1")
    pickers = [g for g in GROUPS if g in group_items]
    panels = list(dict.fromkeys(tr.panel for tr in sorted(traces, key=lambda t: GROUPS.index(t.group))))
    panel_index = {p: i for i, p in enumerate(panels)}

    t_end = max(g[0] + g[1] * (len(r.frame) - 1) for g, r in zip(grids, runs))
    t_start = min(g[0] for g in grids)
    heading = page_title(runs, title)
    layout = {
        "t_start": t_start, "t_end": max(t_end, t_start + 1e-9),
        "panels": [{"label": p,
                    "height": max(190, _LEGEND_ROW_PX * sum(1 for tr in traces if tr.panel == p) + 12),
                    "visible": any(tr.column in DEFAULT_ON for tr in traces if tr.panel == p),
                    "band": tol_abs if p.startswith("difference") else None}
                   for p in panels],
        "departures": [{"t": run.departure_time_s, "color": RUN_COLORS[j % len(RUN_COLORS)]}
                       for j, run in enumerate(runs) if run.departure_time_s is not None],
        "pickers": [{"group": g, "group_html": html.escape(g), "labels": group_labels[g],
                     "active": [k for k, c in enumerate(group_items[g]) if c in DEFAULT_ON]}
                    for g in pickers],
        "run_labels": [f"run {i + 1}: {r.label}" for i, r in enumerate(runs)],
        "title": heading,
        "header_html": (f"<h3 style='margin:4px 0;font-family:sans-serif'>{html.escape(heading)}</h3>"
                        + _header_html(runs, band, tol_abs, diff_note, hidden)),
    }
    drawn = {(tr.run, tr.column) for tr in traces}     # a column no trace draws is not embedded
    return {
        "nan_code": NAN_CODE, "raw_points": RAW_POINTS, "buckets": ENVELOPE_BUCKETS,
        "runs": [{"label": r.label, "t0": g[0], "dt": g[1], "n": len(r.frame),
                  "columns": {c: encode_column(v) for c, v in cols.items() if (i, c) in drawn}}
                 for i, (r, g, cols) in enumerate(zip(runs, grids, columns))],
        "traces": [{"run": tr.run, "column": tr.column, "picker": pickers.index(tr.group),
                    "panel": panel_index[tr.panel], "item": group_items[tr.group].index(tr.column),
                    "name": tr.name, "color": tr.color, "dash": tr.dash, "width": tr.width,
                    "runs": list(tr.runs or (tr.run,)),
                    "visible": tr.column in DEFAULT_ON} for tr in traces],
        "layout": layout,
    }


def build_view_html(runs: Sequence[RunLog], title: str | None = None,
                    tolerance_pct: float | None = None, scripts_src: str | None = None) -> str:
    """The self-contained HTML page for ``runs`` (run 1 is the reference of the difference).

    The page is one fixed template: BokehJS inlined, the data of :func:`page_data` as
    JSON, and a script that builds the Bokeh document from them in the browser.  No
    Bokeh model is built in Python, so a page costs about its data's encoding.

    Parameters
    ----------
    runs : loaded runs (:func:`bench.analysis.compare.load_runs`)
    title : a name put before the runs' scenarios in the page's title (:func:`page_title`),
        e.g. the comparison's
    tolerance_pct : half-width of the difference panel's band, % of run 1's peak
        ``|y_model|`` (default: the band of the claim that judges these runs,
        :func:`claim_band`; none when no claim does)
    scripts_src : URL (relative to the page) of the BokehJS written by
        :func:`write_shared_scripts`, loaded instead of inlined; None inlines it (the page
        then stands alone)

    Raises
    ------
    ViewUnavailable
        When bokeh is not installed.
    ValueError
        For no runs, a log whose time column is not a uniform grid, or a ``tolerance_pct``
        that is not a positive finite number (:func:`check_tolerance_pct`).
    """
    _bokeh()
    data = page_data(runs, title, tolerance_pct)
    fills = {"TITLE": html.escape(data["layout"]["title"]),
             "BOKEH": (_bokeh_scripts() if scripts_src is None
                       else f'<script src="{html.escape(scripts_src)}"></script>'),
             "SCRIPT": _PAGE_JS, "DATA": _script_safe_json(data)}
    return _SLOT.sub(lambda m: fills[m.group(1)], _PAGE)   # one pass: no fill is read as a slot


def write_view(runs: Sequence[RunLog], out: str | Path, title: str | None = None,
               tolerance_pct: float | None = None, shared_scripts: str | Path | None = None) -> Path:
    """Write :func:`build_view_html` of ``runs`` to ``out`` atomically; return the path.

    With ``shared_scripts`` (the file of :func:`write_shared_scripts`) the page loads BokehJS
    from it by a path relative to ``out``, instead of inlining it.  ``out`` is refused
    (:func:`check_view_out`, ValueError) over a run it shows or named for another format."""
    import os
    out = Path(out)
    check_view_out(out, [r.path for r in runs if r.path is not None])
    src = None if shared_scripts is None else Path(os.path.relpath(shared_scripts, out.parent)).as_posix()
    atomic_write_text(out, build_view_html(runs, title=title, tolerance_pct=tolerance_pct, scripts_src=src))
    return out


def check_view_out(out: str | Path, run_paths: Sequence[str | Path]) -> None:
    """Refuse a page ``out`` that would overwrite part of a run it shows (its directory,
    log, summary or a figure: :func:`bench.io.log.part_of_run`), or that is named for
    another of the bench's files (:data:`OTHER_SUFFIXES`), or that cannot be written
    (:func:`bench.io.outdir.check_out_file`).

    Raises
    ------
    ValueError
        Naming ``--out``, the run and the file.
    bench.errors.OutputDirError
        For a place that cannot hold the file (a directory, below a file, not writable).
    """
    for run in run_paths:
        hit = part_of_run(out, run)
        if hit is not None:
            raise ValueError(f"--out {out}: would overwrite {hit} ({run}); choose another --out")
    suffix = Path(out).suffix.lower()
    if suffix in OTHER_SUFFIXES:
        raise ValueError(f"--out {out}: a {suffix} name for an HTML page (expected a .html name)")
    from bench.io.outdir import check_out_file
    check_out_file(out)
