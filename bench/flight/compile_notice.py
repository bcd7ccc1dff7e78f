"""Say on the console when numba compiles the bench's kernels (nothing cached yet).

The first run after an install compiles the controller step, the NN law and the whole-loop
integrator; numba caches them beside the sources, and later runs load them from there.  A
silent first run looks hung, so a run prints one line on stderr as numba starts compiling.
numba's documented event API (:mod:`numba.core.event`) broadcasts ``numba:compile`` when a
dispatcher compiles, and not when it loads from its cache: the first such event in a process
prints :data:`NOTICE`.  Each worker process of a command says it at most once.
"""

from __future__ import annotations

import sys
from contextlib import contextmanager
from typing import Iterator

#: What the flying commands print on a cold cache.
NOTICE = ("bench: compiling the controller and NN kernels with numba (the first run after an "
          "install; cached for later runs) ...")

_said = False


@contextmanager
def announce_compilation(stream=None) -> Iterator[None]:
    """Within the block, the first compilation numba starts in this process prints
    :data:`NOTICE` to ``stream`` (stderr)."""
    from numba.core import event

    class Notice(event.Listener):
        def on_start(self, ev) -> None:
            global _said
            if not _said:
                _said = True
                print(NOTICE, file=stream or sys.stderr, flush=True)

        def on_end(self, ev) -> None:
            pass

    with event.install_listener("numba:compile", Notice()):
        yield
