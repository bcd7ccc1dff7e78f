"""Files written whole or not at all, with the user's umask.

Every file is written to a temporary name in the same directory and moved into
place with ``os.replace``, so an interrupted or failed write never leaves a
half-written file under the final name; it gets the user's umask (not
``mkstemp``'s 0600).  JSON is written by :func:`strict_json`: a non-finite float
(a metric of a run that never moved, an overflow) is ``null``, never ``NaN``.  Whole
directories are published by :mod:`bench.io.outdir`.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np


def _current_umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


#: read once at import (os.umask can only be read by setting it)
_UMASK = _current_umask()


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


def remove_stale_temporaries(folders) -> list[Path]:
    """Remove the temporary files that writers killed mid-write (SIGKILL, a crash) left in
    ``folders`` (:func:`atomic_write`'s ``.<name>.*.tmp``); return them.  Call it holding the
    lock of the output they belong to (:class:`bench.io.outdir.DirLock`): no live writer
    owns them then."""
    removed = []
    for folder in map(Path, folders):
        if folder.is_dir():
            for tmp in folder.glob(".*.tmp"):
                if tmp.is_file():
                    tmp.unlink(missing_ok=True)
                    removed.append(tmp)
    return removed


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_write`)."""
    atomic_write(path, lambda tmp: Path(tmp).write_text(text))


def json_default(o):
    """JSON for numpy scalars and arrays and paths (``json.dumps(..., default=json_default)``)."""
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON-serialisable: {type(o).__name__}")


def write_json(path: Path, obj) -> None:
    """Write ``obj`` as indented JSON (:func:`strict_json`), atomically."""
    atomic_write_text(path, strict_json(obj, indent=2) + "\n")


def finite_or_null(obj):
    """``obj`` with every non-finite float (NaN, +-inf, numpy's too, in dicts, lists, tuples
    and arrays at any depth) replaced by None, numpy scalars and arrays as Python ones;
    anything else is returned as it is."""
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, np.ndarray):
        return finite_or_null(obj.tolist())
    if isinstance(obj, np.generic):
        return finite_or_null(obj.item())
    if isinstance(obj, dict):
        return {k: finite_or_null(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite_or_null(v) for v in obj]
    return obj


def strict_json(obj, default=json_default, **kwargs) -> str:
    """``obj`` as JSON that strict parsers accept: every non-finite float written as ``null``
    (:func:`finite_or_null`; Python's ``json`` would write ``NaN`` or ``Infinity``, which
    JavaScript, ``jq`` and most other parsers reject).  A JSON file is written through it
    (``summary.json`` and the log's metadata, the export's, ``margins.json``, the margin
    commands' results, ``scorecard.json``).

    Parameters
    ----------
    obj : the value to encode
    default : for objects ``json`` cannot encode (default: :func:`json_default`)
    kwargs : passed on to ``json.dumps`` (``indent`` ...)

    Raises
    ------
    ValueError
        For a non-finite float that ``default`` returned (never written as NaN).
    """
    return json.dumps(finite_or_null(obj), default=default, allow_nan=False, **kwargs)
