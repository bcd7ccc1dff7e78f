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
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

#: The compiled functions of each loop of :mod:`bench.runner`, by ``module:function``: the
#: first run of a loop compiles them (seconds each); later runs load them from the cache.
KERNELS = {
    "polynomial": ("controllers.augmented:controller_step", "bench.compiled_loop:fly_polynomial"),
    "sampled": ("controllers.augmented:controller_step", "bench.sampled_loop:fly_sampled"),
    "general": ("controllers.augmented:controller_step_logged",),
}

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


def kernels_cached(kernels) -> bool:
    """Whether every kernel of ``kernels`` (``module:function``) has a cache index (True when
    it cannot tell)."""
    paths = [_index_file(spec) for spec in kernels]
    return all(p is None or p.exists() for p in paths)


#: Set in the environment once the notice was printed (worker processes inherit it).
SAID = "BENCH_COMPILE_NOTICE_SAID"


#: Set by :func:`one_notice_among_workers`: a file path whose creation claims the notice,
#: so that of the workers a command starts only the first to compile prints it.
CLAIM = "BENCH_COMPILE_NOTICE_CLAIM"


def announce_compilation(kernels, stream=None) -> bool:
    """Print :data:`NOTICE` to ``stream`` (stderr) when the ``kernels`` a run will call (a value
    of :data:`KERNELS`) are not cached yet and this command has not said so already; return
    whether it did."""
    if os.environ.get(SAID) or kernels_cached(kernels):
        return False
    os.environ[SAID] = "1"
    claim = os.environ.get(CLAIM)
    if claim:
        try:
            os.close(os.open(claim, os.O_CREAT | os.O_EXCL | os.O_WRONLY))
        except FileExistsError:     # another worker of this command said it
            return False
        except OSError:             # the claim is gone (a later pool of a long process): say it
            pass
    print(NOTICE, file=stream or sys.stderr, flush=True)
    return True


@contextmanager
def one_notice_among_workers() -> Iterator[str | None]:
    """Within the block, the worker processes a command starts print the notice once between
    them (without this process importing the kernels to check the cache itself).

    Yields the claim file's path, for each worker's :data:`CLAIM` (:func:`claim_notice`):
    workers forked from a server started earlier do not inherit this process's environment.
    None when this command has said it already (:data:`SAID`), or an enclosing block claims.
    """
    if os.environ.get(SAID):
        yield None
        return
    if os.environ.get(CLAIM):
        yield os.environ[CLAIM]
        return
    with tempfile.TemporaryDirectory(prefix="bench-notice-") as tmp:
        os.environ[CLAIM] = os.path.join(tmp, "said")
        try:
            yield os.environ[CLAIM]
        finally:
            del os.environ[CLAIM]


def claim_notice(claim: str | None) -> None:
    """In a worker: print the notice only if ``claim`` (from :func:`one_notice_among_workers`)
    is still unclaimed; None: the command has said it."""
    if claim is None:
        os.environ[SAID] = "1"
    else:
        os.environ[CLAIM] = claim
