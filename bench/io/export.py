"""Export a run log to MATLAB ``.mat`` or to CSV, for tools that do not read Parquet.

::

    from bench.io.export import export_run
    export_run("runs/simple_augmented", "mat")      # runs/simple_augmented/log.mat
    export_run("runs/simple_augmented", "csv")      # log.csv + log.meta.json

``.mat`` (MATLAB 5 format, ``scipy.io.savemat``, compressed): one column vector per log
column under a valid MATLAB name (:func:`matlab_name`; the log's names already are, so
``time_s``, ``y``, ``alpha_deg`` ... keep their names), ``column_names`` (a cell array
of the log's names in order, aligned with ``variable_names``), and ``metadata_json`` /
``summary_json``: the run's metadata and ``summary.json`` as JSON text — MATLAB's
``jsondecode(metadata_json)`` gives the struct.  JSON text rather than a MATLAB struct
because the metadata holds nulls, nested lists and keys that are not valid field names.

CSV: one header line of the column names (units are in the names, see
docs/log_format.md) and one row per step at full precision (``repr`` of each float, so
reading it back gives the same numbers), with the metadata in a sidecar
``<name>.meta.json`` (``{"metadata": ..., "summary": ...}``).  A sidecar rather than a
``#`` comment line keeps the CSV plain: spreadsheets, MATLAB ``readtable`` and pandas
read it without a comment option, and the nested metadata stays JSON.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd

from bench.io.atomic_files import atomic_write, atomic_write_text, strict_json
from bench.errors import ExportError
from bench.io.log import load_log, part_of_run
from bench.io.outdir import check_out_file

FORMATS = ("mat", "csv")
#: the suffixes of the bench's other files: an export named so would pass for one of them
OTHER_SUFFIXES = ("parquet", "json", "html", "png")
#: MATLAB's namelengthmax
MATLAB_NAME_MAX = 63


def matlab_name(name: str) -> str:
    """A valid MATLAB variable name for ``name``: letters, digits, ``_``; starts with a
    letter; at most :data:`MATLAB_NAME_MAX` characters."""
    out = re.sub(r"[^A-Za-z0-9_]", "_", name)
    if not out or not out[0].isalpha():
        out = "x" + out
    return out[:MATLAB_NAME_MAX]


def matlab_names(columns) -> list[str]:
    """:func:`matlab_name` of each column, made unique with ``_2``, ``_3`` ... suffixes."""
    seen: set[str] = set()
    out = []
    for c in columns:
        base = matlab_name(str(c))
        name, k = base, 2
        while name in seen:
            suffix = f"_{k}"
            name, k = base[:MATLAB_NAME_MAX - len(suffix)] + suffix, k + 1
        seen.add(name)
        out.append(name)
    return out


def _load(run_dir: str | Path) -> pd.DataFrame:
    """The finished run's log: an unfinished one (no ``summary.json``) is refused, as
    ``bench view`` and ``bench compare`` refuse it."""
    try:
        return load_log(run_dir, require_summary=True)
    except FileNotFoundError as exc:
        raise ExportError(str(exc)) from None


def _json(obj) -> str:
    return strict_json(obj)


def write_mat(frame: pd.DataFrame, out: str | Path) -> Path:
    """Write ``frame`` (a loaded log) to ``out`` as a ``.mat`` file, atomically."""
    from scipy.io import savemat

    names = matlab_names(frame.columns)
    data = {n: frame[c].to_numpy(dtype=float) for n, c in zip(names, frame.columns)}
    reserved = {"column_names", "variable_names", "metadata_json", "summary_json"}
    clash = reserved & set(data)
    if clash:
        raise ExportError(f"log columns {sorted(clash)} clash with the export's own variables")
    data["column_names"] = np.array([str(c) for c in frame.columns], dtype=object)
    data["variable_names"] = np.array(names, dtype=object)
    data["metadata_json"] = _json(frame.attrs.get("metadata", {}))
    data["summary_json"] = _json(frame.attrs.get("summary", {}))

    def write(tmp):
        with open(tmp, "wb") as fh:
            savemat(fh, data, do_compression=True, oned_as="column")

    out = Path(out)
    atomic_write(out, write)
    return out


def sidecar_path(csv_path: str | Path) -> Path:
    """The metadata file next to a CSV export: ``log.csv`` -> ``log.meta.json``."""
    p = Path(csv_path)
    return p.with_name(p.stem + ".meta.json")


def write_csv(frame: pd.DataFrame, out: str | Path) -> tuple[Path, Path]:
    """Write ``frame`` to ``out`` as CSV and its metadata to :func:`sidecar_path`, atomically."""
    out = Path(out)
    atomic_write_text(out, frame.to_csv(index=False, lineterminator="\n"))
    meta = sidecar_path(out)
    atomic_write_text(meta, strict_json({"metadata": frame.attrs.get("metadata", {}),
                                         "summary": frame.attrs.get("summary", {})}, indent=2) + "\n")
    return out, meta


def export_run(run_dir: str | Path, fmt: str, out: str | Path | None = None) -> list[Path]:
    """Export the log in ``run_dir`` as ``fmt`` (``"mat"`` or ``"csv"``); return the files.

    Parameters
    ----------
    run_dir : a finished run's directory (or its ``log.parquet``)
    fmt : one of :data:`FORMATS`
    out : output file (default ``<run_dir>/log.<fmt>``)

    Raises
    ------
    bench.errors.LogError
        When the log is corrupt, or the run unfinished (no ``summary.json``).
    ExportError
        When ``run_dir`` holds no log, ``fmt`` is unknown, ``out`` is named for another
        format (:func:`_check_suffix`) or would overwrite part of the run (its directory,
        log, summary or a figure).
    """
    if fmt not in FORMATS:
        raise ExportError(f"unknown export format {fmt!r}: expected one of {', '.join(FORMATS)}")
    base = Path(run_dir)
    base = base.parent if base.is_file() else base
    target = Path(out) if out else base / f"log.{fmt}"
    _refuse_run_files(run_dir, [target] + ([sidecar_path(target)] if fmt == "csv" else []), out)
    _check_suffix(out, fmt)
    check_out_file(target)
    frame = _load(run_dir)
    if fmt == "mat":
        return [write_mat(frame, target)]
    return list(write_csv(frame, target))


def _check_suffix(out: str | Path | None, fmt: str) -> None:
    """Refuse an ``out`` named for another format: the other export format, or one of the
    bench's own files (:data:`OTHER_SUFFIXES`)."""
    suffix = Path(out).suffix.lower().lstrip(".") if out else ""
    if suffix in FORMATS and suffix != fmt:
        raise ExportError(f"--out {out}: a .{suffix} name for a {fmt} file (give --format {suffix}, "
                          f"or name it .{fmt})")
    if suffix in OTHER_SUFFIXES:
        raise ExportError(f"--out {out}: a .{suffix} name for a {fmt} file (expected a .{fmt} name)")


def _refuse_run_files(run_dir: str | Path, targets: list[Path], out) -> None:
    """Refuse to write any of ``targets`` over the run being exported (its directory, log,
    summary or figures: :func:`bench.io.log.part_of_run`)."""
    for k, target in enumerate(targets):
        hit = part_of_run(target, run_dir)
        if hit is not None:
            what = f"its metadata file {target} " if k else ""
            raise ExportError(f"--out {out}: {what}would overwrite {hit} ({run_dir}); "
                              f"choose another --out")
