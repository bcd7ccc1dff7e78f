"""The run log format: a Parquet time history plus ``summary.json``, written and read.

A run directory holds::

    log.parquet    one row per step; columns as in bench.sim.runner.log_columns, units in
                   plant-channel names; the run's metadata as JSON in the file's
                   key-value metadata under b"bench"
    summary.json   metadata + metrics + how the run ended (written last: a directory
                   without it is an unfinished run)
    *.png          figures (bench.figures.plots)

Both files are written whole or not at all (:mod:`bench.io.atomic_files`); whole
directories are published by :mod:`bench.io.outdir`.

:func:`load_log` refuses, with :class:`LogError` naming the path it was given,
anything that is not a finished bench log: a missing, truncated or corrupt
``log.parquet``, a Parquet file without the bench metadata or columns, a corrupt
``summary.json``.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from bench.io.atomic_files import atomic_write, strict_json
from bench.errors import LogError, MissingLogError

if TYPE_CHECKING:
    from bench.sim.runner import RunResult

LOG_FILE = "log.parquet"
SUMMARY_FILE = "summary.json"
_META_KEY = b"bench"
#: columns every bench log has (bench.sim.runner.log_columns): the time, and the command and
#: output of each controlled output (``y_cmd``/``y``, or ``y_cmd_0``/``y_0``... when k > 1)
REQUIRED_COLUMNS = ("time_s", "y_cmd", "y")


class SharedAttr(dict):
    """A value of ``DataFrame.attrs`` that pandas hands on to every column, slice and
    result derived from the frame as itself, not as a deep copy.

    pandas deep-copies a frame's ``attrs`` into each Series it returns (``frame["y"]``,
    ``k * frame["y"]``); a run's metadata and summary are nested dicts of a few hundred
    entries, so every column read cost more than the arithmetic on a run's rows.
    Derived objects share the frame's metadata instead (read, never written, by this
    package).
    """

    def __deepcopy__(self, memo) -> SharedAttr:
        return self


def attach(frame: pd.DataFrame, **attrs) -> pd.DataFrame:
    """Set ``frame.attrs[key]`` to each of ``attrs`` (dicts, as :class:`SharedAttr`); return
    ``frame``."""
    for key, value in attrs.items():
        frame.attrs[key] = SharedAttr(value)
    return frame


#: Rows per block of :func:`column_major`: 512 rows of a few dozen float64 columns stay in cache.
TRANSPOSE_BLOCK_ROWS = 512


def column_major(rows: np.ndarray) -> np.ndarray:
    """The (n_rows, n_cols) array ``rows`` copied to a C-contiguous (n_cols, n_rows) array,
    block of rows by block of rows: a plain transposed copy of a run's log spends its time
    in cache misses, which blocks of rows that stay in cache avoid."""
    out = np.empty(rows.shape[::-1], dtype=rows.dtype)
    for start in range(0, rows.shape[0], TRANSPOSE_BLOCK_ROWS):
        stop = start + TRANSPOSE_BLOCK_ROWS
        out[:, start:stop] = rows[start:stop].T
    return out


def result_frame(result: RunResult) -> pd.DataFrame:
    """A run's data as a DataFrame, one column per log column, each stored contiguously
    (pandas would otherwise make the same transposed copy, the slow way)."""
    return pd.DataFrame(column_major(result.data).T, columns=list(result.columns), copy=False)


def write_log(out_dir: Path, frame: pd.DataFrame, meta: dict) -> Path:
    """Write ``frame`` with ``meta`` to ``out_dir/log.parquet`` atomically; return the path."""
    table = pa.Table.from_pandas(frame, preserve_index=False)
    existing = table.schema.metadata or {}
    table = table.replace_schema_metadata({**existing, _META_KEY: strict_json(meta)})
    path = Path(out_dir) / LOG_FILE
    # No dictionary encoding: a time history's floats hardly repeat, so pyarrow would build
    # each column's dictionary only to fall back to plain encoding (slower, and larger).
    # BYTE_STREAM_SPLIT puts the k-th bytes of all samples together: the sign and exponent
    # bytes of a smooth signal repeat, and zstd finds them (a smaller file, written quicker).
    atomic_write(path, lambda tmp: pq.write_table(table, tmp, compression="zstd", use_dictionary=False,
                                                  use_byte_stream_split=True))
    return path


def _metrics_as_floats(summary: dict) -> dict:
    """``summary`` with each null metric read back as NaN: the file writes a non-finite
    metric (the error percentage of a command that never moves, an overflow) as ``null``
    (:func:`bench.io.atomic_files.strict_json`), and a metric is a float."""
    metrics = summary.get("metrics")
    if isinstance(metrics, dict):
        summary["metrics"] = {k: float("nan") if v is None else v for k, v in metrics.items()}
    return summary


def _no_log(given, path: Path) -> str:
    """Why ``path`` (as ``given``) is not a run: it does not exist, or it is another kind of
    bench output (:data:`bench.io.outdir.OUTPUT_KINDS`), with the runs it holds, if any."""
    if not path.exists():
        return f"{given}: no {LOG_FILE} (no such file or directory)"
    from bench.io.outdir import OUTPUT_KINDS, output_kinds
    kinds = {k: v for k, v in output_kinds(path).items() if k != "run"}
    if not kinds:
        return f"{given}: no {LOG_FILE} (not a run directory?)"
    held = " and ".join(f"{OUTPUT_KINDS[k][0]} ({', '.join(v)})" for k, v in kinds.items())
    runs = sorted(p.parent for p in [*path.glob(f"*/{LOG_FILE}"), *path.glob(f"*/*/{LOG_FILE}")])
    where = (f"the runs in it are directories such as {runs[0]} ({len(runs)} in all)" if runs
             else "it holds no run's log")
    return f"{given}: no {LOG_FILE}: this is {held}, not a run; {where}"


def _check_one_run(given, summary: dict, frame: pd.DataFrame) -> None:
    """Refuse a ``summary.json`` that is not the summary of the log beside it (a file copied in
    from another run): another scenario than the log's metadata names, or another number of
    steps (``run.steps``) than the log has rows.  A summary is written with its log, last
    (:func:`bench.flight.experiment.run_scenario`), so the two agree for every run the bench
    writes, interrupted or not.

    Raises
    ------
    LogError
    """
    name, logged = summary.get("scenario_name"), frame.attrs["metadata"].get("scenario_name")
    steps = summary["run"].get("steps")
    if (isinstance(name, str) and isinstance(logged, str) and name != logged) or (
            isinstance(steps, int) and steps != len(frame)):
        raise LogError(f"{given}: {SUMMARY_FILE} and {LOG_FILE} are not of one run (the summary's is "
                       f"{name!r}, {steps} steps; the log's {logged!r}, {len(frame)} rows); fly the run "
                       f"again into this directory, or keep each run's two files together")


def load_log(path: str | Path, require_summary: bool = False) -> pd.DataFrame:
    """Read a run's log as a DataFrame.

    Parameters
    ----------
    path : a run directory or its ``log.parquet``
    require_summary : refuse an unfinished run (a log without ``summary.json``)

    Returns
    -------
    DataFrame
        One row per step.  ``df.attrs["metadata"]`` holds the run's metadata
        (scenario, versions, revision, units) and ``df.attrs["summary"]`` the
        contents of ``summary.json`` when present (a metric written as ``null``, not
        finite, read as NaN).

    Raises
    ------
    LogError
        (:class:`MissingLogError` when there is no log) naming ``path`` as given.
    """
    given = path
    path = Path(path)
    file = path / LOG_FILE if path.is_dir() else path
    if not file.is_file():
        raise MissingLogError(_no_log(given, path))
    try:
        table = pq.read_table(file)
    except (OSError, pa.ArrowException) as exc:
        raise LogError(f"{given}: {file.name} cannot be read as Parquet (truncated or corrupt?): "
                       f"{exc}") from None
    raw = (table.schema.metadata or {}).get(_META_KEY)
    names = set(table.column_names)
    missing = [c for c in REQUIRED_COLUMNS if c not in names and f"{c}_0" not in names]
    if raw is None or missing:
        raise LogError(f"{given}: {file.name} is a Parquet file but not a bench run log "
                       f"({'no bench metadata' if raw is None else 'no column ' + ', '.join(missing)})")
    try:
        meta = json.loads(raw)
    except ValueError:
        raise LogError(f"{given}: {file.name}: its bench metadata is not valid JSON") from None
    frame = table.to_pandas()
    attach(frame, metadata=meta if isinstance(meta, dict) else {}, summary={})
    summary = file.parent / SUMMARY_FILE
    if summary.exists():
        try:
            data = json.loads(summary.read_bytes().decode("utf-8"))
        except (OSError, ValueError) as exc:
            raise LogError(f"{given}: {SUMMARY_FILE} is not valid JSON (corrupt?): {exc}") from None
        if not isinstance(data, dict) or not isinstance(data.get("run"), dict):
            raise LogError(f"{given}: {SUMMARY_FILE} is not a bench run summary (no 'run' section)")
        _check_one_run(given, data, frame)
        attach(frame, summary=_metrics_as_floats(data))
    elif require_summary:
        raise LogError(f"{given}: an unfinished run ({LOG_FILE} without {SUMMARY_FILE}); "
                       f"run it again to completion")
    return frame


def part_of_run(target: str | Path, run: str | Path) -> str | None:
    """What of the run ``run`` writing the file ``target`` would destroy, or None.

    Parameters
    ----------
    target : a file a command is about to write (``--out``)
    run : the run it reads (a run directory or its ``log.parquet``)

    Returns
    -------
    str or None
        ``"the run directory"`` when ``target`` is the run directory or one holding it,
        ``"the run's <name>"`` when it is the file ``run`` names, the run's log, its
        ``summary.json`` or one of its figures (an existing ``*.png``); None otherwise (a file beside
        them, such as an earlier export or ``view.html``, may be replaced).
    """
    target, given = Path(os.path.realpath(target)), Path(os.path.realpath(run))
    run_dir = given if given.is_dir() else given.parent
    if target == run_dir or target in run_dir.parents:
        return "the run directory"
    if target == given or (target.parent == run_dir and (
            target.name in (LOG_FILE, SUMMARY_FILE) or (target.suffix.lower() == ".png" and target.exists()))):
        return f"the run's {target.name}"
    return None
