"""Figures of one run, drawn from its log DataFrame (never from the simulation).

Each figure is a function ``(frame, ax_title_suffix) -> Figure`` registered in
:data:`FIGURES` under a short name; :func:`write_run_figures` draws every figure
whose columns the log has and saves it as ``<name>.png`` next to the log.  A
scenario's ``paper_figures`` mapping (``{response: 7, ...}``) puts the paper's
figure number in the title.
"""

from __future__ import annotations

from pathlib import Path
from typing import Collection, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from bench.figures.decimate import plot_series  # noqa: E402
from bench.figures.html_view import VIEW_FILE  # noqa: E402  (the view written beside the figures)
from bench.io.atomic_files import atomic_write  # noqa: E402

#: legends right of the axes, so they never hide the traces
LEGEND_OUTSIDE = {"loc": "upper left", "bbox_to_anchor": (1.01, 1.0), "fontsize": 8, "borderaxespad": 0.0}

#: Resolution of every saved figure.  Figures are also *created* at it, so that the layout
#: pass (tight_layout) and the save share one renderer and its text and mathtext caches
#: instead of laying every label out twice, at two resolutions.
FIGURE_DPI = 110

#: Glyphs rendered without FreeType's hinting pass: that pass is a sizeable part of a
#: figure's time (matplotlib renders each glyph on its own), and at :data:`FIGURE_DPI` no glyph differs
#: visibly from its hinted form (compared side by side, magnified 4x).
TEXT_RENDERING = {"text.hinting": "no_hinting"}

#: Titles at the top of their axes, where matplotlib's auto-positioning would put them too
#: (no tick labels are drawn above an axes), without its search of every axes' ticks at draw
FIXED_TITLES = {"axes.titley": 1.0}

#: zlib level of the saved PNGs: on figures of mostly flat white, level 1 writes quicker than
#: Pillow's default 6, for files a little larger
PNG_COMPRESS_LEVEL = 1

COLORS = {"command": "0.35", "model": "#1f77b4", "plant": "#d62728", "nominal": "#2ca02c",
          "adaptive": "#9467bd", "robust": "#ff7f0e", "applied": "#d62728"}


def overlap_styles(n: int) -> list[dict]:
    """Line styles for ``n`` traces that may lie on one another: the first widest and solid, each
    later one narrower, dashed differently and drawn above, so coincident traces stay visible."""
    dashes = ("-", (0, (5, 2)), (0, (2, 1.5)), (0, (6, 2, 1, 2)), (0, (1, 1)))
    return [{"lw": max(3.2 - 0.7 * i, 0.8), "ls": dashes[i % len(dashes)], "zorder": 2 + i}
            for i in range(n)]


def output_display(meta: dict) -> tuple[str, float]:
    """Label and scale (display units per log unit) of ``y`` from a log's metadata."""
    disp = meta.get("output_display") or {}
    return disp.get("label", meta.get("output_label", "y")), float(disp.get("scale", 1.0) or 1.0)


def _display(frame: pd.DataFrame) -> tuple[str, float]:
    return output_display(frame.attrs.get("metadata", {}))


def output_panels(frame: pd.DataFrame) -> list[tuple[tuple[str, str, str], str, float]]:
    """For each controlled output of a log: its ``(y, y_model, y_cmd)`` columns, display label
    and display scale (one panel per output in the response figures)."""
    from bench.analysis.metrics import output_columns
    meta = frame.attrs.get("metadata", {})
    columns = output_columns(frame)
    described = meta.get("outputs") or []
    if len(described) != len(columns):
        return [(c, *output_display(meta)) for c in columns]
    return [(c, d.get("display_label", d.get("label", c[0])), float(d.get("display_scale", 1.0) or 1.0))
            for c, d in zip(columns, described)]


def _title(frame: pd.DataFrame, name: str, text: str) -> str:
    meta = frame.attrs.get("metadata", {})
    fig_no = (meta.get("paper_figures") or {}).get(name)
    scen = meta.get("scenario_name", "")
    run = (frame.attrs.get("summary") or {}).get("run") or {}
    if run.get("interrupted"):   # a run stopped by the user shows what it flew: say so
        scen += f" (stopped by the user at t = {run.get('duration_flown_s', 0.0):.1f} s)"
    head = f"Fig. {fig_no} equivalent: " if fig_no else ""
    return f"{head}{text}" + (f"\n{scen}" if scen else "")


def stacked_axes(n_rows: int = 1, height: float = 3.2, width: float = 10.5, pad: float = 0.6):
    """A figure of ``n_rows`` gridded axes sharing the time axis, ``height`` inches each plus
    ``pad``; returns ``(fig, [axes])``: an Agg figure outside pyplot's registry."""
    fig = Figure(figsize=(width, pad + height * n_rows), dpi=FIGURE_DPI)
    FigureCanvasAgg(fig)
    with matplotlib.rc_context(FIXED_TITLES):
        axes = list(fig.subplots(n_rows, 1, sharex=True, squeeze=False)[:, 0])
    for ax in axes:
        ax.grid(True, alpha=0.3)
        for spine in ax.spines.values():
            spine.set_in_layout(False)     # inside the tick labels' bounding box anyway
    return fig, axes


def _departure_marker(frame: pd.DataFrame, axes) -> None:
    t_dep = frame.attrs.get("summary", {}).get("run", {}).get("departure_time_s")
    if t_dep is None:
        t_dep = frame.attrs.get("metadata", {}).get("departure_time_s")
    if t_dep is not None:
        for ax in axes:
            ax.axvline(t_dep, color="k", ls=":", lw=1.2)
        # bottom of the axes, left of the line (the legends sit outside the axes)
        axes[0].annotate(f"departed t = {t_dep:.1f} s", (t_dep, 0), xycoords=("data", "axes fraction"),
                         xytext=(-4, 4), textcoords="offset points", ha="right", va="bottom", fontsize=9,
                         bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none", "alpha": 0.8})


def fig_response(frame: pd.DataFrame) -> plt.Figure:
    panels = output_panels(frame)
    fig, axes = stacked_axes(len(panels))
    t = frame["time_s"]
    for ax, ((y, y_model, y_cmd), label, k) in zip(axes, panels):
        plot_series(ax, t, k * frame[y_cmd], color=COLORS["command"], ls="--", lw=1.2, label="command $y_c$")
        plot_series(ax, t, k * frame[y_model], color=COLORS["model"], lw=2.6, alpha=0.6,
                    label="response model $y_m$")
        plot_series(ax, t, k * frame[y], color=COLORS["plant"], lw=1.0, label="plant $y$")
        ax.set_ylabel(label)
        ax.legend(**LEGEND_OUTSIDE)
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(_title(frame, "response", "Command and response"))
    _departure_marker(frame, axes)
    return fig


def fig_phase(frame: pd.DataFrame) -> plt.Figure:
    fig, (ax,) = stacked_axes(1, height=5.4, width=8.5)
    ax.plot(frame["z_model_1"], frame["z_model_2"], color=COLORS["model"], lw=2.0, label="response model")
    ax.plot(frame["x1"], frame["x2"], color=COLORS["plant"], lw=1.0, label="plant")
    ax.set_xlabel("$x_1$ (position)")
    ax.set_ylabel("$x_2$ (velocity)")
    ax.legend(**LEGEND_OUTSIDE)
    ax.set_title(_title(frame, "phase", "States: phase portrait"))
    return fig


def fig_errors(frame: pd.DataFrame) -> plt.Figure:
    cols = [c for c in frame.columns if c == "e" or (c.startswith("e_") and c[2:].isdigit())]
    names = (frame.attrs.get("metadata", {}).get("z_labels") or [f"z[{i}]" for i in range(len(cols))])
    fig, axes = stacked_axes(len(cols), height=1.9)
    for ax, c, name in zip(axes, cols, names):
        plot_series(ax, frame["time_s"], frame[c], color=COLORS["plant"], lw=1.0)
        ax.set_ylabel(f"$e_{int(c[2:]) + 1 if c != 'e' else 1}$\n{name}", fontsize=9)
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(_title(frame, "errors", "Tracking errors $e = z_m - z$"))
    _departure_marker(frame, axes)
    return fig


def fig_uncertainty(frame: pd.DataFrame) -> plt.Figure:
    fig, (ax,) = stacked_axes()
    plot_series(ax, frame["time_s"], frame["delta"], color=COLORS["plant"], lw=1.0)
    ax.set_ylabel(r"$\Delta(x, u)$")
    ax.set_xlabel("time [s]")
    ax.set_title(_title(frame, "uncertainty", r"Plant uncertainty $\Delta(x,u)$, Eq. (39)"))
    return fig


def fig_controls(frame: pd.DataFrame) -> plt.Figure:
    """Nominal and applied control; the NN and robustifying terms below when the NN acted."""
    meta = frame.attrs.get("metadata", {})
    unit = meta.get("control_label", "u")
    nn_acted = bool((frame["u_adaptive"] != 0).any() or (frame["u_robust"] != 0).any())
    fig, axes = stacked_axes(2 if nn_acted else 1, height=2.6 if nn_acted else 3.2)
    t = frame["time_s"]
    wide, narrow = overlap_styles(2)
    plot_series(axes[0], t, frame["u_nominal"], color=COLORS["nominal"], label="nominal $u_0$", **wide)
    plot_series(axes[0], t, frame["u"], color=COLORS["applied"], label="applied $u$", **narrow)
    axes[0].set_ylabel(unit)
    axes[0].legend(**LEGEND_OUTSIDE)
    if nn_acted:
        plot_series(axes[1], t, frame["u_adaptive"], color=COLORS["adaptive"], lw=1.2, label=r"NN $u_{ad}$")
        plot_series(axes[1], t, frame["u_robust"], color=COLORS["robust"], lw=0.8, label=r"robustifying $\nu_r$")
        axes[1].set_ylabel(unit)
        axes[1].legend(**LEGEND_OUTSIDE)
    else:
        axes[0].text(1.01, 0.0, "NN off:\n" + r"$u_{ad} = \nu_r = 0$," + "\napplied = nominal", fontsize=8,
                     transform=axes[0].transAxes, va="bottom")   # outside the axes, beside the legend
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(_title(frame, "controls", "Control signals"))
    _departure_marker(frame, axes)
    return fig


#: columns that stay within this fraction of their panel's range of one another are drawn
#: on top of each other (1 % of a panel ~240 px high is under 3 px: lines 1-3 px wide merge)
COINCIDENT_REL = 0.01


def _spread(frame: pd.DataFrame, cols: Sequence[str]) -> float:
    """The largest difference between any two of ``cols`` at one time."""
    values = frame[list(cols)].to_numpy(dtype=float)
    return float(np.nanmax(np.nanmax(values, axis=1) - np.nanmin(values, axis=1))) if values.size else 0.0


def coincident_columns(frame: pd.DataFrame, cols: Sequence[str]) -> list[list[str]]:
    """Groups of two or more of ``cols`` that stay within :data:`COINCIDENT_REL` of the
    range of all of ``cols`` (one panel's) of one another, in first-seen order: their
    lines lie on one another in the figure."""
    if not cols:
        return []
    values = frame[list(cols)].to_numpy(dtype=float)
    span = float(np.nanmax(values) - np.nanmin(values)) if values.size else 0.0
    groups: list[list[str]] = []
    for c in cols:
        for g in groups:
            if _spread(frame, g + [c]) <= COINCIDENT_REL * span:
                g.append(c)
                break
        else:
            groups.append([c])
    return [g for g in groups if len(g) > 1]


def fig_weights(frame: pd.DataFrame) -> plt.Figure:
    cols = [c for c in frame.columns if c.startswith("nn_w2_")]
    fig, axes = stacked_axes(2, height=2.4)
    t = frame["time_s"]
    for c, style in zip(cols, overlap_styles(len(cols))):
        plot_series(axes[0], t, frame[c], label=f"$W_2$[{c[6:]}]", **style)
    groups = coincident_columns(frame, cols)
    if groups:   # say so: the lines of such a group lie exactly on top of each other
        axes[0].text(1.01, 0.0, "\n".join(   # beside the plot, under the legend
            ", ".join(f"$W_2$[{c[6:]}]" for c in g) + "\nlie on one another\n(largest difference "
            f"{_spread(frame, g):.2g})" for g in groups), fontsize=7, transform=axes[0].transAxes,
            va="bottom", ha="left")
    axes[0].set_ylabel("output-layer weights")
    axes[0].legend(**LEGEND_OUTSIDE)
    plot_series(axes[1], t, frame["nn_weight_norm"], color="k", lw=1.0)
    axes[1].set_ylabel(r"$\|\hat Z\|_F$")
    axes[1].set_xlabel("time [s]")
    axes[0].set_title(_title(frame, "weights", "Select NN weights"))
    return fig


def fig_elevon(frame: pd.DataFrame) -> plt.Figure:
    fig, axes = stacked_axes(2, height=2.6)
    t = frame["time_s"]
    plant = frame.attrs.get("metadata", {}).get("plant", {})
    act = plant.get("actuator", {}) if isinstance(plant, dict) else {}
    limit = act.get("position_limit_deg")
    # the position wide underneath, the command dashed on top: a fast actuator follows its
    # command within a fraction of a degree, and the command drawn first vanished under it
    plot_series(axes[0], t, frame["elevon_pos_deg"], color=COLORS["plant"], lw=3.0, alpha=0.45,
                label="position", zorder=2)
    if "elevon_cmd_deg" in frame:
        plot_series(axes[0], t, frame["elevon_cmd_deg"], color="k", lw=0.9, ls=(0, (4, 2)),
                    label="command", zorder=3)
        lag = (frame["elevon_cmd_deg"] - frame["elevon_pos_deg"]).abs().max()
        axes[0].text(1.01, 0.0, f"command - position:\npeak {lag:.2g} deg", fontsize=7,
                     transform=axes[0].transAxes, va="bottom", ha="left")   # beside, under the legend
    cmd_peak = float(frame["elevon_cmd_deg"].abs().max()) if "elevon_cmd_deg" in frame else 0.0
    if limit and cmd_peak > 1.25 * limit:
        # a command far beyond the limit would flatten the position trace: show the limits instead
        for sign in (1, -1):
            axes[0].axhline(sign * limit, color="k", lw=0.8, ls=":",
                            label="position limit" if sign > 0 else None)
        axes[0].set_ylim(-1.25 * limit, 1.25 * limit)
        axes[0].text(0.01, 0.97, f"command clipped to view (peak {cmd_peak:.0f} deg)", fontsize=8,
                     transform=axes[0].transAxes, va="top")
    axes[0].set_ylabel("elevon [deg]")
    axes[0].legend(**LEGEND_OUTSIDE)
    if "elevon_rate_deg_s" in frame:
        plot_series(axes[1], t, frame["elevon_rate_deg_s"], color=COLORS["plant"], lw=1.0)
    axes[1].set_ylabel("elevon rate [deg/s]")
    axes[1].set_xlabel("time [s]")
    axes[0].set_title(_title(frame, "elevon", "Elevon deflection"))
    _departure_marker(frame, axes)
    return fig


#: name -> (columns the figure needs, drawing function)
FIGURES = {
    "response": (("time_s",), fig_response),            # every log has its outputs' columns
    "phase": (("x1", "x2", "z_model_1", "z_model_2"), fig_phase),
    "errors": (("e_0",), fig_errors),
    "uncertainty": (("delta",), fig_uncertainty),
    "controls": (("u_nominal", "u_adaptive", "u_robust", "u"), fig_controls),
    "weights": (("nn_w2_0",), fig_weights),
    "elevon": (("elevon_pos_deg",), fig_elevon),
}


def save_figure(fig: plt.Figure, path: Path) -> Path:
    """Lay ``fig`` out (tight), render it at :data:`FIGURE_DPI`, save it as the PNG ``path``
    atomically (zlib level :data:`PNG_COMPRESS_LEVEL`), and close it (it must not be used
    after); text is drawn unhinted (:data:`TEXT_RENDERING`).

    Parameters
    ----------
    fig : a figure, best created at :data:`FIGURE_DPI` (at another resolution every label
        is laid out twice)
    path : the ``.png`` file to write
    """
    if fig.dpi != FIGURE_DPI:
        fig.set_dpi(FIGURE_DPI)
    with matplotlib.rc_context(TEXT_RENDERING):      # the layout measures text as it is drawn
        fig.tight_layout()
        fig.set_layout_engine(None)          # else savefig lays the figure out once more
        atomic_write(path, lambda tmp: fig.savefig(tmp, format="png", dpi=FIGURE_DPI,
                                                   pil_kwargs={"compress_level": PNG_COMPRESS_LEVEL}))
    plt.close(fig)              # a pyplot figure; a figure of stacked_axes is not pyplot's
    return path


def write_run_figures(frame: pd.DataFrame, out_dir: Path, view: bool = True,
                      only: Collection[str] | None = None,
                      shared_scripts: Path | None = None) -> list[Path]:
    """Draw every applicable figure of :data:`FIGURES` (or those named in ``only``) into
    ``out_dir``, and with ``view`` the interactive :data:`VIEW_FILE` (loading BokehJS from
    ``shared_scripts`` when given, see :func:`bench.figures.html_view.write_view`); return the files."""
    written = []
    for name, (needs, draw) in FIGURES.items():
        if not all(c in frame.columns for c in needs) or (only is not None and name not in only):
            continue
        written.append(save_figure(draw(frame), Path(out_dir) / f"{name}.png"))
    if view:
        from bench.analysis.compare import RunLog

        label = frame.attrs.get("metadata", {}).get("scenario_name") or Path(out_dir).name
        html = write_view_beside([RunLog(label, frame, Path(out_dir))], out_dir, shared_scripts=shared_scripts)
        if html is not None:
            written.append(html)
    return written


def write_view_beside(runs, out_dir: Path, title: str | None = None,
                      shared_scripts: Path | None = None) -> Path | None:
    """Write the interactive HTML view (:mod:`bench.figures.html_view`) of ``runs`` (RunLog list) as
    ``out_dir/view.html``; None when Bokeh is not installed (the static figures still stand)."""
    from bench.figures.html_view import ViewUnavailable, write_view

    try:
        return write_view(runs, Path(out_dir) / VIEW_FILE, title=title, shared_scripts=shared_scripts)
    except ViewUnavailable:
        return None
