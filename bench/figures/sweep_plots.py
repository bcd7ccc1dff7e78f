"""Figures of a sweep's results table (matplotlib, Agg; never imported by simulation code).

:func:`write_sweep_figures` draws ``map.png``: for the two keys of the sweep's
``map``, one panel per variant (baseline and augmented side by side) coloured by
the tracking metric on one shared log scale, departed cases hatched with their
departure time, failed cases marked; then, when the sweep has ``baseline`` and
``augmented`` variants, the ratio augmented/baseline as a heat map (blue: the NN
reduces the error).  A full grid is drawn as cells, other designs as points.
Keys varied besides the two map axes are collapsed to their worst case (the
title says so).
"""

from __future__ import annotations

import textwrap

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.colors import LogNorm  # noqa: E402

#: Key-name suffix -> unit, longest first (``speed_fps`` -> ft/s).
UNIT_SUFFIXES = (("_rad_s", "rad/s"), ("_deg_s", "deg/s"), ("_fps", "ft/s"), ("_ft", "ft"),
                 ("_deg", "deg"), ("_rad", "rad"), ("_hz", "Hz"), ("_pct", "%"), ("_s", "s"),
                 ("_lb", "lb"), ("_m", "m"))
MAX_CELLS_PER_AXIS = 30


def axis_label(key: str) -> str:
    """``plant.speed_fps`` -> ``speed, ft/s  (plant.speed_fps)``; keys without a unit stay as they are."""
    leaf = key.rsplit(".", 1)[-1]
    for suffix, unit in UNIT_SUFFIXES:
        if leaf.endswith(suffix) and len(leaf) > len(suffix):
            return f"{leaf[: -len(suffix)].replace('_', ' ')}, {unit}  ({key})"
    return key


def metric_label(metric: str) -> str:
    leaf = metric.replace("_pct", ", % of peak y_m")
    return leaf.replace("_", " ")


def collapse(table: pd.DataFrame, x: str, y: str, metric: str) -> pd.DataFrame:
    """One row per (variant, x, y): worst metric, departed if any case departed, earliest departure."""
    t = table.copy()
    t["_error"] = t["status"].isin(["error", "lost"])
    t["_metric"] = pd.to_numeric(t.get(metric), errors="coerce") if metric in t else np.nan
    t["_dep_t"] = pd.to_numeric(t.get("departure_time_s"), errors="coerce")
    g = t.groupby(["variant", x, y], sort=True)
    return g.agg(metric=("_metric", "max"), departed=("departed", "any"), error=("_error", "any"),
                 departure_time_s=("_dep_t", "min"), n=("case", "size")).reset_index()


def _is_grid(points: pd.DataFrame, x: str, y: str) -> bool:
    ux, uy = points[x].unique(), points[y].unique()
    return (len(points[[x, y]].drop_duplicates()) == len(ux) * len(uy)
            and max(len(ux), len(uy)) <= MAX_CELLS_PER_AXIS)


def _fmt(v) -> str:
    return f"{v:g}" if isinstance(v, (int, float, np.integer, np.floating)) else str(v)


def _cell_text(row) -> str:
    if row.error:
        return "error"
    if row.departed:
        return f"dep.\n{row.departure_time_s:.3g} s"
    return f"{row.metric:.2g}" if np.isfinite(row.metric) else ""


def _draw_cells(ax, data: pd.DataFrame, x: str, y: str, value: str, norm, cmap, texts):
    xs, ys = sorted(data[x].unique()), sorted(data[y].unique())
    grid = np.full((len(ys), len(xs)), np.nan)
    for row in data.itertuples(index=False):
        grid[ys.index(getattr(row, "cy")), xs.index(getattr(row, "cx"))] = getattr(row, value)
    grid = _on_log_scale(grid, norm)
    image = ax.imshow(np.ma.masked_invalid(grid), origin="lower", aspect="auto", norm=norm, cmap=cmap,
                      extent=(-0.5, len(xs) - 0.5, -0.5, len(ys) - 0.5))
    ax.set_facecolor("#d9d9d9")
    fontsize = 7 if len(xs) <= 6 else 6
    for row, text, marked in texts:
        i, j = xs.index(row.cx), ys.index(row.cy)
        failed = text == "error"
        if marked:   # departed: dark, red-hatched; failed (not flown): light grey
            ax.add_patch(plt.Rectangle((i - 0.5, j - 0.5), 1, 1, facecolor="#eeeeee" if failed else "#404040",
                                       edgecolor="#999999" if failed else "red", hatch=None if failed else "xx",
                                       linewidth=1.0))
        colour = ("black" if failed else "white") if marked else _text_colour(grid[j, i], norm, cmap)
        ax.text(i, j, text, ha="center", va="center", fontsize=fontsize, color=colour)
    ax.set_xticks(range(len(xs)), [_fmt(v) for v in xs], rotation=45 if len(xs) > 6 else 0)
    ax.set_yticks(range(len(ys)), [_fmt(v) for v in ys])
    return image


def _text_colour(value: float, norm, cmap) -> str:
    """Black on light cells, white on dark ones."""
    if not np.isfinite(value):
        return "black"
    r, g, b, _ = plt.get_cmap(cmap)(norm(value))
    return "black" if 0.299 * r + 0.587 * g + 0.114 * b > 0.5 else "white"


def _draw_points(ax, data: pd.DataFrame, value: str, norm, cmap, marks):
    ok = data[~data.index.isin([i for i, _ in marks])]
    image = ax.scatter(ok["cx"], ok["cy"], c=_on_log_scale(ok[value].to_numpy(dtype=float), norm),
                       norm=norm, cmap=cmap, s=60, edgecolor="k")
    for idx, label in marks:
        row = data.loc[idx]
        ax.scatter([row["cx"]], [row["cy"]], marker="X", s=120, color="red" if label != "error" else "grey",
                   edgecolor="k", zorder=3)
    return image


def _on_log_scale(values: np.ndarray, norm: LogNorm) -> np.ndarray:
    """``values`` with the exact zeros (and any value <= 0) at the scale's bottom: a log scale
    has no place for them, and left as they are they would be drawn in the grey of a failed case."""
    return np.where(np.isfinite(values) & (values <= 0), norm.vmin, values)


def _log_norm(values: pd.Series, centre: float | None = None) -> LogNorm:
    v = values[np.isfinite(values) & (values > 0)]
    lo, hi = (float(v.min()), float(v.max())) if len(v) else (0.1, 10.0)
    if centre is not None:   # symmetric about the centre on a log scale
        span = max(hi / centre, centre / lo, 2.0)
        return LogNorm(centre / span, centre * span)
    return LogNorm(lo, hi if hi > lo else lo * 10)


def _panel(ax, data, x, y, value, norm, cmap, marks, use_grid):
    data = data.assign(cx=data[x], cy=data[y]).reset_index(drop=True)
    if use_grid:
        texts = [(row, text, marked) for row, text, marked in marks(data)]
        image = _draw_cells(ax, data, x, y, value, norm, cmap, texts)
    else:
        flagged = [(i, text) for i, (row, text, marked) in enumerate(marks(data)) if marked or text == "error"]
        image = _draw_points(ax, data, value, norm, cmap, flagged)
    ax.set_xlabel(axis_label(x))
    ax.set_ylabel(axis_label(y))
    return image


def _variant_marks(data):
    for row in data.itertuples(index=False):
        yield row, _cell_text(row), bool(row.departed or row.error)


def ratio_frame(cells: pd.DataFrame, x: str, y: str) -> pd.DataFrame:
    """augmented/baseline metric per (x, y), with who departed."""
    base = cells[cells.variant == "baseline"].set_index([x, y])
    aug = cells[cells.variant == "augmented"].set_index([x, y])
    both = base.merge(aug, left_index=True, right_index=True, suffixes=("_b", "_a")).reset_index()
    both["ratio"] = both["metric_a"] / both["metric_b"]
    both.loc[both.departed_a | both.departed_b | both.error_a | both.error_b, "ratio"] = np.nan
    return both


def _ratio_marks(data):
    for row in data.itertuples(index=False):
        if row.error_a or row.error_b:
            yield row, "error", True
        elif row.departed_b and not row.departed_a:
            yield row, "NN\nsaves", True
        elif row.departed_a and not row.departed_b:
            yield row, "NN\ndep.", True
        elif row.departed_a:
            yield row, "both\ndep.", True
        else:
            yield row, f"{row.ratio:.2g}", False


def map_figure(table: pd.DataFrame, x: str, y: str, metric: str, title: str, varied: list[str]):
    """The departure/tracking map (variants side by side) and the augmented/baseline ratio."""
    cells = collapse(table, x, y, metric)
    variants = list(dict.fromkeys(table["variant"]))
    has_ratio = {"baseline", "augmented"} <= set(variants)
    use_grid = _is_grid(cells[[x, y]].drop_duplicates(), x, y)
    n = len(variants) + has_ratio
    fig, axes = plt.subplots(1, n, figsize=(5.2 * n + 1.2, 4.8), squeeze=False, layout="constrained")
    axes = axes[0]
    norm = _log_norm(cells.loc[~cells.departed & ~cells.error, "metric"])
    image = None
    for ax, variant in zip(axes, variants):
        image = _panel(ax, cells[cells.variant == variant], x, y, "metric", norm, "viridis",
                       _variant_marks, use_grid)
        ax.set_title(variant)
    fig.colorbar(image, ax=list(axes[: len(variants)]), label=metric_label(metric) + " (log scale)",
                 shrink=0.9)
    if has_ratio:
        ratios = ratio_frame(cells, x, y)
        rnorm = _log_norm(ratios["ratio"], centre=1.0)
        rimage = _panel(axes[-1], ratios, x, y, "ratio", rnorm, "RdBu_r", _ratio_marks, use_grid)
        axes[-1].set_title("augmented / baseline")
        fig.colorbar(rimage, ax=axes[-1], label=f"ratio of {metric_label(metric)}\n(<1: the NN helps)")
    others = [k for k in varied if k not in (x, y)]
    note = f"; worst case over {', '.join(others)}" if others else ""
    width_chars = int(12 * fig.get_figwidth())     # what a line of 9-pt text holds, about
    legend = textwrap.fill("red hatch: departed (dep. = departure time); grey 'error': case failed, "
                           "see the table's 'error' column"
                           + ("; ratio: 'NN saves' = only the baseline departed" if has_ratio else ""),
                           width_chars)
    fig.suptitle(f"{textwrap.fill(title, width_chars)}\n"
                 f"{textwrap.fill(f'{metric_label(metric)} over {x} x {y}{note}', width_chars)}\n{legend}",
                 fontsize=9)
    return fig


def map_problem(table: pd.DataFrame, sweep) -> str | None:
    """Why the sweep's ``map`` cannot be drawn from ``table`` (its metric is no column of it:
    a misspelt name, or one this plant does not log), or None."""
    spec = sweep.sweep.map
    if spec is None or spec.metric in table.columns:
        return None
    known = [c for c in table.columns if table[c].dtype.kind == "f"
             and c not in sweep.sweep.varied_keys and not c.endswith("wall_time_s")]
    return (f"{sweep.path}: key 'map.metric': {spec.metric!r} is not a column of the results table, "
            f"so no map is drawn (its numeric columns: {', '.join(known[:12])}"
            f"{', ...' if len(known) > 12 else ''})")


def write_sweep_figures(table: pd.DataFrame, sweep, out_dir: str | Path) -> list[Path]:
    """Write ``map.png`` for a sweep with a ``map`` (``sweep`` a :class:`bench.studies.sweep.LoadedSweep`);
    nothing when :func:`map_problem` finds one."""
    spec = sweep.sweep.map
    if spec is None or not len(table) or map_problem(table, sweep) is not None:
        return []
    title = sweep.sweep.description or sweep.name
    fig = map_figure(table, spec.x, spec.y, spec.metric, title, sweep.sweep.varied_keys)
    path = Path(out_dir) / "map.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return [path]
