"""Where a run came from: the package versions and the project revision it was flown with."""

from __future__ import annotations

import functools
import platform
import subprocess
from importlib import metadata as importlib_metadata

from bench.resources import SOURCE_ROOT as PROJECT_ROOT


def package_versions() -> dict[str, str]:
    """Versions of the packages a run depends on (for the log's metadata).

    Read from the installed distributions once per process: a process
    runs the modules it imported, whatever is installed later.
    """
    return dict(_package_versions())


@functools.lru_cache(maxsize=1)
def _package_versions() -> dict[str, str]:
    out = {"python": platform.python_version()}
    for name in ("jsbsim", "numpy", "scipy", "control", "numba", "pandas", "pyarrow", "pydantic"):
        try:
            out[name] = importlib_metadata.version(name)
        except importlib_metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


@functools.lru_cache(maxsize=1)
def git_revision() -> str:
    """``git describe``-like revision of the project tree, ``+dirty`` if modified, or ``unknown``.

    Read once per process (two ``git`` calls): like :func:`package_versions`, it
    names the code the process imported, which a later commit or edit does not change.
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
