"""What a study says before it flies: one warning line each on stderr, the way ``bench run``
says it (``bench: warning: ...``).

Every study driver takes ``warn``: a callable given each line, :func:`warn_on_stderr` by
default, None to say nothing (a study flown inside another, e.g. by ``bench evaluate``,
whose command has warned once already).
"""

from __future__ import annotations

import sys
from typing import Callable

#: A study's ``warn`` argument: called with one line, or None for silence.
Warn = Callable[[str], None] | None


def warn_on_stderr(note: str) -> None:
    """``bench: warning: <note>`` on stderr, as ``bench run`` warns."""
    print(f"bench: warning: {note}", file=sys.stderr, flush=True)


def warn_idle_commands(scenario, warn: Warn = warn_on_stderr) -> list[str]:
    """Warn of each command of ``scenario`` that never moves in its run
    (:meth:`bench.config.scenario.Scenario.idle_commands`): a study of such a run measures
    the tracking of a response model that stays at 0, which no verdict can be drawn from.
    Returns the notes."""
    notes = scenario.idle_commands()
    for note in notes if warn is not None else ():
        warn(note)
    return notes
