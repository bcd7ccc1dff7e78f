"""Overlay figures of several comparable runs (matplotlib, Agg backend).

:func:`write_overlay_figures` draws, for the runs of one comparison:

    overlay_response.png   command, response model and each run's output
    overlay_controls.png   each run's applied control (and elevon position when logged)
    overlay_nn.png         each NN-augmented run's NN output u_ad
    overlay_errors.png     each run's tracking error e = y_m - y (Fig. 9's sign, e = z_m - z)
    overlay_difference.png each later run's output minus the first run's (y_aug - y_base)

Long logs are decimated *for drawing only* (a min/max envelope per bucket, so
peaks survive); metrics always use the full log (:mod:`bench.compare`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from bench.compare import RunLog  # noqa: E402
from bench.log import atomic_write  # noqa: E402
from bench.plots import LEGEND_OUTSIDE as _LEGEND, output_display, overlap_styles, stacked_axes  # noqa: E402

#: at most this many points per drawn line (x2 for the min/max envelope)
MAX_PLOT_POINTS = 3000
_RUN_COLORS = ("#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf")


def decimate_envelope(t: np.ndarray, y: np.ndarray, max_points: int = MAX_PLOT_POINTS):
    """Thin ``(t, y)`` to about ``2 * max_points`` points keeping each bucket's min and max.

    Returns the input unchanged when it is already short enough.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    n = t.size
    if n <= 2 * max_points:
        return t, y
    size = int(np.ceil(n / max_points))
    m = n // size
    tb = t[: m * size].reshape(m, size)
    yb = y[: m * size].reshape(m, size)
    with np.errstate(invalid="ignore"):
        i_min = np.nanargmin(np.where(np.isfinite(yb), yb, np.inf), axis=1)
        i_max = np.nanargmax(np.where(np.isfinite(yb), yb, -np.inf), axis=1)
    first = np.minimum(i_min, i_max)
    second = np.maximum(i_min, i_max)
    rows = np.arange(m)
    t_out = np.column_stack([tb[rows, first], tb[rows, second]]).ravel()
    y_out = np.column_stack([yb[rows, first], yb[rows, second]]).ravel()
    if m * size < n:
        t_out = np.r_[t_out, t[m * size:]]
        y_out = np.r_[y_out, y[m * size:]]
    return t_out, y_out


def _display(runs: Sequence[RunLog]) -> tuple[str, float]:
    return output_display(runs[0].metadata)


def _title(text: str, runs: Sequence[RunLog], fig_no: int | None) -> str:
    head = f"Fig. {fig_no} equivalent: " if fig_no else ""
    names = " vs ".join(r.label for r in runs)
    return f"{head}{text}\n{names}"


def _plot(ax, run_t, values, **kw):
    t, v = decimate_envelope(run_t, values)
    ax.plot(t, v, **kw)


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
    label, k = _display(runs)
    fig, (ax,) = _new(1, 3.6)
    ref = runs[0].frame
    t = ref["time_s"].to_numpy()
    _plot(ax, t, k * ref["y_cmd"].to_numpy(), color="0.35", ls="--", lw=1.2, label="command $y_c$")
    _plot(ax, t, k * ref["y_model"].to_numpy(), color="#1f77b4", lw=2.4, alpha=0.6,
          label="response model $y_m$")
    for run, color, style in zip(runs, _RUN_COLORS, overlap_styles(len(runs))):
        f = run.frame
        _plot(ax, f["time_s"].to_numpy(), k * f["y"].to_numpy(), color=color, label=run.label, **style)
    ax.set_ylabel(label)
    ax.set_xlabel("time [s]")
    ax.legend(**_LEGEND)
    ax.set_title(_title("Command and response", runs, fig_no), fontsize=10)
    _mark_departures(runs, [ax])
    return fig


def fig_overlay_errors(runs: Sequence[RunLog], fig_no: int | None = None) -> plt.Figure:
    label, k = _display(runs)
    fig, (ax,) = _new(1, 3.2)
    for run, color, style in zip(runs, _RUN_COLORS, overlap_styles(len(runs))):
        f = run.frame
        _plot(ax, f["time_s"].to_numpy(), k * (f["y_model"].to_numpy() - f["y"].to_numpy()),
              color=color, label=run.label, **style)
    ax.set_ylabel(f"tracking error $e = y_m - y$\n{label}")
    ax.set_xlabel("time [s]")
    ax.legend(**_LEGEND)
    ax.set_title(_title("Tracking error $e = y_m - y$ (sign of Fig. 9)", runs, fig_no), fontsize=10)
    _mark_departures(runs, [ax])
    return fig


def fig_overlay_difference(runs: Sequence[RunLog], fig_no: int | None = None) -> plt.Figure | None:
    """Each later run's output minus the first run's, on their common time span (y_aug - y_base)."""
    if len(runs) < 2:
        return None
    label, k = _display(runs)
    fig, (ax,) = _new(1, 3.2)
    ref = runs[0].frame
    for run, color in zip(runs[1:], _RUN_COLORS[1:]):
        f = run.frame
        n = min(len(f), len(ref))
        _plot(ax, f["time_s"].to_numpy()[:n], k * (f["y"].to_numpy()[:n] - ref["y"].to_numpy()[:n]),
              color=color, lw=1.0, label=f"{run.label} - {runs[0].label}")
    ax.axhline(0.0, color="0.5", lw=0.6)
    ax.set_ylabel(f"y - y of {runs[0].label}\n{label}", fontsize=9)
    ax.set_xlabel("time [s]")
    ax.legend(**_LEGEND)
    ax.set_title(_title(f"Output difference from {runs[0].label}", runs, fig_no), fontsize=10)
    _mark_departures(runs, [ax])
    return fig


def fig_overlay_controls(runs: Sequence[RunLog], fig_no: int | None = None) -> plt.Figure:
    has_elevon = all("elevon_pos_deg" in r.frame for r in runs)
    fig, axes = _new(2 if has_elevon else 1, 2.8)
    unit = runs[0].metadata.get("control_label", "u")
    for run, color, style in zip(runs, _RUN_COLORS, overlap_styles(len(runs))):
        f = run.frame
        t = f["time_s"].to_numpy()
        _plot(axes[0], t, f["u"].to_numpy(), color=color, label=run.label, **style)
        if has_elevon:
            _plot(axes[1], t, f["elevon_pos_deg"].to_numpy(), color=color, label=run.label, **style)
    axes[0].set_ylabel(f"applied control $u$\n{unit}")
    axes[0].legend(**_LEGEND)
    if has_elevon:
        axes[1].set_ylabel("elevon position [deg]")
        axes[1].legend(**_LEGEND)
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title(_title("Control signals", runs, fig_no), fontsize=10)
    _mark_departures(runs, axes)
    return fig


def _nn_enabled(run: RunLog) -> bool:
    nn = (run.metadata.get("scenario") or {}).get("nn") or {}
    if "enabled" in nn:
        return bool(nn["enabled"])
    return bool(np.any(run.frame["u_adaptive"].to_numpy() != 0.0))


def fig_overlay_nn(runs: Sequence[RunLog], fig_no: int | None = None) -> plt.Figure | None:
    with_nn = [(r, c) for r, c in zip(runs, _RUN_COLORS) if _nn_enabled(r)]
    if not with_nn:
        return None
    fig, (ax,) = _new(1, 3.0)
    unit = runs[0].metadata.get("control_label", "u")
    for run, color in with_nn:
        f = run.frame
        _plot(ax, f["time_s"].to_numpy(), f["u_adaptive"].to_numpy(), color=color, lw=1.0,
              label=run.label)
    ax.set_ylabel(f"NN output $u_{{ad}}$\n{unit}")
    ax.set_xlabel("time [s]")
    ax.legend(**_LEGEND)
    ax.set_title(_title("NN output", [r for r, _ in with_nn], fig_no), fontsize=10)
    _mark_departures([r for r, _ in with_nn], [ax], [c for _, c in with_nn])
    return fig


#: figure name -> drawing function; the file is ``overlay_<name>.png``
OVERLAYS = {
    "response": fig_overlay_response,
    "controls": fig_overlay_controls,
    "nn": fig_overlay_nn,
    "errors": fig_overlay_errors,
    "difference": fig_overlay_difference,
}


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
        fig.tight_layout()
        path = out / f"overlay_{name}.png"
        atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))
        plt.close(fig)
        written.append(path)
    return written
