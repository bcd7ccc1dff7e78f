"""Logs that cross between a command and its workers as files in shared memory, not through a pipe.

A run's log is a DataFrame of 10-20 MB, and ``bench reproduce`` moves each one twice:
from the worker that flew it to the command, and from the command to the worker that
compares it.  Pickled through the pool's pipe (~400 MB/s here, with three copies on
the way) each crossing stops both processes for 30-60 ms.  Within :func:`sharing`, a
frame of float64 columns is pickled instead as the name of a file in a
directory of shared memory (``/dev/shm`` where there is one): the sender writes the
block there, the receiver reads it back into its own memory and deletes the file.  Its
columns, index and ``attrs`` pickle as before, and the frame it unpickles equals the one
sent.  Any other frame, or one the file system refuses (full), crosses the pipe as before.

This is :class:`multiprocessing.reduction.ForkingPickler`'s own mechanism (a reducer
registered for a type): it applies to what processes send each other, never to
``pickle`` as a caller uses it.  The directory is the command's: removed when the block
ends however it ends (Ctrl-C, SIGTERM, a failure), with whatever file a process did not
receive.  Only a SIGKILL of the command leaves it behind, and the next command that
shares removes it (it is named for its command's process).
"""

from __future__ import annotations

import os
import shutil
import tempfile
import uuid
from contextlib import contextmanager
from multiprocessing.reduction import ForkingPickler
from pathlib import Path
from typing import Iterator

import numpy as np
import pandas as pd

#: frames smaller than this cross the pipe (a file costs more than it saves)
MIN_SHARED_BYTES = 1 << 20
#: a sharing directory is ``<prefix><pid of its command>-<random>``
_PREFIX = "bench-frames-"

_directory: Path | None = None


def _shared_memory_root() -> str | None:
    """``/dev/shm`` when this machine has a writable one, else the system's temporary
    directory (None: :mod:`tempfile` picks)."""
    return "/dev/shm" if os.path.isdir("/dev/shm") and os.access("/dev/shm", os.W_OK) else None


@contextmanager
def sharing() -> Iterator[Path | None]:
    """Within the block, frames this process sends to its workers and receives from them
    cross as files in a new directory (yielded: hand it to the workers'
    :func:`share_through`); afterwards the directory is gone and frames pickle as before.
    Where no directory can be made, the block yields None and frames cross the pipe."""
    root = _shared_memory_root()
    _remove_orphans(Path(root or tempfile.gettempdir()))
    try:
        directory = Path(tempfile.mkdtemp(prefix=f"{_PREFIX}{os.getpid()}-", dir=root))
    except OSError:
        yield None
        return
    outer = _directory
    share_through(directory)
    try:
        yield directory
    finally:
        if outer is None:
            stop_sharing()
        else:                       # a pool within another's block: the outer one's again
            share_through(outer)
        shutil.rmtree(directory, ignore_errors=True)


def _remove_orphans(root: Path) -> None:
    """Remove the directories left in ``root`` by commands that were SIGKILLed (named for
    a process that no longer exists)."""
    try:
        entries = list(root.glob(f"{_PREFIX}*-*"))
    except OSError:
        return
    for entry in entries:
        pid = entry.name[len(_PREFIX):].split("-", 1)[0]
        if not pid.isdigit():
            continue
        try:
            os.kill(int(pid), 0)
        except ProcessLookupError:
            shutil.rmtree(entry, ignore_errors=True)
        except OSError:             # alive, another user's
            pass


def share_through(directory: str | Path) -> None:
    """Send and receive frames through ``directory`` (a worker's half of :func:`sharing`).

    The reducer stays registered once registered; with no directory it reduces a frame
    as pandas does."""
    global _directory
    _directory = Path(directory)
    ForkingPickler.register(pd.DataFrame, _reduce_frame)


def stop_sharing() -> None:
    """Frames pickle through the pipe again."""
    global _directory
    _directory = None


def _columns_by_rows(frame: pd.DataFrame) -> np.ndarray | None:
    """The frame's values as a C-contiguous (columns, rows) float64 array, or None when a
    column is not float64.  A frame held as one float block (as :mod:`bench.log` builds
    a log) gives its own block, without a copy."""
    if not all(dtype == np.float64 for dtype in frame.dtypes):
        return None
    return np.ascontiguousarray(frame.to_numpy(dtype=np.float64, copy=False).T)


def _reduce_frame(frame: pd.DataFrame):
    directory = _directory
    values = None if directory is None else _columns_by_rows(frame)
    if values is None or values.nbytes < MIN_SHARED_BYTES:
        return frame.__reduce_ex__(5)
    path = directory / f"{uuid.uuid4().hex}.f8"
    try:
        with open(path, "wb") as f:
            f.write(memoryview(values).cast("B"))
    except OSError:                 # no room: the pipe, as without sharing
        path.unlink(missing_ok=True)
        return frame.__reduce_ex__(5)
    return _rebuild_frame, (str(path), values.shape, frame.columns, frame.index, dict(frame.attrs))


def _rebuild_frame(path: str, shape: tuple[int, int], columns, index, attrs: dict) -> pd.DataFrame:
    """The frame :func:`_reduce_frame` sent: its block read back from ``path``, which is
    deleted."""
    values = np.empty(shape, dtype=np.float64)
    try:
        with open(path, "rb") as f:
            if f.readinto(memoryview(values).cast("B")) != values.nbytes:
                raise EOFError(f"{path}: a shared log ends early")
    finally:
        os.unlink(path)
    frame = pd.DataFrame(values.T, index=index, columns=columns, copy=False)
    frame.attrs = attrs
    return frame
