"""Output directories published whole: checked before the work, locked, built aside, swapped in.

Every command that writes a directory (``bench run``, ``compare``, ``reproduce``;
``sweep`` only locks, see below) goes through :func:`publish_dir`::

    with publish_dir(out) as pub:       # checks and locks ``out`` (OutputDirError if it cannot)
        write_files_into(pub.path)      # a fresh sibling ``.<name>.tmp-<pid>-<random>``
    # here ``out`` holds exactly the new files

* **Checked first**: :func:`check_out_dir` refuses an ``out`` that is a file, lies below a
  file, sits in a directory we cannot write, is the current directory (or holds it), is
  an existing directory that does not look like a bench output (so ``--out ~`` cannot
  replace a home directory), or holds another kind of output than the command writes (a
  run over a sweep, a sweep into a run: :data:`OUTPUT_KINDS`).  Commands call it before
  flying anything.
* **Locked**: ``fcntl.flock`` on the sibling ``.<name>.lock``.  A second writer into the
  same ``out`` is refused at once (:class:`~bench.errors.OutputDirError`, exit status 2,
  naming the pid holding it) rather than waiting: a run can take minutes and the user is
  better served by choosing another ``--out`` than by a silent wait.  The lock dies with
  its process (also on SIGKILL), so a killed run never blocks the next one.  The empty
  lock file stays (removing it would race with a writer that just opened it).
* **All or nothing**: on success the temporary directory replaces ``out`` by
  ``renameat2(RENAME_EXCHANGE)`` (one atomic step on Linux), else by two renames with the
  old copy kept as ``.<name>.old-<pid>`` in between; on any exception (Ctrl-C, SIGTERM,
  a bug) or :meth:`Publication.discard` the temporary is removed and ``out`` is untouched.
  After SIGKILL the previous result is still in place (or, in the fallback's one-rename
  window, in ``.<name>.old-*``, which the next writer restores).
* **Stale temporaries** of killed writers are removed by the next writer of the same
  ``out`` (it holds the lock, so no live writer owns them).
* Directories and files get the user's umask (``os.mkdir``; :func:`bench.io.atomic_files.atomic_write`
  fixes ``mkstemp``'s 0600).
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import os
import secrets
import shutil
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

from bench.errors import OutputDirError

#: An existing directory holding any of these (or a figure, or nothing) may be replaced.
PRODUCT_FILES = ("summary.json", "log.parquet", "metrics.csv", "metrics.md", "report.md",
                 "results.parquet", "cases", "ablation.json")

#: The kinds of output directory, each with what it is called and the entries (at its top)
#: that mark it.  A command names the kind it writes (``kind=``): a directory holding
#: another kind is refused rather than replaced or written into.
OUTPUT_KINDS: dict[str, tuple[str, tuple[str, ...]]] = {
    "run": ("a run", ("log.parquet", "summary.json")),
    "sweep": ("a sweep", ("cases", "results.parquet", "results.csv")),
    "comparison": ("a comparison", ("metrics.csv", "metrics.md")),
    "evaluation": ("an evaluation", ("scorecard.json", "parts")),
    "reproduce": ("a reproduce report", ("report.md",)),
    "search": ("a worst-case search", ("search.json",)),
    "ablation": ("an ablation", ("ablation.json",)),
}
#: The kinds a command replaces whole (``bench run``, ``compare``, ``reproduce``): a command that
#: writes into its directory (``sweep``, ``evaluate``, ``search``) never writes into one of them,
#: whether or not it names its own kind.
REPLACED_KINDS = ("run", "comparison", "reproduce")


def output_kinds(out: Path) -> dict[str, list[str]]:
    """The kinds of bench output the directory ``out`` holds (:data:`OUTPUT_KINDS`), each with
    the entries that mark it, e.g. ``{"sweep": ["cases", "results.parquet"]}``."""
    names = {p.name for p in out.iterdir()} if out.is_dir() else set()
    return {kind: [m for m in markers if m in names]
            for kind, (_, markers) in OUTPUT_KINDS.items() if names & set(markers)}


def _refuse_other_kind(given, out: Path, replace: bool, kind: str | None) -> None:
    """Refuse an existing ``out`` that holds another kind of output than ``kind`` (with no
    ``kind``: a directory written into that holds a kind replaced whole)."""
    found = output_kinds(out)
    if kind is not None:
        others = {k: v for k, v in found.items() if k != kind}
    else:
        others = {k: v for k, v in found.items() if not replace and k in REPLACED_KINDS}
    if not others:
        return
    held = " and ".join(f"{OUTPUT_KINDS[k][0]} ({', '.join(v)})" for k, v in others.items())
    if replace:
        what = f"{OUTPUT_KINDS[kind][0] if kind else 'this command'} would replace it whole"
    elif kind:
        what = f"{OUTPUT_KINDS[kind][0]} would be written among its files"
    else:
        what = "this command would write its files among them"
    raise OutputDirError(f"--out {given}: holds {held}; {what}; choose another --out, or remove it first")


def _lock_path(out: Path) -> Path:
    return out.parent / f".{out.name}.lock"


def _tmp_prefix(out: Path) -> str:
    return f".{out.name}.tmp-"


def _old_prefix(out: Path) -> str:
    return f".{out.name}.old-"


def absolute(out: str | Path) -> Path:
    """``out`` as an absolute path without ``..`` (symlinks kept: the user named this path)."""
    return Path(os.path.abspath(os.fspath(out)))


def _check_place(given, out: Path) -> None:
    """Refuse an ``out`` (absolute) that cannot be made: its nearest existing ancestor is a
    file, or a directory this process cannot write in (permissions, a read-only file system)."""
    ancestor = out.parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise OutputDirError(f"--out {given}: {ancestor} is a file, not a directory")
    if not os.access(ancestor, os.W_OK | os.X_OK):
        if os.statvfs(ancestor).f_flag & os.ST_RDONLY:
            raise OutputDirError(f"--out {given}: {ancestor} is on a read-only file system")
        raise OutputDirError(f"--out {given}: no permission to write in {ancestor}")


def _refuse_inside_run(given, out: Path) -> None:
    """Refuse a directory ``out`` (absolute) inside a run's directory: the next ``bench run``
    into that run replaces it whole, and ``out`` with it (``bench compare A B --out A/cmp``)."""
    run_markers = OUTPUT_KINDS["run"][1]
    for ancestor in Path(os.path.realpath(out)).parents:
        if all((ancestor / name).is_file() for name in run_markers):
            raise OutputDirError(f"--out {given}: is inside the run directory {ancestor}, which the "
                                 f"next bench run into it replaces whole, this with it; choose a "
                                 f"directory outside it")


def check_out_file(out: str | Path) -> Path:
    """Refuse an output file that cannot be written (``bench export``, ``bench view``): a
    directory, a path below a file, or one in a directory this process cannot write in;
    return it as an absolute path.  (An existing file is replaced, atomically.)

    Raises
    ------
    OutputDirError
        Naming ``out`` and the reason.
    """
    given = out
    out = absolute(out)
    if out.is_dir():
        raise OutputDirError(f"--out {given}: is a directory; give the name of the file to write")
    _check_place(given, out)
    return out


def check_out_dir(out: str | Path, replace: bool = True, kind: str | None = None) -> Path:
    """Refuse an output directory that cannot be written; return it as an absolute path.

    Parameters
    ----------
    out : the directory the command will create or replace
    replace : whether an existing ``out`` will be replaced whole (False: written into, as a
        sweep does)
    kind : the kind of output the command writes (a key of :data:`OUTPUT_KINDS`): an existing
        ``out`` holding another kind is refused (a run over a run is allowed, a run over a
        sweep is not).  None: any kind may be replaced, and a directory written into
        (``replace=False``) is refused when it holds a run, a comparison or a reproduce
        report (:data:`REPLACED_KINDS`)

    Raises
    ------
    OutputDirError
        Naming ``out`` and the reason.
    """
    given = out
    out = absolute(out)
    if out.parent == out:
        raise OutputDirError(f"--out {given}: cannot write into the file system root")
    if out.exists() and not out.is_dir():
        raise OutputDirError(f"--out {given}: exists and is not a directory")
    cwd = Path.cwd().resolve()
    if replace and out.exists() and (out.resolve() == cwd or out.resolve() in cwd.parents):
        raise OutputDirError(f"--out {given}: is (or holds) the current directory, which would be "
                             f"replaced; choose a new directory")
    _check_place(given, out)
    _refuse_inside_run(given, out)
    if out.is_dir():
        if not os.access(out, os.W_OK | os.X_OK):
            raise OutputDirError(f"--out {given}: no permission to write in it")
        _refuse_other_kind(given, out, replace, kind)
        if replace:
            entries = {p.name for p in out.iterdir()}
            if entries and not entries & set(PRODUCT_FILES) and not any(n.endswith(".png") for n in entries):
                raise OutputDirError(
                    f"--out {given}: exists and does not look like a bench output directory "
                    f"(it holds none of {', '.join(PRODUCT_FILES[:5])}); it would be replaced whole, "
                    f"so choose a new directory or remove it")
    return out


class DirLock:
    """An exclusive, non-blocking lock on an output directory (see the module docstring)."""

    def __init__(self, out: str | Path):
        self.out = absolute(out)
        self.path = _lock_path(self.out)
        self._fd: int | None = None

    def acquire(self) -> "DirLock":
        import fcntl
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o666)
        except OSError as exc:     # a file system that takes no files here (read-only, /proc ...)
            raise OutputDirError(f"--out {self.out}: cannot write there ({exc.strerror or exc})") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            holder = os.pread(fd, 32, 0).decode(errors="replace").strip() or "?"
            os.close(fd)
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise OutputDirError(f"--out {self.out}: another bench process (pid {holder}) is "
                                     f"writing it; wait for it to finish or choose another --out") from None
            raise
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
        self._fd = fd
        return self

    def release(self) -> None:
        if self._fd is not None:
            os.close(self._fd)   # closing drops the flock
            self._fd = None

    def __enter__(self) -> "DirLock":
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()


def clean_stale(out: Path) -> list[Path]:
    """Remove temporaries of earlier writers of ``out`` (call with the lock held); return them.

    A ``.<name>.old-*`` copy is moved back to ``out`` when ``out`` is missing (a writer
    killed between the two renames of the fallback swap), else removed.
    """
    out = absolute(out)
    removed = []
    if not out.parent.is_dir():
        return removed
    for entry in sorted(out.parent.iterdir()):
        name = entry.name
        if name.startswith(_old_prefix(out)) and not out.exists():
            os.rename(entry, out)
        elif name.startswith(_tmp_prefix(out)) or name.startswith(_old_prefix(out)):
            shutil.rmtree(entry, ignore_errors=True)
            removed.append(entry)
    return removed


def _exchange(a: Path, b: Path) -> bool:
    """Swap two paths atomically with Linux ``renameat2(RENAME_EXCHANGE)``; False if unsupported."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        renameat2 = libc.renameat2
    except (OSError, AttributeError):
        return False
    renameat2.argtypes = (ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_uint)
    at_fdcwd, rename_exchange = -100, 2
    return renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0


def swap_into_place(tmp: Path, out: Path) -> None:
    """Make the directory ``tmp`` become ``out``, dropping the old ``out`` (if any)."""
    if not out.exists():
        os.rename(tmp, out)
        return
    if _exchange(tmp, out):
        shutil.rmtree(tmp, ignore_errors=True)   # now the old contents
        return
    old = out.parent / f"{_old_prefix(out)}{os.getpid()}"
    os.rename(out, old)
    os.rename(tmp, out)
    shutil.rmtree(old, ignore_errors=True)


@dataclass
class Publication:
    """A directory being built aside; ``path`` is where to write, ``out`` where it will appear."""

    out: Path
    path: Path
    discarded: bool = False

    def discard(self) -> None:
        """Do not publish: the temporary directory is removed and ``out`` is left as it was."""
        self.discarded = True


@contextlib.contextmanager
def publish_dir(out: str | Path, kind: str | None = None) -> Iterator[Publication]:
    """Check and lock ``out``, yield a :class:`Publication` to fill, then swap it into place.

    ``kind`` is the kind of output published (:func:`check_out_dir`).  An ``out`` that is a
    symbolic link publishes into the directory it names, and the link is kept.

    Raises
    ------
    OutputDirError
        Before anything is done, when ``out`` cannot be written or another process holds it.
    """
    out = check_out_dir(out, kind=kind)
    if out.is_symlink():          # a link to the output (runs/latest): the link stays, its target is replaced
        out = Path(os.path.realpath(out))
        check_out_dir(out, kind=kind)
    with DirLock(out):
        clean_stale(out)
        tmp = out.parent / f"{_tmp_prefix(out)}{os.getpid()}-{secrets.token_hex(4)}"
        os.mkdir(tmp)   # mode 0777 & ~umask
        pub = Publication(out, tmp)
        try:
            yield pub
            if not pub.discarded:
                swap_into_place(tmp, out)
        finally:
            if tmp.exists():
                shutil.rmtree(tmp, ignore_errors=True)
