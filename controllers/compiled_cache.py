"""Where numba caches the compiled code: a directory keyed by the sources it is built from.

Numba caches each compiled function beside its source and checks only that one file's
time stamp, yet a compiled step links code from several files (the adaptive laws, the
switch of :mod:`controllers.adaptive.dispatch`, the loops of ``bench``).  An edited
law, or a law added to the switch, would then fly from a stale cache.  So the cache
lives in a directory named after a digest of every source file of ``controllers`` and
``bench`` that uses numba, under ``NUMBA_CACHE_DIR`` if set, else the user's cache
directory; a changed source gives a new directory and a fresh compilation.
"""

from __future__ import annotations

import hashlib
import os
import re
import sys
from pathlib import Path

_ROOT = Path(__file__).resolve().parent.parent          # holds controllers/ and bench/
_PACKAGES = ("controllers", "bench")
#: Set on the first call: the digest directory, also handed to worker processes.
_KEYED_ENV = "BENCH_NUMBA_CACHE_KEYED"


#: A line that imports numba: every module holding compiled code has one (its decorators).
_IMPORTS_NUMBA = re.compile(rb"^[ \t]*(import numba|from numba[ .])", re.MULTILINE)


def source_digest() -> str:
    """A digest of the sources of the compiled code (the files that import numba; a file
    that only names it, in a docstring or a comment, is edited without a recompilation)."""
    h = hashlib.sha256()
    for package in _PACKAGES:
        for path in sorted((_ROOT / package).rglob("*.py")):
            data = path.read_bytes()
            if _IMPORTS_NUMBA.search(data):
                h.update(path.relative_to(_ROOT).as_posix().encode() + b"\0" + data)
    return h.hexdigest()[:16]


def key_numba_cache() -> str:
    """Point numba's cache at the digest directory (idempotent); returns it.

    Must run before the first compiled function is decorated: ``controllers`` calls it
    on import.
    """
    keyed = os.environ.get(_KEYED_ENV)
    if keyed and os.environ.get("NUMBA_CACHE_DIR") == keyed:
        return keyed
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"),
        "nn-augmentation-bench", "numba")
    keyed = os.path.join(base, source_digest())
    os.environ["NUMBA_CACHE_DIR"] = os.environ[_KEYED_ENV] = keyed
    if "numba" in sys.modules:                           # imported already: tell its config
        sys.modules["numba"].config.CACHE_DIR = keyed
    return keyed
