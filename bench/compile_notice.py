"""Say on the console when numba is about to compile the bench's kernels (nothing cached yet).

The first run after an install compiles the controller step, the NN law and the
whole-loop integrator (tens of seconds on 2 cores); numba caches them beside the sources, and every
later run loads them in well under a second.  A silent first run looks hung, so
a run prints one line on stderr, once per command, just before it flies on a
missing cache (worker processes inherit that it was said).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

#: The largest kernels, by ``module:function``; if they are cached the rest are too.
KERNELS = ("controllers.augmented:controller_step_logged", "bench.compiled_loop:fly_polynomial",
           "bench.sampled_loop:fly_sampled")

#: What the flying commands print first on a cold cache.
NOTICE = ("bench: compiling the controller and NN kernels with numba (the first run after an "
          "install; cached for later runs) ...")


def _index_file(spec: str) -> Path | None:
    """numba's on-disk cache index of one kernel (numba-internal; None if it cannot tell)."""
    import importlib
    module, name = spec.split(":")
    try:
        dispatcher = getattr(importlib.import_module(module), name)
        return Path(dispatcher._cache._cache_file._index_path)
    except (AttributeError, ImportError):
        return None


def kernels_cached() -> bool:
    """Whether every kernel of :data:`KERNELS` has a cache index (True when it cannot tell)."""
    paths = [_index_file(spec) for spec in KERNELS]
    return all(p is None or p.exists() for p in paths)


#: Set in the environment once the notice was printed (worker processes inherit it).
SAID = "BENCH_COMPILE_NOTICE_SAID"


def announce_compilation(stream=None) -> bool:
    """Print :data:`NOTICE` to ``stream`` (stderr) when the kernels are not cached yet and
    this command has not said so already; return whether it did."""
    if os.environ.get(SAID) or kernels_cached():
        return False
    print(NOTICE, file=stream or sys.stderr, flush=True)
    os.environ[SAID] = "1"
    return True
