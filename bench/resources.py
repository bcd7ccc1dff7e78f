"""Where the shipped scenarios, aircraft and data live: the source tree or an installed wheel.

In the source tree (and an editable install) they are the top-level directories
``scenarios/``, ``aircraft/`` and ``data/`` beside ``bench/``.  A wheel carries
the same three directories as package data under ``bench/_shipped/`` (see
``pyproject.toml``), because a wheel may not install top-level data directories
into ``site-packages``.  :data:`RESOURCE_ROOT` is whichever of the two exists.

Both are found through :func:`importlib.resources.files`, as real directories: JSBSim
loads an aircraft from a directory on disk, and the scenarios refer to each other by
path, so a zipped install (where ``files()`` is not a directory) is refused at import
with the reason.
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

_PACKAGE = files("bench")
if not isinstance(_PACKAGE, Path):
    raise ImportError(f"bench is installed as {_PACKAGE!r}, not as files on disk: JSBSim reads its "
                      f"aircraft from directories; install it unzipped (pip install)")
_PACKAGE_DIR = _PACKAGE.resolve()
#: the installed copy (wheel, non-editable install): package data ``bench._shipped``
INSTALLED_ROOT = _PACKAGE_DIR / "_shipped"
#: the source tree's root (checkout, editable install)
SOURCE_ROOT = _PACKAGE_DIR.parent

RESOURCE_ROOT = INSTALLED_ROOT if (INSTALLED_ROOT / "scenarios").is_dir() else SOURCE_ROOT
SCENARIO_DIR = RESOURCE_ROOT / "scenarios"
AIRCRAFT_DIR = RESOURCE_ROOT / "aircraft"
DATA_DIR = RESOURCE_ROOT / "data"
#: the paper's cases, comparisons, figures and claims (read by :mod:`bench.report.paper`)
PAPER_FILE = DATA_DIR / "paper_claims.yaml"


def shipped_label(path: str | Path) -> str:
    """An absolute ``path`` as a record names it: relative to :data:`RESOURCE_ROOT` when it is
    a shipped file (``aircraft/flying_wing``), so that a summary reads the same on every
    machine; anything else (a user's directory, a stock model's name) as given."""
    p = Path(path)
    if p.is_absolute() and p.is_relative_to(RESOURCE_ROOT):
        return p.relative_to(RESOURCE_ROOT).as_posix()
    return str(path)
