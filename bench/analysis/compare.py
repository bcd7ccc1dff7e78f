"""Comparing run logs: load them, check they can be compared, tabulate their metrics.

Pure data (no plotting; :mod:`bench.figures.compare_plots` draws the overlays)::

    from bench.analysis.compare import load_runs, check_comparable, metrics_table
    runs = load_runs(["reproduce/simple_baseline", "reproduce/simple_augmented"])
    problems = check_comparable(runs)       # [] when they can be compared
    table = metrics_table(runs)             # one row per run

Two runs are comparable when they were flown on the same time grid (same step
``dt_s`` and the same planned duration) with the same command signal.  A run
that departed stops early; it stays comparable with one that did not, and the
command is checked over the time both flew.  Every metric comes from
:func:`bench.analysis.metrics.run_metrics`, so a comparison and a run's own summary agree.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np
import pandas as pd

from bench.io.atomic_files import atomic_write_text
from bench.io.log import load_log
from bench.analysis.metrics import output_columns, run_metrics

#: the table's columns, in order, with a short heading and the unit (``y`` = the log's output units)
TABLE_COLUMNS: tuple[tuple[str, str], ...] = (
    ("run", ""),
    ("scenario", ""),
    ("departed", ""),
    ("departure_time_s", "s"),
    ("rms_tracking_error", "y"),
    ("peak_tracking_error", "y"),
    ("peak_tracking_error_pct", "% of peak y_m"),
    ("peak_u", "u"),
    ("peak_u_rate_per_s", "u/s"),
    ("peak_elevon_deg", "deg"),
    ("peak_elevon_rate_deg_s", "deg/s"),
    ("time_on_position_limit_s", "s"),
    ("time_on_rate_limit_s", "s"),
    ("peak_nn_output", "u"),
)

#: relative tolerance on the command signal of two comparable runs
COMMAND_RTOL = 1e-9
#: absolute tolerance on the command, in units of the larger command peak
COMMAND_ATOL_REL = 1e-9


@dataclass
class RunLog:
    """One run's log as the comparison sees it.

    Attributes
    ----------
    label : str
        The name shown in tables and legends (the run directory's name, made unique).
    frame : DataFrame
        The log, with ``attrs["metadata"]`` and ``attrs["summary"]``.
    path : Path or None
        The run directory, when loaded from disk.
    """

    label: str
    frame: pd.DataFrame
    path: Path | None = None
    metadata: dict = field(init=False)
    summary: dict = field(init=False)

    def __post_init__(self) -> None:
        self.metadata = self.frame.attrs.get("metadata", {}) or {}
        self.summary = self.frame.attrs.get("summary", {}) or {}

    @property
    def dt_s(self) -> float:
        """The run's step, s (from the metadata, else from the time column)."""
        dt = self.metadata.get("dt_s")
        if dt is None:
            t = self.frame["time_s"].to_numpy()
            dt = float(t[1] - t[0]) if t.size > 1 else float("nan")
        return float(dt)

    @property
    def planned_duration_s(self) -> float:
        """The duration the run was set to fly, s (a departed run flew less)."""
        scen = self.metadata.get("scenario") or {}
        if "duration_s" in scen:
            return float(scen["duration_s"])
        return float(self.frame["time_s"].iloc[-1])

    @property
    def scenario_name(self) -> str:
        return str(self.metadata.get("scenario_name", self.summary.get("scenario_name", "")))

    @property
    def departed(self) -> bool:
        return bool((self.summary.get("run") or {}).get("departed", False))

    @property
    def departure_time_s(self) -> float | None:
        t = (self.summary.get("run") or {}).get("departure_time_s")
        return None if t is None else float(t)


def _unique_labels(paths: Sequence[Path]) -> list[str]:
    labels = [p.resolve().name or str(p) for p in paths]
    if len(set(labels)) == len(labels):
        return labels
    return [str(p) for p in paths]


def load_runs(paths: Iterable[str | Path]) -> list[RunLog]:
    """Load finished run directories (or their ``log.parquet``) as :class:`RunLog` objects.

    Raises
    ------
    bench.errors.LogError
        Naming the path as given, for a path that is not a finished bench run: no log
        (:class:`bench.errors.MissingLogError`, a ``FileNotFoundError``), a truncated or
        corrupt log, a Parquet file that is not a bench log, a corrupt ``summary.json``,
        or a log without ``summary.json`` (an unfinished or interrupted run).
    """
    given = [Path(p) for p in paths]
    frames = [load_log(p, require_summary=True) for p in given]
    dirs = [p.parent if p.is_file() else p for p in given]
    return [RunLog(label, frame, d) for label, frame, d in zip(_unique_labels(dirs), frames, dirs)]


def _pair_problems(a: RunLog, b: RunLog) -> list[str]:
    problems = []
    if not np.isclose(a.dt_s, b.dt_s, rtol=1e-9, atol=0.0):
        problems.append(f"time steps differ (dt_s {a.dt_s:g} s vs {b.dt_s:g} s)")
    if not np.isclose(a.planned_duration_s, b.planned_duration_s, rtol=1e-9, atol=1e-12):
        problems.append(f"durations differ ({a.planned_duration_s:g} s vs {b.planned_duration_s:g} s)")
    if problems:
        return problems
    n = min(len(a.frame), len(b.frame))
    t_a, t_b = a.frame["time_s"].to_numpy()[:n], b.frame["time_s"].to_numpy()[:n]
    if not np.allclose(t_a, t_b, rtol=0.0, atol=1e-6 * a.dt_s):
        k = int(np.argmax(~np.isclose(t_a, t_b, rtol=0.0, atol=1e-6 * a.dt_s)))
        problems.append(f"time grids differ (row {k}: t = {t_a[k]:g} s vs {t_b[k]:g} s)")
        return problems
    cmd_a = [c for _, _, c in output_columns(a.frame)]
    cmd_b = [c for _, _, c in output_columns(b.frame)]
    if cmd_a != cmd_b:
        problems.append(f"the runs have different controlled outputs ({', '.join(cmd_a)} vs "
                        f"{', '.join(cmd_b)})")
        return problems
    for name in cmd_a:
        c_a, c_b = a.frame[name].to_numpy()[:n], b.frame[name].to_numpy()[:n]
        scale = max(float(np.max(np.abs(c_a), initial=0.0)), float(np.max(np.abs(c_b), initial=0.0)), 1e-300)
        close = np.isclose(c_a, c_b, rtol=COMMAND_RTOL, atol=COMMAND_ATOL_REL * scale)
        if not close.all():
            k = int(np.argmax(~close))
            problems.append(
                f"command signals differ (first at t = {t_a[k]:g} s: {name} {c_a[k]:.6g} vs {c_b[k]:.6g}; "
                f"peak |{name}| {np.max(np.abs(c_a)):.6g} vs {np.max(np.abs(c_b)):.6g})")
    return problems


def check_comparable(runs: Sequence[RunLog]) -> list[str]:
    """Every reason the runs cannot be compared (each run against the first); [] if they can.

    Each message names the two runs, e.g.
    ``"'a' and 'b': durations differ (5 s vs 10 s)"``.
    """
    out = []
    seen: dict[Path, RunLog] = {}
    for run in runs:
        if run.path is None:
            continue
        first = seen.setdefault(run.path.resolve(), run)
        if first is not run:
            out.append(f"{first.label!r} and {run.label!r}: the same run given twice")
    for other in runs[1:]:
        out += [f"{runs[0].label!r} and {other.label!r}: {p}" for p in _pair_problems(runs[0], other)]
    return out


def metrics_table(runs: Sequence[RunLog]) -> pd.DataFrame:
    """One row per run: the columns of :data:`TABLE_COLUMNS` that any run has.

    Metrics are in the log's units (``y`` the controlled output as logged,
    ``u`` the control); a metric a run's plant does not have (elevon channels in
    the simple example) is NaN, and a column no run has is left out.
    """
    rows = []
    for run in runs:
        m = run_metrics(run.frame, run.dt_s)
        row = {"run": run.label, "scenario": run.scenario_name, "departed": run.departed,
               "departure_time_s": run.departure_time_s if run.departure_time_s is not None else np.nan}
        row.update({k: m.get(k, np.nan) for k, _ in TABLE_COLUMNS if k not in row})
        rows.append(row)
    table = pd.DataFrame(rows, columns=[k for k, _ in TABLE_COLUMNS])
    keep = [k for k, _ in TABLE_COLUMNS
            if k in ("run", "scenario", "departed", "departure_time_s") or table[k].notna().any()]
    return table[keep]


def max_response_difference(a: RunLog, b: RunLog) -> float:
    """Peak ``|y_a - y_b|`` over the time both runs flew, in the log's output units (the
    largest over the controlled outputs)."""
    n = min(len(a.frame), len(b.frame))
    peaks = []
    for y, _, _ in output_columns(a.frame):
        d = a.frame[y].to_numpy()[:n] - b.frame[y].to_numpy()[:n]
        d = d[np.isfinite(d)]
        peaks.append(float(np.max(np.abs(d))) if d.size else float("nan"))
    return max(peaks)


# --------------------------------------------------------------------------- formatting
def _cell(value) -> str:
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, str):
        return value
    if value is None or (isinstance(value, float) and not np.isfinite(value)):
        return "-"
    return f"{value:.4g}"


def _headings(table: pd.DataFrame) -> list[str]:
    units = dict(TABLE_COLUMNS)
    return [f"{c} [{units[c]}]" if units.get(c) else c for c in table.columns]


def _output_quantity(run: RunLog) -> str:
    outputs = run.metadata.get("outputs") or []
    labels = [str(o.get("label")) for o in outputs if isinstance(o, dict) and o.get("label")]
    return ", ".join(labels) if labels else str(run.metadata.get("output_label", "y"))


def _control_quantity(run: RunLog) -> str:
    return str(run.metadata.get("control_label", "u"))


def mixed_quantities(runs: Sequence[RunLog]) -> dict[str, str]:
    """The table's symbols (``y``, ``u``) that stand for different quantities in different
    runs (runs on other plants, compared with ``--force``), each with what it is in each run,
    e.g. ``{"y": "x1 in 'a', alpha - alpha_trim [rad] in 'b'"}``; {} when they agree."""
    out = {}
    for symbol, quantity in (("y", _output_quantity), ("u", _control_quantity)):
        per_run = [(run.label, quantity(run)) for run in runs]
        if len({q for _, q in per_run}) > 1:
            out[symbol] = ", ".join(f"{q} in {label!r}" for label, q in per_run)
    return out


def units_note(runs: Sequence[RunLog]) -> str:
    """One line saying what ``y`` and ``u`` are in the table (from the logs' metadata); where
    they are different quantities in different runs (:func:`mixed_quantities`), it names each
    run's and says that those columns do not compare across the runs."""
    meta = runs[0].metadata if runs else {}
    disp = meta.get("output_display") or {}
    y_part = f"y = {meta.get('output_label', 'y')} as logged"
    scale = float(disp.get("scale", 1.0) or 1.0)
    if disp.get("label") and scale != 1.0:
        y_part += f" (displayed in figures as {disp['label']} = {scale:g} x y)"
    parts = {"y": y_part, "u": f"u = {meta.get('control_label', 'u')}"}
    for symbol, what in mixed_quantities(runs).items():
        parts[symbol] = (f"{symbol} = {what} (different quantities: the [{symbol}] columns do not "
                         f"compare across the runs)")
    return f"{parts['y']}; {parts['u']}"


def format_text(table: pd.DataFrame) -> str:
    """The table as aligned plain text for a terminal (one run per column: tables are wide)."""
    heads = _headings(table)
    width = max(len(h) for h in heads)
    cols = [[_cell(v) for v in table[c]] for c in table.columns]
    col_w = [max(len(v) for v in row) for row in zip(*cols)] if len(table) else []
    lines = []
    for head, values in zip(heads, cols):
        lines.append(f"{head:<{width}}  " + "  ".join(f"{v:>{w}}" for v, w in zip(values, col_w)))
    return "\n".join(lines)


def format_markdown(table: pd.DataFrame) -> str:
    """The table as a GitHub-flavoured Markdown table (one run per row)."""
    heads = _headings(table)
    lines = ["| " + " | ".join(heads) + " |", "|" + "|".join("---" for _ in heads) + "|"]
    for _, row in table.iterrows():
        lines.append("| " + " | ".join(_cell(v) for v in row) + " |")
    return "\n".join(lines) + "\n"


def write_table(table: pd.DataFrame, out_dir: str | Path, note: str = "") -> tuple[Path, Path]:
    """Write ``metrics.csv`` (full precision) and ``metrics.md`` into ``out_dir``, atomically."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    csv_path, md_path = out / "metrics.csv", out / "metrics.md"
    csv_text = table.to_csv(index=False, float_format="%.9g")
    md_text = format_markdown(table) + (f"\n{note}\n" if note else "")
    atomic_write_text(csv_path, csv_text)
    atomic_write_text(md_path, md_text)
    return csv_path, md_path
