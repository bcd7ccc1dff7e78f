"""Overlay figures of several comparable runs (matplotlib, Agg backend).

:func:`write_overlay_figures` draws, for the runs of one comparison:

    overlay_response.png   command, response model and each run's output
    overlay_controls.png   each run's applied control (and elevon position when logged)
    overlay_nn.png         each NN-augmented run's NN output u_ad
    overlay_errors.png     each run's tracking error e = y_m - y (Fig. 9's sign, e = z_m - z)
    overlay_difference.png each later run's output minus the first run's (y_aug - y_base)

Long logs are decimated *for drawing only* (a min/max envelope per bucket, so
peaks survive); metrics always use the full log (:mod:`bench.analysis.compare`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from bench.analysis.compare import RunLog  # noqa: E402
from bench.figures import OVERLAY_NAMES  # noqa: E402
from bench.figures.decimate import plot_series  # noqa: E402
from bench.analysis.metrics import output_columns, vector_columns  # noqa: E402
from bench.figures.plots import (LEGEND_OUTSIDE as _LEGEND, output_display, output_panels,  # noqa: E402
                         overlap_styles, save_figure, stacked_axes)

_RUN_COLORS = ("#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf")


def _display(runs: Sequence[RunLog]) -> tuple[str, float]:
    return output_display(runs[0].metadata)


def _title(text: str, runs: Sequence[RunLog], fig_no: int | None) -> str:
    head = f"Fig. {fig_no} equivalent: " if fig_no else ""
    names = " vs ".join(r.label for r in runs)
    return f"{head}{text}\n{names}"


def _plot(ax, run_t, values, **kw):
    plot_series(ax, run_t, values, **kw)


def _mark_departures(runs: Sequence[RunLog], axes, colors: Sequence[str] = _RUN_COLORS) -> None:
    for run, color in zip(runs, colors):
        if run.departure_time_s is not None:
            for ax in axes:
                ax.axvline(run.departure_time_s, color=color, ls=":", lw=1.2)
            axes[0].annotate(f"{run.label} departed\nt = {run.departure_time_s:.1f} s",
                             (run.departure_time_s, 0.02), xycoords=("data", "axes fraction"),
                             xytext=(-4, 4), textcoords="offset points", ha="right", fontsize=8,
                             color=color)


def _new(n_rows: int, height: float):
    return stacked_axes(n_rows, height, width=11.0, pad=0.9)


def fig_overlay_response(runs: Sequence[RunLog], fig_no: int | None = None) -> plt.Figure:
    panels = output_panels(runs[0].frame)
    fig, axes = _new(len(panels), 3.6)
    ref = runs[0].frame
    t = ref["time_s"].to_numpy()
    for i, (ax, ((y, y_model, y_cmd), label, k)) in enumerate(zip(axes, panels)):
        _plot(ax, t, k * ref[y_cmd].to_numpy(), color="0.35", ls="--", lw=1.2, label="command $y_c$")
        _plot(ax, t, k * ref[y_model].to_numpy(), color="#1f77b4", lw=2.4, alpha=0.6,
              label="response model $y_m$")
        for run, color, style in zip(runs, _RUN_COLORS, overlap_styles(len(runs))):
            f = run.frame
            if y in f:      # runs with other outputs (compare --force): see overlay_gaps
                _plot(ax, f["time_s"].to_numpy(), k * f[y].to_numpy(), color=color, label=run.label, **style)
        ax.set_ylabel(label)
        ax.legend(**_LEGEND)
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(_title("Command and response", runs, fig_no), fontsize=10)
    _mark_departures(runs, axes)
    return fig


def fig_overlay_errors(runs: Sequence[RunLog], fig_no: int | None = None) -> plt.Figure:
    panels = output_panels(runs[0].frame)
    fig, axes = _new(len(panels), 3.2)
    for ax, ((y, y_model, _), label, k) in zip(axes, panels):
        for run, color, style in zip(runs, _RUN_COLORS, overlap_styles(len(runs))):
            f = run.frame
            if y in f and y_model in f:
                _plot(ax, f["time_s"].to_numpy(), k * (f[y_model].to_numpy() - f[y].to_numpy()),
                      color=color, label=run.label, **style)
        ax.set_ylabel(f"tracking error $e = y_m - y$\n{label}")
        ax.legend(**_LEGEND)
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(_title("Tracking error $e = y_m - y$ (sign of Fig. 9)", runs, fig_no), fontsize=10)
    _mark_departures(runs, axes)
    return fig


def fig_overlay_difference(runs: Sequence[RunLog], fig_no: int | None = None) -> plt.Figure | None:
    """Each later run's output minus the first run's, on their common time span (y_aug - y_base);
    None for one run, or when no later run has the first one's outputs."""
    if len(runs) < 2:
        return None
    panels = output_panels(runs[0].frame)
    if not any(y in r.frame for r in runs[1:] for (y, _, _), _, _ in panels):
        return None     # no later run has the first one's outputs (overlay_gaps says so)
    fig, axes = _new(len(panels), 3.2)
    ref = runs[0].frame
    for ax, ((y, _, _), label, k) in zip(axes, panels):
        for run, color in zip(runs[1:], _RUN_COLORS[1:]):
            f = run.frame
            if y not in f:
                continue
            n = min(len(f), len(ref))
            _plot(ax, f["time_s"].to_numpy()[:n], k * (f[y].to_numpy()[:n] - ref[y].to_numpy()[:n]),
                  color=color, lw=1.0, label=run.label)
        ax.axhline(0.0, color="0.5", lw=0.6)
        ax.set_ylabel(f"{'difference' if len(runs) == 2 else 'y - y of run 1'}\n{label}", fontsize=9)
        if len(runs) > 2:   # one difference is named by the title; a legend of "a - b" labels
            ax.legend(**_LEGEND)   # as long as two run names squeezed the plot
    axes[-1].set_xlabel("time [s]")
    what = (f"{runs[1].label} minus {runs[0].label}" if len(runs) == 2
            else f"each run minus {runs[0].label} (run 1)")
    axes[0].set_title(_title(f"Output difference: {what}", runs, fig_no), fontsize=10)
    _mark_departures(runs, axes)
    return fig


def fig_overlay_controls(runs: Sequence[RunLog], fig_no: int | None = None) -> plt.Figure:
    has_elevon = all("elevon_pos_deg" in r.frame for r in runs)
    controls = vector_columns(runs[0].frame, "u")
    fig, axes = _new(len(controls) + (1 if has_elevon else 0), 2.8)
    unit = runs[0].metadata.get("control_label", "u")
    for run, color, style in zip(runs, _RUN_COLORS, overlap_styles(len(runs))):
        f = run.frame
        t = f["time_s"].to_numpy()
        for ax, u in zip(axes, controls):
            if u in f:
                _plot(ax, t, f[u].to_numpy(), color=color, label=run.label, **style)
        if has_elevon:
            _plot(axes[-1], t, f["elevon_pos_deg"].to_numpy(), color=color, label=run.label, **style)
    for ax, u in zip(axes, controls):
        ax.set_ylabel(f"applied control {u}\n{unit}")
        ax.legend(**_LEGEND)
    if has_elevon:
        axes[-1].set_ylabel("elevon position [deg]")
        axes[-1].legend(**_LEGEND)
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(_title("Control signals", runs, fig_no), fontsize=10)
    _mark_departures(runs, axes)
    return fig


def _adaptive_law(run: RunLog) -> str | None:
    """The adaptive law a run flew (its scenario's enabled section: ``nn``, ``mrac``, ...), or
    None for a baseline; a log without its scenario is judged by a nonzero ``u_adaptive``."""
    from bench.config.scenario import ADAPTIVE_SECTIONS
    scenario = run.metadata.get("scenario") or {}
    if any(isinstance(scenario.get(s), dict) and "enabled" in scenario[s] for s in ADAPTIVE_SECTIONS):
        return next((s for s in ADAPTIVE_SECTIONS if (scenario.get(s) or {}).get("enabled")), None)
    moved = any(np.any(run.frame[c].to_numpy() != 0.0) for c in vector_columns(run.frame, "u_adaptive"))
    return "adaptive" if moved else None


def fig_overlay_nn(runs: Sequence[RunLog], fig_no: int | None = None) -> plt.Figure | None:
    """The adaptive control ``u_ad`` of every run that flew an adaptive law (the NN's output,
    or MRAC's, L1's ...), each labelled with its law."""
    with_law = [(r, c, law) for r, c in zip(runs, _RUN_COLORS) if (law := _adaptive_law(r)) is not None]
    if not with_law:
        return None
    fig, (ax,) = _new(1, 3.0)
    unit = runs[0].metadata.get("control_label", "u")
    for run, color, law in with_law:
        f = run.frame
        for c in vector_columns(f, "u_adaptive"):
            _plot(ax, f["time_s"].to_numpy(), f[c].to_numpy(), color=color, lw=1.0,
                  label=f"{run.label} ({law})" if c == "u_adaptive" else f"{run.label} ({law}) {c}")
    laws = sorted({law for _, _, law in with_law})
    what = "NN output" if laws == ["nn"] else "adaptive control"
    ax.set_ylabel(f"{what} $u_{{ad}}$\n{unit}")
    ax.set_xlabel("time [s]")
    ax.legend(**_LEGEND)
    ax.set_title(_title(what, [r for r, _, _ in with_law], fig_no), fontsize=10)
    _mark_departures([r for r, _, _ in with_law], [ax], [c for _, c, _ in with_law])
    return fig


def overlay_gaps(runs: Sequence[RunLog]) -> list[str]:
    """What the overlays cannot draw: one line per run that lacks an output or a control of
    the first run (the panels are the first run's), as runs compared with ``--force`` across
    plants may (a simple-example run against a two-axis one: ``y`` against ``y_0, y_1``)."""
    lines = []
    ref = runs[0].frame if runs else None
    for run in runs[1:]:
        f = run.frame
        outputs = [y for (y, _, _), _, _ in output_panels(ref) if y not in f]
        controls = [u for u in vector_columns(ref, "u") if u not in f]
        lacks, left_out = [], []
        if outputs:
            lacks.append(f"no {', '.join(outputs)} (its outputs: "
                         f"{', '.join(y for y, _, _ in output_columns(f)) or 'none'})")
            left_out += ["overlay_response", "overlay_errors", "overlay_difference"]
        if controls:
            lacks.append(f"no {', '.join(controls)} (its controls: {', '.join(vector_columns(f, 'u')) or 'none'})")
            left_out.append("overlay_controls")
        if lacks:
            lines.append(f"{run.label!r} has {' and '.join(lacks)}: the overlays draw the outputs and "
                         f"controls of the first run, {runs[0].label!r}, so {', '.join(left_out)} "
                         f"leave {run.label!r} out")
    return lines


#: figure name -> drawing function; the file is ``overlay_<name>.png``
#: name -> drawing function, in the order of :data:`bench.figures.OVERLAY_NAMES`
OVERLAYS = dict(zip(OVERLAY_NAMES, (fig_overlay_response, fig_overlay_controls, fig_overlay_nn,
                                    fig_overlay_errors, fig_overlay_difference)))


def write_overlay_figures(runs: Sequence[RunLog], out_dir: str | Path,
                          paper_figures: Mapping[str, int] | None = None) -> list[Path]:
    """Draw every overlay of :data:`OVERLAYS` into ``out_dir``; return the files written.

    Parameters
    ----------
    runs : comparable runs (the first one's command and response model are drawn)
    out_dir : directory for ``overlay_<name>.png``
    paper_figures : overlay name -> the paper's figure number, for the titles
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name, draw in OVERLAYS.items():
        fig = draw(runs, (paper_figures or {}).get(name))
        if fig is None:
            continue
        written.append(save_figure(fig, out / f"overlay_{name}.png"))
    return written
