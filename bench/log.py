"""Run logs: a Parquet time history plus ``summary.json``, written atomically.

A run directory holds::

    log.parquet    one row per step; columns as in bench.runner.log_columns, units in
                   plant-channel names; the run's metadata as JSON in the file's
                   key-value metadata under b"bench"
    summary.json   metadata + metrics + how the run ended (written last: a directory
                   without it is an unfinished run)
    *.png          figures (bench.plots)

Every file is written to a temporary name in the same directory and moved into
place with ``os.replace``, so an interrupted or failed write never leaves a
half-written file under the final name; it gets the user's umask (not
``mkstemp``'s 0600).  Whole directories are published by :mod:`bench.outdir`.

:func:`load_log` refuses, with :class:`LogError` naming the path it was given,
anything that is not a finished bench log: a missing, truncated or corrupt
``log.parquet``, a Parquet file without the bench metadata or columns, a corrupt
``summary.json``.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import tempfile
from importlib import metadata as importlib_metadata
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from bench.errors import BenchInputError

if TYPE_CHECKING:
    from bench.runner import RunResult

LOG_FILE = "log.parquet"
SUMMARY_FILE = "summary.json"
_META_KEY = b"bench"
PROJECT_ROOT = Path(__file__).resolve().parent.parent
#: columns every bench log has (bench.runner.log_columns)
REQUIRED_COLUMNS = ("time_s", "y_cmd", "y")


class LogError(BenchInputError):
    """A path that is not a readable, finished bench run log; the message names it."""


class MissingLogError(LogError, FileNotFoundError):
    """No ``log.parquet`` where one was expected."""


def _current_umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


#: read once at import (os.umask can only be read by setting it)
_UMASK = _current_umask()


def package_versions() -> dict[str, str]:
    """Versions of the packages a run depends on (for the log's metadata)."""
    out = {"python": platform.python_version()}
    for name in ("jsbsim", "numpy", "scipy", "control", "numba", "pandas", "pyarrow", "pydantic"):
        try:
            out[name] = importlib_metadata.version(name)
        except importlib_metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def git_revision() -> str:
    """``git describe``-like revision of the project tree, ``+dirty`` if modified, or ``unknown``.

    An installed (non-editable) copy has no git tree of its own; it is named by its
    version, never by a repository that happens to hold the virtual environment.
    """
    if not (PROJECT_ROOT / ".git").exists():
        import bench
        return f"installed {bench.__version__}"
    try:
        rev = subprocess.run(["git", "rev-parse", "--short=12", "HEAD"], cwd=PROJECT_ROOT,
                             capture_output=True, text=True, timeout=5, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=PROJECT_ROOT, capture_output=True, text=True, timeout=5).stdout
        return rev + ("+dirty" if dirty.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def atomic_write(path: Path, write) -> None:
    """Create ``path`` whole or not at all: ``write(tmp)`` fills a temporary file in the
    same directory, which is then moved into place with ``os.replace``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o666 & ~_UMASK)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_write`)."""
    atomic_write(path, lambda tmp: Path(tmp).write_text(text))


def write_json(path: Path, obj) -> None:
    """Write ``obj`` as indented JSON, atomically."""
    atomic_write_text(path, json.dumps(obj, indent=2, sort_keys=False, default=_json_default) + "\n")


def _json_default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON-serialisable: {type(o).__name__}")


def result_frame(result: RunResult) -> pd.DataFrame:
    return pd.DataFrame(result.data, columns=list(result.columns))


def write_log(out_dir: Path, frame: pd.DataFrame, meta: dict) -> Path:
    """Write ``frame`` with ``meta`` to ``out_dir/log.parquet`` atomically; return the path."""
    table = pa.Table.from_pandas(frame, preserve_index=False)
    existing = table.schema.metadata or {}
    table = table.replace_schema_metadata({**existing, _META_KEY: json.dumps(meta, default=_json_default)})
    path = Path(out_dir) / LOG_FILE
    atomic_write(path, lambda tmp: pq.write_table(table, tmp, compression="zstd"))
    return path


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
        contents of ``summary.json`` when present.

    Raises
    ------
    LogError
        (:class:`MissingLogError` when there is no log) naming ``path`` as given.
    """
    given = path
    path = Path(path)
    file = path / LOG_FILE if path.is_dir() else path
    if not file.is_file():
        raise MissingLogError(f"{given}: no {LOG_FILE} (not a run directory?)")
    try:
        table = pq.read_table(file)
    except (OSError, pa.ArrowException) as exc:
        raise LogError(f"{given}: {file.name} cannot be read as Parquet (truncated or corrupt?): "
                       f"{exc}") from None
    raw = (table.schema.metadata or {}).get(_META_KEY)
    missing = [c for c in REQUIRED_COLUMNS if c not in table.column_names]
    if raw is None or missing:
        raise LogError(f"{given}: {file.name} is a Parquet file but not a bench run log "
                       f"({'no bench metadata' if raw is None else 'no column ' + ', '.join(missing)})")
    try:
        meta = json.loads(raw)
    except ValueError:
        raise LogError(f"{given}: {file.name}: its bench metadata is not valid JSON") from None
    frame = table.to_pandas()
    frame.attrs["metadata"] = meta if isinstance(meta, dict) else {}
    summary = file.parent / SUMMARY_FILE
    frame.attrs["summary"] = {}
    if summary.exists():
        try:
            data = json.loads(summary.read_bytes().decode("utf-8"))
        except (OSError, ValueError) as exc:
            raise LogError(f"{given}: {SUMMARY_FILE} is not valid JSON (corrupt?): {exc}") from None
        if not isinstance(data, dict) or not isinstance(data.get("run"), dict):
            raise LogError(f"{given}: {SUMMARY_FILE} is not a bench run summary (no 'run' section)")
        frame.attrs["summary"] = data
    elif require_summary:
        raise LogError(f"{given}: an unfinished run ({LOG_FILE} without {SUMMARY_FILE}); "
                       f"run it again to completion")
    return frame
